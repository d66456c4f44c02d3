# shellcheck shell=bash
# Issue 16, round 2: messages that name what is wrong (the term, the wing
# file, the option, the row), and a header of 10^5 columns in linear time.
# Each class is tested in more than one command or form.

# ---- a user term that is not finite names the term and where, not the data ----
check_table 1 --stdout-empty <<'TABLE'
term U/0: the term and the element | ^bemfit fit: wb\.csv:2: --term x = U/0: not finite at step 1 of 100 \(s = 0\), element 1 of 20 of the right wing | fit wb.csv --term "x = U/0 @ drag"
term sqrt(-1) | ^bemfit fit: wb\.csv:2: --term x = sqrt\(-1\)\*U: not finite at step 1 of 100 .*element 1 of 20 of the right wing \(a division by zero, or sqrt or log of a number <= 0\?\)$ | fit wb.csv --term "x = sqrt(-1)*U @ normal"
term log(0) in diagnose | ^bemfit diagnose: wb\.csv:2: --term y = log\(0\)\*U: not finite at step 1 | diagnose wb.csv --term "y = log(0)*U @ lift"
term at one element only | ^bemfit fit: wb\.csv:2: --term z = 1/\(rhat - 0\.475\): not finite at step 1 of 100 \(s = 0\), element 10 of 20 of the right wing | fit wb.csv --term "z = 1/(rhat - 0.475) @ drag"
term at a later step | ^bemfit fit: wb\.csv:[0-9]+: --term q = 1/\(s - 0\.5\): not finite at step 51 of 100 \(s = 0\.5\) | fit wb.csv --term "q = 1/(s - 0.5) @ drag"
wingbeat-level term | ^bemfit fit: wb\.csv:2: --term w = V/0: not finite for the wingbeat | fit wb.csv --term "w = V/0 @ wingbeat"
term in compare | --term x = U/0: not finite at step 1 | compare wb.csv --term "x = U/0 @ drag" --model base+x
TABLE

# ---- wing-shape problems are wing-file errors at their line and column ----
awk -F, 'NR == 5 { $2 = "1e200" } { print }' OFS=, wing.csv >wing_huge_chord.csv
awk -F, 'NR > 1 { $2 = "0" } { print }' OFS=, wing.csv >wing_zero_chord.csv
awk -F, 'NR == 7 { $3 = "-1e300" } { print }' OFS=, wing.csv >wing_huge_xle.csv
awk -F, 'NR == 1 { print "insect," $0; next } { print "E01," $0 }' wing.csv >wing_per_insect_zero.csv
awk -F, 'NR > 1 { print "E02," $1 ",0," $3 }' wing.csv >>wing_per_insect_zero.csv
check_table 1 --stdout-empty <<'TABLE'
wing: chord 1e200 | ^bemfit fit: wing_huge_chord\.csv:5:[0-9]+: column 'c_hat': expected a chord c/R in \[0, 10\] \(a fraction of the wing length\), got "1e200"$ | fit wb.csv --wing wing_huge_chord.csv
wing: chord 1e200 in sums | ^bemfit sums: wing_huge_chord\.csv:5:[0-9]+: column 'c_hat' | sums wb.csv --wing wing_huge_chord.csv
wing: chord 1e200 in predict | ^bemfit predict: wing_huge_chord\.csv:5:[0-9]+: column 'c_hat' | predict --hover --wing wing_huge_chord.csv
wing: every chord zero | ^bemfit fit: wing_zero_chord\.csv:[0-9]+: column 'c_hat': every chord of the shape ending here is 0: a wing without area has no blade-element forces$ | fit wb.csv --wing wing_zero_chord.csv
wing: one insect's chords zero | ^bemfit fit: wing_per_insect_zero\.csv:[0-9]+: column 'c_hat': every chord of the shape ending here is 0 | fit wb.csv --wing wing_per_insect_zero.csv
wing: leading edge -1e300 | ^bemfit fit: wing_huge_xle\.csv:7:[0-9]+: column 'xle_hat': expected a leading-edge offset x_LE/R in \[-10, 10\], got "-1e300"$ | fit wb.csv --wing wing_huge_xle.csv
TABLE

# ---- list-valued options: the option's name, its range and the hint ----
check_table 2 --stdout-empty --no-file x_noise.csv <<'TABLE'
--noise 1e308 | ^bemfit simulate: --noise: expected standard deviations in \[0, 1000\) mN, got '1e308,0\.1,0\.1'$ | simulate --noise 1e308,0.1,0.1 -o x_noise.csv
--noise negative | ^bemfit simulate: --noise: expected standard deviations in \[0, 1000\) mN, got '0\.1,-1,0\.1'$ | simulate --noise 0.1,-1,0.1 -o x_noise.csv
--noise in power | ^bemfit power: --noise: expected standard deviations | power --effect lev=0.1 --noise 1e308,0,0
--insect-coef-sd 1e308 | ^bemfit simulate: --insect-coef-sd: expected SPA,SD0, each in \[0, 1000\) \(e\.g\. 0\.1,0\), got '1e308,0'$ | simulate --insect-coef-sd 1e308,0 -o x_noise.csv
--insect-coef-sd negative | ^bemfit simulate: --insect-coef-sd: expected SPA,SD0, each in \[0, 1000\) | simulate --insect-coef-sd 0,-0.1 -o x_noise.csv
TABLE

