#!/bin/sh
# One chunk of one condition of the issue-12 study:
#   scripts/study/run.sh NAME FIRST LAST [study options]
# simulates and fits the data sets of seeds FIRST..LAST and writes
# scripts/study/results/NAME/sFIRST-LAST.tsv (one line per set and estimator).
# Niced, one thread (the machine is shared); keep a chunk under ~10 minutes
# (about 40 sets of 2 000 wingbeats, or 5 paper-sized sets, on a busy machine).
set -e
cd "$(dirname "$0")/../.."
name=$1 first=$2 last=$3; shift 3
[ -x build/study ] || scripts/study/build.sh >/dev/null
mkdir -p scripts/study/results/$name
out=$(printf 'scripts/study/results/%s/s%03d-%03d.tsv' "$name" "$first" "$last")
start=$(date +%s)
nice -n 19 build/study --seed0 "$first" --sets $((last - first + 1)) "$@" > "$out.tmp"
mv "$out.tmp" "$out"
echo "$name $first-$last: [$*] : $(( $(date +%s) - start )) s wall, done $(date -u +%H:%M:%S)" | tee -a scripts/study/results/runs.log
