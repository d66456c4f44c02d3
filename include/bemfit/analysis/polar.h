/*
 * Polars and force direction of the fitted model (the paper's figs 6 and
 * 12a, eqs 4.1-4.2).
 */
#ifndef BEMFIT_ANALYSIS_POLAR_H
#define BEMFIT_ANALYSIS_POLAR_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Per unit 1/2 rho U^2 c dr, from MODEL.md §6: the pressure term is
 * C_Pa sin(alpha) along the normal, the drag offset C_D0 along the flow, so
 *   C_L = C_Pa sin a cos a = (C_Pa/2) sin 2a,
 *   C_D = C_Pa sin^2 a + C_D0 = (C_Pa/2 + C_D0) - (C_Pa/2) cos 2a,
 * and the resultant makes gamma = atan2((C_Pa + C_D0) sin a, C_D0 cos a)
 * with the chord (90 deg for C_D0 = 0: pure pressure force). */
typedef struct {
    double alpha;          /* deg */
    double c_l, c_d;
    double c_l_sd, c_d_sd; /* from cov (0 without) */
    double gamma;          /* deg */
} bem_polar_point;

/* The polar of `bemfit polar` and the report: one point per degree. */
#define BEM_POLAR_POINTS 91

/* n >= 2 points from alpha 0 to 90 deg; cov as for bem_hover_run or NULL. */
void bem_polar(double c_pa, double c_d0, const double cov[4], size_t n, bem_polar_point *out);

#ifdef __cplusplus
}
#endif
#endif
