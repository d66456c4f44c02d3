/* The fast kernel: the flow at a wing's elements from the reduced forms of
 * MODEL.md §6 in the wing's pitch frame, shared per step and wing
 * (engine_internal.h). */
#include <math.h>
#include <string.h>

#include "bemfit/core/vecmath.h"
#include "engine_internal.h"

/* The local pitch at an anchor, omega0 + omegar r_hat: one expression for
 * the block's anchors and pitch_cos_sin's own, so that they agree bitwise. */
static inline double anchor_angle(double om0, double omr, double rh) { return om0 + omr * rh; }

const bem_kin *bem_eng_kin_step(bem_engine *e, const bem_wingbeat *wb, int tau,
                                bem_kin blk[BEM_SAMPLER_BLOCK])
{
    const bem_kin *k = bem_kin_step(wb, e->sampler, tau, 0, BEM_NVAR, blk);
    if (tau % BEM_SAMPLER_BLOCK || e->opt.kernel == BEM_KERNEL_REFERENCE) return k;
    /* Each anchor's pitch as pitch_cos_sin forms it, all of the block's in
     * one call. */
    enum { NA = CHUNK / PITCH_ANCHOR };
    const int left = bem_sampler_steps(e->sampler) - tau;
    const int m = left < BEM_SAMPLER_BLOCK ? left : BEM_SAMPLER_BLOCK;
    const size_t first = e->n < CHUNK ? e->n : CHUNK, na = (first + PITCH_ANCHOR - 1) / PITCH_ANCHOR;
    double om[BEM_SAMPLER_BLOCK * 2 * NA], cs[BEM_SAMPLER_BLOCK * 2 * NA],
        sn[BEM_SAMPLER_BLOCK * 2 * NA];
    size_t i = 0;
    for (int t = 0; t < m; t++)
        for (int side = 0; side < 2; side++) {
            const double *om0 = blk[t].q[side == BEM_WING_R ? BEM_VAR_OMEGA0_R : BEM_VAR_OMEGA0_L];
            const double *omr = blk[t].q[side == BEM_WING_R ? BEM_VAR_OMEGAR_R : BEM_VAR_OMEGAR_L];
            for (size_t a = 0; a < na; a++)
                om[i++] = anchor_angle(om0[0], omr[0], e->rh[a * PITCH_ANCHOR]);
        }
    bem_sincos_n(om, i, sn, cs);
    i = 0;
    for (int t = 0; t < m; t++)
        for (int side = 0; side < 2; side++)
            for (size_t a = 0; a < na; a++, i++) {
                e->anchor_cs[t][side][a] = cs[i];
                e->anchor_sn[t][side][a] = sn[i];
            }
    return k;
}

/* R_b = F Rz(psi) Ry(chi) Rx(eta) (MODEL.md §1) from its angles, and the
 * body-axis angular velocity R_b^T dR_b/dt = [om]x of the Euler rates,
 *   om = (eta' - s_chi psi', c_eta chi' + s_eta c_chi psi', c_eta c_chi psi' - s_eta chi'),
 * with its time derivative. The full state b, with the derivatives of R_b as
 * matrices, is formed only when full (reference kernel, hidden effects). */
