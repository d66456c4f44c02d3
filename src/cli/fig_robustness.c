/* The figures of what the fit depends on (figures.h): subsamples,
 * ablations and their draws, the chord scan, the discretisation. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "figures_internal.h"

bem_plot *fig_subsample(const bem_subsample_result *r, const bem_fit *m)
{
    const int p2 = r->p;
    char title[160];
    snprintf(title, sizeof title,
             "Coefficients over %ld subsamples of %zu of the %zu flight sequences", r->draws, r->k,
             r->n_groups);
    bem_plot *p = bem_plot_new(FIG_SUBSAMPLE, title, 1, p2);
    if (!p) return NULL;
    static const char *const coef[2] = {"C_{Pa}", "C_{D0}"};
    static const char *const label[2] = {"C_{Pa} (pressure coefficient)", "C_{D0} (drag offset)"};
    const double full[2] = {m->c_pa, m->c_d0};
    for (int j = 0; j < p2; j++) {
        char name[64];
        snprintf(name, sizeof name, "%s over the subsamples", coef[j]);
        bem_plot_panel(p, j, coef[j], label[j], "Subsamples");
        hist_panel(p, j, name, (size_t)r->draws, r->draw + j, (size_t)p2,
                   j ? BEM_C_ORANGE : BEM_C_BLUE, "", 3);
        bem_plot_ref(p, j, BEM_REF_X, full[j], "all data", NULL);
    }
    return p;
}

bem_plot *fig_ablation(const bem_ablation_row rows[BEM_ABL_COUNT])
{
    bem_plot *p = bem_plot_new(FIG_ABLATION, "Error of the model and its ablations (table 1)", 1, 1);
    if (!p) return NULL;
    const char *cat[BEM_ABL_COUNT];
    char lab[BEM_ABL_COUNT][64];
    const char *labp[BEM_ABL_COUNT];
    double v[BEM_ABL_COUNT];
    for (int k = 0; k < BEM_ABL_COUNT; k++) {
        cat[k] = bem_ablation_name((bem_ablation)k);
        v[k] = rows[k].available ? rows[k].mse : (double)NAN;
        if (!rows[k].available) snprintf(lab[k], sizeof lab[k], "needs kinematics");
        else if (k == BEM_ABL_FULL) snprintf(lab[k], sizeof lab[k], "%.4f", rows[k].mse);
        else snprintf(lab[k], sizeof lab[k], "%.4f (%+.1f %%)", rows[k].mse,
                      fabs(rows[k].mse_change_pct) < 0.05 ? 0.0 : rows[k].mse_change_pct);
        labp[k] = lab[k];
    }
    bem_plot_left_margin(p, 200);
    bem_plot_size(p, 400, 200);
    bem_plot_panel(p, 0, NULL, "Mean squared error (mN\xc2\xb2)", NULL);
    bem_style st = bem_style_of(BEM_C_SKY);
    st.no_legend = 1;
    bem_plot_hbars(p, 0, "MSE", BEM_ABL_COUNT, cat, v, labp, &st);
    /* Room for the value labels right of the longest bar. */
    double hi = 0.0;
    for (int k = 0; k < BEM_ABL_COUNT; k++)
        if (isfinite(v[k])) hi = fmax(hi, v[k]);
    bem_plot_limits(p, 0, 0.0, hi > 0 ? 1.5 * hi : 1.0, (double)NAN, (double)NAN);
    if (rows[BEM_ABL_FULL].available)
        bem_plot_ref(p, 0, BEM_REF_X, rows[BEM_ABL_FULL].mse, NULL, NULL);
    return p;
}

