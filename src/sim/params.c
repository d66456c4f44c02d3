/* The simulator's parameters: defaults, range checks and the names of the
 * flight modes (simulate.h). */
#include <math.h>
#include <string.h>

#include "bemfit/core/parallel.h"
#include "bemfit/sim/simulate.h"

void bem_sim_params_default(bem_sim_params *p)
{
    memset(p, 0, sizeof *p);
    p->seed = BEM_SIM_SEED;
    p->n_insects = BEM_SIM_INSECTS;
    p->n_sequences = BEM_SIM_SEQUENCES;
    p->n_wingbeats = BEM_SIM_WINGBEATS;
    p->c_pa = BEM_SIM_CPA;
    p->c_d0 = BEM_SIM_CD0;
    bem_options_default(&p->opt);
    p->noise_sd[0] = BEM_SIM_NOISE_X;
    p->noise_sd[1] = BEM_SIM_NOISE_Y;
    p->noise_sd[2] = BEM_SIM_NOISE_Z;
    p->noise_ar = 0.0;
    p->kin_noise = 0.0;
    p->rho = BEM_SIM_RHO;
    p->twist_sd = BEM_SIM_TWIST_SD;
    p->threads = 1;
}

/* Each value is argued in docs/simulate.md (the paper preset). */
void bem_sim_params_paper(bem_sim_params *p)
{
    p->opt.f_q = 0.80;
    p->twist_add = 50.0;
    p->twist_sd = 12.0;
    p->twist_jitter = 12.0;
    p->coef_seq_sd = 0.08;
    p->noise_ar = 0.75;
    p->noise_sd[0] = 0.172;
    p->noise_sd[1] = 0.09;
    p->noise_sd[2] = 0.172;
}

/* Wingbeats one data set may hold: its coefficients alone take 1.2 kB each. */
#define MAX_WINGBEATS 100000000L

bem_status bem_sim_params_check(const bem_sim_params *p, bem_error *err)
{
    if (p->n_insects < 1 || p->n_insects > 1000000)
        return bem_error_set(err, BEM_ERR_RANGE, "insects: expected 1..1000000, got %d",
                             p->n_insects);
    if (p->n_sequences < p->n_insects || p->n_sequences > 10000000)
        return bem_error_set(err, BEM_ERR_RANGE,
                             "sequences: expected at least one per insect (%d) and at most "
                             "10000000, got %d",
                             p->n_insects, p->n_sequences);
    if (p->n_wingbeats < 2L * p->n_sequences || p->n_wingbeats > MAX_WINGBEATS)
        return bem_error_set(err, BEM_ERR_RANGE,
                             "wingbeats: expected at least 2 per sequence (%ld) and at most "
                             "%ld, got %ld",
                             2L * p->n_sequences, MAX_WINGBEATS, p->n_wingbeats);
    if (!isfinite(p->c_pa) || !isfinite(p->c_d0))
        return bem_error_set(err, BEM_ERR_RANGE, "coef: C_Pa and C_D0 must be finite");
    if (!(p->insect_sd[0] >= 0.0 && p->insect_sd[0] < BEM_SIM_SD_MAX && p->insect_sd[1] >= 0.0 &&
          p->insect_sd[1] < BEM_SIM_SD_MAX))
        return bem_error_set(err, BEM_ERR_RANGE,
                             "insect-coef-sd: expected two s.d. >= 0 (and < 1000), got %g,%g",
                             p->insect_sd[0], p->insect_sd[1]);
    bem_status st = bem_options_check(&p->opt, err);
    if (st != BEM_OK) return st;
    if (p->n_effects < 0 || p->n_effects > BEM_MAX_EFFECTS)
        return bem_error_set(err, BEM_ERR_RANGE, "effects: expected 0..%d, got %d",
                             BEM_MAX_EFFECTS, p->n_effects);
    for (int q = 0; q < p->n_effects; q++) {
        if (!bem_effect_info_of(p->effect[q]))
            return bem_error_set(err, BEM_ERR_RANGE, "effect: unknown effect id %d",
                                 (int)p->effect[q]);
        if (!isfinite(p->strength[q]))
            return bem_error_set(err, BEM_ERR_RANGE, "effect %s: the strength must be finite",
                                 bem_effect_info_of(p->effect[q])->name);
        for (int r = 0; r < q; r++)
            if (p->effect[r] == p->effect[q])
                return bem_error_set(err, BEM_ERR_RANGE, "effect %s given twice",
                                     bem_effect_info_of(p->effect[q])->name);
    }
    for (int i = 0; i < 3; i++)
        if (!(p->noise_sd[i] >= 0.0 && p->noise_sd[i] < BEM_SIM_SD_MAX))
            return bem_error_set(err, BEM_ERR_RANGE,
                                 "noise: expected standard deviations in [0, 1000) mN, got %g",
                                 p->noise_sd[i]);
    if (!(p->noise_ar >= 0.0 && p->noise_ar < 1.0))
        return bem_error_set(err, BEM_ERR_RANGE, "noise-ar: expected a value in [0, 1), got %g",
                             p->noise_ar);
    if (!(p->kin_noise >= 0.0 && p->kin_noise <= 90.0))
        return bem_error_set(err, BEM_ERR_RANGE, "kin-noise: expected 0..90 deg, got %g",
                             p->kin_noise);
    if (!(p->rho > 0.0 && isfinite(p->rho)))
        return bem_error_set(err, BEM_ERR_RANGE, "rho: expected a positive density, got %g",
                             p->rho);
    if (!(p->twist_sd >= 0.0 && p->twist_sd <= 30.0) ||
        !(p->twist_jitter >= 0.0 && p->twist_jitter <= 30.0))
        return bem_error_set(err, BEM_ERR_RANGE, "twist: expected sds in 0..30 deg, got %g, %g",
                             p->twist_sd, p->twist_jitter);
    if (!(fabs(p->twist_add) <= 60.0))
        return bem_error_set(err, BEM_ERR_RANGE, "twist-add: expected -60..60 deg, got %g",
                             p->twist_add);
    if (!(p->coef_seq_sd >= 0.0 && p->coef_seq_sd <= 0.3))
        return bem_error_set(err, BEM_ERR_RANGE, "coef-seq: expected 0..0.3, got %g",
                             p->coef_seq_sd);
    if (!(p->noise_seq_sd >= 0.0 && p->noise_seq_sd <= 2.0))
        return bem_error_set(err, BEM_ERR_RANGE, "noise-seq: expected 0..2, got %g",
                             p->noise_seq_sd);
    if (p->control_delay < 0 || p->control_delay > BEM_SIM_DELAY_MAX)
        return bem_error_set(err, BEM_ERR_RANGE, "control-delay: expected 0..%d, got %d",
                             BEM_SIM_DELAY_MAX, p->control_delay);
    if (p->threads < 1 || p->threads > BEM_MAX_THREADS)
        return bem_error_set(err, BEM_ERR_RANGE, "threads: expected 1..%d, got %d",
                             BEM_MAX_THREADS, p->threads);
    return BEM_OK;
}

const char *bem_sim_mode_name(bem_sim_mode m)
{
    static const char *const names[BEM_SIM_NMODES] = {"hover", "forward", "climb", "descent",
                                                      "saccade"};
    return (int)m >= 0 && m < BEM_SIM_NMODES ? names[m] : "?";
}
