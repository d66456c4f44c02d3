/*
 * Per-wingbeat descriptors for the data figures (the paper's figs 3, 4).
 */
#ifndef BEMFIT_ANALYSIS_DESCRIBE_H
#define BEMFIT_ANALYSIS_DESCRIBE_H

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

void bem_wingbeat_describe(const bem_wingbeat *wb, int n_t, bem_wingbeat_stats *out);

#ifdef __cplusplus
}
#endif
#endif
