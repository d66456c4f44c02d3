/*
 * The design and the fit of a model on it (MODEL.md §7).
 *
 * A bem_design holds per wingbeat the base sums, the extra regressors
 * Sigma_T of some terms (lab axes, mN per unit strength) and a few
 * covariates; it only points at arrays the caller owns. A bem_model
 * (model.h) names the parts of the design a fit uses; bem_fit_model fits it
 * into a bem_fit, the result type of every command.
 */
#ifndef BEMFIT_FIT_DESIGN_H
#define BEMFIT_FIT_DESIGN_H

#include <stddef.h>
#include <stdint.h>
#include "bemfit/engine/blade.h"
#include "bemfit/io/dataset.h"
#include "bemfit/fit/lsq.h"
#include "bemfit/fit/model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    size_t n;                       /* wingbeats */
    const bem_sums *sums;           /* n: base sums, F_meas, mean attitude */
    int n_terms;
    const char *const *term_names;  /* n_terms */
    const double *terms;            /* n x n_terms x 3: Sigma_T, lab, mN per unit strength */
    int n_cov;
    const char *const *cov_names;   /* n_cov */
    const double *cov;              /* n x n_cov; NAN where undefined */
    const int *cluster;             /* n: flight sequence, 0..n_clusters-1 */
    size_t n_clusters;
    /* The instruments of the corrected fit (docs/statistics.md §2): the
     * sums and term regressors of each wingbeat with its body translation
     * frozen at its start; NULL when the data have none (a sums table):
     * the fit is then OLS. prev[i]: the wingbeat before i in its sequence,
     * -1 for none; NULL: none anywhere. */
    const bem_sums *iv;             /* n */
    const double *iv_terms;         /* n x n_terms x 3, as terms */
    const long *prev;               /* n */
    /* n: 1 for a moment row (io/steps.h, fit --moments), whose "force" is a
     * moment divided by a length; the body-axis goodness of fit is over the
     * force rows alone. NULL: every row is a force row. */
    const unsigned char *moment_row;
    /* n x 9: R_b at each wingbeat's mean attitude (bem_body_rotation), for
     * designs fitted many times (bem_design_rotations); NULL: each fit forms
     * them. */
    const double *rb;
    /* Sigma_Pa^LR and Sigma_D0^LR in place of the sums' and the
     * instruments' (a chord point's, diagnose): wingbeat i's six values,
     * Pa x, y, z then D0 x, y, z, at chord + i chord_stride and chord_iv +
     * i chord_stride; NULL: the sums'. */
    const double *chord, *chord_iv;
    size_t chord_stride;
} bem_design;

/* A design over a loaded data set: its sums, sequences as clusters, and the
 * first n_terms extra regressors of the sums (both wings added) as terms,
 * with its instruments when it has them. *terms_buf receives the term
 * arrays (caller frees); no covariates. */
bem_status bem_design_from_dataset(const bem_dataset *ds, int n_terms,
                                   const char *const *term_names, bem_design *d,
                                   double **terms_buf, bem_error *err);

/* The rotations of d->rb for d's wingbeats, n x 9 (caller frees); NULL
 * out of memory. */
double *bem_design_rotations(const bem_design *d);
/* R_b of wingbeat i: d->rb's, or formed into tmp. */
const double *bem_design_rotation(const bem_design *d, size_t i, double tmp[9]);

/* Sigma_Pa^LR and Sigma_D0^LR of wingbeat i on lab axis ax, d->chord's
 * where d has them. */
double bem_design_pa(const bem_design *d, size_t i, int ax);
double bem_design_d0(const bem_design *d, size_t i, int ax);

/* Sigma_T of term t at wingbeat i: 3 lab components, mN per unit strength. */
const double *bem_design_term(const bem_design *d, size_t i, int t);

/* The fitted columns' regressors x[0..p) of wingbeat i, lab axis ax, for
 * model m (C_Pa, [C_D0], the fitted terms in model order) and the response
 * *y: F_meas less the parts of the model that are known (Sigma_A unless
 * dropped, the fixed terms) (MODEL.md §7). The one builder of regression
 * rows: the QR fit, the normal equations and the simulator's power analysis
 * all take their rows from it. Returns p. */
int bem_design_row(const bem_design *d, const bem_model *m, size_t i, int ax, double *x, double *y);
/* The same row from sums alone, its terms the first s->n_extra extra
 * regressors (both wings added), as bem_design_from_dataset makes them. */
int bem_design_row_sums(const bem_sums *s, const bem_model *m, int ax, double *x, double *y);
/* The instruments of the same columns (d->iv required). Returns p. */
int bem_design_row_iv(const bem_design *d, const bem_model *m, size_t i, int ax, double *z);

/* The two-sided 95 % normal quantile of every interval bemfit reports. */
#define BEM_Z95 1.959963984540054

/* The OLS numbers of a fit beside its headline (bem_fit.ols). */
typedef struct {
    double beta[BEM_MAX_REG], se[BEM_MAX_REG], se_cluster[BEM_MAX_REG];
    double lo[BEM_MAX_REG], hi[BEM_MAX_REG]; /* 95 % intervals, as bem_fit's */
    double beta_u[BEM_MAX_REG], se_u[BEM_MAX_REG];
    int clamped[BEM_MAX_REG];
    double mse;
} bem_fit_ols;

#define BEM_MAX_FOLDS 64

