# shellcheck shell=bash
# --shard K/N and bemfit merge (README "Running on a cluster"): for every
# command that shards, the merge of N = 1, 3 and 7 parts, given in any order,
# prints what the whole run prints, byte for byte (text, --json and the
# extra output files); parts that are missing, repeated, of another run or
# of changed inputs are one located error with nothing written; sums tables
# of batches merge into the sums of the whole set.

# shard_same NAME OUTFILES -- ARG...: `bemfit ARG...` against the merge of
# its 1, 3 and 7 parts (in reverse order), standard output and each file of
# OUTFILES (space-separated, written by ARG...) compared byte for byte.
shard_same() {
    local name=$1 files=$2
    shift 3
    custom "$name" --accepted || return 0
    local f n k problems=()
    if ! run_bemfit "$@" >whole.out 2>whole.err; then
        fail "$name: the whole run failed" "$(head -c 300 whole.err)"
        return
    fi
    for f in $files; do mv "$f" "whole.$f"; done
    for n in 1 3 7; do
        local parts=()
        for ((k = n; k >= 1; k--)); do
            run_bemfit "$@" --shard "$k/$n" >"part.$k" 2>part.err ||
                problems+=("shard $k/$n failed: $(head -c 200 part.err)")
            parts+=("part.$k")
        done
        for f in $files; do [ -e "$f" ] && problems+=("shard wrote $f, a result of the merge"); done
        run_bemfit merge "${parts[@]}" >merged.out 2>merge.err ||
            problems+=("merge of $n failed: $(head -c 200 merge.err)")
        cmp -s whole.out merged.out || problems+=("merge of $n parts: standard output differs")
        for f in $files; do
            cmp -s "whole.$f" "$f" || problems+=("merge of $n parts: $f differs")
            rm -f "$f"
        done
        rm -f part.*
    done
    if [ ${#problems[@]} -eq 0 ]; then pass; else fail "$name: bemfit $*" "${problems[@]}"; fi
}

if custom "shard: simulated data" --accepted; then
    run_bemfit simulate --wingbeats 60 --sequences 8 --insects 2 --seed 3 -q -o shd.csv &&
        pass || fail "simulate for the shard cases did not run"
fi

pw=(power --effect lev=0.3 --wingbeats 40 --sequences 4 --insects 2 --steps 24 --elements 6 --reps 9 --seed 11 -q)
shard_same "shard: power" "" -- "${pw[@]}"
shard_same "shard: power --json" "" -- "${pw[@]}" --json
shard_same "shard: subsample --draws-out" "draws.csv" -- \
    subsample --draws 200 --fraction 0.25 --seed 5 -q shd.csv --draws-out draws.csv
shard_same "shard: subsample --json" "" -- subsample --draws 300 --seed 2 -q --json shd.csv
shard_same "shard: calibrate" "" -- calibrate --reps 10 --seed 3 -q --steps 20 --elements 5 shd.csv
shard_same "shard: calibrate --json" "" -- calibrate --reps 10 --seed 3 -q --steps 20 --elements 5 --json shd.csv

# Parts of a run that merge cannot join.
if custom "shard: parts for the merge errors" --accepted; then
    ok=1
    for k in 1 2 3; do
        run_bemfit subsample --draws 50 --seed 1 -q shd.csv --shard "$k/3" >"p$k.part" || ok=0
    done
    run_bemfit subsample --draws 50 --seed 2 -q shd.csv --shard 2/3 >seed2.part || ok=0
    run_bemfit subsample --draws 50 --seed 1 -q shd.csv --shard 2/4 >four.part || ok=0
    head -n 12 p2.part >short.part
    [ $ok -eq 1 ] && pass || fail "the parts for the merge errors were not written"
fi
check_table 1 --stdout-empty <<'EOF_T'
shard: merge, a shard missing | ^bemfit merge: shard 3/3 is missing: 2 of the 3 parts of the run of p1.part given$ | merge p1.part p2.part
shard: merge, a shard twice | ^bemfit merge: p2.part:3:1: shard 2/3 again: p2.part is that shard already$ | merge p1.part p2.part p2.part p3.part
shard: merge, another seed | ^bemfit merge: seed2.part:[0-9]+:1: argument 4 '2' differs from p1.part's '1': not a part of the same run$ | merge p1.part seed2.part p3.part
shard: merge, another number of parts | ^bemfit merge: four.part:3:1: the number of parts '4' differs from p1.part's '3' | merge p1.part four.part p3.part
shard: merge, a truncated part | ^bemfit merge: short.part:[0-9]+: expected item [0-9]+, got the end of the file \(a truncated part\?\)$ | merge p1.part short.part p3.part
shard: merge, not a part | ^bemfit merge: shd.csv:1:1: expected the first line of a part file | merge shd.csv
EOF_T
cp shd.csv shd_orig.csv
sed -i '$ s/,\([0-9]\)/,1\1/' shd.csv
check "shard: merge, the input changed since the parts" 1 \
    "^bemfit subsample: p1.part:[0-9]+: input 'shd.csv' is not the file the parts were made from" \
    --stdout-empty -- merge p1.part p2.part p3.part
mv shd_orig.csv shd.csv

check_table 2 --stdout-empty <<'EOF_T'
shard: 0/3 | --shard: expected an integer in 1..3, got '0' | power --effect lev --shard 0/3
shard: 4/3 | --shard: expected an integer in 1..3, got '4' | power --effect lev --shard 4/3
shard: no slash | --shard: expected K/N | power --effect lev --shard 3
shard: N 0 | --shard: expected an integer in 1..1000000, got '0' | power --effect lev --shard 1/0
shard: merge -o without --sums | --output is for --sums | merge -o x.txt p1.part
shard: merge of nothing | missing DATA | merge
EOF_T
check "shard: standard input cannot be a sharded input" 1 "standard input, which merge cannot check" \
    --stdin shd.csv --stdout-empty -- subsample --draws 10 -q --shard 1/2 -

# Sums of batches: sums of each, merged, are the sums of the whole table.
if custom "shard: merge --sums of three batches" --accepted; then
    grep -v '^#' shd.csv | head -n 1 >b_head
    grep -v '^#' shd.csv | tail -n +2 >b_rows
    split -n l/3 -d b_rows b_part.
    for b in b_part.0*; do cat b_head "$b" >"$b.csv"; run_bemfit sums -q "$b.csv" >"$b.sums"; done
    run_bemfit sums -q shd.csv >whole.sums
    if run_bemfit merge --sums b_part.00.sums b_part.01.sums b_part.02.sums >merged.sums &&
        cmp -s whole.sums merged.sums; then pass
    else fail "merge --sums of three batches differs from the sums of the whole table"; fi
    run_bemfit sums -q --steps 50 b_part.01.csv >b_steps.sums
fi
check "shard: merge --sums, other options" 1 \
    "^bemfit merge: b_steps.sums:2: made with other options than line 2 of b_part.00.sums: 'steps=50' here, 'steps=100' there" \
    --stdout-empty -- merge --sums b_part.00.sums b_steps.sums
check "shard: merge --sums, not a sums table" 1 "^bemfit merge: shd.csv:[0-9]+: no made_with column" \
    --stdout-empty -- merge --sums shd.csv
check "shard: merge --sums -o" 0 "" --stdout-empty -- merge --sums -o m.sums b_part.00.sums b_part.01.sums b_part.02.sums
if custom "shard: merge --sums -o is the table" --accepted; then
    cmp -s m.sums whole.sums && pass || fail "merge --sums -o m.sums differs"
fi
rm -f b_* whole.* merged.* m.sums p?.part seed2.part four.part short.part