# ---- predict --history: every error carries the file and line ----
awk -F, 'NR == 1 { for (k = 1; k <= NF; k++) if ($k == "rho_kgm3") c = k } NR == 3 { $c = "1e308" } { print }' \
    OFS=, wb.csv >hist_rho.csv
check_table 1 --stdout-empty <<'TABLE'
history: header only | ^bemfit predict: header_only\.csv:1: --history 1: no data rows after the header$ | predict --history 1 header_only.csv
history: beyond the table | ^bemfit predict: wb\.csv:25: --history 99: the table ends after 24 rows$ | predict --history 99 wb.csv
history: a sums table | ^bemfit predict: sums\.csv:1: a time history needs a wingbeat table, not a sums table | predict --history 1 sums.csv
history: --row beyond | ^bemfit predict: wb\.csv:25: --row 30: the table ends after 24 rows$ | predict --row 30 wb.csv
history: a force that is not finite | ^bemfit predict: hist_rho\.csv:3: .*not finite | predict --history 2 hist_rho.csv
TABLE

# ---- a header of 10^5 columns: linear, not quadratic (was 30-40 s) ----
if custom "10^5 columns: fit and sums, and a repeat at the end found" --accepted; then
    # printf, not string concatenation: awk copies a growing string each time.
    awk 'NR == 1 { printf "%s", $0; for (k = 1; k <= 100000; k++) printf ",extra_%d", k; print ""; next }
         { printf "%s", $0; for (k = 1; k <= 100000; k++) printf ",0"; print "" }' wb.csv >wide.csv
    awk 'NR == 1 { printf "%s", $0; for (k = 1; k < 100000; k++) printf ",x%d", k; print ",x7" }' wb.csv >wide_dup.csv
    t0=$(date +%s)
    ok=1 why=""
    timeout 20 "$BEMFIT" fit -q wide.csv >/dev/null 2>wide.err || { ok=0 why="fit: $(head -c 200 wide.err)"; }
    timeout 20 "$BEMFIT" sums wide.csv >/dev/null 2>wide.err || { ok=0 why="$why sums: $(head -c 200 wide.err)"; }
    timeout 20 "$BEMFIT" fit wide_dup.csv >/dev/null 2>wide.err
    grep -q "^bemfit fit: wide_dup\.csv:1:[0-9]*: column 'x7': duplicated column name$" wide.err ||
        { ok=0 why="$why duplicate: $(head -c 200 wide.err)"; }
    t1=$(date +%s)
    rm -f wide.csv wide_dup.csv
    [ "$ok" = 1 ] && pass || fail "10^5 columns ($((t1 - t0)) s)" "$why"
fi

# ---- progress on standard error when it is a file, silenced by -q ----
if custom "progress: stage and counter lines in a log file, none with -q" --accepted; then
    BEMFIT_PROGRESS_SECONDS=0 run_bemfit simulate --wingbeats 400 --seed 3 -o prog.csv 2>prog.err
    BEMFIT_PROGRESS_SECONDS=0 run_bemfit calibrate --reps 4 prog.csv >/dev/null 2>prog_cal.err
    BEMFIT_PROGRESS_SECONDS=0 run_bemfit power --effect lev=0.1 --wingbeats 200 --reps 2 >/dev/null 2>prog_pow.err
    BEMFIT_PROGRESS_SECONDS=0 run_bemfit calibrate -q --reps 4 prog.csv >/dev/null 2>prog_q.err
    BEMFIT_PROGRESS_SECONDS=0 run_bemfit power -q --effect lev=0.1 --wingbeats 200 --reps 2 >/dev/null 2>>prog_q.err
    BEMFIT_PROGRESS_SECONDS=0 run_bemfit simulate -q --wingbeats 400 --seed 3 -o prog.csv 2>>prog_q.err
    if ! grep -q '^bemfit simulate: simulating: [0-9]* of 400 wingbeats ([0-9]* s)$' prog.err; then
        fail "progress: simulate" "$(head -c 300 prog.err)"
    elif ! grep -q '^bemfit calibrate: fitting the replicas$' prog_cal.err ||
        ! grep -q '^bemfit calibrate: fitting the replicas: [0-9]* of 4 replicas' prog_cal.err ||
        ! grep -q '^bemfit calibrate: fitting the replicas: done in' prog_cal.err; then
        fail "progress: calibrate" "$(head -c 300 prog_cal.err)"
    elif ! grep -q '^bemfit power: simulating and fitting the data sets: [0-9]* of 2 data sets' prog_pow.err; then
        fail "progress: power" "$(head -c 300 prog_pow.err)"
    elif [ -s prog_q.err ]; then
        fail "progress: -q" "$(head -c 300 prog_q.err)"
    elif grep -q $'\r\|\033' prog.err prog_cal.err prog_pow.err; then
        fail "progress: terminal control characters in a log file"
    else
        pass
    fi
