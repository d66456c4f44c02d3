/* Point kinematics in the lab frame (kinematics.h, MODEL.md §5): body and
 * wing states at one instant, and a wing point's position, velocity,
 * acceleration and element axes. */

#include "bemfit/kin/kinematics.h"
#include "bemfit/core/constants.h"
#include "bemfit/core/vecmath.h"


/* d/dt = (1/T) d/ds (MODEL.md §3); angles are stored in degrees. */
static double si_scale(int v) { return v >= BEM_VAR_YAW ? BEM_DEG : 1.0; }

static void to_si(double scale, double rate, double val, double d1, double d2, double out[3])
{
    out[0] = scale * val;
    out[1] = scale * d1 * rate;
    out[2] = scale * d2 * rate * rate;
}

void bem_kin_eval(const bem_wingbeat *wb, double s, bem_kin *k)
{
    for (int v = 0; v < BEM_NVAR; v++) {
        double val, d1, d2;
        bem_series_eval(&wb->q[v], s, &val, &d1, &d2);
        to_si(si_scale(v), 1.0 / wb->period, val, d1, d2, k->q[v]);
    }
    for (int i = 0; i < BEM_KIN_NTRIG; i++)
        bem_sincos(k->q[BEM_KIN_TRIG_FIRST + i][0], &k->sn[i], &k->cs[i]);
}

void bem_kin_sample_block(const bem_wingbeat *wb, const bem_sampler *sm, int t0, int m, int v0,
                          int nv, bem_kin *k)
{
    double raw[BEM_NVAR][3][BEM_SAMPLER_BLOCK];
    bem_sampler_eval_block(sm, wb->q + v0, nv, t0, m, raw);
    const double rate = 1.0 / wb->period;
    for (int v = 0; v < nv; v++) {
        const double scale = si_scale(v0 + v);
        for (int t = 0; t < m; t++)
            to_si(scale, rate, raw[v][0][t], raw[v][1][t], raw[v][2][t], k[t].q[v0 + v]);
    }
    /* The block's angles in one call, which runs across them. */
    const int first = BEM_KIN_TRIG_FIRST, end = BEM_KIN_TRIG_FIRST + BEM_KIN_NTRIG;
    const int a0 = v0 > first ? v0 : first, a1 = v0 + nv < end ? v0 + nv : end;
    if (a1 <= a0) return;
    double ang[BEM_KIN_NTRIG * BEM_SAMPLER_BLOCK], sn[BEM_KIN_NTRIG * BEM_SAMPLER_BLOCK],
        cs[BEM_KIN_NTRIG * BEM_SAMPLER_BLOCK];
    const size_t na = (size_t)(a1 - a0) * (size_t)m;
    for (int v = a0; v < a1; v++)
        for (int t = 0; t < m; t++) ang[(v - a0) * m + t] = k[t].q[v][0];
    bem_sincos_n(ang, na, sn, cs);
    for (int v = a0; v < a1; v++)
        for (int t = 0; t < m; t++) {
            k[t].sn[v - BEM_KIN_TRIG_FIRST] = sn[(v - a0) * m + t];
            k[t].cs[v - BEM_KIN_TRIG_FIRST] = cs[(v - a0) * m + t];
        }
}

const bem_kin *bem_kin_step(const bem_wingbeat *wb, const bem_sampler *sm, int tau, int v0, int nv,
                            bem_kin blk[BEM_SAMPLER_BLOCK])
{
    const int t = tau % BEM_SAMPLER_BLOCK, left = bem_sampler_steps(sm) - tau;
    if (t == 0)
        bem_kin_sample_block(wb, sm, tau, left < BEM_SAMPLER_BLOCK ? left : BEM_SAMPLER_BLOCK, v0, nv,
                             blk);
    return &blk[t];
}

static void body_translation(const bem_kin *k, int no_body_motion, bem_body_state *b)
{
    for (int i = 0; i < 3; i++) {
        b->x[i] = k->q[BEM_VAR_X + i][0];
        b->dx[i] = no_body_motion ? 0.0 : k->q[BEM_VAR_X + i][1];
        b->ddx[i] = no_body_motion ? 0.0 : k->q[BEM_VAR_X + i][2];
    }
}

void bem_body_state_moved(const bem_kin *k, int no_body_motion, const bem_body_state *of,
                          bem_body_state *b)
{
    b->rb = of->rb;
    body_translation(k, no_body_motion, b);
}

