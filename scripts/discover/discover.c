/*
 * Issue 13 study: what diagnose's forward selection selects on simulated
 * data sets, many seeds per condition (docs/diagnose.md reports the numbers).
 *
 * For every seed: simulate in memory (bem_simulate), optionally hide a user
 * term in the measured force (its force added to F_meas at a strength, as
 * tests/test_diagnose.c does for effects outside the catalogue), evaluate the
 * base sums and every catalogue regressor, run bem_design_stepwise, and print
 * one line: seed, the selected model, each step's strength +/- s.e., and the
 * best term of the first screen with its evidence. A summary line counts the
 * sets where anything was selected (the false-positive rate on null data)
 * and where the best term reached weak evidence, with binomial s.e.
 *
 * Usage: bemfit_discover [--sets K] [--seed0 A] [--wingbeats N] [--sequences S]
 *          [--ar PHI] [--effect NAME=S]... [--chord F] [--hide 'TERM'=S]
 *          [--noise-scale A] [--insects I]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/diagnose.h"
#include "bemfit/analysis/profile.h"
#include "bemfit/engine/blade.h"
#include "bemfit/engine/effects.h"
#include "bemfit/engine/terms.h"
#include "bemfit/fit/design.h"
#include "bemfit/io/shipped.h"
#include "bemfit/kin/wing.h"
#include "bemfit/sim/simulate.h"

#include "../../tests/discover_set.h"

static void rate(const char *what, int k, int n)
{
    const double p = (double)k / n;
    if (k == 0)
        printf("# %s: 0/%d (95 %% upper bound %.1f %%)\n", what, n, 100.0 * (1.0 - pow(0.05, 1.0 / n)));
    else
        printf("# %s: %d/%d = %.1f %% +/- %.1f %%\n", what, k, n, 100.0 * p, 100.0 * sqrt(p * (1 - p) / n));
}

int main(int argc, char **argv)
{
    bem_sim_params p;
    bem_sim_params_default(&p);
    p.threads = 1;
    p.n_wingbeats = 2000;
    p.n_sequences = 60;
    int sets = 10, seed0 = 1;
    bem_term hide = {0};
    double hide_strength = 0.0;
    int have_hide = 0, shapes = 1, insects = 0;
    for (int a = 1; a + 1 < argc; a += 2) {
        const char *o = argv[a], *v = argv[a + 1];
        if (!strcmp(o, "--sets")) sets = atoi(v);
        else if (!strcmp(o, "--seed0")) seed0 = atoi(v);
        else if (!strcmp(o, "--wingbeats")) p.n_wingbeats = atol(v);
        else if (!strcmp(o, "--sequences")) p.n_sequences = atoi(v);
        else if (!strcmp(o, "--ar")) p.noise_ar = atof(v);
        else if (!strcmp(o, "--chord")) p.opt.f_q = atof(v);
        else if (!strcmp(o, "--noise-scale"))
            for (int ax = 0; ax < 3; ax++) p.noise_sd[ax] *= atof(v);
        else if (!strcmp(o, "--insects")) insects = atoi(v);
        else if (!strcmp(o, "--shapes")) shapes = atoi(v);
        else if (!strcmp(o, "--effect")) {
            char name[64];
            double st = 0;
            if (sscanf(v, "%63[^=]=%lf", name, &st) != 2 || bem_effect_lookup(name) < 0) {
                fprintf(stderr, "--effect NAME=S\n");
                return 2;
            }
            p.effect[p.n_effects] = (bem_effect_id)bem_effect_lookup(name);
            p.strength[p.n_effects++] = st;
        } else if (!strcmp(o, "--hide")) {
            /* 'NAME = EXPR @ DIR' then '=S' after the last '=' */
            char *spec = strdup(v), *eq = strrchr(spec, '=');
            bem_error err = {0};
            if (!eq) return 2;
            *eq = '\0';
            hide_strength = atof(eq + 1);
            if (bem_term_parse(spec, &hide, &err) != BEM_OK) {
                fprintf(stderr, "--hide: %s\n", err.msg);
                return 2;
            }
            free(spec);
            have_hide = 1;
        } else {
            fprintf(stderr, "unknown option %s\n", o);
            return 2;
        }
    }
    p.n_insects = insects > 0 ? insects : p.n_sequences < 36 ? p.n_sequences : 36 * p.n_sequences / 854 + 1;
    bem_error err = {0};
    bem_wing_shape shape;
    if (bem_wing_shape_default(&shape, &err) != BEM_OK) return 1;
    int selected = 0, weak = 0, done = 0;
    for (int k = 0; k < sets; k++) {
        p.seed = (uint64_t)(seed0 + k);
        set s;
        if (!make_set(&s, &p, &shape, have_hide ? &hide : NULL, hide_strength, shapes)) return 1;
        bem_model base = {0};
        static bem_stepwise sw;
        if (bem_design_stepwise(&s.d, &base, 10, 1, BEM_STEPWISE_MAX, shapes ? &s.prof : NULL, NULL, &sw, &err) != BEM_OK) {
            fprintf(stderr, "stepwise: %s\n", err.msg);
            return 1;
        }
        char m[512];
        bem_model_format(&sw.selected, s.d.term_names, m, sizeof m);
        const bem_screen_row *top = &sw.screen[0][0];
        printf("%d %s", (int)p.seed, m);
        if (isfinite(sw.f_q)) printf("+chord(f_q=%.2f)", sw.f_q);
        for (int q = 0; q < sw.n_steps; q++)
            printf(" | %s %.4g +/- %.3g z %.1f", row_name(&s, &sw.step[q].row), sw.step[q].row.coef,
                   sw.step[q].row.se, sw.step[q].row.cv_z);
        for (int q = 0; q < sw.n_screen[0] && q < 3; q++) {
            const bem_screen_row *r = &sw.screen[0][q];
            printf(" | #%d %s %.4g +/- %.3g CV %.3f %% z %.1f %s", q + 1, row_name(&s, r), r->coef, r->se,
                   r->cv_gain_pct, r->cv_z, r->evidence == 2 ? "strong" : r->evidence ? "weak" : "none");
        }
        printf(" | first screen: best %s %s CV %.3f %% z %.2f; C_Pa %.4f C_D0 %.4f\n",
               row_name(&s, top), top->evidence == 2 ? "strong" : top->evidence ? "weak" : "none",
               top->cv_gain_pct, top->cv_z, sw.n_steps ? sw.step[sw.n_steps - 1].c_pa : sw.c_pa0,
               sw.n_steps ? sw.step[sw.n_steps - 1].c_d0 : sw.c_d00);
        fflush(stdout);
        selected += sw.n_steps > 0;
        weak += top->evidence > 0;
        done++;
        free_set(&s);
    }
    char what[128];
    snprintf(what, sizeof what, "ar %.2f, %ld wingbeats / %d sequences: sets with a term selected",
             p.noise_ar, p.n_wingbeats, p.n_sequences);
    rate(what, selected, done);
    rate("sets whose best first-screen term has weak or strong evidence", weak, done);
    bem_term_clear(&hide);
    bem_wing_shape_free(&shape);
    return 0;
}
