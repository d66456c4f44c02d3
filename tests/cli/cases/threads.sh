# shellcheck shell=bash
# The thread count changes the speed, never the output: `sums` (streamed in
# batches, written in input order) is byte-identical and `fit --json`
# identical on 1, 2 and 3 threads, with OMP_NUM_THREADS as the fallback;
# --threads 0 or a negative count, or an unknown --kernel, is a usage error.
# The input repeats the golden wingbeats under new sequence ids, 2640 rows,
# so that there are several batches and the last one is partial.

W=(--wing wing.csv)
xawk '!hdr { hdr = $0; for (i = 1; i <= NF; i++) if ($i == "sequence") col = i; next }
    { rows[++n] = $0 }
    END {
        print hdr
        for (r = 0; r < 110; r++)
            for (i = 1; i <= n; i++) { $0 = rows[i]; $col = $col "_r" r; print }
    }' wb.csv >many.csv
if custom "threads: the input has 2640 wingbeats" --accepted; then
    n=$(wc -l <many.csv)
    [ "$n" -eq 2641 ] && pass || fail "threads: test input has $n lines, expected 2641"
fi
run_bemfit sums many.csv "${W[@]}" --threads 1 >sums_t1.csv 2>/dev/null
run_bemfit fit many.csv "${W[@]}" --threads 1 --json >fit_t1.json 2>/dev/null
if custom "threads: sums of 2640 wingbeats" --accepted; then
    n=$(wc -l <sums_t1.csv)
    [ "$n" -eq 2641 ] && pass || fail "threads: sums wrote $n lines, expected 2641 (a header and 2640 rows)"
fi
# -q: under the sanitizers on a loaded machine these runs pass the 10 s
# after which progress lines go to standard error, which must stay empty.
for t in 2 3; do
    check "sums on 1 and $t threads" 0 "" --stdout-same sums_t1.csv \
        -- sums -q many.csv "${W[@]}" --threads "$t"
    check "fit on 1 and $t threads" 0 "" --stdout-same fit_t1.json \
        -- fit -q many.csv "${W[@]}" --threads "$t" --json
done
if custom "sums with OMP_NUM_THREADS=3" --accepted; then
    OMP_NUM_THREADS=3 run_bemfit sums many.csv "${W[@]}" 2>/dev/null | cmp -s - sums_t1.csv &&
        pass || fail "sums with OMP_NUM_THREADS=3 differs from 1 thread"
fi
check "sums -o on 2 threads" 0 "" --stdout-empty -- sums -q many.csv "${W[@]}" -o sums_o.csv --threads 2
if custom "sums -o writes what standard output gets" --accepted; then
    cmp -s sums_o.csv sums_t1.csv && pass || fail "sums -o on 2 threads differs from 1 thread"
fi
for t in 0 -1 257 two; do
    check "--threads $t" 2 "--threads" --stdout-empty -- sums many.csv --threads "$t"
done
check "--kernel slow" 2 "--kernel" --stdout-empty -- sums many.csv --kernel slow
