/* The streamed least-squares fit (stream.h): per-cluster normal equations
 * and body-axis moment sums accumulated row by row, so that a fit of
 * millions of time-resolved steps never holds its design (MODEL.md §7, §9). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "bemfit/core/array.h"
#include "bemfit/engine/blade.h"
#include "bemfit/fit/stream.h"
#include "bemfit/kin/rotation.h"
#include "fit_internal.h"

#define NZ (BEM_MAX_REG + 2) /* regressors, the known part, the measured force */

struct bem_fit_stream {
    bem_model m;
    int n_terms, p;
    bem_fit head;                 /* the column names */
    int col_term[BEM_MAX_REG], nonneg[BEM_MAX_REG];
    size_t n_cl, cap, n_rows, n_obs;
    double *a, *b, *yy;           /* per cluster: X'X (p x p), X'y (p), y'y */
    /* Per body axis over the force rows: sums of z and z z', z = the
     * regressors, the known part (Sigma_A, fixed terms) and the measured
     * force resolved with R_b^T; and max |measured| for the line fit's test. */
    double sz[3][NZ], szz[3][NZ * NZ], xmax[3];
    size_t n_force;
};

bem_fit_stream *bem_fit_stream_new(const bem_model *m, int n_terms, const char *const *names,
                                   bem_error *err)
{
    bem_fit_stream *s = calloc(1, sizeof *s);
    if (!s) {
        bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
        return NULL;
    }
    s->m = *m;
    s->n_terms = n_terms;
    if (bem_fit_name_columns(n_terms, names, m, &s->head, s->col_term, err) != BEM_OK) {
        free(s);
        return NULL;
    }
    s->p = s->head.p;
    if (!m->no_drag_offset) s->nonneg[BEM_COEF_D0] = 1; /* C_D0 >= 0 (MODEL.md §7) */
    return s;
}

void bem_fit_stream_free(bem_fit_stream *s)
{
    if (!s) return;
    BEM_FREE(s->a, s->b, s->yy, s);
}

static int grow(bem_fit_stream *s)
{
    if (s->n_cl < s->cap) return 1;
    const size_t c = s->cap ? 2 * s->cap : 1024, p = (size_t)s->p;
    double *a = realloc(s->a, c * p * p * sizeof *a);
    if (a) s->a = a;
    double *b = realloc(s->b, c * p * sizeof *b);
    if (b) s->b = b;
    double *y = realloc(s->yy, c * sizeof *y);
    if (y) s->yy = y;
    if (!a || !b || !y) return 0;
    s->cap = c;
    return 1;
}

bem_status bem_fit_stream_add(bem_fit_stream *s, size_t n, const bem_sums *sums,
                              const unsigned char *moment_row, bem_error *err)
{
    for (int k = 0; k < s->m.n_terms; k++)
        for (size_t i = 0; i < n; i++)
            if (s->m.term[k] >= sums[i].n_extra)
                return bem_error_set(err, BEM_ERR_RANGE, "a row carries %d term regressors, "
                                     "term %d needed", sums[i].n_extra, s->m.term[k] + 1);
    if (!grow(s)) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for the clusters");
    const size_t p = (size_t)s->p, g = s->n_cl++;
    double *a = s->a + g * p * p, *b = s->b + g * p;
    memset(a, 0, p * p * sizeof *a);
    memset(b, 0, p * sizeof *b);
    s->yy[g] = 0.0;
    for (size_t i = 0; i < n; i++) {
        double x[3][BEM_MAX_REG], y[3];
        for (int ax = 0; ax < 3; ax++) {
            bem_design_row_sums(&sums[i], &s->m, ax, x[ax], &y[ax]);
            for (size_t r = 0; r < p; r++) {
                for (size_t c = 0; c < p; c++) a[r * p + c] += x[ax][r] * x[ax][c];
                b[r] += x[ax][r] * y[ax];
            }
            s->yy[g] += y[ax] * y[ax];
        }
        s->n_rows++;
        s->n_obs += 3;
        if (moment_row && moment_row[i]) continue;
        /* z per body axis: each column's lab vector resolved with R_b^T */
        double zb[NZ][3], v[3], rb[9];
        bem_body_rotation(sums[i].att_mean, rb); /* once for all columns */
        for (size_t j = 0; j < p + 2; j++) {
            for (int ax = 0; ax < 3; ax++)
                v[ax] = j < p ? x[ax][j] : j == p ? sums[i].fmeas[ax] - y[ax] : sums[i].fmeas[ax];
            bem_mat3t_vec(rb, v, zb[j]);
        }
        for (int bx = 0; bx < 3; bx++) {
            for (size_t j = 0; j < p + 2; j++) {
                s->sz[bx][j] += zb[j][bx];
                for (size_t k = 0; k < p + 2; k++) s->szz[bx][j * NZ + k] += zb[j][bx] * zb[k][bx];
            }
            s->xmax[bx] = fmax(s->xmax[bx], fabs(zb[p + 1][bx]));
        }
        s->n_force++;
    }
    return BEM_OK;
}

