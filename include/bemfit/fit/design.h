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
} bem_design;

/* A design over a loaded data set: its sums, sequences as clusters, and the
 * first n_terms extra regressors of the sums (both wings added) as terms.
 * *terms_buf receives the term array (caller frees); no covariates. */
bem_status bem_design_from_dataset(const bem_dataset *ds, int n_terms,
                                   const char *const *term_names, bem_design *d,
                                   double **terms_buf, bem_error *err);

/* Sigma_T of term t at wingbeat i: 3 lab components, mN per unit strength. */
const double *bem_design_term(const bem_design *d, size_t i, int t);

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

#ifdef __cplusplus
}
#endif
#endif