void bem_eng_body_prepare(const bem_engine *e, const bem_kin *k, int full, bem_body_state *b,
                         body_step *bs)
{
    if (full) bem_body_state_from(k, e->opt.no_body_motion, b);
    const double *psi = k->q[BEM_VAR_YAW], *chi = k->q[BEM_VAR_PITCH], *eta = k->q[BEM_VAR_ROLL];
    double sp, cp, sc, cc, se, ce;
    bem_kin_sincos(k, BEM_VAR_YAW, &sp, &cp);
    bem_kin_sincos(k, BEM_VAR_PITCH, &sc, &cc);
    bem_kin_sincos(k, BEM_VAR_ROLL, &se, &ce);
    const double r[9] = {cp * cc, -sp * ce + cp * sc * se, sp * se + cp * sc * ce,
                         -(sp * cc), -(cp * ce + sp * sc * se), -(-cp * se + sp * sc * ce),
                         sc, -(cc * se), -(cc * ce)};
    memcpy(bs->r, r, sizeof r);
    if (e->opt.no_body_motion) {
        for (int i = 0; i < 3; i++) bs->om[i] = bs->dom[i] = bs->vel[i] = bs->acc[i] = 0.0;
        return;
    }
    const double p1 = psi[1], p2 = psi[2], c1 = chi[1], c2 = chi[2], e1 = eta[1], e2 = eta[2];
    bs->om[0] = e1 - sc * p1;
    bs->om[1] = ce * c1 + se * cc * p1;
    bs->om[2] = ce * cc * p1 - se * c1;
    bs->dom[0] = e2 - cc * c1 * p1 - sc * p2;
    bs->dom[1] = -se * e1 * c1 + ce * c2 + ce * e1 * cc * p1 - se * sc * c1 * p1 + se * cc * p2;
    bs->dom[2] = -ce * e1 * c1 - se * c2 - se * e1 * cc * p1 - ce * sc * c1 * p1 + ce * cc * p2;
    bem_eng_body_translation(e, k, bs);
}

/* R_b^T dX_b/dt and R_b^T d2X_b/dt2 (MODEL.md §5), with bs->r already set. */
void bem_eng_body_translation(const bem_engine *e, const bem_kin *k, body_step *bs)
{
    if (e->opt.no_body_motion) return; /* bem_eng_body_prepare zeroed them */
    for (int i = 0; i < 3; i++) {
        double v = 0.0, a = 0.0;
        for (int m = 0; m < 3; m++) {
            v += bs->r[3 * m + i] * k->q[BEM_VAR_X + m][1];
            a += bs->r[3 * m + i] * k->q[BEM_VAR_X + m][2];
        }
        bs->vel[i] = v;
        bs->acc[i] = a;
    }
}

static void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* 1 - cos and sin of q delta, q = 1..4, from the half angle, by double- and
 * sum-angle identities that keep full relative precision for small delta. */
static void twist_steps(double delta, double alpha[5], double beta[5])
{
    /* delta is the twist across one element, usually well under 0.1 rad: a
     * short Taylor series (remainder below 1e-19 relative for |x| < 1/16)
     * saves two library calls per step and wing. */
    const double x = 0.5 * delta, x2 = x * x;
    double sh, ch;
    if (fabs(x) < 0.0625) {
        const double s4 = 1.0 - x2 * (1.0 / 72), c5 = 1.0 - x2 * (1.0 / 90);
        const double s3 = 1.0 - x2 * (1.0 / 42) * s4, c4 = 1.0 - x2 * (1.0 / 56) * c5;
        const double s2 = 1.0 - x2 * (1.0 / 20) * s3, c3 = 1.0 - x2 * (1.0 / 30) * c4;
        const double c2 = 1.0 - x2 * (1.0 / 12) * c3;
        sh = x * (1.0 - x2 * (1.0 / 6) * s2);
        ch = 1.0 - x2 * 0.5 * c2;
    } else {
        bem_sincos(x, &sh, &ch);
    }
    alpha[0] = beta[0] = 0.0;
    alpha[1] = 2.0 * sh * sh;
    beta[1] = 2.0 * sh * ch;
    alpha[2] = 2.0 * beta[1] * beta[1];
    beta[2] = 2.0 * beta[1] * (1.0 - alpha[1]);
    alpha[3] = alpha[1] + alpha[2] - alpha[1] * alpha[2] + beta[1] * beta[2];
    beta[3] = beta[2] * (1.0 - alpha[1]) + (1.0 - alpha[2]) * beta[1];
    alpha[4] = 2.0 * beta[2] * beta[2];
    beta[4] = 2.0 * beta[2] * (1.0 - alpha[2]);
}

