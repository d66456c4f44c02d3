#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/diagnose.h"
#include "bemfit/rng.h"

static double lr_sum(const double a[2][3], int ax) { return a[0][ax] + a[1][ax]; }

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

static const double *term_at(const bem_design *d, size_t i, int t)
{
    return d->terms + (i * (size_t)d->n_terms + (size_t)t) * 3;
}

/* Response of wingbeat i and axis ax: F_meas less every known part of the
 * model (Sigma_A unless dropped, and the fixed-strength terms). */
static double response(const bem_design *d, const bem_design_model *m, size_t i, int ax)
{
    const bem_sums *s = &d->sums[i];
    double y = s->fmeas[ax] - (m->spec.no_added_mass ? 0.0 : lr_sum(s->am, ax));
    for (int k = 0; k < m->n_terms; k++)
        if (m->fixed[k]) y -= m->strength[k] * term_at(d, i, m->term[k])[ax];
    return y;
}

void bem_design_predict(const bem_design *d, const bem_design_model *m, const bem_design_fit *f,
                        size_t i, double out[3])
{
    const bem_sums *s = &d->sums[i];
    for (int ax = 0; ax < 3; ax++) {
        double v = f->coef_pa * lr_sum(s->pa, ax) + f->coef_d0 * lr_sum(s->d0, ax);
        if (!m->spec.no_added_mass) v += lr_sum(s->am, ax);
        for (int k = 0; k < m->n_terms; k++) v += f->coef_term[k] * term_at(d, i, m->term[k])[ax];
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
            row[c++] = lr_sum(s->pa, ax);
            if (!m->spec.no_drag_offset) row[c++] = lr_sum(s->d0, ax);
            for (int k = 0; k < m->n_terms; k++)
                if (!m->fixed[k]) row[c++] = term_at(d, i, m->term[k])[ax];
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
static bem_status identifiability(const bem_design *d, const bem_design_model *base, int t,
                                  bem_screen_row *row, bem_error *err)
{
    const int p = base->spec.no_drag_offset ? 1 : 2;
    const size_t nr = 3 * d->n;
    double *x = malloc(nr * (size_t)p * sizeof *x), *y = malloc(nr * sizeof *y);
    if (!x || !y) {
        free(x);
        free(y);
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    }
    double yy = 0.0;
    for (size_t i = 0; i < d->n; i++)
        for (int ax = 0; ax < 3; ax++) {
            size_t r = 3 * i + (size_t)ax;
            x[r] = lr_sum(d->sums[i].pa, ax);
            if (p == 2) x[nr + r] = lr_sum(d->sums[i].d0, ax);
            y[r] = term_at(d, i, t)[ax];
            yy += y[r] * y[r];
        }
    double beta[2], rss;
    bem_status st = bem_lsq(nr, p, x, y, beta, NULL, &rss, NULL, err);
    free(x);
    free(y);
    if (st != BEM_OK) return st;
    row->orthogonal = yy > 0.0 ? rss / yy : 0.0;
    row->bias_pa = beta[0];
    row->bias_d0 = p == 2 ? beta[1] : (double)NAN;
    return BEM_OK;
}

static int screen_cmp(const void *a, const void *b)
{
    const bem_screen_row *x = a, *y = b;
    if (x->cv_gain_pct != y->cv_gain_pct) return x->cv_gain_pct < y->cv_gain_pct ? 1 : -1;
    return x->term - y->term;
}

bem_status bem_design_screen(const bem_design *d, const bem_design_model *base, int folds,
                             uint64_t seed, bem_screen_row *rows, bem_error *err)
{
    if (base->n_terms != 0)
        return bem_error_set(err, BEM_ERR_RANGE, "the screen starts from a model without terms");
    bem_design_fit f0, f1;
    bem_status st = bem_design_fit_model(d, base, NULL, &f0, err);
    if (st == BEM_OK) st = bem_design_cross_validate(d, base, folds, seed, &f0, err);
    for (int t = 0; t < d->n_terms && st == BEM_OK; t++) {
        bem_screen_row *row = &rows[t];
        memset(row, 0, sizeof *row);
        row->term = t;
        bem_design_model m = *base;
        m.n_terms = 1;
        m.term[0] = t;
        st = bem_design_fit_model(d, &m, NULL, &f1, err);
        if (st == BEM_OK) st = bem_design_cross_validate(d, &m, folds, seed, &f1, err);
        if (st == BEM_OK) st = identifiability(d, base, t, row, err);
        if (st != BEM_OK) {
            char why[BEM_ERROR_MSG_MAX];
            memcpy(why, err ? err->msg : "", err ? sizeof why : 1);
            if (err) bem_error_set(err, st, "term '%s': %s", d->term_names[t], why);
            break;
        }
        row->coef = f1.coef_term[0];
        row->se = f1.se_term[0];
        row->mse_drop_pct = 100.0 * (f0.mse - f1.mse) / f0.mse;
        row->cv_gain_pct = 100.0 * (f0.cv_mse - f1.cv_mse) / f0.cv_mse;
        /* Paired fold gains: the same sequences are held out in both fits. */
        const int K = f0.cv_folds;
        double mean = 0.0, var = 0.0;
        for (int k = 0; k < K; k++) mean += (f0.cv_fold_sse[k] - f1.cv_fold_sse[k]) / K;
        for (int k = 0; k < K; k++) {
            double g = f0.cv_fold_sse[k] - f1.cv_fold_sse[k] - mean;
            var += g * g / (K - 1);
        }
        row->cv_z = var > 0.0 ? mean / sqrt(var / K) : 0.0;
        row->d_aic = f1.aic - f0.aic;
        row->d_bic = f1.bic - f0.bic;
        row->detectable = 5.0 * row->se;
        const double t_stat = row->se > 0.0 ? fabs(row->coef) / row->se : 0.0;
        /* Strong: the held-out error falls clearly (3 fold s.e.) and the
         * strength is 5 clustered s.e. from zero. Weak: the held-out error
         * falls at all, with some support. An in-sample t alone is never
         * evidence: with few sequences the clustered s.e. is itself noise. */
        if (row->cv_z >= 3.0 && t_stat >= 5.0) row->evidence = 2;
        else if (row->cv_gain_pct > 0.0 && (row->cv_z >= 2.0 || t_stat >= 3.0)) row->evidence = 1;
        else row->evidence = 0;
    }
    if (st == BEM_OK) qsort(rows, (size_t)d->n_terms, sizeof *rows, screen_cmp);
    return st;
}

static void residual_body(const bem_design *d, const bem_design_model *m, const bem_design_fit *f,
                          size_t i, double r[3])
{
    double pred[3], e[3];
    bem_design_predict(d, m, f, i, pred);
    for (int ax = 0; ax < 3; ax++) e[ax] = d->sums[i].fmeas[ax] - pred[ax];
    bem_lab_to_body(d->sums[i].att_mean, e, r);
}

static int cov_cmp(const void *a, const void *b)
{
    const bem_covariate_row *x = a, *y = b;
    if (x->best_r2 != y->best_r2) return x->best_r2 < y->best_r2 ? 1 : -1;
    return x->cov - y->cov;
}

bem_status bem_design_covariates(const bem_design *d, const bem_design_model *m,
                                 const bem_design_fit *f, bem_covariate_row *rows, bem_error *err)
{
    double *x = malloc(d->n * sizeof *x), *res = malloc(3 * d->n * sizeof *res);
    if (!x || !res) {
        free(x);
        free(res);
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    }
    for (int c = 0; c < d->n_cov; c++) {
        bem_covariate_row *row = &rows[c];
        memset(row, 0, sizeof *row);
        row->cov = c;
        size_t k = 0;
        for (size_t i = 0; i < d->n; i++) {
            double v = d->cov[i * (size_t)d->n_cov + (size_t)c];
            if (!isfinite(v)) continue;
            x[k] = v;
            double r[3];
            residual_body(d, m, f, i, r);
            for (int ax = 0; ax < 3; ax++) res[(size_t)ax * d->n + k] = r[ax];
            k++;
        }
        row->n = k;
        for (int ax = 0; ax < 3 && k > 2; ax++) {
            bem_line_fit l;
            bem_line_fit_compute(k, x, res + (size_t)ax * d->n, 1, &l);
            row->slope[ax] = isfinite(l.slope) ? l.slope : 0.0;
            row->r2[ax] = isfinite(l.r2) ? l.r2 : 0.0;
            if (row->r2[ax] > row->best_r2) row->best_r2 = row->r2[ax], row->best_axis = ax;
        }
    }
    free(x);
    free(res);
    qsort(rows, (size_t)d->n_cov, sizeof *rows, cov_cmp);
    return BEM_OK;
}

typedef struct {
    double key;
    size_t i;
} keyed;

static int keyed_cmp(const void *a, const void *b)
{
    double x = ((const keyed *)a)->key, y = ((const keyed *)b)->key;
    return (x > y) - (x < y);
}

bem_status bem_design_residual_bins(const bem_design *d, const bem_design_model *m,
                                    const bem_design_fit *f, int cov, bem_residual_bins bins[3],
                                    bem_error *err)
{
    const size_t n = d->n;
    if (cov >= d->n_cov) return bem_error_set(err, BEM_ERR_RANGE, "no covariate %d", cov);
    double *meas = malloc(3 * n * sizeof *meas), *res = malloc(3 * n * sizeof *res);
    keyed *order = malloc(n * sizeof *order);
    if (!meas || !res || !order) {
        free(meas), free(res), free(order);
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    }
    for (size_t i = 0; i < n; i++) {
        double pred[3];
        bem_design_predict(d, m, f, i, pred);
        bem_lab_to_body(d->sums[i].att_mean, cov == BEM_BIN_MODEL ? pred : d->sums[i].fmeas,
                        meas + 3 * i);
        residual_body(d, m, f, i, res + 3 * i);
    }
    for (int ax = 0; ax < 3; ax++) {
        bem_residual_bins *b = &bins[ax];
        memset(b, 0, sizeof *b);
        size_t k_n = 0;
        for (size_t i = 0; i < n; i++) {
            double key = cov < 0 ? meas[3 * i + (size_t)ax] : d->cov[i * (size_t)d->n_cov + (size_t)cov];
            if (isfinite(key)) order[k_n++] = (keyed){key, i};
        }
        qsort(order, k_n, sizeof *order, keyed_cmp);
        for (int k = 0; k < BEM_RESIDUAL_BINS; k++) {
            size_t lo = k_n * (size_t)k / BEM_RESIDUAL_BINS, hi = k_n * (size_t)(k + 1) / BEM_RESIDUAL_BINS;
            double sm = 0, sr = 0, srr = 0;
            for (size_t j = lo; j < hi; j++) {
                double r = res[3 * order[j].i + (size_t)ax];
                sm += order[j].key, sr += r, srr += r * r;
            }
            size_t c = hi - lo;
            b->count[k] = c;
            if (!c) continue;
            b->measured[k] = sm / (double)c;
            b->residual[k] = sr / (double)c;
            double var = c > 1 ? (srr - sr * sr / (double)c) / (double)(c - 1) : 0.0;
            b->se[k] = sqrt(fmax(var, 0.0) / (double)c);
        }
    }
    free(meas), free(res), free(order);
    return BEM_OK;
}
