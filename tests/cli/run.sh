#!/usr/bin/env bash
# Bad-input and nothing-is-lost tests of the bemfit command line (issue 7),
# in the manner of zstd's tests/cli-tests: every case runs bemfit on a file
# built on the fly from tests/data and states the exit code, a regular
# expression the standard error must match, and what must (not) be left on
# standard output and on disk.
#
# Usage: tests/cli/run.sh BEMFIT [PATTERN] [CASES]
#   BEMFIT   the binary under test (ctest passes $<TARGET_FILE:bemfit>)
#   PATTERN  run only the cases whose name matches this extended regex
#   CASES    a glob of case files under tests/cli/cases [default: all]
#
# The case tables are tests/cli/cases/*.sh; the helpers they call (check,
# pass, fail, skip) are in lib.sh, the bad files are made by fixtures.sh.
set -u

if [ $# -lt 1 ] || [ ! -x "$1" ]; then
    echo "usage: $0 BEMFIT [PATTERN]  (BEMFIT must be an executable)" >&2
    exit 2
fi
BEMFIT=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
PATTERN=${2:-}
CASES=${3:-*.sh}
HERE=$(cd "$(dirname "$0")" && pwd)
DATA=$HERE/../data
for f in golden_wingbeats.csv golden_wing.csv; do
    if [ ! -r "$DATA/$f" ]; then
        echo "$0: missing test data $DATA/$f" >&2
        exit 2
    fi
done

WORK=$(mktemp -d "${TMPDIR:-/tmp}/bemfit-cli.XXXXXX") || exit 2
# 0755 so that the unreadable-file case can run bemfit as an unprivileged user.
chmod 755 "$WORK"
# A failed run keeps it, so that the files of the failing check can be read.
cleanup() {
    chmod -R u+rwX "$WORK" 2>/dev/null
    if [ "${N_FAIL:-0}" -gt 0 ]; then
        echo "$0: $N_FAIL checks failed; their work directory is kept: $WORK" >&2
    else
        rm -rf "$WORK"
    fi
}
trap cleanup EXIT
cd "$WORK" || exit 2
umask 022

# shellcheck source=lib.sh
. "$HERE/lib.sh"
# shellcheck source=fixtures.sh
. "$HERE/fixtures.sh"
make_fixtures || { echo "$0: could not build the fixtures" >&2; exit 1; }
snapshot_inputs

for f in "$HERE"/cases/$CASES; do
    [ -e "$f" ] || { echo "$0: no case file matches $CASES" >&2; exit 2; }
    # shellcheck disable=SC1090
    . "$f"
done

check_inputs_unchanged
summary
