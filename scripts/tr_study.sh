#!/usr/bin/env bash
# Issue 15's evidence (docs/time-resolved.md): the identifiability of every
# catalogue term in stroke averages of 26 541 free-flight wingbeats against
# the per-step rows of 200 simulated wingbeats, the recovery of lev, wagner
# and rotational hidden at strengths the stroke averages cannot see, the
# coverage of the clustered intervals over many simulated sets, and the cost
# of a time-resolved fit.
#
# Usage: [FULL=1] scripts/tr_study.sh BEMFIT WORKDIR [SETS]
#   SETS  simulated sets for the coverage study [default: 100]
#   FULL  1: also diagnose 26 541 stroke-averaged wingbeats with each effect hidden
# Long (tens of minutes on 2 cores); prints the tables as Markdown.
set -eu
B=$1
W=$2
SETS=${3:-100}
mkdir -p "$W"
cd "$W"
py() { python3 - "$@"; }
t0() { date +%s.%N; }

# 1. Stroke averages of 26 541 free-flight wingbeats, no hidden effect, and
#    their force histories (for the cost of a 26 541-wingbeat time-resolved fit).
[ -s ff.csv.gz ] || "$B" simulate -q -o ff.csv.gz --time-resolved ff_steps.csv.gz
[ -s diag_ff.json ] || "$B" diagnose ff.csv.gz --json -q >diag_ff.json

# 2. 200 time-resolved wingbeats, no hidden effect: the time-resolved design.
SIM200=(--wingbeats 200 --sequences 20 --insects 4)
[ -s tr0.csv ] || "$B" simulate -q "${SIM200[@]}" -o tr0.csv --time-resolved tr0_steps.csv
[ -s diag_tr0.json ] || "$B" diagnose tr0.csv --time-resolved tr0_steps.csv --json -q >diag_tr0.json

# 3. Each of lev, wagner, rotational hidden at 0.4 x the stroke averages'
#    5-sigma detectable strength (2 s.e. of the 26 541-wingbeat fit): in the
#    stroke averages of 26 541 wingbeats, and in 200 time-resolved wingbeats.
: >strengths.txt
for e in lev wagner rotational; do
    s=$(py "$e" <<'PY'
import json, sys
r = {x['term']: x for x in json.load(open('diag_ff.json'))['screen']}
print('%.4g' % (0.4 * r[sys.argv[1]]['detectable_5sigma']))
PY
)
    echo "$e $s" >>strengths.txt
    [ "${FULL:-0}" = 1 ] && { [ -s "ffe_$e.json" ] || "$B" simulate -q -o "ffe_$e.csv.gz" --effect "$e=$s" &&
        "$B" diagnose "ffe_$e.csv.gz" --json -q >"ffe_$e.json"; }
    # FULL=1: also the stroke averages of 26 541 wingbeats with the effect hidden
    # (an hour on a shared machine); otherwise the 5-sigma threshold says it.
    [ -s "tre_$e.json" ] || { "$B" simulate -q "${SIM200[@]}" -o "tre_$e.csv" --effect "$e=$s" \
        --time-resolved "tre_${e}_steps.csv" &&
        "$B" diagnose "tre_$e.csv" --time-resolved "tre_${e}_steps.csv" --json -q >"tre_$e.json"; }
done

# 4. Coverage over SETS simulated sets of 200 wingbeats (new kinematics and
#    noise each), lev hidden at 0.1 and fitted.
if [ ! -s coverage.txt ]; then
    for k in $(seq 1 "$SETS"); do
        "$B" simulate -q --seed "$k" "${SIM200[@]}" --effect lev=0.1 -o cov.csv \
            --time-resolved cov_steps.csv
        "$B" fit cov.csv --time-resolved cov_steps.csv --term lev --json -q >cov.json
        py <<'PY' >>coverage.txt
import json
f = json.load(open('cov.json'))
c = f['coefficients']
print(*(c[k][q] for k in ('C_Pa', 'C_D0', 'lev') for q in ('value', 'se', 'se_naive')))
PY
    done
fi

# 5. Cost of a time-resolved fit (user time; the wall clock on a shared machine says little).
cost() {
    /usr/bin/time -f "%U %e %M" "$B" fit "$1" --time-resolved "$2" -q >/dev/null 2>>"$3"
}
[ -s cost200.txt ] || cost tr0.csv tr0_steps.csv cost200.txt
[ -s cost26541.txt ] || cost ff.csv.gz ff_steps.csv.gz cost26541.txt
[ -s cost_sa.txt ] || /usr/bin/time -f "%U %e %M" "$B" fit ff.csv.gz -q >/dev/null 2>>cost_sa.txt

py <<'PY'
import json
ff = {x['term']: x for x in json.load(open('diag_ff.json'))['screen']}
tr = {x['term']: x for x in json.load(open('diag_tr0.json'))['screen']}
print('| term | orthogonal share, stroke averages (26 541 wingbeats) | orthogonal share, time-resolved (200 wingbeats, 20 000 steps) | 5-sigma strength, stroke averages | 5-sigma strength, time-resolved |')
print('| --- | --- | --- | --- | --- |')
for t in ['lev', 'wagner', 'rotational', 'clapfling', 'amscale', 'bodydrag']:
    print('| %s | %.2f %% | %.1f %% | %.3g | %.3g |' % (t, 100 * ff[t]['orthogonal_share'],
          100 * tr[t]['orthogonal_share'], ff[t]['detectable_5sigma'], tr[t]['detectable_5sigma']))
print()
print('| hidden | truth | stroke averages, 26 541: strength +/- s.e., evidence | time-resolved, 200: strength +/- s.e., evidence, rank |')
print('| --- | --- | --- | --- |')
for line in open('strengths.txt'):
    e, s = line.split()
    try:
        a = {x['term']: x for x in json.load(open('ffe_%s.json' % e))['screen']}[e]
        sa = '%.4f +/- %.4f, %s' % (a['coefficients'][e]['value'], a['coefficients'][e]['se'], a['evidence'])
    except OSError:
        sa = 'below 5 sigma = %.3g (not run)' % ff[e]['detectable_5sigma']
    scr = json.load(open('tre_%s.json' % e))['screen']
    b = {x['term']: x for x in scr}[e]
    rank = [x['term'] for x in scr].index(e) + 1
    print('| %s | %s | %s | %.4f +/- %.4f, %s, %d of %d |' % (e, s, sa, b['coefficients'][e]['value'],
          b['coefficients'][e]['se'], b['evidence'], rank, len(scr)))
print()
rows = [list(map(float, l.split())) for l in open('coverage.txt')]
truth = [2.7, 0.15, 0.1]
n = len(rows)
print('| coverage of 95 %% intervals over %d sets of 200 wingbeats | C_Pa | C_D0 | lev |' % n)
print('| --- | --- | --- | --- |')
for name, off in (('clustered by wingbeat', 1), ('naive', 2)):
    cov = [sum(abs(r[3 * k] - truth[k]) <= 1.96 * r[3 * k + off] for r in rows) / n for k in range(3)]
    print('| %s | %.3f | %.3f | %.3f |' % (name, *cov))
print()
for f, what in (('cost200.txt', 'time-resolved fit, 200 wingbeats (20 000 steps)'),
                ('cost26541.txt', 'time-resolved fit, 26 541 wingbeats (2 654 100 steps, gzip)'),
                ('cost_sa.txt', 'stroke-averaged fit, 26 541 wingbeats (gzip)')):
    u, e, m = open(f).read().split()[-3:]
    print('| %s | %s s user | %s s wall | %.0f MB |' % (what, u, e, float(m) / 1024))
PY
