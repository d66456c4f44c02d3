#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/core/rng.h"
#include "bemfit/engine/blade.h"
#include "bemfit/fit/design.h"
#include "bemfit/fit/lsq.h"
#include "bemfit/io/dataset.h"


bem_status bem_design_from_dataset(const bem_dataset *ds, int n_terms,
                                   const char *const *term_names, bem_design *d,
                                   double **terms_buf, bem_error *err)
{
    memset(d, 0, sizeof *d);
    *terms_buf = NULL;
    if (n_terms < 0 || n_terms > BEM_MAX_EXTRA)
        return bem_error_set(err, BEM_ERR_RANGE, "%d terms, at most %d", n_terms, BEM_MAX_EXTRA);
    if (n_terms > 0) {
        for (size_t i = 0; i < ds->n; i++)
            if (ds->sums[i].n_extra < n_terms)
                return bem_error_set(err, BEM_ERR_RANGE,
                                     "wingbeat %zu carries %d term regressors, %d needed (terms "
                                     "need a wingbeat table)",
                                     i + 1, ds->sums[i].n_extra, n_terms);
        double *t = malloc(ds->n * (size_t)n_terms * 3 * sizeof *t);
        if (!t) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for the term regressors");
        for (size_t i = 0; i < ds->n; i++)
            for (int k = 0; k < n_terms; k++)
                for (int ax = 0; ax < 3; ax++)
                    t[(i * (size_t)n_terms + (size_t)k) * 3 + (size_t)ax] =
                        ds->sums[i].extra[k][0][ax] + ds->sums[i].extra[k][1][ax];
        *terms_buf = t;
    }
    d->n = ds->n;
    d->sums = ds->sums;
    d->n_terms = n_terms;
    d->term_names = term_names;
    d->terms = *terms_buf;
    d->cluster = ds->seq_id;
    d->n_clusters = ds->n_seq;
    return BEM_OK;
}


/* Response of wingbeat i and axis ax: F_meas less every known part of the
 * model (Sigma_A unless dropped, and the fixed-strength terms). */
static double response(const bem_design *d, const bem_design_model *m, size_t i, int ax)
{
    const bem_sums *s = &d->sums[i];
    double y = s->fmeas[ax] - (m->spec.no_added_mass ? 0.0 : bem_lr_sum(s->am, ax));
    for (int k = 0; k < m->n_terms; k++)
        if (m->fixed[k]) y -= m->strength[k] * bem_design_term(d, i, m->term[k])[ax];
    return y;
}

void bem_design_predict(const bem_design *d, const bem_design_model *m, const bem_design_fit *f,
                        size_t i, double out[3])
{
    const bem_sums *s = &d->sums[i];
    for (int ax = 0; ax < 3; ax++) {
        double v = f->coef_pa * bem_lr_sum(s->pa, ax) + f->coef_d0 * bem_lr_sum(s->d0, ax);
        if (!m->spec.no_added_mass) v += bem_lr_sum(s->am, ax);
        for (int k = 0; k < m->n_terms; k++) v += f->coef_term[k] * bem_design_term(d, i, m->term[k])[ax];
        out[ax] = v;
    }
}

