/* The pieces every family of figures shares (figures_internal.h): numbers
 * as the figures print them, histogram panels, a new figure with scratch. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "figures_internal.h"

const char *const fig_body_axis[3] = {"x_{b}", "y_{b}", "z_{b}"};
const char *const fig_part_name[BEM_NPART] = {"lift", "drag", "added mass", "total"};
const int fig_part_colour[BEM_NPART] = {BEM_C_BLUE, BEM_C_VERMILLION, BEM_C_GREEN, BEM_C_GREY};

const char *fig_num(char buf[32], double v, int prec)
{
    char t[24];
    if (!isfinite(v)) {
        snprintf(buf, 32, "\xe2\x80\x93");
        return buf;
    }
    snprintf(t, sizeof t, "%.*f", prec, v);
    if (t[0] == '-' && strspn(t + 1, "0.") == strlen(t + 1)) snprintf(buf, 32, "%s", t + 1);
    else if (t[0] == '-') snprintf(buf, 32, "\xe2\x88\x92%s", t + 1);
    else snprintf(buf, 32, "%s", t);
    return buf;
}

static void mean_sd(size_t n, const double *x, size_t stride, double *m, double *sd)
{
    double s = 0.0, ss = 0.0;
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        const double v = x[i * stride];
        if (!isfinite(v)) continue;
        s += v;
        k++;
    }
    *m = k ? s / (double)k : (double)NAN;
    for (size_t i = 0; i < n; i++) {
        const double v = x[i * stride];
        if (isfinite(v)) ss += (v - *m) * (v - *m);
    }
    *sd = k > 1 ? sqrt(ss / (double)(k - 1)) : (double)NAN;
}

void hist_panel_range(bem_plot *p, int i, const char *name, size_t n, const double *x,
                      size_t stride, double lo, double hi, int colour, const char *unit, int prec)
{
    bem_hist h;
    if (bem_hist_make(n, x, stride, lo, hi, 0, &h, NULL) != BEM_OK) return;
    bem_style st = bem_style_of(colour);
    bem_plot_bars(p, i, name, h.n, h.edges, h.count, &st);
    double m, sd;
    mean_sd(n, x, stride, &m, &sd);
    char note[160], a[32], b[32];
    snprintf(note, sizeof note, "%s \xc2\xb1 %s %s", fig_num(a, m, prec), fig_num(b, sd, prec), unit);
    if (h.outside)
        snprintf(note + strlen(note), sizeof note - strlen(note), "; %zu beyond the axis",
                 h.outside);
    bem_plot_note(p, i, note);
    bem_hist_free(&h);
}

bem_plot *new_figure(const char *id, const char *title, int rows, int cols, size_t n, double **v)
{
    bem_plot *p = bem_plot_new(id, title, rows, cols);
    *v = malloc(n * sizeof **v);
    if (!p || !*v) {
        free(*v);
        *v = NULL;
        bem_plot_free(p);
        return NULL;
    }
    return p;
}

void hist_panel(bem_plot *p, int i, const char *name, size_t n, const double *x, size_t stride,
                int colour, const char *unit, int prec)
{
    hist_panel_range(p, i, name, n, x, stride, (double)NAN, (double)NAN, colour, unit, prec);
}
