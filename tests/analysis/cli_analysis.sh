#!/bin/sh
# The analysis commands end to end on synthetic data with a known truth:
#   cli_analysis.sh BEMFIT BEMFIT_SYNTH XMLCHECK
set -u
bemfit=$1
synth=$2
xmlcheck=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT INT TERM
pass=0
failed=0

ok() { pass=$((pass + 1)); }
bad() { failed=$((failed + 1)); echo "FAIL: $*" >&2; }
check() { # check DESCRIPTION COMMAND...
    what=$1
    shift
    if "$@"; then ok; else bad "$what"; fi
}
# expect CODE DESCRIPTION COMMAND...: exit status of COMMAND (output in $work/out, $work/err)
expect() {
    code=$1
    what=$2
    shift 2
    "$@" >"$work/out" 2>"$work/err"
    got=$?
    if [ "$got" -eq "$code" ]; then ok; else bad "$what: exit $got, expected $code"; sed 's/^/  | /' "$work/err" >&2; fi
}
# json_num KEY FILE: the first number after "KEY":
json_num() { sed -n "s/.*\"$1\": *\([-0-9.eE+]*\).*/\1/p" "$2" | head -n 1; }
near() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }

data=$work/data.csv
"$synth" "$data" --sequences 30 --chord 0.6 --noise 0.01 --seed 5 2>/dev/null || { echo "synth failed" >&2; exit 1; }
"$bemfit" sums "$data" -o "$work/sums.csv" || exit 1
small="--draws 2000"

for c in subsample ablate chordscan converge hover polar plot report; do
    expect 0 "$c --help" "$bemfit" "$c" --help
    check "$c --help is the usage" grep -q "^Usage: bemfit $c" "$work/out"
    expect 2 "$c with a bad option" "$bemfit" "$c" --no-such-option
    check "$c: bad option named" grep -q "no-such-option" "$work/err"
done

# subsample: deterministic for a seed, JSON, draws as CSV, figure.
expect 0 "subsample" "$bemfit" subsample "$data" $small --seed 3 --json --draws-out "$work/draws.csv" --svg "$work/fig"
cp "$work/out" "$work/s1.json"
expect 0 "subsample again" "$bemfit" subsample "$data" $small --seed 3 --json
check "subsample: same seed, same result" cmp -s "$work/out" "$work/s1.json"
check "subsample: draws file" test "$(wc -l <"$work/draws.csv")" -eq 2001
check "subsample: figure" "$xmlcheck" "$work/fig/subsample.svg" 2
expect 0 "subsample from stdin" sh -c "'$bemfit' subsample - $small --seed 3 --json < '$data'"
check "subsample: stdin gives the same" cmp -s "$work/out" "$work/s1.json"
# A sums table carries the instruments: its draws are those of the wingbeat
# table; without the instrument columns they are the OLS fit's.
expect 0 "subsample of a sums table" "$bemfit" subsample "$work/sums.csv" $small --seed 3 --json
check "subsample: sums table gives the same draws" cmp -s "$work/out" "$work/s1.json"
expect 0 "subsample by OLS" "$bemfit" subsample "$data" $small --seed 3 --json --estimator ols
cp "$work/out" "$work/s_ols.json"
check "subsample: OLS differs from ivqd (test cannot fail otherwise)" sh -c "! cmp -s '$work/s_ols.json' '$work/s1.json'"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i !~ /^I(Pa|D0)_/) keep[i] = 1 }
    { s = ""; for (i = 1; i <= NF; i++) if (i in keep) s = s (s == "" ? "" : ",") $i; print s }' \
    "$work/sums.csv" >"$work/sums_noiv.csv"
expect 0 "subsample of a sums table without instruments" "$bemfit" subsample "$work/sums_noiv.csv" $small --seed 3 --json -q
check "subsample: sums table without instruments gives the OLS draws" cmp -s "$work/out" "$work/s_ols.json"
expect 2 "subsample: fraction 0" "$bemfit" subsample "$data" --fraction 0

