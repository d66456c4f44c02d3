/*
 * Proof of the forward selection with shape families on simulated data
 * (issue "Discovery, round 2"; docs/diagnose.md "Proof"), under the default
 * estimator (ivqd: the designs carry the frozen-translation instruments).
 * 3 000 wingbeats, 100 sequences, 12 insects each (B: 12 000, 400), seeds
 * stated, nothing tuned to them (the noise of A and the strengths were set
 * from the detectable sizes, measured on seed 101, before these seeds were
 * run; "detectable": strong evidence, the t of 5 sigma at the regressor's
 * effective number of sequences):
 *
 *  A  (seed 31) the quasi-steady reference point of the truth at 85 % of the
 *     chord, the noise at NOISE_A of the default, where a move of 0.10 is
 *     about twice the move detectable at 5 clustered s.e.: the chord
 *     family's profile optimum is within 0.03 of 0.85 with strong evidence,
 *     and one term is selected, the chord point or rotational circulation
 *     (to first order the same force, docs/effects.md: on this seed
 *     rotational), with the other named as its alternative;
 *  B  (seed 32) clap-and-fling with a window envelope (a gain of 30 on the
 *     pressure force during the first 20 % of the downstroke, decaying as
 *     exp(-d_down), written as a user term and added to the measured force),
 *     on 400 sequences: a gain at near-touching tips lives in a few of them
 *     (about 5 effective of 100), and evidence from so few is weak whatever
 *     its s.e. says, so this set is four times the others: the first term
 *     selected is the clapfling~ family with the window
 *     envelope and a positive strength, the sign its physics predicts;
 *  C  (seed 33) two effects at once, lev 2.84 and bodydrag 0.109, twice
 *     the strengths 3 000 wingbeats detect with strong evidence under ivqd
 *     (docs/diagnose.md, measured on seed 101): both are selected, each
 *     within 3 s.e. of its truth;
 *  D  (seed 34) no hidden effect: nothing is selected;
 *  E  (seed 35, 4 000 wingbeats in 400 sequences) the catalogue's
 *     clap-and-fling at 3: it is selected (as the member of the clapfling~
 *     family with the catalogue's envelope, the same column), and the next
 *     screen leaves the plain term out (once an error that ended the screen).
 */
#include <math.h>

#include "bemfit/analysis/alternatives.h"
#include "bemfit/io/shipped.h"
#include "bemfit/kin/wing.h"
#include "check.h"
#include "sim_size.h"
#include "discover_set.h"

static void params(bem_sim_params *p, uint64_t seed) { sim_params_sized(p, seed, 12, 100, 3000); }


/* The selection on set s; the step whose row has this name, or NULL. */
static const bem_screen_step *step_named(const set *s, const bem_stepwise *sw, const char *prefix)
{
    for (int k = 0; k < sw->n_steps; k++)
        if (!strncmp(row_name(s, &sw->step[k].row), prefix, strlen(prefix))) return &sw->step[k];
    return NULL;
}

static bem_stepwise sw; /* large: static */

/* Doubles equal bit for bit (NAN included). */
static int same_bits(const double *a, const double *b, size_t n) { return !memcmp(a, b, n * sizeof *a); }

static int same_row(const bem_screen_row *a, const bem_screen_row *b)
{
    const double x[] = {a->coef, a->se, a->t, a->mse_drop_pct, a->cv_gain_pct, a->cv_z, a->d_aic,
                        a->d_bic, a->orthogonal, a->bias_pa, a->bias_d0, a->clusters_eff,
                        a->t_strong, a->detectable, a->d_c_pa, a->d_c_d0};
    const double y[] = {b->coef, b->se, b->t, b->mse_drop_pct, b->cv_gain_pct, b->cv_z, b->d_aic,
                        b->d_bic, b->orthogonal, b->bias_pa, b->bias_d0, b->clusters_eff,
                        b->t_strong, b->detectable, b->d_c_pa, b->d_c_d0};
    return a->term == b->term && a->family == b->family && a->member == b->member &&
           a->evidence == b->evidence && a->sign_opposite == b->sign_opposite &&
           same_bits(x, y, sizeof x / sizeof x[0]);
}

/* The selection of set s again on a pool of `threads`: every screen, row
 * and profile point bitwise that of the calling thread alone (sw). */
