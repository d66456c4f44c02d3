# shellcheck shell=bash
# Sums tables, as `bemfit sums` writes them and `bemfit fit` reads them back.

check "sums table round trip" 0 "" --accepted --stdout-regex '"source": "sums table"' -- fit --json sums.csv
check_table 1 --stdout-empty <<'EOF'
sums table: missing column | ^bemfit fit: sums_missing\.csv:1: sums table: missing required column 'SPa_R_Y'$ | fit sums_missing.csv
sums table: bad Fmeas_source | ^bemfit fit: sums_bad_source\.csv:3:[0-9]+: column 'Fmeas_source': expected "acc" or "file", got "measured"$ | fit sums_bad_source.csv
sums table: nan | ^bemfit fit: sums_nan\.csv:4:[0-9]+: column 'SPa_L_Y': expected a number, got "nan"$ | fit sums_nan.csv
EOF
check "sums tables concatenated" 0 "" --accepted -- fit sums_concatenated.csv
check "sums table without instruments: OLS, and says so" 0 \
    "^bemfit fit: warning: the data carry no instruments" --accepted \
    --stdout-regex '"estimator": "ols"' -- fit --json sums_noiv.csv
check "sums table with 11 instrument columns" 1 \
    "^bemfit fit: sums_iv_partial\.csv:1: sums table: instrument column 'ID0_L_Z' missing \(give all 12 or none\)$" \
    --stdout-empty -- fit sums_iv_partial.csv

# Batch safety: `cat a.csv b.csv | bemfit ...` works for every table kind
# (the repeated header is skipped), and sums made with other model options
# refuse to mix, naming the option on both sides.
check "wingbeat tables concatenated" 0 "" --accepted --stdout-regex '48 wingbeats' -- fit wb_concatenated.csv
check "wingbeat tables concatenated on stdin" 0 "" --accepted --stdin wb_concatenated.csv \
    --stdout-regex '48 wingbeats' -- fit -
check "wing table with its header again" 0 "" --accepted --stdout-same ref_wing_sums.csv -- sums --wing wing_header_again.csv wb.csv
check_table 1 --stdout-empty <<'EOF'
sums with another chord | ^bemfit fit: sums_mixed_chord\.csv:[0-9]+: made with other options than the rows before it: 'chord=0\.5' here, 'chord=0\.75' at line 2; | fit sums_mixed_chord.csv
sums with --flat-plate | ^bemfit fit: sums_mixed_flat\.csv:[0-9]+: made with other options than the rows before it: 'flat_plate=1' here, 'flat_plate=0' at line 2; | fit sums_mixed_flat.csv
EOF
check "sums of a sums table" 1 "^bemfit sums: sums\.csv: this is already a sums table" \
    --stdout-empty -- sums sums.csv
check "history of a sums table" 1 "^bemfit predict: sums\.csv:1: a time history needs a wingbeat table" \
    --stdout-empty -- predict --history 1 sums.csv

# The sums output is a plain CSV (issue 16): no comment line, a rectangular
# table that Python's csv module reads with every sums cell a number, and the
# options it was made with in its made_with column.
if custom "sums output is a plain CSV for csv.reader" --accepted; then
    if msg=$(python3 - sums.csv <<'PY' 2>&1
import csv, sys
rows = list(csv.reader(open(sys.argv[1], newline='')))
head, body = rows[0], rows[1:]
assert head[:3] == ['insect', 'sequence', 'wingbeat'], head[:3]
assert body and all(len(r) == len(head) for r in body), 'ragged rows'
made = head.index('made_with')
for r in body:
    assert r[made].startswith('bemfit ') and ' chord=0.75 ' in r[made], r[made]
    for k in range(3, made):
        if head[k] != 'Fmeas_source':
            float(r[k])
PY
    ); then pass; else fail "sums output is a plain CSV for csv.reader" "$msg"; fi
fi

# More rows than one batch of `sums` (1024 rows and their frozen copies):
# the instruments stay with their rows, so the sums table fits bitwise as
# the wingbeat table does.
# The batches are of rows, so a coarse engine (16 steps, 4 elements) in all
# three commands tests the same thing at a twentieth of the engine's work
# (the sanitizer suite's time limit).
if custom "sums over several batches fit as the wingbeat table" --accepted; then
    coarse=(--steps 16 --elements 4)
    run_bemfit simulate --wingbeats 2500 --seed 4 -q "${coarse[@]}" -o sums_batches_wb.csv &&
        run_bemfit sums sums_batches_wb.csv -q "${coarse[@]}" -o sums_batches.csv &&
        run_bemfit fit sums_batches_wb.csv --json -q "${coarse[@]}" | grep -v '"source"' >sums_batches_direct.json &&
        run_bemfit fit sums_batches.csv --json -q "${coarse[@]}" | grep -v '"source"' >sums_batches_fit.json &&
        cmp -s sums_batches_direct.json sums_batches_fit.json &&
        grep -q '"estimator": "ivqd"' sums_batches_fit.json &&
        pass || fail "a sums table of 2 500 rows fits differently from its wingbeat table"
fi
