# shellcheck shell=bash
# bemfit simulate and bemfit power: the written table carries the truth
# exactly, outputs are reproducible on any thread count and atomic, gzip
# works, the true reference point gives the lowest MSE, and bad options are
# usage errors that leave no output.

# within A B TOL: |A - B| <= TOL
within() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= t) }'; }

if custom "simulate: noise-free data fit to the truth" --accepted; then
    if run_bemfit simulate --wingbeats 600 --noise 0,0,0 --seed 4 -q -o nf.csv &&
        run_bemfit fit -q --json nf.csv >nf.json; then
        cpa=$(json_num nf.json C_Pa) cd0=$(json_num nf.json C_D0) mse=$(json_num nf.json MSE_mN2)
        within "$cpa" 2.70 1e-8 && within "$cd0" 0.15 1e-8 && within "$mse" 0 1e-20 && pass ||
            fail "noise-free fit: C_Pa $cpa, C_D0 $cd0, MSE $mse (truth 2.70, 0.15, 0)"
    else
        fail "noise-free simulate | fit did not run"
    fi
fi

# Same seed, same bytes, on any thread count; gzip holds the same table;
# --truth is JSON with the parameters and one entry per wingbeat.
check "simulate, 1 thread" 0 "" --stdout-empty --no-tmp \
    -- simulate --wingbeats 900 --seed 9 --threads 1 -q -o sim_a.csv --truth sim_a.json
check "simulate, 2 threads, gzip" 0 "" --stdout-empty --no-tmp \
    -- simulate --wingbeats 900 --seed 9 --threads 2 -q -o sim_b.csv.gz --truth sim_b.json
check "simulate to standard output" 0 "" --stdout-same sim_a.csv \
    -- simulate --wingbeats 900 --seed 9 --threads 2 -q
if custom "simulate: the same seed gives the same table and truth" --accepted; then
    gzip -dc sim_b.csv.gz 2>/dev/null | cmp -s - sim_a.csv && cmp -s sim_a.json sim_b.json && pass ||
        fail "simulate --seed 9: 1 thread and 2 threads (gzip) differ"
fi
if custom "simulate: the truth file" --accepted; then
    [ "$(grep -c '"F_true_mN"' sim_a.json)" -eq 900 ] && grep -q '"seed": 9,' sim_a.json && pass ||
        fail "truth file: wingbeat entries or seed missing"
fi
if custom "simulate: another seed, another table" --accepted; then
    run_bemfit simulate --wingbeats 900 --seed 10 -q 2>/dev/null | cmp -s - sim_a.csv &&
        fail "seeds 9 and 10 give the same table" || pass
fi
check "fit reads the simulated gzip table" 0 "" --stdout-regex "C_Pa" -- fit -q sim_b.csv.gz

# The true reference point gives the lowest MSE of a few.
if custom "simulate --chord 0.6: the lowest MSE at 0.6" --accepted; then
    if run_bemfit simulate --wingbeats 900 --seed 2 --chord 0.6 -q -o ch.csv; then
        best="" best_mse=""
        for f in 0.45 0.6 0.75 0.9; do
            run_bemfit fit -q --json --chord $f ch.csv >ch.json
            m=$(json_num ch.json MSE_mN2)
            if [ -z "$best_mse" ] || awk -v a="$m" -v b="$best_mse" 'BEGIN { exit !(a < b) }'; then
                best=$f best_mse=$m
            fi
        done
        [ "$best" = 0.6 ] && pass || fail "truth chord 0.6: lowest MSE at $best"
    else
        fail "simulate --chord 0.6 did not run"
    fi
fi

check "simulate --stats" 0 "" --stdout-regex 'frequency variance between insects' \
    -- simulate --wingbeats 600 -q -o stats.csv --stats
check "simulate --stats: the base fit" 0 "" --stdout-regex 'R\^2 x_b' \
    -- simulate --wingbeats 600 -q -o stats.csv --stats
check "power" 0 "" --stdout-regex 'detectable at 80 % power' \
    -- power --effect lev=1 --wingbeats 600 --reps 2 -q
