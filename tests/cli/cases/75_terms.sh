# Terms (--term) and the commands that take them: unknown names, malformed
# expressions (the message points at the column), collinear terms.

check_table 2 --stdout-empty <<'EOF'
unknown catalogue term | ^bemfit fit: --term: term 'clapflop': unknown catalogue term \(known: clapfling,  | fit --term clapflop wb.csv
malformed expression: column | ^bemfit fit: --term: term 'x': column 9: expected a number, a variable, a function or '\(', got '\*' | fit --term 'x = 1 + * 2 @ normal' wb.csv
unknown variable: nearest name | column 9: unknown variable 'alpah' \(did you mean 'alpha'\?\) | fit --term 'x = sin(alpah) @ normal' wb.csv
missing direction | term 'x': column [0-9]+: expected '@ DIRECTION' after the expression | fit --term 'x = U*U' wb.csv
unknown direction | term 'x': column 11: unknown direction 'up' \(normal, drag, lift | fit --term 'x = U*U @ up' wb.csv
vector expression needs @ lab | term 'x': the expression is a vector: give it the direction '@ lab' | fit --term 'x = n @ normal' wb.csv
wingbeat term must be a vector | term 'x': with '@ lab' or '@ wingbeat' the expression must be a vector | fit --term 'x = speed @ wingbeat' wb.csv
EOF
check "control character in a term" 2 "^bemfit fit: --term: term 'a\\\\x0ab': " \
    --stdout-empty -- fit --term "$(printf 'a\nb')" wb.csv
check "term name of a catalogue term" 2 "term 'lev': the name belongs to a catalogue term" \
    --stdout-empty -- fit --term 'lev = U @ normal' wb.csv
check "term given twice" 2 "--term: 'lev' is given twice" --stdout-empty -- fit --term lev --term lev wb.csv
check "collinear user terms named" 1 \
    "^bemfit fit: the regressors are collinear \(condition number .*\): .*u1, u2; the data cannot separate their coefficients$" \
    --stdout-empty -- fit --term 'u1 = rho*U^2*c*dr @ drag' --term 'u2 = 2*rho*U^2*c*dr @ drag' wb.csv
check "terms need a wingbeat table" 1 "terms need the kinematics: give the wingbeat table, not a sums table" \
    --stdout-empty -- fit --term lev sums.csv
check_table 2 --stdout-empty <<'EOF'
compare without a model | no --model given | compare wb.csv
compare: model must start with base | --model 'lev': a model starts with 'base' | compare --model lev wb.csv
compare: undefined term | --term: term 'mine': unknown catalogue term | compare --model base+mine wb.csv
EOF
# diagnose reads its data twice: standard input is spooled, and the
# diagnosis is the file's, byte for byte.
if custom "diagnose of standard input is that of the file"; then
    run_bemfit diagnose --json -q wb.csv >dg_file.json 2>dg_file.err
    run_bemfit diagnose --json -q - <wb.csv >dg_stdin.json 2>dg_stdin.err
    if [ -s dg_file.json ] && cmp -s dg_file.json dg_stdin.json && [ ! -s dg_stdin.err ]; then pass
    else fail "diagnose -" "$(head -c 300 dg_stdin.err)" "$(cmp dg_file.json dg_stdin.json 2>&1)"; fi
fi
check "diagnose of standard input names it <stdin>" 0 "" --accepted --stdout-regex '^bemfit diagnose: <stdin>$' \
    --stdin wb.csv -- diagnose - -q
check "diagnose --folds out of range" 2 "--folds: expected an integer in 2..64, got '1'" \
    --stdout-empty -- diagnose --folds 1 wb.csv
check "fit with a user term" 0 "" --accepted --stdout-regex '^  u1 +[-0-9.e]+ ' \
    -- fit --term 'u1 = 0.5*rho*U^2*c*dr*sin(alpha)^2*cos(alpha) @ normal' wb.csv
check "terms listing" 0 "" --accepted --stdout-regex '^  clapfling ' -- terms

# Hostile expressions (issue 16): nesting of every kind is bounded before it
# can overflow the stack, a run of signs costs nothing, and a program too
# long to evaluate per element is refused.
rep() { printf "%${2}s" '' | sed "s/ /$1/g"; } # TEXT repeated N times
NEST_PARENS="x = $(rep '(' 10000)U$(rep ')' 10000)*n @ lab"
NEST_ABS="x = $(rep 'abs(' 10000)U$(rep ')' 10000)*n @ lab"
NEST_BARS="x = $(rep '|' 10000)U$(rep '|' 10000)*n @ lab"
NEST_NEG="x = $(rep '-(' 10000)U$(rep ')' 10000)*n @ lab"
NEST_POW="x = U$(rep '^1' 10000)*n @ lab"
NEST_COND="x = ($(rep 'U>1?1:' 10000)0)*U*n @ lab"
LONG_SUM="x = U$(rep '+U' 5000)*n @ lab"
check_table 2 --stdout-empty <<'EOF'
nested parentheses | term 'x': column 105: expression nested more than 100 levels deep | fit --term "$NEST_PARENS" wb.csv
nested abs( | term 'x': column 405: expression nested more than 100 levels deep | fit --term "$NEST_ABS" wb.csv
nested bars | term 'x': column 105: expression nested more than 100 levels deep | fit --term "$NEST_BARS" wb.csv
nested unary minus | term 'x': column 205: expression nested more than 100 levels deep | fit --term "$NEST_NEG" wb.csv
power chain | term 'x': column 205: expression nested more than 100 levels deep | fit --term "$NEST_POW" wb.csv
conditional chain | term 'x': column [0-9]+: expression nested more than 100 levels deep | fit --term "$NEST_COND" wb.csv
too many operations | term 'x': column [0-9]+: expression too long: more than 4096 operations | fit --term "$LONG_SUM" wb.csv
EOF
check "100 000 unary minus signs fold to one" 0 "" --accepted --stdout-regex 'C_Pa' \
    -- fit --term "x = $(rep '-' 100000)U*n @ lab" wb.csv
