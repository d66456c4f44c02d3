#!/bin/sh
# Coverage and mean bias of the 95 % intervals at the paper's size (issue 12,
# docs/statistics.md §0): SETS data sets of 26 541 wingbeats / 854 sequences
# / 36 insects per noise condition (white, AR 0.5), each simulated and fitted
# in process by tests/test_coverage (ivqd and its OLS record), sets spread
# over THREADS workers. Too long for the test suite (about 8 CPU-seconds a
# set); its numbers are in docs/statistics.md.
#
#   scripts/coverage_paper.sh [BUILD_DIR] [SETS] [THREADS]
set -eu
build=${1:-build}
sets=${2:-30}
threads=${3:-2}
for ar in 0 0.5; do
    nice -n 10 "$build/tests/test_coverage" --wingbeats 26541 --sequences 854 --sets "$sets" \
        --ar "$ar" --threads "$threads" --steps 100 --elements 20 --no-assert
done
