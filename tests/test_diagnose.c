/*
 * Proof of the diagnosis on simulated data with hidden effects (issue "find
 * what the model misses"; strengths in docs/diagnose.md):
 *
 *  - each catalogue effect, hidden at about twice the strength detectable at
 *    5 sigma in 3 000 wingbeats, is ranked first by the screen with at least
 *    weak evidence, adding it recovers the true strength within 3 clustered
 *    s.e. and makes it significant (5 s.e.), and C_Pa and C_D0 come back to
 *    their true values within 3 s.e.; for the effects with a direct
 *    kinematic signature (clap-and-fling: tip separation; LEV: angle of
 *    attack; Wagner: stroke amplitude, the distance travelled) a related
 *    covariate is among the top three. Rotational circulation, body drag and
 *    the added-mass scale leave per-wingbeat residuals far below the noise
 *    (R^2 well under 1 %), so no single covariate ranks reliably; the screen
 *    finds them because it pools every wingbeat with the right form;
 *  - with no hidden effect no term shows strong evidence (several seeds);
 *  - an effect outside the catalogue, added to the measured force, is found
 *    and recovered by a user-defined term.
 */
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/covariates.h"
#include "bemfit/analysis/diagnose.h"
#include "bemfit/core/error.h"
#include "bemfit/core/rng.h"
#include "bemfit/engine/blade.h"
#include "bemfit/engine/effects.h"
#include "bemfit/engine/terms.h"
#include "bemfit/fit/design.h"
#include "bemfit/io/shipped.h"
#include "bemfit/kin/wing.h"
#include "bemfit/sim/simulate.h"
#include "check.h"
#include "sim_size.h"
#include "ivqd_rows.h"

#define N_CAT BEM_EFFECT_COUNT

typedef struct {
    bem_sim_data sim;
    bem_sums *sums, *iv; /* the instruments of ivqd, the default estimator */
    double *terms, *cov; /* terms: the regressors, then their instruments */
    int *cluster;
    long *prev;
    const char *names[N_CAT + 1], *cov_names[BEM_NCOV];
    bem_term user;
    bem_design d;
} study;

/* Simulate, then evaluate the base sums, every catalogue regressor (and the
 * user term, if any) and the covariates on the data as written. */
static int study_make(study *s, uint64_t seed, const char *effect, double strength,
                      const char *user_term, const bem_wing_shape *shape)
{
    bem_error err = {0};
    memset(s, 0, sizeof *s);
    bem_sim_params p;
    sim_params_sized(&p, seed, 12, 100, 3000);

    if (effect) {
        p.n_effects = 1;
        p.effect[0] = (bem_effect_id)bem_effect_lookup(effect);
        p.strength[0] = strength;
    }
    if (bem_simulate(&p, shape, NULL, NULL, &s->sim, &err) != BEM_OK) {
        CHECK(0, "simulate: %s", err.msg);
        return 0;
    }
    const size_t n = s->sim.n;
    const int nt = N_CAT + (user_term != NULL);
    bem_term terms[N_CAT + 1];
    memset(terms, 0, sizeof terms);
    for (int k = 0; k < N_CAT; k++) {
        terms[k].catalogue = 1;
        terms[k].effect = (bem_effect_id)k;
        snprintf(terms[k].name, sizeof terms[k].name, "%s", bem_effect_info_of((bem_effect_id)k)->name);
        s->names[k] = bem_effect_info_of((bem_effect_id)k)->name;
    }
    if (user_term) {
        CHECK(bem_term_parse(user_term, &s->user, &err) == BEM_OK, "user term: %s", err.msg);
        terms[N_CAT] = s->user;
        s->names[N_CAT] = s->user.name;
    }
    bem_options o;
    bem_options_default(&o);
    bem_engine *e = bem_engine_new(&o, shape, &err);
    CHECK(e && bem_engine_set_terms(e, terms, nt, &err) == BEM_OK, "engine: %s", err.msg);
    bem_covariates *cv = bem_covariates_new(e, bem_wing_shape_mean_chord(shape), &err);
    s->sums = calloc(2 * n, sizeof *s->sums);
    s->iv = s->sums + n;
    s->terms = malloc(2 * n * (size_t)nt * 3 * sizeof *s->terms);
    s->cov = malloc(n * BEM_NCOV * sizeof *s->cov);
    s->cluster = malloc(n * sizeof *s->cluster);
    s->prev = malloc(n * sizeof *s->prev);
    CHECK(ivqd_rows(e, &s->sim, s->sums, s->iv, s->prev, &err), "sums: %s", err.msg);
    for (size_t i = 0; i < n; i++) {
        CHECK(bem_covariates_eval(cv, &s->sim.wb[i].wb, 2.7, 0.15, s->cov + i * BEM_NCOV, &err) == BEM_OK,
              "covariates: %s", err.msg);
        s->cluster[i] = s->sim.wb[i].sequence;
        for (int w = 0; w < 2; w++)
            for (int k = 0; k < nt; k++)
                for (int ax = 0; ax < 3; ax++)
                    s->terms[((size_t)w * n * (size_t)nt + i * (size_t)nt + (size_t)k) * 3 + (size_t)ax] =
                        ivqd_term(w ? &s->iv[i] : &s->sums[i], k, ax);
    }
    for (int k = 0; k < BEM_NCOV; k++) s->cov_names[k] = bem_covariate_name((bem_covariate)k);
    s->d = (bem_design){.n = n, .sums = s->sums, .n_terms = nt, .term_names = s->names,
                        .terms = s->terms, .n_cov = BEM_NCOV, .cov_names = s->cov_names,
                        .cov = s->cov, .cluster = s->cluster, .n_clusters = (size_t)s->sim.n_sequences,
                        .iv = s->iv, .iv_terms = s->terms + n * (size_t)nt * 3, .prev = s->prev};
    bem_covariates_free(cv);
    bem_engine_free(e);
    return 1;
}