/* Least squares over the free columns from the summed blocks: beta, the
 * naive and the clustered (CR1) covariance, RSS and the condition number,
 * as bem_fit_solve computes them from the rows (lsq.c). */
static bem_status solve_free(const bem_fit_stream *s, const double *a, const double *b,
                             double yty, const int *free_col, bem_fit_result *r, bem_error *err)
{
    const int p = s->p;
    int idx[BEM_MAX_REG], q = 0;
    for (int j = 0; j < p; j++)
        if (free_col[j]) idx[q++] = j;
    /* Scaled to unit diagonal, so that the condition number measures
     * collinearity, not units (the column scaling of bem_lsq). */
    double d[BEM_MAX_REG], m[BEM_MAX_REG * BEM_MAX_REG], w[BEM_MAX_REG];
    for (int i = 0; i < q; i++) d[i] = a[idx[i] * p + idx[i]] > 0.0 ? 1.0 / sqrt(a[idx[i] * p + idx[i]]) : 0.0;
    for (int i = 0; i < q; i++)
        for (int j = 0; j < q; j++) m[i * q + j] = a[idx[i] * p + idx[j]] * d[i] * d[j];
    double ev[BEM_MAX_REG * BEM_MAX_REG];
    memcpy(ev, m, (size_t)(q * q) * sizeof *ev);
    if (LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'N', 'U', q, ev, q, w) != 0)
        return bem_error_set(err, BEM_ERR_NUMERIC, "normal equations: dsyev failed");
    /* singular values of the scaled X are the square roots of w */
    if (!(w[0] > BEM_RANK_RCOND * BEM_RANK_RCOND * w[q - 1]))
        return bem_error_set(err, BEM_ERR_RANK, "the regressors are collinear (condition number "
                             "%.3g): the data cannot separate their coefficients",
                             w[0] > 0.0 ? sqrt(w[q - 1] / w[0]) : (double)INFINITY);
    r->cond = sqrt(w[q - 1] / w[0]);
    if (LAPACKE_dpotrf(LAPACK_ROW_MAJOR, 'U', q, m, q) != 0 ||
        LAPACKE_dpotri(LAPACK_ROW_MAJOR, 'U', q, m, q) != 0)
        return bem_error_set(err, BEM_ERR_RANK, "normal equations: not positive definite");
    for (int i = 0; i < q; i++)
        for (int j = 0; j < i; j++) m[i * q + j] = m[j * q + i];
    double inv[BEM_MAX_REG * BEM_MAX_REG] = {0};
    memset(r->beta, 0, sizeof r->beta);
    for (int i = 0; i < q; i++)
        for (int j = 0; j < q; j++) {
            inv[idx[i] * p + idx[j]] = m[i * q + j] * d[i] * d[j];
            r->beta[idx[i]] += inv[idx[i] * p + idx[j]] * b[idx[j]];
        }
    r->rss = bem_normeq_rss(p, a, b, yty, r->beta);
    r->p_free = q;
    r->n_obs = s->n_obs;
    r->mse = r->rss / (double)s->n_obs;
    const double nr = (double)s->n_obs, dof = nr - q, sigma2 = dof > 0 ? r->rss / dof : (double)NAN;
    for (int k = 0; k < p * p; k++) r->cov[k] = inv[k] * sigma2;
    for (int j = 0; j < p; j++) r->se[j] = sqrt(r->cov[j * p + j]);
    /* CR1 sandwich: the score of cluster g is X_g'e_g = X_g'y_g - X_g'X_g beta. */
    for (int j = 0; j < p; j++) r->se_cluster[j] = (double)NAN;
    if (s->n_cl > 1) {
        double meat[BEM_MAX_REG * BEM_MAX_REG] = {0}, sc[BEM_MAX_REG];
        for (size_t g = 0; g < s->n_cl; g++) {
            const double *ag = s->a + g * (size_t)(p * p), *bg = s->b + g * (size_t)p;
            for (int i = 0; i < p; i++) {
                sc[i] = bg[i];
                for (int j = 0; j < p; j++) sc[i] -= ag[i * p + j] * r->beta[j];
            }
            for (int i = 0; i < p; i++)
                for (int j = 0; j < p; j++) meat[i * p + j] += sc[i] * sc[j];
        }
        bem_cr1_sandwich(p, inv, meat, (double)s->n_cl, nr, dof, r->cov_cluster, r->se_cluster);
    }
    return BEM_OK;
}

