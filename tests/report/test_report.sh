#!/bin/sh
# `bemfit report` tested for real, in three steps sharing one directory:
#
#   test_report.sh build  WORK BEMFIT SYNTH      write reports of a wingbeat and a sums table
#   test_report.sh svg    WORK XMLCHECK          every figure well-formed, with its series
#   test_report.sh render WORK RENDER PNGSTAT    chromium: no console errors, every
#                                                figure in the DOM, a screenshot that is not blank
#   test_report.sh layout WORK RENDER            chromium at 1400 and 900 px (layout.js):
#                                                no text over text or data, none outside its
#                                                figure, legends = series drawn, no
#                                                horizontal overflow
#
# render and layout exit 77 (skipped) without chromium.
set -u
step=$1
work=$2
pass=0
failed=0
ok() { pass=$((pass + 1)); }
bad() { failed=$((failed + 1)); echo "FAIL: $*" >&2; }
check() {
    what=$1
    shift
    if "$@"; then ok; else bad "$what"; fi
}
finish() {
    echo "report $step: $pass passed, $failed failed"
    [ "$failed" -eq 0 ]
    exit
}

# Figure ids and their series (plot.c marks each with class="series").
figures="fit:6 sequence:9 subsample:2 ablation:1 ablation-draws:10 chordscan:8 hover:44 span:16 span-arrows:20
span-animation:253 polar:7 alpha:4 direction:3 forces:6 individuals:6 kinematics:8 tip-separation:10
convergence:4 diagnose-residuals:9 diagnose-profiles:12"
nfig=20
here=$(cd "$(dirname "$0")" && pwd)

case $step in
build)
    bemfit=$3
    synth=$4
    rm -rf "$work" && mkdir -p "$work" || exit 1
    "$synth" "$work/data.csv" --sequences 40 --insects 8 --seed 11 2>/dev/null || exit 1
    "$bemfit" sums "$work/data.csv" -o "$work/sums.csv" || exit 1
    "$bemfit" report "$work/data.csv" -o "$work/report" --draws 20000 2>"$work/progress.log"
    check "report of a wingbeat table" test $? -eq 0
    check "progress on standard error" grep -q "\[8/8\] writing the page" "$work/progress.log"
    check "the screen of candidate terms" grep -q "<section id=\"sec-diagnose\">" "$work/report/index.html"
    check "index.html" test -s "$work/report/index.html"
    check "the footer gives the command that made the page" \
        grep -qF "Made with <code>bemfit report $work/data.csv -o $work/report --draws 20000</code>" "$work/report/index.html"
    "$bemfit" report "$work/sums.csv" -o "$work/report-sums" --draws 20000 -q
    check "report of a sums table" test $? -eq 0
    check "sums table: chord scan marked unavailable" grep -q "needs their kinematics" "$work/report-sums/index.html"
    check "sums table: no frequency figure" test ! -e "$work/report-sums/individuals.svg"
    check "sums table: no kinematics density" test ! -e "$work/report-sums/kinematics.svg"
    finish
    ;;
svg)
    xmlcheck=$3
    for f in $figures; do
        id=${f%%:*}
        check "$id.svg: well-formed, ${f##*:} series" "$xmlcheck" "$work/report/$id.svg" "${f##*:}"
        check "$id.csv: the plotted numbers" grep -q "^panel,panel_title,series,kind" "$work/report/$id.csv"
        check "$id inlined in index.html" grep -q "<figure id=\"fig-$id\">" "$work/report/index.html"
    done
    # The numbers drawn, against truths (figdata.awk).
    check "span: the parts add up to the total" awk -v check=span -f "$here/figdata.awk" "$work/report/span.csv"
    check "span arrows: the parts add up to the total as vectors" awk -v check=arrows -v frames=0 -f "$here/figdata.awk" "$work/report/span-arrows.csv"
    check "animation: the parts add up in each of 50 frames" awk -v check=arrows -v frames=50 -f "$here/figdata.awk" "$work/report/span-animation.csv"
    check "animation: each frame shown in its slice of the loop" sh -c "grep -c '<g class=\"frame\"' '$work/report/span-animation.svg' | grep -qx 250 && grep -q 'keyTimes=\"0;0.020000;0.040000\"' '$work/report/span-animation.svg'"
    check "alpha: the shares add up" awk -v check=alpha -f "$here/figdata.awk" "$work/report/alpha.csv"
    check "ablation draws: a C_D0 column only where it is fitted" sh -c "grep -c 'not in this model' '$work/report/ablation-draws.svg' | grep -qx 2"
    check "sums table: no tip-separation figure" test ! -e "$work/report-sums/tip-separation.svg"
    check "hover: one wing's y_b, left = mirrored right" awk -v check=hover -f "$here/figdata.awk" "$work/report/hover.csv"
    check "polar: equal scales" awk -v check=aspect -v panel=3 -f "$here/figdata.awk" "$work/report/polar.csv"
    check "the page uses no external resource" sh -c "! grep -Eq '(src|href)=\"https?:|<script|<link|@import' '$work/report/index.html'"
    finish
    ;;
render)
    render=$3
    pngstat=$4
    "$render" "$work/report/index.html" "$work/render" 1280 4000
    rc=$?
    [ $rc -eq 77 ] && exit 77
    check "chromium rendered the page" test $rc -eq 0
    [ $rc -eq 0 ] || finish
    check "no console errors" sh -c "! grep -Eq 'Uncaught|ERROR:CONSOLE' '$work/render/console.log'"
    for f in $figures summary sec-fit sec-ablation sec-chord sec-hover sec-diagnose; do
        id=${f%%:*}
        case $id in summary | sec-*) ;; *) id=fig-$id ;; esac
        check "DOM has #$id" grep -q "id=\"$id\"" "$work/render/dom.html"
    done
    check "every figure drawn as SVG in the DOM" test "$(grep -c '<svg xmlns' "$work/render/dom.html")" -eq $nfig
    check "screenshot is not blank" "$pngstat" "$work/render/screenshot.png" 256 5
    finish
    ;;
layout)
    render=$3
    cp "$here/layout.js" "$work/report/layout.js" || exit 1
    sed 's#</body>#<script src="layout.js"></script></body>#' "$work/report/index.html" >"$work/report/layout.html"
    for w in 1400 900; do
        RENDER_DOM_ONLY=1 "$render" "$work/report/layout.html" "$work/layout-$w" $w 1000
        rc=$?
        [ $rc -eq 77 ] && exit 77
        check "chromium laid out the page at $w px" test $rc -eq 0
        [ $rc -eq 0 ] || continue
        sed -n '/<pre id="layout">/,/^done/p' "$work/layout-$w/dom.html" | sed 's/.*<pre id="layout">//' >"$work/layout-$w.txt"
        check "layout at $w px measured" grep -q '^done' "$work/layout-$w.txt"
        check "every figure laid out at $w px" test "$(grep -c '^figure ' "$work/layout-$w.txt")" -eq $nfig
        if grep -E '^(overlap|outside|covers|legend|unlisted) ' "$work/layout-$w.txt" >&2; then
            bad "text and legends at $w px (above)"
        else
            ok
        fi
        check "no horizontal overflow at $w px" awk '/^width /{ exit !($3 <= $2) }' "$work/layout-$w.txt"
    done
    finish
    ;;
*)
    echo "usage: test_report.sh build|svg|render|layout WORK ..." >&2
    exit 2
    ;;
esac
