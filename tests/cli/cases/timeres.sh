# shellcheck shell=bash
# Issue 15: moments (sums --moments) and time-resolved fits (fit, diagnose
# --time-resolved), their formats and their bad input (docs/time-resolved.md).

W=(--wing wing.csv)
# A centre of mass per row: three columns appended to the fixture.
awk -F, 'NR == 1 { print $0 ",com_x_mm,com_y_mm,com_z_mm"; next } { print $0 ",1.5,0,0.4" }' \
    wb.csv >tr_com.csv
awk -F, 'NR == 1 { print $0 ",com_x_mm,com_y_mm"; next } { print $0 ",1.5,0" }' wb.csv >tr_com2.csv

check "sums --moments about the hinge" 0 "" -- sums wb.csv "${W[@]}" --moments --moment-about hinge
check "sums --moments: the moment columns" 0 "" --stdout-regex ',MPa_xb,MPa_yb,MPa_zb,' -- \
    sums tr_com.csv "${W[@]}" --moments
check "moments without a centre of mass: about the origin" 0 \
    "warning: wb.csv: no com_x_mm, com_y_mm, com_z_mm columns: moments about the body origin" -- \
    sums wb.csv "${W[@]}" --moments
check_table 1 <<'TABLE'
centre of mass columns as a group | tr_com2.csv:1: centre-of-mass columns come as a group | sums tr_com2.csv --wing wing.csv --moments
TABLE
check_table 2 <<'TABLE'
--moment-about without --moments | --moment-about needs --moments | sums wb.csv --wing wing.csv --moment-about hinge
--moment-about of an unknown point | expected 'com' or 'hinge', got 'tip' | sums wb.csv --wing wing.csv --moments --moment-about tip
TABLE

# ---- step tables (io/steps.h) ----
# Every wingbeat of the fixture at the 100 grid steps, a force in lab axes
# (its value does not matter for the format checks).
ids() { awk -F, 'NR > 1 { print $1 "," $2 "," $3 }' wb.csv; }
ids | awk -F, 'BEGIN { print "insect,sequence,wingbeat,step,Fx_mN,Fy_mN,Fz_mN" }
    { for (s = 0; s < 100; s++) printf "%s,%d,%.3f,0.01,%.3f\n", $0, s, 0.5 * sin(s / 7), cos(s / 9) }' \
    >st_lab.csv
ids | awk -F, 'BEGIN { print "insect,sequence,wingbeat,step,Fxb_mN,Fyb_mN,Fzb_mN" }
    { for (s = 0; s < 100; s++) printf "%s,%d,%.3f,0.01,%.3f\n", $0, s, 0.5 * sin(s / 7), cos(s / 9) }' \
    >st_body.csv
# half the steps of every wingbeat, and only the first 10 wingbeats
awk -F, 'NR == 1 || $4 % 2 == 0' st_lab.csv >st_half.csv
head -n 1001 st_lab.csv >st_ten.csv
sed '3s/^[^,]*,[^,]*,[^,]*,/E01,E01_S001,999,/' st_lab.csv >st_nokey.csv
sed '3s/^[^,]*,/E99,/' st_lab.csv >st_insect.csv
sed '4s/,[0-9]*,\([^,]*,[^,]*,[^,]*\)$/,100,\1/' st_lab.csv >st_beyond.csv
{ echo "insect,sequence,wingbeat,t_ms,Fx_mN,Fy_mN,Fz_mN"; ids | head -n 1 |
    awk '{ print $0 ",0.5,0.1,0,1"; print $0 ",99,0.1,0,1" }'; } >st_time_out.csv
{ echo "insect,sequence,wingbeat,t_ms,Fx_mN,Fy_mN,Fz_mN"; ids | head -n 1 |
    awk '{ print $0 ",0.5,0.1,0,1"; print $0 ",1.25,0.1,0,1" }'; } >st_time.csv
