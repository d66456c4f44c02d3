/* The figures of one wingbeat in detail (figures.h): its force history,
 * the spanwise forces (still, as arrows, animated), the polars, the force
 * direction and the angles of attack. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "figures_internal.h"

bem_plot *fig_hover(const bem_hover_step *st, int n_t, double period, double s_up)
{
    const size_t n = (size_t)n_t + 1;
    double *v;
    bem_plot *p = new_figure(FIG_HOVER, "Forces of each wing through the standard hovering wingbeat, "
                                        "body axes (\xc2\xb1 1 s.d.)", 2, 4, 4 * n, &v);
    if (!p) return NULL;
    double *t = v, *y = v + n, *lo = v + 2 * n, *hi = v + 3 * n;
    /* The wingbeat is periodic: the first step is repeated at s = 1 so that
     * the curves span the whole period. */
    for (size_t i = 0; i < n; i++) t[i] = 1e3 * period * (double)i / (double)n_t;
    const char *xl = "Time (ms)";
    for (int w = 0; w < 2; w++) {
        for (int ax = 0; ax < 3; ax++) {
            const int k = 4 * w + ax;
            char title[64], yl[64];
            snprintf(title, sizeof title, "%s, %s", w ? "Left wing" : "Right wing", fig_body_axis[ax]);
            snprintf(yl, sizeof yl, "Force %s (mN)", fig_body_axis[ax]);
            bem_plot_panel(p, k, title, xl, yl);
            for (int part = 0; part < BEM_NPART; part++) {
                for (size_t i = 0; i < n; i++) {
                    const bem_hover_step *h = &st[i % (size_t)n_t];
                    y[i] = h->wing[w][part][ax];
                    lo[i] = y[i] - h->wing_sd[w][part][ax];
                    hi[i] = y[i] + h->wing_sd[w][part][ax];
                }
                /* Thin lines over strong bands: the bands are narrow (the
                 * coefficients are well determined) and must stay visible. */
                bem_style s = bem_style_of(fig_part_colour[part]);
                s.width = part == BEM_PART_TOTAL ? 2.0 : 1.4;
                if (part != BEM_PART_AM) {
                    bem_style b = s;
                    b.no_legend = 1;
                    b.opacity = 0.4;
                    bem_plot_band(p, k, fig_part_name[part], n, t, lo, hi, &b);
                }
                bem_plot_line(p, k, fig_part_name[part], n, t, y, &s);
            }
            bem_plot_ref(p, k, BEM_REF_Y, 0.0, NULL, NULL);
        }
        const int k = 4 * w + 3;
        char title[64];
        snprintf(title, sizeof title, "%s, \xce\xb1 at mid-span", w ? "Left wing" : "Right wing");
        bem_plot_panel(p, k, title, xl, "\xce\xb1 (deg)");
        for (size_t i = 0; i < n; i++) y[i] = st[i % (size_t)n_t].alpha_mid[w];
        bem_style s = bem_style_of(BEM_C_PURPLE);
        bem_plot_line(p, k, "angle of attack", n, t, y, &s);
        bem_plot_limits(p, k, 0.0, 1e3 * period, 0, 90);
        bem_plot_ref(p, k, BEM_REF_Y, 45.0, NULL, NULL);
    }
    for (int k = 0; k < 8; k++) {
        if (k % 4 != 3) bem_plot_limits(p, k, 0.0, 1e3 * period, (double)NAN, (double)NAN);
        bem_plot_ref(p, k, BEM_REF_X, 1e3 * period * s_up, "upstroke", NULL);
    }
    free(v);
    return p;
}

/* The four phases of the spanwise figures, in the order of bem_stroke_phases. */
static const char *const span_phase[4] = {"start of downstroke", "mid-downstroke",
                                          "start of upstroke", "mid-upstroke"};

