/* Discretisation convergence of a wingbeat's forces (convergence.h, fig. S2). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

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

bem_status bem_convergence_run(const bem_wingbeat *wb, const bem_wing_shape *shape,
                               const bem_options *base, double c_pa, double c_d0,
                               const int *elements, size_t n_el, const int *steps, size_t n_st,
                               bem_conv_point *out_el, bem_conv_point *out_st, bem_error *err)
{
    bem_options o = *base;
    double ref_el, ref_st;
    o.n_e = BEM_DEFAULT_ELEMENTS;
    bem_status st = mean_abs_force(wb, shape, &o, c_pa, c_d0, &ref_el, err);
    o = *base;
    o.n_t = BEM_DEFAULT_STEPS;
    if (st == BEM_OK) st = mean_abs_force(wb, shape, &o, c_pa, c_d0, &ref_st, err);
    for (size_t i = 0; i < n_el && st == BEM_OK; i++) {
        o = *base;
        o.n_e = elements[i];
        out_el[i].n = elements[i];
        st = mean_abs_force(wb, shape, &o, c_pa, c_d0, &out_el[i].mean_abs_f, err);
        out_el[i].change_pct = 100.0 * (out_el[i].mean_abs_f - ref_el) / ref_el;
    }
    for (size_t i = 0; i < n_st && st == BEM_OK; i++) {
        o = *base;
        o.n_t = steps[i];
        out_st[i].n = steps[i];
        st = mean_abs_force(wb, shape, &o, c_pa, c_d0, &out_st[i].mean_abs_f, err);
        out_st[i].change_pct = 100.0 * (out_st[i].mean_abs_f - ref_st) / ref_st;
    }
    return st;
}

/* sqrt(g^T C g) for g = (g_pa, g_d0). */