bem_status bem_design_fit_model(const bem_design *d, const bem_design_model *m,
                                const unsigned char *mask, bem_design_fit *out, bem_error *err)
{
    memset(out, 0, sizeof *out);
    out->cv_mse = (double)NAN;
    int col_term[BEM_MAX_REG], p = 0;
    out->names[p++] = "C_Pa";
    if (!m->spec.no_drag_offset) out->names[p++] = "C_D0";
    for (int k = 0; k < m->n_terms; k++) {
        if (m->term[k] < 0 || m->term[k] >= d->n_terms)
            return bem_error_set(err, BEM_ERR_RANGE, "model term %d is not in the design", m->term[k]);
        col_term[k] = -1;
        if (m->fixed[k]) continue;
        if (p == BEM_MAX_REG)
            return bem_error_set(err, BEM_ERR_RANGE, "more than %d coefficients", BEM_MAX_REG);
        col_term[k] = p;
        out->names[p++] = d->term_names[m->term[k]];
    }
    out->p = p;
    size_t n = 0;
    for (size_t i = 0; i < d->n; i++) n += !mask || mask[i];
    if (n < (size_t)p) {
        char list[256] = "";
        for (int k = 0, len = 0; k < p && len < 200; k++)
            len += snprintf(list + len, sizeof list - (size_t)len, "%s%s", k ? ", " : "", out->names[k]);
        return bem_error_set(err, BEM_ERR_RANK,
                             "%zu wingbeat%s for %d coefficients (%s): need at least %d wingbeats", n,
                             n == 1 ? "" : "s", p, list, p);
    }
    double *x = malloc(3 * n * (size_t)p * sizeof *x), *y = malloc(3 * n * sizeof *y);
    int *cl = malloc(n * sizeof *cl), *remap = malloc((d->n_clusters + 1) * sizeof *remap);
    bem_status st = BEM_OK;
    if (!x || !y || !cl || !remap) {
        st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory for %zu wingbeats", n);
        goto done;
    }
    /* Clusters are renumbered over the wingbeats used, so that the CR1
     * factor counts only sequences that are present. */
    for (size_t g = 0; g <= d->n_clusters; g++) remap[g] = -1;
    size_t n_cl = 0, r = 0;
    for (size_t i = 0; i < d->n; i++) {
        if (mask && !mask[i]) continue;
        const bem_sums *s = &d->sums[i];
        int g = d->cluster ? d->cluster[i] : 0;
        if (remap[g] < 0) remap[g] = (int)n_cl++;
        cl[r] = remap[g];
        for (int ax = 0; ax < 3; ax++) {
            double *row = x + (3 * r + (size_t)ax) * (size_t)p;
            int c = 0;
            row[c++] = bem_lr_sum(s->pa, ax);
            if (!m->spec.no_drag_offset) row[c++] = bem_lr_sum(s->d0, ax);
            for (int k = 0; k < m->n_terms; k++)
                if (!m->fixed[k]) row[c++] = bem_design_term(d, i, m->term[k])[ax];
            y[3 * r + (size_t)ax] = response(d, m, i, ax);
        }
        r++;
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
                           "rank deficient across wingbeats: all %zu wingbeats have the same "
                           "blade-element sums, so %s constant across wingbeats and the fit would "
                           "rest on one wingbeat (rows repeated in the export?)",
                           n, p == 1 ? "the term of C_Pa is" : p == 2 ? "the terms of C_Pa and C_D0 are"
                                                                        : "the model's terms are");
        goto done;
    }
    int nonneg[BEM_MAX_REG] = {0};
    if (!m->spec.no_drag_offset) nonneg[1] = 1; /* C_D0 >= 0 (MODEL.md §7) */
    bem_fit_problem pb = {.n = n, .p = p, .x = x, .y = y, .cluster = d->cluster ? cl : NULL,
                          .n_clusters = n_cl, .nonneg = nonneg, .names = out->names};
    st = bem_fit_solve(&pb, &out->fit, err);
    if (st != BEM_OK) goto done;
    const bem_fit_result *f = &out->fit;
    const int clustered = d->cluster && n_cl > 1;
    out->coef_pa = f->beta[0];
    out->coef_d0 = m->spec.no_drag_offset ? 0.0 : f->beta[1];
    for (int k = 0; k < m->n_terms; k++) {
        out->coef_term[k] = m->fixed[k] ? m->strength[k] : f->beta[col_term[k]];
        out->se_term[k] = m->fixed[k] ? 0.0 : clustered ? f->se_cluster[col_term[k]] : f->se[col_term[k]];
    }
    out->mse = f->mse;
    const double nobs = (double)(3 * n), ll = nobs * log(f->rss / nobs);
    out->aic = ll + 2.0 * f->p_free;
    out->bic = ll + log(nobs) * f->p_free;
    /* Body-axis goodness of fit of the whole model force (MODEL.md §7). */
    double *meas = malloc(3 * n * sizeof *meas), *fit = malloc(3 * n * sizeof *fit);
    if (!meas || !fit) {
        free(meas);
        free(fit);
        st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
        goto done;
    }
    r = 0;
    for (size_t i = 0; i < d->n; i++) {
        if (mask && !mask[i]) continue;
        double pred[3];
        bem_design_predict(d, m, out, i, pred);
        bem_lab_to_body(d->sums[i].att_mean, d->sums[i].fmeas, meas + 3 * r);
        bem_lab_to_body(d->sums[i].att_mean, pred, fit + 3 * r);
        r++;
    }
    for (int ax = 0; ax < 3; ax++) bem_line_fit_compute(n, meas + ax, fit + ax, 3, &out->axis[ax]);
    free(meas);
    free(fit);
