# shellcheck shell=bash
# Wing shape tables (--wing).

W=(sums wb.csv --wing)
check "golden wing shape" 0 "" --accepted -- "${W[@]}" wing.csv
check_table 1 --stdout-empty <<'EOF'
wing: not ascending | ^bemfit sums: wing_not_ascending\.csv:6:1: column 'r_hat': expected a value above the previous station's 0\.1 \(strictly ascending\), got "0\.075"$ | "${W[@]}" wing_not_ascending.csv
wing: repeated station | ^bemfit sums: wing_dup_station\.csv:5:1: column 'r_hat': expected a value above .* got "0\.050"$ | "${W[@]}" wing_dup_station.csv
wing: does not start at 0 | ^bemfit sums: wing_not_from_0\.csv:2:1: column 'r_hat': expected 0 at the first station \(the hinge\), got "0\.025"$ | "${W[@]}" wing_not_from_0.csv
wing: does not end at 1 | ^bemfit sums: wing_not_to_1\.csv:41: column 'r_hat': the last station must be the wing tip, r_hat = 1, got 0\.975$ | "${W[@]}" wing_not_to_1.csv
wing: beyond the tip | ^bemfit sums: wing_above_1\.csv:42:1: column 'r_hat': expected a span station in \[0, 1\], got "1\.5"$ | "${W[@]}" wing_above_1.csv
wing: negative chord | ^bemfit sums: wing_neg_chord\.csv:7:[0-9]+: column 'c_hat': expected a chord c/R in \[0, 10\] \(a fraction of the wing length\), got "-0\.1"$ | "${W[@]}" wing_neg_chord.csv
wing: non-numeric | ^bemfit fit: wing_nonnum\.csv:7:[0-9]+: column 'c_hat': expected a finite number, got "n/a"$ | fit wb.csv --wing wing_nonnum.csv
wing: missing column | ^bemfit sums: wing_missing_column\.csv:1: missing required column 'xle_hat'$ | "${W[@]}" wing_missing_column.csv
wing: duplicated column | ^bemfit sums: wing_dup_column\.csv:1:[0-9]+: column 'c_hat': duplicated column name$ | "${W[@]}" wing_dup_column.csv
wing: one station | ^bemfit sums: wing_one_station\.csv:2: column 'r_hat': the last station must be the wing tip | "${W[@]}" wing_one_station.csv
wing: header only | ^bemfit sums: wing_header_only\.csv: no stations after the header$ | "${W[@]}" wing_header_only.csv
wing: empty file | ^bemfit sums: wing_empty\.csv: empty file, expected a header row$ | "${W[@]}" wing_empty.csv
wing: ragged row | ^bemfit sums: wing_ragged\.csv:7: expected 3 fields as in the header, got 2$ | "${W[@]}" wing_ragged.csv
wing: directory | ^bemfit predict: a_directory\.csv: is a directory, expected a file$ | predict --hover --wing a_directory.csv
EOF
