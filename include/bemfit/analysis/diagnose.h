/*
 * Finding what the model misses (docs/diagnose.md): the screen of candidate
 * terms with their identifiability, and the residuals against per-wingbeat
 * covariates and in bins of the measured or model force.
 */
#ifndef BEMFIT_ANALYSIS_DIAGNOSE_H
#define BEMFIT_ANALYSIS_DIAGNOSE_H

#include <stddef.h>
#include <stdint.h>
#include "bemfit/fit/design.h"

#ifdef __cplusplus
extern "C" {
#endif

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
bem_status bem_design_screen(const bem_design *d, const bem_model *base, int folds,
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
bem_status bem_design_covariates(const bem_design *d, const bem_model *m,
                                 const bem_fit *f, bem_covariate_row *rows, bem_error *err);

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

bem_status bem_design_residual_bins(const bem_design *d, const bem_model *m,
                                    const bem_fit *f, int cov, bem_residual_bins bins[3],
                                    bem_error *err);

#ifdef __cplusplus
}
#endif
#endif