/*
 * The fast kernel resolves everything in the frame G = R_b S Rz(-phi)
 * Rx(-theta) (MODEL.md §1, §2, §5; S = I right, M left), in which the
 * element point is l = Ry(omega) (x_c, r, 0) = (c x_c, r, -s x_c),
 * c = cos omega, s = sin omega, e_c = e_l = (c, 0, -s), n = n_l = (s, 0, c).
 * From P = X_b + R_b S h_R + G l, with G orthogonal:
 *
 *   G^T v = G^T V_h + W l + l',   W = G^T G' (skew-symmetric),
 *   G^T a = G^T A_h + H l + 2 W l' + l'',   H = G^T G'',
 *   l' = -omega' x_c n_l,  l'' = -omega'' x_c n_l - omega'^2 x_c e_l,
 *
 * V_h, A_h being the hinge velocity and acceleration. With W skew, and
 * c^2 + s^2 = 1, n_l.e_l = 0, the flow terms of MODEL.md §6 reduce to
 *
 *   w_c = -v.e_c = s V_z - c V_x,   w_n = -v.n = (W_xz + omega') x_c - (s V_x + c V_z),
 *   a.n = s A_x + c A_z + x_c (s c (H_xx - H_zz) - s^2 H_xz + c^2 H_zx - omega''),
 *
 * with V = G^T V_h + r W_{.y} and A = G^T A_h + r H_{.y} (x and z rows):
 * the chordwise flow does not depend on the chord offset, the Coriolis and
 * centripetal terms drop out of a.n, and what is left per element is the
 * twist. All the rest is shared by the elements of a step and formed here.
 *
 * W and H come from angular velocities, not from differentiated matrices.
 * With B = Rz(-phi) Rx(-theta), B^T B' = [w_B]x, w_B = (-theta', s_theta phi',
 * -c_theta phi'), and S [om]x S = [S_om]x, S_om = om (right) or -M om (left):
 *
 *   W = [w]x,  w = B^T S_om + w_B,
 *   H = W' + W^2,  w' = B^T S_om' - w_B x (B^T S_om) + w_B',
 *   G^T V_h = B^T S (R_b^T dX_b/dt + om x S h_R),
 *   G^T A_h = B^T S (R_b^T d2X_b/dt2 + om' x S h_R + om x (om x S h_R)).
 */
void bem_eng_step_prepare(const bem_engine *e, const bem_wingbeat *wb, const bem_kin *k, int tau,
                          const body_step *bs, bem_side side, wing_step *ws)
{
    ws->side = side;
    ws->anchor_cs = tau < 0 ? NULL : e->anchor_cs[tau % BEM_SAMPLER_BLOCK][side];
    ws->anchor_sn = tau < 0 ? NULL : e->anchor_sn[tau % BEM_SAMPLER_BLOCK][side];
    if (e->opt.kernel == BEM_KERNEL_REFERENCE) {
        bem_wing_state_from(k, side, &ws->w);
        for (int m = 0; m < 9; m++) ws->frame[m] = m % 4 == 0 ? 1.0 : 0.0;
        return;
    }
    const int right = side == BEM_WING_R;
    const double *phi = k->q[right ? BEM_VAR_PHI_R : BEM_VAR_PHI_L];
    const double *theta = k->q[right ? BEM_VAR_THETA_R : BEM_VAR_THETA_L];
    const double *om0 = k->q[right ? BEM_VAR_OMEGA0_R : BEM_VAR_OMEGA0_L];
    const double *omr = k->q[right ? BEM_VAR_OMEGAR_R : BEM_VAR_OMEGAR_L];
    for (int i = 0; i < 3; i++) {
        ws->w.omega0[i] = om0[i];
        ws->w.omegar[i] = omr[i];
    }
    const double sy = right ? 1.0 : -1.0; /* S = diag(1, sy, 1) */
    double sf, cf, st, ct;
    bem_kin_sincos(k, right ? BEM_VAR_PHI_R : BEM_VAR_PHI_L, &sf, &cf);
    bem_kin_sincos(k, right ? BEM_VAR_THETA_R : BEM_VAR_THETA_L, &st, &ct);
    const double B[9] = {cf, sf * ct, sf * st, -sf, cf * ct, cf * st, 0.0, -st, ct};
    for (int i = 0; i < 3; i++) /* G = R_b S B */
        for (int j = 0; j < 3; j++)
            ws->frame[3 * i + j] = bs->r[3 * i] * B[j] + sy * bs->r[3 * i + 1] * B[3 + j] +
                                   bs->r[3 * i + 2] * B[6 + j];
    const double u[3] = {sy * bs->om[0], bs->om[1], sy * bs->om[2]};
    const double du[3] = {sy * bs->dom[0], bs->dom[1], sy * bs->dom[2]};
    const double ob[3] = {-theta[1], st * phi[1], -ct * phi[1]}; /* w_B and w_B' */
    const double dob[3] = {-theta[2], ct * theta[1] * phi[1] + st * phi[2],
                           st * theta[1] * phi[1] - ct * phi[2]};
    double bu[3], bdu[3], t[3], w[3], dw[3];
    for (int i = 0; i < 3; i++) { /* B^T */
        bu[i] = B[i] * u[0] + B[3 + i] * u[1] + B[6 + i] * u[2];
        bdu[i] = B[i] * du[0] + B[3 + i] * du[1] + B[6 + i] * du[2];
    }
    cross(ob, bu, t);
    for (int i = 0; i < 3; i++) {
        w[i] = bu[i] + ob[i];
        dw[i] = bdu[i] - t[i] + dob[i];
    }
    memcpy(ws->b, B, sizeof B);
    bem_eng_step_translation(wb, bs, ws, &ws->h);
    ws->vxr = -w[2];
    ws->vzr = w[0];
    ws->rate = w[1];
    ws->axr = -dw[2] + w[0] * w[1];
    ws->azr = dw[0] + w[2] * w[1];
    ws->hxx = w[0] * w[0] - w[2] * w[2];
    ws->hxz = dw[1] + w[0] * w[2];
    ws->hzx = -dw[1] + w[2] * w[0];
    twist_steps(omr[0] * e->pitch_step, ws->alpha, ws->beta);
}