static void study_free(study *s)
{
    bem_sim_data_free(&s->sim);
    bem_term_clear(&s->user);
    free(s->sums);
    free(s->terms);
    free(s->cov);
    free(s->cluster);
    free(s->prev);
}

static int term_index(const study *s, const char *name)
{
    for (int k = 0; k < s->d.n_terms; k++)
        if (!strcmp(s->names[k], name)) return k;
    return -1;
}

/* Screen, check the winner, refit with it and check the recovery. */
static void check_found(study *s, const char *name, double strength, const char *const *related)
{
    bem_error err = {0};
    bem_model base = {0};
    bem_screen_row rows[N_CAT + 1];
    CHECK(bem_design_screen(&s->d, &base, 10, 1, rows, &err) == BEM_OK, "screen: %s", err.msg);
    const char *top = s->names[rows[0].term];
    printf("%-10s hidden %-6g: top '%s' CV gain %.2f %% z %.1f, t %.1f, evidence %d\n", name, strength,
           top, rows[0].cv_gain_pct, rows[0].cv_z, rows[0].coef / rows[0].se, rows[0].evidence);
    CHECK(!strcmp(top, name), "%s hidden: the screen ranks '%s' first", name, top);
    CHECK(rows[0].evidence >= 1, "%s hidden: no evidence (z %.2f)", name, rows[0].cv_z);

    bem_model m = {0};
    m.n_terms = 1;
    m.term[0] = term_index(s, name);
    bem_fit f;
    CHECK(bem_fit_model(&s->d, &m, NULL, &f, &err) == BEM_OK, "fit: %s", err.msg);
    /* The design's rotations, formed once (bem_design_rotations), give the
     * fit that forms them per wingbeat, bitwise. */
    bem_design dr = s->d;
    double *rb = bem_design_rotations(&s->d);
    dr.rb = rb;
    bem_fit fr;
    CHECK(rb && bem_fit_model(&dr, &m, NULL, &fr, &err) == BEM_OK, "fit: %s", err.msg);
    CHECK(!memcmp(fr.beta, f.beta, sizeof f.beta) && !memcmp(fr.se_cluster, f.se_cluster, sizeof f.se_cluster) &&
              !memcmp(fr.axis, f.axis, sizeof f.axis) && fr.rss == f.rss,
          "%s: the fit with the design's rotations differs", name);
    free(rb);
    /* Base columns through d.chord (a chord point's, diagnose) fit as the
     * same values written into copies of the sums and the instruments. */
    const size_t n = s->d.n, stride = 12; /* two points per wingbeat: the second */
    double *chord = malloc(2 * n * stride * sizeof *chord);
    bem_sums *cs = malloc(2 * n * sizeof *cs);
    if (chord && cs) {
        uint64_t h = 0x5eed;
        bem_design dc = s->d, dv = s->d;
        for (size_t i = 0; i < 2 * n * stride; i++)
            chord[i] = 0.5 + (double)(bem_splitmix64(&h) >> 11) * 0x1p-53;
        for (size_t i = 0; i < n; i++)
            for (size_t w = 0; w < 2; w++) {
                bem_sums *c = &cs[w * n + i];
                const double *v = chord + (w * n + i) * stride + 6;
                *c = (w ? s->d.iv : s->d.sums)[i];
                for (int ax = 0; ax < 3; ax++) {
                    c->pa[0][ax] = v[ax], c->pa[1][ax] = 0.0;
                    c->d0[0][ax] = v[3 + ax], c->d0[1][ax] = 0.0;
                }
            }
        dc.chord = chord + 6, dc.chord_iv = chord + n * stride + 6, dc.chord_stride = stride;
        dv.sums = cs, dv.iv = cs + n;
        bem_fit fc, fv;
        CHECK(bem_fit_model(&dc, &m, NULL, &fc, &err) == BEM_OK && bem_fit_model(&dv, &m, NULL, &fv, &err) == BEM_OK,
              "fit: %s", err.msg);
        CHECK(!memcmp(fc.beta, fv.beta, sizeof fc.beta) && !memcmp(fc.se_cluster, fv.se_cluster, sizeof fc.se_cluster) &&
                  !memcmp(fc.axis, fv.axis, sizeof fc.axis) && fc.rss == fv.rss && fc.beta[0] != f.beta[0],
              "%s: the fit with d.chord's base columns differs from the one with them in the sums", name);
    }
    free(chord);
    free(cs);
    const double se = f.se_term[0];
    CHECK(fabs(f.coef_term[0] - strength) <= 3 * se, "%s: strength %.4g +/- %.3g, truth %g", name,
          f.coef_term[0], se, strength);
    CHECK(fabs(f.coef_term[0]) >= 5 * se, "%s: not significant: %.4g +/- %.3g", name, f.coef_term[0], se);
    CHECK(fabs(f.c_pa - 2.70) <= 3 * f.se_cluster[0], "%s: C_Pa %.4f +/- %.4f", name, f.c_pa,
          f.se_cluster[0]);
    CHECK(fabs(f.c_d0 - 0.15) <= 3 * f.se_cluster[1], "%s: C_D0 %.4f +/- %.4f", name, f.c_d0,
          f.se_cluster[1]);
    if (!related) return;
    bem_fit f0;
    bem_covariate_row cr[BEM_NCOV];
    CHECK(bem_fit_model(&s->d, &base, NULL, &f0, &err) == BEM_OK &&
              bem_design_covariates(&s->d, &base, &f0, cr, &err) == BEM_OK,
          "covariates: %s", err.msg);
    int found = 0;
    for (int k = 0; k < 3; k++)
        for (const char *const *r = related; *r; r++) found |= !strcmp(s->cov_names[cr[k].cov], *r);
    CHECK(found, "%s: no related covariate among the top three (%s, %s, %s)", name,
          s->cov_names[cr[0].cov], s->cov_names[cr[1].cov], s->cov_names[cr[2].cov]);
}

