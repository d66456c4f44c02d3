#!/usr/bin/env bash
# Honesty of a term coefficient's s.e. and test (docs/statistics.md §4,
# "Term coefficients"): `bemfit power` over many simulated sets, per
# condition the mean estimate against the truth (bias, and its t over the
# sets), the sd of the estimates against the mean clustered s.e. and the
# rejection rate at the 5 % level (at strength 0, the false-positive rate).
# About 1.1 s per set of 2 000 wingbeats and 3.3 s per set of 8 000 on 2
# cores: the default conditions take about 20 minutes.
#
# Usage: scripts/term_study.sh [BEMFIT] [OUT_DIR]
#   BEMFIT   default build/bemfit;  OUT_DIR default term_study (JSON per condition)
# Each condition is a line "EFFECT=STRENGTH WINGBEATS NOISE_AR REPS".
set -euo pipefail
bemfit=${1:-build/bemfit}
out=${2:-term_study}
mkdir -p "$out"
conditions=(
    "lev=0.5 2000 0 200"
    "lev=0.5 2000 0.5 200"
    "lev=0 2000 0 200"
    "lev=0 8000 0 80"
)
printf '%-8s %9s %4s %5s %9s %9s %9s %7s %8s %9s\n' effect wingbeats ar sets mean sd mean_se sd/se bias_t rejected
for c in "${conditions[@]}"; do
    read -r effect n ar reps <<<"$c"
    json=$out/${effect/=/_}_n${n}_ar${ar}.json
    "$bemfit" power --effect "$effect" --wingbeats "$n" --noise-ar "$ar" --reps "$reps" --json -q >"$json"
    python3 - "$json" "$effect" "$n" "$ar" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
name = sys.argv[2].split('=')[0]
c, r = d['coefficients'][name], d['replicas']
t = (c['mean'] - c['truth']) / (c['sd'] / r ** 0.5)
print('%-8s %9s %4s %5d %9.4f %9.4f %9.4f %7.3f %8.2f %4d/%-4d' % (
    sys.argv[2], sys.argv[3], sys.argv[4], r, c['mean'], c['sd'], c['mean_se'],
    c['sd'] / c['mean_se'], t, d['detected'], r))
EOF
done
