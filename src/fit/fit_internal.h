/*
 * The corrected estimator's pieces shared inside the fit layer (ivqd.c):
 * bem_fit_model (design.c) fits with them and the per-sequence normal
 * equations (normeq.c) take their blocks from them.
 */
#ifndef BEMFIT_FIT_INTERNAL_H
#define BEMFIT_FIT_INTERNAL_H

#include <stddef.h>
#include "bemfit/fit/design.h"

/* The column names of model m over n_terms design terms, and the column of
 * each model term (-1: fixed); BEM_ERR_RANGE for a term not in the design. */
bem_status bem_fit_name_columns(int n_terms, const char *const *term_names, const bem_model *m,
                                bem_fit *out, int col_term[BEM_MAX_REG], bem_error *err);
/* The CR1 cluster-robust covariance bread meat bread x G/(G-1) (n-1)/dof
 * of G clusters and n rows (p x p, row-major), with its standard errors:
 * the one formula of the row-wise and the streamed fits. */
void bem_cr1_sandwich(int p, const double *bread, const double *meat, double G, double n,
                      double dof, double *cov, double *se);
/* y'y - 2 beta'X'y + beta'X'X beta of summed normal equations, >= 0. */
double bem_normeq_rss(int p, const double *a, const double *b, double yty, const double *beta);

/* A least-squares result r (constraints nonneg) and its unconstrained
 * counterpart u (r itself when nothing is held at a bound) into the fit's
 * headline and OLS record, with the intervals and information criteria:
 * what bem_fit_model and the streamed fit (stream.c) share. */
void bem_fit_take_ols(const bem_model *m, const bem_fit_result *r, const bem_fit_result *u,
                      const int *col_term, const int *nonneg, int clustered, bem_fit *out);

/* The masked wingbeats' rows in body axes (mean attitude): response,
 * regressors and instruments, and each wingbeat's predecessor. */
typedef struct {
    size_t n;          /* wingbeats used */
    int p;             /* columns */
    double *yb;        /* n x 3 */
    double *xb, *zb;   /* (3 r + k) p + c */
    long *prev;        /* n: used index of the wingbeat before, -1 for none */
    size_t n_pairs;    /* wingbeats with a predecessor */
    const int *cl;     /* n: cluster 0..n_cl-1 (the caller's), or NULL */
    size_t n_cl;
} bem_qd_data;

/* cl: the cluster of each used wingbeat, as fill_rows numbers them. */
bem_status bem_qd_data_build(const bem_design *d, const bem_model *m, const unsigned char *mask,
                             const int *cl, size_t n_cl, int p, bem_qd_data *q, bem_error *err);
void bem_qd_data_free(bem_qd_data *q);
/* The rows' products per sequence (cluster) and body axis, from which the
 * quasi-differenced equations at any phi, and the residuals' AR(1)
 * coefficients at any b, follow in O(sequences): each fit of the phi
 * iteration, and each cross-validation fold (whole sequences), without
 * another pass over the wingbeats. Per cluster and axis the sum of u u'
 * over the wingbeats with a predecessor, u = (x - x_j, z - x_j, y - y_j,
 * x_j, y_j) (x_j, y_j: the predecessor's), and of w w', w = (x, z, y), over
 * the first ones; packed upper triangles of order 3p + 2 and 2p + 1. In
 * differences from the predecessor, the products lose no more to rounding
 * than the differenced rows themselves as phi nears 1, where the rows of
 * strongly correlated noise are small differences of large ones. */
typedef struct {
    int p;
    size_t n_cl;
    size_t tp, tf;          /* entries of a pair and of a first block */
    double *pair, *first;   /* (g * 3 + axis) * tp, (g * 3 + axis) * tf */
    size_t *n_pair, *n_first;
    int within;             /* every predecessor is in its wingbeat's cluster */
} bem_qd_blocks;

bem_status bem_qd_blocks_build(const bem_qd_data *q, bem_qd_blocks *bl, bem_error *err);
void bem_qd_blocks_free(bem_qd_blocks *bl);
/* Wingbeats with a predecessor in the clusters kept (keep[g], NULL: all). */
size_t bem_qd_blocks_pairs(const bem_qd_blocks *bl, const unsigned char *keep);
/* AR(1) per body axis of the residuals of coefficients b (p), over the
 * clusters kept. */
void bem_qd_phi(const bem_qd_blocks *bl, const unsigned char *keep, const double *b, double phi[3]);

/* Per-cluster blocks of the quasi-differenced equations at phi: A_g =
 * Z~_g'X~_g (p x p, not symmetric), c_g = Z~_g'y~_g, and the totals the
 * naive variance needs. undifferenced: phi is ignored and every wingbeat
 * enters as it is (the plain IV that starts the phi iteration). */
typedef struct {
    int p;
    size_t n_cl;
    double *a, *c;     /* n_cl blocks */
    size_t *rows;      /* n_cl: equations per cluster */
    double xx[BEM_MAX_REG * BEM_MAX_REG], zz[BEM_MAX_REG * BEM_MAX_REG], xy[BEM_MAX_REG], yy;
} bem_qd_moments;

/* The moments of the clusters kept (keep[g], NULL: all), numbered in
 * order among themselves. */
bem_status bem_qd_moments_build(const bem_qd_blocks *bl, const unsigned char *keep,
                                const double phi[3], int undifferenced, bem_qd_moments *mo,
                                bem_error *err);
void bem_qd_moments_free(bem_qd_moments *mo);

typedef struct {
    int p, p_free;
    double beta[BEM_MAX_REG], beta_u[BEM_MAX_REG];
    int clamped[BEM_MAX_REG];
    double se[BEM_MAX_REG], se_cluster[BEM_MAX_REG], se_u[BEM_MAX_REG];
    double cov[BEM_MAX_REG * BEM_MAX_REG], cov_cluster[BEM_MAX_REG * BEM_MAX_REG];
    double cov_u[BEM_MAX_REG * BEM_MAX_REG], cov_cluster_u[BEM_MAX_REG * BEM_MAX_REG];
    double phi[3];
} bem_qd_fit;

/* Solve the square p x p system a beta = c (row-major, not symmetric) with
 * coefficients nonneg[j] held at 0 while negative, the unconstrained
 * solution into beta_u (may be NULL). Returns the free columns, 0 when
 * every one is held, -1 when singular. */
int bem_qd_solve_sums(int p, const double *a, const double *c, const int *nonneg, double *beta,
                      double *beta_u, int *clamped);

/* b = A^-1 c over all clusters with coefficients nonneg[j] held at 0 while
 * negative (as bem_fit_solve); beta_u the unconstrained solution. */
bem_status bem_qd_solve(const bem_qd_moments *mo, const int *nonneg, bem_qd_fit *out,
                        bem_error *err);
/* Naive and clustered (jackknife by sequence) errors of a solution. */
bem_status bem_qd_errors(const bem_qd_moments *mo, bem_qd_fit *f, bem_error *err);
/* The whole estimator on the clusters kept: phi iteration, solution, errors. */
bem_status bem_qd_fit_blocks(const bem_qd_blocks *bl, const unsigned char *keep, const int *nonneg,
                             bem_qd_fit *out, bem_error *err);

#endif
