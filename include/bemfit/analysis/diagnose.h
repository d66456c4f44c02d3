/*
 * Finding what the model misses (docs/diagnose.md): the screen of candidate
 * terms with their identifiability, and the residuals against per-wingbeat
 * covariates and in bins of the measured or model force.
 */
#ifndef BEMFIT_ANALYSIS_DIAGNOSE_H
#define BEMFIT_ANALYSIS_DIAGNOSE_H

#include <stddef.h>
#include <stdint.h>
#include "bemfit/analysis/profile.h"
#include "bemfit/core/parallel.h"
#include "bemfit/fit/design.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Screen of one candidate term added to a base model. */
typedef struct {
    int term;                       /* index into the design's terms; -1 for the chord family */
    int family;                     /* -1: a plain term; else the family (profile.h) whose
                                     * best member is `term`, judged by nested CV */
    int member;                     /* of the family: its best member */
    double coef, se;                /* fitted strength and its clustered s.e.; the chord
                                     * family: the profile's f_q and its s.e. */
    double t;                       /* coef / se; the chord family: (f_q - the data's) / se */
    double mse_drop_pct;            /* in-sample MSE drop, % of the base MSE */
    double cv_gain_pct;             /* cross-validated MSE drop, % of the base CV MSE */
    double cv_z;                    /* mean fold gain / its standard error */
    double d_aic, d_bic;            /* change from the base model (negative: better) */
    double orthogonal;              /* share of ||Sigma_T||^2 outside span{base regressors} */
    double bias_pa, bias_d0;        /* omitted-variable bias of C_Pa, C_D0 per unit strength */
    double clusters_eff;            /* effective sequences behind the orthogonal share */
    double t_strong;                /* |t| of strong evidence: Student t, clusters_eff - 1
                                     * d.f., at the two-sided p of 5 sigma */
    double detectable;              /* t_strong s.e.: smallest strength seen at 5 sigma
                                     * (50 % power) */
    double d_c_pa, d_c_d0;          /* how far C_Pa and C_D0 move when the term is added */
    int sign_expected;              /* the catalogue's predicted sign (+1, -1), 0: none */
    int sign_opposite;              /* 1: the strength has the sign opposite to sign_expected */
    int evidence;                   /* 2 strong, 1 weak, 0 none (docs/diagnose.md) */
} bem_screen_row;

/* Screen every term of the design against base (which must hold no terms),
 * rows sorted best first. rows must hold d->n_terms entries. */
bem_status bem_design_screen(const bem_design *d, const bem_model *base, int folds,
                             uint64_t seed, bem_screen_row *rows, bem_error *err);

/* The screen of every term not yet in model m (fitted terms only) added to
 * m, rows sorted best first into rows (d->n_terms entries), their count in
 * *n_rows. The orthogonal share and the bias per unit strength stay those
 * against the base columns Sigma_Pa and Sigma_D0; d_c_pa, d_c_d0 are the
 * moves from m's fit. */
bem_status bem_design_screen_model(const bem_design *d, const bem_model *m, int folds,
                                   uint64_t seed, bem_screen_row *rows, int *n_rows,
                                   bem_error *err);

/* The profile of one family over its grid, on the model it is added to. */
typedef struct {
    int n;                                /* members */
    double mse_drop_pct[BEM_FAMILY_MAX];  /* in-sample MSE drop, % */
    double cv_gain_pct[BEM_FAMILY_MAX];   /* plain CV gain of the member alone, % (optimistic
                                           * at the optimum: the nested gain is the row's) */
    double coef[BEM_FAMILY_MAX], se[BEM_FAMILY_MAX]; /* strength (0 for the chord family) */
    int best;                             /* least in-sample MSE */
} bem_profile_curve;

/* Forward stepwise selection (docs/diagnose.md): screen the terms and the
 * families on the current model, add the best one (largest CV gain) while
 * it has strong evidence, and screen again, at most BEM_STEPWISE_MAX steps.
 * The screens are kept: screen[k] is the screen on the model of step k
 * (screen[0] on base), n_screen[k] its rows, profile[k][f] family f's
 * profile on it; the last screen is the one where nothing passed. */
#define BEM_STEPWISE_MAX 4
#define BEM_SCREEN_MAX_ROWS (BEM_MAX_EXTRA + BEM_MAX_FAMILIES)
typedef struct {
    bem_model model;                /* after the step (its term list; the chord point apart) */
    bem_screen_row row;             /* the term added, as screened at this step */
    double c_pa, c_d0, mse, cv_mse; /* the fit after the step */
} bem_screen_step;
typedef struct {
    int n_steps;
    bem_model selected;             /* base plus the terms of the steps */
    double f_q;                     /* the selected chord point; NAN: the data's own */
    bem_screen_step step[BEM_STEPWISE_MAX];
    double c_pa0, c_d00, mse0, cv_mse0; /* the base fit */
    int n_screens;                  /* n_steps + 1 */
    int n_screen[BEM_STEPWISE_MAX + 1];
    bem_screen_row screen[BEM_STEPWISE_MAX + 1][BEM_SCREEN_MAX_ROWS];
    bem_profile_curve profile[BEM_STEPWISE_MAX + 1][BEM_MAX_FAMILIES];
} bem_stepwise;

/* base must hold no terms; max_steps 0..BEM_STEPWISE_MAX. prof (NULL: no
 * families) names the families among d's terms, whose member columns are
 * then screened only as families. pool (NULL: the calling thread alone)
 * shares each screen's fits, candidate by candidate; the result does not
 * depend on its thread count, bitwise. */
bem_status bem_design_stepwise(const bem_design *d, const bem_model *base, int folds,
                               uint64_t seed, int max_steps, const bem_profile_spec *prof,
                               bem_workers *pool, bem_stepwise *out, bem_error *err);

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
