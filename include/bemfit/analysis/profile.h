/*
 * Shape families of candidate terms (docs/diagnose.md "Shapes"): a term whose
 * form has nonlinear parameters is screened as a family, one regressor per
 * point of a documented grid, and `bemfit diagnose` profiles the family over
 * the grid with nested cross-validation (diagnose.h). The families are the
 * shaped effects of effects.h (the clap-and-fling envelope, the Wagner time
 * constant, a stall angle), the chordwise reference point f_q of the
 * quasi-steady terms, and user terms with ${name=a:b:step} parameters.
 */
#ifndef BEMFIT_ANALYSIS_PROFILE_H
#define BEMFIT_ANALYSIS_PROFILE_H

#include <stddef.h>
#include "bemfit/engine/blade.h"
#include "bemfit/engine/terms.h"
#include "bemfit/kin/wing.h"

#ifdef __cplusplus
extern "C" {
#endif

#define BEM_FAMILY_MAX 64      /* members (grid points) of one family */
#define BEM_MAX_FAMILIES 8
#define BEM_FAMILY_PARAMS 3

typedef struct {
    char name[BEM_TERM_NAME_MAX];         /* "clapfling~", "chord", a user term's name */
    int n_params;
    char param_name[BEM_FAMILY_PARAMS][16];
    int n;                                /* members */
    double param[BEM_FAMILY_MAX][BEM_FAMILY_PARAMS];
    int first;                            /* term families: the design's terms first..first+n-1 */
    int chord;                            /* 1: member g is the base model with its reference
                                           * point at f_q = param[g][0] (no term column) */
    int sign_expected;                    /* as bem_effect_info.sign; 0 for user families */
} bem_family;

typedef struct {
    int n_families;
    bem_family fam[BEM_MAX_FAMILIES];
    /* The chord family's sums, n wingbeats x its members x 6: Sigma_Pa^LR
     * then Sigma_D0^LR, lab, mN (bem_chord_sums); NULL without it. */
    const double *chord_sums;
    /* The same of the frozen-translation copies: the chord members'
     * instruments; required when the design has instruments. */
    const double *chord_iv_sums;
    double f_q;                           /* the reference point of the data's own sums */
} bem_profile_spec;

/* The built-in families (docs/diagnose.md gives the grids): their member
 * terms into members[0..) (at most max), the families into spec with their
 * columns counted from first_term, and with with_chord the chord family
 * around the data's reference point f_q. Returns the member terms written,
 * or -1 when max is too small. */
int bem_profile_builtin(bem_term *members, int max, int first_term, int with_chord, double f_q,
                        bem_profile_spec *spec);

/* 1 when a --term text carries ${name=a:b:step} parameters. */
int bem_profile_is_family(const char *term_spec);
/* A user term with ${name=a:b:step} parameters (at most BEM_FAMILY_PARAMS,
 * each used once or more, grid = their product, at most BEM_FAMILY_MAX
 * points): one parsed member term per grid point into members (at most
 * max; *n_members) and the family fam, its columns counted from first_term.
 * Members are named NAME~p=v,... Errors name the term and the column. */
bem_status bem_profile_expand(const char *term_spec, bem_term *members, int max, int *n_members,
                              int first_term, bem_family *fam, bem_error *err);

/* The member regressors of one wingbeat: every member term (n x 3, lab, mN
 * per unit strength, both wings; all members in one pass over the steps and
 * elements, bem_engine_columns) and the chord family's sums. members must
 * outlive the evaluator. */
typedef struct bem_profile_eval bem_profile_eval;
bem_profile_eval *bem_profile_eval_new(const bem_options *o, const bem_wing_shape *shape,
                                       const bem_term *members, int n, const bem_family *chord,
                                       bem_error *err);
bem_status bem_profile_eval_wingbeat(bem_profile_eval *pe, const bem_wingbeat *wb, double *cols,
                                     double *chord_sums, bem_error *err);
/* The same of wb and, into cols_iv and chord_iv, of its frozen-translation
 * copy (bem_wingbeat_frozen): the instruments of the members' columns and of
 * the chord sums in the ivqd fit (docs/statistics.md §2). The members of
 * both in one pass over the steps (bem_engine_columns_iv), bitwise what
 * bem_profile_eval_wingbeat gives on each. */
bem_status bem_profile_eval_pair(bem_profile_eval *pe, const bem_wingbeat *wb, double *cols,
                                 double *chord_sums, double *cols_iv, double *chord_iv,
                                 bem_error *err);
void bem_profile_eval_free(bem_profile_eval *pe);

#ifdef __cplusplus
}
#endif
#endif
