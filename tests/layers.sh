#!/bin/sh
# The tree's layering and size limits hold, and the checkers see a
# violation: an upward include, a file without its opening comment, a
# function over 120 lines and a file over 900 lines planted in a copy of the
# tree must each be reported with its location.
set -eu
root=$1
"$root/scripts/check-layers" "$root"
"$root/scripts/check-files" "$root"
# docs/ARCHITECTURE.md shows the include graph as it is.
want=$("$root/scripts/check-layers" --graph "$root")
have=$(sed -n '/<!-- include-graph begin -->/,/<!-- include-graph end -->/p' \
    "$root/docs/ARCHITECTURE.md" | sed '1d;$d')
if [ "$want" != "$have" ]; then
    echo "FAIL: the include graph in docs/ARCHITECTURE.md is not that of"
    echo "scripts/check-layers --graph, which prints:"
    echo "$want"
    exit 1
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/scripts"
cp -R "$root/src" "$root/include" "$tmp/"
cp "$root/scripts/check-layers" "$root/scripts/check-files" "$root/scripts/function-lengths" \
    "$tmp/scripts/"
printf '#include "bemfit/analysis/hover.h"\n' >> "$tmp/src/core/error.c"
if out=$("$tmp/scripts/check-layers" "$tmp"); then
    echo "FAIL: an upward include from core to analysis was not reported"; exit 1
fi
case "$out" in
*"src/core/error.c:"*"core includes bemfit/analysis/hover.h"*) ;;
*) echo "FAIL: unexpected report: $out"; exit 1 ;;
esac
printf '#include "../cli/cli.h"\n' >> "$tmp/src/fit/model.c"
out=$("$tmp/scripts/check-layers" "$tmp") && { echo "FAIL: ../cli/cli.h not reported"; exit 1; }
case "$out" in
*"src/fit/model.c:"*"reaches outside its folder"*) ;;
*) echo "FAIL: unexpected report: $out"; exit 1 ;;
esac
# The size checks, each on a fresh copy of one file.
keep=$(mktemp)
cp "$tmp/src/core/error.c" "$keep"
expect_files() { # what the planted breach must be reported as
    out=$("$tmp/scripts/check-files" "$tmp") && { echo "FAIL: $1 not reported"; exit 1; }
    case "$out" in
    *"$2"*) ;;
    *) echo "FAIL: unexpected report for $1: $out"; exit 1 ;;
    esac
    cp "$keep" "$tmp/src/core/error.c"
}
{ echo "int bem_x(void);"; cat "$keep"; } > "$tmp/src/core/error.c"
expect_files "a missing opening comment" "src/core/error.c:1: does not open with a comment"
{ cat "$keep"; echo "int bem_long(void)"; echo "{"; i=0
  while [ $i -lt 118 ]; do echo "    (void)0;"; i=$((i + 1)); done; echo "}"; } > "$tmp/src/core/error.c"
expect_files "a function of 121 lines" "bem_long is 121 lines, over 120"
{ cat "$keep"; i=0; while [ $i -lt 900 ]; do echo; i=$((i + 1)); done; } > "$tmp/src/core/error.c"
expect_files "a file over 900 lines" "src/core/error.c: $(($(wc -l < "$keep") + 900)) lines, over 900"
rm -f "$keep"
"$tmp/scripts/check-files" "$tmp" > /dev/null || { echo "FAIL: the restored copy fails"; exit 1; }
echo "8 passed, 0 failed"
