# shellcheck shell=bash
# Field values of a wingbeat table.

check "non-numeric field" 1 \
    "^bemfit fit: nonnum\.csv:3:[0-9]+: column 'mass_mg': expected a number, got \"abc\"$" \
    --stdout-empty -- fit nonnum.csv
check "empty required field" 1 \
    "^bemfit fit: empty_mass\.csv:3:[0-9]+: column 'mass_mg': expected a number.*, got an empty field$" \
    --stdout-empty -- fit empty_mass.csv
check "empty c0" 1 \
    "^bemfit fit: empty_c0\.csv:3:[0-9]+: column 'phiR_c0': expected a number, got an empty field$" \
    --stdout-empty -- fit empty_c0.csv
check "empty harmonic coefficient is zero" 0 "" --accepted -- fit empty_b4.csv
check "nan" 1 "^bemfit fit: nan\.csv:3:[0-9]+: column 'phiR_a1': expected a number, got \"nan\"$" \
    --stdout-empty -- fit nan.csv
check "NaN" 1 "^bemfit fit: NaN\.csv:3:[0-9]+: column 'phiR_a1': expected a number, got \"NaN\"$" \
    --stdout-empty -- fit NaN.csv
check "inf" 1 "^bemfit fit: inf\.csv:3:[0-9]+: column 'phiR_a1': expected a number, got \"inf\"$" \
    --stdout-empty -- fit inf.csv
check "-inf" 1 "^bemfit sums: neg_inf\.csv:3:[0-9]+: column 'phiR_a1': expected a number, got \"-inf\"$" \
    -- sums neg_inf.csv
check "Infinity" 1 "^bemfit fit: Infinity\.csv:3:[0-9]+: column 'phiR_a1': expected a number, got \"Infinity\"$" \
    --stdout-empty -- fit Infinity.csv
check "overflowing number 1e999" 1 \
    "^bemfit fit: overflow\.csv:3:[0-9]+: column 'phiR_a1': expected a finite number \(this one overflows\), got \"1e999\"$" \
    --stdout-empty -- fit overflow.csv
check "overflowing negative number" 1 \
    "^bemfit fit: neg_overflow\.csv:3:[0-9]+: column 'period_ms': expected a finite number \(this one overflows\), got \"-1e999\"$" \
    --stdout-empty -- fit neg_overflow.csv
check "hex float" 1 "^bemfit fit: hex\.csv:3:[0-9]+: column 'phiR_a1': expected a number, got \"0x1p4\"$" \
    --stdout-empty -- fit hex.csv
check "number with a unit" 1 \
    "^bemfit fit: trailing_text\.csv:3:[0-9]+: column 'wing_length_mm': expected a number( > 0)?, got \"10\.4mm\"$" \
    --stdout-empty -- fit trailing_text.csv
check "fractional wingbeat index" 1 \
    "^bemfit fit: wingbeat_fraction\.csv:3:[0-9]+: column 'wingbeat': expected an integer wingbeat index, got \"2\.5\"$" \
    --stdout-empty -- fit wingbeat_fraction.csv
check "empty id" 1 "^bemfit fit: empty_insect\.csv:3:1: column 'insect': expected an id, got an empty field$" \
    --stdout-empty -- fit empty_insect.csv
check "partly empty force triple" 1 \
    "^bemfit fit: force_partial\.csv:2:[0-9]+: column 'Fy_mN': .*all given or all empty" \
    --stdout-empty -- fit force_partial.csv

for c in period_ms mass_mg rho_kgm3 wing_length_mm; do
    for v in 0 -1; do
        check "$c = $v" 1 \
            "^bemfit fit: ${c}_$v\.csv:3:[0-9]+: column '$c': expected a number > 0, got \"$v\"$" \
            --stdout-empty -- fit "${c}_$v.csv"
    done
done

check "period in seconds" 0 \
    "^bemfit fit: warning: period_seconds\.csv:2: period_ms = .* looks like seconds, not milliseconds \(multiply by 1000\?\)$" \
    -- fit period_seconds.csv
check "wing length in metres" 0 \
    "^bemfit fit: warning: length_metres\.csv:2: wing_length_mm = .* looks like metres, not millimetres \(multiply by 1000\?\)$" \
    -- fit length_metres.csv
check "angles in radians" 0 \
    "^bemfit fit: warning: radians\.csv:2: .* looks like radians; angles must be in degrees \(multiply by 57\.2958\?\)$" \
    -- fit radians.csv
check "values giving non-finite sums" 1 \
    "^bemfit fit: nonfinite_sums\.csv:3: blade-element sums are not finite" --stdout-empty \
    -- fit nonfinite_sums.csv
check "values giving non-finite sums (sums)" 1 \
    "^bemfit sums: nonfinite_sums\.csv:3: blade-element sums are not finite" \
    -- sums nonfinite_sums.csv
check "period of 1e-300 ms" 1 "^bemfit fit: tiny_period\.csv:3: .*not finite" --stdout-empty \
    -- fit tiny_period.csv
