#!/bin/sh
# One condition of the issue-12 study, in chunks (each its own process, under
# ~10 minutes on the shared 2-core machine), then its table:
#   scripts/study/condition.sh NAME FIRST LAST CHUNK [study options]
# e.g. scripts/study/condition.sh d0_ar05 1 100 40 --ar 0.5
# Chunks whose result file exists are not rerun.
set -e
cd "$(dirname "$0")/../.."
name=$1 first=$2 last=$3 chunk=$4; shift 4
a=$first
while [ "$a" -le "$last" ]; do
  b=$((a + chunk - 1)); [ "$b" -gt "$last" ] && b=$last
  f=$(printf 'scripts/study/results/%s/s%03d-%03d.tsv' "$name" "$a" "$b")
  [ -f "$f" ] || scripts/study/run.sh "$name" "$a" "$b" "$@"
  a=$((b + 1))
done
python3 scripts/study/table.py "$name"
