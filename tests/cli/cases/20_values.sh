# shellcheck shell=bash
# Field values of a wingbeat table.

check_table 1 --stdout-empty <<'EOF'
non-numeric field | ^bemfit fit: nonnum\.csv:3:[0-9]+: column 'mass_mg': expected a number, got "abc"$ | fit nonnum.csv
empty required field | ^bemfit fit: empty_mass\.csv:3:[0-9]+: column 'mass_mg': expected a number.*, got an empty field$ | fit empty_mass.csv
empty c0 | ^bemfit fit: empty_c0\.csv:3:[0-9]+: column 'phiR_c0': expected a number, got an empty field$ | fit empty_c0.csv
EOF
# Commands that read their data twice copy standard input to a temporary
# file; what they say of it names standard input, never the copy.
check "read twice from stdin: report" 1 "^bemfit report: <stdin>:3:[0-9]+: column 'mass_mg': expected a number, got \"abc\"$" \
    --stdout-empty --stdin nonnum.csv -- report - -q -o rep_stdin
check "read twice from stdin: ablate" 1 "^bemfit ablate: <stdin>:3:[0-9]+: column 'mass_mg': expected a number, got \"abc\"$" \
    --stdout-empty --stdin nonnum.csv -- ablate - -q
check "read twice from stdin: an unknown sequence" 1 "^bemfit plot: <stdin>: no flight sequence 'NOPE'$" \
    --stdout-empty --stdin wb.csv -- plot - --sequence NOPE --svg plot_stdin -q
# A mistyped --sequence is found on loading, not after the whole report.
if custom "report: an unknown sequence before the analyses"; then
    run_bemfit report wb.csv --sequence NOPE -o rep_noseq >/dev/null 2>err
    rc=$?
    if [ "$rc" -eq 1 ] && grep -q "^bemfit report: wb\.csv: no flight sequence 'NOPE'$" err &&
        ! grep -q '\[2/8\]' err && [ ! -e rep_noseq ]; then pass
    else fail "report --sequence NOPE" "exit $rc" "$(tail -c 300 err)"; fi
fi
check "read twice from stdin: calibrate of a sums table" 1 \
    "^bemfit calibrate: <stdin>: a sums table has no kinematics; calibration needs a wingbeat table$" \
    --stdout-empty --stdin sums.csv -- calibrate - -q
TMPDIR=$PWD/no_such_dir check "read twice from stdin: no room for the copy" 1 \
    "^bemfit diagnose: cannot create a temporary file in .*/no_such_dir \(TMPDIR\) to copy <stdin> into: No such file or directory$" \
    --stdout-empty --stdin wb.csv -- diagnose - -q
check "read twice from stdin: diagnose" 1 "^bemfit diagnose: <stdin>:3:[0-9]+: column 'mass_mg': expected a number, got \"abc\"$" \
    --stdout-empty --stdin nonnum.csv -- diagnose - -q
check "empty harmonic coefficient is zero" 0 "" --accepted -- fit empty_b4.csv
check_table 1 --stdout-empty <<'EOF'
nan | ^bemfit fit: nan\.csv:3:[0-9]+: column 'phiR_a1': expected a number, got "nan"$ | fit nan.csv
NaN | ^bemfit fit: NaN\.csv:3:[0-9]+: column 'phiR_a1': expected a number, got "NaN"$ | fit NaN.csv
inf | ^bemfit fit: inf\.csv:3:[0-9]+: column 'phiR_a1': expected a number, got "inf"$ | fit inf.csv
EOF
check "-inf" 1 "^bemfit sums: neg_inf\.csv:3:[0-9]+: column 'phiR_a1': expected a number, got \"-inf\"$" \
    -- sums neg_inf.csv