/* The hinge's share of the flow, G^T V_h and G^T A_h above (x and z rows):
 * the only part of a step of the fast kernel that the body translation
 * enters, so that a frozen-translation copy of the step (the instruments,
 * docs/statistics.md §2) shares the rest. */
void bem_eng_step_translation(const bem_wingbeat *wb, const body_step *bs, const wing_step *ws,
                              wing_hinge *h)
{
    const double *B = ws->b, sy = ws->side == BEM_WING_R ? 1.0 : -1.0;
    const double hx = wb->hinge[0], hy = sy * wb->hinge[1], hz = wb->hinge[2]; /* S h_R */
    const double *om = bs->om, *dom = bs->dom;
    /* om x h, dom x h and om x (om x h) as scalars: stored to arrays, their
     * halves were read back as pairs, stalling store forwarding. */
    const double t1x = om[1] * hz - om[2] * hy, t1y = om[2] * hx - om[0] * hz,
                 t1z = om[0] * hy - om[1] * hx;
    const double t2x = dom[1] * hz - dom[2] * hy, t2y = dom[2] * hx - dom[0] * hz,
                 t2z = dom[0] * hy - dom[1] * hx;
    const double t3x = om[1] * t1z - om[2] * t1y, t3y = om[2] * t1x - om[0] * t1z,
                 t3z = om[0] * t1y - om[1] * t1x;
    const double pvx = bs->vel[0] + t1x, pvy = sy * (bs->vel[1] + t1y), pvz = bs->vel[2] + t1z;
    const double pax = bs->acc[0] + t2x + t3x, pay = sy * (bs->acc[1] + t2y + t3y),
                 paz = bs->acc[2] + t2z + t3z;
    h->vx0 = B[0] * pvx + B[3] * pvy + B[6] * pvz;
    h->vz0 = B[2] * pvx + B[5] * pvy + B[8] * pvz;
    h->ax0 = B[0] * pax + B[3] * pay + B[6] * paz;
    h->az0 = B[2] * pax + B[5] * pay + B[8] * paz;
}