sed '1s/$/,Fxb_mN,Fyb_mN,Fzb_mN/; 2,$s/$/,0,0,0/' st_lab.csv >st_mixed.csv
sed '1s/,step,/,step,t_ms,/; 2,$s/^\([^,]*,[^,]*,[^,]*,[^,]*\),/\1,0.1,/' st_lab.csv >st_both.csv
cut -d, -f1-6 st_lab.csv >st_group.csv
sed '5s/,[^,]*$/,nan/' st_lab.csv >st_nan.csv
printf 'insect,sequence,wingbeat,step\n' >st_empty.csv

check "fit --time-resolved, lab axes" 0 "" -- fit wb.csv "${W[@]}" --time-resolved st_lab.csv
check "fit --time-resolved, body axes" 0 "" -- fit wb.csv "${W[@]}" --time-resolved st_body.csv
check "fit --time-resolved, times" 0 "" -- fit wb.csv "${W[@]}" --time-resolved st_time.csv -q
check "compare --time-resolved" 0 "" -- compare wb.csv "${W[@]}" --time-resolved st_lab.csv \
    --model base --model base+lev
check "fit --time-resolved: the summary says so" 0 "" \
    --stdout-regex 'time-resolved: st_lab.csv, 2400 steps \(by step index\) of 24 wingbeats' -- \
    fit wb.csv "${W[@]}" --time-resolved st_lab.csv
check "partial histories: one warning with the count" 0 \
    "warning: st_half.csv: 24 of 24 wingbeats have a partial history" -- \
    fit wb.csv "${W[@]}" --time-resolved st_half.csv
check "wingbeats without steps: one warning with the count" 0 \
    "warning: st_ten.csv: 14 of the 24 wingbeats of wb.csv have no steps: left out" -- \
    fit wb.csv "${W[@]}" --time-resolved st_ten.csv
