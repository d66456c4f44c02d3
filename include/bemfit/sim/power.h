/*
 * Power analysis (`bemfit power`): simulate data sets with one effect hidden
 * at a known strength and count how often a fit detects it.
 */
#ifndef BEMFIT_SIM_POWER_H
#define BEMFIT_SIM_POWER_H

#include "bemfit/core/error.h"
#include "bemfit/engine/effects.h"
#include "bemfit/kin/wing.h"
#include "bemfit/sim/simulate.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    bem_effect_id effect;
    double strength;          /* hidden in the truth */
    int reps;                 /* simulated data sets, >= 1 */
    double z_crit;            /* |estimate / clustered s.e.| above this counts as detected */
} bem_power_spec;

typedef struct {
    int reps, detected;
    double power;                    /* detected / reps */
    double est_mean, est_sd;         /* fitted strength */
    double se_mean;                  /* mean clustered s.e. of the strength */
    double z_mean;                   /* mean estimate / s.e. */
    double c_pa_base_mean, c_d0_base_mean; /* the two-coefficient fit, which absorbs the effect */
    double mse_base_mean, mse_full_mean;   /* mN^2, without and with the effect's column */
    double c_pa_full_mean, c_d0_full_mean; /* with the column */
    double detectable;               /* (z_crit + 0.8416) se_mean: 80 % power */
} bem_power_result;

/* Simulate spec->reps data sets from p with the effect hidden at the given
 * strength (seeds p->seed, p->seed + 1, ...; p's own effects are replaced),
 * and fit each with C_Pa, C_D0 and the effect's regressor as a third column
 * (C_D0 >= 0; for amscale the column is Sigma_A itself). progress counts
 * finished data sets. */
bem_status bem_sim_power(const bem_sim_params *p, const bem_wing_shape *shape,
                         const bem_power_spec *spec, bem_progress_fn progress, void *progress_ctx,
                         bem_power_result *out, bem_error *err);

#ifdef __cplusplus
}
#endif
#endif
