/* The terms of a wingbeat at single instants and the aerodynamic moments
 * (MODEL.md §9, steps.h): every element force formed in lab axes at its
 * point, summed per wing with its lever arm about the wing's hinge, then
 * moved to the reference point and resolved in body axes. */
#include <math.h>
#include <string.h>

#include "bemfit/engine/steps.h"
#include "engine_internal.h"

#define UNM 1e6 /* N m to uN m */

int bem_moment_about_parse(const char *s, bem_moment_about *about)
{
    if (strcmp(s, "com") == 0) *about = BEM_MOMENT_COM;
    else if (strcmp(s, "hinge") == 0) *about = BEM_MOMENT_HINGE;
    else return 0;
    return 1;
}

const char *bem_moment_about_name(bem_moment_about about)
{
    return about == BEM_MOMENT_HINGE ? "hinge" : "com";
}

static void cross3(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* What one wing gives at one instant: per term (0 Pa, 1 D0, 2 A, 3 + q the
 * extra term q) the force f (lab, N) and its moment mh about the wing's
 * hinge (lab, N m). */
#define N_BASE 3
typedef struct {
    double f[N_BASE + BEM_MAX_EXTRA][3];
    double mh[N_BASE + BEM_MAX_EXTRA][3];
} wing_instant;

/* Adds the force g at lever arm p to slot t of w. */
static void add_at(wing_instant *w, int t, const double p[3], const double g[3])
{
    double m[3];
    cross3(p, g, m);
    for (int i = 0; i < 3; i++) {
        w->f[t][i] += g[i];
        w->mh[t][i] += m[i];
    }
}

/* Elements j0..j0+m-1 of a wing (MODEL.md §4, §6, §9): the element point
 * at chord offset x lies at r e_s + x e_c from the hinge. The kernels give
 * e_c and n in the frame of ws; e_s = n x e_c in the fast kernel's frame,
 * which is right-handed in the wing's own sense for both wings, while the
 * reference kernel's frame is the lab, where the left wing, a mirror image,
 * has e_s = -(n x e_c). */
static void instant_elements(const bem_engine *e, const wing_step *ws, const wing_flow *fl,
                             size_t j0, size_t m, double dr, bem_element_state *st,
                             wing_instant *w)
{
    const double sy = fl->planar || ws->side == BEM_WING_R ? 1.0 : -1.0;
    double wx[2 * CHUNK], we[2 * CHUNK];
    if (e->element_effects) bem_element_state_wagner(st, e->r_hat + j0, e->c_hat + j0, m, wx, we);
    for (size_t k = 0; k < m; k++) {
        const size_t j = j0 + k;
        const double w_c = fl->wc[k], w_n = fl->wn[k];
        const double q = e->kq[j] * sqrt(w_c * w_c + w_n * w_n), a = e->ka[j] * fl->an[k];
        double ec_f[3], n_f[3], es_f[3], ec[3], n[3], es[3], pq[3], pa[3], g[3];
        flow_axes(fl, k, ec_f, n_f);
        cross3(n_f, ec_f, es_f);
        bem_mat3_vec(ws->frame, ec_f, ec);
        bem_mat3_vec(ws->frame, n_f, n);
        bem_mat3_vec(ws->frame, es_f, es);
        for (int i = 0; i < 3; i++) {
            es[i] *= sy;
            pq[i] = e->r[j] * es[i] + e->xq[j] * ec[i];
            pa[i] = e->r[j] * es[i] + e->xa[j] * ec[i];
        }
        for (int i = 0; i < 3; i++) g[i] = q * w_n * n[i];
        add_at(w, 0, pq, g);
        for (int i = 0; i < 3; i++) g[i] = q * (w_c * ec[i] + w_n * n[i]);
        add_at(w, 1, pq, g);
        for (int i = 0; i < 3; i++) g[i] = a * n[i];
        add_at(w, 2, pa, g);
        if (!e->element_effects) continue;
        double omega[3];
        for (int i = 0; i < 3; i++) omega[i] = ws->w.omega0[i] + ws->w.omegar[i] * e->rh[j];
        bem_element_state_element(st, e->r_hat[j], e->c_hat[j], dr, omega, ec, n, w_c, w_n,
                                  fl->an[k], we + 2 * k);
        for (int t = 0; t < e->n_effects; t++) {
            bem_term_element(&e->terms[t], st, g);
            add_at(w, N_BASE + t, pq, g);
        }
    }
}

/* One instant with kinematics k at phase s (step tau of a sweep by
 * bem_eng_kin_step, or -1): out (and mom unless NULL). */
static void instant(bem_engine *e, const bem_wingbeat *wb, bem_element_state *est,
                    const bem_kin *k, int tau, double s, bem_moment_about about, bem_sums *out,
                    bem_moments *mom)
{
    const double dr = wb->length / e->opt.n_e;
    const int nt = N_BASE + e->n_effects;
    bem_body_state b;
    body_step bs;
    bem_eng_body_prepare(e, k, 1, &b, &bs);
    if (e->n_effects) bem_element_state_step(est, &b, s);
    memset(out, 0, sizeof *out);
    if (mom) memset(mom, 0, sizeof *mom);
    for (int side = 0; side < 2; side++) {
        wing_step ws;
        wing_instant w;
        memset(&w, 0, sizeof w);
        bem_eng_side(e, (bem_side)side);
        bem_eng_step_prepare(e, wb, k, tau, &bs, (bem_side)side, &ws);
        if (e->element_effects) bem_element_state_wing(est, k, &b, (bem_side)side);
        for (size_t j0 = 0; j0 < e->n; j0 += CHUNK) {
            const size_t m = e->n - j0 < CHUNK ? e->n - j0 : CHUNK;
            wing_flow fl;
            bem_eng_flow_eval(e, wb, &b, &ws, e->xq, j0, m, &fl);
            instant_elements(e, &ws, &fl, j0, m, dr, est, &w);
        }
        /* Wingbeat-level terms: one force per wingbeat, half to each wing,
         * acting at the centre of mass (their moment about it is zero). */
        const double sy = side == BEM_WING_R ? 1.0 : -1.0;
        const double hs[3] = {wb->hinge[0], sy * wb->hinge[1], wb->hinge[2]}; /* S h_R, body */
        double c_rel[3] = {0.0, 0.0, 0.0}, c_lab[3];                     /* com - S h_R */
        for (int i = 0; i < 3; i++) c_rel[i] = (wb->has_com ? wb->com[i] : 0.0) - hs[i];
        bem_mat3_vec(bs.r, c_rel, c_lab);
        for (int t = N_BASE; t < nt; t++) {
            if (!bem_term_is_wingbeat(&e->terms[t - N_BASE])) continue;
            double f[3];
            bem_term_wingbeat(&e->terms[t - N_BASE], est, wb, f);
            for (int i = 0; i < 3; i++) f[i] *= 0.5;
            add_at(&w, t, c_lab, f);
        }
        double *fo[N_BASE] = {out->pa[side], out->d0[side], out->am[side]};
        for (int t = 0; t < nt; t++) {
            double *f = t < N_BASE ? fo[t] : out->extra[t - N_BASE][side];
            for (int i = 0; i < 3; i++) f[i] = w.f[t][i] * MN;
        }
        if (!mom) continue;
        double *mo[N_BASE] = {mom->pa[side], mom->d0[side], mom->am[side]};
        for (int t = 0; t < nt; t++) {
            /* body axes: R_b^T M_h, then about the centre of mass
             * M_c = M_h + (S h_R - c) x F, all in body axes (R_b proper). */
            double mb[3], fb[3], sh[3];
            bem_mat3t_vec(bs.r, w.mh[t], mb);
            if (about == BEM_MOMENT_COM) {
                bem_mat3t_vec(bs.r, w.f[t], fb);
                double arm[3] = {-c_rel[0], -c_rel[1], -c_rel[2]};
                cross3(arm, fb, sh);
                for (int i = 0; i < 3; i++) mb[i] += sh[i];
            }
            double *mt = t < N_BASE ? mo[t] : mom->extra[t - N_BASE][side];
            for (int i = 0; i < 3; i++) mt[i] = mb[i] * UNM;
        }
    }
    out->n_extra = e->n_effects;
    if (mom) mom->n_extra = e->n_effects;
    for (int t = 0; t < e->n_effects; t++)
        out->extra_id[t] = e->terms[t].catalogue ? e->terms[t].effect : (bem_effect_id)0;
    for (int i = 0; i < 3; i++) {
        /* F_meas(t) = m (d2X_b/dt2 - g), g = (0, 0, -g0): MODEL.md §9. */
        out->fmeas[i] = wb->mass * (k->q[BEM_VAR_X + i][2] + (i == 2 ? BEM_G0 : 0.0)) * MN;
        out->att_mean[i] = k->q[BEM_VAR_YAW + i][0] / BEM_DEG;
    }
}

static bem_status check_instant(const bem_engine *e, const bem_sums *o, const bem_moments *m,
                                double s, bem_error *err)
{
    if (all_finite(&o->pa[0][0], 18) && all_finite(o->fmeas, 3) &&
        all_finite(&o->extra[0][0][0], 6 * (size_t)BEM_MAX_EXTRA) &&
        (!m || (all_finite(&m->pa[0][0], 18) &&
                all_finite(&m->extra[0][0][0], 6 * (size_t)BEM_MAX_EXTRA))))
        return BEM_OK;
    /* A term that is not finite is named, not the data row that fed it. */
    for (int q = 0; q < e->n_effects; q++)
        if (!all_finite(&o->extra[q][0][0], 6) || (m && !all_finite(&m->extra[q][0][0], 6))) {
            const bem_term *t = &e->terms[q];
            if (t->text)
                return bem_error_set(err, BEM_ERR_NUMERIC,
                                     "--term %s = %.*s: not finite at phase s = %.17g (a "
                                     "division by zero, or sqrt or log of a number <= 0?)",
                                     t->name, bem_term_text_len(t), t->text, s);
            return bem_error_set(err, BEM_ERR_NUMERIC, "effect %s: not finite at phase s = %.17g",
                                 t->name, s);
        }
    return bem_error_set(err, BEM_ERR_NUMERIC, "the forces at phase s = %.17g are not finite", s);
}

bem_status bem_engine_instants(bem_engine *e, const bem_wingbeat *wb, size_t n, const double *s,
                               bem_moment_about about, bem_sums *out, bem_moments *mom,
                               bem_error *err)
{
    bem_status st = BEM_OK;
    bem_element_state est;
    double mean_chord;
    if ((st = bem_eng_begin(e, wb, &mean_chord, err)) != BEM_OK) return st;
    if (e->n_effects) bem_element_state_wingbeat(&est, wb, mean_chord, e->opt.n_t);
    for (size_t i = 0; i < n; i++) {
        bem_kin k;
        bem_kin_eval(wb, s[i], &k);
        instant(e, wb, &est, &k, -1, s[i], about, &out[i], mom ? &mom[i] : NULL);
        if ((st = check_instant(e, &out[i], mom ? &mom[i] : NULL, s[i], err)) != BEM_OK) return st;
    }
    return BEM_OK;
}

bem_status bem_engine_moments(bem_engine *e, const bem_wingbeat *wb, bem_moment_about about,
                              bem_moments *out, bem_error *err)
{
    bem_status st = BEM_OK;
    const int n_t = e->opt.n_t;
    bem_element_state est;
    double mean_chord;
    if ((st = bem_eng_begin(e, wb, &mean_chord, err)) != BEM_OK) return st;
    if (e->n_effects) bem_element_state_wingbeat(&est, wb, mean_chord, n_t);
    memset(out, 0, sizeof *out);
    out->n_extra = e->n_effects;
    bem_kin blk[BEM_SAMPLER_BLOCK];
    for (int tau = 0; tau < n_t; tau++) {
        bem_sums f;
        bem_moments m;
        const double s = (double)tau / n_t;
        const bem_kin *k = bem_eng_kin_step(e, wb, tau, blk);
        instant(e, wb, &est, k, tau, s, about, &f, &m);
        if ((st = check_instant(e, &f, &m, s, err)) != BEM_OK) return st;
        for (int side = 0; side < 2; side++)
            for (int i = 0; i < 3; i++) {
                out->pa[side][i] += m.pa[side][i] / n_t;
                out->d0[side][i] += m.d0[side][i] / n_t;
                out->am[side][i] += m.am[side][i] / n_t;
                for (int q = 0; q < e->n_effects; q++)
                    out->extra[q][side][i] += m.extra[q][side][i] / n_t;
            }
    }
    return BEM_OK;
}
