# shellcheck shell=bash
# bemfit harmonics and simulate --frames (issue 14): the round trip from a
# simulated table through its frames back to the same fit, and bad frames:
# each a located error or a one-line warning, nothing half-written.

# rel_within A B TOL: |A - B| <= TOL |B|
rel_within() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; m = b < 0 ? -b : b; exit !(d <= t * m) }'; }

if custom "frames: simulate -> frames -> harmonics -> fit reproduces the table's fit" --accepted; then
    if run_bemfit simulate --wingbeats 400 --seed 5 -q -o fr_sim.csv --frames fr_frames.csv.gz &&
        run_bemfit harmonics -q fr_frames.csv.gz --wingbeats fr_sim.csv -o fr_h.csv &&
        run_bemfit fit -q --json fr_sim.csv >fr_a.json && run_bemfit fit -q --json fr_h.csv >fr_b.json; then
        ok=1
        for k in C_Pa C_D0 MSE_mN2; do
            a=$(json_num fr_a.json "$k") b=$(json_num fr_b.json "$k")
            rel_within "$b" "$a" 1e-6 || { ok=0; msg="$k: table $a, from frames $b"; }
        done
        [ "$ok" -eq 1 ] && pass || fail "frames round trip: $msg"
    else
        fail "frames round trip did not run"
    fi
fi
check "harmonics: segmentation, summary on stderr" 0 "^bemfit harmonics: [0-9]+ wingbeats written, 0 left out" \
    --accepted --stdout-min 1000 -- harmonics fr_frames.csv.gz
check "harmonics: the table it writes is read by fit" 0 "" --accepted --stdout-regex "C_Pa" \
    -- fit -q fr_h.csv

# Small frame tables, written here: one sequence of I01, 20 frames a wingbeat.
FR_HEAD="insect,sequence,t_ms,x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg,phiR_deg,thetaR_deg,phiL_deg,thetaL_deg,omega0R_deg,omegarR_deg,omega0L_deg,omegarL_deg,mass_mg,rho_kgm3,wing_length_mm"
# fr_rows SEQ N T_SCALE ANGLE_SCALE: N frames of a 5 ms wingbeat.
fr_rows() {
    awk -v seq="$1" -v n="$2" -v ts="$3" -v as="$4" 'BEGIN {
        pi = 3.14159265358979; for (j = 0; j < n; j++) { t = j * 0.25; s = t / 5
            phi = (10 - 40 * cos(2 * pi * s)) * as; th = (3 + 5 * cos(4 * pi * s)) * as
            om = (40 * sin(2 * pi * s)) * as
            printf "I01,%s,%.10g,0,0,%.6g,0,%g,0,%.10g,%.10g,%.10g,%.10g,%.10g,0,%.10g,0,150,1.2,10\n",
                seq, t * ts, -9.81e3 * 0 + 0.001 * j, 45 * as, phi, th, phi, th, om, om } }'
}
{ echo "$FR_HEAD"; fr_rows S1 200 1 1; } >fr_good.csv
{ echo "$FR_HEAD"; fr_rows S1 200 1 1 | sed '7{h;d};8G'; } >fr_order.csv
{ echo "$FR_HEAD"; fr_rows S1 200 1 1 | sed '7p'; } >fr_dup.csv
{ echo "$FR_HEAD"; fr_rows S1 200 0.001 1; } >fr_seconds.csv
{ echo "$FR_HEAD"; fr_rows S1 200 1 0.0174533; } >fr_radians.csv
{ echo "$FR_HEAD"; fr_rows S1 12 1 1; } >fr_short.csv
{ echo "$FR_HEAD"; fr_rows S1 200 1 1; fr_rows S2 12 1 1; } >fr_one_short.csv
{ echo "$FR_HEAD" | sed 's/t_ms/frame/'; fr_rows S1 200 4 1; } >fr_frame.csv
{ echo "$FR_HEAD"; fr_rows S1 200 1 1 | sed '30,40s/^\(I01,S1,[^,]*,[^,]*,[^,]*,[^,]*,[^,]*,[^,]*,[^,]*\),[^,]*,/\1,,/'; } >fr_missing.csv
echo "sequence,period_ms" >fr_bounds_none.csv
printf 'sequence,period_ms\nS1,5\nS1,5\nS1,abc\n' >fr_bounds_bad.csv
# A yaw of 2.2e24 deg, where 360 deg is below the double's resolution: it
# cannot be unwrapped, so it is refused (the fuzzer once found it taken).
{ echo "$FR_HEAD"; fr_rows S1 200 1 1 | sed '4s/^\(I01,S1,[^,]*,[^,]*,[^,]*,[^,]*\),[^,]*,/\1,2.2e24,/'; } >fr_huge.csv

check "harmonics: good frames" 0 "^bemfit harmonics: 8 wingbeats written, 0 left out" --accepted \
    --stdout-min 1000 -- harmonics fr_good.csv
check "harmonics: missing values skipped and counted" 0 \
    "^bemfit harmonics: 200 frames in 1 sequences: 11 with a missing value" --accepted \
    --stdout-min 1000 -- harmonics fr_missing.csv
check "harmonics: frame numbers with --fps" 0 "^bemfit harmonics: 8 wingbeats written" --accepted \
    --stdout-min 1000 -- harmonics fr_frame.csv --fps 4000
check "harmonics: t_ms in seconds warns" 0 \
    "^bemfit harmonics: warning: fr_seconds\.csv:2: frames 0\.00025 ms apart in sequence 'S1' look like seconds" \
    -- harmonics -q fr_seconds.csv -o fr_seconds_out.csv
