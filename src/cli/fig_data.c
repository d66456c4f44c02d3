/* The figures of the data set and of the fit to it (figures.h): measured
 * forces, individuals, kinematics, fitted against measured, a flight
 * sequence, the tip separations, and the covariates they read. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "figures_internal.h"

bem_plot *fig_forces(const cli_study *s)
{
    const bem_dataset *ds = &s->ds;
    const int kin = cli_study_has_kinematics(s);
    double *v;
    bem_plot *p = new_figure(FIG_FORCES, kin ? "Measured force and body acceleration per body axis"
                                             : "Measured force per body axis",
                             kin ? 2 : 1, 3, 3 * ds->n, &v);
    if (!p) return NULL;
    for (size_t i = 0; i < ds->n; i++)
        bem_lab_to_body(ds->sums[i].att_mean, ds->sums[i].fmeas, &v[3 * i]);
    char t[96], xl[96];
    for (int ax = 0; ax < 3; ax++) {
        snprintf(t, sizeof t, "Force, %s", fig_body_axis[ax]);
        snprintf(xl, sizeof xl, "Measured force %s (mN)", fig_body_axis[ax]);
        bem_plot_panel(p, ax, t, xl, "Wingbeats");
        hist_panel(p, ax, "measured force", ds->n, v + ax, 3, BEM_C_BLUE, "mN", 2);
    }
    bem_sampler *sm = kin ? bem_sampler_new(s->mo.opt.n_t) : NULL;
    if (kin && !sm) {
        bem_plot_free(p);
        free(v);
        return NULL;
    }
    if (kin) {
        for (size_t i = 0; i < ds->n; i++) {
            bem_wingbeat_stats w;
            bem_wingbeat_describe(sm, &s->set.wb[i], &w);
            memcpy(&v[3 * i], w.acc_body, sizeof w.acc_body);
        }
        for (int ax = 0; ax < 3; ax++) {
            snprintf(t, sizeof t, "Acceleration, %s", fig_body_axis[ax]);
            snprintf(xl, sizeof xl, "Body acceleration %s (m s^{\xe2\x88\x92" "2})", fig_body_axis[ax]);
            bem_plot_panel(p, 3 + ax, t, xl, "Wingbeats");
            hist_panel(p, 3 + ax, "body acceleration", ds->n, v + ax, 3, BEM_C_GREEN,
                       "m s^{\xe2\x88\x92" "2}", 2);
        }
    }
    bem_sampler_free(sm);
    free(v);
    return p;
}

typedef struct {
    double m, p5, p95;
} indiv;

static int cmp_indiv(const void *a, const void *b)
{
    const double x = ((const indiv *)a)->m, y = ((const indiv *)b)->m;
    return (x > y) - (x < y);
}

/* Percentile q (0..1) of m sorted values, linear between order statistics. */
static double percentile(const double *v, size_t m, double q)
{
    if (m == 0) return (double)NAN;
    const double h = q * (double)(m - 1);
    const size_t i = (size_t)h;
    return i + 1 < m ? v[i] + (h - (double)i) * (v[i + 1] - v[i]) : v[m - 1];
}