/* cos and sin of omega(r_hat) = omega0 + omegar r_hat at elements j0..j0+m-1
 * (j0 a multiple of PITCH_ANCHOR). Exact at each anchor (given in acs, asn,
 * or formed here when they are NULL); in between,
 * cos/sin(x + q delta) = cos/sin x - (alpha_q cos/sin x -/+ beta_q sin/cos x),
 * the form that loses least to rounding when delta is small (Press et al.,
 * Numerical Recipes, §5.4), as four interleaved chains of steps 4 delta so
 * that the recurrence does not serialise the loop. */
BEM_CLONES_AVX2
static void pitch_cos_sin(const wing_step *ws, const double *rh, size_t m, const double *acs,
                          const double *asn, double *restrict cs, double *restrict sn)
{
    const double om0 = ws->w.omega0[0], omr = ws->w.omegar[0];
    const double a4 = ws->alpha[4], b4 = ws->beta[4];
    for (size_t a = 0; a < m; a += PITCH_ANCHOR) {
        const size_t end = m - a < PITCH_ANCHOR ? m : a + PITCH_ANCHOR;
        double s, c;
        if (acs) {
            c = acs[a / PITCH_ANCHOR];
            s = asn[a / PITCH_ANCHOR];
        } else {
            bem_sincos(anchor_angle(om0, omr, rh[a]), &s, &c);
        }
        cs[a] = c;
        sn[a] = s;
        for (size_t q = 1; q < 4 && a + q < end; q++) {
            cs[a + q] = c - (ws->alpha[q] * c + ws->beta[q] * s);
            sn[a + q] = s - (ws->alpha[q] * s - ws->beta[q] * c);
        }
        for (size_t k = a + 4; k < end; k++) {
            const double cp = cs[k - 4], sp = sn[k - 4];
            cs[k] = cp - (a4 * cp + b4 * sp);
            sn[k] = sp - (a4 * sp - b4 * cp);
        }
    }
}

/* The step's factors of the reduced forms above, copied out of the wing
 * step so that the loops below keep them in registers. */
typedef struct {
    double vxr, vzr, rate, axr, azr, hxx, hxz, hzx, d1_0, d1_r, d2_0, d2_r;
} flow_coef;

static inline flow_coef flow_coef_of(const wing_step *ws)
{
    return (flow_coef){ws->vxr, ws->vzr, ws->rate, ws->axr, ws->azr, ws->hxx,
                       ws->hxz, ws->hzx, ws->w.omega0[1], ws->w.omegar[1],
                       ws->w.omega0[2], ws->w.omegar[2]};
}

/* w_c, w_n and a.n of MODEL.md §6 by the reduced forms above at one
 * element: pitch cos c and sin s, radius r, chord offset xq, added-mass
 * offset xa, pitch rates om1 and om2 there; the hinge's share h. */
static inline void flow_at(const flow_coef *f, double c, double s, double r, double xq,
                           double xa, double om1, double om2, const wing_hinge *h, double *wc,
                           double *wn, double *an)
{
    const double vx = h->vx0 + r * f->vxr, vz = h->vz0 + r * f->vzr;
    const double ax = h->ax0 + r * f->axr, az = h->az0 + r * f->azr;
    *wc = s * vz - c * vx;
    *wn = (f->rate + om1) * xq - (s * vx + c * vz);
    *an = s * ax + c * az + xa * (s * c * f->hxx - s * s * f->hxz + c * c * f->hzx - om2);
}

/* The flow of a step's m elements, the hinge's share from h (flow_at). */
BEM_CLONES_AVX2
static void flow_fast_elements(const wing_step *ws, const wing_hinge *h, size_t m,
                               const double *restrict cs,
                               const double *restrict sn, const double *restrict rh,
                               const double *restrict r, const double *restrict xq,
                               const double *restrict xa, double *restrict wc,
                               double *restrict wn, double *restrict an)
{
    const flow_coef f = flow_coef_of(ws);
    const wing_hinge hh = *h;
    for (size_t k = 0; k < m; k++) {
        const double om1 = f.d1_0 + f.d1_r * rh[k], om2 = f.d2_0 + f.d2_r * rh[k];
        flow_at(&f, cs[k], sn[k], r[k], xq[k], xa[k], om1, om2, &hh, &wc[k], &wn[k], &an[k]);
    }
}