void bem_body_state_from(const bem_kin *k, int no_body_motion, bem_body_state *b)
{
    body_translation(k, no_body_motion, b);
    double c[3], s[3]; /* the instant's own, as the fast kernel's */
    for (int i = 0; i < 3; i++) bem_kin_sincos(k, BEM_VAR_YAW + i, &s[i], &c[i]);
    bem_rot_body_cs(k->q[BEM_VAR_YAW], k->q[BEM_VAR_PITCH], k->q[BEM_VAR_ROLL], c, s, &b->rb);
    if (no_body_motion)
        for (int m = 0; m < 9; m++) b->rb.d1[m] = b->rb.d2[m] = 0.0;
}

void bem_wing_state_from(const bem_kin *k, bem_side side, bem_wing_state *w)
{
    int phi = side == BEM_WING_R ? BEM_VAR_PHI_R : BEM_VAR_PHI_L;
    int theta = side == BEM_WING_R ? BEM_VAR_THETA_R : BEM_VAR_THETA_L;
    int om0 = side == BEM_WING_R ? BEM_VAR_OMEGA0_R : BEM_VAR_OMEGA0_L;
    int omr = side == BEM_WING_R ? BEM_VAR_OMEGAR_R : BEM_VAR_OMEGAR_L;
    bem_rot_stroke(k->q[phi], k->q[theta], &w->stroke);
    for (int i = 0; i < 3; i++) {
        w->omega0[i] = k->q[om0][i];
        w->omegar[i] = k->q[omr][i];
    }
}

void bem_wing_pitch(const bem_wing_state *w, double r_hat, int flat_plate, double omega[3])
{
    double rh = flat_plate ? 0.5 : r_hat;
    for (int i = 0; i < 3; i++) omega[i] = w->omega0[i] + w->omegar[i] * rh;
}

void bem_point_kinematics(const bem_body_state *b, const bem_wing_state *w, bem_side side,
                          const double hinge_r[3], double r, double xc, const double omega[3],
                          double p[3], double v[3], double a[3], double e_c[3], double n[3])
{
    bem_rot ry, wr;
    bem_rot_axis(BEM_AXIS_Y, omega[0], omega[1], omega[2], &ry);
    bem_rot_mul(&w->stroke, &ry, &wr);

    /* Wing-frame point W q with q = (xc, r, 0), and the body-axis offset
     * from the centroid: S (h_R + W q), because h_L = M h_R (MODEL.md §1). */
    const double sy = side == BEM_WING_R ? 1.0 : -1.0;
    double bp[3], bv[3], ba[3];
    for (int i = 0; i < 3; i++) {
        double s = i == 1 ? sy : 1.0;
        bp[i] = s * (hinge_r[i] + wr.r[3 * i] * xc + wr.r[3 * i + 1] * r);
        bv[i] = s * (wr.d1[3 * i] * xc + wr.d1[3 * i + 1] * r);
        ba[i] = s * (wr.d2[3 * i] * xc + wr.d2[3 * i + 1] * r);
    }
    const bem_rot *rb = &b->rb;
    double t0[3], t1[3], t2[3];
    if (p) {
        bem_mat3_vec(rb->r, bp, t0);
        for (int i = 0; i < 3; i++) p[i] = b->x[i] + t0[i];
    }
    if (v) {
        bem_mat3_vec(rb->d1, bp, t0);
        bem_mat3_vec(rb->r, bv, t1);
        for (int i = 0; i < 3; i++) v[i] = b->dx[i] + t0[i] + t1[i];
    }
    if (a) {
        bem_mat3_vec(rb->d2, bp, t0);
        bem_mat3_vec(rb->d1, bv, t1);
        bem_mat3_vec(rb->r, ba, t2);
        for (int i = 0; i < 3; i++) a[i] = b->ddx[i] + t0[i] + 2.0 * t1[i] + t2[i];
    }
    if (e_c) {
        double col[3] = {wr.r[0], sy * wr.r[3], wr.r[6]};
        bem_mat3_vec(rb->r, col, e_c);
    }
    if (n) {
        double col[3] = {wr.r[2], sy * wr.r[5], wr.r[8]};
        bem_mat3_vec(rb->r, col, n);
    }
}
