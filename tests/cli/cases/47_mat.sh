# shellcheck shell=bash
# MATLAB MAT-files wherever a table is read (issue 14, item 6): v5, v5
# compressed (MATLAB v7) and v7.3 (HDF5), text as cell arrays or char
# matrices, give the same output as the CSV they were written from; bad
# MAT-files are one located message.

CSV2MAT=$(dirname "$BEMFIT")/tests/csv2mat
if [ ! -x "$CSV2MAT" ]; then
    skip "MAT-files" "no $CSV2MAT"
else
    head -n 41 wb.csv >mat_src.csv
    for v in v5 v5z v73; do
        "$CSV2MAT" mat_src.csv "mat_$v.mat" "$v" || fail "csv2mat $v"
    done
    "$CSV2MAT" mat_src.csv mat_v73c.mat v73 char || fail "csv2mat v73 char"
    "$CSV2MAT" mat_src.csv mat_short.mat v5 short || fail "csv2mat short"
    "$CSV2MAT" wing.csv mat_wing.mat v5 || fail "csv2mat wing"
    for v in v5 v5z; do
        "$CSV2MAT" mat_src.csv "mat_struct_$v.mat" "$v" struct || fail "csv2mat struct $v"
        "$CSV2MAT" mat_src.csv "mat_sparse_$v.mat" "$v" sparse || fail "csv2mat sparse $v"
    done
    run_bemfit fit -q --json mat_src.csv >mat_fit.json 2>/dev/null
    run_bemfit sums -q wb.csv --wing wing.csv >mat_sums.csv 2>/dev/null
    for v in v5 v5z v73 v73c; do
        check "MAT-file $v: fit as the CSV" 0 "" --accepted --stdout-same mat_fit.json \
            -- fit -q --json "mat_$v.mat"
    done
    if custom "MAT-file wing shape: the same sums" --accepted; then
        run_bemfit sums -q wb.csv --wing mat_wing.mat >mat_sums2.csv 2>/dev/null &&
            cmp -s mat_sums.csv mat_sums2.csv && pass ||
            fail "sums with the wing shape as a MAT-file differ"
    fi
    if custom "MAT-file frames: harmonics as from the CSV" --accepted; then
        if run_bemfit simulate --wingbeats 60 --seed 2 -q -o mat_sim.csv --frames mat_frames.csv &&
            "$CSV2MAT" mat_frames.csv mat_frames.mat v73 char &&
            run_bemfit harmonics -q mat_frames.csv --wingbeats mat_sim.csv -o mat_h1.csv &&
            run_bemfit harmonics -q mat_frames.mat --wingbeats mat_sim.csv -o mat_h2.csv &&
            cmp -s mat_h1.csv mat_h2.csv; then
            pass
        else
            fail "harmonics of a v7.3 MAT-file differ from those of its CSV"
        fi
    fi
    head -c 3000 mat_v5.mat >mat_trunc.mat
    { printf 'MATLAB 5.0 MAT-file, not really%95s' ''; printf 'IM'; echo 'garbage'; } >mat_garbage.mat
    # The first variable (a cell of ids, named insect): its name's byte
    # count at byte 172, its first dimension at 160. libmatio would
    # allocate and fill what either declares (2 GB).
    cp mat_v5.mat mat_name.mat && cp mat_v5.mat mat_dims.mat
    printf '\377\377\377\177' | dd of=mat_name.mat bs=1 seek=172 conv=notrunc status=none
    printf '\377\377\377\177' | dd of=mat_dims.mat bs=1 seek=160 conv=notrunc status=none
    # A variable of 0 bytes before the first: libmatio reads the flags,
    # dimensions and name of the empty one from whatever follows it (a
    # fuzzer's file had it take 2^34 cells from a later element's data).
    { head -c 128 mat_v5.mat; printf '\016\000\000\000\000\000\000\000'; tail -c +129 mat_v5.mat; } >mat_empty.mat
    # The first variable made a function handle (class 16, its flags' low
    # byte at 144) of 2^31 - 1 elements: libmatio would allocate a pointer
    # for each before it reads them, and leaks what it reads.
    cp mat_dims.mat mat_func.mat
    printf '\020' | dd of=mat_func.mat bs=1 seek=144 conv=notrunc status=none
    # A sparse 1 x 1 'big' whose row indices are text (miUTF8): libmatio
    # would read the column starts from inside them.
    { head -c 128 mat_v5.mat
      printf '\016\0\0\0\120\0\0\0' # miMATRIX, 80 bytes
      printf '\006\0\0\0\010\0\0\0\005\0\0\0\0\0\0\0' # flags: sparse
      printf '\005\0\0\0\010\0\0\0\001\0\0\0\001\0\0\0' # dimensions 1 x 1
      printf '\001\0\003\0big\0' # the name, a small element
      printf '\020\0\0\0\010\0\0\0\0\0\0\0\0\0\0\0' # row indices: miUTF8
      printf '\005\0\0\0\010\0\0\0\0\0\0\0\0\0\0\0' # column starts
      printf '\011\0\0\0\0\0\0\0'; } >mat_sparse_text.mat # no values
    check_table 1 --stdout-empty <<'EOF'
