/* Least squares through LAPACK (QR of [X y], SVD of R), the constrained fit
 * of MODEL.md §7 with naive and clustered errors, and line fits (lsq.h). */
#include <float.h>
#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "bemfit/fit/lsq.h"
#include "fit_internal.h"

/* The column's 2-norm, 1 for a zero column: the scaled columns of the QR
 * are of unit norm, for a rank test and a condition number that do not
 * depend on the regressors' units. From the plain sum of squares, which
 * vectorises, and by a chain of hypot only where the squares under- or
 * overflow. */
static double column_scale(const double *x, size_t n)
{
    double ss = 0.0;
    for (size_t i = 0; i < n; i++) ss += x[i] * x[i];
    double norm = sqrt(ss);
    if (!(ss >= DBL_MIN && ss <= DBL_MAX)) {
        norm = 0.0;
        for (size_t i = 0; i < n; i++) norm = hypot(norm, x[i]);
    }
    return norm > 0.0 && isfinite(norm) ? norm : 1.0;
}

bem_status bem_lsq(size_t n, int p, const double *x, const double *y, double *beta,
                   double *xtx_inv, double *rss, bem_lsq_info *info, bem_error *err)
{
    bem_lsq_info local;
    if (!info) info = &local;
    memset(info, 0, sizeof *info);
    if (p < 1 || p > BEM_MAX_REG)
        return bem_error_set(err, BEM_ERR_RANGE, "least squares: %d unknowns, expected 1..%d", p,
                             BEM_MAX_REG);
    if (n < (size_t)p)
        return bem_error_set(err, BEM_ERR_RANK,
                             "least squares: %zu equations for %d unknowns", n, p);
    const size_t m = (size_t)p + 1;
    double *a = malloc(n * m * sizeof *a);
    if (!a) return bem_error_set(err, BEM_ERR_NOMEM, "least squares: out of memory");
    double scale[BEM_MAX_REG];
    for (int j = 0; j < p; j++) {
        const double *xj = x + (size_t)j * n;
        scale[j] = column_scale(xj, n);
        for (size_t i = 0; i < n; i++) a[(size_t)j * n + i] = xj[i] / scale[j];
    }
    memcpy(a + (size_t)p * n, y, n * sizeof *a);

    /* QR of [X y]: R11 b = (Q^T y)_1 and the residual norm is |R_{p+1,p+1}|. */
    double tau[BEM_MAX_REG + 1];
    lapack_int info_qr = LAPACKE_dgeqrf(LAPACK_COL_MAJOR, (lapack_int)n, (lapack_int)m, a,
                                        (lapack_int)n, tau);
    if (info_qr != 0) {
        free(a);
        return bem_error_set(err, BEM_ERR_NUMERIC, "least squares: dgeqrf failed (info %d)",
                             (int)info_qr);
    }
    double r[BEM_MAX_REG * BEM_MAX_REG] = {0}, qty[BEM_MAX_REG];
    for (int j = 0; j < p; j++) {
        for (int i = 0; i <= j; i++) r[(size_t)j * (size_t)p + (size_t)i] = a[(size_t)j * n + (size_t)i];
        qty[j] = a[(size_t)p * n + (size_t)j];
    }
    double res_norm = n > (size_t)p ? a[(size_t)p * n + (size_t)p] : 0.0;
    free(a);

    /* SVD of R (column-major p x p): R = U S V^T. */
    double s[BEM_MAX_REG], u[BEM_MAX_REG * BEM_MAX_REG], vt[BEM_MAX_REG * BEM_MAX_REG],
        superb[BEM_MAX_REG];
    lapack_int info_svd = LAPACKE_dgesvd(LAPACK_COL_MAJOR, 'A', 'A', p, p, r, p, s, u, p, vt, p,
                                         superb);
    if (info_svd != 0)
        return bem_error_set(err, BEM_ERR_NUMERIC, "least squares: dgesvd failed (info %d)",
                             (int)info_svd);
    info->rank = 0;
    for (int k = 0; k < p; k++)
        if (s[k] > BEM_RANK_RCOND * s[0]) info->rank++;
    info->cond = s[p - 1] > 0.0 ? s[0] / s[p - 1] : (double)INFINITY;
    if (info->rank < p) {
        for (int j = 0; j < p; j++) info->null_vec[j] = vt[(size_t)j * (size_t)p + (size_t)(p - 1)];
        return bem_error_set(err, BEM_ERR_RANK,
                             "least squares: rank %d < %d unknowns (condition number %.3g)",
                             info->rank, p, info->cond);
    }
    /* b_scaled = V S^-1 U^T (Q^T y)_1 */
    double c[BEM_MAX_REG];
    for (int k = 0; k < p; k++) {
        double t = 0.0;
        for (int i = 0; i < p; i++) t += u[(size_t)k * (size_t)p + (size_t)i] * qty[i];
        c[k] = t / s[k];
    }
    for (int j = 0; j < p; j++) {
        double t = 0.0;
        for (int k = 0; k < p; k++) t += vt[(size_t)j * (size_t)p + (size_t)k] * c[k];
        beta[j] = t / scale[j];
    }
    if (xtx_inv) /* (X^T X)^-1 = D^-1 V S^-2 V^T D^-1 */
        for (int i = 0; i < p; i++)
            for (int j = 0; j < p; j++) {
                double t = 0.0;
                for (int k = 0; k < p; k++)
                    t += vt[(size_t)i * (size_t)p + (size_t)k] * vt[(size_t)j * (size_t)p + (size_t)k] /
                         (s[k] * s[k]);
                xtx_inv[i * p + j] = t / (scale[i] * scale[j]);
            }
    if (rss) *rss = res_norm * res_norm;
    return BEM_OK;
}

