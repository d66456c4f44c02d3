#!/bin/sh
# Print every table of docs/statistics.md from the stored results
# (scripts/study/results/NAME/*.tsv). To recompute a condition, delete its
# folder and run the line of scripts/study/conditions.txt that names it.
set -e
cd "$(dirname "$0")"
t=./table.py
echo "## 2 000 wingbeats / 60 sequences, seeds 1-100 (the issue's conditions)"
python3 $t d0_white d0_ar05 d0_ar08 --seeds 1-100
echo
echo "## the same with the controller delayed one wingbeat (simulate control_delay = 1)"
python3 $t d1_white d1_ar05 d1_ar08 --seeds 1-100
echo
echo "## seeds 1-200 where run"
python3 $t d0_white d0_ar05
echo
echo "## paper size (26 541 wingbeats / 854 sequences / 36 insects)"
for c in p0_white p0_ar05 p1_white p1_ar05 p0_ar08; do
  [ -d results/$c ] && python3 $t $c
done
echo
echo "## C_D0 near or at its bound (2 000 / 60)"
[ -d results/b0_white ] && python3 $t b0_white --cd0 0
[ -d results/b05_white ] && python3 $t b05_white --cd0 0.05
[ -d results/b05_ar05 ] && python3 $t b05_ar05 --cd0 0.05
true