bem_plot *fig_span(const bem_span_point *const sp[4], int n_e, const double phase[4])
{
    const size_t n = (size_t)n_e;
    double *v;
    bem_plot *p = new_figure(FIG_SPAN, "Spanwise force of the right wing at four phases, "
                                          "along its resultant", 2, 2, (BEM_NPART + 1) * n, &v);
    if (!p) return NULL;
    for (int k = 0; k < 4; k++) {
        char t[96];
        snprintf(t, sizeof t, "%s (s = %.2f)", span_phase[k], phase[k]);
        bem_plot_panel(p, k, t, "Span position r/R", "Along the resultant (mN/mm)");
        /* Components along the direction of the wing's resultant at this
         * instant: unlike magnitudes they add up, lift + drag + added mass =
         * total at every element. */
        double u[3] = {0.0, 0.0, 0.0};
        for (size_t j = 0; j < n; j++)
            for (int i = 0; i < 3; i++) u[i] += sp[k][j].f[BEM_PART_TOTAL][i];
        const double un = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        for (int i = 0; i < 3; i++) u[i] = un > 0.0 ? u[i] / un : (i == 2);
        for (size_t j = 0; j < n; j++) {
            v[j] = sp[k][j].r_hat;
            for (int q = 0; q < BEM_NPART; q++) {
                const double *f = sp[k][j].f[q];
                v[(size_t)(q + 1) * n + j] = f[0] * u[0] + f[1] * u[1] + f[2] * u[2];
            }
        }
        for (int q = 0; q < BEM_NPART; q++) {
            bem_style s = bem_style_of(fig_part_colour[q]);
            if (q == BEM_PART_TOTAL) s.width = 2.6;
            bem_plot_line(p, k, fig_part_name[q], n, v, v + (size_t)(q + 1) * n, &s);
        }
        bem_plot_limits(p, k, 0, 1, (double)NAN, (double)NAN);
        bem_plot_ref(p, k, BEM_REF_Y, 0.0, NULL, NULL);
    }
    free(v);
    return p;
}

bem_plot *fig_polar(const bem_polar_point *pt, const bem_polar_point *pt0, size_t n)
{
    double *v;
    bem_plot *p = new_figure(FIG_POLAR, "Fitted force coefficients (\xc2\xb1 1 s.d.)", 1, 3,
                             7 * n, &v);
    if (!p) return NULL;
    double *a = v, *cl = v + n, *cd = v + 2 * n, *l0 = v + 3 * n, *l1 = v + 4 * n,
           *d0 = v + 5 * n, *d1 = v + 6 * n;
    for (size_t i = 0; i < n; i++) {
        a[i] = pt[i].alpha;
        cl[i] = pt[i].c_l;
        cd[i] = pt[i].c_d;
        l0[i] = cl[i] - pt[i].c_l_sd;
        l1[i] = cl[i] + pt[i].c_l_sd;
        d0[i] = cd[i] - pt[i].c_d_sd;
        d1[i] = cd[i] + pt[i].c_d_sd;
    }
    const char *xl = "Angle of attack \xce\xb1 (deg)";
    bem_plot_panel(p, 0, "Lift coefficient", xl, "C_{L}");
    bem_plot_panel(p, 1, "Drag coefficient", xl, "C_{D}");
    bem_plot_panel(p, 2, "Polar", "C_{D}", "C_{L}");
    bem_style sl = bem_style_of(BEM_C_BLUE), sd = bem_style_of(BEM_C_VERMILLION);
    bem_style bl = sl, bd = sd;
    bl.no_legend = bd.no_legend = 1;
    bem_plot_band(p, 0, "C_{L}", n, a, l0, l1, &bl);
    bem_plot_line(p, 0, "C_{L}", n, a, cl, &sl);
    bem_plot_band(p, 1, "C_{D}", n, a, d0, d1, &bd);
    bem_plot_line(p, 1, "C_{D}", n, a, cd, &sd);
    bem_style sp = bem_style_of(BEM_C_PURPLE);
    bem_plot_line(p, 2, "C_{L} against C_{D}", n, cd, cl, &sp);
    /* The paper's fig. 6a sets beside it the model refitted without the
     * drag offset: a polar through the origin. */
    if (pt0) {
        double *x0 = malloc(2 * n * sizeof *x0);
        if (x0) {
            for (size_t i = 0; i < n; i++) {
                x0[i] = pt0[i].c_d;
                x0[n + i] = pt0[i].c_l;
            }
            bem_style s0 = bem_style_of(BEM_C_GREY);
            s0.dash = BEM_DASH_DASHED;
            bem_plot_line(p, 2, "refitted without C_{D0}", n, x0, x0 + n, &s0);
            free(x0);
        }
    }
    /* Equal scales, so that the angle of a chord from the origin reads as
     * the force direction. */
    bem_plot_equal_aspect(p, 2);
    /* Every 15 degrees along the polar, so that it can be read against alpha. */
    double mx[7], my[7];
    size_t nm = 0;
    for (size_t i = 0; i < n && nm < 7; i++)
        if (fmod(pt[i].alpha + 1e-9, 15.0) < 1e-6) {
            mx[nm] = pt[i].c_d;
            my[nm] = pt[i].c_l;
            nm++;
        }
    sp.size = 3.5;
    bem_plot_points(p, 2, "every 15\xc2\xb0 of \xce\xb1", nm, mx, my, &sp);
    bem_plot_limits(p, 0, 0, 90, (double)NAN, (double)NAN);
    bem_plot_limits(p, 1, 0, 90, (double)NAN, (double)NAN);
    bem_plot_ref(p, 0, BEM_REF_X, 45.0, NULL, NULL);
    bem_plot_ref(p, 1, BEM_REF_X, 45.0, NULL, NULL);
    free(v);
    return p;
}