/* Refit over the free columns; fills beta/cov of res in full-p indexing. */
static bem_status solve_free(const bem_fit_problem *pb, const int *free_col, bem_fit_result *res,
                             bem_error *err)
{
    const size_t nr = 3 * pb->n;
    int idx[BEM_MAX_REG], q = 0;
    for (int j = 0; j < pb->p; j++)
        if (free_col[j]) idx[q++] = j;
    double *x = malloc(nr * (size_t)q * sizeof *x);
    if (!x) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    for (int k = 0; k < q; k++)
        for (size_t i = 0; i < nr; i++) x[(size_t)k * nr + i] = pb->x[i * (size_t)pb->p + (size_t)idx[k]];
    double beta[BEM_MAX_REG], inv[BEM_MAX_REG * BEM_MAX_REG], rss;
    bem_lsq_info info;
    bem_status st = bem_lsq(nr, q, x, pb->y, beta, inv, &rss, &info, err);
    free(x);
    if (st == BEM_ERR_RANK && pb->names && info.rank > 0) {
        /* Name the columns that take part in the dependency. */
        char list[512] = "";
        size_t len = 0;
        for (int k = 0; k < q; k++)
            if (fabs(info.null_vec[k]) > 0.05 && len + 64 < sizeof list)
                len += (size_t)snprintf(list + len, sizeof list - len, "%s%s", len ? ", " : "",
                                        pb->names[idx[k]]);
        bem_error_set(err, BEM_ERR_RANK,
                      "the regressors are collinear (condition number %.3g): %s; the data "
                      "cannot separate their coefficients",
                      info.cond, list);
    } else if (st == BEM_ERR_RANK && pb->names) {
        bem_error_set(err, BEM_ERR_RANK, "every regressor is zero: nothing to fit");
    }
    if (st != BEM_OK) return st;
    memset(res->beta, 0, sizeof res->beta);
    memset(res->cov, 0, sizeof res->cov);
    for (int a = 0; a < q; a++) {
        res->beta[idx[a]] = beta[a];
        for (int b = 0; b < q; b++) res->cov[idx[a] * pb->p + idx[b]] = inv[a * q + b];
    }
    res->p_free = q;
    res->rss = rss;
    res->cond = info.cond;
    return BEM_OK;
}