static void same_on_pool(const set *s, int threads, const char *label)
{
    static bem_stepwise pw;
    bem_error err = {0};
    bem_model base = {0};
    bem_workers *pool = bem_workers_new(threads, &err);
    CHECK(pool != NULL, "%s: pool: %s", label, err.msg);
    if (!pool) return;
    const bem_status st = bem_design_stepwise(&s->d, &base, 10, 1, BEM_STEPWISE_MAX, &s->prof, pool, &pw, &err);
    bem_workers_free(pool);
    CHECK(st == BEM_OK, "%s: stepwise on %d threads: %s", label, threads, err.msg);
    if (st != BEM_OK) return;
    int rows = 0, bad = 0;
    CHECK(pw.n_steps == sw.n_steps && pw.n_screens == sw.n_screens, "%s: %d threads: %d steps, %d alone",
          label, threads, pw.n_steps, sw.n_steps);
    for (int k = 0; k < sw.n_screens && k < pw.n_screens; k++) {
        bad += pw.n_screen[k] != sw.n_screen[k];
        for (int r = 0; r < sw.n_screen[k] && r < pw.n_screen[k]; r++, rows++)
            bad += !same_row(&pw.screen[k][r], &sw.screen[k][r]);
        for (int f = 0; f < s->prof.n_families; f++) {
            const bem_profile_curve *a = &pw.profile[k][f], *b = &sw.profile[k][f];
            bad += a->n != b->n || a->best != b->best ||
                   !same_bits(a->mse_drop_pct, b->mse_drop_pct, BEM_FAMILY_MAX) ||
                   !same_bits(a->cv_gain_pct, b->cv_gain_pct, BEM_FAMILY_MAX) ||
                   !same_bits(a->coef, b->coef, BEM_FAMILY_MAX) || !same_bits(a->se, b->se, BEM_FAMILY_MAX);
        }
    }
    printf("%s: on %d threads, %d screen rows and their profiles: %d differ\n", label, threads, rows, bad);
    CHECK(bad == 0, "%s: %d of the screens' rows or profiles differ on %d threads", label, bad, threads);
}

/* The row of the first screen whose name starts with prefix, or NULL. */
static const bem_screen_row *first_screen_row(const set *s, const char *prefix)
{
    for (int k = 0; k < sw.n_screen[0]; k++)
        if (!strncmp(row_name(s, &sw.screen[0][k]), prefix, strlen(prefix))) return &sw.screen[0][k];
    return NULL;
}

static int run(set *s, const char *label)
{
    bem_error err = {0};
    bem_model base = {0};
    if (bem_design_stepwise(&s->d, &base, 10, 1, BEM_STEPWISE_MAX, &s->prof, NULL, &sw, &err) != BEM_OK) {
        CHECK(0, "%s: stepwise: %s", label, err.msg);
        return 0;
    }
    printf("%s: %d steps:", label, sw.n_steps);
    for (int k = 0; k < sw.n_steps; k++)
        printf(" %s %.4g +/- %.3g (CV %.3f %%, z %.1f, %.1f sequences, t %.1f of %.2f)",
               row_name(s, &sw.step[k].row), sw.step[k].row.coef, sw.step[k].row.se,
               sw.step[k].row.cv_gain_pct, sw.step[k].row.cv_z, sw.step[k].row.clusters_eff,
               sw.step[k].row.t, sw.step[k].row.t_strong);
    const bem_screen_row *top = &sw.screen[sw.n_screens - 1][0];
    printf("; then best %s CV %.3f %% z %.1f, %.1f sequences, t %.1f of %.2f\n", row_name(s, top),
           top->cv_gain_pct, top->cv_z, top->clusters_eff, top->t, top->t_strong);
    return 1;
}

#define NOISE_A 0.4