bem_plot *fig_chordscan(const bem_chordscan_result *r)
{
    const size_t n = r->n;
    double *v;
    bem_plot *p = new_figure(FIG_CHORDSCAN, "Chordwise position of the quasi-steady reference point", 1, 3,
                             9 * n, &v);
    if (!p) return NULL;
    double *x = v, *a = v + n, *b = v + 2 * n, *c = v + 3 * n, *d = v + 4 * n, *e = v + 5 * n,
           *m1 = v + 6 * n, *m2 = v + 7 * n, *m3 = v + 8 * n;
    for (size_t i = 0; i < n; i++) {
        const bem_chord_point *q = &r->pt[i];
        x[i] = 100.0 * q->f;
        a[i] = q->c_pa;
        b[i] = q->c_pa_c;
        c[i] = q->c_pa_1;
        d[i] = q->c_d0;
        e[i] = q->c_d0_c;
        m1[i] = q->mse;
        m2[i] = q->mse_c;
        m3[i] = q->mse_1;
    }
    const char *xl = "Reference point (% chord from the LE)";
    bem_plot_panel(p, 0, "Pressure coefficient", xl, "C_{Pa}");
    bem_plot_panel(p, 1, "Drag offset", xl, "C_{D0}");
    bem_plot_panel(p, 2, "Error", xl, "MSE (mN\xc2\xb2)");
    bem_style s1 = bem_style_of(BEM_C_BLUE), s2 = bem_style_of(BEM_C_ORANGE),
              s3 = bem_style_of(BEM_C_VERMILLION);
    s2.dash = BEM_DASH_DASHED;
    s2.width = 2.4;
    const char *n1 = "C_{Pa}, C_{D0} free", *n2 = "C_{D0} \xe2\x89\xa5 0", *n3 = "no drag offset";
    bem_plot_line(p, 0, n1, n, x, a, &s1);
    bem_plot_line(p, 0, n2, n, x, b, &s2);
    bem_plot_line(p, 0, n3, n, x, c, &s3);
    bem_plot_line(p, 1, n1, n, x, d, &s1);
    bem_plot_line(p, 1, n2, n, x, e, &s2);
    bem_plot_line(p, 2, n1, n, x, m1, &s1);
    bem_plot_line(p, 2, n2, n, x, m2, &s2);
    bem_plot_line(p, 2, n3, n, x, m3, &s3);
    bem_plot_limits(p, 0, 0, 100, (double)NAN, (double)NAN);
    bem_plot_limits(p, 1, 0, 100, (double)NAN, (double)NAN);
    bem_plot_limits(p, 2, 0, 100, (double)NAN, (double)NAN);
    bem_plot_ref(p, 1, BEM_REF_Y, 0.0, NULL, NULL);
    char lab[64];
    snprintf(lab, sizeof lab, "optimum %.1f %%", 100.0 * r->opt.f);
    for (int k = 0; k < 3; k++) bem_plot_ref(p, k, BEM_REF_X, 100.0 * r->opt.f, k == 2 ? lab : NULL, NULL);
    free(v);
    return p;
}

bem_plot *fig_convergence(const bem_conv_point *el, size_t n_el, const bem_conv_point *st,
                          size_t n_st)
{
    double *v;
    bem_plot *p = new_figure(FIG_CONVERGENCE, "Discretisation: mean |F| of the hovering wingbeat", 1, 2,
                             2 * (n_el + n_st), &v);
    if (!p) return NULL;
    for (size_t i = 0; i < n_el; i++) {
        v[i] = el[i].n;
        v[n_el + i] = el[i].mean_abs_f;
    }
    double *w = v + 2 * n_el;
    for (size_t i = 0; i < n_st; i++) {
        w[i] = st[i].n;
        w[n_st + i] = st[i].mean_abs_f;
    }
    bem_plot_panel(p, 0, "Spanwise resolution", "Blade elements per wing", "Mean |F| (mN)");
    bem_plot_panel(p, 1, "Temporal resolution", "Time steps per wingbeat", "Mean |F| (mN)");
    bem_plot_log(p, 0, 1, 0);
    bem_plot_log(p, 1, 1, 0);
    bem_style s = bem_style_of(BEM_C_BLUE);
    s.marker = BEM_MARK_CIRCLE;
    s.size = 3.5;
    bem_plot_line(p, 0, "mean |F|", n_el, v, v + n_el, &s);
    bem_plot_points(p, 0, "mean |F|", n_el, v, v + n_el, &s);
    bem_plot_line(p, 1, "mean |F|", n_st, w, w + n_st, &s);
    bem_plot_points(p, 1, "mean |F|", n_st, w, w + n_st, &s);
    bem_plot_ref(p, 0, BEM_REF_X, BEM_DEFAULT_ELEMENTS, "default", NULL);
    bem_plot_ref(p, 1, BEM_REF_X, BEM_DEFAULT_STEPS, "default", NULL);
    char note[96];
    if (n_el) {
        snprintf(note, sizeof note, "%+.2f %% from %d to %d elements", el[n_el - 1].change_pct,
                 BEM_DEFAULT_ELEMENTS, el[n_el - 1].n);
        bem_plot_note(p, 0, note);
    }
    if (n_st) {
        snprintf(note, sizeof note, "%+.3f %% from %d to %d steps", st[n_st - 1].change_pct,
                 BEM_DEFAULT_STEPS, st[n_st - 1].n);
        bem_plot_note(p, 1, note);
    }
    free(v);
    return p;
}

