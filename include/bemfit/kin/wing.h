/*
 * Wing geometry (MODEL.md §4): the shape table and its blade elements.
 *
 * Ownership: bem_wing_shape_load allocates the arrays of a shape; release
 * them with bem_wing_shape_free (which accepts a zeroed struct).
 */
#ifndef BEMFIT_WING_H
#define BEMFIT_WING_H

#include <stddef.h>
#include "bemfit/core/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Bound of |c_hat| and |xle_hat|: a chord ten wing lengths long is a units
 * mistake, not a wing (1e200 would make every sum overflow). */
#define BEM_WING_HAT_MAX 10.0

/* Stations of the shape table, all normalised by the wing length R. */
typedef struct {
    size_t n;        /* number of stations, >= 2 */
    double *r_hat;   /* strictly ascending, r_hat[0] = 0, r_hat[n-1] = 1 */
    double *c_hat;   /* chord / R, in [0, BEM_WING_HAT_MAX], not all 0 */
    double *xle_hat; /* leading-edge offset ahead of the hinge-tip axis / R, |.| <= the same */
} bem_wing_shape;

/* Check the invariants listed above; `where` names the source in messages. */
bem_status bem_wing_shape_check(const bem_wing_shape *shape, const char *where, bem_error *err);

void bem_wing_shape_free(bem_wing_shape *shape);

/* Linear interpolation of the table at r_hat in [0, 1] (MODEL.md §4). */
void bem_wing_shape_at(const bem_wing_shape *shape, double r_hat, double *c_hat, double *xle_hat);

/* Mean chord / R: the trapezoid integral of c_hat over [0, 1]. */
double bem_wing_shape_mean_chord(const bem_wing_shape *shape);

#ifdef __cplusplus
}
#endif
#endif
