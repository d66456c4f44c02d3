#!/bin/sh
# Build the issue-12 study program (CMake target bemfit_study, which the
# normal build also compiles) and put it at build/study by a rename, so that
# studies already running keep their binary.
# Usage (from anywhere): scripts/study/build.sh
set -e
cd "$(dirname "$0")/../.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
nice -n 19 cmake --build build -j1 --target bemfit_study >/dev/null
cp build/bemfit_study build/study.new
mv build/study.new build/study
echo build/study