bem_plot *fig_individuals(const cli_study *s, const bem_wingbeat *hover)
{
    const bem_dataset *ds = &s->ds;
    if (!cli_study_has_kinematics(s)) return NULL;
    const size_t n = ds->n, ni = ds->n_insect;
    bem_plot *p = bem_plot_new(FIG_INDIVIDUALS, "Wingbeat frequency and stroke amplitude", 2, 2);
    double *v = malloc(2 * n * sizeof *v), *tmp = malloc(n * sizeof *tmp);
    indiv *iv = malloc(ni * sizeof *iv);
    double *x = malloc(4 * ni * sizeof *x);
    bem_sampler *sm = bem_sampler_new(s->mo.opt.n_t);
    if (!p || !v || !tmp || !iv || !x || !sm) {
        bem_plot_free(p);
        p = NULL;
        goto done;
    }
    for (size_t i = 0; i < n; i++) {
        bem_wingbeat_stats w;
        bem_wingbeat_describe(sm, &s->set.wb[i], &w);
        v[2 * i] = w.freq;
        v[2 * i + 1] = 0.5 * (w.amplitude[0] + w.amplitude[1]);
    }
    double ref[2] = {(double)NAN, (double)NAN};
    if (hover) {
        bem_wingbeat_stats w;
        bem_wingbeat_describe(sm, hover, &w);
        ref[0] = w.freq;
        ref[1] = 0.5 * (w.amplitude[0] + w.amplitude[1]);
    }
    static const char *const what[2] = {"Wingbeat frequency (Hz)", "Stroke amplitude (deg)"};
    static const char *const unit[2] = {"Hz", "deg"};
    for (int q = 0; q < 2; q++) {
        bem_plot_panel(p, q, q ? "Stroke amplitude" : "Frequency",
                       what[q], "Wingbeats");
        hist_panel(p, q, "all wingbeats", n, v + q, 2, BEM_C_BLUE, unit[q], 1);
        /* Individuals sorted by their mean, each with the 5-95 % range of
         * its wingbeats (the paper's fig. 4): the spread between
         * individuals against that within. */
        for (size_t k = 0; k < ni; k++) {
            size_t m = 0;
            double sum = 0.0;
            for (size_t i = 0; i < n; i++)
                if ((size_t)ds->insect_id[i] == k && isfinite(v[2 * i + (size_t)q])) {
                    tmp[m++] = v[2 * i + (size_t)q];
                    sum += v[2 * i + (size_t)q];
                }
            qsort(tmp, m, sizeof *tmp, bem_cmp_double);
            iv[k] = (indiv){m ? sum / (double)m : (double)NAN, percentile(tmp, m, 0.05),
                            percentile(tmp, m, 0.95)};
        }
        qsort(iv, ni, sizeof *iv, cmp_indiv);
        for (size_t k = 0; k < ni; k++) {
            x[k] = (double)(k + 1);
            x[ni + k] = iv[k].m;
            x[2 * ni + k] = iv[k].p5;
            x[3 * ni + k] = iv[k].p95;
        }
        bem_plot_panel(p, 2 + q, q ? "Stroke amplitude per individual" : "Frequency per individual",
                       "Individual (sorted by its mean)", what[q]);
        bem_style st = bem_style_of(BEM_C_VERMILLION);
        st.marker = BEM_MARK_CIRCLE;
        bem_plot_errorbars(p, 2 + q, "individual mean, 5\xe2\x80\x93" "95 % range", ni, x, x + ni,
                           x + 2 * ni, x + 3 * ni, &st);
        /* The hovering wingbeat as a legend entry: error bars of every
         * individual cross its line, so a label would cover data. */
        if (isfinite(ref[q])) {
            bem_style sr = bem_style_of(BEM_C_GREY);
            sr.dash = BEM_DASH_DASHED;
            sr.width = 1.4;
            const double hx[2] = {0.5, (double)ni + 0.5}, hy[2] = {ref[q], ref[q]};
            bem_plot_line(p, 2 + q, "hovering wingbeat", 2, hx, hy, &sr);
            bem_plot_ref(p, q, BEM_REF_X, ref[q], NULL, &sr);
        }
    }
done:
    BEM_FREE(v, tmp, iv, x);
    bem_sampler_free(sm);
    return p;
}

bem_plot *fig_fit(const bem_dataset *ds, const bem_fit *m)
{
    const size_t n = ds->n;
    bem_plot *p = bem_plot_new(FIG_FIT, "Fitted against measured force, body axes", 1, 3);
    bem_plot_size(p, 220, 220);
    double *meas = malloc(3 * n * sizeof *meas), *fit = malloc(3 * n * sizeof *fit);
    if (!p || !meas || !fit) {
        bem_plot_free(p);
        p = NULL;
        goto done;
    }
    for (size_t i = 0; i < n; i++) {
        double f[3];
        bem_model_force(&ds->sums[i], m->c_pa, m->c_d0, !m->model.no_added_mass, f);
        bem_lab_to_body(ds->sums[i].att_mean, f, &fit[3 * i]);
        bem_lab_to_body(ds->sums[i].att_mean, ds->sums[i].fmeas, &meas[3 * i]);
    }
    for (int ax = 0; ax < 3; ax++) {
        char t[64], xl[64], yl[64], note[96];
        snprintf(t, sizeof t, "%s", fig_body_axis[ax]);
        snprintf(xl, sizeof xl, "Measured force %s (mN)", fig_body_axis[ax]);
        snprintf(yl, sizeof yl, "Fitted force %s (mN)", fig_body_axis[ax]);
        bem_plot_panel(p, ax, t, xl, yl);
        bem_hist2 h;
        if (bem_hist2_make(n, meas + ax, fit + ax, 3, 0, &h, NULL) == BEM_OK) {
            bem_plot_heatmap(p, ax, "wingbeats", h.nx, h.ny, h.xedges, h.yedges, h.z,
                             "Wingbeats per cell", 1);
            bem_plot_limits(p, ax, h.xedges[0], h.xedges[h.nx], h.yedges[0], h.yedges[h.ny]);
            const bem_line_fit *l = &m->axis[ax];
            if (isfinite(l->slope)) {
                const double xs[2] = {h.xedges[0], h.xedges[h.nx]};
                const double ys[2] = {l->intercept + l->slope * xs[0], l->intercept + l->slope * xs[1]};
                bem_style st = bem_style_of(BEM_C_VERMILLION);
                st.width = 1.8;
                bem_plot_line(p, ax, "least-squares line", 2, xs, ys, &st);
            }
            bem_hist2_free(&h);
        }
        bem_plot_ref(p, ax, BEM_REF_DIAGONAL, 0.0, "1:1", NULL);
        char a[32], b[32];
        snprintf(note, sizeof note, "R\xc2\xb2 = %s %%, slope %s", fig_num(a, 100.0 * m->axis[ax].r2, 1),
                 fig_num(b, m->axis[ax].slope, 2));
        bem_plot_note(p, ax, note);
    }
done:
    free(meas);
    free(fit);
    return p;
}