check "harmonics: angles in radians warn" 0 \
    "^bemfit harmonics: warning: fr_radians\.csv:2: the stroke angle phiR_deg spans .* which looks like radians" \
    -- harmonics -q fr_radians.csv -o fr_radians_out.csv
check "harmonics: one short sequence is reported and left out" 0 \
    "^bemfit harmonics: warning: sequence 'S2' \(line 202\): shorter than one wingbeat: 12 frames" \
    -- harmonics -q fr_one_short.csv -o fr_one_short_out.csv
check_table 1 --stdout-empty --no-file fr_out.csv --no-tmp <<'EOF'
frames: out of time order | ^bemfit harmonics: fr_order\.csv:9:8: frames out of time order in sequence 'S1': 1\.5 ms after 1\.75 ms | harmonics fr_order.csv -o fr_out.csv
frames: duplicate time | ^bemfit harmonics: fr_dup\.csv:9:8: duplicate time 1\.5 ms in sequence 'S1' | harmonics fr_dup.csv -o fr_out.csv
frames: shorter than one wingbeat | ^bemfit harmonics: no wingbeat could be made from the 12 frames of 1 sequence$ | harmonics fr_short.csv -o fr_out.csv
frames: frame numbers without --fps | ^bemfit harmonics: fr_frame\.csv:1: the time column is 'frame': give the frame rate \(--fps\)$ | harmonics fr_frame.csv -o fr_out.csv
frames: a wingbeat table is not frames | ^bemfit harmonics: fr_sim\.csv:2:[0-9]+: column 'x_c0': a harmonic coefficient: this is a wingbeat table, not a frame table | harmonics fr_sim.csv -o fr_out.csv
frames: boundaries without rows | ^bemfit harmonics: fr_bounds_none\.csv: no wingbeats after the header$ | harmonics fr_good.csv --wingbeats fr_bounds_none.csv -o fr_out.csv
frames: an angle too large to unwrap | ^bemfit harmonics: fr_huge\.csv:5:23: column 'yaw_deg': expected an angle within \+-1e\+07 deg, got 2\.2e\+24$ | harmonics fr_huge.csv -o fr_out.csv
frames: bad boundary | ^bemfit harmonics: fr_bounds_bad\.csv:4:4: column 'period_ms': expected a number > 0, got "abc"$ | harmonics fr_good.csv --wingbeats fr_bounds_bad.csv -o fr_out.csv
frames: no boundaries for the sequence | ^bemfit harmonics: no wingbeat could be made | harmonics fr_good.csv --wingbeats fr_sim.csv -o fr_out.csv
EOF
check_table 2 --stdout-empty <<'EOF'
harmonics: bad --orders | ^bemfit harmonics: --orders: expected three orders BODY,TIP,TWIST in 0\.\.100, got '1,4'$ | harmonics fr_good.csv --orders 1,4
harmonics: bad --cubic | ^bemfit harmonics: --cubic: expected three of 0, 1 or test as BODY,TIP,TWIST, got '1,2,0'$ | harmonics fr_good.csv --cubic 1,2,0
harmonics: --cubic too short | ^bemfit harmonics: --cubic: expected three of 0, 1 or test as BODY,TIP,TWIST, got '1,test'$ | harmonics fr_good.csv --cubic 1,test
harmonics: --cubic too long | ^bemfit harmonics: --cubic: expected three of 0, 1 or test as BODY,TIP,TWIST, got '1,1,1,1'$ | harmonics fr_good.csv --cubic 1,1,1,1
harmonics: --cubic prefix of test | ^bemfit harmonics: --cubic: expected three of 0, 1 or test as BODY,TIP,TWIST, got '1,te,1'$ | harmonics fr_good.csv --cubic 1,te,1
harmonics: --cubic-alpha 1 | ^bemfit harmonics: --cubic-alpha: expected a level in \(0, 1\), got '1' | harmonics fr_good.csv --cubic-alpha 1
harmonics: no FRAMES | ^bemfit harmonics: missing | harmonics
simulate: --fps 0 | ^bemfit simulate: --fps | simulate --frames x.csv --fps 0
simulate: frames and table both to stdout | ^bemfit simulate: --frames -: standard output already carries the results; give --frames a file$ | simulate --frames -
EOF

# The shipped frames under the paper's basis (--cubic 1,1,1): the
# unconstrained C_D0 is about -1.6 +/- 0.13, so the one-sided interval is
# [0, 0]; the fit must say the data reject C_D0 >= 0, not leave [0, 0] bare,
# and must not say so on the default basis, where C_D0 is inside its bound.
if custom "fit: an interval [0, 0] says the data reject C_D0 >= 0" --accepted; then
    frames=$HERE/../../data/frames_example.csv.gz
    if run_bemfit harmonics -q "$frames" --cubic 1,1,1 -o fr_paper.csv &&
        run_bemfit harmonics -q "$frames" -o fr_default.csv &&
        run_bemfit fit -q fr_paper.csv >fr_paper.txt && run_bemfit fit -q fr_default.csv >fr_default.txt; then
        if ! grep -q 'C_D0 .*\[0, 0.00000\]' fr_paper.txt; then
            fail "C_D0 not at [0, 0] on the paper's basis: $(grep C_D0 fr_paper.txt | head -1)"
        elif ! grep -q 'the data reject C_D0 >= 0' fr_paper.txt; then
            fail "[0, 0] without the note that the data reject C_D0 >= 0"
        elif grep -q 'reject C_D0' fr_default.txt; then
            fail "the note printed on the default basis: $(grep C_D0 fr_default.txt | head -1)"
        else
            pass
        fi
    else
        fail "harmonics or fit on the shipped frames did not run"
    fi
fi