bem_plot *fig_direction(const bem_polar_point *pt, size_t n, const bem_hover_summary *sum,
                        const bem_alpha_hist *all)
{
    double *v;
    bem_plot *p = new_figure(FIG_DIRECTION, "Force direction and the angles of attack that carry the force", 1, 2,
                             2 * n + 4 * BEM_ALPHA_BINS + 1, &v);
    if (!p) return NULL;
    for (size_t i = 0; i < n; i++) {
        v[i] = pt[i].alpha;
        v[n + i] = pt[i].gamma;
    }
    const char *xl = "Angle of attack \xce\xb1 (deg)";
    bem_plot_panel(p, 0, "Angle of the resultant to the chord", xl, "\xce\xb3 (deg)");
    bem_style s = bem_style_of(BEM_C_PURPLE);
    bem_plot_line(p, 0, "\xce\xb3(\xce\xb1), fitted coefficients", n, v, v + n, &s);
    bem_plot_limits(p, 0, 0, 90, 0, 100);
    bem_plot_ref(p, 0, BEM_REF_Y, 90.0, "normal to the wing", NULL);
    double *e = v + 2 * n, *h = e + BEM_ALPHA_BINS + 1, *hm = h + BEM_ALPHA_BINS,
           *hx = hm + BEM_ALPHA_BINS;
    for (int b = 0; b <= BEM_ALPHA_BINS; b++) e[b] = b;
    for (int b = 0; b < BEM_ALPHA_BINS; b++) {
        h[b] = sum->hist.total > 0 ? 100.0 * sum->hist.weight[b] / sum->hist.total : 0.0;
        hx[b] = b + 0.5;
    }
    bem_plot_panel(p, 1, all ? "Force over \xce\xb1" : "Force over \xce\xb1, hovering wingbeat", xl,
                   "Share of |L + D| per degree (%)");
    char note[128];
    if (all) {
        /* All wingbeats as bars (fig. 12b), the hovering wingbeat over them. */
        for (int b = 0; b < BEM_ALPHA_BINS; b++)
            hm[b] = all->total > 0 ? 100.0 * all->weight[b] / all->total : 0.0;
        bem_style sb = bem_style_of(BEM_C_GREEN);
        bem_plot_bars(p, 1, "all wingbeats", BEM_ALPHA_BINS, e, hm, &sb);
        bem_style sh = bem_style_of(BEM_C_VERMILLION);
        sh.width = 1.6;
        bem_plot_line(p, 1, "hovering wingbeat", BEM_ALPHA_BINS, hx, h, &sh);
        double below;
        int mode;
        bem_alpha_hist_summary(all, &below, &mode);
        snprintf(note, sizeof note, "all: %.0f %% below 45\xc2\xb0, mode %d\xc2\xb0", 100.0 * below, mode);
    } else {
        bem_style sb = bem_style_of(BEM_C_GREEN);
        bem_plot_bars(p, 1, "share of |L + D|", BEM_ALPHA_BINS, e, h, &sb);
        snprintf(note, sizeof note, "%.0f %% below 45\xc2\xb0, mode %d\xc2\xb0", 100.0 * sum->below45,
                 sum->mode_alpha);
    }
    bem_plot_limits(p, 1, 0, 90, (double)NAN, (double)NAN);
    bem_plot_ref(p, 1, BEM_REF_X, 45.0, "45\xc2\xb0", NULL);
    bem_plot_note(p, 1, note);
    free(v);
    return p;
}