done:
    free(x);
    free(y);
    free(cl);
    free(remap);
    return st;
}

/* fold[g] for every sequence g: a seeded Fisher-Yates shuffle dealt round robin. */
static int *assign_folds(size_t n_clusters, int folds, uint64_t seed)
{
    size_t *perm = malloc(n_clusters * sizeof *perm);
    int *fold = malloc(n_clusters * sizeof *fold);
    if (!perm || !fold) {
        free(perm);
        free(fold);
        return NULL;
    }
    for (size_t g = 0; g < n_clusters; g++) perm[g] = g;
    uint64_t s = seed;
    for (size_t g = n_clusters; g > 1; g--) {
        size_t j = (size_t)(bem_splitmix64(&s) % g), t = perm[g - 1];
        perm[g - 1] = perm[j];
        perm[j] = t;
    }
    for (size_t k = 0; k < n_clusters; k++) fold[perm[k]] = (int)(k % (size_t)folds);
    free(perm);
    return fold;
}

bem_status bem_design_cross_validate(const bem_design *d, const bem_design_model *m, int folds,
                                     uint64_t seed, bem_design_fit *out, bem_error *err)
{
    if (!d->cluster || d->n_clusters < 2)
        return bem_error_set(err, BEM_ERR_RANGE,
                             "cross-validation by sequence needs at least 2 flight sequences");
    if ((size_t)folds > d->n_clusters) folds = (int)d->n_clusters;
    if (folds > 64) folds = 64;
    if (folds < 2) folds = 2;
    int *fold = assign_folds(d->n_clusters, folds, seed);
    unsigned char *mask = malloc(d->n);
    if (!fold || !mask) {
        free(fold);
        free(mask);
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    }
    bem_status st = BEM_OK;
    double sse_total = 0.0;
    for (int k = 0; k < folds && st == BEM_OK; k++) {
        for (size_t i = 0; i < d->n; i++) mask[i] = fold[d->cluster[i]] != k;
        bem_design_fit train;
        st = bem_design_fit_model(d, m, mask, &train, err);
        if (st != BEM_OK) break;
        double sse = 0.0;
        for (size_t i = 0; i < d->n; i++) {
            if (mask[i]) continue;
            double pred[3];
            bem_design_predict(d, m, &train, i, pred);
            for (int ax = 0; ax < 3; ax++) {
                double e = d->sums[i].fmeas[ax] - pred[ax];
                sse += e * e;
            }
        }
        out->cv_fold_sse[k] = sse;
        sse_total += sse;
    }
    out->cv_folds = folds;
    out->cv_mse = sse_total / (3.0 * (double)d->n);
    free(fold);
    free(mask);
    return st;
}

/* Regression of a term's Sigma_T on the base regressors (stacked lab axes,
 * no intercept, as the model): the share of ||Sigma_T||^2 left outside their
 * span, and the coefficients, which are the omitted-variable bias per unit
 * strength of the term (its absence adds strength x delta to C_Pa, C_D0). */

const double *bem_design_term(const bem_design *d, size_t i, int t)
{
    return d->terms + (i * (size_t)d->n_terms + (size_t)t) * 3;
}
