# shellcheck shell=bash
# One JSON vocabulary across commands (issue 16, docs/json.md): every
# command's --json, on the shipped data, is strict JSON valid against its
# definition in docs/json-schema.json, where unknown keys are an error. So a
# key a command invents, or the old spellings (se_C_Pa, C_Pa_sd, R2_x_b, an
# R2 array), fails here until docs/json.md and the schema say it.

JSON_CHECK=$(dirname "$BEMFIT")/tests/json_check
SCHEMA=$HERE/../../docs/json-schema.json
SHIPPED=$HERE/../../data

# json_case NAME DEF ARG...: bemfit ARG... exits 0 and its standard output
# validates against $defs/DEF.
json_case() {
    local name=$1 def=$2
    shift 2
    custom "json: $name" --accepted || return 0
    if ! run_bemfit "$@" >js.out 2>js.err; then
        fail "json: $name" "bemfit $* failed: $(head -c 300 js.err)"
    elif ! msg=$("$JSON_CHECK" "$SCHEMA" "$def" js.out 2>&1); then
        fail "json: $name" "bemfit $*" "$msg"
    else
        pass
    fi
}

if [ ! -x "$JSON_CHECK" ]; then
    custom "json: the validator" --accepted && fail "json: the validator" "no $JSON_CHECK (built with the tests)"
else
    # The validator itself: it refuses what it must.
    if custom "json: the validator refuses unknown keys, wrong types and bad JSON" --accepted; then
        printf '{"models": [{"model": "x", "se_C_Pa": 1}]}' >js_bad1.json
        printf '{"rows": [{"model": 3}]}' >js_bad2.json
        printf '{"rows": [] } x' >js_bad3.json
        printf '{"a": 1, "a": 2}' >js_bad4.json
        bad=""
        "$JSON_CHECK" "$SCHEMA" compare js_bad1.json 2>/dev/null && bad="$bad unknown-key"
        "$JSON_CHECK" "$SCHEMA" ablate js_bad2.json 2>/dev/null && bad="$bad wrong-type"
        "$JSON_CHECK" "$SCHEMA" ablate js_bad3.json 2>/dev/null && bad="$bad trailing-garbage"
        "$JSON_CHECK" "$SCHEMA" ablate js_bad4.json 2>/dev/null && bad="$bad duplicate-key"
        [ -z "$bad" ] && pass || fail "json: the validator accepted:$bad"
    fi

    EX=$SHIPPED/example.csv.gz
    # All but the plain fit on the shipped set's first 600 wingbeats, the
    # slowest on its first 240 (the suite runs under the sanitizers too).
    gzip -dc "$EX" | head -n 601 >js_ex600.csv
    gzip -dc "$EX" | head -n 241 >js_ex240.csv
    json_case "fit" fit fit -q --json "$EX"
    json_case "fit --estimator ols" fit fit -q --json --estimator ols js_ex600.csv
    json_case "fit --no-drag-offset --term" fit fit -q --json --no-drag-offset --term lev js_ex600.csv
    json_case "fit --term fixed" fit fit -q --json --term lev=fixed --term wagner js_ex600.csv
    json_case "fit of a sums table" fit fit -q --json sums.csv
    json_case "fit of one flight sequence (nulls)" fit fit -q --json one_sequence.csv
    json_case "fit --time-resolved" fit fit -q --json "$SHIPPED/robofly_wingbeat.csv" \
        --time-resolved "$SHIPPED/robofly_steps.csv" --steps 20
    json_case "fit --by" fit_by fit -q --json --by insect --permutations 19 --by-table js_by.csv js_ex600.csv
    json_case "compare" compare compare -q --json --model base --model base+lev --model base-d0+lev=fixed js_ex600.csv
    json_case "ablate" ablate ablate -q --json --draws 20 js_ex240.csv
    json_case "subsample" subsample subsample -q --json --draws 50 js_ex600.csv
    json_case "diagnose" diagnose diagnose -q --json js_ex240.csv
    json_case "power" power power -q --json --effect lev=0.2 --wingbeats 300 --reps 2
    json_case "calibrate" calibrate calibrate -q --json --reps 10 js_ex240.csv
    json_case "chordscan" chordscan chordscan -q --json js_ex600.csv
    if custom "json: simulate --truth" --accepted; then
        if ! run_bemfit simulate -q --wingbeats 60 --effect lev=0.2 -o js_sim.csv --truth js_truth.json 2>js.err; then
            fail "json: simulate --truth" "$(head -c 300 js.err)"
        elif ! msg=$("$JSON_CHECK" "$SCHEMA" simulate_truth js_truth.json 2>&1); then
            fail "json: simulate --truth" "$msg"
        else
            pass
        fi
    fi
    # No wall-clock time in any JSON (it differs run to run).
    if custom "json: no seconds" --accepted; then
        run_bemfit chordscan -q --json js_ex600.csv >js_c1.json 2>/dev/null
        if grep -q '"seconds"' js_c1.json; then fail "json: chordscan --json carries seconds"; else pass; fi
    fi
fi
