#!/bin/sh
# bemfit simulate and bemfit power through the command line (issue 3):
# the written table carries the truth exactly, outputs are reproducible and
# atomic, gzip works, the true reference point gives the lowest MSE, and
# bad options are usage errors.
# Usage: cli_simulate.sh BEMFIT
set -u
BEMFIT=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
cd "$DIR" || exit 1
pass=0
failed=0
ok() { pass=$((pass + 1)); }
bad() { failed=$((failed + 1)); echo "FAIL: $*" >&2; }
# json_num FILE KEY: the number after "KEY": in a bemfit JSON object.
json_num() { sed -n "s/^ *\"$2\": \([-0-9.eE+]*\),*$/\1/p" "$1" | head -n 1; }
# within A B TOL: |A - B| <= TOL
within() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }

# Noise-free: the fit recovers the truth to 1e-8 with MSE ~ 0.
if "$BEMFIT" simulate --wingbeats 600 --noise 0,0,0 --seed 4 -q -o nf.csv &&
   "$BEMFIT" fit -q --json nf.csv > nf.json; then
    cpa=$(json_num nf.json C_Pa); cd0=$(json_num nf.json C_D0); mse=$(json_num nf.json MSE_mN2)
    within "$cpa" 2.70 1e-8 && within "$cd0" 0.15 1e-8 && within "$mse" 0 1e-20 && ok ||
        bad "noise-free fit: C_Pa $cpa, C_D0 $cd0, MSE $mse"
else
    bad "noise-free simulate | fit"
fi

# Same seed, same bytes, on any thread count; gzip holds the same table;
# --truth is JSON with the parameters and one entry per wingbeat.
"$BEMFIT" simulate --wingbeats 900 --seed 9 --threads 1 -q -o a.csv --truth a.json &&
    "$BEMFIT" simulate --wingbeats 900 --seed 9 --threads 2 -q -o b.csv.gz --truth b.json &&
    "$BEMFIT" simulate --wingbeats 900 --seed 9 --threads 2 -q > c.csv || bad "simulate runs"
gzip -dc b.csv.gz > b.csv 2> /dev/null || bad "b.csv.gz is not gzip"
cmp -s a.csv b.csv && cmp -s a.csv c.csv && cmp -s a.json b.json && ok ||
    bad "the same seed gives different output"
[ "$(grep -c '"F_true_mN"' a.json)" -eq 900 ] && grep -q '"seed": 9,' a.json && ok ||
    bad "truth file: wingbeat entries or seed missing"
"$BEMFIT" simulate --wingbeats 900 --seed 10 -q -o d.csv && ! cmp -s a.csv d.csv && ok ||
    bad "seeds 9 and 10 give the same table"
[ -z "$(ls ./*.tmp* 2> /dev/null)" ] && ok || bad "temporary files left behind"
"$BEMFIT" fit -q b.csv.gz > /dev/null && ok || bad "fit reads the gzip table"

# The true reference point gives the lowest MSE of a few.
if "$BEMFIT" simulate --wingbeats 900 --seed 2 --chord 0.6 -q -o ch.csv; then
    best=""
    best_mse=""
    for f in 0.45 0.6 0.75 0.9; do
        m=$("$BEMFIT" fit -q --json --chord $f ch.csv | sed -n 's/^ *"MSE_mN2": \([-0-9.eE+]*\),*$/\1/p')
        if [ -z "$best_mse" ] || awk -v a="$m" -v b="$best_mse" 'BEGIN { exit !(a < b) }'; then
            best=$f
            best_mse=$m
        fi
    done
    [ "$best" = 0.6 ] && ok || bad "truth chord 0.6: lowest MSE at $best"
else
    bad "simulate --chord"
fi

# --stats reports the realism statistics and the base fit.
"$BEMFIT" simulate --wingbeats 600 -q -o s.csv --stats > stats.txt &&
    grep -q 'R^2 x_b' stats.txt && grep -q 'frequency variance between insects' stats.txt && ok ||
    bad "--stats"

# A small power analysis runs and reports.
"$BEMFIT" power --effect lev=1 --wingbeats 600 --reps 2 -q > power.txt &&
    grep -q '^  power ' power.txt && grep -q 'detectable at 80 % power' power.txt && ok ||
    bad "power"
"$BEMFIT" power --effect bodydrag=0 --wingbeats 600 --reps 1 -q --json | grep -q '"power":' && ok ||
    bad "power --json"

# Usage errors exit 2 and leave no output.
for args in "--effect nope=1" "--effect lev=x" "--noise 1,2" "--noise-ar 1" "--wingbeats 10 --sequences 6" \
            "--kin-noise -1" "--coef 2.7" "--bogus"; do
    # shellcheck disable=SC2086
    "$BEMFIT" simulate $args -o never.csv 2> err.txt
    rc=$?
    [ $rc -eq 2 ] && [ ! -e never.csv ] && grep -q "Try 'bemfit simulate --help'" err.txt && ok ||
        bad "simulate $args: exit $rc"
done
"$BEMFIT" power --wingbeats 600 2> /dev/null
[ $? -eq 2 ] && ok || bad "power without --effect"

echo "cli_simulate: $pass passed, $failed failed"
[ "$failed" -eq 0 ]
