/* Per-wingbeat descriptors for the data figures (describe.h, figs 3, 4)
 * and the density of the wing kinematics over the wingbeat (fig. 5). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/describe.h"
#include "bemfit/analysis/hover.h"
#include "bemfit/core/array.h"
#include "bemfit/engine/blade.h"

void bem_wingbeat_describe(const bem_sampler *sm, const bem_wingbeat *wb, bem_wingbeat_stats *out)
{
    /* The measured force of MODEL.md §7 uses the discrete mean at the N_t
     * steps; the acceleration shown beside it (fig. 3) uses the same mean. */
    const double T = wb->period;
    const int n_t = bem_sampler_steps(sm);
    double acc[3] = {0}, att[3] = {0}, speed = 0.0;
    for (int t = 0; t < n_t; t++) {
        double v[3];
        for (int i = 0; i < 3; i++) {
            double d1, d2, a;
            bem_sampler_eval(sm, &wb->q[BEM_VAR_X + i], t, NULL, &d1, &d2);
            bem_sampler_eval(sm, &wb->q[BEM_VAR_YAW + i], t, &a, NULL, NULL);
            v[i] = d1 / T;
            acc[i] += d2 / (T * T) / n_t;
            att[i] += a / n_t;
        }
        speed += sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) / n_t;
    }
    bem_lab_to_body(att, acc, out->acc_body);
    out->speed = speed;
    out->freq = 1.0 / T;
    for (int w = 0; w < 2; w++) out->amplitude[w] = bem_stroke_amplitude(wb, w);
}

/* The four quantities of wingbeat wb at its N_t steps into v[q * n_t + t]:
 * phi, theta, omega_0 of the right wing from their series (MODEL.md §3),
 * alpha at mid-span from the engine's history (§6). */
static void kin_values(const bem_sampler *sm, const bem_wingbeat *wb, const bem_history_step *h,
                       double *v)
{
    static const bem_var var[3] = {BEM_VAR_PHI_R, BEM_VAR_THETA_R, BEM_VAR_OMEGA0_R};
    const int n_t = bem_sampler_steps(sm);
    for (int t = 0; t < n_t; t++) {
        for (int q = 0; q < 3; q++) bem_sampler_eval(sm, &wb->q[var[q]], t, &v[q * n_t + t], NULL, NULL);
        v[BEM_DENS_ALPHA * n_t + t] = h[t].alpha_mid[0];
    }
}

/* kin_values of wb[0..n) into v + i per, their histories at c_pa, c_d0 a
 * batch at a time on the engine's threads; with alpha, their alpha
 * distributions (one: room for a batch) added into it in wingbeat order. */
static bem_status kin_values_all(bem_engine *e, const bem_sampler *sm, size_t n,
                                 const bem_wingbeat *wb, double c_pa, double c_d0,
                                 bem_history_step *h, bem_alpha_hist *one, bem_alpha_hist *alpha,
                                 double *v, bem_error *err)
{
    const int n_t = bem_sampler_steps(sm);
    const size_t per = (size_t)BEM_NDENS * (size_t)n_t;
    bem_status st = BEM_OK;
    for (size_t i0 = 0; i0 < n && st == BEM_OK; i0 += BEM_HISTORY_BATCH) {
        const size_t m = n - i0 < BEM_HISTORY_BATCH ? n - i0 : BEM_HISTORY_BATCH;
        st = bem_engine_history_batch(e, m, wb + i0, c_pa, c_d0, 0, h, alpha ? one : NULL, NULL, err);
        for (size_t i = 0; st == BEM_OK && i < m; i++) {
            kin_values(sm, &wb[i0 + i], h + i * (size_t)n_t, v + (i0 + i) * per);
            if (alpha) bem_alpha_hist_add(alpha, &one[i]);
        }
    }
    return st;
}

bem_status bem_kin_density_run(bem_engine *e, size_t n, const bem_wingbeat *wb,
                               const bem_wingbeat *ref, double c_pa, double c_d0,
                               bem_alpha_hist *alpha, bem_kin_density *out, bem_error *err)
{
    const int n_t = bem_engine_options(e)->n_t;
    const size_t per = (size_t)BEM_NDENS * (size_t)n_t;
    memset(out, 0, sizeof *out);
    out->n_t = n_t;
    double *v = malloc((n ? n : 1) * per * sizeof *v), *tmp = malloc((n ? n : 1) * (size_t)n_t * sizeof *tmp);
    bem_history_step *h = malloc(BEM_HISTORY_BATCH * (size_t)n_t * sizeof *h);
    bem_alpha_hist *one = alpha ? malloc(BEM_HISTORY_BATCH * sizeof *one) : NULL;
    out->ref = ref ? malloc(per * sizeof *out->ref) : NULL;
    bem_sampler *sm = bem_sampler_new(n_t);
    bem_status st = BEM_OK;
    if (!v || !tmp || !h || (alpha && !one) || (ref && !out->ref) || !sm) {
        st = bem_error_set(err, BEM_ERR_NOMEM, "kinematics density: out of memory for %zu wingbeats", n);
        goto done;
    }
    st = kin_values_all(e, sm, n, wb, c_pa, c_d0, h, one, alpha, v, err);
    if (st == BEM_OK && ref) st = kin_values_all(e, sm, 1, ref, c_pa, c_d0, h, NULL, NULL, out->ref, err);
    if (st != BEM_OK) goto done;
    const size_t m = n * (size_t)n_t;
    for (int q = 0; q < BEM_NDENS; q++) {
        /* The 0.5-99.5 % range, so that a few odd wingbeats do not squeeze
         * the bulk into a few bins. */
        for (size_t i = 0; i < n; i++) memcpy(tmp + i * (size_t)n_t, v + i * per + (size_t)q * (size_t)n_t, (size_t)n_t * sizeof *tmp);
        const size_t k_lo = m ? (size_t)(0.005 * (double)(m - 1)) : 0;
        const size_t k_hi = m ? (size_t)(0.995 * (double)(m - 1)) : 0;
        out->lo[q] = m ? bem_select_double(tmp, m, k_lo) : 0.0;
        out->hi[q] = m ? bem_select_double(tmp + k_lo, m - k_lo, k_hi - k_lo) : 1.0;
        if (!(out->hi[q] > out->lo[q])) out->hi[q] = out->lo[q] + 1.0;
        const double w = (out->hi[q] - out->lo[q]) / BEM_DENS_VALUE_BINS;
        for (size_t i = 0; i < n; i++)
            for (int t = 0; t < n_t; t++) {
                const double x = v[i * per + (size_t)q * (size_t)n_t + (size_t)t];
                const int j = (int)floor((x - out->lo[q]) / w);
                if (!(j >= 0 && j < BEM_DENS_VALUE_BINS)) continue;
                out->count[q][j][t * BEM_DENS_PHASE_BINS / n_t] += 1.0;
            }
    }
done:
    BEM_FREE(v, tmp, h, one);
    bem_sampler_free(sm);
    if (st != BEM_OK) bem_kin_density_free(out);
    return st;
}

void bem_kin_density_free(bem_kin_density *d)
{
    if (!d) return;
    free(d->ref);
    d->ref = NULL;
}