size_t fig_longest_sequence(const bem_dataset *ds)
{
    size_t *len = calloc(ds->n_seq ? ds->n_seq : 1, sizeof *len), best = 0;
    if (!len) return 0;
    for (size_t i = 0; i < ds->n; i++) len[ds->seq_id[i]]++;
    for (size_t g = 1; g < ds->n_seq; g++)
        if (len[g] > len[best]) best = g;
    free(len);
    return best;
}

bem_plot *fig_sequence(const cli_study *s, const bem_fit *m, const char *seq,
                       size_t *chosen)
{
    const bem_dataset *ds = &s->ds;
    size_t g = fig_longest_sequence(ds);
    if (seq) {
        const long named = bem_dataset_sequence(ds, seq);
        if (named < 0) return NULL;
        g = (size_t)named;
    }
    if (chosen) *chosen = g;
    size_t n = 0;
    for (size_t i = 0; i < ds->n; i++) n += (size_t)ds->seq_id[i] == g;
    const int kin = cli_study_has_kinematics(s);
    char title[256];
    const char *name = NULL;
    for (size_t i = 0; i < ds->n && !name; i++)
        if ((size_t)ds->seq_id[i] == g) name = ds->sequence[i];
    snprintf(title, sizeof title, "Measured and fitted force through sequence %s (%zu wingbeats)",
             name ? name : "?", n);
    bem_plot *p = bem_plot_new(FIG_SEQUENCE, title, 1, 3);
    double *t = malloc(n * sizeof *t), *meas = malloc(3 * n * sizeof *meas),
           *fit = malloc(3 * n * sizeof *fit);
    if (!p || !t || !meas || !fit) {
        bem_plot_free(p);
        p = NULL;
        goto done;
    }
    double clock = 0.0;
    size_t k = 0;
    for (size_t i = 0; i < ds->n; i++) {
        if ((size_t)ds->seq_id[i] != g) continue;
        /* Wingbeats at their mid-times when the periods are known. */
        const double T = kin ? s->set.wb[i].period * 1e3 : 1.0;
        t[k] = kin ? clock + 0.5 * T : (double)ds->wingbeat[i];
        clock += T;
        double f[3];
        bem_model_force(&ds->sums[i], m->c_pa, m->c_d0, !m->model.no_added_mass, f);
        bem_lab_to_body(ds->sums[i].att_mean, f, &fit[3 * k]);
        bem_lab_to_body(ds->sums[i].att_mean, ds->sums[i].fmeas, &meas[3 * k]);
        k++;
    }
    double *col = malloc(2 * n * sizeof *col);
    for (int ax = 0; ax < 3 && col; ax++) {
        char pt[64], yl[64];
        snprintf(pt, sizeof pt, "%s", fig_body_axis[ax]);
        snprintf(yl, sizeof yl, "Force %s (mN)", fig_body_axis[ax]);
        bem_plot_panel(p, ax, pt, kin ? "Time in the sequence (ms)" : "Wingbeat", yl);
        for (size_t i = 0; i < n; i++) {
            col[i] = meas[3 * i + (size_t)ax];
            col[n + i] = fit[3 * i + (size_t)ax];
        }
        /* Long sequences get finer marks, so that the fit stays visible. */
        const int dense = n > 60;
        bem_style sm = bem_style_of(BEM_C_GREY);
        sm.width = dense ? 0.6 : 1.0;
        sm.no_legend = 1;
        bem_plot_line(p, ax, "measured", n, t, col, &sm);
        sm.no_legend = 0;
        sm.size = dense ? 1.8 : 3.2;
        bem_plot_points(p, ax, "measured", n, t, col, &sm);
        bem_style sf = bem_style_of(BEM_C_BLUE);
        sf.width = dense ? 1.8 : 2.2;
        bem_plot_line(p, ax, "fitted model", n, t, col + n, &sf);
    }
    free(col);
done:
    BEM_FREE(t, meas, fit);
    return p;
}

