#!/usr/bin/env bash
# The round trip of docs/analyses.md ("Tracked frames"): a simulated table
# (seed 5, 2 000 wingbeats, 64 sequences, 3 insects) sampled at 20 frames a
# wingbeat with tracking noise SD deg on every angle, turned back into a
# wingbeat table by `bemfit harmonics` at the known boundaries under each
# wing basis, and fitted; each fit against the table's own, in units of the
# table fit's clustered s.e.
# With SEGMENT=1 the wingbeats are found by segmentation instead (each then
# straddles two simulated ones a little).
# Usage: [SEGMENT=1] scripts/frames_roundtrip.sh [BEMFIT] [SD...]   (default SD: 0 0.25 0.5 1)
set -euo pipefail
bemfit=${1:-./build/bemfit}
shift || true
noises=${*:-0 0.25 0.5 1}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
coef() { # FILE: C_Pa C_D0 se_C_Pa se_C_D0 of its fit
    "$bemfit" fit "$1" --json -q | python3 -c '
import json, sys
j = json.load(sys.stdin)
def val(k):
    v = j[k]
    return v["value"] if isinstance(v, dict) else v
def se(k):
    for key in ("se_cluster", "se"):
        if key in j and isinstance(j[key], dict) and k in j[key]: return j[key][k]
    v = j[k]
    return v.get("se_cluster", v.get("se")) if isinstance(v, dict) else float("nan")
print(val("C_Pa"), val("C_D0"), se("C_Pa"), se("C_D0"))'
}
"$bemfit" simulate --seed 5 --wingbeats 2000 --sequences 64 --insects 3 -q -o "$tmp/table.csv"
read -r pa0 d00 sepa sed0 < <(coef "$tmp/table.csv")
printf 'table fit: C_Pa %.5f +- %.5f, C_D0 %.5f +- %.5f\n' "$pa0" "$sepa" "$d00" "$sed0"
printf '%-6s %-12s %-10s %-10s %-10s %-10s %s\n' noise basis C_Pa "(s.e.)" C_D0 "(s.e.)" "cubic kept"
for sd in $noises; do
    "$bemfit" simulate --seed 5 --wingbeats 2000 --sequences 64 --insects 3 -q \
        -o "$tmp/t.csv" --frames "$tmp/frames.csv" --frame-noise "$sd"
    for basis in 1,1,1 1,0,0 1,test,test; do
        bounds=(--wingbeats "$tmp/table.csv")
        [ "${SEGMENT:-0}" = 1 ] && bounds=()
        "$bemfit" harmonics "$tmp/frames.csv" "${bounds[@]}" --cubic "$basis" \
            -o "$tmp/h.csv" 2>"$tmp/log"
        kept=$(sed -n 's/.*cubic in s kept in \([0-9]* of [0-9]*\).*/\1/p' "$tmp/log")
        read -r pa d0 _ _ < <(coef "$tmp/h.csv")
        awk -v sd="$sd" -v b="$basis" -v pa="$pa" -v d0="$d0" -v pa0="$pa0" -v d00="$d00" \
            -v sepa="$sepa" -v sed0="$sed0" -v k="${kept:--}" 'BEGIN {
            printf "%-6s %-12s %-10.5f %+-10.2f %-10.5f %+-10.2f %s\n", sd, b, pa,
                (pa - pa0) / sepa, d0, (d0 - d00) / sed0, k }'
    done
done