check "power --json" 0 "" --stdout-regex '"power":' \
    -- power --effect bodydrag=0 --wingbeats 600 --reps 1 -q --json
# power fits each replicate as `fit` fits its written table: with ivqd and
# its instruments (an OLS fit of this set gives C_D0 0.165, ivqd 0.203).
if custom "power: a replicate's fit is fit's of the same table" --accepted; then
    if run_bemfit simulate --wingbeats 600 --sequences 20 --seed 7 --effect lev=0.5 -q -o pw7.csv &&
        run_bemfit fit -q --json pw7.csv >pw7.json &&
        run_bemfit power --effect lev=0.5 --reps 1 --wingbeats 600 --sequences 20 --seed 7 -q --json >pw7p.json; then
        fit_d0=$(json_num pw7.json C_D0)
        pow_d0=$(awk '/"base"/ { b = 1 } b && /"C_D0"/ { c = 1 } c && /"mean"/ { v = $2; sub(/,$/, "", v); print v; exit }' pw7p.json)
        within "$fit_d0" "$pow_d0" 1e-9 && pass ||
            fail "power's base C_D0 $pow_d0, fit of the same table $fit_d0"
    else
        fail "simulate, fit or power did not run"
    fi
fi

# --preset paper is the documented options, and an option given overrides it.
PAPER="--chord 0.80 --twist-add 50 --twist-sd 12 --twist-jitter 12 --coef-seq 0.08"
if custom "simulate --preset paper: the documented options" --accepted; then
    # shellcheck disable=SC2086
    if run_bemfit simulate --wingbeats 300 --seed 3 -q --preset paper -o pp.csv &&
        run_bemfit simulate --wingbeats 300 --seed 3 -q $PAPER --noise-ar 0.75 \
            --noise 0.172,0.09,0.172 -o pq.csv; then
        cmp -s pp.csv pq.csv && pass || fail "--preset paper differs from its options"
    else
        fail "simulate --preset paper did not run"
    fi
fi
if custom "simulate --preset paper: an option given overrides it" --accepted; then
    # shellcheck disable=SC2086
    if run_bemfit simulate --wingbeats 300 --seed 3 -q --noise-ar 0.3 --preset paper \
        --truth pr.json -o pr.csv; then
        awk -v a="$(json_num pr.json noise_ar)" -v t="$(json_num pr.json twist_add_deg)" \
            'BEGIN { exit !(a + 0 == 0.3 && t + 0 == 50) }' && pass || fail "--noise-ar 0.3 --preset paper: noise_ar $(json_num pr.json noise_ar)"
    else
        fail "simulate --noise-ar 0.3 --preset paper did not run"
    fi
fi
# Each sequence's own coefficients are a real misfit of one coefficient
# pair: without noise the fit no longer reproduces the force.
if custom "simulate --coef-seq: the coefficients differ between sequences" --accepted; then
    if run_bemfit simulate --wingbeats 600 --seed 4 --noise 0,0,0 --coef-seq 0.1 -q -o cs.csv &&
        run_bemfit fit -q --json --estimator ols cs.csv >cs.json 2>/dev/null ||
        run_bemfit fit -q --json cs.csv >cs.json; then
        awk -v m="$(json_num cs.json MSE_mN2)" 'BEGIN { exit !(m > 1e-4) }' && pass ||
            fail "--coef-seq 0.1 without noise: MSE $(json_num cs.json MSE_mN2), expected > 1e-4"
    else
        fail "simulate --coef-seq did not run"
    fi
fi

# Usage errors exit 2 and leave no output.
for args in "--effect nope=1" "--effect lev=x" "--noise 1,2" "--noise-ar 1" \
    "--wingbeats 10 --sequences 6" "--kin-noise -1" "--coef 2.7" "--bogus" "--preset nope" \
    "--twist-sd 31" "--twist-add 61" "--coef-seq 0.31" "--noise-seq 2.5"; do
    # shellcheck disable=SC2086
    check "simulate $args" 2 "." --no-file never.csv -- simulate $args -o never.csv
done
check "power without --effect" 2 "--effect" -- power --wingbeats 600