check_table 1 <<'TABLE'
step key matching no wingbeat | st_nokey.csv:3:[0-9]+: sequence "E01_S001", wingbeat 999: expected a wingbeat of the wingbeat table | fit wb.csv --wing wing.csv --time-resolved st_nokey.csv
step insect differing from the table | st_insect.csv:3:1: column 'insect': expected "E01" | fit wb.csv --wing wing.csv --time-resolved st_insect.csv
step beyond N_t | st_beyond.csv:4:[0-9]+: column 'step': expected a step in 0..99 \(N_t = 100 | fit wb.csv --wing wing.csv --time-resolved st_beyond.csv
step beyond a smaller N_t | st_lab.csv:[0-9]+:[0-9]+: column 'step': expected a step in 0..49 | fit wb.csv --wing wing.csv --steps 50 --time-resolved st_lab.csv
time outside the wingbeat | st_time_out.csv:3:[0-9]+: column 't_ms': expected a time within the wingbeat | fit wb.csv --wing wing.csv --time-resolved st_time_out.csv
lab and body columns mixed | st_mixed.csv:1: step table: lab-axis .* and body-axis .* columns mixed | fit wb.csv --wing wing.csv --time-resolved st_mixed.csv
both step and t_ms | st_both.csv:1: step table: expected exactly one of the columns 'step' and 't_ms', found both | fit wb.csv --wing wing.csv --time-resolved st_both.csv
force columns as a group | st_group.csv:1: step table: columns come as a group | fit wb.csv --wing wing.csv --time-resolved st_group.csv
nan force in a step | st_nan.csv:5:[0-9]+: column 'Fz_mN': expected a number | fit wb.csv --wing wing.csv --time-resolved st_nan.csv
step table without rows | st_empty.csv: the step table has no rows | fit wb.csv --wing wing.csv --time-resolved st_empty.csv
missing step table | no-such-steps.csv | fit wb.csv --wing wing.csv --time-resolved no-such-steps.csv
TABLE

# ---- simulate --time-resolved, and diagnose on it ----
SIMTR=(simulate --wingbeats 20 --sequences 2 --insects 1 --steps 20 --seed 3)
check "simulate --time-resolved" 0 "" --accepted -- "${SIMTR[@]}" -o trs.csv --time-resolved trs_steps.csv \
    --step-moments -q
if custom "simulate --time-resolved: 20 steps of 20 wingbeats, moments" --accepted; then
    n=$(grep -vc '^#' trs_steps.csv)
    head=$(grep -v '^#' trs_steps.csv | head -n 1)
    [ "$n" -eq 401 ] && [ "$head" = "insect,sequence,wingbeat,step,Fx_mN,Fy_mN,Fz_mN,Mx_uNm,My_uNm,Mz_uNm" ] &&
        pass || fail "simulate --time-resolved: $n lines, header '$head'"
fi
if custom "simulate --time-resolved leaves the wingbeat table as it was" --accepted; then
    run_bemfit "${SIMTR[@]}" -o trs_plain.csv -q 2>/dev/null
    cmp -s trs.csv trs_plain.csv && pass || fail "the wingbeat table changed with --time-resolved"
fi
check "diagnose --time-resolved" 0 "" --stdout-regex 'time-resolved: trs_steps.csv' -- \
    diagnose trs.csv --steps 20 --time-resolved trs_steps.csv --folds 2 -q
check_table 2 <<'TABLE'
simulate --time-resolved to standard output | --time-resolved -: standard output already carries the results; give --time-resolved a file | simulate --wingbeats 20 --sequences 2 --time-resolved -
simulate --step-ar 1 | --step-ar | simulate --wingbeats 20 --sequences 2 --time-resolved x.csv --step-ar 1
TABLE

# ---- subsample --time-resolved: draws of wingbeats ----
# Half of the wingbeats drawn without replacement: the spread of the
# estimate is sqrt(1/f - 1) = 1 times its standard error, which on force
# histories with AR(1) noise is the error clustered by wingbeat (about
# twice the naive one at 20 steps and the simulator's coefficient 0.8), so
# the spread tells draws of wingbeats from draws of steps.
SIMSUB=(simulate --wingbeats 100 --sequences 10 --insects 2 --steps 20 --seed 7)
check "simulate for subsample --time-resolved" 0 "" --accepted -- "${SIMSUB[@]}" -o trsub.csv \
    --time-resolved trsub_steps.csv -q
check "subsample --time-resolved" 0 "" \
    --stdout-regex 'time-resolved: trsub_steps.csv, 2000 steps of 100 wingbeats' -- \
    subsample trsub.csv --steps 20 --time-resolved trsub_steps.csv --draws 200 -q
if custom "subsample --time-resolved: spread = clustered s.e. of the time-resolved fit"; then
    run_bemfit fit trsub.csv --steps 20 --time-resolved trsub_steps.csv --json -q >trsub_fit.json 2>/dev/null
    run_bemfit subsample trsub.csv --steps 20 --time-resolved trsub_steps.csv --json -q \
        --fraction 0.5 --draws 4000 >trsub_sub.json 2>/dev/null
    if msg=$(python3 - trsub_fit.json trsub_sub.json <<'PY' 2>&1
import json, sys
f = json.load(open(sys.argv[1])); s = json.load(open(sys.argv[2]))
c, fc = s["coefficients"]["C_Pa"], f["coefficients"]["C_Pa"]
assert s["N_wingbeats"] == 100 and s["wingbeats_per_draw"] == 50, s
# the fit counts wingbeats and sequences, not the steps it fits
assert (f["N_wingbeats"], f["N_sequences"]) == (100, 10), (f["N_wingbeats"], f["N_sequences"])
assert f["time_resolved"]["N_steps"] == 2000, f["time_resolved"]
assert abs(c["value"] - fc["value"]) < 1e-12, (c["value"], fc["value"])
r = c["sd"] / fc["se"]
naive = fc["se_naive"] / fc["se"]
assert 0.85 < r < 1.15 and naive < 0.7, (r, naive)
PY
    ); then pass; else fail "subsample --time-resolved: $msg"; fi
fi

# ---- report --time-resolved: the page's fit is the time-resolved one ----
check "report --time-resolved" 0 "" -- report trsub.csv --steps 20 --time-resolved trsub_steps.csv \
    --draws 200 -o trsub_rep -q
if custom "report --time-resolved: steps, C_Pa of fit --time-resolved, clustered by wingbeat"; then
    cpa=$(python3 -c 'import json,sys; print("%.3f" % json.load(open(sys.argv[1]))["coefficients"]["C_Pa"]["value"])' trsub_fit.json)
    h=trsub_rep/index.html
    grep -q '2000 <small>steps</small>' "$h" && grep -q "class=\"v\">$cpa &plusmn;\|class=\"v\">$cpa ±" "$h" &&
        grep -q 's.e. (clustered by wingbeat)' "$h" && grep -q 'of the 100 wingbeats' "$h" &&
        pass || fail "report --time-resolved: the page lacks the time-resolved fit (C_Pa $cpa)"
fi
# The table on standard input is read twice (the sums, then the steps'
# join): the page is the file's but for the data's name.
if custom "report --time-resolved of standard input"; then
    rm -rf trsub_rep_stdin
    run_bemfit report - --steps 20 --time-resolved trsub_steps.csv --draws 200 -o trsub_rep_stdin -q \
        <trsub.csv >/dev/null 2>trsub_stdin.err
    if sed 's/&lt;stdin&gt;/trsub.csv/g; s/report - /report trsub.csv /; s/trsub_rep_stdin/trsub_rep/g' \
        trsub_rep_stdin/index.html 2>/dev/null | cmp -s - trsub_rep/index.html; then pass
    else fail "report - --time-resolved" "$(head -c 300 trsub_stdin.err)"; fi
fi
check "report on one robotic-wing cycle: the screen is skipped" 0 "" -- report \
    "$HERE/../../data/robofly_wingbeat.csv" --time-resolved "$HERE/../../data/robofly_steps.csv" --draws 50 \
    -o robo_rep -q

# ---- predict --hover --moments: the per-wing moment history ----
check "predict --hover --moments" 0 "warning: the wingbeat has no com_x_mm" --accepted -- \
    predict --hover --moments -o hov_com.csv
check "predict --hover --moments --moment-about hinge" 0 \
    "# mean moment about the hinge, both wings \\(roll, pitch, yaw; uN m\\): 0, [0-9.]+, 0$" -- \
    predict --hover --moments --moment-about hinge -o hov_hinge.csv
check "predict --hover --moments --coef" 0 "# C_Pa 2.9, C_D0 0.3" --accepted -- \
    predict --hover --moments --moment-about hinge --coef 2.9,0.3 -o hov_coef.csv
check "sums --moments of the hovering wingbeat" 0 "" -- sums "$HERE/../../data/hover.csv" \
    --moments --moment-about hinge -o hov_sums.csv
check_table 2 <<'TABLE'
predict --moments of every wingbeat | --moments gives a time history | predict wb.csv --wing wing.csv --moments
predict --moment-about without --moments | --moment-about needs --moments | predict --hover --moment-about hinge
TABLE
# Independent truths: (1) the stroke average of each wing's moment history
# is C_Pa MPa + C_D0 MD0 + MA of `sums --moments` (the terms' averages);
# (2) at every step, moving the reference point from the body origin to a
# wing's hinge h changes that wing's moment by (0 - h) x F, F the wing's
# force history in body axes (MODEL.md §9; h_L = M h_R, the mirror image).
if custom "predict --hover --moments: stroke average = sums, hinge shift = -h x F per step"; then
    if msg=$(python3 - hov_com.csv hov_hinge.csv hov_coef.csv hov_sums.csv "$HERE/../../data/hover.csv" <<'PY' 2>&1
import csv, sys
def rows(p):
    return list(csv.DictReader(l for l in open(p) if not l.startswith('#')))
com, hin, coef, sums, wb = (rows(p) for p in sys.argv[1:6])
h = [float(wb[0]['hinge_%s_mm' % a]) for a in 'xyz']
ax = ('xb', 'yb', 'zb')
worst = 0.0
for cp, cd, hist in ((2.70, 0.15, hin), (2.9, 0.3, coef)):
    for side in 'RL':
        for a in ax:
            mean = sum(float(r['M_%s_%s' % (side, a)]) for r in hist) / len(hist)
            s = sums[0]
            want = cp * float(s['MPa_%s_%s' % (side, a)]) + cd * float(s['MD0_%s_%s' % (side, a)]) \
                + float(s['MA_%s_%s' % (side, a)])
            assert abs(mean - want) <= 1e-9 * (1 + abs(want)), (side, a, mean, want)
        for a in ax:  # both = right + left
            r0 = hist[7]
            assert abs(float(r0['M_' + a]) - float(r0['M_R_' + a]) - float(r0['M_L_' + a])) < 1e-12
for rc, rh in zip(com, hin):
    for side, hs in (('R', h), ('L', [h[0], -h[1], h[2]])):
        f = [sum(float(rc['%s_%s_%s' % (k, side, c)]) for k in ('lift', 'drag', 'am')) for c in 'xyz']
        d = [-x for x in hs]  # the origin minus the hinge
        cross = [d[1] * f[2] - d[2] * f[1], d[2] * f[0] - d[0] * f[2], d[0] * f[1] - d[1] * f[0]]
        for i, a in enumerate(ax):
            got = float(rh['M_%s_%s' % (side, a)]) - float(rc['M_%s_%s' % (side, a)])
            worst = max(worst, abs(got - cross[i]))
            assert abs(got - cross[i]) < 1e-9, (side, a, got, cross[i])
assert len(com) == 100 and worst < 1e-9
PY
    ); then pass; else fail "predict --hover --moments: $msg"; fi
fi

# ---- fit --moments: forces and measured moments fitted jointly ----
# Forces with 1 mN of noise, moments with 0.3 uN m (about 0.03 mN over the
# wing length): weighted by their noise the moment rows carry the fit, so
# its errors are many times smaller than those of the forces alone, and the
# known coefficients (2.7, 0.15, lev 0.3) are recovered within 4 s.e. A
# sign or axis slip in the moments (MODEL.md §9) would put them far off.
SIMMOM=(simulate --wingbeats 60 --sequences 6 --insects 2 --steps 20 --seed 12 --effect lev=0.3)
check "simulate with measured moments" 0 "" --accepted -- "${SIMMOM[@]}" -o trm.csv \
    --time-resolved trm_steps.csv --step-moments --step-moment-noise 0.3 --step-noise 1 -q
check "simulate, noise-free forces and moments" 0 "" --accepted -- "${SIMMOM[@]}" -o trm0.csv \
    --time-resolved trm0_steps.csv --step-moments --step-noise 0 -q
check "fit --moments: moments without a centre of mass are about the body origin" 0 \
    "warning: trm.csv: no com_x_mm, com_y_mm, com_z_mm columns: the measured moments of trm_steps.csv are taken as about the body origin" \
    --stdout-regex 'measured moments: 1200 steps, body axes, about the body origin' -- \
    fit trm.csv --steps 20 --time-resolved trm_steps.csv --term lev --moments
if custom "fit --moments: recovery of C_Pa, C_D0, lev; errors below a quarter of the forces' alone"; then
    run_bemfit fit trm.csv --steps 20 --time-resolved trm_steps.csv --term lev --json -q >trm_f.json 2>/dev/null
    run_bemfit fit trm.csv --steps 20 --time-resolved trm_steps.csv --term lev --moments --json -q \
        >trm_m.json 2>/dev/null
    run_bemfit fit trm0.csv --steps 20 --time-resolved trm0_steps.csv --term lev --moments \
        --moment-scale 10 --json -q >trm_0.json 2>/dev/null
    if msg=$(python3 - trm_f.json trm_m.json trm_0.json <<'PY' 2>&1
import json, sys
f, m, z = (json.load(open(p)) for p in sys.argv[1:4])
for name, truth in (("C_Pa", 2.7), ("C_D0", 0.15), ("lev", 0.3)):
    est, se = m["coefficients"][name]["value"], m["coefficients"][name]["se"]
    se_f = f["coefficients"][name]["se"]
    assert abs(est - truth) < 4 * se, (name, est, truth, se)
    assert se < 0.25 * se_f, (name, se, se_f)
mo = m["time_resolved"]["moments"]
assert mo["N_steps"] == 1200 and mo["body_origin"] and 0.2 < mo["RMS_moment_uNm"] < 0.4, mo
# noise-free: the coefficients exactly, moments included
zc = {k: v["value"] for k, v in z["coefficients"].items()}
assert abs(zc["C_Pa"] - 2.7) < 1e-9 and abs(zc["C_D0"] - 0.15) < 1e-9, zc
assert abs(zc["lev"] - 0.3) < 1e-9 and z["time_resolved"]["moments"]["scale_mm"] == 10
PY
    ); then pass; else fail "fit --moments: $msg"; fi
fi
# bad input of moments (docs/time-resolved.md)
sed '1s/$/,Mx_uNm,My_uNm/; 2,$s/$/,0,0/' st_lab.csv >st_mgroup.csv
sed '1s/$/,Mx_uNm,My_uNm,Mz_uNm/; 2,$s/$/,0,0,0/; 6s/,0$/,nan/' st_lab.csv >st_mnan.csv
check_table 1 <<'TABLE'
fit --moments without moment columns | st_lab.csv:1: step table: fitting moments needs the measured moment columns Mx_uNm, My_uNm, Mz_uNm | fit wb.csv --wing wing.csv --time-resolved st_lab.csv --moments
moment columns as a group | st_mgroup.csv:1: step table: columns come as a group: expected all of Mx_uNm, My_uNm, Mz_uNm | fit wb.csv --wing wing.csv --time-resolved st_mgroup.csv --moments
nan moment in a step | st_mnan.csv:6:[0-9]+: column 'Mz_uNm': expected a number | fit wb.csv --wing wing.csv --time-resolved st_mnan.csv --moments
TABLE
check_table 2 <<'TABLE'
fit --moments without a step table | --moments fits the measured moments of a step table | fit wb.csv --wing wing.csv --moments
fit --moment-scale without --moments | --moment-scale needs --moments | fit wb.csv --wing wing.csv --time-resolved st_lab.csv --moment-scale 10
fit --moments with --residuals | --residuals is per force row | fit wb.csv --wing wing.csv --time-resolved st_lab.csv --moments --residuals r.csv
TABLE

# ---- the streamed time-resolved fit equals the one that holds its rows ----
# fit --time-resolved reduces each wingbeat's rows to normal equations as
# they come (fit/stream.h); with --residuals it holds every row and fits
# by QR (fit/lsq.c). Every number of the two must agree to rounding: with a
# term, with C_D0 held at its bound (no drag offset in the truth), and on
# a single robotic-wing cycle (one cluster: no clustered errors).
check "simulate without a drag offset" 0 "" --accepted -- simulate --wingbeats 40 --sequences 4 \
    --insects 1 --steps 20 --seed 5 --coef 2.7,0 -o trz.csv --time-resolved trz_steps.csv -q
if custom "streamed time-resolved fit = the fit of the held rows, number by number"; then
    ok=1 why=""
    for args in "trsub.csv --steps 20 --time-resolved trsub_steps.csv --term lev --term wagner" \
        "trz.csv --steps 20 --time-resolved trz_steps.csv" \
        "$HERE/../../data/robofly_wingbeat.csv --time-resolved $HERE/../../data/robofly_steps.csv"; do
        # shellcheck disable=SC2086
        run_bemfit fit $args --json -q >str_a.json 2>/dev/null
        # shellcheck disable=SC2086
        run_bemfit fit $args --json -q --residuals str_res.csv >str_b.json 2>/dev/null
        if ! msg=$(python3 - str_a.json str_b.json <<'PY' 2>&1
import json, math, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
n = [0]
def walk(x, y, path):
    if isinstance(x, dict):
        assert set(x) == set(y), (path, set(x) ^ set(y))
        for k in x: walk(x[k], y[k], path + '.' + k)
    elif isinstance(x, list):
        assert len(x) == len(y), path
        for i, (u, v) in enumerate(zip(x, y)): walk(u, v, '%s[%d]' % (path, i))
    elif isinstance(x, float) or isinstance(y, float):
        if x is None or y is None or math.isnan(x) or math.isnan(y):
            assert x is y or (x != x and y != y) or x == y, (path, x, y)
            return
        n[0] += 1
        assert abs(x - y) <= 1e-9 * max(1.0, abs(x), abs(y)), (path, x, y)
    else:
        assert x == y, (path, x, y)
walk(a, b, '')
assert n[0] > 30, n
PY
        ); then ok=0 why="$why; $args: $msg"; fi
    done
    [ "$ok" = 1 ] && pass || fail "streamed fit differs$why"
fi