check_table 1 --stdout-empty <<'EOF'
Infinity | ^bemfit fit: Infinity\.csv:3:[0-9]+: column 'phiR_a1': expected a number, got "Infinity"$ | fit Infinity.csv
overflowing number 1e999 | ^bemfit fit: overflow\.csv:3:[0-9]+: column 'phiR_a1': expected a finite number \(this one overflows\), got "1e999"$ | fit overflow.csv
overflowing negative number | ^bemfit fit: neg_overflow\.csv:3:[0-9]+: column 'period_ms': expected a finite number \(this one overflows\), got "-1e999"$ | fit neg_overflow.csv
hex float | ^bemfit fit: hex\.csv:3:[0-9]+: column 'phiR_a1': expected a number, got "0x1p4"$ | fit hex.csv
number with a unit | ^bemfit fit: trailing_text\.csv:3:[0-9]+: column 'wing_length_mm': expected a number( > 0)?, got "10\.4mm"$ | fit trailing_text.csv
fractional wingbeat index | ^bemfit fit: wingbeat_fraction\.csv:3:[0-9]+: column 'wingbeat': expected an integer wingbeat index, got "2\.5"$ | fit wingbeat_fraction.csv
empty id | ^bemfit fit: empty_insect\.csv:3:1: column 'insect': expected an id, got an empty field$ | fit empty_insect.csv
partly empty force triple | ^bemfit fit: force_partial\.csv:2:[0-9]+: column 'Fy_mN': .*all given or all empty | fit force_partial.csv
EOF

for c in period_ms mass_mg rho_kgm3 wing_length_mm; do
    for v in 0 -1; do
        check "$c = $v" 1 \
            "^bemfit fit: ${c}_$v\.csv:3:[0-9]+: column '$c': expected a number > 0, got \"$v\"$" \
            --stdout-empty -- fit "${c}_$v.csv"
    done
done

check_table 0 <<'EOF'
period in seconds | ^bemfit fit: warning: period_seconds\.csv:2: period_ms = .* looks like seconds, not milliseconds \(multiply by 1000\?\)$ | fit period_seconds.csv
wing length in metres | ^bemfit fit: warning: length_metres\.csv:2: wing_length_mm = .* looks like metres, not millimetres \(multiply by 1000\?\)$ | fit length_metres.csv
angles in radians | ^bemfit fit: warning: radians\.csv:2: .* looks like radians; angles must be in degrees \(multiply by 57\.2958\?\)$ | fit radians.csv
EOF
check "values giving non-finite sums" 1 \
    "^bemfit fit: nonfinite_sums\.csv:3: blade-element sums are not finite" --stdout-empty \
    -- fit nonfinite_sums.csv
check "values giving non-finite sums (sums)" 1 \
    "^bemfit sums: nonfinite_sums\.csv:3: blade-element sums are not finite" \
    -- sums nonfinite_sums.csv
# Least squares reads the table without instruments: the failing row is
# numbered among the rows alone, not among rows and their instruments.
check "values giving non-finite sums (least squares)" 1 \
    "^bemfit fit: nonfinite_sums\.csv:3: blade-element sums are not finite" --stdout-empty \
    -- fit --estimator ols nonfinite_sums.csv
# Finite inputs whose products overflow (issue 16): an error naming the row and
# the quantity, never "MSE inf" with exit 0; absurd magnitudes warn first.
check_table 1 --stdout-empty <<'EOF'
mass of 1e308 mg | ^bemfit fit: huge_mass\.csv:3: F_meas [XYZ] = .* mN is beyond 1e\+100 mN \(mass_mg times the body acceleration\)$ | fit -q huge_mass.csv
density of 1e308 | ^bemfit fit: huge_rho\.csv:3: Sigma_Pa [XYZ] of the right wing = .* is beyond 1e\+100 mN | fit -q huge_rho.csv
mass of 1e308 mg, least squares | ^bemfit fit: huge_mass\.csv:3: F_meas [XYZ] = .* mN is beyond 1e\+100 mN | fit -q --estimator ols huge_mass.csv
EOF
# sums writes the rows before the failing one, as for any failing row.
check "mass of 1e308 mg (sums)" 1 "^bemfit sums: huge_mass\.csv:3: F_meas" -- sums -q huge_mass.csv
check_table 0 <<'EOF'
mass of 1e6 mg | ^bemfit fit: warning: heavy_mass\.csv:3: mass_mg = 1e\+06 is outside the plausible range 0\.01 to 100000 mg \(FORMAT\.md\)$ | fit heavy_mass.csv
density of 1e4 | ^bemfit fit: warning: dense_air\.csv:2: rho_kgm3 = 10000 is outside the plausible range 0\.01 to 2000 kg/m\^3 | fit dense_air.csv
EOF
check "period of 1e-300 ms" 1 "^bemfit fit: tiny_period\.csv:3: .*not finite" --stdout-empty \
    -- fit tiny_period.csv
