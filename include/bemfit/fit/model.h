/*
 * The blade-element model of MODEL.md §7 and what it adds to:
 *
 *   F_meas - Sigma_A^LR = C_Pa Sigma_Pa^LR + C_D0 Sigma_D0^LR [+ s_T Sigma_T] + eps
 *
 * with the ablations of the paper's table 1 as switches and extra terms
 * fitted or fixed: the model (bem_model), its text form, and the model force.
 * The fit itself is bem_fit_model (design.h).
 */
#ifndef BEMFIT_MODEL_H
#define BEMFIT_MODEL_H

#include <stddef.h>
#include "bemfit/engine/terms.h"
#include "bemfit/io/dataset.h"
#include "bemfit/fit/lsq.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * A model: the base of MODEL.md §7 with the ablation switches of the paper's
 * table 1, plus terms of a design (catalogue effects and user terms, by
 * index into the design's term names), each fitted or fixed at a strength.
 * Zeroed, it is the full base model. The command-line flags and the text
 * form below build the same struct:
 *
 *   --no-drag-offset        -d0            drop C_D0
 *   --no-added-mass         -am            drop Sigma_A
 *   --term NAME             +NAME          term NAME, strength fitted
 *   --term NAME=fixed       +NAME=fixed    catalogue term at its documented strength
 *                           +NAME=S        term NAME at strength S (fixed)
 */
/* How the coefficients are estimated (docs/statistics.md). BEM_EST_IVQD, the
 * default (0, so a zeroed model has it): quasi-differenced instrumental
 * variables with instruments predetermined at the start of each wingbeat,
 * free of the feedback bias of the body's response to the unmodelled force;
 * it needs instruments (a wingbeat table) and falls back to OLS without
 * them. BEM_EST_OLS: the paper's plain least squares (MODEL.md §7). */
typedef enum { BEM_EST_IVQD = 0, BEM_EST_OLS = 1, BEM_EST_COUNT } bem_estimator;

/* "ivqd", "ols"; the lookup returns -1 for an unknown name. */
const char *bem_estimator_name(bem_estimator e);
int bem_estimator_lookup(const char *name);

typedef struct {
    int no_drag_offset;           /* drop C_D0 */
    int no_added_mass;            /* drop Sigma_A from the model */
    int n_terms;
    int term[BEM_MAX_REG];        /* indices into the design's terms */
    int fixed[BEM_MAX_REG];       /* 1: strength fixed, moved to the known side */
    double strength[BEM_MAX_REG]; /* the fixed strength, per unit of the term's Sigma_T */
    bem_estimator estimator;      /* not part of the text form */
} bem_model;

/* Append term `index` (of the design's terms) to m, fitted or fixed at
 * `strength`. BEM_ERR_RANGE when m is full or the term is already there. */
bem_status bem_model_add(bem_model *m, int index, int fixed, double strength, bem_error *err);

/* Parse the text form of a model against the design's term names:
 *
 *   base[-d0][-am] { + NAME [= fixed | = STRENGTH] }
 *
 * e.g. "base-d0+lev+wagner=0.3"; blanks around names and values are allowed.
 * NAME is one of names[0..n_names) (catalogue effects and user terms); NAME=fixed
 * takes the catalogue's realistic strength (effects.h). Errors are
 * BEM_ERR_FORMAT with the 1-based column in text, and for an unknown name
 * the nearest known one. m is zeroed first. */
bem_status bem_model_parse(const char *text, const char *const *names, int n_names, bem_model *m,
                           bem_error *err);

/* The term names a model text mentions, in order, before any design exists:
 * what the front end must define (catalogue effects it adds itself, user
 * terms it must have been given) for bem_model_parse to succeed. Syntax errors
 * as bem_model_parse. */
typedef struct {
    int n;
    char name[BEM_MAX_REG][BEM_TERM_NAME_MAX];
} bem_model_names;
bem_status bem_model_names_of(const char *text, bem_model_names *out, bem_error *err);

/* The text form of m (the inverse of bem_model_parse: fixed strengths in
 * the shortest form that reads back to the same double), NUL terminated,
 * into buf of `size` bytes; returns the length it needs, as snprintf. */
size_t bem_model_format(const bem_model *m, const char *const *names, char *buf, size_t size);

enum { BEM_COEF_PA = 0, BEM_COEF_D0 = 1 }; /* columns of C_Pa and C_D0 in a fit */

/* Whole model force C_Pa Sigma_Pa + C_D0 Sigma_D0 (+ Sigma_A unless
 * no_added_mass) of one wingbeat, lab axes, mN. */
void bem_model_force(const bem_sums *s, double c_pa, double c_d0, int with_added_mass,
                     double f[3]);
/* Its component on one axis from that axis's sums of both wings. */
static inline double bem_model_force_axis(double c_pa, double c_d0, double pa, double d0,
                                          int with_added_mass, double am)
{
    const double f = c_pa * pa + c_d0 * d0;
    return with_added_mass ? f + am : f;
}

/* Standard deviation of g_pa C_Pa + g_d0 C_D0 for the 2 x 2 covariance cov
 * (row-major, C_Pa then C_D0; NULL gives 0): sqrt(g^T cov g), exact because
 * every model force is linear in the two coefficients. */
double bem_coef_sd(const double cov[4], double g_pa, double g_d0);

#ifdef __cplusplus
}
#endif
#endif
