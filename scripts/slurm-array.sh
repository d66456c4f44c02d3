#!/usr/bin/env bash
# A `bemfit power` study on a Slurm cluster: a job array with one shard of
# the study per array task, and a merge job that starts when every task has
# ended well (README "Running on a cluster"; docs/FORMAT.md "Part file").
#
# Usage: scripts/slurm-array.sh [-n TASKS] [-o DIR] [-b BEMFIT] -- POWER_OPTIONS...
#   -n TASKS   array tasks = shards of the study [default: 10]
#   -o DIR     where the parts, the logs and the result go; it must be on a
#              file system that every node sees [default: ./power-study]
#   -b BEMFIT  the bemfit binary, as the nodes reach it [default: bemfit on PATH]
#   POWER_OPTIONS  the options of 'bemfit power' (--effect NAME=S, --reps R, ...),
#              the same for every task; --shard is added per task
# Environment: SBATCH_OPTIONS, extra sbatch options of both jobs (a
#   partition, an account, --time), split on blanks.
# Prints the ids of the array job and of the merge job, one per line. The
# result is DIR/power.txt, exactly what 'bemfit power POWER_OPTIONS' prints.
set -euo pipefail

tasks=10 dir=./power-study bemfit=bemfit
while getopts "n:o:b:" opt; do
    case $opt in
    n) tasks=$OPTARG ;;
    o) dir=$OPTARG ;;
    b) bemfit=$OPTARG ;;
    *) sed -n '2,17p' "$0" >&2; exit 2 ;;
    esac
done
shift $((OPTIND - 1))
[ "${1:-}" = -- ] && shift
case $tasks in '' | *[!0-9]* | 0) echo "slurm-array.sh: -n: expected a positive count, got '$tasks'" >&2; exit 2 ;; esac
mkdir -p "$dir"
dir=$(cd "$dir" && pwd) # the jobs may start elsewhere
read -r -a extra <<<"${SBATCH_OPTIONS:-}"

# The command lines, quoted for the shell that sbatch --wrap runs them in.
power=$(printf '%q ' "$bemfit" power "$@")
parts=$(for ((k = 1; k <= tasks; k++)); do printf '%q ' "$dir/part.$k"; done)

# Task K computes shard K of N: its own replicates (seeds SEED+i for the
# replicates i of its part), as the whole study would. Its part goes to a
# temporary name first, so that a part file is complete or absent.
array=$(sbatch --parsable "${extra[@]+"${extra[@]}"}" --job-name=bemfit-power \
    --array="1-$tasks" --output="$dir/task-%a.log" \
    --wrap "$power --shard \${SLURM_ARRAY_TASK_ID}/$tasks > $(printf '%q' "$dir")/part.\${SLURM_ARRAY_TASK_ID}.tmp && mv $(printf '%q' "$dir")/part.\${SLURM_ARRAY_TASK_ID}.tmp $(printf '%q' "$dir")/part.\${SLURM_ARRAY_TASK_ID}")
array=${array%%;*} # "JOBID;CLUSTER" on federated clusters

# The merge runs only when every task succeeded (afterok); it refuses a
# missing, repeated or foreign part, so a partial study never reads as whole.
merge=$(sbatch --parsable "${extra[@]+"${extra[@]}"}" --job-name=bemfit-merge \
    --dependency="afterok:$array" --kill-on-invalid-dep=yes --output="$dir/merge.log" \
    --wrap "$(printf '%q ' "$bemfit") merge $parts > $(printf '%q' "$dir")/power.txt.tmp && mv $(printf '%q' "$dir")/power.txt.tmp $(printf '%q' "$dir")/power.txt")
echo "$array"
echo "${merge%%;*}"
