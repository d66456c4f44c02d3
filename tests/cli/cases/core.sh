# shellcheck shell=bash
# Happy paths of the command line: every input route gives the same fit
# (plain, gzip with and without a .gz name, standard input, a pipe), `sums`
# then `fit` equals a direct fit, concatenated sums files fit like the whole,
# the residuals file is measured - model, predict runs, and --help,
# --version and usage errors answer as documented.

W=(--wing wing.csv)
check "fit" 0 "" --stdout-regex "C_Pa" -- fit wb.csv "${W[@]}"
run_bemfit fit wb.csv "${W[@]}" --json >direct.json 2>/dev/null
cp wb.csv.gz wb_no_suffix
check "gzip and plain input" 0 "" --stdout-same direct.json -- fit wb.csv.gz "${W[@]}" --json
check "gzip detected from content" 0 "" --stdout-same direct.json -- fit wb_no_suffix "${W[@]}" --json
check "stdin input" 0 "" --stdin wb.csv --stdout-same direct.json -- fit - "${W[@]}" --json
if custom "piped input" --accepted; then
    if gzip -dc wb.csv.gz | run_bemfit fit - "${W[@]}" --json 2>/dev/null | cmp -s - direct.json; then
        pass
    else
        fail "piped input: gzip -dc | bemfit fit - differs from the direct fit"
    fi
fi

# sums, then fit the sums table: identical numbers (the source label differs).
as_wingbeat_fit() { sed 's/"source": "sums table"/"source": "wingbeat table"/'; }
run_bemfit sums wb.csv "${W[@]}" >core_sums.csv 2>/dev/null
if custom "sums: a header and 24 rows" --accepted; then
    n=$(grep -vc '^#' core_sums.csv)
    [ "$n" -eq 25 ] && pass || fail "sums: $n lines, expected a header and 24 rows"
fi
check "sums table detected" 0 "" --stdout-regex '"source": "sums table"' -- fit core_sums.csv --json
if custom "fit of sums equals direct fit" --accepted; then
    run_bemfit fit core_sums.csv --json 2>/dev/null | as_wingbeat_fit | cmp -s - direct.json &&
        pass || fail "fit of the sums table differs from the direct fit"
fi
# Batches: split the wingbeats in two, sum each, concatenate.
head -n 13 wb.csv >half_a.csv
{ head -n 1 wb.csv; tail -n +14 wb.csv; } >half_b.csv
run_bemfit sums half_a.csv "${W[@]}" >sums_a.csv 2>/dev/null
run_bemfit sums half_b.csv "${W[@]}" >sums_b.csv 2>/dev/null
{ cat sums_a.csv; grep -v '^#' sums_b.csv | tail -n +2; } >cat_one_header.csv
cat sums_a.csv sums_b.csv >cat_two_headers.csv
for f in cat_one_header cat_two_headers; do
    if custom "concatenated sums files: $f" --accepted; then
        run_bemfit fit $f.csv --json 2>/dev/null | as_wingbeat_fit | cmp -s - direct.json &&
            pass || fail "concatenated sums files ($f) fit differently from the whole"
    fi
done

# Residuals file: one row per wingbeat, residual = measured - model.
check "fit --residuals" 0 "" --stdout-regex "C_Pa" -- fit wb.csv "${W[@]}" --residuals res.csv
if custom "residual = measured - model" --accepted; then
    lines=$(wc -l <res.csv)
    if [ "$lines" -ne 25 ]; then
        fail "residuals: $lines lines, expected 25"
    elif xawk 'NR == 1 { for (i = 1; i <= NF; i++) h[$i] = i; next }
        { d = $(h["measured_Z_mN"]) - $(h["model_Z_mN"]) - $(h["residual_Z_mN"])
          if (d < 0) d = -d; if (d > 1e-12) bad = 1 }
        END { exit bad }' res.csv; then
        pass
    else
        fail "residuals: residual_Z_mN != measured_Z_mN - model_Z_mN"
    fi
fi

# predict: the hover history (100 steps and a header) with its summary on
# standard error, the summary alone on standard output, per-wingbeat forces.
check "predict --hover" 0 "of weight" --accepted --stdout-regex '^[-0-9]' -- predict --hover
if custom "predict --hover: 100 steps" --accepted; then
    n=$(run_bemfit predict --hover 2>/dev/null | wc -l)
    [ "$n" -eq 101 ] && pass || fail "predict --hover: $n lines, expected a header and 100 steps"
fi
check "predict --hover --summary" 0 "" --stdout-regex "shares of the vertical force" \
    -- predict --hover --summary --coef 2.7,0.15
if custom "predict DATA: one row per wingbeat" --accepted; then
    n=$(run_bemfit predict wb.csv "${W[@]}" --coef 2.7,0.15 2>/dev/null | wc -l)
    [ "$n" -eq 25 ] && pass || fail "predict DATA: $n lines, expected 25"
fi

# help, version, usage errors, missing files.
check "--help" 0 "" --stdout-regex "Commands:" -- --help
for c in fit sums predict; do
    check "help $c" 0 "" --stdout-regex "Usage: bemfit $c" -- help "$c"
    check "$c --help" 0 "" --stdout-regex "Usage: bemfit $c" -- "$c" --help
    check "$c: bad flag" 2 "unknown option '--no-such-flag'" -- "$c" --no-such-flag wb.csv
done
check "--version" 0 "" --stdout-regex "^bemfit [0-9.]+ \(zlib [0-9.]+, LAPACK [0-9.]+\)" -- --version
if custom "no command: usage on standard error, exit 2" --accepted; then
    run_bemfit >out 2>err
    rc=$?
    [ "$rc" -eq 2 ] && [ ! -s out ] && grep -q '^Usage: bemfit COMMAND' err && pass ||
        fail "no command: exit $rc, expected 2 with the usage on standard error"
fi
check "unknown command" 2 "frobnicate" -- frobnicate
check "missing file" 1 "does-not-exist.csv" --stdout-empty -- fit does-not-exist.csv
check "missing DATA" 2 "." -- fit
