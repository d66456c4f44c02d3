# shellcheck shell=bash
# Bad (and unusual but valid) input files, made on the fly in the scratch
# directory from the golden data set in tests/data, with nothing but
# sed/awk/printf/gzip/head/dd. Sourced by run.sh.
#
# Line 3 of a wingbeat table (its second wingbeat) is where bad values go,
# so every message about a value says ":3:".

# awk that prints every number it computes so that it reads back exactly.
xawk() { awk -F, -v OFS=, -v CONVFMT=%.17g -v OFMT=%.17g "$@"; }

# Column number of NAME in the header of wb.csv.
col() { head -n 1 wb.csv | tr ',' '\n' | grep -nx -- "$1" | cut -d: -f1; }

# set ROW NAME VALUE <in >out: field NAME of line ROW set to VALUE.
setf() { xawk -v r="$1" -v c="$(col "$2")" -v v="$3" 'NR == r { $c = v } { print }'; }

# addcol NAME VALUE <in >out: a column appended, VALUE in every row.
addcol() { sed -e "1s/\$/,$1/" -e "2,\$s/\$/,$2/"; }

# dropcol NAME <in >out
dropcol() {
    xawk -v name="$1" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == name) c = i }
        { s = ""; for (i = 1; i <= NF; i++) if (i != c) s = s (s == "" ? "" : ",") $i; print s }'
}