bem_plot *fig_kinematics(const bem_kin_density *d)
{
    const size_t nx = BEM_DENS_PHASE_BINS, ny = BEM_DENS_VALUE_BINS, nr = (size_t)d->n_t + 1;
    double *v;
    bem_plot *p = new_figure(FIG_KINEMATICS, "Right-wing kinematics over the wingbeat, all wingbeats", 2, 2,
                             nx + 1 + ny + 1 + nx * ny + 2 * nr, &v);
    if (!p) return NULL;
    double *xe = v, *ye = xe + nx + 1, *z = ye + ny + 1, *rx = z + nx * ny, *ry = rx + nr;
    for (size_t i = 0; i <= nx; i++) xe[i] = (double)i / (double)nx;
    static const char *const title[BEM_NDENS] = {"Stroke angle \xcf\x86", "Deviation \xce\xb8",
                                                "Root pitch \xcf\x89_{0}", "Angle of attack \xce\xb1 at mid-span"};
    static const char *const ylab[BEM_NDENS] = {"\xcf\x86 (deg)", "\xce\xb8 (deg)", "\xcf\x89_{0} (deg)",
                                               "\xce\xb1 (deg)"};
    for (int q = 0; q < BEM_NDENS; q++) {
        bem_plot_panel(p, q, title[q], "Phase of the wingbeat s (downstroke from 0)", ylab[q]);
        const double w = (d->hi[q] - d->lo[q]) / (double)ny;
        for (size_t j = 0; j <= ny; j++) ye[j] = d->lo[q] + w * (double)j;
        for (size_t j = 0; j < ny; j++)
            for (size_t i = 0; i < nx; i++) z[j * nx + i] = d->count[q][j][i];
        bem_plot_heatmap(p, q, "wingbeat steps", nx, ny, xe, ye, z, "Steps per cell", 1);
        if (d->ref) {
            /* Periodic: the first step again at s = 1. */
            for (size_t t = 0; t < nr; t++) {
                rx[t] = (double)t / (double)d->n_t;
                ry[t] = d->ref[(size_t)q * (size_t)d->n_t + t % (size_t)d->n_t];
            }
            bem_style s = bem_style_of(BEM_C_VERMILLION);
            s.width = 1.8;
            bem_plot_line(p, q, "hovering wingbeat", nr, rx, ry, &s);
        }
        bem_plot_limits(p, q, 0.0, 1.0, ye[0], ye[ny]);
    }
    free(v);
    return p;
}

/* Least-squares line of y on x drawn across the panel with its R^2 noted. */
static void fit_line_panel(bem_plot *p, int k, size_t n, const double *x, const double *y,
                           double x0, double x1, const char *slope_unit)
{
    bem_line_fit l;
    bem_line_fit_compute(n, x, y, 1, &l);
    char note[128], a[32], b[32];
    if (isfinite(l.slope)) {
        const double xs[2] = {x0, x1}, ys[2] = {l.intercept + l.slope * x0, l.intercept + l.slope * x1};
        bem_style st = bem_style_of(BEM_C_VERMILLION);
        st.width = 1.8;
        bem_plot_line(p, k, "least-squares line", 2, xs, ys, &st);
    }
    snprintf(note, sizeof note, "R\xc2\xb2 = %s %%, slope %s %s", fig_num(a, 100.0 * l.r2, 1),
             fig_num(b, l.slope, 3), slope_unit);
    bem_plot_note(p, k, note);
}

