/* One wingbeat in detail: time histories with bands (fig. 10) and spanwise
 * distributions (fig. 11) (hover.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/hover.h"
#include "bemfit/core/array.h"
#include "bemfit/fit/model.h"
#include "bemfit/core/constants.h"
#include "bemfit/core/vecmath.h"


bem_status bem_hover_run(bem_engine *e, const bem_wingbeat *wb, double c_pa, double c_d0,
                         const double cov[4], bem_hover_step *steps, bem_hover_summary *sum,
                         bem_error *err)
{
    const int n_t = bem_engine_options(e)->n_t;
    /* Forces are linear in the coefficients (MODEL.md §6): histories at
     * (1, 0) give l_P, d_P and sigma_A, at (0, 1) sigma_D0 (as "drag"), in
     * body axes and in lab axes (for the vertical); one more at the fitted
     * coefficients gives the alpha distribution, weighted by |L + D|. */
    bem_history_step *h = malloc(5 * (size_t)n_t * sizeof *h);
    if (!h) return bem_error_set(err, BEM_ERR_NOMEM, "hover: out of memory for %d steps", n_t);
    bem_history_step *hist[2][2] = {{h, h + n_t}, {h + 2 * n_t, h + 3 * n_t}}, *fit = h + 4 * n_t;
    bem_status st = BEM_OK;
    for (int unit = 0; unit < 2 && st == BEM_OK; unit++)
        for (int lab = 0; lab < 2 && st == BEM_OK; lab++)
            st = bem_engine_history(e, wb, unit == 0, unit == 1, !lab, hist[unit][lab], NULL,
                                    err);
    if (st == BEM_OK) st = bem_engine_history(e, wb, c_pa, c_d0, 0, fit, &sum->hist, err);
    if (st != BEM_OK) {
        free(h);
        return st;
    }
    memset(sum->vert, 0, sizeof sum->vert);
    sum->mean_abs_f = 0.0;
    for (int t = 0; t < n_t; t++) {
        bem_hover_step *o = &steps[t];
        o->s = fit[t].s;
        o->t = fit[t].t;
        o->alpha_mid[0] = fit[t].alpha_mid[0];
        o->alpha_mid[1] = fit[t].alpha_mid[1];
        for (int c = 0; c < BEM_NCOMP; c++) {
            const int lab = c == BEM_COMP_VERT, ax = lab ? 2 : c;
            const bem_history_step *p = &hist[0][lab][t], *d = &hist[1][lab][t];
            double l = 0.0, dp = 0.0, a = 0.0, d0 = 0.0;
            for (int w = 0; w < 2; w++) {
                l += p->lift[w][ax];
                dp += p->drag[w][ax];
                a += p->am[w][ax];
                d0 += d->drag[w][ax];
            }
            o->f[BEM_PART_LIFT][c] = c_pa * l;
            o->f[BEM_PART_DRAG][c] = c_pa * dp + c_d0 * d0;
            o->f[BEM_PART_AM][c] = a;
            o->f[BEM_PART_TOTAL][c] = c_pa * (l + dp) + c_d0 * d0 + a;
            o->sd[BEM_PART_LIFT][c] = bem_coef_sd(cov, l, 0.0);
            o->sd[BEM_PART_DRAG][c] = bem_coef_sd(cov, dp, d0);
            o->sd[BEM_PART_AM][c] = 0.0;
            o->sd[BEM_PART_TOTAL][c] = bem_coef_sd(cov, l + dp, d0);
        }
        /* Each wing alone in body axes: y_b cancels between the wings of a
         * symmetric wingbeat, so only a single wing shows it (fig. 10). */
        for (int w = 0; w < 2; w++)
            for (int ax = 0; ax < 3; ax++) {
                const bem_history_step *p = &hist[0][0][t], *d = &hist[1][0][t];
                const double l = p->lift[w][ax], dp = p->drag[w][ax], d0 = d->drag[w][ax];
                o->wing[w][BEM_PART_LIFT][ax] = c_pa * l;
                o->wing[w][BEM_PART_DRAG][ax] = c_pa * dp + c_d0 * d0;
                o->wing[w][BEM_PART_AM][ax] = p->am[w][ax];
                o->wing[w][BEM_PART_TOTAL][ax] = c_pa * (l + dp) + c_d0 * d0 + p->am[w][ax];
                o->wing_sd[w][BEM_PART_LIFT][ax] = bem_coef_sd(cov, l, 0.0);
                o->wing_sd[w][BEM_PART_DRAG][ax] = bem_coef_sd(cov, dp, d0);
                o->wing_sd[w][BEM_PART_AM][ax] = 0.0;
                o->wing_sd[w][BEM_PART_TOTAL][ax] = bem_coef_sd(cov, l + dp, d0);
            }
        for (int p = 0; p < BEM_NPART; p++) sum->vert[p] += o->f[p][BEM_COMP_VERT] / n_t;
        const double *tot = fit[t].total;
        sum->mean_abs_f += sqrt(tot[0] * tot[0] + tot[1] * tot[1] + tot[2] * tot[2]) / n_t;
    }
    free(h);
    sum->weight = wb->mass * BEM_G0 * 1e3;
    for (int p = 0; p < 3; p++) sum->share[p] = sum->vert[p] / sum->vert[BEM_PART_TOTAL];
    bem_alpha_hist_summary(&sum->hist, &sum->below45, &sum->mode_alpha);
    return BEM_OK;
}

