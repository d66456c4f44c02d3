/* The report's figure of the shape families' profiles (docs/diagnose.md
 * "Shapes"): per family, the error drop over its grid on the base model, so
 * that the reader sees how sharp the best shape is and where it lies. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fig_profile.h"

/* The grid axis of family fa: its single parameter; for several, the one
 * that varies fastest (param 0 for user terms, the window length x for the
 * clap-and-fling family, whose lines are the envelope and decay). */
static int axis_param(const bem_family *fa)
{
    return !strcmp(fa->name, "clapfling~") ? 1 : 0;
}

/* Members g of fa that share every parameter but the axis with member g0. */
static int same_line(const bem_family *fa, int ax, int g0, int g)
{
    for (int k = 0; k < fa->n_params; k++)
        if (k != ax && fa->param[g][k] != fa->param[g0][k]) return 0;
    return 1;
}

bem_plot *fig_profiles(const cli_diagnosis *dg)
{
    const bem_profile_spec *ps = &dg->prof;
    int nf = 0;
    for (int f = 0; f < ps->n_families; f++) nf += dg->sw.profile[0][f].n > 0;
    if (!nf) return NULL;
    const int cols = nf < 3 ? nf : 3, rows = (nf + cols - 1) / cols;
    bem_plot *p = bem_plot_new("diagnose-profiles", "Shapes: each family over its grid", rows, cols);
    if (!p) return NULL;
    int panel = 0;
    for (int f = 0; f < ps->n_families; f++) {
        const bem_family *fa = &ps->fam[f];
        const bem_profile_curve *pc = &dg->sw.profile[0][f];
        if (!pc->n) continue;
        const int ax = fa->n_params > 1 ? axis_param(fa) : 0;
        char xl[64];
        snprintf(xl, sizeof xl, "%s", fa->param_name[ax]);
        bem_plot_panel(p, panel, fa->name, xl, "MSE drop (%)");
        /* One line per combination of the other parameters, in grid order. */
        unsigned char done[BEM_FAMILY_MAX] = {0};
        int colour = 0;
        for (int g0 = 0; g0 < pc->n; g0++) {
            if (done[g0]) continue;
            double x[BEM_FAMILY_MAX], y[BEM_FAMILY_MAX], cv[BEM_FAMILY_MAX];
            size_t m = 0;
            for (int g = g0; g < pc->n; g++)
                if (!done[g] && same_line(fa, ax, g0, g)) {
                    done[g] = 1;
                    if (isnan(pc->mse_drop_pct[g])) continue; /* a member the model holds */
                    x[m] = fa->param[g][ax], y[m] = pc->mse_drop_pct[g], cv[m] = pc->cv_gain_pct[g];
                    m++;
                }
            char name[96] = "in-sample";
            size_t len = 0;
            for (int k = 0; k < fa->n_params && fa->n_params > 1; k++) {
                if (k == ax) continue;
                const double v = fa->param[g0][k];
                len += (size_t)snprintf(name + len, sizeof name - len, "%s%s=", len ? ", " : "", fa->param_name[k]);
                if (!strcmp(fa->param_name[k], "envelope"))
                    snprintf(name + len, sizeof name - len, "%s", v == 0.0 ? "exp" : "window");
                else
                    snprintf(name + len, sizeof name - len, "%g", v);
                len = strlen(name);
            }
            bem_style s = bem_style_of(colour++ % BEM_NCOLOURS);
            s.marker = BEM_MARK_CIRCLE;
            bem_plot_line(p, panel, name, m, x, y, &s);
            if (fa->n_params == 1) { /* the member's own CV gain, optimistic at the optimum */
                bem_style c = bem_style_of(BEM_C_ORANGE);
                c.dash = BEM_DASH_DASHED;
                bem_plot_line(p, panel, "CV gain (member alone)", m, x, cv, &c);
            }
        }
        bem_style best = bem_style_of(BEM_C_GREY);
        best.dash = BEM_DASH_DOTTED;
        char label[64];
        snprintf(label, sizeof label, "best %g", fa->param[pc->best][ax]);
        bem_plot_ref(p, panel, BEM_REF_X, fa->param[pc->best][ax], label, &best);
        bem_style zero = bem_style_of(BEM_C_GREY);
        zero.no_legend = 1;
        bem_plot_ref(p, panel, BEM_REF_Y, 0.0, NULL, &zero);
        panel++;
    }
    return p;
}