fi

# ---- a directory output that fails half-way leaves the old one untouched ----
# (staged in DIR.tmpXXXXXX beside DIR, moved in only when complete)
if custom "plot --svg DIR: a failure half-way leaves the old figures" --accepted; then
    rm -rf stage_figs stage_figs.tmp*
    run_bemfit plot wb.csv --svg stage_figs -q 2>/dev/null
    cp -r stage_figs stage_figs.orig
    rm stage_figs/individuals.svg stage_figs.orig/individuals.svg
    mkdir stage_figs/individuals.svg stage_figs.orig/individuals.svg
    run_bemfit plot wb.csv --chord 0.6 --svg stage_figs -q >/dev/null 2>stage.err
    rc=$?
    if [ "$rc" -ne 1 ] || ! grep -q "stage_figs/individuals\.svg: is a directory, expected an output file name" stage.err; then
        fail "plot --svg half-way" "exit $rc: $(head -c 300 stage.err)"
    elif ! diff -r stage_figs stage_figs.orig >/dev/null; then
        fail "plot --svg half-way" "the old figures changed: $(diff -rq stage_figs stage_figs.orig | head -3)"
    elif compgen -G 'stage_figs.tmp*' >/dev/null; then
        fail "plot --svg half-way" "the stage was left behind"
    else
        pass
    fi
fi
if custom "plot --svg DIR: a complete run replaces the figures; a new DIR appears whole" --accepted; then
    rm -rf stage_new stage_new.tmp*
    run_bemfit plot wb.csv --svg stage_new -q 2>/dev/null
    n_new=$(find stage_new -type f | wc -l)
    cp stage_new/fit.csv stage_fit_075.csv
    run_bemfit plot wb.csv --chord 0.6 --svg stage_new -q 2>/dev/null
    if [ "$n_new" -lt 10 ] || cmp -s stage_new/fit.csv stage_fit_075.csv || compgen -G 'stage_new.tmp*' >/dev/null; then
        fail "plot --svg complete" "$n_new files; fit.csv replaced: $(cmp -s stage_new/fit.csv stage_fit_075.csv && echo no || echo yes)"
    else
        pass
    fi
fi
if custom "diagnose --csv DIR: a failure half-way leaves the old tables" --accepted; then
    rm -rf stage_csv stage_csv.tmp*
    mkdir stage_csv
    echo old >stage_csv/screen.csv
    mkdir stage_csv/bins.csv
    run_bemfit diagnose wb.csv --csv stage_csv -q >/dev/null 2>stage.err
    rc=$?
    if [ "$rc" -ne 1 ] || [ "$(cat stage_csv/screen.csv)" != old ] || [ -e stage_csv/covariates.csv ] ||
        compgen -G 'stage_csv.tmp*' >/dev/null; then
        fail "diagnose --csv half-way" "exit $rc: $(head -c 300 stage.err); $(ls stage_csv)"
    else
        pass
    fi
fi
# diagnose reads its table twice; a table that gains or loses rows between
# the readings (a tracker still writing it) is an error naming it, not a
# screen of mismatched rows. The change is made once the first reading has
# said that it ended: the second one (about a second for these 2 400 rows)
# is still to come or under way, so a cut may also land mid-row, or find
# the file empty before it is written again; each is an error naming it.
for change in appended truncated; do
    if custom "diagnose: rows $change between the two readings"; then
        xawk -v c="$(col wingbeat)" 'NR == 1 { print; next } { r[NR] = $0 }
            END { for (k = 0; k < 5; k++) for (i = 2; i <= NR; i++) { $0 = r[i]; $c = $c + 10000 * k; print } }' \
            big.csv >grow.csv
        rm -f grow.fifo && mkfifo grow.fifo
        BEMFIT_PROGRESS_SECONDS=0 run_bemfit diagnose grow.csv >/dev/null 2>grow.fifo &
        pid=$!
        : >grow.err
        while IFS= read -r line; do
            printf '%s\n' "$line" >>grow.err
            case $line in
            *"reading wingbeats: done"*)
                if [ "$change" = appended ]; then tail -n 3 big.csv >>grow.csv
                else head -n 50 big.csv >grow.tmp && cat grow.tmp >grow.csv; fi ;;
            esac
        done <grow.fifo
        wait "$pid"
        rc=$?
        if [ "$rc" -eq 1 ] && grep -Eq '^bemfit diagnose: grow\.csv( changed while it was read$|:)' grow.err; then pass
        else fail "diagnose of a table $change between its readings" "exit $rc" "$(tail -c 300 grow.err)"; fi
        rm -f grow.fifo grow.tmp
    fi
done