bem_plot *fig_span_arrows(const bem_span_point *const sp[4], int n_e, const double phase[4])
{
    const size_t n = (size_t)n_e, m = (n + 1) / 2;
    double *v;
    bem_plot *p = new_figure(FIG_SPAN_ARROWS, "Force per unit span along the right wing, "
                                              "seen from behind (y_{b} sideways, \xe2\x88\x92z_{b} up)", 2, 2,
                             4 * m, &v);
    if (!p) return NULL;
    /* One scale for every panel: the y axis is in force per span, and the
     * arrows are drawn at the pixels per unit of that axis in both
     * directions, so that their lengths read off it. */
    double big = 0.0;
    for (int k = 0; k < 4; k++)
        for (size_t j = 0; j < n; j++)
            for (int q = 0; q < BEM_NPART; q++)
                big = fmax(big, hypot(sp[k][j].f[q][1], sp[k][j].f[q][2]));
    const double ymax = big > 0.0 ? 1.1 * big : 1.0, h = 220.0;
    bem_plot_size(p, 300, h);
    double *x = v, *y = v + m, *u = v + 2 * m, *w = v + 3 * m;
    for (int k = 0; k < 4; k++) {
        char t[96];
        snprintf(t, sizeof t, "%s (s = %.2f)", span_phase[k], phase[k]);
        bem_plot_panel(p, k, t, "Span position r/R", "\xe2\x88\x92z_{b} force per span (mN/mm)");
        const double wx[2] = {sp[k][0].r_hat, sp[k][n - 1].r_hat}, wy[2] = {0.0, 0.0};
        bem_style sw = bem_style_of(BEM_C_GREY);
        sw.width = 3.0;
        bem_plot_line(p, k, "wing", 2, wx, wy, &sw);
        /* Every other element, so that the arrows stay apart. */
        for (int q = 0; q < BEM_NPART; q++) {
            size_t c = 0;
            for (size_t j = 0; j < n; j += 2, c++) {
                x[c] = sp[k][j].r_hat;
                y[c] = 0.0;
                u[c] = sp[k][j].f[q][1];
                w[c] = -sp[k][j].f[q][2];
            }
            bem_style s = bem_style_of(fig_part_colour[q]);
            s.width = q == BEM_PART_TOTAL ? 2.2 : 1.4;
            bem_plot_arrows(p, k, fig_part_name[q], c, x, y, u, w, h / (2.0 * ymax), &s);
        }
        bem_plot_limits(p, k, 0.0, 1.1, -ymax, ymax);
    }
    free(v);
    return p;
}

void fig_alpha_steps_summary(const bem_alpha_hist *a, double *median, double *below45)
{
    double cum = 0.0;
    *median = *below45 = (double)NAN;
    if (!(a->n_steps > 0)) return;
    for (int b = 0; b < BEM_ALPHA_BINS; b++) {
        const double prev = cum;
        cum += a->steps[b];
        if (b == 44) *below45 = cum / a->n_steps;
        if (isnan(*median) && cum >= 0.5 * a->n_steps)
            *median = b + (0.5 * a->n_steps - prev) / a->steps[b]; /* linear within the bin */
    }
}

