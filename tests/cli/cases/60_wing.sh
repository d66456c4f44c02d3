# shellcheck shell=bash
# Wing shape tables (--wing).

W=(sums wb.csv --wing)
check "golden wing shape" 0 "" --accepted -- "${W[@]}" wing.csv
check "wing: not ascending" 1 \
    "^bemfit sums: wing_not_ascending\.csv:6:1: column 'r_hat': expected a value above the previous station's 0\.1 \(strictly ascending\), got \"0\.075\"$" \
    --stdout-empty -- "${W[@]}" wing_not_ascending.csv
check "wing: repeated station" 1 \
    "^bemfit sums: wing_dup_station\.csv:5:1: column 'r_hat': expected a value above .* got \"0\.050\"$" \
    --stdout-empty -- "${W[@]}" wing_dup_station.csv
check "wing: does not start at 0" 1 \
    "^bemfit sums: wing_not_from_0\.csv:2:1: column 'r_hat': expected 0 at the first station \(the hinge\), got \"0\.025\"$" \
    --stdout-empty -- "${W[@]}" wing_not_from_0.csv
check "wing: does not end at 1" 1 \
    "^bemfit sums: wing_not_to_1\.csv:41: column 'r_hat': the last station must be the wing tip, r_hat = 1, got 0\.975$" \
    --stdout-empty -- "${W[@]}" wing_not_to_1.csv
check "wing: beyond the tip" 1 \
    "^bemfit sums: wing_above_1\.csv:42:1: column 'r_hat': expected a span station in \[0, 1\], got \"1\.5\"$" \
    --stdout-empty -- "${W[@]}" wing_above_1.csv
check "wing: negative chord" 1 \
    "^bemfit sums: wing_neg_chord\.csv:7:[0-9]+: column 'c_hat': expected a chord >= 0, got \"-0\.1\"$" \
    --stdout-empty -- "${W[@]}" wing_neg_chord.csv
check "wing: non-numeric" 1 \
    "^bemfit fit: wing_nonnum\.csv:7:[0-9]+: column 'c_hat': expected a finite number, got \"n/a\"$" \
    --stdout-empty -- fit wb.csv --wing wing_nonnum.csv
check "wing: missing column" 1 "^bemfit sums: wing_missing_column\.csv:1: missing required column 'xle_hat'$" \
    --stdout-empty -- "${W[@]}" wing_missing_column.csv
check "wing: duplicated column" 1 \
    "^bemfit sums: wing_dup_column\.csv:1:[0-9]+: column 'c_hat': duplicated column name$" \
    --stdout-empty -- "${W[@]}" wing_dup_column.csv
check "wing: one station" 1 "^bemfit sums: wing_one_station\.csv:2: column 'r_hat': the last station must be the wing tip" \
    --stdout-empty -- "${W[@]}" wing_one_station.csv
check "wing: header only" 1 "^bemfit sums: wing_header_only\.csv: no stations after the header$" \
    --stdout-empty -- "${W[@]}" wing_header_only.csv
check "wing: empty file" 1 "^bemfit sums: wing_empty\.csv: empty file, expected a header row$" \
    --stdout-empty -- "${W[@]}" wing_empty.csv
check "wing: ragged row" 1 "^bemfit sums: wing_ragged\.csv:7: expected 3 fields as in the header, got 2$" \
    --stdout-empty -- "${W[@]}" wing_ragged.csv
check "wing: directory" 1 "^bemfit predict: a_directory\.csv: is a directory, expected a file$" \
    --stdout-empty -- predict --hover --wing a_directory.csv
