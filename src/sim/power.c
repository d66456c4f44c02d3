/* Power analysis of the simulator (`bemfit power`, power.h): how often a
 * hidden effect of a given strength is detected by a fit of simulated data. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/fit/lsq.h"
#include "bemfit/sim/power.h"
#include "sim_internal.h"

bem_status bem_sim_power(const bem_sim_params *p, const bem_wing_shape *shape,
                         const bem_power_spec *spec, bem_progress_fn progress, void *progress_ctx,
                         bem_power_result *out, bem_error *err)
{
    memset(out, 0, sizeof *out);
    if (spec->reps < 1 || spec->reps > 100000)
        return bem_error_set(err, BEM_ERR_RANGE, "reps: expected 1..100000, got %d", spec->reps);
    if (!bem_effect_info_of(spec->effect))
        return bem_error_set(err, BEM_ERR_RANGE, "effect: unknown effect id %d", (int)spec->effect);
    if (!(spec->z_crit > 0.0))
        return bem_error_set(err, BEM_ERR_RANGE, "the detection threshold must be positive");
    bem_sim_params q = *p;
    q.n_effects = 1;
    q.effect[0] = spec->effect;
    q.strength[0] = spec->strength;
    bem_options fo;
    bem_options_default(&fo);
    static const char *const names[3] = {"C_Pa", "C_D0", "effect"};
    const int nonneg3[3] = {0, 1, 0}, nonneg2[2] = {0, 1};
    double sum[2] = {0, 0}, sum2 = 0.0;
    bem_status st = BEM_OK;
    for (int rep = 0; rep < spec->reps && st == BEM_OK; rep++) {
        q.seed = p->seed + (uint64_t)rep;
        bem_sim_data d;
        st = bem_simulate(&q, shape, NULL, NULL, &d, err);
        if (st != BEM_OK) break;
        const size_t n = d.n;
        bem_sums *sums = malloc(n * sizeof *sums);
        double *x = malloc(3 * n * 3 * sizeof *x), *x2 = malloc(3 * n * 2 * sizeof *x2);
        double *y = malloc(3 * n * sizeof *y);
        int *cl = malloc(n * sizeof *cl);
        if (!sums || !x || !x2 || !y || !cl) st = bem_error_set(err, BEM_ERR_NOMEM, "power: out of memory");
        if (st == BEM_OK) st = bem_sim_sums_with(&d, &fo, &spec->effect, 1, shape, sums, err);
        if (st == BEM_OK) {
            /* F_meas - Sigma_A = C_Pa Sigma_Pa + C_D0 Sigma_D0 [+ s Sigma_e] */
            for (size_t i = 0; i < n; i++) {
                const bem_sums *s = &sums[i];
                cl[i] = d.wb[i].sequence;
                for (int ax = 0; ax < 3; ax++) {
                    const size_t r = 3 * i + (size_t)ax;
                    x[3 * r] = x2[2 * r] = s->pa[0][ax] + s->pa[1][ax];
                    x[3 * r + 1] = x2[2 * r + 1] = s->d0[0][ax] + s->d0[1][ax];
                    x[3 * r + 2] = s->extra[0][0][ax] + s->extra[0][1][ax];
                    y[r] = s->fmeas[ax] - (s->am[0][ax] + s->am[1][ax]);
                }
            }
            bem_fit_problem pb = {.n = n, .p = 3, .x = x, .y = y, .cluster = cl,
                                  .n_clusters = (size_t)d.n_sequences, .nonneg = nonneg3,
                                  .names = names};
            bem_fit_result full, base;
            st = bem_fit_solve(&pb, &full, err);
            if (st == BEM_OK) {
                pb.p = 2;
                pb.x = x2;
                pb.nonneg = nonneg2;
                st = bem_fit_solve(&pb, &base, err);
            }
            if (st == BEM_OK) {
                const double est = full.beta[2], se = full.se_cluster[2];
                out->reps++;
                if (fabs(est / se) > spec->z_crit) out->detected++;
                sum[0] += est;
                sum2 += est * est;
                sum[1] += se;
                out->z_mean += est / se;
                out->c_pa_base_mean += base.beta[0];
                out->c_d0_base_mean += base.beta[1];
                out->c_pa_full_mean += full.beta[0];
                out->c_d0_full_mean += full.beta[1];
                out->mse_base_mean += base.mse;
                out->mse_full_mean += full.mse;
            }
        }
        free(sums);
        free(x);
        free(x2);
        free(y);
        free(cl);
        bem_sim_data_free(&d);
        if (st == BEM_OK && progress) progress(progress_ctx, (size_t)rep + 1);
    }
    if (st != BEM_OK) return st;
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
    out->detectable = (spec->z_crit + 0.8416212335729143) * out->se_mean;
    return BEM_OK;
}
