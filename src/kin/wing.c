/* Wing geometry (wing.h): the checked shape table and its interpolation. */
#include <math.h>
#include <string.h>

#include "bemfit/core/array.h"
#include "bemfit/core/error.h"
#include "bemfit/kin/wing.h"

void bem_wing_shape_free(bem_wing_shape *shape)
{
    if (!shape) return;
    BEM_FREE(shape->r_hat, shape->c_hat, shape->xle_hat);
    memset(shape, 0, sizeof *shape);
}

bem_status bem_wing_shape_check(const bem_wing_shape *s, const char *where, bem_error *err)
{
    if (s->n < 2)
        return bem_error_set(err, BEM_ERR_FORMAT, "%s: expected at least 2 stations, got %zu",
                             where, s->n);
    if (s->r_hat[0] != 0.0 || s->r_hat[s->n - 1] != 1.0)
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s: r_hat must run from 0 to 1, got %g to %g", where, s->r_hat[0],
                             s->r_hat[s->n - 1]);
    for (size_t i = 0; i < s->n; i++) {
        if (i > 0 && !(s->r_hat[i] > s->r_hat[i - 1]))
            return bem_error_set(err, BEM_ERR_FORMAT,
                                 "%s: station %zu: r_hat must be strictly ascending, got %g "
                                 "after %g",
                                 where, i + 1, s->r_hat[i], s->r_hat[i - 1]);
        if (!(s->c_hat[i] >= 0.0 && s->c_hat[i] <= BEM_WING_HAT_MAX))
            return bem_error_set(err, BEM_ERR_FORMAT,
                                 "%s: station %zu: c_hat must be in [0, %g], got %g", where, i + 1,
                                 BEM_WING_HAT_MAX, s->c_hat[i]);
        if (!(fabs(s->xle_hat[i]) <= BEM_WING_HAT_MAX))
            return bem_error_set(err, BEM_ERR_FORMAT,
                                 "%s: station %zu: xle_hat must be in [-%g, %g], got %g", where,
                                 i + 1, BEM_WING_HAT_MAX, BEM_WING_HAT_MAX, s->xle_hat[i]);
    }
    if (!(bem_wing_shape_mean_chord(s) > 0.0))
        return bem_error_set(err, BEM_ERR_FORMAT, "%s: every chord is 0: the wing has no area",
                             where);
    return BEM_OK;
}

void bem_wing_shape_at(const bem_wing_shape *s, double r_hat, double *c_hat, double *xle_hat)
{
    /* Binary search for the interval [r_j, r_j+1] holding r_hat. */
    size_t lo = 0, hi = s->n - 1;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (s->r_hat[mid] <= r_hat) lo = mid;
        else hi = mid;
    }
    double t = (r_hat - s->r_hat[lo]) / (s->r_hat[hi] - s->r_hat[lo]);
    *c_hat = s->c_hat[lo] + t * (s->c_hat[hi] - s->c_hat[lo]);
    *xle_hat = s->xle_hat[lo] + t * (s->xle_hat[hi] - s->xle_hat[lo]);
}

double bem_wing_shape_mean_chord(const bem_wing_shape *s)
{
    double area = 0.0;
    for (size_t i = 1; i < s->n; i++)
        area += 0.5 * (s->c_hat[i] + s->c_hat[i - 1]) * (s->r_hat[i] - s->r_hat[i - 1]);
    return area;
}