void bem_alpha_hist_summary(const bem_alpha_hist *hist, double *below45, int *mode)
{
    double below = 0.0, best = -1.0;
    *mode = 0;
    for (int b = 0; b < BEM_ALPHA_BINS; b++) {
        if (b < 45) below += hist->weight[b];
        if (hist->weight[b] > best) {
            best = hist->weight[b];
            *mode = b;
        }
    }
    *below45 = hist->total > 0.0 ? below / hist->total : (double)NAN;
}

void bem_alpha_hist_add(bem_alpha_hist *to, const bem_alpha_hist *one)
{
    for (int b = 0; b < BEM_ALPHA_BINS; b++) {
        to->weight[b] += one->weight[b];
        to->steps[b] += one->steps[b];
    }
    to->total += one->total;
    to->n_steps += one->n_steps;
}

bem_status bem_alpha_hist_set(bem_engine *e, size_t n, const bem_wingbeat *wb, double c_pa,
                              double c_d0, bem_alpha_hist *out, bem_error *err)
{
    const int n_t = bem_engine_options(e)->n_t;
    memset(out, 0, sizeof *out);
    /* A batch at a time on the engine's threads, added in wingbeat order:
     * the sums are bitwise those of one wingbeat after another. */
    bem_history_step *h = malloc(BEM_HISTORY_BATCH * (size_t)n_t * sizeof *h);
    bem_alpha_hist *one = malloc(BEM_HISTORY_BATCH * sizeof *one);
    bem_status st = BEM_OK;
    if (!h || !one)
        st = bem_error_set(err, BEM_ERR_NOMEM, "alpha distribution: out of memory for %d steps", n_t);
    for (size_t i0 = 0; i0 < n && st == BEM_OK; i0 += BEM_HISTORY_BATCH) {
        const size_t m = n - i0 < BEM_HISTORY_BATCH ? n - i0 : BEM_HISTORY_BATCH;
        st = bem_engine_history_batch(e, m, wb + i0, c_pa, c_d0, 0, h, one, NULL, err);
        for (size_t i = 0; st == BEM_OK && i < m; i++) bem_alpha_hist_add(out, &one[i]);
    }
    BEM_FREE(h, one);
    return st;
}

void bem_stroke_phases(const bem_wingbeat *wb, double s[4])
{
    /* The largest phi_R on a fine grid, refined by the parabola through its
     * neighbours (phi is smooth: a few harmonics). */
    enum { N = 2048 };
    const bem_series *phi = &wb->q[BEM_VAR_PHI_R];
    double best = -INFINITY, prev = 0.0, next = 0.0;
    int at = 0;
    for (int i = 0; i < N; i++) {
        double v;
        bem_series_eval(phi, (double)i / N, &v, NULL, NULL);
        if (v > best) {
            best = v;
            at = i;
        }
    }
    double su = (double)at / N;
    if (at > 0 && at < N - 1) {
        bem_series_eval(phi, (double)(at - 1) / N, &prev, NULL, NULL);
        bem_series_eval(phi, (double)(at + 1) / N, &next, NULL, NULL);
        const double den = prev - 2.0 * best + next;
        if (den < 0.0) su += 0.5 * (prev - next) / den / N;
    }
    s[0] = 0.0;
    s[1] = 0.5 * su;
    s[2] = su;
    s[3] = 0.5 * (su + 1.0);
}

