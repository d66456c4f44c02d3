/*
 * Linear least squares and the fit of MODEL.md §7.
 *
 * bem_lsq solves min ||X b - y|| for a tall X through LAPACK: a Householder
 * QR of [X y] (dgeqrf), then an SVD of the small triangular factor (dgesvd).
 * QR keeps the memory at one copy of X whatever N is; the SVD of R gives the
 * singular values of X exactly, hence an honest rank decision, a condition
 * number, and, when X is rank deficient, the combination of columns that is
 * (nearly) zero, so the error can say which terms are collinear. Columns are
 * scaled to unit norm first so that the condition number measures
 * collinearity, not units.
 */
#ifndef BEMFIT_FIT_H
#define BEMFIT_FIT_H

#include <stddef.h>
#include "bemfit/core/error.h"

#ifdef __cplusplus
extern "C" {
#endif

#define BEM_MAX_REG 16 /* regressors (fitted coefficients) in one model */

/* A column whose scaled singular value falls below this fraction of the
 * largest is treated as linearly dependent. */
#define BEM_RANK_RCOND 1e-10

typedef struct {
    int rank;
    double cond;                 /* condition number of the column-scaled X */
    double null_vec[BEM_MAX_REG];/* when rank < p: the dependent combination (scaled columns) */
} bem_lsq_info;

/* x: n x p, column-major (x[j n + i]); y: n. beta: p; xtx_inv: p x p
 * row-major (X^T X)^-1 or NULL; *rss: residual sum of squares or NULL.
 * BEM_ERR_RANK (with info filled) when X is rank deficient. */
bem_status bem_lsq(size_t n, int p, const double *x, const double *y, double *beta,
                   double *xtx_inv, double *rss, bem_lsq_info *info, bem_error *err);

/* The blade-element regression: 3 rows (lab axes) per wingbeat. */
typedef struct {
    size_t n;                 /* wingbeats */
    int p;                    /* regressors, 1..BEM_MAX_REG */
    const double *x;          /* x[(3 i + axis) p + j]: regressor j of wingbeat i, axis */
    const double *y;          /* y[3 i + axis]: response */
    const int *cluster;       /* flight sequence of wingbeat i, 0..n_clusters-1, or NULL */
    size_t n_clusters;
    const int *nonneg;        /* per regressor: 1 to enforce coefficient >= 0; or NULL */
    const char *const *names; /* per regressor, for messages */
} bem_fit_problem;

/* The solver's own result: what one least-squares solve gives, with no
 * notion of a model. bem_fit_model (design.h) copies it into a bem_fit and
 * adds what follows from the model; the simulator's power analysis reads it
 * directly. */
typedef struct {
    int p;
    double beta[BEM_MAX_REG];
    double se[BEM_MAX_REG];         /* naive: sigma^2 (X^T X)^-1, sigma^2 = RSS/(3N - p_free) */
    double se_cluster[BEM_MAX_REG]; /* sandwich, clustered by sequence (CR1); NAN without clusters */
    double cov[BEM_MAX_REG * BEM_MAX_REG];         /* naive covariance, row-major */
    double cov_cluster[BEM_MAX_REG * BEM_MAX_REG]; /* clustered covariance */
    int clamped[BEM_MAX_REG];       /* 1: held at 0 by its constraint (se = 0) */
    int p_free;                     /* coefficients actually estimated */
    size_t n_obs;                   /* 3N */
    double rss;                     /* mN^2 */
    double mse;                     /* RSS / 3N, mN^2 (MODEL.md §7) */
    double cond;
} bem_fit_result;

/* Solve the problem. A nonneg coefficient that comes out negative is held at
 * zero and the rest refitted (MODEL.md §7: for C_Pa, C_D0 this is exactly the
 * constrained optimum), repeating while any constrained coefficient is negative. */
bem_status bem_fit_solve(const bem_fit_problem *pb, bem_fit_result *res, bem_error *err);

/* Ordinary least squares of y on x with an intercept (MODEL.md §7 goodness of
 * fit). When x does not vary (spread at rounding level) slope, intercept and
 * r2 are NaN: the line is undefined; when only y is constant the slope is 0
 * and r2 NaN. */
typedef struct {
    double slope, intercept, r2;
    double x_mean, x_sd, y_mean, y_sd; /* sd with the n divisor (population), as the
                                        * independent implementation of the contract */
} bem_line_fit;

void bem_line_fit_compute(size_t n, const double *x, const double *y, size_t stride,
                          bem_line_fit *out);

#ifdef __cplusplus
}
#endif
#endif
