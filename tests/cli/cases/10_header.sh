# shellcheck shell=bash
# Header of a wingbeat table: required columns, duplicates, coefficient names.
# check NAME EXIT STDERR_REGEX [OPTIONS] -- ARGS (see lib.sh)

check "missing required column" 1 \
    "^bemfit fit: missing_period\.csv:1: missing required column 'period_ms'$" --stdout-empty \
    -- fit missing_period.csv
check "missing id column" 1 \
    "^bemfit sums: missing_sequence\.csv:1: missing required column 'sequence'$" --stdout-empty \
    -- sums missing_sequence.csv
check "missing c0 of a variable" 1 \
    "^bemfit fit: missing_c0\.csv:1: missing required column 'phiR_c0'" --stdout-empty \
    -- fit missing_c0.csv
check "duplicated column" 1 \
    "^bemfit fit: dup_column\.csv:1:[0-9]+: column 'mass_mg': duplicated column name$" \
    --stdout-empty -- fit dup_column.csv
check "empty column name" 1 \
    "^bemfit fit: empty_colname\.csv:1:[0-9]+: column '': empty column name" --stdout-empty \
    -- fit empty_colname.csv
check "hinge group incomplete" 1 \
    "^bemfit fit: hinge_partial\.csv:1: hinge columns come as a group: .* found 1$" \
    --stdout-empty -- fit hinge_partial.csv

# Unknown columns are carried through; one that is a typo of a variable is
# almost certainly a lost coefficient and gets a warning naming the variable.
check "close to a variable: phiRR_a1" 0 \
    "^bemfit fit: warning: close_phiRR\.csv:1:[0-9]+: column 'phiRR_a1': 'phiRR' is not a harmonic variable; did you mean 'phiR'\?" \
    -- fit close_phiRR.csv
check "close to a variable: phir_a1 (case)" 0 \
    "warning: close_phir\.csv:1:[0-9]+: column 'phir_a1': .*did you mean 'phiR'\?" \
    -- sums close_phir.csv
check "close to a variable: omega0_c0 (side letter missing)" 0 \
    "warning: close_omega0\.csv:1:[0-9]+: column 'omega0_c0': .*did you mean 'omega0R' or 'omega0L'\?" \
    -- fit close_omega0.csv
check "unknown column carried through silently" 0 "" --accepted \
    --stdout-regex '^insect,sequence,wingbeat,.*,temperature_C$' -- sums unknown_column.csv

check "invalid coefficient phiR_p4" 1 \
    "^bemfit fit: bad_p4\.csv:1:[0-9]+: column 'phiR_p4': not a coefficient of a harmonic variable" \
    --stdout-empty -- fit bad_p4.csv
check "invalid coefficient phiR_a0" 1 \
    "^bemfit fit: bad_a0\.csv:1:[0-9]+: column 'phiR_a0': not a coefficient" --stdout-empty \
    -- fit bad_a0.csv
check "invalid coefficient phiR_c1" 1 \
    "^bemfit sums: bad_c1\.csv:1:[0-9]+: column 'phiR_c1': not a coefficient" --stdout-empty \
    -- sums bad_c1.csv
check "harmonic order beyond the limit" 1 \
    "^bemfit fit: bad_order\.csv:1:[0-9]+: column 'phiR_a100000': harmonic order above the limit of [0-9]+$" \
    --stdout-empty -- fit bad_order.csv
