/*
 * Finding what the model misses: fits with extra terms, cross-validation by
 * flight sequence, the screen of candidate terms with their identifiability,
 * and the residuals against per-wingbeat covariates (docs/diagnose.md).
 *
 * Everything works on a bem_design: per wingbeat the base sums, the extra
 * regressors Sigma_T of some terms (lab axes, mN per unit strength) and a
 * few covariates. The design only points at arrays the caller owns.
 */
#ifndef BEMFIT_DIAGNOSE_H
#define BEMFIT_DIAGNOSE_H

#include <stddef.h>
#include <stdint.h>
#include "bemfit/blade.h"
#include "bemfit/dataset.h"
#include "bemfit/fit.h"
#include "bemfit/model.h"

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
} bem_design;

/* A design over a loaded data set: its sums, sequences as clusters, and the
 * first n_terms extra regressors of the sums (both wings added) as terms.
 * *terms_buf receives the term array (caller frees); no covariates. */
bem_status bem_design_from_dataset(const bem_dataset *ds, int n_terms,
                                   const char *const *term_names, bem_design *d,
                                   double **terms_buf, bem_error *err);

/* A model: the base spec plus terms of the design, each fitted or fixed. */
typedef struct {
    bem_model_spec spec;
    int n_terms;
    int term[BEM_MAX_REG];          /* indices into the design's terms */
    int fixed[BEM_MAX_REG];         /* 1: strength fixed, not fitted */
    double strength[BEM_MAX_REG];   /* the fixed strength */
} bem_design_model;

typedef struct {
    bem_fit_result fit;             /* columns: C_Pa, [C_D0], fitted terms, in that order */
    int p;                          /* fitted coefficients */
    const char *names[BEM_MAX_REG];
    double coef_pa, coef_d0;        /* C_D0 = 0 when dropped or constrained */
    double coef_term[BEM_MAX_REG];  /* per model term: fitted or fixed strength */
    double se_term[BEM_MAX_REG];    /* clustered s.e. (0 for fixed terms) */
    double mse;                     /* mN^2 */
    double aic, bic;                /* Gaussian, n = 3N rows, k = p */
    double cv_mse;                  /* K-fold by sequence; NAN when not computed */
    double cv_fold_sse[64];         /* held-out SSE per fold */
    int cv_folds;
    bem_line_fit axis[3];           /* body axes: whole model force on measured */
} bem_design_fit;

/* Fit a model on the wingbeats with mask[i] != 0 (mask NULL: all). */
bem_status bem_design_fit_model(const bem_design *d, const bem_design_model *m,
                                const unsigned char *mask, bem_design_fit *out, bem_error *err);

/* Model force (lab, mN) of wingbeat i for a fit: the fitted and fixed parts
 * and Sigma_A unless no_added_mass. */
void bem_design_predict(const bem_design *d, const bem_design_model *m, const bem_design_fit *f,
                        size_t i, double out[3]);

/* K-fold cross-validation with whole flight sequences held out together,
 * folds assigned by a seeded shuffle of the sequences. Fills out->cv_*. */
bem_status bem_design_cross_validate(const bem_design *d, const bem_design_model *m, int folds,
                                     uint64_t seed, bem_design_fit *out, bem_error *err);

/* Screen of one candidate term added to a base model. */
typedef struct {
    int term;                       /* index into the design's terms */
    double coef, se;                /* fitted strength and its clustered s.e. */
    double mse_drop_pct;            /* in-sample MSE drop, % of the base MSE */
    double cv_gain_pct;             /* cross-validated MSE drop, % of the base CV MSE */
    double cv_z;                    /* mean fold gain / its standard error */
    double d_aic, d_bic;            /* change from the base model (negative: better) */
    double orthogonal;              /* share of ||Sigma_T||^2 outside span{base regressors} */
    double bias_pa, bias_d0;        /* omitted-variable bias of C_Pa, C_D0 per unit strength */
    double detectable;              /* 5 s.e.: smallest strength seen at 5 sigma (50 % power) */
    int evidence;                   /* 2 strong, 1 weak, 0 none (docs/diagnose.md) */
} bem_screen_row;

/* Screen every term of the design against base (which must hold no terms),
 * rows sorted best first. rows must hold d->n_terms entries. */
bem_status bem_design_screen(const bem_design *d, const bem_design_model *base, int folds,
                             uint64_t seed, bem_screen_row *rows, bem_error *err);

/* Residual (measured - model, body axes) regressed on each covariate. */
typedef struct {
    int cov;
    double slope[3], r2[3];         /* per body axis */
    double best_r2;                 /* max over axes */
    int best_axis;
    size_t n;                       /* wingbeats where the covariate is defined */
} bem_covariate_row;

/* rows: d->n_cov entries, sorted by best_r2, highest first. */
bem_status bem_design_covariates(const bem_design *d, const bem_design_model *m,
                                 const bem_design_fit *f, bem_covariate_row *rows, bem_error *err);

/* Mean residual (body axes) in ten equal-count bins of a key, per axis: the
 * measured force on that axis (BEM_BIN_MEASURED), the model force on it
 * (BEM_BIN_MODEL), or covariate cov >= 0 of the design. Wingbeats where the
 * key is undefined are left out. Binning by the measured force shows a
 * residual that rises with the force even for a correct model, since the
 * measured force carries the noise (regression to the mean, slope about
 * 1 - R^2); binning by the model force has no such bias. */
enum { BEM_BIN_MEASURED = -1, BEM_BIN_MODEL = -2 };
#define BEM_RESIDUAL_BINS 10
typedef struct {
    double measured[BEM_RESIDUAL_BINS]; /* mean key of the bin */
    double residual[BEM_RESIDUAL_BINS], se[BEM_RESIDUAL_BINS];
    size_t count[BEM_RESIDUAL_BINS];
} bem_residual_bins;

bem_status bem_design_residual_bins(const bem_design *d, const bem_design_model *m,
                                    const bem_design_fit *f, int cov, bem_residual_bins bins[3],
                                    bem_error *err);

#ifdef __cplusplus
}
#endif
#endif