bem_plot *fig_alpha(const bem_alpha_hist *all, const bem_alpha_hist *hover)
{
    bem_plot *p = bem_plot_new(FIG_ALPHA, "How often the wing meets each angle of attack", 1, 2);
    if (!p) return NULL;
    const char *xl = "Angle of attack \xce\xb1 (deg)";
    bem_plot_panel(p, 0, "Share of the wing's element-steps", xl, "Share per degree (%)");
    bem_plot_panel(p, 1, "Cumulative share", xl, "Share below \xce\xb1 (%)");
    double e[BEM_ALPHA_BINS + 1], x[BEM_ALPHA_BINS + 1], h[BEM_ALPHA_BINS], c[BEM_ALPHA_BINS + 1];
    for (int b = 0; b <= BEM_ALPHA_BINS; b++) e[b] = b;
    for (int b = 0; b < BEM_ALPHA_BINS; b++) x[b] = b + 0.5;
    char med[160] = "median \xce\xb1:", below[160] = "below 45\xc2\xb0:";
    const bem_alpha_hist *src[2] = {all, hover};
    static const char *const name[2] = {"all wingbeats", "hovering wingbeat"};
    for (int k = 0; k < 2; k++) {
        const bem_alpha_hist *a = src[k];
        if (!a || !(a->n_steps > 0)) continue;
        double cum = 0.0, median, below45;
        c[0] = 0.0;
        for (int b = 0; b < BEM_ALPHA_BINS; b++) {
            h[b] = 100.0 * a->steps[b] / a->n_steps;
            cum += a->steps[b];
            c[b + 1] = 100.0 * cum / a->n_steps;
        }
        fig_alpha_steps_summary(a, &median, &below45);
        /* All wingbeats as bars, the hovering wingbeat as a line over them
         * (as in fig. 12b); the cumulative curves for both. */
        bem_style sb = bem_style_of(k ? BEM_C_VERMILLION : BEM_C_GREEN);
        if (k == 0 || !all) bem_plot_bars(p, 0, name[k], BEM_ALPHA_BINS, e, h, &sb);
        else {
            sb.width = 1.6;
            bem_plot_line(p, 0, name[k], BEM_ALPHA_BINS, x, h, &sb);
        }
        bem_style sc = bem_style_of(k ? BEM_C_VERMILLION : BEM_C_GREEN);
        sc.width = k ? 1.6 : 2.2;
        bem_plot_line(p, 1, name[k], BEM_ALPHA_BINS + 1, e, c, &sc);
        snprintf(med + strlen(med), sizeof med - strlen(med), " %s %.0f\xc2\xb0", k ? "hover" : "all",
                 median);
        snprintf(below + strlen(below), sizeof below - strlen(below), " %s %.0f %%",
                 k ? "hover" : "all", 100.0 * below45);
    }
    for (int i = 0; i < 2; i++) {
        bem_plot_limits(p, i, 0, 90, i ? 0.0 : (double)NAN, i ? 100.0 : (double)NAN);
        bem_plot_ref(p, i, BEM_REF_X, 45.0, NULL, NULL);
    }
    bem_plot_ref(p, 1, BEM_REF_Y, 50.0, NULL, NULL);
    bem_plot_size(p, 330, 190);
    bem_plot_note(p, 0, below);
    bem_plot_note(p, 1, med);
    return p;
}

