/* Per-sequence normal equations and their constrained solution (normeq.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
#include "bemfit/fit/design.h"
#include "bemfit/fit/model.h"
#include "bemfit/fit/normeq.h"
#include "fit_internal.h"

void bem_normeq_free(bem_normeq *ne)
{
    if (!ne) return;
    BEM_FREE(ne->xtx, ne->xty, ne->yty, ne->n_obs, ne->ztx, ne->zty);
    memset(ne, 0, sizeof *ne);
}

static bem_status normeq_alloc(bem_normeq *ne, int p, size_t g, bem_error *err)
{
    memset(ne, 0, sizeof *ne);
    if (p < 1 || p > BEM_MAX_REG)
        return bem_error_set(err, BEM_ERR_RANGE, "normal equations: %d regressors, expected 1..%d",
                             p, BEM_MAX_REG);
    if (g < 1)
        return bem_error_set(err, BEM_ERR_RANGE, "normal equations: no flight sequences");
    const size_t pp = (size_t)p;
    ne->p = p;
    ne->n_groups = g;
    ne->xtx = calloc(g * pp * pp, sizeof *ne->xtx);
    ne->xty = calloc(g * pp, sizeof *ne->xty);
    ne->yty = calloc(g, sizeof *ne->yty);
    ne->n_obs = calloc(g, sizeof *ne->n_obs);
    if (!ne->xtx || !ne->xty || !ne->yty || !ne->n_obs) {
        bem_normeq_free(ne);
        return bem_error_set(err, BEM_ERR_NOMEM, "normal equations: out of memory for %zu "
                             "sequences", g);
    }
    return BEM_OK;
}

bem_status bem_normeq_build(const bem_fit_problem *pb, bem_normeq *ne, bem_error *err)
{
    if (!pb->cluster)
        return bem_error_set(err, BEM_ERR_RANGE, "normal equations: the problem has no clusters");
    bem_status st = normeq_alloc(ne, pb->p, pb->n_clusters, err);
    if (st != BEM_OK) return st;
    const size_t p = (size_t)pb->p;
    for (size_t j = 0; j < p; j++) ne->nonneg[j] = pb->nonneg ? pb->nonneg[j] : 0;
    for (size_t w = 0; w < pb->n; w++) {
        const int g = pb->cluster[w];
        if (g < 0 || (size_t)g >= pb->n_clusters) {
            bem_normeq_free(ne);
            return bem_error_set(err, BEM_ERR_RANGE, "normal equations: wingbeat %zu has cluster "
                                 "%d outside 0..%zu", w + 1, g, pb->n_clusters - 1);
        }
        double *a = ne->xtx + (size_t)g * p * p, *b = ne->xty + (size_t)g * p;
        for (size_t ax = 0; ax < 3; ax++) {
            const size_t i = 3 * w + ax;
            const double *x = pb->x + i * p, y = pb->y[i];
            for (size_t r = 0; r < p; r++) {
                for (size_t c = 0; c < p; c++) a[r * p + c] += x[r] * x[c];
                b[r] += x[r] * y;
            }
            ne->yty[g] += y * y;
        }
        ne->n_obs[g] += 3;
    }
    return BEM_OK;
}

/* The corrected estimator's per-sequence blocks at the full data's phi. A
 * data set the corrected fit cannot handle keeps OLS, as bem_fit_model. */
static bem_status iv_blocks(const bem_design *d, const bem_model *m, bem_normeq *ne,
                            bem_error *err)
{
    bem_qd_data q;
    bem_status st = bem_qd_data_build(d, m, NULL, d->cluster, d->n_clusters, ne->p, &q, err);
    if (st != BEM_OK) {
        bem_normeq_free(ne);
        return st;
    }
    bem_qd_blocks bl = {0};
    bem_qd_fit f;
    bem_qd_moments mo = {0};
    if (q.n_pairs >= (size_t)ne->p && (st = bem_qd_blocks_build(&q, &bl, err)) == BEM_OK &&
        bem_qd_fit_blocks(&bl, NULL, ne->nonneg, &f, NULL) == BEM_OK)
        st = bem_qd_moments_build(&bl, NULL, f.phi, 0, &mo, err);
    if (st == BEM_OK && mo.a) {
        memcpy(ne->phi, f.phi, sizeof ne->phi);
        ne->ztx = mo.a;
        ne->zty = mo.c;
        free(mo.rows);
    }
    bem_qd_blocks_free(&bl);
    bem_qd_data_free(&q);
    if (st != BEM_OK) bem_normeq_free(ne);
    return st;
}