int main(void)
{
    bem_error err = {0};
    bem_wing_shape shape;
    CHECK(bem_wing_shape_default(&shape, &err) == BEM_OK, "%s", err.msg);
    static const char *const rel_clap[] = {"tip_separation_down", NULL};
    static const char *const rel_lev[] = {"alpha_mean_deg", "alpha_p90_deg", "share_above_45", NULL};
    static const char *const rel_wagner[] = {"stroke_amplitude_deg", "alpha_mean_deg", NULL};
    static const struct {
        const char *name;
        double strength;
        const char *const *related;
    } cases[] = {
        {"clapfling", 2.0, rel_clap}, {"rotational", 0.8, NULL}, {"lev", 3.0, rel_lev},
        {"wagner", 0.8, rel_wagner},  {"bodydrag", 0.06, NULL}, {"amscale", 0.4, NULL},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        study s;
        if (study_make(&s, 4, cases[c].name, cases[c].strength, NULL, &shape))
            check_found(&s, cases[c].name, cases[c].strength, cases[c].related);
        study_free(&s);
    }
    /* False-positive control: no hidden effect, several seeds. */
    for (uint64_t seed = 11; seed <= 13; seed++) {
        study s;
        if (!study_make(&s, seed, NULL, 0.0, NULL, &shape)) continue;
        bem_model base = {0};
        bem_screen_row rows[N_CAT];
        CHECK(bem_design_screen(&s.d, &base, 10, 1, rows, &err) == BEM_OK, "%s", err.msg);
        for (int k = 0; k < N_CAT; k++)
            CHECK(rows[k].evidence < 2, "seed %d, no hidden effect: strong evidence for '%s' (z %.1f)",
                  (int)seed, s.names[rows[k].term], rows[k].cv_z);
        printf("no effect, seed %d: best '%s' CV gain %.3f %% z %.1f\n", (int)seed, s.names[rows[0].term],
               rows[0].cv_gain_pct, rows[0].cv_z);
        study_free(&s);
    }
    /* Outside the catalogue: a loss of pressure force beyond a stall angle
     * of 60 deg, hidden in the measured force and found by a user term. */
    const char *stall = "stall = 0.5*rho*U^2*c*dr*(alpha > 1.0472 ? sin(alpha) - 0.866 : 0) @ normal";
    const double k_stall = -4.0;
    study s;
    if (study_make(&s, 21, NULL, 0.0, stall, &shape)) {
        for (size_t i = 0; i < s.d.n; i++)
            for (int ax = 0; ax < 3; ax++)
                s.sums[i].fmeas[ax] += k_stall * s.terms[(i * (size_t)s.d.n_terms + N_CAT) * 3 + (size_t)ax];
        check_found(&s, "stall", k_stall, NULL);
    }
    study_free(&s);
    bem_wing_shape_free(&shape);
    return check_summary("test_diagnose");
}
