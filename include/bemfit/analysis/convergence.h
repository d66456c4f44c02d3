/*
 * Discretisation convergence of a wingbeat's forces (the paper's fig. S2).
 */
#ifndef BEMFIT_ANALYSIS_CONVERGENCE_H
#define BEMFIT_ANALYSIS_CONVERGENCE_H

#include <stddef.h>
#include "bemfit/engine/blade.h"
#include "bemfit/kin/wing.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    int n;             /* elements or steps */
    double mean_abs_f; /* time mean of |L + D + A| of both wings, mN (MODEL.md §8) */
    double change_pct; /* from the default resolution (20 elements, 100 steps) */
} bem_conv_point;

/* The grids of fig. S2, the defaults of `bemfit converge` and the report's. */
#define BEM_CONV_GRID 10
extern const int bem_conv_elements[BEM_CONV_GRID]; /* 1 .. 1000 elements per wing */
extern const int bem_conv_steps[BEM_CONV_GRID];    /* 10 .. 10000 time steps */

/* mean |F| of wb at each of elements[0..n_el) (steps at base->n_t) and each
 * of steps[0..n_st) (elements at base->n_e), coefficients c_pa, c_d0. */
bem_status bem_convergence_run(const bem_wingbeat *wb, const bem_wing_shape *shape,
                               const bem_options *base, double c_pa, double c_d0,
                               const int *elements, size_t n_el, const int *steps, size_t n_st,
                               bem_conv_point *out_el, bem_conv_point *out_st, bem_error *err);

#ifdef __cplusplus
}
#endif
#endif