int main(void)
{
    bem_error err = {0};
    bem_wing_shape shape;
    CHECK(bem_wing_shape_default(&shape, &err) == BEM_OK, "%s", err.msg);
    bem_sim_params p;
    set s;

    params(&p, 31);
    p.opt.f_q = 0.85;
    for (int ax = 0; ax < 3; ax++) p.noise_sd[ax] *= NOISE_A;
    if (make_set(&s, &p, &shape, NULL, 0.0, 1) && run(&s, "A chord 0.85")) {
        const bem_screen_row *c = first_screen_row(&s, "chord");
        CHECK(c != NULL, "A: no chord row");
        if (c) {
            printf("A: chord family f_q %.4f +/- %.3g, CV %.3f %%, z %.1f\n", c->coef, c->se, c->cv_gain_pct,
                   c->cv_z);
            CHECK(fabs(c->coef - 0.85) <= 0.03, "A: profile optimum f_q %.3f, truth 0.85", c->coef);
            CHECK(c->evidence == 2, "A: the chord family is not strong");
        }
        /* Rotational circulation's force is almost the linear part of the
         * move (both scale with the pitch rate), so the two tie within the
         * noise at this size and either may be named (docs/diagnose.md);
         * one of them, and nothing after it. */
        CHECK(sw.n_steps == 1, "A: %d terms selected, one expected", sw.n_steps);
        if (sw.n_steps >= 1) {
            const char *n0 = row_name(&s, &sw.step[0].row);
            CHECK(!strcmp(n0, "chord") || !strcmp(n0, "rotational"), "A: '%s' selected", n0);
            /* and the other named as its alternative, so the verdict gives both readings */
            int idx[BEM_SCREEN_MAX_ROWS];
            const int n_alt = bem_stepwise_alternatives(&sw, 0, idx, BEM_SCREEN_MAX_ROWS);
            const char *other = strcmp(n0, "chord") ? "chord" : "rotational";
            int named = 0;
            for (int q = 0; q < n_alt; q++) named |= !strcmp(row_name(&s, &sw.screen[0][idx[q]]), other);
            CHECK(named, "A: '%s' is not named as the alternative of '%s'", other, n0);
        }
        same_on_pool(&s, 3, "A");
    }
    free_set(&s);

    sim_params_sized(&p, 32, 12, 400, 12000);
    bem_term cfw;
    CHECK(bem_term_parse("cfw = 2.7*exp(-sep_down)*down*(s < 0.2*s_up)*0.5*rho*c*dr*U*abs(w_n) @ normal",
                         &cfw, &err) == BEM_OK, "%s", err.msg);
    if (make_set(&s, &p, &shape, &cfw, 30.0, 1) && run(&s, "B clapfling window 0.2")) {
        const bem_screen_row *c = sw.n_steps ? &sw.step[0].row : &sw.screen[0][0];
        CHECK(sw.n_steps >= 1, "B: nothing selected");
        CHECK(c->family >= 0 && !strcmp(s.prof.fam[c->family].name, "clapfling~"),
              "B: the first row is '%s', not the clapfling~ family", row_name(&s, c));
        if (c->family >= 0) {
            const bem_family *fa = &s.prof.fam[c->family];
            CHECK(c->coef > 0 && !c->sign_opposite, "B: strength %.3g", c->coef);
            CHECK(fa->param[c->member][0] == 1.0, "B: envelope of %s", row_name(&s, c));
            printf("B: %s, strength %.4g +/- %.3g\n", row_name(&s, c), c->coef, c->se);
        }
    }
    bem_term_clear(&cfw);
    free_set(&s);

    params(&p, 33);
    p.n_effects = 2;
    p.effect[0] = BEM_EFFECT_LEV, p.strength[0] = 2.84;
    p.effect[1] = BEM_EFFECT_BODYDRAG, p.strength[1] = 0.109;
    if (make_set(&s, &p, &shape, NULL, 0.0, 1) && run(&s, "C lev 2.84 + bodydrag 0.109")) {
        CHECK(sw.n_steps == 2, "C: %d terms selected, two expected", sw.n_steps);
        for (int e = 0; e < 2; e++) {
            const char *name = bem_effect_info_of(p.effect[e])->name;
            const bem_screen_step *st = step_named(&s, &sw, name);
            CHECK(st != NULL, "C: %s is not selected", name);
            if (st)
                CHECK(fabs(st->row.coef - p.strength[e]) <= 3 * st->row.se, "C: %s %.3g +/- %.2g, truth %.3g",
                      name, st->row.coef, st->row.se, p.strength[e]);
        }
    }
    free_set(&s);

    params(&p, 34);
    if (make_set(&s, &p, &shape, NULL, 0.0, 1) && run(&s, "D no effect"))
        CHECK(sw.n_steps == 0, "D: %d terms selected on null data", sw.n_steps);
    free_set(&s);

    sim_params_sized(&p, 35, 12, 400, 4000);
    p.n_effects = 1;
    p.effect[0] = BEM_EFFECT_CLAPFLING, p.strength[0] = 3.0;
    if (make_set(&s, &p, &shape, NULL, 0.0, 1) && run(&s, "E clapfling 3")) {
        CHECK(sw.n_steps >= 1, "E: nothing selected");
        const bem_screen_step *st = step_named(&s, &sw, "clapfling");
        CHECK(st && st->row.coef > 0.0, "E: clapfling not selected with a positive strength");
        /* The family's member with the catalogue's envelope is the plain term's
         * column: once one is in, the other leaves the next screen (the plain
         * term's row, or the member's point of the profile, NaN) instead of
         * failing it as collinear. On this seed the member wins the tie. */
        if (st && st->row.family >= 0 && sw.n_screens > 1) {
            CHECK(!strcmp(row_name(&s, &st->row), "clapfling~exp,x=0.2,d=1"), "E: '%s' selected",
                  row_name(&s, &st->row));
            for (int q = 0; q < sw.n_screen[1]; q++)
                CHECK(strcmp(row_name(&s, &sw.screen[1][q]), "clapfling"),
                      "E: the plain term screened beside its copy");
        }
        if (st && st->row.family < 0 && sw.n_screens > 1) {
            int excluded = 0, fam = -1;
            for (int f = 0; f < s.prof.n_families; f++)
                if (!strcmp(s.prof.fam[f].name, "clapfling~")) fam = f;
            CHECK(fam >= 0, "E: no clapfling~ family");
            for (int g = 0; fam >= 0 && g < sw.profile[1][fam].n; g++)
                if (isnan(sw.profile[1][fam].coef[g])) {
                    excluded++;
                    CHECK(!strcmp(s.d.term_names[s.prof.fam[fam].first + g], "clapfling~exp,x=0.2,d=1"),
                          "E: member '%s' left out", s.d.term_names[s.prof.fam[fam].first + g]);
                }
            CHECK(excluded == 1, "E: %d members left out of the family, 1 expected", excluded);
        }
    }
    free_set(&s);
    bem_wing_shape_free(&shape);
    return check_summary("test_discover");
}
