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
    int reps;                 /* simulated data sets, 1..100000 */
    double alpha;             /* two-sided significance level, 0 < alpha < 1 */
} bem_power_spec;

/* The defaults of `bemfit power`: 20 data sets, alpha 0.05 (effect 0,
 * strength 0: set both). */
void bem_power_spec_default(bem_power_spec *s);

typedef struct {
    double z_crit;                   /* detected: |estimate / clustered s.e.| above it, the
                                      * two-sided normal threshold of alpha */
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

/* Replicate rep (0-based) of a power analysis: a data set simulated from p
 * with seed p->seed + rep and the effect hidden at the given strength (p's
 * own effects are replaced), fitted with C_Pa, C_D0 and the effect's
 * regressor as a third column (C_D0 >= 0; for amscale the column is
 * Sigma_A itself) and without it. Its record: the numbers the summary is
 * made of, in the order of BEM_POWER_COLUMNS. The
 * replicates are independent: any subset of them (a shard, core/shard.h)
 * gives the same records as the whole run. */
#define BEM_POWER_NREC 8
#define BEM_POWER_COLUMNS                                                                    \
    "estimate,se_cluster,C_Pa_base,C_D0_base,MSE_base_mN2,C_Pa_with_effect,C_D0_with_effect," \
    "MSE_with_effect_mN2"
bem_status bem_sim_power_rep(const bem_sim_params *p, const bem_wing_shape *shape,
                             const bem_power_spec *spec, size_t rep, double rec[BEM_POWER_NREC],
                             bem_error *err);
/* The result of reps records (reps x BEM_POWER_NREC, replicate 0 first),
 * accumulated in replicate order so that it does not depend on how they
 * were computed. */
void bem_sim_power_summarise(const bem_power_spec *spec, const double *rec, size_t reps,
                             bem_power_result *out);

#ifdef __cplusplus
}
#endif
#endif