/* The same for two hinge shares at once, h into wc, wn, an and hf into
 * wc2, wn2, an2: each bitwise flow_fast_elements's, the element's loads and
 * the parts that do not depend on the hinge taken once. */
BEM_CLONES_AVX2
static void flow_fast_elements2(const wing_step *ws, const wing_hinge *h, const wing_hinge *hf,
                                size_t m, const double *restrict cs, const double *restrict sn,
                                const double *restrict rh, const double *restrict r,
                                const double *restrict xq, const double *restrict xa,
                                double *restrict wc, double *restrict wn, double *restrict an,
                                double *restrict wc2, double *restrict wn2, double *restrict an2)
{
    const flow_coef f = flow_coef_of(ws);
    const wing_hinge h0 = *h, h1 = *hf;
    for (size_t k = 0; k < m; k++) {
        const double om1 = f.d1_0 + f.d1_r * rh[k], om2 = f.d2_0 + f.d2_r * rh[k];
        flow_at(&f, cs[k], sn[k], r[k], xq[k], xa[k], om1, om2, &h0, &wc[k], &wn[k], &an[k]);
        flow_at(&f, cs[k], sn[k], r[k], xq[k], xa[k], om1, om2, &h1, &wc2[k], &wn2[k], &an2[k]);
    }
}

/* The change of w_n of the form above when the chord offset of an element
 * at pitch coordinate rh changes by dx: d w_n / d x_c = W_xz + omega' (w_c
 * does not depend on x_c). */
double bem_eng_flow_fast_dwn(const wing_step *ws, double rh, double dx)
{
    return (ws->rate + (ws->w.omega0[1] + ws->w.omegar[1] * rh)) * dx;
}

/* The pitch's cosines and sines of elements j0..j0+m-1 into e->cs, e->sn;
 * the first chunk's anchors come from the step's block. */
static void pitch_chunk(bem_engine *e, const wing_step *ws, size_t j0, size_t m)
{
    pitch_cos_sin(ws, e->rh + j0, m, j0 ? NULL : ws->anchor_cs, j0 ? NULL : ws->anchor_sn, e->cs,
                  e->sn);
}

/* A planar flow of the chunk's pitch in e->cs, e->sn. */
static wing_flow planar_flow(const bem_engine *e, const double *wc, const double *wn,
                             const double *an)
{
    return (wing_flow){.planar = 1, .cs = e->cs, .sn = e->sn, .wc = wc, .wn = wn, .an = an};
}

void bem_eng_flow_fast(bem_engine *e, const wing_step *ws, const double *xq, size_t j0, size_t m,
                      wing_flow *fl)
{
    pitch_chunk(e, ws, j0, m);
    bem_eng_flow_fast_pitched(e, ws, xq, j0, m, fl);
}

void bem_eng_flow_fast_pitched(bem_engine *e, const wing_step *ws, const double *xq, size_t j0,
                               size_t m, wing_flow *fl)
{
    flow_fast_elements(ws, &ws->h, m, e->cs, e->sn, e->rh + j0, e->r + j0, xq + j0, e->xa + j0,
                       e->wc, e->wn, e->an);
    *fl = planar_flow(e, e->wc, e->wn, e->an);
}

void bem_eng_flow_fast_pair(bem_engine *e, const wing_step *ws, const wing_hinge *hf, size_t j0,
                            size_t m, wing_flow *fl, wing_flow *flf)
{
    pitch_chunk(e, ws, j0, m);
    flow_fast_elements2(ws, &ws->h, hf, m, e->cs, e->sn, e->rh + j0, e->r + j0, e->xq + j0,
                        e->xa + j0, e->wc, e->wn, e->an, e->wc2, e->wn2, e->an2);
    *fl = planar_flow(e, e->wc, e->wn, e->an);
    *flf = planar_flow(e, e->wc2, e->wn2, e->an2);
}
