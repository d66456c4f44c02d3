#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/engine/blade.h"
#include "bemfit/fit/design.h"
#include "bemfit/fit/model.h"
#include "bemfit/io/dataset.h"

void bem_model_force(const bem_sums *s, double c_pa, double c_d0, int with_added_mass,
                     double f[3])
{
    for (int ax = 0; ax < 3; ax++) {
        f[ax] = c_pa * (s->pa[0][ax] + s->pa[1][ax]) + c_d0 * (s->d0[0][ax] + s->d0[1][ax]);
        if (with_added_mass) f[ax] += s->am[0][ax] + s->am[1][ax];
    }
}

bem_status bem_model_fit_run(const bem_dataset *ds, const bem_model_spec *spec,
                             bem_model_fit *out, bem_error *err)
{
    /* The base model is the design fit without terms: one fitting path for
     * every model bemfit knows. */
    memset(out, 0, sizeof *out);
    bem_design d;
    double *terms = NULL;
    bem_status st = bem_design_from_dataset(ds, 0, NULL, &d, &terms, err);
    if (st != BEM_OK) return st;
    bem_design_model m = {.spec = *spec};
    bem_design_fit f;
    st = bem_design_fit_model(&d, &m, NULL, &f, err);
    free(terms);
    if (st != BEM_OK) return st;
    out->spec = *spec;
    out->n = ds->n;
    out->n_seq = ds->n_seq;
    out->n_insect = ds->n_insect;
    out->fit = f.fit;
    out->c_pa = f.coef_pa;
    out->c_d0 = f.coef_d0;
    out->c_d0_constrained = !spec->no_drag_offset && f.fit.clamped[BEM_COEF_D0];
    memcpy(out->axis, f.axis, sizeof out->axis);
    return BEM_OK;
}

double bem_coef_sd(const double cov[4], double g_pa, double g_d0)
{
    if (!cov) return 0.0;
    const double v = g_pa * g_pa * cov[0] + 2.0 * g_pa * g_d0 * cov[1] + g_d0 * g_d0 * cov[3];
    return v > 0.0 ? sqrt(v) : 0.0;
}
