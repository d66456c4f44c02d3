# shellcheck shell=bash
# Nothing is lost: atomic output files, closed pipes, full disks.

# A good run, then a failing one over the same output: the old file stays.
good_then_bad() { # NAME OUTPUT GOOD_ARGS... -- BAD_ARGS...
    local name=$1 output=$2
    shift 2
    local -a good=()
    while [ "$1" != "--" ]; do good+=("$1"); shift; done
    local re=$2
    shift 2
    selected "$name" || return 0
    rm -f "$output" "$output.orig"
    if ! run_bemfit "${good[@]}" >/dev/null 2>err || [ ! -s "$output" ]; then
        fail "$name: the good run did not write $output" "stderr: $(head -c 300 err)"
        return
    fi
    cp "$output" "$output.orig"
    check "$name" 1 "$re" --intact "$output" --no-tmp -- "$@"
    rm -f "$output" "$output.orig"
}
good_then_bad "sums -o: failed run keeps the old file" out_sums.csv sums -o out_sums.csv wb.csv \
    -- "^bemfit sums: nonnum\.csv:3:" sums -o out_sums.csv nonnum.csv
good_then_bad "sums -o: error in the last row keeps the old file" out_sums.csv sums -o out_sums.csv wb.csv \
    -- "^bemfit sums: nonfinite_sums\.csv:3:" sums -o out_sums.csv nonfinite_sums.csv
good_then_bad "fit --residuals: failed run keeps the old file" res.csv fit --residuals res.csv wb.csv \
    -- "^bemfit fit: identical\.csv: |^bemfit fit: rank deficient" fit --residuals res.csv identical.csv
good_then_bad "predict -o: failed run keeps the old file" out_pred.csv predict -o out_pred.csv wb.csv \
    -- "^bemfit predict: dup_key\.csv:4:" predict -o out_pred.csv dup_key.csv
check "sums -o: no file after a failure" 1 "^bemfit sums: ragged_long\.csv:3:" --no-file out_new.csv --no-tmp \
    -- sums -o out_new.csv ragged_long.csv
check "-o into a directory" 1 "^bemfit sums: a_directory\.csv: is a directory, expected an output file name$" \
    -- sums -o a_directory.csv wb.csv
check "-o in a missing directory" 1 "^bemfit sums: no_dir/x\.csv: cannot create output file: No such file or directory$" \
    -- sums -o no_dir/x.csv wb.csv

if custom "new output file has the usual mode"; then
    rm -f out_mode.csv
    run_bemfit sums -o out_mode.csv wb.csv 2>err
    mode=$(stat -c %a out_mode.csv 2>/dev/null)
    if [ "$mode" = 644 ]; then pass; else fail "new output file has the usual mode" "mode $mode, expected 644 (umask 022)"; fi
    rm -f out_mode.csv
fi

