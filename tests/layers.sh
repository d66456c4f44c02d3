#!/bin/sh
# The tree's layering holds, and the checker sees a violation: an upward
# include planted in a copy of the tree must be reported with its location.
set -eu
root=$1
"$root/scripts/check-layers" "$root"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/scripts"
cp -R "$root/src" "$root/include" "$tmp/"
cp "$root/scripts/check-layers" "$tmp/scripts/"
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
echo "3 passed, 0 failed"