bem_status bem_normeq_model(const bem_dataset *ds, const bem_model *m, bem_normeq *ne,
                            bem_error *err)
{
    memset(ne, 0, sizeof *ne);
    if (m->n_terms)
        return bem_error_set(err, BEM_ERR_RANGE, "normal equations: a data set's model has no terms");
    bem_design dd;
    double *no_terms;
    bem_status st = bem_design_from_dataset(ds, 0, NULL, &dd, &no_terms, err);
    if (st != BEM_OK) return st;
    const bem_design *d = &dd;
    double x[BEM_MAX_REG], y;
    const int p = 1 + !m->no_drag_offset;
    st = normeq_alloc(ne, p, d->n_clusters, err);
    if (st != BEM_OK) return st;
    if (!m->no_drag_offset) ne->nonneg[BEM_COEF_D0] = 1; /* C_D0 >= 0 (MODEL.md §7) */
    /* The rows accumulated directly rather than through a 3N x p matrix. */
    const size_t pp = (size_t)p;
    for (size_t w = 0; w < d->n; w++) {
        const size_t g = (size_t)d->cluster[w];
        double *a = ne->xtx + g * pp * pp, *b = ne->xty + g * pp;
        for (int ax = 0; ax < 3; ax++) {
            bem_design_row(d, m, w, ax, x, &y);
            for (size_t r = 0; r < pp; r++) {
                for (size_t c = 0; c < pp; c++) a[r * pp + c] += x[r] * x[c];
                b[r] += x[r] * y;
            }
            ne->yty[g] += y * y;
        }
        ne->n_obs[g] += 3;
    }
    return m->estimator == BEM_EST_IVQD && d->iv ? iv_blocks(d, m, ne, err) : BEM_OK;
}

/* Cholesky solve of A_FF beta_F = b_F over the free columns, on the
 * diagonally scaled matrix so that the pivot test measures collinearity,
 * not units; a pivot below BEM_RANK_RCOND^2 is the normal-equation image of
 * the singular-value test of bem_lsq. Returns 0 when singular. */
static int chol_solve(int p, const double *a, const double *b, const int *free_col, double *beta)
{
    int idx[BEM_MAX_REG], q = 0;
    for (int j = 0; j < p; j++)
        if (free_col[j]) idx[q++] = j;
    double l[BEM_MAX_REG * BEM_MAX_REG], d[BEM_MAX_REG], z[BEM_MAX_REG];
    for (int i = 0; i < q; i++) {
        const double aii = a[idx[i] * p + idx[i]];
        if (!(aii > 0.0)) return 0;
        d[i] = 1.0 / sqrt(aii);
    }
    for (int i = 0; i < q; i++)
        for (int j = 0; j <= i; j++) {
            double s = a[idx[i] * p + idx[j]] * d[i] * d[j];
            for (int k = 0; k < j; k++) s -= l[i * q + k] * l[j * q + k];
            if (i == j) {
                if (!(s > BEM_RANK_RCOND * BEM_RANK_RCOND)) return 0;
                l[i * q + i] = sqrt(s);
            } else {
                l[i * q + j] = s / l[j * q + j];
            }
        }
    for (int i = 0; i < q; i++) {
        double s = b[idx[i]] * d[i];
        for (int k = 0; k < i; k++) s -= l[i * q + k] * z[k];
        z[i] = s / l[i * q + i];
    }
    for (int i = q - 1; i >= 0; i--) {
        double s = z[i];
        for (int k = i + 1; k < q; k++) s -= l[k * q + i] * z[k];
        z[i] = s / l[i * q + i];
    }
    for (int j = 0; j < p; j++) beta[j] = 0.0;
    for (int i = 0; i < q; i++) beta[idx[i]] = z[i] * d[i];
    return 1;
}

double bem_normeq_rss(int p, const double *a, const double *b, double yty, const double *beta)
{
    double rss = yty;
    for (int r = 0; r < p; r++) {
        rss -= 2.0 * beta[r] * b[r];
        for (int c = 0; c < p; c++) rss += beta[r] * a[r * p + c] * beta[c];
    }
    /* Cancellation can leave a tiny negative number for an exact fit. */
    return rss > 0.0 ? rss : 0.0;
}

/* The RSS of beta from summed normal equations, and the fit's other fields. */
static void finish_fit(int p, const double *a, const double *b, double yty, size_t n_obs,
                       bem_normeq_fit *out)
{
    out->rss = bem_normeq_rss(p, a, b, yty, out->beta);
    out->n_obs = n_obs;
    out->mse = n_obs ? out->rss / (double)n_obs : (double)NAN;
}

