/* Per-wingbeat descriptors for the data figures (describe.h, figs 3, 4). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/describe.h"
#include "bemfit/engine/blade.h"

void bem_wingbeat_describe(const bem_wingbeat *wb, int n_t, bem_wingbeat_stats *out)
{
    /* The measured force of MODEL.md §7 uses the discrete mean at the N_t
     * steps; the acceleration shown beside it (fig. 3) uses the same mean. */
    const double T = wb->period;
    double acc[3] = {0}, att[3] = {0}, speed = 0.0;
    for (int t = 0; t < n_t; t++) {
        const double s = (double)t / n_t;
        double v[3];
        for (int i = 0; i < 3; i++) {
            double d1, d2, a;
            bem_series_eval(&wb->q[BEM_VAR_X + i], s, NULL, &d1, &d2);
            bem_series_eval(&wb->q[BEM_VAR_YAW + i], s, &a, NULL, NULL);
            v[i] = d1 / T;
            acc[i] += d2 / (T * T) / n_t;
            att[i] += a / n_t;
        }
        speed += sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) / n_t;
    }
    bem_lab_to_body(att, acc, out->acc_body);
    out->speed = speed;
    out->freq = 1.0 / T;
    /* Stroke amplitude: the range of phi over the wingbeat on a grid fine
     * enough (1/720 of the period) for the few harmonics of the stroke. */
    for (int w = 0; w < 2; w++) {
        const bem_series *phi = &wb->q[w ? BEM_VAR_PHI_L : BEM_VAR_PHI_R];
        double lo = INFINITY, hi = -INFINITY;
        for (int i = 0; i < 720; i++) {
            double v;
            bem_series_eval(phi, i / 720.0, &v, NULL, NULL);
            lo = fmin(lo, v);
            hi = fmax(hi, v);
        }
        out->amplitude[w] = hi - lo;
    }
}