bem_plot *fig_tip_separation(const bem_dataset *ds, const bem_fit *m, const double *cov)
{
    const size_t n = ds->n;
    double *v;
    bem_plot *p = new_figure(FIG_TIP_SEPARATION, "Wing-tip separation at the stroke reversals, "
                                                       "and the force against it", 2, 3, 5 * n, &v);
    if (!p) return NULL;
    /* Per wingbeat: the force along -z_b (up in the body: the main
     * aerodynamic force), measured and its residual, and the covariates. */
    double *up = v, *res = v + n, *amp = v + 2 * n, *sd = v + 3 * n, *su = v + 4 * n;
    for (size_t i = 0; i < n; i++) {
        double f[3], meas[3], fit[3];
        bem_model_force(&ds->sums[i], m->c_pa, m->c_d0, !m->model.no_added_mass, f);
        bem_lab_to_body(ds->sums[i].att_mean, f, fit);
        bem_lab_to_body(ds->sums[i].att_mean, ds->sums[i].fmeas, meas);
        up[i] = -meas[2];
        res[i] = -(meas[2] - fit[2]);
        amp[i] = cov[i * BEM_NCOV + BEM_COV_STROKE_AMP];
        sd[i] = cov[i * BEM_NCOV + BEM_COV_TIP_SEP_DOWN];
        su[i] = cov[i * BEM_NCOV + BEM_COV_TIP_SEP_UP];
    }
    const char *sep = "Tip separation (mean chords)";
    bem_plot_panel(p, 0, "Downstroke start (dorsal reversal)", sep, "Wingbeats");
    hist_panel(p, 0, "wingbeats", n, sd, 1, BEM_C_BLUE, "chords", 2);
    bem_plot_panel(p, 1, "Upstroke start (ventral reversal)", sep, "Wingbeats");
    hist_panel(p, 1, "wingbeats", n, su, 1, BEM_C_BLUE, "chords", 2);
    struct {
        int panel;
        const double *x, *y;
        const char *title, *xl, *yl, *unit;
    } sc[4] = {
        {2, sd, res, "Residual against dorsal separation", "Tip separation, downstroke start (mean chords)",
         "Residual \xe2\x88\x92z_{b} force (mN)", "mN/chord"},
        {3, amp, up, "Force against stroke amplitude", "Stroke amplitude (deg)",
         "Measured \xe2\x88\x92z_{b} force (mN)", "mN/deg"},
        {4, sd, up, "Force against dorsal separation", "Tip separation, downstroke start (mean chords)",
         "Measured \xe2\x88\x92z_{b} force (mN)", "mN/chord"},
        {5, su, up, "Force against ventral separation", "Tip separation, upstroke start (mean chords)",
         "Measured \xe2\x88\x92z_{b} force (mN)", "mN/chord"},
    };
    for (int q = 0; q < 4; q++) {
        bem_plot_panel(p, sc[q].panel, sc[q].title, sc[q].xl, sc[q].yl);
        bem_hist2 h;
        if (bem_hist2_make_xy(n, sc[q].x, 1, sc[q].y, 1, 0, &h, NULL) != BEM_OK) continue;
        bem_plot_heatmap(p, sc[q].panel, "wingbeats per cell", h.nx, h.ny, h.xedges, h.yedges, h.z,
                         "Wingbeats per cell", 1);
        /* y left automatic: the note then gets headroom above the cells. */
        bem_plot_limits(p, sc[q].panel, h.xedges[0], h.xedges[h.nx], (double)NAN, (double)NAN);
        fit_line_panel(p, sc[q].panel, n, sc[q].x, sc[q].y, h.xedges[0], h.xedges[h.nx], sc[q].unit);
        bem_hist2_free(&h);
    }
    bem_plot_ref(p, 2, BEM_REF_Y, 0.0, NULL, NULL);
    free(v);
    return p;
}

double *fig_covariates(const cli_study *s, double c_pa, double c_d0, bem_error *err)
{
    const size_t n = s->ds.n;
    double *cov = malloc((n ? n : 1) * BEM_NCOV * sizeof *cov);
    bem_engine *e = cov ? bem_engine_new(&s->mo.opt, &s->shape, err) : NULL;
    bem_covariates *cv = e ? bem_covariates_new(e, bem_wing_shape_mean_chord(&s->shape), err) : NULL;
    bem_status st = cv ? BEM_OK : BEM_ERR_NOMEM;
    if (!cov) bem_error_set(err, BEM_ERR_NOMEM, "covariates: out of memory");
    for (size_t i = 0; i < n && st == BEM_OK; i++)
        st = bem_covariates_eval(cv, &s->set.wb[i], c_pa, c_d0, cov + i * BEM_NCOV, err);
    bem_covariates_free(cv);
    bem_engine_free(e);
    if (st != BEM_OK) {
        free(cov);
        return NULL;
    }
    return cov;
}