bem_plot *fig_span_animation(const bem_span_point *sp, int frames, int n_e, const double *phase,
                             const bem_hover_step *st, int n_t, double period)
{
    const size_t n = (size_t)n_e, m = (n + 1) / 2, nf = (size_t)frames, nh = (size_t)n_t + 1;
    double *v;
    bem_plot *p = new_figure(FIG_SPAN_ANIMATION, "Force per unit span along the right wing "
                                                       "through the hovering wingbeat (animated)",
                                   1, 2, 4 * m + 3 * nh, &v);
    if (!p) return NULL;
    bem_plot_animate(p, frames, 0.1 * frames);
    /* One scale over every frame, as in the static arrows (fig. 11), so that
     * lengths compare between instants and read off the y axis. */
    double big = 0.0;
    for (size_t k = 0; k < nf * n; k++)
        for (int q = 0; q < BEM_NPART; q++) big = fmax(big, hypot(sp[k].f[q][1], sp[k].f[q][2]));
    const double ymax = big > 0.0 ? 1.1 * big : 1.0, h = 220.0;
    bem_plot_size(p, 300, h);
    bem_plot_panel(p, 0, "Seen from behind (y_{b} sideways, \xe2\x88\x92z_{b} up)", "Span position r/R",
                   "\xe2\x88\x92z_{b} force per span (mN/mm)");
    const double wx[2] = {sp[0].r_hat, sp[n - 1].r_hat}, wy[2] = {0.0, 0.0};
    bem_style sw = bem_style_of(BEM_C_GREY);
    sw.width = 3.0;
    bem_plot_line(p, 0, "wing", 2, wx, wy, &sw);
    double *x = v, *y = v + m, *u = v + 2 * m, *w = v + 3 * m;
    for (size_t f = 0; f < nf; f++)
        for (int q = 0; q < BEM_NPART; q++) {
            size_t c = 0;
            for (size_t j = 0; j < n; j += 2, c++) {
                const bem_span_point *e = &sp[f * n + j];
                x[c] = e->r_hat;
                y[c] = 0.0;
                u[c] = e->f[q][1];
                w[c] = -e->f[q][2];
            }
            bem_style s = bem_style_of(fig_part_colour[q]);
            s.width = q == BEM_PART_TOTAL ? 2.2 : 1.4;
            s.frame = (int)f + 1;
            bem_plot_arrows(p, 0, fig_part_name[q], c, x, y, u, w, h / (2.0 * ymax), &s);
        }
    bem_plot_limits(p, 0, 0.0, 1.1, -ymax, ymax);
    /* Where in the wingbeat each frame is: the right wing's total force
     * through the wingbeat, and a marker at the frame's instant. */
    double *t = v + 4 * m, *fy = t + nh, *fz = fy + nh;
    for (size_t i = 0; i < nh; i++) {
        const bem_hover_step *e = &st[i % (size_t)n_t];
        t[i] = 1e3 * period * (double)i / (double)n_t;
        fy[i] = e->wing[0][BEM_PART_TOTAL][1];
        fz[i] = -e->wing[0][BEM_PART_TOTAL][2];
    }
    bem_plot_panel(p, 1, "Right wing's total force", "Time (ms)", "Force (mN)");
    bem_style sz = bem_style_of(BEM_C_BLUE), sy = bem_style_of(BEM_C_SKY);
    sy.dash = BEM_DASH_DASHED;
    bem_plot_line(p, 1, "\xe2\x88\x92z_{b} force of the wing", nh, t, fz, &sz);
    bem_plot_line(p, 1, "y_{b} force of the wing", nh, t, fy, &sy);
    for (size_t f = 0; f < nf; f++) {
        /* The histories are at the N_t steps: linear between them, periodic. */
        const double a = phase[f] * n_t;
        const size_t i0 = (size_t)floor(a) % (size_t)n_t, i1 = (i0 + 1) % (size_t)n_t;
        const double r = a - floor(a);
        const double mt = 1e3 * period * phase[f];
        const double mz[2] = {-((1 - r) * st[i0].wing[0][BEM_PART_TOTAL][2] +
                                r * st[i1].wing[0][BEM_PART_TOTAL][2]),
                              (1 - r) * st[i0].wing[0][BEM_PART_TOTAL][1] +
                                  r * st[i1].wing[0][BEM_PART_TOTAL][1]};
        const double mx[2] = {mt, mt};
        bem_style sm = bem_style_of(BEM_C_PURPLE);
        sm.size = 4.5;
        sm.frame = (int)f + 1;
        bem_plot_points(p, 1, "instant shown", 2, mx, mz, &sm);
    }
    bem_plot_limits(p, 1, 0.0, 1e3 * period, (double)NAN, (double)NAN);
    bem_plot_ref(p, 1, BEM_REF_Y, 0.0, NULL, NULL);
    free(v);
    return p;
}
