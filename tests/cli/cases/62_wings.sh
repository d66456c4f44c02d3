# shellcheck shell=bash
# Per-insect and per-side wing shapes (--wing with 'insect'/'side',
# --wing-dir, --default-wing; FORMAT.md "Wing shape table").

# Two insects, two shapes: E01 the golden wing, E02 a broader one.
wings_setup() {
    [ -e wings_e02.csv ] && return 0
    xawk 'NR == 1 { print; next } { $2 = 1.3 * $2; print }' wing.csv >wings_e02.csv
    {
        echo "insect,r_hat,c_hat,xle_hat"
        tail -n +2 wing.csv | sed 's/^/E01,/'
        tail -n +2 wings_e02.csv | sed 's/^/E02,/'
    } >wings_two.csv
    mkdir -p wings_dir
    cp wing.csv wings_dir/E01.csv
    cp wings_e02.csv wings_dir/E02.csv
    # each side given, both the golden wing: one shape
    {
        echo "insect,side,r_hat,c_hat,xle_hat"
        for i in E01 E02; do
            for s in R L; do tail -n +2 wing.csv | sed "s/^/$i,$s,/"; done
        done
    } >wings_sym.csv
    run_bemfit fit --json wb.csv --wing wing.csv >wings_ref_fit.json 2>/dev/null
    awk -F, 'NR == 1 || $1 == "E01"' wb.csv >wb_e01.csv
    awk -F, 'NR == 1 || $1 == "E02"' wb.csv >wb_e02.csv
    grep -v '^E02' wings_two.csv >wings_e01_only.csv
    # bad tables
    {
        echo "insect,side,r_hat,c_hat,xle_hat"
        tail -n +2 wing.csv | sed 's/^/E01,R,/'
    } >wings_one_side.csv
    {
        echo "insect,side,r_hat,c_hat,xle_hat"
        tail -n +2 wing.csv | sed 's/^/E01,,/'
        tail -n +2 wing.csv | sed 's/^/E01,L,/'
    } >wings_mixed.csv
    {
        echo "insect,r_hat,c_hat,xle_hat"
        tail -n +2 wing.csv | sed 's/^/E01,/'
        tail -n +2 wing.csv | sed 's/^/E02,/'
        tail -n +2 wing.csv | sed 's/^/E01,/'
    } >wings_split.csv
}
wings_setup

if custom "wings: two insects, two shapes == the halves with their own shape, merged through sums" --accepted; then
    run_bemfit sums wb.csv --wing wings_two.csv -o w_all.csv 2>err &&
        run_bemfit sums wb_e01.csv --wing wing.csv -o w_1.csv 2>>err &&
        run_bemfit sums wb_e02.csv --wing wings_e02.csv -o w_2.csv 2>>err &&
        cat w_1.csv w_2.csv >w_merged.csv &&
        run_bemfit fit --json w_merged.csv >w_fit_merged.json 2>>err &&
        run_bemfit fit --json wb.csv --wing wings_two.csv >w_fit_two.json 2>>err &&
        run_bemfit fit --json wb.csv --wing-dir wings_dir >w_fit_dir.json 2>>err
    rc=$?
    if [ $rc -ne 0 ]; then
        fail "wings: two insects" "exit $rc" "$(head -c 300 err)"
    elif ! cmp -s <(grep -v '^#' w_all.csv) <(grep -v '^#' w_merged.csv | awk '!(/^insect/ && seen++)'); then
        fail "wings: two insects" "sums differ from the halves' sums"
    elif ! cmp -s <(grep -v '"source"' w_fit_merged.json) <(grep -v '"source"' w_fit_two.json); then
        fail "wings: two insects" "fit differs from the fit of the merged halves"
    elif ! cmp -s w_fit_two.json w_fit_dir.json; then
        fail "wings: two insects" "--wing-dir differs from the table with 'insect'"
    elif cmp -s w_fit_two.json wings_ref_fit.json; then
        fail "wings: two insects" "the second shape changed nothing (test cannot fail)"
    else
        pass
    fi
fi
check "wings: identical L/R shapes per insect are the single shape" 0 "" --accepted \
    --stdout-same wings_ref_fit.json -- fit --json wb.csv --wing wings_sym.csv
check "wings: the default covers an insect without a shape" 0 "" --accepted \
    --stdout-same w_fit_two.json -- fit --json wb.csv --wing wings_e01_only.csv --default-wing wings_e02.csv
check "wings: only the insects present need a shape" 0 "" --accepted -- \
    fit -q wb_e01.csv --wing wings_e01_only.csv

check_table 1 --stdout-empty <<'EOF2'
wings: insect without a shape | ^bemfit fit: wb\.csv:11:1: insect 'E02' has no wing shape, and no default shape was given$ | fit wb.csv --wing wings_e01_only.csv
wings: insect without a shape, sums | ^bemfit sums: wb\.csv:11:1: insect 'E02' has no wing shape | sums wb.csv --wing wings_e01_only.csv -o w_none.csv
wings: one side only | ^bemfit fit: wings_one_side\.csv:2: insect 'E01': a right wing \(side R\) but no left wing$ | fit wb.csv --wing wings_one_side.csv
wings: both wings and one side | ^bemfit fit: wings_mixed\.csv:[0-9]+: insect 'E01': rows for both wings \(empty side\) and for one side \(line 2\); give one or the other$ | fit wb.csv --wing wings_mixed.csv
wings: duplicate shape rows | ^bemfit fit: wings_split\.csv:[0-9]+: insect 'E01': a second run of rows for this shape, the first on line 2 | fit wb.csv --wing wings_split.csv
wings: --wing and --wing-dir | ^bemfit fit: give --wing or --wing-dir, not both$ | fit wb.csv --wing wing.csv --wing-dir wings_dir
wings: a missing directory | ^bemfit fit: no_such_dir: No such file or directory$ | fit wb.csv --wing-dir no_such_dir
wings: per-insect table where one shape is taken | ^bemfit diagnose: wings_two\.csv: a table of several wing shapes .* one shape for every wing is expected here$ | diagnose wb.csv --wing wings_two.csv
wings: --wing-dir where one shape is taken | ^bemfit simulate: --wing-dir: per-insect wing shapes are used by | simulate --wingbeats 4 --wing-dir wings_dir
EOF2
