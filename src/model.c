#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/model.h"

void bem_model_force(const bem_sums *s, double c_pa, double c_d0, int with_added_mass,
                     double f[3])
{
    for (int ax = 0; ax < 3; ax++) {
        f[ax] = c_pa * (s->pa[0][ax] + s->pa[1][ax]) + c_d0 * (s->d0[0][ax] + s->d0[1][ax]);
        if (with_added_mass) f[ax] += s->am[0][ax] + s->am[1][ax];
    }
}

bem_status bem_model_fit_run(const bem_dataset *ds, const bem_model_spec *spec,
                             bem_model_fit *out, bem_error *err)
{
    static const char *const names[2] = {"C_Pa", "C_D0"};
    memset(out, 0, sizeof *out);
    out->spec = *spec;
    out->n = ds->n;
    out->n_seq = ds->n_seq;
    out->n_insect = ds->n_insect;
    const int p = spec->no_drag_offset ? 1 : 2;
    const size_t n = ds->n;
    if (n < (size_t)p)
        return bem_error_set(err, BEM_ERR_RANK,
                             "%zu wingbeat%s for %d coefficients (%s): need at least %d "
                             "wingbeats",
                             n, n == 1 ? "" : "s", p, p == 1 ? "C_Pa" : "C_Pa, C_D0", p);
    double *x = malloc(3 * n * (size_t)p * sizeof *x);
    double *y = malloc(3 * n * sizeof *y);
    double *meas = malloc(3 * n * sizeof *meas);
    double *fitted = malloc(3 * n * sizeof *fitted);
    bem_status st = BEM_OK;
    if (!x || !y || !meas || !fitted) {
        st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory for %zu wingbeats", n);
        goto done;
    }
    for (size_t i = 0; i < n; i++) {
        const bem_sums *s = &ds->sums[i];
        for (int ax = 0; ax < 3; ax++) {
            size_t r = 3 * i + (size_t)ax;
            x[r * (size_t)p] = s->pa[0][ax] + s->pa[1][ax];
            if (p == 2) x[r * 2 + 1] = s->d0[0][ax] + s->d0[1][ax];
            y[r] = s->fmeas[ax] - (spec->no_added_mass ? 0.0 : s->am[0][ax] + s->am[1][ax]);
        }
    }
    /* Identical design rows in every wingbeat make each term constant across
     * wingbeats: the coefficients would rest on one wingbeat's three axes and
     * the per-axis goodness of fit would be undefined. Real recordings never
     * do this; an export that repeats one row does. */
    size_t differ = 1;
    while (differ < n && memcmp(x, x + 3 * differ * (size_t)p, 3 * (size_t)p * sizeof *x) == 0)
        differ++;
    if (n > 1 && differ == n) {
        st = bem_error_set(err, BEM_ERR_RANK,
                           "rank deficient across wingbeats: all %zu wingbeats have the "
                           "same blade-element sums, so %s constant across wingbeats and the "
                           "fit would rest on one wingbeat (rows repeated in the export?)",
                           n, p == 1 ? "the term of C_Pa is" : "the terms of C_Pa and C_D0 are");
        goto done;
    }
    const int nonneg[2] = {0, 1};
    bem_fit_problem pb = {.n = n, .p = p, .x = x, .y = y, .cluster = ds->seq_id,
                          .n_clusters = ds->n_seq, .nonneg = nonneg, .names = names};
    st = bem_fit_solve(&pb, &out->fit, err);
    if (st != BEM_OK) goto done;
    out->c_pa = out->fit.beta[BEM_COEF_PA];
    out->c_d0 = p == 2 ? out->fit.beta[BEM_COEF_D0] : 0.0;
    out->c_d0_constrained = p == 2 && out->fit.clamped[BEM_COEF_D0];
    for (size_t i = 0; i < n; i++) {
        const bem_sums *s = &ds->sums[i];
        double f[3];
        bem_model_force(s, out->c_pa, out->c_d0, !spec->no_added_mass, f);
        bem_lab_to_body(s->att_mean, f, &fitted[3 * i]);
        bem_lab_to_body(s->att_mean, s->fmeas, &meas[3 * i]);
    }
    for (int ax = 0; ax < 3; ax++)
        bem_line_fit_compute(n, meas + ax, fitted + ax, 3, &out->axis[ax]);
done:
    free(x);
    free(y);
    free(meas);
    free(fitted);
    return st;
}