bem_status bem_span_run(bem_engine *e, const bem_wingbeat *wb, double s, bem_side side,
                        double c_pa, double c_d0, bem_span_point *out, bem_error *err)
{
    const int n_e = bem_engine_options(e)->n_e;
    bem_element *el = malloc(2 * (size_t)n_e * sizeof *el);
    if (!el) return bem_error_set(err, BEM_ERR_NOMEM, "span: out of memory for %d elements", n_e);
    bem_kin k;
    bem_body_state b;
    bem_kin_eval(wb, s, &k);
    bem_body_state_from(&k, 0, &b);
    bem_status st = bem_engine_span(e, wb, &k, el, err);
    for (int j = 0; st == BEM_OK && j < n_e; j++) {
        const bem_element *x = &el[(size_t)side * (size_t)n_e + (size_t)j];
        bem_span_point *o = &out[j];
        double u[3], lab[BEM_NPART][3];
        for (int i = 0; i < 3; i++) u[i] = x->w_c * x->e_c[i] + x->w_n * x->n[i];
        const double U2 = x->w_c * x->w_c + x->w_n * x->w_n;
        /* The pressure term splits into drag along u^ and lift (MODEL.md §6). */
        const double kd = U2 > 0.0 ? (x->pa[0] * u[0] + x->pa[1] * u[1] + x->pa[2] * u[2]) / U2
                                   : 0.0;
        const double per_mm = 1.0 / (x->dr * 1e3);
        for (int i = 0; i < 3; i++) {
            const double d_p = kd * u[i], l_p = x->pa[i] - d_p;
            lab[BEM_PART_LIFT][i] = c_pa * l_p * per_mm;
            lab[BEM_PART_DRAG][i] = (c_pa * d_p + c_d0 * x->d0[i]) * per_mm;
            lab[BEM_PART_AM][i] = x->am[i] * per_mm;
            lab[BEM_PART_TOTAL][i] =
                lab[BEM_PART_LIFT][i] + lab[BEM_PART_DRAG][i] + lab[BEM_PART_AM][i];
        }
        for (int p = 0; p < BEM_NPART; p++) bem_mat3t_vec(b.rb.r, lab[p], o->f[p]);
        o->r_hat = x->r / wb->length;
        o->speed = sqrt(U2);
        o->alpha = bem_atan2_abs(x->w_n, x->w_c) / BEM_DEG;
    }
    free(el);
    return st;
}

bem_status bem_hover_detail_run(bem_engine *e, const bem_wingbeat *wb, double c_pa, double c_d0,
                                const double cov[4], int what, bem_hover_detail *out,
                                bem_error *err)
{
    memset(out, 0, sizeof *out);
    const size_t n_t = (size_t)bem_engine_options(e)->n_t, n_e = (size_t)bem_engine_options(e)->n_e;
    out->n_t = (int)n_t;
    out->n_e = (int)n_e;
    out->steps = malloc(n_t * sizeof *out->steps);
    if (what & BEM_HOVER_SPAN) out->span = malloc(4 * n_e * sizeof *out->span);
    if (what & BEM_HOVER_ANIMATION) out->anim = malloc(BEM_HOVER_FRAMES * n_e * sizeof *out->anim);
    if (!out->steps || (what & BEM_HOVER_SPAN && !out->span) ||
        (what & BEM_HOVER_ANIMATION && !out->anim))
        return bem_error_set(err, BEM_ERR_NOMEM, "hover: out of memory");
    bem_stroke_phases(wb, out->phase);
    bem_status st = bem_hover_run(e, wb, c_pa, c_d0, cov, out->steps, &out->sum, err);
    for (size_t k = 0; out->span && k < 4 && st == BEM_OK; k++)
        st = bem_span_run(e, wb, out->phase[k], BEM_WING_R, c_pa, c_d0, out->span + k * n_e, err);
    for (size_t f = 0; out->anim && f < BEM_HOVER_FRAMES && st == BEM_OK; f++) {
        out->anim_phase[f] = (double)f / BEM_HOVER_FRAMES;
        st = bem_span_run(e, wb, out->anim_phase[f], BEM_WING_R, c_pa, c_d0, out->anim + f * n_e,
                          err);
    }
    return st;
}

void bem_hover_detail_free(bem_hover_detail *d)
{
    BEM_FREE(d->steps, d->span, d->anim);
    memset(d, 0, sizeof *d);
}