/* The constrained solve of bem_fit_solve on summed normal equations: hold
 * the most negative constrained coefficient at zero and refit, until none is
 * negative. Returns 0 when singular. */
static int solve_sums(int p, const double *a, const double *b, double yty, size_t n_obs,
                      const int *nonneg, bem_normeq_fit *out)
{
    int free_col[BEM_MAX_REG], n_free = p;
    for (int j = 0; j < p; j++) {
        free_col[j] = 1;
        out->clamped[j] = 0;
    }
    out->p = p;
    for (;;) {
        if (!chol_solve(p, a, b, free_col, out->beta)) return 0;
        int worst = -1;
        for (int j = 0; j < p; j++)
            if (free_col[j] && nonneg[j] && out->beta[j] < 0.0 &&
                (worst < 0 || out->beta[j] < out->beta[worst]))
                worst = j;
        if (worst < 0) break;
        if (n_free == 1) return 0;
        free_col[worst] = 0;
        out->clamped[worst] = 1;
        n_free--;
    }
    finish_fit(p, a, b, yty, n_obs, out);
    return 1;
}

/* Sum the blocks of the selected groups into a, b (and za, zb from the
 * instrument blocks when there are). */
/* The blocks of the selected groups summed, in their order. Inline, so that
 * the common p = 2 of subsampling is compiled with its loops unrolled. */
static inline void sum_groups_p(const bem_normeq *ne, size_t p, const size_t *groups,
                                size_t n_sel, double *a, double *b, double *za, double *zb,
                                double *yty, size_t *n_obs)
{
    const size_t pp = p * p;
    memset(a, 0, pp * sizeof *a);
    memset(b, 0, p * sizeof *b);
    memset(za, 0, pp * sizeof *za);
    memset(zb, 0, p * sizeof *zb);
    *yty = 0.0;
    *n_obs = 0;
    for (size_t k = 0; k < n_sel; k++) {
        const size_t g = groups ? groups[k] : k;
        const double *ag = ne->xtx + g * pp, *bg = ne->xty + g * p;
        for (size_t i = 0; i < pp; i++) a[i] += ag[i];
        for (size_t i = 0; i < p; i++) b[i] += bg[i];
        if (ne->ztx) {
            for (size_t i = 0; i < pp; i++) za[i] += ne->ztx[g * pp + i];
            for (size_t i = 0; i < p; i++) zb[i] += ne->zty[g * p + i];
        }
        *yty += ne->yty[g];
        *n_obs += ne->n_obs[g];
    }
}

static void sum_groups(const bem_normeq *ne, const size_t *groups, size_t n_sel, double *a,
                       double *b, double *za, double *zb, double *yty, size_t *n_obs)
{
    if (ne->p == 2) sum_groups_p(ne, 2, groups, n_sel, a, b, za, zb, yty, n_obs);
    else sum_groups_p(ne, (size_t)ne->p, groups, n_sel, a, b, za, zb, yty, n_obs);
}


bem_status bem_normeq_solve(const bem_normeq *ne, const size_t *groups, size_t n_sel,
                            bem_normeq_fit *out, bem_error *err)
{
    double a[BEM_MAX_REG * BEM_MAX_REG], b[BEM_MAX_REG], za[BEM_MAX_REG * BEM_MAX_REG],
        zb[BEM_MAX_REG], yty;
    size_t n_obs;
    if (!groups) n_sel = ne->n_groups;
    for (size_t k = 0; groups && k < n_sel; k++)
        if (groups[k] >= ne->n_groups)
            return bem_error_set(err, BEM_ERR_RANGE, "normal equations: group %zu of %zu",
                                 groups[k] + 1, ne->n_groups);
    sum_groups(ne, groups, n_sel, a, b, za, zb, &yty, &n_obs);
    int ok;
    if (ne->ztx) {
        out->p = ne->p;
        ok = bem_qd_solve_sums(ne->p, za, zb, ne->nonneg, out->beta, NULL, out->clamped) > 0;
        if (ok) finish_fit(ne->p, a, b, yty, n_obs, out);
    } else {
        ok = solve_sums(ne->p, a, b, yty, n_obs, ne->nonneg, out);
    }
    if (!ok)
        return bem_error_set(err, BEM_ERR_RANK,
                             "normal equations: the %zu selected sequence%s do not determine "
                             "the %d coefficient%s",
                             n_sel, n_sel == 1 ? "" : "s", ne->p, ne->p == 1 ? "" : "s");
    return BEM_OK;
}