/* The constrained solve of bem_fit_solve: hold the most negative
 * constrained coefficient at zero and refit, while any is negative. */
static bem_status solve(const bem_fit_stream *s, const double *a, const double *b, double yty,
                        const int *nonneg, bem_fit_result *r, bem_error *err)
{
    memset(r, 0, sizeof *r);
    r->p = s->p;
    int free_col[BEM_MAX_REG];
    for (int j = 0; j < s->p; j++) free_col[j] = 1;
    for (;;) {
        bem_status st = solve_free(s, a, b, yty, free_col, r, err);
        if (st != BEM_OK) return st;
        int worst = -1;
        for (int j = 0; j < s->p; j++)
            if (free_col[j] && nonneg && nonneg[j] && r->beta[j] < 0.0 &&
                (worst < 0 || r->beta[j] < r->beta[worst]))
                worst = j;
        if (worst < 0) return BEM_OK;
        free_col[worst] = 0;
        r->clamped[worst] = 1;
        if (r->p_free == 1)
            return bem_error_set(err, BEM_ERR_RANK,
                                 "every coefficient is held at its bound: nothing to fit");
    }
}

/* The line fit of bem_line_fit_compute (MODEL.md §7 goodness of fit) from
 * the body-axis sums: fitted = z[0..p) beta + z[p], measured = z[p+1]. */
static void axis_fit(const bem_fit_stream *s, int bx, const double *beta, bem_line_fit *out)
{
    const size_t p = (size_t)s->p, n = s->n_force;
    double c[NZ];
    for (size_t j = 0; j < p; j++) c[j] = beta[j];
    c[p] = 1.0;
    c[p + 1] = 0.0;
    const double *sz = s->sz[bx], *zz = s->szz[bx];
    double sy = 0.0, syy = 0.0, sxy = 0.0;
    for (size_t j = 0; j < p + 2; j++) {
        sy += c[j] * sz[j];
        sxy += c[j] * zz[j * NZ + p + 1];
        for (size_t k = 0; k < p + 2; k++) syy += c[j] * c[k] * zz[j * NZ + k];
    }
    const double mx = sz[p + 1] / (double)n, my = sy / (double)n;
    const double vxx = fmax(zz[(p + 1) * NZ + p + 1] / (double)n - mx * mx, 0.0),
                 vyy = fmax(syy / (double)n - my * my, 0.0), vxy = sxy / (double)n - mx * my;
    /* The test of bem_line_fit_compute for a constant series, against the
     * largest measured value and the RMS fitted one. */
    const double tol = 64.0 * 2.220446049250313e-16;
    const int x_var = sqrt(vxx) > tol * s->xmax[bx];
    const int y_var = sqrt(vyy) > tol * sqrt(syy / (double)n);
    out->x_mean = mx;
    out->y_mean = my;
    out->x_sd = x_var ? sqrt(vxx) : 0.0;
    out->y_sd = y_var ? sqrt(vyy) : 0.0;
    out->slope = !x_var ? (double)NAN : y_var ? vxy / vxx : 0.0;
    out->intercept = my - out->slope * mx;
    out->r2 = x_var && y_var ? vxy * vxy / (vxx * vyy) : (double)NAN;
}

bem_status bem_fit_stream_finish(const bem_fit_stream *s, bem_fit *out, bem_error *err)
{
    memset(out, 0, sizeof *out);
    out->model = s->m;
    out->cv_mse = (double)NAN;
    out->p = s->p;
    memcpy(out->names, s->head.names, sizeof out->names);
    if (s->n_rows < (size_t)s->p)
        return bem_error_set(err, BEM_ERR_RANK, "%zu rows for %d coefficients", s->n_rows, s->p);
    const size_t p = (size_t)s->p;
    double a[BEM_MAX_REG * BEM_MAX_REG] = {0}, b[BEM_MAX_REG] = {0}, yty = 0.0;
    for (size_t g = 0; g < s->n_cl; g++) {
        for (size_t k = 0; k < p * p; k++) a[k] += s->a[g * p * p + k];
        for (size_t k = 0; k < p; k++) b[k] += s->b[g * p + k];
        yty += s->yy[g];
    }
    bem_fit_result r, u;
    bem_status st = solve(s, a, b, yty, s->nonneg, &r, err);
    if (st != BEM_OK) return st;
    u = r;
    if (r.p_free < r.p && (st = solve(s, a, b, yty, NULL, &u, err)) != BEM_OK) return st;
    out->n = s->n_rows;
    out->n_clusters = s->n_cl;
    bem_fit_take_ols(&s->m, &r, &u, s->col_term, s->nonneg, s->n_cl > 1, out);
    for (int bx = 0; bx < 3; bx++) axis_fit(s, bx, out->beta, &out->axis[bx]);
    return BEM_OK;
}
