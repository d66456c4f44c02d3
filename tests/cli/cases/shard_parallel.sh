# shellcheck shell=bash
# A GNU parallel pipeline (README "Running on a cluster"): the 7 shards of a
# power study run by parallel, then merged, print what the whole study
# prints. Without parallel (Debian package 'parallel') the run is reported
# as skipped (exit 77, ctest's SKIP_RETURN_CODE), never as passed.

if ! command -v parallel >/dev/null 2>&1; then
    skip "shard: GNU parallel pipeline" "GNU parallel is not installed (apt-get install -y parallel)"
    skip_run "GNU parallel is not installed"
elif custom "shard: GNU parallel pipeline" --accepted; then
    pw=(power --effect lev=0.3 --wingbeats 40 --sequences 4 --insects 2 --steps 24 --elements 6 --reps 9 --seed 11 -q --threads 1)
    run_bemfit "${pw[@]}" >par_whole.txt
    # The shards as a lab runs them: one job per shard, two at a time.
    if parallel --will-cite -j 2 timeout 60 "$BEMFIT" "${pw[@]}" --shard '{}/7' '>' 'par.{}.part' ::: 1 2 3 4 5 6 7 &&
        run_bemfit merge par.*.part >par_merged.txt && cmp -s par_whole.txt par_merged.txt; then
        pass
    else
        fail "parallel: the merge of 7 shards differs from the whole study (or a job failed)"
    fi
    rm -f par.*.part par_whole.txt par_merged.txt
fi
