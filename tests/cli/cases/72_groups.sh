# shellcheck shell=bash
# Grouped fits: fit --by COLUMN (docs/statistics.md "Grouped fits").

if custom "groups: each group's row is the fit of its own rows" --accepted; then
    awk -F, 'NR == 1 || $1 == "E02"' wb.csv >g_e02.csv
    run_bemfit fit --json wb.csv --by insect --by-table g_table.csv >g_by.json 2>err &&
        run_bemfit fit --json g_e02.csv >g_e02.json 2>>err
    rc=$?
    want=$(json_num g_e02.json C_Pa)
    got=$(python3 -c 'import json,sys; g=json.load(open(sys.argv[1]))["groups"][1]; print("%r" % g["coefficients"]["C_Pa"]["value"])' g_by.json 2>/dev/null)
    if [ $rc -ne 0 ]; then
        fail "groups: own rows" "exit $rc" "$(head -c 300 err)"
    elif [ "$(python3 -c 'import sys; print(float(sys.argv[1]) == float(sys.argv[2]))' "$want" "$got")" != True ]; then
        fail "groups: own rows" "group E02 gave $got, its own fit $want"
    elif ! grep -q '^E02,15,2,' g_table.csv; then
        fail "groups: own rows" "the CSV lacks E02's row: $(cat g_table.csv)"
    else
        pass
    fi
fi
check "groups: too few sequences for a test says so, no NaN" 0 \
    "" --accepted --stdout-regex "no test of whether the groups differ: 0 groups with at least 3 flight sequences" \
    -- fit wb.csv --by sequence
if custom "groups: CSV with too few sequences leaves the s.e. empty" --accepted; then
    run_bemfit fit wb.csv --by sequence --by-table g_seq.csv >/dev/null 2>err
    rc=$?
    if [ $rc -ne 0 ]; then
        fail "groups: CSV s.e. empty" "exit $rc" "$(head -c 300 err)"
    elif ! grep -Eq '^E01_S001,5,1,[^,]+,,' g_seq.csv; then
        fail "groups: CSV s.e. empty" "$(head -3 g_seq.csv)"
    else
        pass
    fi
fi
check_table 1 --stdout-empty <<'EOF2'
groups: missing column | ^bemfit fit: --by 'colour': no such column; the data set has insect, sequence$ | fit wb.csv --by colour
EOF2
check_table 2 --stdout-empty <<'EOF2'
groups: --by-table without --by | ^bemfit fit: --by-table needs --by COLUMN$ | fit wb.csv --by-table t.csv
EOF2
check_table 2 --stdout-empty <<'EOF2'
groups: --permutations without --by | ^bemfit fit: --permutations needs --by COLUMN$ | fit wb.csv --permutations 99
groups: --seed without --by | ^bemfit fit: --seed needs --by COLUMN$ | fit wb.csv --seed 3
groups: negative permutations | ^bemfit fit: --permutations: expected an integer in 0..1000000, got '-1'$ | fit wb.csv --by insect --permutations -1
groups: --by with --time-resolved | ^bemfit fit: --by and --time-resolved cannot be combined$ | fit wb.csv --by insect --time-resolved steps.csv
EOF2
if custom "groups: the permutation p does not depend on --threads, and is said" --accepted; then
    run_bemfit fit --json wb.csv --by insect --permutations 49 --threads 1 >g_t1.json 2>err &&
        run_bemfit fit --json wb.csv --by insect --permutations 49 --threads 2 >g_t2.json 2>>err
    rc=$?
    if [ $rc -ne 0 ]; then
        fail "groups: permutations" "exit $rc" "$(head -c 300 err)"
    elif ! cmp -s g_t1.json g_t2.json; then
        fail "groups: permutations" "--threads 1 and 2 differ: $(diff g_t1.json g_t2.json | head -5)"
    elif ! python3 -c 'import json,sys; t=json.load(open(sys.argv[1]))["test"]; sys.exit(0 if not t["done"] or (t["permutations"] == 49 and 0 < t["p"] <= 1 and abs(t["p"] * 50 - round(t["p"] * 50)) < 1e-9) else 1)' g_t1.json; then
        fail "groups: permutations" "the test block: $(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["test"])' g_t1.json)"
    else
        pass
    fi
fi