bem_status bem_fit_solve(const bem_fit_problem *pb, bem_fit_result *res, bem_error *err)
{
    const int p = pb->p;
    memset(res, 0, sizeof *res);
    res->p = p;
    res->n_obs = 3 * pb->n;
    int free_col[BEM_MAX_REG];
    for (int j = 0; j < p; j++) free_col[j] = 1;
    for (;;) {
        bem_status st = solve_free(pb, free_col, res, err);
        if (st != BEM_OK) return st;
        int worst = -1;
        for (int j = 0; j < p; j++)
            if (free_col[j] && pb->nonneg && pb->nonneg[j] && res->beta[j] < 0.0 &&
                (worst < 0 || res->beta[j] < res->beta[worst]))
                worst = j;
        if (worst < 0) break;
        free_col[worst] = 0;
        res->clamped[worst] = 1;
        if (res->p_free == 1)
            return bem_error_set(err, BEM_ERR_RANK,
                                 "every coefficient is held at its bound: nothing to fit");
    }
    /* The recomputed RSS from residuals is used for everything below so that
     * the sandwich and the naive variance see the same residuals. */
    const size_t nr = res->n_obs;
    double *e = malloc(nr * sizeof *e);
    if (!e) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    double rss = 0.0;
    for (size_t i = 0; i < nr; i++) {
        double f = 0.0;
        for (int j = 0; j < p; j++) f += pb->x[i * (size_t)p + (size_t)j] * res->beta[j];
        e[i] = pb->y[i] - f;
        rss += e[i] * e[i];
    }
    res->rss = rss;
    res->mse = rss / (double)nr;
    const double dof = (double)nr - res->p_free;
    const double sigma2 = dof > 0 ? rss / dof : (double)NAN;
    double bread[BEM_MAX_REG * BEM_MAX_REG];
    memcpy(bread, res->cov, sizeof bread);
    for (int k = 0; k < p * p; k++) res->cov[k] = bread[k] * sigma2;
    for (int j = 0; j < p; j++) res->se[j] = sqrt(res->cov[j * p + j]);

    /* Cluster-robust (sandwich) covariance with the CR1 small-sample factor
     * G/(G-1) (n-1)/(n-k): successive wingbeats of a sequence share their
     * errors, so the naive formula is too optimistic. */
    for (int j = 0; j < p; j++) res->se_cluster[j] = (double)NAN;
    if (pb->cluster && pb->n_clusters > 1) {
        double *score = calloc(pb->n_clusters * (size_t)p, sizeof *score);
        if (!score) {
            free(e);
            return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
        }
        for (size_t w = 0; w < pb->n; w++)
            for (size_t ax = 0; ax < 3; ax++) {
                size_t i = 3 * w + ax;
                for (int j = 0; j < p; j++)
                    score[(size_t)pb->cluster[w] * (size_t)p + (size_t)j] += pb->x[i * (size_t)p + (size_t)j] * e[i];
            }
        double meat[BEM_MAX_REG * BEM_MAX_REG] = {0};
        for (size_t g = 0; g < pb->n_clusters; g++)
            for (int a = 0; a < p; a++)
                for (int b = 0; b < p; b++)
                    meat[a * p + b] += score[g * (size_t)p + (size_t)a] * score[g * (size_t)p + (size_t)b];
        free(score);
        bem_cr1_sandwich(p, bread, meat, (double)pb->n_clusters, (double)nr, dof,
                         res->cov_cluster, res->se_cluster);
    }
    free(e);
    return BEM_OK;
}

void bem_cr1_sandwich(int p, const double *bread, const double *meat, double G, double n,
                      double dof, double *cov, double *se)
{
    const double fac = G / (G - 1.0) * (n - 1.0) / dof;
    for (int a = 0; a < p; a++)
        for (int b = 0; b < p; b++) {
            double t = 0.0;
            for (int k = 0; k < p; k++)
                for (int l = 0; l < p; l++) t += bread[a * p + k] * meat[k * p + l] * bread[l * p + b];
            cov[a * p + b] = fac * t;
        }
    for (int j = 0; j < p; j++) se[j] = sqrt(cov[j * p + j]);
}

void bem_line_fit_compute(size_t n, const double *x, const double *y, size_t stride,
                          bem_line_fit *out)
{
    double mx = 0.0, my = 0.0;
    for (size_t i = 0; i < n; i++) {
        mx += x[i * stride];
        my += y[i * stride];
    }
    mx /= (double)n;
    my /= (double)n;
    double sxx = 0.0, syy = 0.0, sxy = 0.0, xmax = 0.0, ymax = 0.0;
    for (size_t i = 0; i < n; i++) {
        double dx = x[i * stride] - mx, dy = y[i * stride] - my;
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
        xmax = fmax(xmax, fabs(x[i * stride]));
        ymax = fmax(ymax, fabs(y[i * stride]));
    }
    /* A constant series is not exactly constant after the mean is taken:
     * spreads at rounding level of the values are treated as zero, so that
     * "no variation" gives an undefined line (NaN) rather than a slope of
     * noise. */
    const double tol = 64.0 * DBL_EPSILON;
    const int x_var = sqrt(sxx / (double)n) > tol * xmax;
    const int y_var = sqrt(syy / (double)n) > tol * ymax;
    out->x_mean = mx;
    out->y_mean = my;
    out->x_sd = x_var ? sqrt(sxx / (double)n) : 0.0;
    out->y_sd = y_var ? sqrt(syy / (double)n) : 0.0;
    out->slope = !x_var ? (double)NAN : y_var ? sxy / sxx : 0.0;
    out->intercept = my - out->slope * mx;
    out->r2 = x_var && y_var ? sxy * sxy / (sxx * syy) : (double)NAN;
}
