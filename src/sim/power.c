/* Power analysis of the simulator (`bemfit power`, power.h): how often a
 * hidden effect of a given strength is detected by a fit of simulated data. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/fit/design.h"
#include "bemfit/fit/model.h"
#include "bemfit/io/dataset.h"
#include "bemfit/sim/power.h"
#include "sim_internal.h"

/* The base model and the base model with the effect as a fitted term, on
 * the data set of one simulated replicate with its instruments: the fit of
 * every command (design.h), so ivqd, as `fit` would make of the written
 * table. */
static bem_status fit_rep(const bem_sim_data *d, const bem_options *fo, bem_effect_id effect,
                          const bem_wing_shape *shape, const char *name, bem_fit *base,
                          bem_fit *full, bem_error *err)
{
    bem_dataset ds;
    double *terms = NULL;
    bem_status st = bem_sim_dataset_with(d, fo, &effect, 1, shape, &ds, err);
    if (st != BEM_OK) return st;
    bem_design des;
    st = bem_design_from_dataset(&ds, 1, &name, &des, &terms, err);
    const bem_model without = {0}, with = {.n_terms = 1}; /* term 0 fitted */
    if (st == BEM_OK) st = bem_fit_model(&des, &with, NULL, full, err);
    if (st == BEM_OK) st = bem_fit_model(&des, &without, NULL, base, err);
    free(terms);
    bem_dataset_free(&ds);
    return st;
}

void bem_power_spec_default(bem_power_spec *s)
{
    memset(s, 0, sizeof *s);
    s->reps = 20;
    s->alpha = 0.05;
}

/* z with P(|N(0,1)| > z) = alpha, by bisection on erfc. */
static double z_two_sided(double alpha)
{
    double lo = 0.0, hi = 40.0;
    for (int i = 0; i < 200; i++) {
        const double mid = 0.5 * (lo + hi);
        if (erfc(mid / sqrt(2.0)) > alpha) lo = mid;
        else hi = mid;
    }
    return 0.5 * (lo + hi);
}

static bem_status check_spec(const bem_power_spec *spec, bem_error *err)
{
    if (spec->reps < 1 || spec->reps > 100000)
        return bem_error_set(err, BEM_ERR_RANGE, "reps: expected 1..100000, got %d", spec->reps);
    if (!bem_effect_info_of(spec->effect))
        return bem_error_set(err, BEM_ERR_RANGE, "effect: unknown effect id %d", (int)spec->effect);
    if (!(spec->alpha > 0.0 && spec->alpha < 1.0))
        return bem_error_set(err, BEM_ERR_RANGE, "alpha: expected 0 < A < 1, got %g", spec->alpha);
    return BEM_OK;
}

bem_status bem_sim_power_rep(const bem_sim_params *p, const bem_wing_shape *shape,
                             const bem_power_spec *spec, size_t rep, double rec[BEM_POWER_NREC],
                             bem_error *err)
{
    bem_status st = check_spec(spec, err);
    if (st != BEM_OK) return st;
    bem_sim_params q = *p;
    q.n_effects = 1;
    q.effect[0] = spec->effect;
    q.strength[0] = spec->strength;
    q.seed = p->seed + (uint64_t)rep;
    bem_options fo;
    bem_options_default(&fo);
    bem_sim_data d;
    st = bem_simulate(&q, shape, NULL, NULL, &d, err);
    if (st != BEM_OK) return st;
    bem_fit base, full;
    st = fit_rep(&d, &fo, spec->effect, shape, bem_effect_info_of(spec->effect)->name, &base,
                 &full, err);
    bem_sim_data_free(&d);
    if (st != BEM_OK) return st;
    const double r[BEM_POWER_NREC] = {full.beta[2], full.se_cluster[2], base.c_pa, base.c_d0,
                                      base.mse,     full.c_pa,          full.c_d0, full.mse};
    memcpy(rec, r, sizeof r);
    return BEM_OK;
}

void bem_sim_power_summarise(const bem_power_spec *spec, const double *rec, size_t reps,
                             bem_power_result *out)
{
    memset(out, 0, sizeof *out);
    out->z_crit = z_two_sided(spec->alpha);
    double sum[2] = {0, 0}, sum2 = 0.0;
    for (size_t rep = 0; rep < reps; rep++) {
        const double *r = rec + rep * BEM_POWER_NREC;
        const double est = r[0], se = r[1];
        out->reps++;
        if (fabs(est / se) > out->z_crit) out->detected++;
        sum[0] += est;
        sum2 += est * est;
        sum[1] += se;
        out->z_mean += est / se;
        out->c_pa_base_mean += r[2];
        out->c_d0_base_mean += r[3];
        out->mse_base_mean += r[4];
        out->c_pa_full_mean += r[5];
        out->c_d0_full_mean += r[6];
        out->mse_full_mean += r[7];
    }
    const double R = out->reps;
    out->power = out->detected / R;
    out->est_mean = sum[0] / R;
    out->est_sd = R > 1 ? sqrt(fmax(0.0, (sum2 - R * out->est_mean * out->est_mean) / (R - 1))) : 0.0;
    out->se_mean = sum[1] / R;
    out->z_mean /= R;
    out->c_pa_base_mean /= R;
    out->c_d0_base_mean /= R;
    out->c_pa_full_mean /= R;
    out->c_d0_full_mean /= R;
    out->mse_base_mean /= R;
    out->mse_full_mean /= R;
    /* 80 % power at a two-sided threshold z: the strength is (z + z_0.8) s.e. */
    out->detectable = (out->z_crit + 0.8416212335729143) * out->se_mean;
}
