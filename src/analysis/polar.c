/* Polars and force direction of the fitted model (polar.h, figs 6, 12a). */
#include <math.h>

#include "bemfit/analysis/polar.h"
#include "bemfit/fit/model.h"
#include "bemfit/core/constants.h"

void bem_polar(double c_pa, double c_d0, const double cov[4], size_t n, bem_polar_point *out)
{
    for (size_t i = 0; i < n; i++) {
        const double a = 90.0 * (double)i / (double)(n - 1), ar = a * BEM_DEG;
        const double sa = sin(ar), ca = cos(ar);
        bem_polar_point *o = &out[i];
        o->alpha = a;
        o->c_l = c_pa * sa * ca;
        o->c_d = c_pa * sa * sa + c_d0;
        o->c_l_sd = bem_coef_sd(cov, sa * ca, 0.0);
        o->c_d_sd = bem_coef_sd(cov, sa * sa, 1.0);
        o->gamma = atan2((c_pa + c_d0) * sa, c_d0 * ca) / BEM_DEG;
    }
}
