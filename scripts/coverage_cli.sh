#!/bin/sh
# The coverage table of issue 12 through the command line: for each seed,
# `bemfit simulate` then `bemfit fit --json`, which carries the headline
# (ivqd) and the OLS record (bitwise --estimator ols); one TSV line per set.
#
#   scripts/coverage_cli.sh BEMFIT NAME SETS WINGBEATS SEQUENCES AR [SEED0] > NAME.tsv
#   scripts/coverage_cli.sh --summary NAME.tsv ...
#
# Columns: name seed, then per estimator (ivqd, ols): C_Pa, its clustered
# s.e., its interval, C_D0, the s.e. of the unconstrained C_D0, its
# interval, constrained. The summary prints coverage (the reported interval;
# for ols also the old rule: estimate +- 1.96 s.e., no interval at the bound)
# and the mean bias in s.e. (truth 2.70, 0.15).
set -eu
if [ "$1" = "--summary" ]; then
    shift
    exec python3 - "$@" <<'PY'
import sys
rows = {}
for f in sys.argv[1:]:
    for line in open(f):
        p = line.split()
        if len(p) < 10: continue
        rows.setdefault(p[0], []).append(p)
for name, rs in rows.items():
    n = len(rs)
    for k, est in enumerate(("ivqd", "ols")):
        o = 2 + k * 9
        v = [[float(x) for x in r[o:o + 9]] for r in rs]
        cpa = sum(r[2] <= 2.7 <= r[3] for r in v)
        cd0 = sum(r[6] <= 0.15 <= r[7] for r in v)
        old = sum((not r[8]) and abs(r[4] - 0.15) <= 1.96 * r[5] for r in v)
        old_pa = sum(abs(r[0] - 2.7) <= 1.96 * r[1] for r in v)
        b0 = sum(r[0] - 2.7 for r in v) / n; s0 = sum(r[1] for r in v) / n
        b1 = sum(r[4] - 0.15 for r in v) / n; s1 = sum(r[5] for r in v) / n
        bound = sum(r[8] for r in v)
        extra = "" if k == 0 else f"; old rule C_Pa {100*old_pa/n:.0f} %, C_D0 {100*old/n:.0f} %"
        print(f"{name}\t{est}\t{n} sets\tC_Pa cov {100*cpa/n:.1f} %\tC_D0 cov {100*cd0/n:.1f} %"
              f"\tbias C_Pa {b0:+.4f} ({b0/s0:+.2f} s.e.)\tbias C_D0 {b1:+.4f} ({b1/s1:+.2f} s.e.)"
              f"\tat bound {bound:.0f}{extra}")
PY
fi
bemfit=$1 name=$2 sets=$3 nwb=$4 nseq=$5 ar=$6 seed0=${7:-1}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
seed=$seed0
while [ "$seed" -lt $((seed0 + sets)) ]; do
    "$bemfit" simulate -q --seed "$seed" --wingbeats "$nwb" --sequences "$nseq" \
        --noise-ar "$ar" -o "$tmp/d.csv"
    "$bemfit" fit -q --json "$tmp/d.csv" >"$tmp/f.json"
    python3 - "$name" "$seed" "$tmp/f.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[3]))
def row(o):
    p, d = o["coefficients"]["C_Pa"], o["coefficients"]["C_D0"]
    return [p["value"], p["se"], p["ci_low"], p["ci_high"], d["value"],
            d["se_unconstrained"], d["ci_low"], d["ci_high"], int(d["at_bound"])]
print(sys.argv[1], sys.argv[2], *row(j), *row(j["ols"]), sep="\t")
PY
    seed=$((seed + 1))
done