make_fixtures() {
    grep -v '^#' "$DATA/golden_wingbeats.csv" >wb.csv || return 1
    grep -v '^#' "$DATA/golden_wing.csv" >wing.csv || return 1
    gzip -n -c wb.csv >wb.csv.gz || return 1
    # References: what the clean file gives.
    "$BEMFIT" sums wb.csv >ref_sums.csv 2>/dev/null || return 1
    "$BEMFIT" fit --json wb.csv >ref_fit.json 2>/dev/null || return 1
    "$BEMFIT" sums wb.csv >sums.csv 2>/dev/null || return 1

    # ---- header ----
    dropcol period_ms <wb.csv >missing_period.csv
    dropcol sequence <wb.csv >missing_sequence.csv
    dropcol phiR_c0 <wb.csv >missing_c0.csv
    xawk -v c="$(col mass_mg)" '{ print $0 "," $c }' wb.csv >dup_column.csv
    addcol "" 1 <wb.csv >empty_colname.csv
    dropcol hinge_y_mm <wb.csv | dropcol hinge_z_mm >hinge_partial.csv
    addcol phiRR_a1 0 <wb.csv >close_phiRR.csv
    addcol phir_a1 0 <wb.csv >close_phir.csv
    addcol omega0_c0 0 <wb.csv >close_omega0.csv
    addcol temperature_C 21.5 <wb.csv >unknown_column.csv
    addcol phiR_p4 0 <wb.csv >bad_p4.csv
    addcol phiR_a0 0 <wb.csv >bad_a0.csv
    addcol phiR_c1 0 <wb.csv >bad_c1.csv
    addcol phiR_a100000 0 <wb.csv >bad_order.csv

    # ---- values ----
    setf 3 mass_mg abc <wb.csv >nonnum.csv
    setf 3 mass_mg "" <wb.csv >empty_mass.csv
    setf 3 phiR_c0 "" <wb.csv >empty_c0.csv
    setf 3 phiR_b4 "" <wb.csv >empty_b4.csv
    setf 3 phiR_a1 nan <wb.csv >nan.csv
    setf 3 phiR_a1 NaN <wb.csv >NaN.csv
    setf 3 phiR_a1 inf <wb.csv >inf.csv
    setf 3 phiR_a1 -inf <wb.csv >neg_inf.csv
    setf 3 phiR_a1 Infinity <wb.csv >Infinity.csv
    setf 3 phiR_a1 1e999 <wb.csv >overflow.csv
    setf 3 period_ms -1e999 <wb.csv >neg_overflow.csv
    setf 3 phiR_a1 0x1p4 <wb.csv >hex.csv
    setf 3 wing_length_mm 10.4mm <wb.csv >trailing_text.csv
    setf 3 wingbeat 2.5 <wb.csv >wingbeat_fraction.csv
    setf 3 insect "" <wb.csv >empty_insect.csv
    addcol Fx_mN 1 <wb.csv | addcol Fy_mN "" | addcol Fz_mN 3 >force_partial.csv
    local c v
    for c in period_ms mass_mg rho_kgm3 wing_length_mm; do
        for v in 0 -1; do setf 3 "$c" "$v" <wb.csv >"${c}_$v.csv"; done
    done
    xawk -v c="$(col period_ms)" 'NR > 1 { $c = $c / 1000 } { print }' wb.csv >period_seconds.csv
    xawk -v c="$(col wing_length_mm)" 'NR > 1 { $c = $c / 1000 } { print }' wb.csv >length_metres.csv
    xawk -v c="$(col yaw_c0)" 'NR > 1 { for (i = c; i <= NF; i++) $i = $i * 0.017453292519943295 } { print }' \
        wb.csv >radians.csv
    setf 3 phiR_a1 1e300 <wb.csv >nonfinite_sums.csv
    setf 3 period_ms 1e-300 <wb.csv >tiny_period.csv
    tr ',.' ';,' <wb.csv >semicolon.csv
    tr ',' '\t' <wb.csv >tabs.csv
    setf 3 mass_mg 1e308 <wb.csv >huge_mass.csv
    setf 3 rho_kgm3 1e308 <wb.csv >huge_rho.csv
    setf 3 mass_mg 1e6 <wb.csv >heavy_mass.csv
    setf 2 rho_kgm3 1e4 <wb.csv >dense_air.csv

    # ---- rows ----
    sed '3s/,[^,]*$//' wb.csv >ragged_short.csv
    sed '3s/$/,1/' wb.csv >ragged_long.csv
    : >empty.csv
    head -n 1 wb.csv >header_only.csv
    head -n 1 sums.csv >sums_header_only.csv
    awk 'NR == 1 { print "# exported by a test" }
        NR == 3 { print ""; printf " \t \n"; print "   # an indented comment between rows" } { print }' \
        wb.csv >comments.csv
    printf '# nothing but comments\n\n#\n' >only_comments.csv
    sed 's/$/\r/' wb.csv >crlf.csv
    { printf '\357\273\277'; cat wb.csv; } >bom.csv
    { printf '\357\273\277'; sed 's/$/\r/' wb.csv; } | gzip -n >bom_crlf.csv.gz
    tr '\n' '\r' <wb.csv >mac_cr.csv
    { head -n 1 wb.csv | sed 's/$/,comment/'
      sed -n 2p wb.csv | tr -d '\n'; printf ','; head -c 1048576 /dev/zero | tr '\0' x; printf '\n'
      tail -n +3 wb.csv | sed 's/$/,short/'; } >long_line.csv
    sed -e '1s/$/,notes/' -e '2,$s/^\([^,]*\),/"\1, ""left"" wing",/' -e '2,$s/$/,"a, b"/' wb.csv >quoted.csv
    sed '3s/^\([^,]*\),/"\1,/' wb.csv >unterminated.csv
    sed '3s/^\([^,]*\),/\1"x,/' wb.csv >stray_quote.csv
    awk 'NR == 1 || NR == 3 || NR == 4 { print } NR == 4 { print }' wb.csv >dup_key.csv
    sed -n '1p;2p' wb.csv >one_wingbeat.csv
    { head -n 1 wb.csv; for i in 1 2 3 4 5; do sed -n 2p wb.csv | setf 1 wingbeat "$i"; done; } >identical.csv
    { head -n 1 wb.csv; grep '^[^,]*,E01_S001,' wb.csv; } >one_sequence.csv
    xawk -v c="$(col x_c0)" 'NR == 2 { for (i = c; i <= NF; i++) $i = 0 } NR <= 2 { print }' wb.csv >still.csv
    xawk -v c="$(col wingbeat)" 'NR == 1 { h = $0; print; next } { r[NR] = $0 }
        END { for (k = 0; k < 20; k++) for (i = 2; i <= NR; i++) { $0 = r[i]; $c = $c + 100 * k; print } }' \
        wb.csv >big.csv

    # ---- files ----
    head -c 3000 wb.csv.gz >truncated.csv.gz
    printf '\037\213' >gzip_magic_only.gz
    # The first byte of the deflate data after gzip -n's 10-byte header set to
    # 0xff: a block of reserved type 3, corrupt in any zlib.
    cp wb.csv.gz corrupt.csv.gz
    printf '\377' | dd of=corrupt.csv.gz bs=1 seek=10 conv=notrunc 2>/dev/null
    # A wrong CRC in the gzip trailer: every byte decompresses, the check fails.
    cp wb.csv.gz bad_crc.csv.gz
    local size
    size=$(wc -c <bad_crc.csv.gz)
    printf '\0\0\0\0' | dd of=bad_crc.csv.gz bs=1 seek=$((size - 8)) conv=notrunc 2>/dev/null
    # Several gzip members make one file (gzip -c a b > ab.gz); anything
    # else after the last one is garbage, however it got there.
    { head -n 10 wb.csv | gzip -n; tail -n +11 wb.csv | gzip -n; } >multi_member.csv.gz
    { cat wb.csv.gz; echo GARBAGE; } >trailing_garbage.csv.gz
    { head -n 10 wb.csv | gzip -n; tail -n +11 wb.csv; } >plain_after_gzip.csv.gz
    { gzip -n -c wing.csv; printf 'x'; } >wing_trailing.csv.gz
    printf '\177ELF\002\001\001\000\000\000\000\000\000\000\000\000\003\000>\000' >binary.csv
    mkdir -p a_directory.csv
    cp wb.csv unreadable.csv

    # ---- concatenated tables (cat a.csv b.csv): the header repeats ----
    { cat wb.csv; sed 's/_S00/_T00/' wb.csv; } >wb_concatenated.csv
    { head -n 20 wing.csv; head -n 1 wing.csv; tail -n +21 wing.csv; } >wing_header_again.csv
    "$BEMFIT" sums --wing wing.csv wb.csv 2>/dev/null >ref_wing_sums.csv
    { cat sums.csv; "$BEMFIT" sums --chord 0.5 wb.csv 2>/dev/null | sed 's/_S00/_T00/'; } >sums_mixed_chord.csv
    { cat sums.csv; "$BEMFIT" sums --flat-plate wb.csv 2>/dev/null | sed 's/_S00/_T00/'; } >sums_mixed_flat.csv

    # ---- sums tables ----
    sed '1s/,SPa_R_Y,/,SPa_R_y,/' sums.csv >sums_missing.csv
    sed '3s/,acc,/,measured,/' sums.csv >sums_bad_source.csv
    xawk 'NR == 4 { $20 = "nan" } { print }' sums.csv >sums_nan.csv
    { cat sums.csv; sed 's/_S00/_T00/' sums.csv; } >sums_concatenated.csv
    # Without the instrument columns (an older bemfit, or another program),
    # and with one of them missing.
    xawk '{ s = ""; for (i = 1; i <= NF; i++) {
            if (NR == 1 && $i ~ /^I(Pa|D0)_/) drop[i] = 1
            if (!(i in drop)) s = s (s == "" ? "" : ",") $i }
        print s }' sums.csv >sums_noiv.csv
    xawk '{ s = ""; for (i = 1; i <= NF; i++) {
            if (NR == 1 && $i == "ID0_L_Z") drop[i] = 1
            if (!(i in drop)) s = s (s == "" ? "" : ",") $i }
        print s }' sums.csv >sums_iv_partial.csv
    # Sigma_D0 = 2 Sigma_Pa in every wingbeat and wing: exactly collinear.
    xawk '/^#/ { print; next } !h { h = 1; for (i = 1; i <= NF; i++) n[$i] = i; print; next }
        { for (k in n) if (k ~ /^SPa_/) { d = k; sub(/^SPa/, "SD0", d); $n[d] = 2 * $n[k] } print }' \
        sums.csv >collinear_sums.csv
    xawk '/^#/ { print; next } !h { h = 1; for (i = 1; i <= NF; i++) if ($i ~ /^(SPa|SD0)_/) z[i] = 1; print; next }
        { for (i in z) $i = 0; print }' sums.csv >zero_sums.csv

    # ---- wing shape tables (station lines 2..46) ----
    awk 'NR == 5 { held = $0; next } { print } NR == 6 { print held }' wing.csv >wing_not_ascending.csv
    awk '{ print } NR == 4 { print }' wing.csv >wing_dup_station.csv
    sed '2d' wing.csv >wing_not_from_0.csv
    sed '$d' wing.csv >wing_not_to_1.csv
    sed '$s/^1\.000,/1.5,/' wing.csv >wing_above_1.csv
    xawk 'NR == 7 { $2 = "-0.1" } { print }' wing.csv >wing_neg_chord.csv
    xawk 'NR == 7 { $2 = "n/a" } { print }' wing.csv >wing_nonnum.csv
    cut -d, -f1,2 wing.csv >wing_missing_column.csv
    sed -e '1s/$/,c_hat/' -e '2,$s/$/,0.1/' wing.csv >wing_dup_column.csv
    sed -n '1,2p' wing.csv >wing_one_station.csv
    head -n 1 wing.csv >wing_header_only.csv
    : >wing_empty.csv
    sed '7s/,[^,]*$//' wing.csv >wing_ragged.csv

    # ---- outputs that must survive a failed run ----
    cp wb.csv in_place.csv
    cp wb.csv in_place.csv.orig
}