# A run killed mid-write: input arrives slowly through a pipe, so bemfit is
# still writing when the signal comes. TERM: the temporary is removed; KILL
# cannot be caught: a temporary may stay, never a partial target.
killed_mid_write() { # NAME SIGNAL
    local name=$1 sig=$2
    custom "$name" || return 0
    rm -f out_killed.csv out_killed.csv.tmp??????
    # In a subshell, so that the shell's "Killed" notice goes to /dev/null.
    ({ head -n 200 big.csv; sleep 2; tail -n +201 big.csv; } |
        timeout -s "$sig" 1 "$BEMFIT" sums --steps 16 --elements 4 -o out_killed.csv - \
            >/dev/null 2>err) 2>/dev/null
    local rc=$? problems=()
    [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ] || problems+=("exit $rc: bemfit was not killed by the test")
    [ -e out_killed.csv ] && problems+=("a partial out_killed.csv exists")
    if [ "$sig" = TERM ] && compgen -G 'out_killed.csv.tmp??????' >/dev/null; then
        problems+=("the temporary was left behind after SIGTERM")
    fi
    # The stray temporary of SIGKILL shows that the kill did come mid-write.
    if [ "$sig" = KILL ] && ! compgen -G 'out_killed.csv.tmp??????' >/dev/null; then
        problems+=("no temporary: bemfit was not writing yet when killed")
    fi
    rm -f out_killed.csv out_killed.csv.tmp??????
    if [ ${#problems[@]} -eq 0 ]; then pass; else fail "$name" "${problems[@]}"; fi
}
killed_mid_write "killed by SIGTERM mid-write" TERM
killed_mid_write "killed by SIGKILL mid-write" KILL

# Killed while it copies standard input (diagnose reads it twice): the copy
# goes with the run.
if custom "killed while spooling standard input: the copy is removed"; then
    rm -rf spool_tmp && mkdir spool_tmp
    ({ head -n 200 big.csv; sleep 2; tail -n +201 big.csv; } |
        TMPDIR=$PWD/spool_tmp timeout -s TERM 1 "$BEMFIT" diagnose -q - >/dev/null 2>err) 2>/dev/null
    rc=$?
    left=$(ls spool_tmp)
    if [ "$rc" -eq 124 ] && [ -z "$left" ]; then pass
    else fail "spool killed by SIGTERM" "exit $rc (124 expected), left in TMPDIR: ${left:-nothing}"; fi
    rm -rf spool_tmp
fi

# A closed pipe ends the run quietly: status 0 or 141 (SIGPIPE), no message.
if custom "closed pipe"; then
    run_bemfit sums big.csv 2>err | head -n 1 >/dev/null
    rc=${PIPESTATUS[0]}
    if { [ "$rc" -eq 0 ] || [ "$rc" -eq 141 ]; } && [ ! -s err ]; then
        pass
    else
        fail "closed pipe: exit $rc" "stderr: $(head -c 300 err)"
    fi
fi
if custom "closed pipe, fit"; then
    run_bemfit fit --json wb.csv 2>err | head -c 10 >/dev/null
    rc=${PIPESTATUS[0]}
    if { [ "$rc" -eq 0 ] || [ "$rc" -eq 141 ]; } && [ ! -s err ]; then pass; else fail "closed pipe, fit: exit $rc" "stderr: $(head -c 300 err)"; fi
fi

if [ -w /dev/full ]; then
    # check sends standard output to ./out, so these go through sh -c.
    full() { run_bemfit "$@" >/dev/full; }
    check_full() { # NAME ARGS...
        local name=$1
        shift
        selected "$name" || return 0
        N_BAD=$((N_BAD + 1))
        full "$@" 2>err
        local rc=$?
        if [ "$rc" -eq 1 ] && grep -Eq "^bemfit [a-z]+: .*No space left on device$" err &&
            [ "$(wc -l <err)" -eq 1 ]; then
            pass
        else
            fail "$name: exit $rc" "stderr: $(head -c 300 err)"
        fi
    }
    check_full "sums to a full disk" sums wb.csv
    check_full "big sums to a full disk" sums big.csv
    check_full "fit to a full disk" fit wb.csv
    check_full "fit --json to a full disk" fit --json wb.csv
    check_full "predict to a full disk" predict --hover --summary
    check_full "help to a full disk" --help
    check "-o /dev/full" 1 "^bemfit sums: /dev/full: write error: No space left on device$" \
        -- sums -o /dev/full wb.csv
    if custom "-o /dev/full leaves the device alone"; then
        if [ -c /dev/full ]; then pass; else fail "-o /dev/full replaced the device node"; fi
    fi
fi

# Numbers: the shortest text that reads back (FORMAT.md), in every writer:
# CSV of sums, JSON of fit, a simulated wingbeat table. Python's repr is an
# independent shortest round-trip; each field must have as few significant
# digits as repr and read back to the same double.
if custom "numbers: shortest form that reads back" --accepted; then
    run_bemfit sums --chord 0.1 wb.csv >num_sums.csv 2>err
    run_bemfit fit --json wb.csv >num_fit.json 2>>err
    run_bemfit simulate --insects 2 --sequences 2 --wingbeats 6 --seed 5 -o num_sim.csv 2>>err
    if msg=$(python3 - num_sums.csv num_fit.json num_sim.csv <<'PY' 2>&1
import re, sys
def digits(t):
    m = t.lstrip('-').split('e')[0].replace('.', '').lstrip('0').rstrip('0')
    return max(len(m), 1)
bad, n = [], 0
for f in sys.argv[1:]:
    text = open(f).read()
    if 'chord=0.1 ' not in text and f.endswith('sums.csv'):
        bad.append(f + ': header lacks chord=0.1')
    for t in re.findall(r'(?<![\w.])-?[0-9]+(?:\.[0-9]+)?(?:e[-+][0-9]+)?(?![\w.])', text):
        n += 1
        v = float(t)
        if digits(t) > digits(repr(v)):
            bad.append(f'{f}: {t} longer than {repr(v)}')
if n < 100 or bad:
    print(n, 'numbers;', bad[:5])
    sys.exit(1)
PY
    ); then pass; else fail "numbers: shortest form that reads back" "$msg" "stderr: $(head -c 300 err)"; fi
    rm -f num_sums.csv num_fit.json num_sim.csv
fi

# A file-size limit (ulimit -f) makes the write fail with EFBIG instead of
# killing the run by SIGXFSZ: one message, exit 1, no temporary left.
for xfsz_cmd in "sums -o xfsz.csv wb.csv" "predict -o xfsz.csv wb.csv"; do
    if custom "ulimit -f: bemfit ${xfsz_cmd%% *} fails cleanly"; then
        rm -f xfsz.csv
        # shellcheck disable=SC2086 # the command's words
        (ulimit -f 8 && run_bemfit $xfsz_cmd) >/dev/null 2>err
        rc=$?
        if [ "$rc" -eq 1 ] && grep -q "xfsz.csv: write error: File too large" err &&
            ! compgen -G 'xfsz.csv*' >/dev/null; then
            pass
        else
            fail "ulimit -f: bemfit $xfsz_cmd" "exit $rc" "stderr: $(head -c 300 err)" \
                "left: $(echo xfsz.csv*)"
            rm -f xfsz.csv*
        fi
    fi
done

# Every file a command names is checked before any work (options.h,
# cli_file_role): standard input once, standard output for one result, no
# output onto an input, no two outputs onto one file; and every file written
# into an output directory is checked against the inputs as it is written.
rm -rf clash_dir clash_dir2 clash_dir3 && mkdir clash_dir clash_dir2 clash_dir3
cp wb.csv clash_dir/sequence.csv && cp wb.csv clash_dir/sequence.csv.orig
cp wb.csv clash_dir2/screen.csv && cp wb.csv clash_dir2/screen.csv.orig
cp wing.csv clash_dir3/sequence.csv && cp wing.csv clash_dir3/sequence.csv.orig
ln -sf wb.csv clash_link.csv
cp wb.csv clash_ro.csv && cp wb.csv clash_ro.csv.orig && chmod 444 clash_ro.csv
cp wb.csv clash_wb.csv && cp wb.csv clash_wb.csv.orig
check_table 2 --stdout-empty --no-tmp <<'EOF'
standard input twice: DATA and --wing | ^bemfit fit: DATA and --wing both read standard input, which can be read only once | fit - --wing -
standard output twice: --json and --residuals - | ^bemfit fit: --residuals -: standard output already carries the results; give --residuals a file | fit --json --residuals - wb.csv
standard output twice: table and --truth - | ^bemfit simulate: --truth -: standard output already carries the results | simulate --wingbeats 8 --sequences 2 --insects 1 --truth -
two outputs, one file | ^bemfit simulate: --truth and --output name the same file 'clash_new\.csv': one would replace the other | simulate --wingbeats 8 --sequences 2 --insects 1 --truth clash_new.csv -o clash_new.csv
two outputs, one file by another name | ^bemfit simulate: --truth and --output name the same file | simulate --wingbeats 8 --sequences 2 --insects 1 --truth ./clash_new.csv -o ../"${PWD##*/}"/clash_new.csv
output through a symbolic link onto DATA | ^bemfit sums: --output 'clash_link\.csv' is an input file \(DATA\); it would be replaced | sums -o clash_link.csv wb.csv
--wingbeat FILE as the output | ^bemfit predict: --output 'wb\.csv' is an input file \(--wingbeat\) | predict --wingbeat wb.csv -o wb.csv
EOF
check "two outputs onto one file: nothing written" 2 "name the same file" --no-file clash_new.csv \
    -- simulate --wingbeats 8 --sequences 2 --insects 1 --truth clash_new.csv -o clash_new.csv
check "write-protected output is not replaced" 1 "^bemfit sums: clash_ro\.csv: write-protected file, not replaced$" \
    --intact clash_ro.csv --no-tmp -- sums -o clash_ro.csv wb.csv
check_table 1 --no-tmp <<'EOF'
plot --svg DIR with DATA in DIR | ^bemfit plot: clash_dir/sequence\.csv: is the input 'clash_dir/sequence\.csv' of this run; not replaced$ | plot --svg clash_dir clash_dir/sequence.csv
diagnose --csv DIR with DATA in DIR | ^bemfit diagnose: clash_dir2/screen\.csv: is the input 'clash_dir2/screen\.csv' of this run | diagnose --csv clash_dir2 clash_dir2/screen.csv
report -o DIR with --wing in DIR | ^bemfit report: clash_dir3/sequence\.csv: is the input 'clash_dir3/sequence\.csv' of this run | report -q -o clash_dir3 --wing clash_dir3/sequence.csv wb.csv
EOF
if custom "directory outputs leave their inputs intact"; then
    if cmp -s clash_dir/sequence.csv clash_dir/sequence.csv.orig && cmp -s clash_dir2/screen.csv clash_dir2/screen.csv.orig &&
        cmp -s clash_dir3/sequence.csv clash_dir3/sequence.csv.orig; then pass; else fail "directory outputs leave their inputs intact"; fi
fi
cp wb.csv ./-x.csv
check "-- ends the options" 0 "" --accepted --stdout-regex 'C_Pa' -- fit -- -x.csv
rm -f ./-x.csv
chmod 644 clash_ro.csv
rm -rf clash_dir clash_dir2 clash_dir3 clash_link.csv clash_ro.csv clash_ro.csv.orig clash_wb.csv clash_wb.csv.orig clash_new.csv

# Two-pass commands and a pipe (FIFO, process substitution): read once into
# a temporary file, or refused clearly; never a hang.
if command -v mkfifo >/dev/null; then
    for fifo_cmd in "plot --svg fifo_svg" "ablate" "subsample --draws 200" "report -o fifo_rep" "diagnose"; do
        if custom "FIFO to ${fifo_cmd%% *} is read once" --accepted; then
            rm -rf fifo.csv fifo_svg fifo_rep && mkfifo fifo.csv
            cat wb.csv >fifo.csv & fifo_pid=$!
            # shellcheck disable=SC2086 # the command's words
            run_bemfit $fifo_cmd fifo.csv >out 2>err
            rc=$?
            kill "$fifo_pid" 2>/dev/null; wait "$fifo_pid" 2>/dev/null
            if [ "$rc" -eq 0 ]; then pass; else fail "FIFO to $fifo_cmd" "exit $rc" "stderr: $(tail -c 300 err)"; fi
            rm -rf fifo.csv fifo_svg fifo_rep
        fi
    done
    # The report's screen reads the table again, from the copy of standard input.
    if custom "report of standard input screens the terms"; then
        rm -rf rep_stdin_screen
        run_bemfit report - --draws 200 -o rep_stdin_screen -q <wb.csv >/dev/null 2>err
        if grep -q 'Selected model (missing effects)' rep_stdin_screen/index.html 2>/dev/null; then pass
        else fail "report - without its screen" "$(tail -c 300 err)"; fi
    fi
fi
