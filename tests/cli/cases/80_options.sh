# shellcheck shell=bash
# Options: out of range, unknown, missing values. Exit 2 with a hint.

check "--steps 0" 2 "^bemfit sums: --steps: expected an integer in 16\.\.[0-9]+, got '0'$" --stdout-empty \
    -- sums --steps 0 wb.csv
check "--steps below the minimum" 2 "^bemfit fit: --steps: expected an integer in 16\.\.[0-9]+, got '2'$" --stdout-empty \
    -- fit --steps 2 wb.csv
check "--steps abc" 2 "^bemfit fit: --steps: expected an integer in 16\.\.[0-9]+, got 'abc'$" --stdout-empty \
    -- fit --steps=abc wb.csv
check "--steps too large" 2 "^bemfit fit: --steps: expected an integer in 16\.\.[0-9]+, got '99999999999'$" \
    --stdout-empty -- fit --steps 99999999999 wb.csv
check "--elements -1" 2 "^bemfit sums: --elements: expected an integer in 1\.\.[0-9]+, got '-1'$" \
    --stdout-empty -- sums --elements -1 wb.csv
check "--chord 1.5" 2 "^bemfit fit: --chord: expected a chord fraction in \[0, 1\], got '1\.5'$" \
    --stdout-empty -- fit --chord 1.5 wb.csv
check "--chord -0.1" 2 "^bemfit fit: --chord: expected a chord fraction in \[0, 1\], got '-0\.1'$" \
    --stdout-empty -- fit --chord -0.1 wb.csv
check "--chord nan" 2 "^bemfit predict: --chord: expected a number, got 'nan'$" --stdout-empty \
    -- predict --hover --chord nan
check "unknown option" 2 "^bemfit sums: unknown option '--bogus'$" --stdout-empty -- sums --bogus wb.csv
check "missing option value" 2 "^bemfit sums: option '--steps' needs a value$" --stdout-empty \
    -- sums wb.csv --steps
check "missing --residuals value" 2 "^bemfit fit: option '--residuals' needs a value$" --stdout-empty \
    -- fit wb.csv --residuals
check "missing DATA" 2 "^bemfit fit: missing DATA" --stdout-empty -- fit
check "two DATA files" 2 "^bemfit sums: more than one DATA file \('wb\.csv', 'sums\.csv'\)$" --stdout-empty \
    -- sums wb.csv sums.csv
check "--coef malformed" 2 "^bemfit predict: --coef: expected CPA,CD0" --stdout-empty -- predict --hover --coef 2.7
check "--coef not a number" 2 "^bemfit predict: --coef: expected a number, got 'x'$" --stdout-empty \
    -- predict --hover --coef 2.7,x
check "--history 0" 2 "^bemfit predict: --history: expected an integer in 1\.\.[0-9]+, got '0'$" \
    --stdout-empty -- predict --history 0 wb.csv
check "--history beyond the table" 1 "^bemfit predict: wb\.csv:25: --history 99: the table ends after 24 rows$" \
    --stdout-empty -- predict --history 99 wb.csv
check "predict: both --hover and DATA" 2 "^bemfit predict: give either --hover or a DATA file$" \
    --stdout-empty -- predict --hover wb.csv
check "unknown command" 2 "^bemfit: unknown command 'fti'$" --stdout-empty -- fti wb.csv
check "-o is the input" 2 "^bemfit sums: --output 'in_place\.csv' is an input file \(DATA\); it would be replaced$" \
    --stdout-empty --intact in_place.csv -- sums -o in_place.csv in_place.csv
check "--residuals is the wing" 2 "^bemfit fit: --residuals 'wing\.csv' is an input file" \
    --stdout-empty -- fit wb.csv --wing wing.csv --residuals wing.csv
