/*
 * The blade-element model fitted to a data set (MODEL.md §7):
 *
 *   F_meas - Sigma_A^LR = C_Pa Sigma_Pa^LR + C_D0 Sigma_D0^LR + eps
 *
 * with the ablations of the paper's table 1 as switches, the constraint
 * C_D0 >= 0, standard errors naive and clustered by flight sequence, and the
 * per-body-axis goodness of fit.
 */
#ifndef BEMFIT_MODEL_H
#define BEMFIT_MODEL_H

#include "bemfit/io/dataset.h"
#include "bemfit/fit/lsq.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    int no_drag_offset; /* drop C_D0 */
    int no_added_mass;  /* drop Sigma_A from the model */
} bem_model_spec;

enum { BEM_COEF_PA = 0, BEM_COEF_D0 = 1 };

typedef struct {
    bem_model_spec spec;
    double c_pa, c_d0;          /* fitted (c_d0 = 0 when dropped or constrained) */
    int c_d0_constrained;       /* the unconstrained C_D0 was < 0 */
    bem_fit_result fit;         /* column 0 C_Pa, column 1 C_D0 (when present) */
    bem_line_fit axis[3];       /* body axes: fitted (y) on measured (x) */
    size_t n, n_seq, n_insect;
} bem_model_fit;

/* Fit the model; uses the clusters of ds (flight sequences). */
bem_status bem_model_fit_run(const bem_dataset *ds, const bem_model_spec *spec,
                             bem_model_fit *out, bem_error *err);

/* Whole model force C_Pa Sigma_Pa + C_D0 Sigma_D0 (+ Sigma_A unless
 * no_added_mass) of one wingbeat, lab axes, mN. */
void bem_model_force(const bem_sums *s, double c_pa, double c_d0, int with_added_mass,
                     double f[3]);

/* Standard deviation of g_pa C_Pa + g_d0 C_D0 for the 2 x 2 covariance cov
 * (row-major, C_Pa then C_D0; NULL gives 0): sqrt(g^T cov g), exact because
 * every model force is linear in the two coefficients. */
double bem_coef_sd(const double cov[4], double g_pa, double g_d0);

#ifdef __cplusplus
}
#endif
#endif
