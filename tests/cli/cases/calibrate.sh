# shellcheck shell=bash
# bemfit calibrate: a small design gives a verdict, the replicas are a
# function of the seed alone (any thread count), and what cannot give a
# noise model or a body response is a located error.

if custom "calibrate: simulated data" --accepted; then
    if run_bemfit simulate --wingbeats 400 --seed 2 -q -o cal.csv; then pass; else
        fail "simulate for calibrate did not run"
    fi
fi
check "calibrate: a verdict" 0 "" --stdout-regex '^verdict: intervals (NOT )?trustworthy on this design$' \
    -- calibrate --reps 20 -q cal.csv
check "calibrate --json" 0 "" --stdout-regex '"trustworthy": (true|false)' \
    -- calibrate --reps 20 -q --json cal.csv
if custom "calibrate: the same seed, the same replicas on 1 and 2 threads" --accepted; then
    run_bemfit calibrate --reps 12 --seed 5 -q --threads 1 cal.csv >cal1.txt
    run_bemfit calibrate --reps 12 --seed 5 -q --threads 2 cal.csv >cal2.txt
    run_bemfit calibrate --reps 12 --seed 6 -q --threads 2 cal.csv >cal3.txt
    if ! cmp -s cal1.txt cal2.txt; then fail "--threads 1 and 2 differ"
    elif cmp -s cal1.txt cal3.txt; then fail "seeds 5 and 6 give the same replicas"
    else pass; fi
fi

# Sequences that differ by more than the noise (the preset gives each its
# own factor on both coefficients): a note names the coefficient; data
# whose sequences share the coefficients get none.
if custom "calibrate: preset data" --accepted; then
    run_bemfit simulate --preset paper --wingbeats 1500 --sequences 30 --insects 6 --seed 1 -q \
        -o cal_preset.csv && pass || fail "simulate --preset paper for calibrate did not run"
fi
check "calibrate: sequences that differ more than the noise" 0 "" \
    --stdout-regex "^note: the data's s\.e\. of C_Pa, [0-9.]+, is [0-9.]+ times the replicas'" \
    -- calibrate --reps 10 -q cal_preset.csv
if custom "calibrate: no note when the sequences share the coefficients" --accepted; then
    run_bemfit calibrate --reps 20 -q cal.csv >cal_nonote.txt
    if grep -q '^note:' cal_nonote.txt; then fail "a note on data without spread between sequences"
    else pass; fi
fi

# What cannot be calibrated.
check "calibrate --reps 0" 2 "--reps" -- calibrate --reps 0 cal.csv
if custom "calibrate: too few wingbeats"; then
    run_bemfit simulate --wingbeats 16 --sequences 8 --seed 2 -q -o cal_small.csv && pass ||
        fail "simulate of 16 wingbeats did not run"
fi
check "calibrate: 16 wingbeats" 1 "^bemfit calibrate: 16 wingbeats: a noise model needs at least 20$" \
    --stdout-empty -- calibrate -q cal_small.csv
if custom "calibrate: no sequence of two wingbeats"; then
    # Every wingbeat its own sequence: no successive pairs for the AR(1).
    awk -F, 'BEGIN { OFS = "," } /^#/ || !h { if (!/^#/) h = 1; print; next } { $2 = $2 "-" NR; print }' \
        cal.csv >cal_single.csv && pass || fail "could not write cal_single.csv"
fi
check "calibrate: no successive wingbeats" 1 "^bemfit calibrate: 0 pairs of successive wingbeats" \
    --stdout-empty -- calibrate -q cal_single.csv
if custom "calibrate: a sums table"; then
    run_bemfit sums -q cal.csv >cal_sums.csv && pass || fail "sums did not run"
fi
check "calibrate: a sums table" 1 "needs a wingbeat table" --stdout-empty -- calibrate -q cal_sums.csv