bem_plot *fig_ablation_draws(const bem_ablation_row rows[BEM_ABL_COUNT])
{
    int n = 0, have[BEM_ABL_COUNT];
    for (int k = 0; k < BEM_ABL_COUNT; k++)
        if (rows[k].available && rows[k].n_draw > 1) have[n++] = k;
    if (n == 0) return NULL;
    bem_plot *p = bem_plot_new(FIG_ABLATION_DRAWS, "Coefficients over the subsamples, "
                                                   "the model and its ablations", n, 2);
    if (!p) return NULL;
    bem_plot_size(p, 300, 110);
    /* One scale per coefficient down the column, so that the shift of a
     * distribution between ablations reads as a shift on the page: the
     * widest of the rows' 0.5-99.5 % ranges. */
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (int i = 0; i < n; i++)
        for (int j = 0; j < 2; j++) {
            const bem_ablation_row *r = &rows[have[i]];
            bem_hist h;
            if (isnan(r->draw[j]) ||
                bem_hist_make((size_t)r->n_draw, r->draw + j, 2, (double)NAN, (double)NAN, 0, &h,
                              NULL) != BEM_OK)
                continue;
            lo[j] = fmin(lo[j], h.edges[0]);
            hi[j] = fmax(hi[j], h.edges[h.n]);
            bem_hist_free(&h);
        }
    static const char *const coef[2] = {"C_{Pa}", "C_{D0}"};
    static const char *const label[2] = {"C_{Pa} (pressure coefficient)", "C_{D0} (drag offset)"};
    for (int i = 0; i < n; i++) {
        const bem_ablation_row *r = &rows[have[i]];
        const double full[2] = {r->c_pa, r->c_d0};
        for (int j = 0; j < 2; j++) {
            const int k = 2 * i + j;
            char t[128], name[64];
            snprintf(t, sizeof t, "%s: %s", bem_ablation_name(r->kind), coef[j]);
            snprintf(name, sizeof name, "%s over the subsamples", coef[j]);
            bem_plot_panel(p, k, t, i == n - 1 ? label[j] : "", "Subsamples");
            /* A margin, so that a spike at a bound (C_D0 = 0) stands clear of the axis. */
            const double pad = 0.03 * (hi[j] - lo[j]), x0 = lo[j] - pad, x1 = hi[j] + pad;
            if (isfinite(lo[j])) bem_plot_limits(p, k, x0, x1, (double)NAN, (double)NAN);
            if (isnan(r->draw[j])) {
                bem_plot_limits(p, k, x0, x1, 0.0, 1.0);
                bem_plot_note(p, k, "not in this model (C_{D0} = 0)");
                continue;
            }
            hist_panel_range(p, k, name, (size_t)r->n_draw, r->draw + j, 2, lo[j], hi[j],
                             j ? BEM_C_ORANGE : BEM_C_BLUE, "", 3);
            bem_style sr = bem_style_of(BEM_C_GREY);
            sr.dash = BEM_DASH_DASHED;
            bem_plot_ref(p, k, BEM_REF_X, full[j], NULL, &sr);
        }
    }
    return p;
}
