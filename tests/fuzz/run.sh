#!/usr/bin/env bash
# Build the libFuzzer harnesses with clang (-fsanitize=fuzzer,address,undefined)
# and run each for a bounded time, as many at once as there are cores.
# scripts/check (CI) runs all nine for 30 s each, two at a time on 2 cores.
#
# Usage: tests/fuzz/run.sh [SECONDS] [HARNESS...]
#   SECONDS  fuzzing time per harness [default: 60]
#   HARNESS  fuzz_table, fuzz_wing, fuzz_expr, fuzz_profile, fuzz_frames, fuzz_mat,
#            fuzz_steps, fuzz_part, fuzz_json [default: all]
# Environment: CC (default clang), BEMFIT_FUZZ_BUILD (default build-fuzz),
#   BEMFIT_FUZZ_JOBS (harnesses run at once; default the number of cores).
#
# The committed seed corpus tests/fuzz/corpus/HARNESS is only read; inputs
# the fuzzer finds go to a working corpus in the build directory. A crash,
# leak, timeout or out-of-memory input is written to
# tests/fuzz/regressions/HARNESS/, where the ctest fuzz_*_regressions replays
# it from then on: fix the bug, keep the file. Needs clang and, on Debian,
# libclang-rt-14-dev (the libFuzzer and sanitizer runtimes).
set -u
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
secs=${1:-60}
shift $(($# > 0 ? 1 : 0))
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(fuzz_table fuzz_wing fuzz_expr fuzz_profile fuzz_frames fuzz_mat fuzz_steps fuzz_part fuzz_json)
cc=${CC:-clang}
build=${BEMFIT_FUZZ_BUILD:-$root/build-fuzz}
mkdir -p "$build" || exit 2

# The library layers the parsers live in (docs/ARCHITECTURE.md), with the
# shipped data embedded as the CMake build embeds it, compiled once with the
# fuzzer's coverage and the sanitizers into one archive that every harness
# links: the linker takes only the objects a harness needs, so all of what it
# runs is instrumented. The ${...} expansion of fuzz_profile lives in
# analysis/profile, above fit (the chord sums), so those are in it too.
lib=("$root"/src/{core,kin,engine,io,fit}/*.c "$root"/src/analysis/{profile,chordscan}.c)
for d in eristalis_wing:bem_data_eristalis_wing hover:bem_data_hover; do
    out=$build/embed_${d#*:}.c
    cmake -DIN="$root/data/${d%%:*}.csv" -DOUT="$out" -DNAME="${d#*:}" \
        -P "$root/scripts/embed.cmake" || exit 2
    lib+=("$out")
done
# shellcheck disable=SC2054 # the commas belong to -fsanitize=
common=(-g -O1 -fsanitize=address,undefined -fno-sanitize-recover=all
        -fno-omit-frame-pointer -std=c17 -D_POSIX_C_SOURCE=200809L -I"$root/include")
jobs=${BEMFIT_FUZZ_JOBS:-$(nproc 2>/dev/null || echo 2)}

# kin/project solves through LAPACKE, io/matfile reads through libmatio.
read -r -a lapack <<<"$(pkg-config --libs lapacke lapack matio 2>/dev/null || echo -llapacke -llapack -lmatio)"

for h in "${harnesses[@]}"; do
    if [ ! -f "$here/$h.c" ]; then
        echo "run.sh: no harness $h" >&2
        exit 2
    fi
done

echo "== library: build (${#lib[@]} sources, $jobs at a time)"
mkdir -p "$build/obj" || exit 2
rm -f "$build"/obj/*.o "$build/libbemfuzz.a"
# Object names carry the layer (src/io/table.c -> io_table.o): two layers
# may hold files of the same name.
if ! printf '%s\n' "${lib[@]}" | xargs -P "$jobs" -I{} sh -c '
        obj=$1 src=$2; shift 2
        name=$(basename "$(dirname "$src")")_$(basename "$src" .c).o
        exec "$@" -fsanitize=fuzzer-no-link -c "$src" -o "$obj/$name"' _ "$build/obj" {} "$cc" "${common[@]}"; then
    echo "run.sh: cannot build the library (clang and libclang-rt-14-dev installed?)" >&2
    exit 2
fi
ar rcs "$build/libbemfuzz.a" "$build"/obj/*.o || exit 2
for h in "${harnesses[@]}"; do
    echo "== $h: build"
    if ! "$cc" "${common[@]}" -fsanitize=fuzzer -o "$build/$h" "$here/$h.c" "$build/libbemfuzz.a" \
            "${lapack[@]}" -lz -lm -lpthread; then
        echo "run.sh: cannot build $h (clang and libclang-rt-14-dev installed?)" >&2
        exit 2
    fi
done

# fuzz H: runs harness H for $secs seconds; its exit status in $build/H.rc.
fuzz() {
    local h=$1
    mkdir -p "$build/corpus/$h" "$here/regressions/$h"
    local dict=()
    [ -f "$here/$h.dict" ] && dict=(-dict="$here/$h.dict")
    # A --term argument can be long: deep nesting only shows past 4 kB.
    local max_len=16384
    [ "$h" = fuzz_expr ] && max_len=1048576
    local asan=${ASAN_OPTIONS:-detect_leaks=1} timeout=10 mlimit=2048 rss=2048
    ASAN_OPTIONS=$asan \
        "$build/$h" -max_total_time="$secs" -timeout="$timeout" -rss_limit_mb="$rss" -malloc_limit_mb="$mlimit" -max_len="$max_len" \
        -print_final_stats=1 "${dict[@]}" -artifact_prefix="$here/regressions/$h/" \
        "$build/corpus/$h" "$here/corpus/$h" >"$build/$h.log" 2>&1
    echo $? >"$build/$h.rc"
}

# The harnesses run $jobs at a time, each on a core of its own.
echo "== fuzzing ${#harnesses[@]} harnesses for ${secs} s each, $jobs at a time"
running=0
for h in "${harnesses[@]}"; do
    rm -f "$build/$h.rc"
    if [ "$running" -ge "$jobs" ]; then
        wait -n
        running=$((running - 1))
    fi
    fuzz "$h" &
    running=$((running + 1))
done
wait

status=0
summary=()
for h in "${harnesses[@]}"; do
    log=$build/$h.log
    rc=$(cat "$build/$h.rc" 2>/dev/null || echo 2)
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
    echo "== $h"
    grep -E '^(#[0-9]+[[:space:]]+DONE|==[0-9]+==ERROR|SUMMARY:|artifact_prefix|Test unit written)' "$log" | tail -n 5
    if [ "$rc" -ne 0 ]; then
        status=1
        summary+=("$h: FAILED (exit $rc) after ${execs:-?} executions; see $log and $here/regressions/$h/")
    else
        summary+=("$h: ${execs:-?} executions, no crash")
    fi
done
echo "== fuzz summary"
printf '  %s\n' "${summary[@]}"
exit "$status"
