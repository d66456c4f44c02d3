/*
 * Per-wingbeat descriptors for the data figures (the paper's figs 3, 4).
 */
#ifndef BEMFIT_ANALYSIS_DESCRIBE_H
#define BEMFIT_ANALYSIS_DESCRIBE_H

#include "bemfit/engine/blade.h"
#include "bemfit/kin/harmonic.h"
#include "bemfit/kin/wingbeat.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    double freq;            /* wingbeat frequency 1/T, Hz */
    double amplitude[2];    /* stroke amplitude max phi - min phi, R and L, deg */
    double acc_body[3];     /* mean body acceleration over the N_t steps, body axes
                             * at the mean attitude, m s^-2 (gravity not included) */
    double speed;           /* mean body speed |dX_b/dt|, m/s */
} bem_wingbeat_stats;

/* The stats of wb from its series at the sampler's N_t steps, as the
 * engine samples them (MODEL.md §3). */
void bem_wingbeat_describe(const bem_sampler *sm, const bem_wingbeat *wb, bem_wingbeat_stats *out);

/* The paper's fig. 5: how often each value of the right wing's stroke
 * angle phi, deviation theta, root pitch omega_0 and mid-span angle of
 * attack alpha occurs at each phase of the wingbeat, over a set of
 * wingbeats, with one wingbeat's curves to lay over it. Angles deg. */
enum { BEM_DENS_PHI, BEM_DENS_THETA, BEM_DENS_OMEGA, BEM_DENS_ALPHA, BEM_NDENS };
#define BEM_DENS_PHASE_BINS 50
#define BEM_DENS_VALUE_BINS 45
typedef struct {
    double lo[BEM_NDENS], hi[BEM_NDENS]; /* value range of each quantity (its 0.5-99.5 % range) */
    /* count[q][j][i]: steps with phase in bin i (width 1/BEM_DENS_PHASE_BINS)
     * and value in bin j of lo..hi; values outside are not counted */
    double count[BEM_NDENS][BEM_DENS_VALUE_BINS][BEM_DENS_PHASE_BINS];
    int n_t;                             /* steps of the reference curves */
    double *ref;                         /* ref[q * n_t + t]: the reference wingbeat at s = t/n_t */
} bem_kin_density;

/* Density over the n wingbeats wb at engine e's N_t steps, their histories
 * on e's threads; ref (may be NULL) is the wingbeat whose curves are kept.
 * With alpha (may be NULL), the same histories at c_pa, c_d0 also give the
 * wingbeats' alpha distribution, added into alpha bitwise as
 * bem_alpha_hist_set would (the density does not depend on c_pa, c_d0).
 * Free with bem_kin_density_free. */
bem_status bem_kin_density_run(bem_engine *e, size_t n, const bem_wingbeat *wb,
                               const bem_wingbeat *ref, double c_pa, double c_d0,
                               bem_alpha_hist *alpha, bem_kin_density *out, bem_error *err);
void bem_kin_density_free(bem_kin_density *d);

#ifdef __cplusplus
}
#endif
#endif
