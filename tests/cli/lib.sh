# shellcheck shell=bash
# Helpers of the CLI test runner (sourced by run.sh; expects BEMFIT, PATTERN
# and the current directory set to a scratch directory).

N_PASS=0
N_FAIL=0
N_SKIP=0
N_BAD=0 # cases that feed bemfit something wrong (exit != 0 or a warning)

pass() { N_PASS=$((N_PASS + 1)); }
fail() {
    N_FAIL=$((N_FAIL + 1))
    printf 'FAIL: %s\n' "$1" >&2
    shift
    local line
    for line in "$@"; do printf '      %s\n' "$line" >&2; done
}
skip() {
    N_SKIP=$((N_SKIP + 1))
    printf 'SKIP: %s: %s\n' "$1" "$2" >&2
}
selected() { [ -z "$PATTERN" ] || printf '%s\n' "$1" | grep -Eq -- "$PATTERN"; }

# A run may never hang: every bemfit call is bounded.
TIME_LIMIT=${BEMFIT_TEST_TIMEOUT:-60}
run_bemfit() { timeout -k 5 "$TIME_LIMIT" "$BEMFIT" "$@"; }

# check NAME EXIT STDERR_REGEX [OPTION...] -- ARG...
#
# Runs `bemfit ARG...` with standard output in ./out and standard error in
# ./err, and requires:
#   - the exit status EXIT;
#   - a line of standard error matching STDERR_REGEX (grep -E), or, when
#     STDERR_REGEX is empty, an empty standard error;
#   - for EXIT 1: exactly one line of standard error that is not a warning
#     (one clear message); for EXIT 2: a "Try 'bemfit ... --help'" hint;
#   - always: no sanitizer report, no death by signal, and, on success, no
#     "nan" or "inf" on standard output (a silent NaN).
# Options:
#   --stdin FILE         standard input from FILE (default /dev/null)
#   --stdout-empty       nothing on standard output
#   --stdout-same FILE   standard output identical to FILE
#   --stdout-regex RE    a line of standard output matches RE
#   --stdout-min BYTES   standard output holds at least BYTES bytes
#   --no-file PATH       PATH does not exist afterwards
#   --intact PATH        PATH is byte-identical to PATH.orig afterwards
#   --no-tmp             no temporary output (*.tmp??????) is left behind
#   --accepted           a valid but unusual input: not counted as bad input
check() {
    local name=$1 want=$2 re=$3
    shift 3
    local stdin=/dev/null stdout_empty=0 same="" out_re="" out_min=0 no_tmp=0 accepted=0
    local -a no_file=() intact=()
    while [ $# -gt 0 ] && [ "$1" != "--" ]; do
        case $1 in
        --stdin) stdin=$2; shift ;;
        --stdout-empty) stdout_empty=1 ;;
        --stdout-same) same=$2; shift ;;
        --stdout-regex) out_re=$2; shift ;;
        --stdout-min) out_min=$2; shift ;;
        --no-file) no_file+=("$2"); shift ;;
        --intact) intact+=("$2"); shift ;;
        --no-tmp) no_tmp=1 ;;
        --accepted) accepted=1 ;;
        *) fail "$name: unknown check option '$1' (test bug)"; return ;;
        esac
        shift
    done
    [ $# -gt 0 ] && shift # the --
    selected "$name" || return 0
    if [ "$accepted" -eq 0 ] && { [ "$want" -ne 0 ] || [ -n "$re" ]; }; then
        N_BAD=$((N_BAD + 1))
    fi

    run_bemfit "$@" <"$stdin" >out 2>err
    local rc=$? problems=()
    [ "$rc" -eq "$want" ] || problems+=("exit status $rc, expected $want")
    if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then
        problems+=("killed after ${TIME_LIMIT}s: a hang")
    elif [ "$rc" -gt 128 ]; then
        problems+=("died of signal $((rc - 128))")
    fi
    if grep -Eq 'AddressSanitizer|LeakSanitizer|runtime error:|Segmentation fault' err; then
        problems+=("sanitizer or crash report on standard error")
    fi
    if [ -z "$re" ]; then
        [ -s err ] && problems+=("standard error not empty")
    elif ! grep -Eq -- "$re" err; then
        problems+=("standard error does not match: $re")
    fi
    if [ "$want" -eq 1 ]; then
        local n
        n=$(grep -vc '^bemfit [a-z]*: warning: ' err)
        [ "$n" -eq 1 ] || problems+=("$n error lines, expected one message")
    elif [ "$want" -eq 2 ]; then
        grep -q "^Try 'bemfit" err || problems+=("no --help hint after a usage error")
    fi
    if [ "$want" -eq 0 ] && grep -Eiq '(^|[,: ])-?(nan|inf)([,% ]|$)' out; then
        problems+=("nan or inf on standard output")
    fi
    [ "$stdout_empty" -eq 1 ] && [ -s out ] && problems+=("standard output not empty")
    if [ -n "$same" ] && ! cmp -s out "$same"; then
        problems+=("standard output differs from $same")
    fi
    if [ -n "$out_re" ] && ! grep -Eq -- "$out_re" out; then
        problems+=("standard output does not match: $out_re")
    fi
    if [ "$(wc -c <out)" -lt "$out_min" ]; then
        problems+=("standard output shorter than $out_min bytes")
    fi
    local p
    for p in "${no_file[@]+"${no_file[@]}"}"; do
        [ -e "$p" ] && problems+=("$p exists")
    done
    for p in "${intact[@]+"${intact[@]}"}"; do
        cmp -s "$p" "$p.orig" || problems+=("$p was changed or removed")
    done
    if [ "$no_tmp" -eq 1 ] && compgen -G '*.tmp??????' >/dev/null; then
        problems+=("temporary output left behind: $(echo *.tmp??????)")
        rm -f ./*.tmp??????
    fi

    if [ ${#problems[@]} -eq 0 ]; then
        pass
    else
        fail "$name: bemfit $*" "${problems[@]}" "stderr: $(head -c 400 err)"
    fi
}

# json_num FILE KEY: the first number after "KEY": in a bemfit JSON object,
# or, for an estimate object ("KEY": {"value": ...}, docs/json.md), its value.
json_num() {
    awk -v k="\"$2\":" '$1 == k { if ($2 != "{") { v = $2; sub(/,$/, "", v); print v; exit } want = 1; next }
        want && $1 == "\"value\":" { v = $2; sub(/,$/, "", v); print v; exit }' "$1"
}

# A case with its own procedure: `custom NAME [--accepted]` returns false when
# the case is not selected and counts it as bad input unless --accepted (a
# valid input); the body then calls pass or fail.
custom() {
    selected "$1" || return 1
    [ "${2:-}" = --accepted ] || N_BAD=$((N_BAD + 1))
    return 0
}

# Inputs must never be modified: checksums of every fixture (the files present
# after make_fixtures) and of tests/data, before and after all cases.
snapshot_inputs() {
    find . -maxdepth 1 -type f ! -name 'inputs.*' | sort >inputs.list
    ls "$DATA"/golden_*.csv >>inputs.list
    xargs cksum <inputs.list >inputs.cksum
}
check_inputs_unchanged() {
    selected "inputs never modified" || return 0
    if xargs cksum <inputs.list 2>&1 | cmp -s - inputs.cksum; then
        pass
    else
        fail "inputs never modified" \
            "changed: $(xargs cksum <inputs.list 2>&1 | diff - inputs.cksum | grep '^>' | tr '\n' ' ')"
    fi
}

# The whole run cannot test what it is for (a tool is missing): summary
# then exits 77, which ctest reports as skipped (SKIP_RETURN_CODE), not passed.
SKIP_RUN=""
skip_run() { SKIP_RUN=$1; }

summary() {
    local total=$((N_PASS + N_FAIL))
    echo "cli tests: $total checks, $N_PASS passed, $N_FAIL failed, $N_SKIP skipped; $N_BAD bad-input cases"
    [ "$N_FAIL" -eq 0 ] || return 1
    if [ -n "$SKIP_RUN" ]; then
        echo "cli tests: skipped: $SKIP_RUN"
        return 77
    fi
}

# check_table EXIT [OPTION...] <<'EOF' ... EOF
#
# A table of checks with the same exit status and options, one per line:
#   NAME | STDERR_REGEX | ARG...
# where ARG... are shell words (quotes allowed, expanded as on a command
# line) and STDERR_REGEX is taken as written. Each line runs
#   check NAME EXIT STDERR_REGEX OPTION... -- ARG...
check_table() {
    local want=$1 line name re args
    shift
    local -a opts=("$@") argv
    while IFS= read -r line; do
        case $line in '' | '#'*) continue ;; esac
        name=${line%% | *}
        line=${line#* | }
        re=${line%% | *}
        args=${line##* | }
        eval "argv=($args)"
        check "$name" "$want" "$re" "${opts[@]+"${opts[@]}"}" -- "${argv[@]}"
    done
}
