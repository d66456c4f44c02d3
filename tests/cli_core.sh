#!/usr/bin/env bash
# Command-line happy paths of issue 2: every command runs, gzip and plain input
# give identical results, stdin works, `sums` then `fit` equals a direct fit,
# the concatenation of sums files fits like the whole, --help and --version
# answer, a bad flag is a usage error (2) and a missing file a data error (1).
# Usage: cli_core.sh BEMFIT DATA_DIR
set -u
BEMFIT=$1
DATA=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
expect() { # expect CODE DESCRIPTION -- command...
    local want=$1 what=$2
    shift 3
    "$@" >"$tmp/out" 2>"$tmp/err"
    local got=$?
    if [ "$got" -eq "$want" ]; then ok; else bad "$what: exit $got, expected $want: $(head -c 300 "$tmp/err")"; fi
}
same() { # same FILE1 FILE2 DESCRIPTION
    if cmp -s "$1" "$2"; then ok; else bad "$3: $1 and $2 differ"; fi
}

W=(--wing "$DATA/golden_wing.csv")
WB=$DATA/golden_wingbeats.csv

expect 0 "fit" -- "$BEMFIT" fit "$WB" "${W[@]}"
grep -q "C_Pa" "$tmp/out" && ok || bad "fit summary lacks C_Pa"
"$BEMFIT" fit "$WB" "${W[@]}" --json >"$tmp/direct.json" || bad "fit --json"
gzip -c "$WB" >"$tmp/wb.csv.gz"
"$BEMFIT" fit "$tmp/wb.csv.gz" "${W[@]}" --json >"$tmp/gz.json" || bad "fit gzip"
same "$tmp/direct.json" "$tmp/gz.json" "gzip and plain input"
cp "$tmp/wb.csv.gz" "$tmp/wb_no_suffix"
"$BEMFIT" fit "$tmp/wb_no_suffix" "${W[@]}" --json >"$tmp/gz2.json" || bad "gzip without .gz name"
same "$tmp/direct.json" "$tmp/gz2.json" "gzip detected from content"
"$BEMFIT" fit - "${W[@]}" --json <"$WB" >"$tmp/stdin.json" || bad "fit from stdin"
same "$tmp/direct.json" "$tmp/stdin.json" "stdin input"
gzip -dc "$tmp/wb.csv.gz" | "$BEMFIT" fit - "${W[@]}" --json >"$tmp/pipe.json" || bad "fit from a pipe"
same "$tmp/direct.json" "$tmp/pipe.json" "piped input"

# sums, then fit the sums table: identical numbers (the source label differs).
"$BEMFIT" sums "$WB" "${W[@]}" >"$tmp/sums.csv" || bad "sums"
[ "$(grep -vc '^#' "$tmp/sums.csv")" -eq 25 ] && ok || bad "sums: expected 24 rows and a header"
"$BEMFIT" fit "$tmp/sums.csv" --json >"$tmp/fromsums.json" || bad "fit from sums"
grep -q '"source": "sums table"' "$tmp/fromsums.json" && ok || bad "sums table not detected"
sed 's/"source": "sums table"/"source": "wingbeat table"/' "$tmp/fromsums.json" >"$tmp/fromsums2.json"
same "$tmp/direct.json" "$tmp/fromsums2.json" "fit of sums equals direct fit"
# Batches: split the wingbeats in two, sum each, concatenate (one header kept).
head -n 14 "$WB" >"$tmp/a.csv"
{ head -n 2 "$WB" | tail -n 1; tail -n +15 "$WB"; } >"$tmp/b.csv"
"$BEMFIT" sums "$tmp/a.csv" "${W[@]}" >"$tmp/sa.csv" && "$BEMFIT" sums "$tmp/b.csv" "${W[@]}" >"$tmp/sb.csv" || bad "batch sums"
{ cat "$tmp/sa.csv"; grep -v '^#' "$tmp/sb.csv" | tail -n +2; } >"$tmp/cat1.csv"
"$BEMFIT" fit "$tmp/cat1.csv" --json | sed 's/"source": "sums table"/"source": "wingbeat table"/' >"$tmp/cat1.json"
same "$tmp/direct.json" "$tmp/cat1.json" "concatenated sums files (one header)"
cat "$tmp/sa.csv" "$tmp/sb.csv" >"$tmp/cat2.csv"
"$BEMFIT" fit "$tmp/cat2.csv" --json | sed 's/"source": "sums table"/"source": "wingbeat table"/' >"$tmp/cat2.json"
same "$tmp/direct.json" "$tmp/cat2.json" "cat of sums files with repeated headers"

# Residuals file: one row per wingbeat, residual = measured - model.
expect 0 "fit --residuals" -- "$BEMFIT" fit "$WB" "${W[@]}" --residuals "$tmp/res.csv"
[ "$(wc -l <"$tmp/res.csv")" -eq 25 ] && ok || bad "residuals: expected 25 lines"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) h[$i] = i; next }
    { d = $(h["measured_Z_mN"]) - $(h["model_Z_mN"]) - $(h["residual_Z_mN"]); if (d < 0) d = -d; if (d > 1e-12) bad = 1 }
    END { exit bad }' "$tmp/res.csv" && ok || bad "residual != measured - model"

# predict
expect 0 "predict --hover" -- "$BEMFIT" predict --hover
[ "$(wc -l <"$tmp/out")" -eq 101 ] && ok || bad "predict --hover: expected 100 steps and a header"
grep -q "of weight" "$tmp/err" && ok || bad "predict --hover: no summary on stderr"
expect 0 "predict --hover --summary" -- "$BEMFIT" predict --hover --summary --coef 2.7,0.15
grep -q "shares of the vertical force" "$tmp/out" && ok || bad "summary on stdout"
expect 0 "predict DATA" -- "$BEMFIT" predict "$WB" "${W[@]}" --coef 2.7,0.15
[ "$(wc -l <"$tmp/out")" -eq 25 ] && ok || bad "predict DATA: expected 25 lines"

# help, version, usage errors, missing files
expect 0 "--help" -- "$BEMFIT" --help
grep -q "Commands:" "$tmp/out" && ok || bad "--help lists no commands"
for c in fit sums predict; do
    expect 0 "help $c" -- "$BEMFIT" help "$c"
    expect 0 "$c --help" -- "$BEMFIT" "$c" --help
    grep -q "Usage: bemfit $c" "$tmp/out" && ok || bad "$c --help"
    expect 2 "$c bad flag" -- "$BEMFIT" "$c" --no-such-flag "$WB"
    grep -q "unknown option '--no-such-flag'" "$tmp/err" && ok || bad "$c: bad flag message"
done
expect 0 "--version" -- "$BEMFIT" --version
grep -Eq "^bemfit [0-9.]+ \(zlib [0-9.]+, LAPACK [0-9.]+\)" "$tmp/out" && ok || bad "--version format"
expect 2 "no command" -- "$BEMFIT"
expect 2 "unknown command" -- "$BEMFIT" frobnicate
expect 1 "missing file" -- "$BEMFIT" fit "$tmp/does-not-exist.csv"
grep -q "does-not-exist.csv" "$tmp/err" && ok || bad "missing file not named"
expect 2 "missing DATA" -- "$BEMFIT" fit

echo "cli_core: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