/*
 * The fit of a model on a design: the one result type of bemfit.
 *
 * Columns are C_Pa, [C_D0], the fitted terms, in that order. bem_fit_model
 * fills every field except cv_* (bem_fit_cross_validate adds them). The
 * per-sequence normal equations (normeq.h) solve into their own small
 * struct because a subsample draw needs only beta and the MSE, a hundred
 * thousand times. Units: force mN, so rss and mse in mN^2.
 */
typedef struct {
    bem_model model;                /* the model fitted */
    int p;                          /* fitted coefficients */
    const char *names[BEM_MAX_REG]; /* per column */
    /* The solver's output (bem_fit_result, lsq.h, says how each is computed). */
    double beta[BEM_MAX_REG], se[BEM_MAX_REG], se_cluster[BEM_MAX_REG];
    double cov[BEM_MAX_REG * BEM_MAX_REG], cov_cluster[BEM_MAX_REG * BEM_MAX_REG];
    int clamped[BEM_MAX_REG], p_free;
    size_t n_obs;                   /* 3N rows */
    double rss, mse, cond;          /* mN^2, mN^2 (rss / n_obs), of the column-scaled X */
    size_t n, n_clusters;           /* wingbeats and flight sequences fitted */
    double c_pa, c_d0;              /* C_D0 = 0 when dropped or held at its bound */
    int c_d0_constrained;           /* the unconstrained C_D0 was < 0 */
    double coef_term[BEM_MAX_REG];  /* per model term: fitted or fixed strength */
    double se_term[BEM_MAX_REG];    /* clustered s.e. (naive with one sequence; 0 when fixed) */
    double aic, bic;                /* Gaussian, n = 3N rows, k = p_free */
    double cv_mse;                  /* K-fold by sequence, mN^2; NAN when not computed */
    double cv_fold_sse[BEM_MAX_FOLDS]; /* held-out SSE per fold */
    int cv_folds;
    bem_line_fit axis[3];           /* body axes: whole model force (y) on measured (x) */
    /* The estimator of the numbers above (docs/statistics.md): the model's,
     * or BEM_EST_OLS when it asked for ivqd and the data could not give it,
     * then `fallback` says why (NULL otherwise). */
    bem_estimator estimator;
    const char *fallback;
    double phi[3];                  /* ivqd: AR(1) coefficient per body axis; else 0 */
    /* The unconstrained estimate and its s.e. (clustered where the fit is),
     * and the 95 % interval of every column: estimate +- BEM_Z95 s.e.; for a
     * coefficient constrained >= 0 the interval of the unconstrained fit
     * clipped at 0, so one-sided [0, upper] at the bound, never missing. */
    double beta_u[BEM_MAX_REG], se_u[BEM_MAX_REG];
    /* and its naive and clustered covariances (row-major; the clustered one
     * NAN with one sequence): what a comparison of fits (fit --by) needs */
    double cov_u[BEM_MAX_REG * BEM_MAX_REG], cov_cluster_u[BEM_MAX_REG * BEM_MAX_REG];
    double lo[BEM_MAX_REG], hi[BEM_MAX_REG];
    bem_fit_ols ols;                /* the OLS fit (equal to the headline for OLS) */
    double ols_shift;               /* max over columns |beta - ols.beta| / s.e.: the text
                                     * output shows the OLS row beyond 0.5 */
} bem_fit;

/* Fit model m on the wingbeats with mask[i] != 0 (mask NULL: all), with
 * C_D0 >= 0: the one fit entry point of every command. */
bem_status bem_fit_model(const bem_design *d, const bem_model *m, const unsigned char *mask,
                         bem_fit *out, bem_error *err);

/* The base model m (no terms) on a data set: bem_fit_model on its design. */
bem_status bem_fit_dataset(const bem_dataset *ds, const bem_model *m, bem_fit *out,
                           bem_error *err);

/* Model force (lab, mN) of wingbeat i for a fit: the fitted and fixed parts
 * and Sigma_A unless no_added_mass. */
void bem_fit_predict(const bem_design *d, const bem_model *m, const bem_fit *f, size_t i,
                     double out[3]);

/* The fold (0..folds-1) of each of n_clusters sequences: the seeded shuffle
 * of bem_fit_cross_validate, for procedures that need its folds themselves
 * (the nested profiles of diagnose). Caller frees; NULL when out of memory. */
int *bem_cv_assign_folds(size_t n_clusters, int folds, uint64_t seed);

/* The training fit of each fold k < folds, fold[g] the fold of sequence g
 * (bem_cv_assign_folds): train[k] is bem_fit_model(d, m, mask_k) with
 * mask_k the wingbeats of the other folds, except that the OLS record,
 * ols_shift and the body-axis lines need not be formed. The corrected fits
 * of the folds share one set of per-sequence blocks, so that each refit
 * costs O(sequences), not O(wingbeats), and gives bem_fit_model's numbers
 * bitwise; a fold they cannot fit gets bem_fit_model itself. */
bem_status bem_fit_folds(const bem_design *d, const bem_model *m, const int *fold, int folds,
                         bem_fit *train, bem_error *err);
/* The held-out SSE (mN^2) of fit f, trained without fold k, over the
 * wingbeats of fold k: the measure of bem_fit_cross_validate. */
double bem_fit_fold_sse(const bem_design *d, const bem_model *m, const bem_fit *f, const int *fold,
                        int k);

/* K-fold cross-validation with whole flight sequences held out together,
 * folds assigned by a seeded shuffle of the sequences. Fills out->cv_*. */
bem_status bem_fit_cross_validate(const bem_design *d, const bem_model *m, int folds,
                                  uint64_t seed, bem_fit *out, bem_error *err);

#ifdef __cplusplus
}
#endif
#endif