# chordscan: the truth's reference point (0.6) within 1 % of the chord.
expect 0 "chordscan" "$bemfit" chordscan "$data" --json --svg "$work/fig"
f=$(json_num chord "$work/out")
check "chordscan: optimum $f near the truth 0.6" near "$f" 0.6 0.01
check "chordscan: figure" "$xmlcheck" "$work/fig/chordscan.svg" 8
expect 0 "chordscan CSV" "$bemfit" chordscan "$data" -q
check "chordscan: 101 rows and a header" test "$(wc -l <"$work/out")" -eq 102
cp "$work/out" "$work/scan.csv"
expect 0 "chordscan from stdin" sh -c "'$bemfit' chordscan - -q < '$data'"
check "chordscan: stdin gives the same" cmp -s "$work/out" "$work/scan.csv"
expect 0 "chordscan on one thread" "$bemfit" chordscan "$data" -q --threads 1
check "chordscan: one thread gives the same" cmp -s "$work/out" "$work/scan.csv"
expect 0 "chordscan --no-refine" "$bemfit" chordscan "$data" -q --no-refine
check "chordscan --no-refine: the same scan" cmp -s "$work/out" "$work/scan.csv"
expect 0 "chordscan --no-refine --json" "$bemfit" chordscan "$data" --no-refine --json
check "chordscan --no-refine: optima to the step" grep -q '"tolerance": 0.01' "$work/out"
expect 1 "chordscan of a sums table" "$bemfit" chordscan "$work/sums.csv"
check "chordscan: says why" grep -q "carries no kinematics" "$work/err"

# ablate: every row, the kinematic ones unavailable for a sums table.
expect 0 "ablate" "$bemfit" ablate "$data" $small --chord-opt 0.6 --json --svg "$work/fig"
check "ablate: six rows" test "$(grep -c '"model"' "$work/out")" -eq 6
check "ablate: figure" "$xmlcheck" "$work/fig/ablation.svg" 1
expect 0 "ablate a sums table" "$bemfit" ablate "$work/sums.csv" $small
check "ablate: unavailable rows named" grep -q "needs the kinematics" "$work/out"

# converge, hover, polar on the built-in hovering wingbeat.
expect 0 "converge" "$bemfit" converge --element-counts 5,20,100 --step-counts 50,100,400 --svg "$work/fig"
check "converge: 6 rows and a header" test "$(wc -l <"$work/out")" -eq 7
check "converge: figure" "$xmlcheck" "$work/fig/convergence.svg" 4
expect 0 "hover" "$bemfit" hover --span "$work/span.csv" --svg "$work/fig"
check "hover: 100 steps and a header" test "$(wc -l <"$work/out")" -eq 101
check "hover: 80 spanwise rows and a header" test "$(wc -l <"$work/span.csv")" -eq 81
check "hover: summary" grep -q "shares of the vertical force" "$work/err"
check "hover: figure" "$xmlcheck" "$work/fig/hover.svg" 44
check "span: figure" "$xmlcheck" "$work/fig/span.svg" 16
check "span arrows: figure" "$xmlcheck" "$work/fig/span-arrows.svg" 20
expect 0 "hover fitted to data" "$bemfit" hover "$data" $small -q
expect 0 "polar" "$bemfit" polar --svg "$work/fig"
check "polar: 91 angles and a header" test "$(wc -l <"$work/out")" -eq 92
check "polar: C_L(45) = C_Pa/2" grep -q "^45,1.35" "$work/out"
check "polar: double-angle form" grep -q "C_L = 1.3500 sin 2a" "$work/err"
check "polar: figure" "$xmlcheck" "$work/fig/polar.svg" 6
check "direction: figure" "$xmlcheck" "$work/fig/direction.svg" 2

# plot: the data figures; without kinematics a note instead of two of them.
expect 0 "plot" "$bemfit" plot "$data" --svg "$work/plot"
for f in forces:6 individuals:6 kinematics:8 fit:6 sequence:9; do
    check "plot: ${f%%:*}" "$xmlcheck" "$work/plot/${f%%:*}.svg" "${f##*:}"
    check "plot: ${f%%:*}.csv" grep -q "^panel,panel_title,series,kind,x,x2,y,y_lo,y_hi,z" "$work/plot/${f%%:*}.csv"
done
expect 0 "plot a sums table" "$bemfit" plot "$work/sums.csv" --svg "$work/plot2"
check "plot: sums table noted" grep -q "carries no kinematics" "$work/err"
check "plot: no individuals without kinematics" test ! -e "$work/plot2/individuals.svg"
check "plot: no kinematics density without kinematics" test ! -e "$work/plot2/kinematics.svg"
check "plot: forces without acceleration" "$xmlcheck" "$work/plot2/forces.svg" 3
expect 1 "plot: unknown sequence" "$bemfit" plot "$data" --svg "$work/plot3" --sequence nope

echo "cli_analysis: $pass passed, $failed failed"
[ "$failed" -eq 0 ]
