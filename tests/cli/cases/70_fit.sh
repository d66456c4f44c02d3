# shellcheck shell=bash
# The least-squares fit: too little data, collinear terms, degenerate sets.

check "fewer wingbeats than unknowns" 1 \
    "^bemfit fit: 1 wingbeat for 2 coefficients \(C_Pa, C_D0\): need at least 2 wingbeats$" \
    --stdout-empty -- fit one_wingbeat.csv
check "one wingbeat, one unknown: no nan" 0 "warning: too few wingbeats follow another" --accepted \
    --stdout-regex "^  x_b +- +- +- " -- fit --no-drag-offset one_wingbeat.csv
check_table 1 --stdout-empty <<'EOF'
every wingbeat identical | ^bemfit fit: rank deficient across wingbeats: all 5 wingbeats have the same blade-element sums, so the terms of C_Pa and C_D0 are constant | fit identical.csv
collinear terms | ^bemfit fit: the regressors are collinear \(condition number .*\): C_Pa, C_D0; the data cannot separate their coefficients$ | fit collinear_sums.csv
all-zero terms | ^bemfit fit: rank deficient across wingbeats: all 24 wingbeats | fit zero_sums.csv
EOF
check "one flight sequence: no nan" 0 "" --accepted \
    --stdout-regex '^  C_Pa +[0-9.]+ +- +[0-9.]+   \[[0-9.]+, [0-9.]+\]$' \
    -- fit one_sequence.csv
check "one flight sequence: json null" 0 "" --accepted --stdout-regex '"se": null' \
    -- fit --json one_sequence.csv
check "still wing: no nan in the history summary" 0 "" --accepted \
    --stdout-regex '^# shares of the vertical force: lift -, drag -, added mass -$' \
    -- predict --history 1 --summary still.csv
