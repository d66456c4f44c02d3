#!/usr/bin/env bash
# Issue 6: the thread count changes the speed, never the output. `bemfit sums`
# (streamed in batches, written in input order) is byte-identical and
# `bemfit fit --json` identical on 1, 2 and 3 threads, with OMP_NUM_THREADS as
# the fallback; --threads 0 or a negative count, or an unknown --kernel, is a
# usage error (2).
# The input repeats the golden wingbeats under new sequence ids, 2640 rows,
# so that there are several batches and the last one is partial.
# Usage: cli_threads.sh BEMFIT DATA_DIR
set -u
BEMFIT=$1
DATA=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
same() { # same FILE1 FILE2 DESCRIPTION
    if cmp -s "$1" "$2"; then ok; else bad "$3: $1 and $2 differ"; fi
}

W=(--wing "$DATA/golden_wing.csv")
awk -F, -v OFS=, '
    /^#/ { next }
    !hdr { hdr = $0; for (i = 1; i <= NF; i++) if ($i == "sequence") col = i; next }
    { rows[++n] = $0 }
    END {
        print hdr
        for (r = 0; r < 110; r++)
            for (i = 1; i <= n; i++) { $0 = rows[i]; $col = $col "_r" r; print }
    }' "$DATA/golden_wingbeats.csv" >"$tmp/wb.csv"
[ "$(wc -l <"$tmp/wb.csv")" -eq 2641 ] && ok || bad "test input has $(wc -l <"$tmp/wb.csv") lines"

for t in 1 2 3; do
    "$BEMFIT" sums "$tmp/wb.csv" "${W[@]}" --threads "$t" >"$tmp/sums$t.csv" || bad "sums --threads $t"
    "$BEMFIT" fit "$tmp/wb.csv" "${W[@]}" --threads "$t" --json >"$tmp/fit$t.json" ||
        bad "fit --threads $t"
done
same "$tmp/sums1.csv" "$tmp/sums2.csv" "sums on 1 and 2 threads"
same "$tmp/sums1.csv" "$tmp/sums3.csv" "sums on 1 and 3 threads"
same "$tmp/fit1.json" "$tmp/fit2.json" "fit on 1 and 2 threads"
same "$tmp/fit1.json" "$tmp/fit3.json" "fit on 1 and 3 threads"
[ "$(wc -l <"$tmp/sums1.csv")" -eq 2642 ] && ok || bad "sums wrote $(wc -l <"$tmp/sums1.csv") lines"

OMP_NUM_THREADS=3 "$BEMFIT" sums "$tmp/wb.csv" "${W[@]}" >"$tmp/sums_omp.csv" || bad "OMP_NUM_THREADS=3"
same "$tmp/sums1.csv" "$tmp/sums_omp.csv" "sums with OMP_NUM_THREADS=3"
"$BEMFIT" sums "$tmp/wb.csv" "${W[@]}" -o "$tmp/sums_out.csv" --threads 2 || bad "sums -o"
same "$tmp/sums1.csv" "$tmp/sums_out.csv" "sums -o on 2 threads"

for t in 0 -1 257 two; do
    "$BEMFIT" sums "$tmp/wb.csv" --threads "$t" >/dev/null 2>"$tmp/err"
    rc=$?
    [ "$rc" -eq 2 ] && ok || bad "--threads $t: exit $rc, expected 2"
done
grep -q -- "--threads" "$tmp/err" && ok || bad "--threads error message: $(cat "$tmp/err")"
"$BEMFIT" sums "$tmp/wb.csv" --kernel slow >/dev/null 2>&1
rc=$?
[ "$rc" -eq 2 ] && ok || bad "--kernel slow: exit $rc, expected 2"

echo "cli_threads: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
