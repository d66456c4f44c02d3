# shellcheck shell=bash
# Rows and lines: ragged rows, empty files, comments, line ends, long lines,
# quoting, duplicate keys.

check "too few fields" 1 "^bemfit fit: ragged_short\.csv:3: expected 158 fields as in the header, got 157$" \
    --stdout-empty -- fit ragged_short.csv
check "too many fields" 1 "^bemfit fit: ragged_long\.csv:3: expected 158 fields as in the header, got 159$" \
    --stdout-empty -- fit ragged_long.csv
check "empty file" 1 "^bemfit fit: empty\.csv: empty file, expected a header row$" --stdout-empty \
    -- fit empty.csv
check "header only" 1 "^bemfit fit: header_only\.csv: no data rows after the header$" --stdout-empty \
    -- fit header_only.csv
check "only comments" 1 "^bemfit sums: only_comments\.csv: empty file, expected a header row$" \
    --stdout-empty -- sums only_comments.csv
check "comments and blank lines" 0 "" --accepted --stdout-same ref_sums.csv -- sums comments.csv
check "CRLF line ends" 0 "" --accepted --stdout-same ref_sums.csv -- sums crlf.csv
check "UTF-8 byte-order mark" 0 "" --accepted --stdout-same ref_sums.csv -- sums bom.csv
check "BOM, CRLF and gzip" 0 "" --accepted --stdout-same ref_sums.csv -- sums bom_crlf.csv.gz
check "CRLF fit" 0 "" --accepted --stdout-same ref_fit.json -- fit --json crlf.csv
check "bare CR line ends" 1 \
    "^bemfit fit: mac_cr\.csv:1:[0-9]+: carriage return inside a line \(classic Mac line ends\?\); expected LF or CRLF line ends$" \
    --stdout-empty -- fit mac_cr.csv
check "1 MB line" 0 "" --accepted --stdout-regex ',xxxxxxxxxxxxxxxx+$' --stdout-min 1048576 \
    -- sums long_line.csv
check "1 MB line, fit" 0 "" --accepted --stdout-same ref_fit.json -- fit --json long_line.csv
check "quoted ids with commas" 0 "" --accepted \
    --stdout-regex '^"E01, ""left"" wing",E01_S001,1,.*,"a, b"$' -- sums quoted.csv
check "unterminated quote" 1 "^bemfit fit: unterminated\.csv:3:1: unterminated quoted field$" \
    --stdout-empty -- fit unterminated.csv
check "stray quote" 1 "^bemfit fit: stray_quote\.csv:3:[0-9]+: stray '\"' inside an unquoted field$" \
    --stdout-empty -- fit stray_quote.csv
check "duplicate (sequence, wingbeat)" 1 \
    "^bemfit fit: dup_key\.csv:4: duplicate wingbeat: sequence 'E01_S001' wingbeat 3 already appears on line 3$" \
    --stdout-empty -- fit dup_key.csv
check "duplicate key via predict" 1 "^bemfit predict: dup_key\.csv:4: duplicate wingbeat" \
    --stdout-empty -- predict dup_key.csv
check "duplicate key via chordscan (kinematics only)" 1 \
    "^bemfit chordscan: dup_key\.csv:4: duplicate wingbeat: sequence 'E01_S001' wingbeat 3 already appears on line 3$" \
    --stdout-empty -- chordscan dup_key.csv
check "ragged row via chordscan" 1 "^bemfit chordscan: ragged_short\.csv:3: expected 158 fields as in the header, got 157$" \
    --stdout-empty -- chordscan ragged_short.csv
