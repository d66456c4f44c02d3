/* Discretisation convergence of a wingbeat's forces (convergence.h, fig. S2). */
#include <math.h>
#include <stdlib.h>

#include "bemfit/analysis/convergence.h"

const int bem_conv_elements[BEM_CONV_GRID] = {1, 2, 5, 10, 20, 50, 100, 200, 500, 1000};
const int bem_conv_steps[BEM_CONV_GRID] = {10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000};

/* Time mean of |L + D + A| of both wings on options o (MODEL.md §8). */
static bem_status mean_abs_force(const bem_wingbeat *wb, const bem_wing_shape *shape,
                                 const bem_options *o, double c_pa, double c_d0, double *out,
                                 bem_error *err)
{
    bem_engine *e = bem_engine_new(o, shape, err);
    if (!e) return err ? err->code : BEM_ERR_NOMEM;
    bem_history_step *st = malloc((size_t)o->n_t * sizeof *st);
    bem_status s;
    if (!st) {
        s = bem_error_set(err, BEM_ERR_NOMEM, "convergence: out of memory for %d steps", o->n_t);
    } else {
        s = bem_engine_history(e, wb, c_pa, c_d0, 0, st, NULL, err);
        double m = 0.0;
        for (int t = 0; s == BEM_OK && t < o->n_t; t++)
            m += sqrt(st[t].total[0] * st[t].total[0] + st[t].total[1] * st[t].total[1] +
                      st[t].total[2] * st[t].total[2]);
        *out = m / o->n_t;
    }
    free(st);
    bem_engine_free(e);
    return s;
}

/* One axis of the study: `base` with its step count (steps_axis) or its
 * element count set to each grid value in turn, each point's change against
 * that count's default. */
static bem_status sweep(const bem_wingbeat *wb, const bem_wing_shape *shape,
                        const bem_options *base, double c_pa, double c_d0, int steps_axis,
                        const int *grid, size_t n, bem_conv_point *out, bem_error *err)
{
    bem_options o = *base;
    int *count = steps_axis ? &o.n_t : &o.n_e;
    double ref;
    *count = steps_axis ? BEM_DEFAULT_STEPS : BEM_DEFAULT_ELEMENTS;
    bem_status st = mean_abs_force(wb, shape, &o, c_pa, c_d0, &ref, err);
    for (size_t i = 0; i < n && st == BEM_OK; i++) {
        *count = out[i].n = grid[i];
        st = mean_abs_force(wb, shape, &o, c_pa, c_d0, &out[i].mean_abs_f, err);
        out[i].change_pct = 100.0 * (out[i].mean_abs_f - ref) / ref;
    }
    return st;
}

bem_status bem_convergence_run(const bem_wingbeat *wb, const bem_wing_shape *shape,
                               const bem_options *base, double c_pa, double c_d0,
                               const int *elements, size_t n_el, const int *steps, size_t n_st,
                               bem_conv_point *out_el, bem_conv_point *out_st, bem_error *err)
{
    bem_status st = sweep(wb, shape, base, c_pa, c_d0, 0, elements, n_el, out_el, err);
    if (st != BEM_OK) return st;
    return sweep(wb, shape, base, c_pa, c_d0, 1, steps, n_st, out_st, err);
}

/* sqrt(g^T C g) for g = (g_pa, g_d0). */