MAT-file: a struct, past the structure check | ^bemfit fit: mat_struct_v5\.mat: variable 'meta': a struct, expected a vector$ | fit mat_struct_v5.mat
MAT-file: a compressed struct | ^bemfit fit: mat_struct_v5z\.mat: variable 'meta': a struct, expected a vector$ | fit mat_struct_v5z.mat
MAT-file: sparse, 2^20 rows in a few bytes | ^bemfit fit: mat_sparse_v5\.mat: variable 'big': sparse, expected a full vector$ | fit mat_sparse_v5.mat
MAT-file: compressed sparse | ^bemfit fit: mat_sparse_v5z\.mat: variable 'big': sparse, expected a full vector$ | fit mat_sparse_v5z.mat
MAT-file: a name longer than its variable | ^bemfit fit: mat_name\.mat: variable 1 \(at byte 128\): an element declares more bytes than its variable holds \(a damaged or truncated MAT-file\)$ | fit mat_name.mat
MAT-file: a dimension larger than its variable | ^bemfit fit: mat_dims\.mat: variable 1 \(at byte 128\): a dimension larger than its array's bytes \(a damaged or truncated MAT-file\)$ | fit mat_dims.mat
MAT-file: a function handle, refused before libmatio reads it | ^bemfit fit: mat_func\.mat: variable 1 \('insect', at byte 128\): a function handle, not numbers or text$ | fit mat_func.mat
MAT-file: sparse with text indices | ^bemfit fit: mat_sparse_text\.mat: variable 1 \('big', at byte 128\): a sparse array whose indices are not 32-bit integers \(a damaged or truncated MAT-file\)$ | fit mat_sparse_text.mat
MAT-file: a variable of 0 bytes | ^bemfit fit: mat_empty\.mat: variable 1 \(at byte 128\): a variable of 0 bytes \(no flags, dimensions or name\) \(a damaged or truncated MAT-file\)$ | fit mat_empty.mat
MAT-file: unequal lengths | ^bemfit fit: mat_short\.mat: variable 'omegarL_p3' has [0-9]+ elements, others [0-9]+; expected columns of equal length | fit mat_short.mat
MAT-file: truncated | ^bemfit fit: mat_trunc\.mat: (variable|missing required column) | fit mat_trunc.mat
MAT-file: a header and garbage | ^bemfit fit: mat_garbage\.mat: a MAT-file header, but not a MAT-file libmatio can read \(damaged or truncated\?\)$ | fit mat_garbage.mat
EOF
    check "MAT-file: on standard input" 1 "^bemfit fit: <stdin>: a MAT-file, which is read from a named file only" \
        --stdin mat_v5.mat --stdout-empty -- fit -
fi
