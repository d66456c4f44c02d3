#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/engine/blade.h"
#include "bemfit/kin/kinematics.h"
#include "bemfit/core/parallel.h"
#include "bemfit/core/constants.h"

#define MN 1e3 /* N to mN */

/* Elements are evaluated CHUNK at a time, so the per-step scratch stays in
 * the first-level cache and its size does not grow with n_e. */
#define CHUNK 256
/* The fast kernel evaluates cos and sin of the local pitch exactly at every
 * PITCH_ANCHOR-th element and by an angle-addition recurrence in between,
 * four interleaved chains of at most 8 steps. Each step adds about one
 * rounding error, so the cosines and sines stay within ~10 ulp (~1e-15) of
 * the exact ones. CHUNK is a multiple of PITCH_ANCHOR, so anchors do not
 * depend on the chunking. */
#define PITCH_ANCHOR 32

typedef struct {
    bem_engine *eng;
    size_t failed;  /* lowest failing wingbeat seen by this thread, or SIZE_MAX */
    bem_error err;  /* its message */
    bem_error tmp;
} batch_slot;

struct bem_engine {
    bem_options opt;
    bem_sampler *sampler;
    size_t n;        /* elements per wing */
    double *mem;     /* every array below, in one allocation */
    /* per element, from the wing shape (MODEL.md §4) */
    double *r_hat;   /* element centres (i + 1/2) / n_e */
    double *c_hat;   /* chord / R at the centres */
    double *xle_hat; /* leading-edge offset / R at the centres */
    double *rh;      /* span coordinate of the local pitch: r_hat, or 1/2 for the flat plate */
    /* per element, for the current wingbeat (SI units) */
    double *r;       /* span position r_i */
    double *xq, *xa; /* chordwise offset x_LE - f c of the points at f_q and f_a */
    double *x0, *x1; /* the same at the leading and trailing edge (chord scan) */
    double *kq;      /* 1/2 rho c dr: sigma_Pa = kq U w_n n, sigma_D0 = kq U u */
    double *ka;      /* -(pi/4) rho c^2 dr: sigma_A = ka (a.n) n */
    /* per element of the current chunk, step and wing */
    double *cs, *sn;              /* cos and sin of the local pitch */
    double *wc, *wn, *an;         /* w.e_c, w.n (m/s) and a(f_a).n (m/s^2) */
    double *ec_ref[3], *n_ref[3]; /* reference kernel: e_c and n, lab */
    double pitch_step;            /* r_hat spacing of the pitch: 1/n_e, 0 for the flat plate */
    bem_chord_element *chord;     /* 2 n_e: the elements a chord sweep hands its visitor */
    /* bem_engine_sums_batch, started on first use */
    bem_workers *workers;
    batch_slot *slots;            /* one per thread; slot 0 is this engine */
    const bem_wingbeat *batch_wb; /* the batch in progress */
    bem_sums *batch_out;
    /* extra regressors (terms.h), evaluated when n_effects > 0 */
    int n_effects;
    int element_effects;          /* some of them are per element (the rest per wingbeat) */
    bem_term terms[BEM_MAX_EXTRA];/* shallow copies: user expressions stay the caller's */
    double mean_chord_hat;        /* mean chord / R of the shape, for the tip separation */
};

void bem_options_default(bem_options *o)
{
    o->n_t = BEM_DEFAULT_STEPS;
    o->n_e = BEM_DEFAULT_ELEMENTS;
    o->f_q = BEM_DEFAULT_CHORD;
    o->flat_plate = 0;
    o->no_body_motion = 0;
    o->kernel = BEM_KERNEL_FAST;
    o->threads = 1;
}

bem_status bem_options_check(const bem_options *o, bem_error *err)
{
    if (o->n_t < 1 || o->n_t > 1000000)
        return bem_error_set(err, BEM_ERR_RANGE, "steps: expected an integer in 1..1000000, got %d",
                             o->n_t);
    if (o->n_e < 1 || o->n_e > 1000000)
        return bem_error_set(err, BEM_ERR_RANGE,
                             "elements: expected an integer in 1..1000000, got %d", o->n_e);
    if (!(o->f_q >= 0.0 && o->f_q <= 1.0))
        return bem_error_set(err, BEM_ERR_RANGE,
                             "chord: expected a chord fraction in [0, 1], got %g", o->f_q);
    if (o->kernel != BEM_KERNEL_FAST && o->kernel != BEM_KERNEL_REFERENCE)
        return bem_error_set(err, BEM_ERR_RANGE, "kernel: expected fast or reference, got %d",
                             (int)o->kernel);
    if (o->threads < 1 || o->threads > BEM_MAX_THREADS)
        return bem_error_set(err, BEM_ERR_RANGE, "threads: expected an integer in 1..%d, got %d",
                             BEM_MAX_THREADS, o->threads);
    return BEM_OK;
}

void bem_engine_free(bem_engine *e)
{
    if (!e) return;
    bem_workers_free(e->workers);
    if (e->slots)
        for (int i = 1; i < e->opt.threads; i++) bem_engine_free(e->slots[i].eng);
    free(e->slots);
    bem_sampler_free(e->sampler);
    free(e->mem);
    free(e->chord);
    free(e);
}

/* An engine with its arrays allocated and the element centres set. */
static bem_engine *engine_alloc(const bem_options *o)
{
    bem_engine *e = calloc(1, sizeof *e);
    if (!e) return NULL;
    e->opt = *o;
    const size_t n = (size_t)o->n_e;
    e->n = n;
    e->sampler = bem_sampler_new(o->n_t);
    e->mem = malloc((11 * n + 11 * CHUNK) * sizeof *e->mem);
    e->chord = malloc(2 * n * sizeof *e->chord);
    if (!e->sampler || !e->mem || !e->chord) {
        bem_engine_free(e);
        return NULL;
    }
    double *p = e->mem;
    double **per_element[] = {&e->r_hat, &e->c_hat, &e->xle_hat, &e->rh, &e->r,
                              &e->xq,    &e->xa,    &e->x0,      &e->x1,
                              &e->kq,    &e->ka};
    for (size_t k = 0; k < sizeof per_element / sizeof *per_element; k++, p += n)
        *per_element[k] = p;
    double **per_chunk[] = {&e->cs,        &e->sn,       &e->wc,       &e->wn,
                            &e->an,        &e->ec_ref[0], &e->ec_ref[1], &e->ec_ref[2],
                            &e->n_ref[0],  &e->n_ref[1],  &e->n_ref[2]};
    for (size_t k = 0; k < sizeof per_chunk / sizeof *per_chunk; k++, p += CHUNK)
        *per_chunk[k] = p;
    for (size_t i = 0; i < n; i++) {
        e->r_hat[i] = ((double)i + 0.5) / (double)n;
        e->rh[i] = o->flat_plate ? 0.5 : e->r_hat[i];
    }
    e->pitch_step = o->flat_plate ? 0.0 : 1.0 / (double)n;
    return e;
}

bem_engine *bem_engine_new(const bem_options *o, const bem_wing_shape *shape, bem_error *err)
{
    if (bem_options_check(o, err) != BEM_OK) return NULL;
    if (bem_wing_shape_check(shape, "wing shape", err) != BEM_OK) return NULL;
    bem_engine *e = engine_alloc(o);
    if (!e) {
        bem_error_set(err, BEM_ERR_NOMEM, "out of memory allocating %d blade elements", o->n_e);
        return NULL;
    }
    for (size_t i = 0; i < e->n; i++)
        bem_wing_shape_at(shape, e->r_hat[i], &e->c_hat[i], &e->xle_hat[i]);
    e->mean_chord_hat = bem_wing_shape_mean_chord(shape);
    return e;
}

const bem_options *bem_engine_options(const bem_engine *e) { return &e->opt; }

/* Per-element constants of one wingbeat. The products are formed in the
 * order of the plain formulas of MODEL.md §4 and §6. */
static void engine_begin(bem_engine *e, const bem_wingbeat *wb)
{
    const double R = wb->length, dr = R / e->opt.n_e, rho = wb->rho;
    for (size_t i = 0; i < e->n; i++) {
        const double c = e->c_hat[i] * R, xle = e->xle_hat[i] * R;
        e->r[i] = e->r_hat[i] * R;
        e->xq[i] = xle - e->opt.f_q * c;
        e->xa[i] = xle - BEM_ADDED_MASS_CHORD * c;
        e->x0[i] = xle;
        e->x1[i] = xle - c;
        e->kq[i] = 0.5 * rho * c * dr;
        e->ka[i] = -(BEM_PI / 4.0) * rho * c * c * dr;
    }
}

/* ---- the flow at the elements of one wing at one time step ----
 *
 * Both kernels produce, per element, w_c = w.e_c and w_n = w.n of the
 * relative air velocity w = -v(f_q) and the normal acceleration a(f_a).n
 * (MODEL.md §6 needs nothing else of the kinematics), together with the
 * element's axes e_c and n resolved in a frame whose axes, in lab
 * coordinates, are the columns of `frame`. The force terms are then formed
 * and summed in that frame by code shared by both kernels, and turned into
 * lab axes once per step. */

/* The body at one time step as the fast kernel needs it: R_b, and the
 * angular velocity, its rate and the centroid's velocity and acceleration in
 * body axes (all zero under the no-body-motion ablation, MODEL.md §5). */
typedef struct {
    double r[9];
    double om[3], dom[3];
    double vel[3], acc[3];
} body_step;

/* R_b = F Rz(psi) Ry(chi) Rx(eta) (MODEL.md §1) from its angles, and the
 * body-axis angular velocity R_b^T dR_b/dt = [om]x of the Euler rates,
 *   om = (eta' - s_chi psi', c_eta chi' + s_eta c_chi psi', c_eta c_chi psi' - s_eta chi'),
 * with its time derivative. The full state b, with the derivatives of R_b as
 * matrices, is formed only when full (reference kernel, hidden effects). */
static void body_prepare(const bem_engine *e, const bem_kin *k, int full, bem_body_state *b,
                         body_step *bs)
{
    if (full) bem_body_state_from(k, e->opt.no_body_motion, b);
    const double *psi = k->q[BEM_VAR_YAW], *chi = k->q[BEM_VAR_PITCH], *eta = k->q[BEM_VAR_ROLL];
    const double sp = sin(psi[0]), cp = cos(psi[0]), sc = sin(chi[0]), cc = cos(chi[0]);
    const double se = sin(eta[0]), ce = cos(eta[0]);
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
    for (int i = 0; i < 3; i++) {
        double v = 0.0, a = 0.0;
        for (int m = 0; m < 3; m++) {
            v += r[3 * m + i] * k->q[BEM_VAR_X + m][1];
            a += r[3 * m + i] * k->q[BEM_VAR_X + m][2];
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

typedef struct {
    bem_side side;
    bem_wing_state w;   /* reference kernel: all of it; fast kernel: the pitch only */
    double frame[9];
    /* fast kernel: see step_prepare */
    double vx0, vxr, vz0, vzr, rate;     /* hinge-and-span velocity terms, pitch-axis rate */
    double ax0, axr, az0, azr;           /* the same for the acceleration */
    double hxx, hxz, hzx;                /* H_xx - H_zz, H_xz, H_zx */
    double alpha[5], beta[5]; /* twist recurrence, q = 1..4: 1 - cos(q delta), sin(q delta) */
} wing_step;

typedef struct {
    int planar;                 /* e_c = (c, 0, -s), n = (s, 0, c) from the pitch */
    const double *cs, *sn;      /* planar: c and s */
    const double *ec[3], *n[3]; /* otherwise: the axes' components */
    const double *wc, *wn, *an;
} wing_flow;

static void flow_axes(const wing_flow *fl, size_t k, double ec[3], double n[3])
{
    if (fl->planar) {
        ec[0] = fl->cs[k], ec[1] = 0.0, ec[2] = -fl->sn[k];
        n[0] = fl->sn[k], n[1] = 0.0, n[2] = fl->cs[k];
        return;
    }
    for (int i = 0; i < 3; i++) {
        ec[i] = fl->ec[i][k];
        n[i] = fl->n[i][k];
    }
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
        sh = sin(x);
        ch = cos(x);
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
static void step_prepare(const bem_engine *e, const bem_wingbeat *wb, const bem_kin *k,
                         const body_step *bs, bem_side side, wing_step *ws)
{
    ws->side = side;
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
    const double sf = sin(phi[0]), cf = cos(phi[0]), st = sin(theta[0]), ct = cos(theta[0]);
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
    const double hs[3] = {wb->hinge[0], sy * wb->hinge[1], wb->hinge[2]}; /* S h_R */
    double pv[3], pa[3], t1[3], t2[3], t3[3];
    cross(bs->om, hs, t1);
    cross(bs->dom, hs, t2);
    cross(bs->om, t1, t3);
    for (int i = 0; i < 3; i++) {
        pv[i] = bs->vel[i] + t1[i];
        pa[i] = bs->acc[i] + t2[i] + t3[i];
    }
    pv[1] *= sy;
    pa[1] *= sy;
    ws->vx0 = B[0] * pv[0] + B[3] * pv[1] + B[6] * pv[2];
    ws->vz0 = B[2] * pv[0] + B[5] * pv[1] + B[8] * pv[2];
    ws->ax0 = B[0] * pa[0] + B[3] * pa[1] + B[6] * pa[2];
    ws->az0 = B[2] * pa[0] + B[5] * pa[1] + B[8] * pa[2];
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

/* cos and sin of omega(r_hat) = omega0 + omegar r_hat at elements j0..j0+m-1
 * (j0 a multiple of PITCH_ANCHOR). Exact at each anchor; in between,
 * cos/sin(x + q delta) = cos/sin x - (alpha_q cos/sin x -/+ beta_q sin/cos x),
 * the form that loses least to rounding when delta is small (Press et al.,
 * Numerical Recipes, §5.4), as four interleaved chains of steps 4 delta so
 * that the recurrence does not serialise the loop. */
static void pitch_cos_sin(const wing_step *ws, const double *rh, size_t m, double *restrict cs,
                          double *restrict sn)
{
    const double om0 = ws->w.omega0[0], omr = ws->w.omegar[0];
    const double a4 = ws->alpha[4], b4 = ws->beta[4];
    for (size_t a = 0; a < m; a += PITCH_ANCHOR) {
        const size_t end = m - a < PITCH_ANCHOR ? m : a + PITCH_ANCHOR;
        const double om = om0 + omr * rh[a], c = cos(om), s = sin(om);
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

/* w_c, w_n and a.n of MODEL.md §6 by the reduced forms above. */
static void flow_fast_elements(const wing_step *ws, size_t m, const double *restrict cs,
                               const double *restrict sn, const double *restrict rh,
                               const double *restrict r, const double *restrict xq,
                               const double *restrict xa, double *restrict wc,
                               double *restrict wn, double *restrict an)
{
    const double vx0 = ws->vx0, vxr = ws->vxr, vz0 = ws->vz0, vzr = ws->vzr, rate = ws->rate;
    const double ax0 = ws->ax0, axr = ws->axr, az0 = ws->az0, azr = ws->azr;
    const double hxx = ws->hxx, hxz = ws->hxz, hzx = ws->hzx;
    const double d1_0 = ws->w.omega0[1], d1_r = ws->w.omegar[1];
    const double d2_0 = ws->w.omega0[2], d2_r = ws->w.omegar[2];
    for (size_t k = 0; k < m; k++) {
        const double c = cs[k], s = sn[k];
        const double om1 = d1_0 + d1_r * rh[k], om2 = d2_0 + d2_r * rh[k];
        const double vx = vx0 + r[k] * vxr, vz = vz0 + r[k] * vzr;
        const double ax = ax0 + r[k] * axr, az = az0 + r[k] * azr;
        wc[k] = s * vz - c * vx;
        wn[k] = (rate + om1) * xq[k] - (s * vx + c * vz);
        an[k] = s * ax + c * az + xa[k] * (s * c * hxx - s * s * hxz + c * c * hzx - om2);
    }
}

/* The change of w_n of the form above when the chord offset of an element
 * at pitch coordinate rh changes by dx: d w_n / d x_c = W_xz + omega' (w_c
 * does not depend on x_c). */
static double flow_fast_dwn(const wing_step *ws, double rh, double dx)
{
    return (ws->rate + (ws->w.omega0[1] + ws->w.omegar[1] * rh)) * dx;
}

static void flow_fast(bem_engine *e, const wing_step *ws, const double *xq, size_t j0, size_t m,
                      wing_flow *fl)
{
    pitch_cos_sin(ws, e->rh + j0, m, e->cs, e->sn);
    flow_fast_elements(ws, m, e->cs, e->sn, e->rh + j0, e->r + j0, xq + j0, e->xa + j0, e->wc,
                       e->wn, e->an);
    *fl = (wing_flow){.planar = 1, .cs = e->cs, .sn = e->sn, .wc = e->wc, .wn = e->wn, .an = e->an};
}

/* The reference kernel: every point through the public, generic path. */
static void flow_reference(bem_engine *e, const bem_wingbeat *wb, const bem_body_state *b,
                           const wing_step *ws, const double *xq, size_t j0, size_t m,
                           wing_flow *fl)
{
    for (size_t k = 0; k < m; k++) {
        const size_t j = j0 + k;
        double omega[3], vq[3], aa[3], ec[3], n[3];
        bem_wing_pitch(&ws->w, e->r_hat[j], e->opt.flat_plate, omega);
        bem_point_kinematics(b, &ws->w, ws->side, wb->hinge, e->r[j], xq[j], omega, NULL, vq,
                             NULL, ec, n);
        bem_point_kinematics(b, &ws->w, ws->side, wb->hinge, e->r[j], e->xa[j], omega, NULL, NULL,
                             aa, NULL, NULL);
        e->wc[k] = -(vq[0] * ec[0] + vq[1] * ec[1] + vq[2] * ec[2]);
        e->wn[k] = -(vq[0] * n[0] + vq[1] * n[1] + vq[2] * n[2]);
        e->an[k] = aa[0] * n[0] + aa[1] * n[1] + aa[2] * n[2];
        for (int i = 0; i < 3; i++) {
            e->ec_ref[i][k] = ec[i];
            e->n_ref[i][k] = n[i];
        }
    }
    *fl = (wing_flow){.ec = {e->ec_ref[0], e->ec_ref[1], e->ec_ref[2]},
                      .n = {e->n_ref[0], e->n_ref[1], e->n_ref[2]},
                      .wc = e->wc,
                      .wn = e->wn,
                      .an = e->an};
}

/* The flow at the points of elements j0..j0+m-1 whose chordwise offsets are
 * xq[j0..j0+m) (e->xq for the reference point f_q). */
static void flow_eval(bem_engine *e, const bem_wingbeat *wb, const bem_body_state *b,
                      const wing_step *ws, const double *xq, size_t j0, size_t m, wing_flow *fl)
{
    if (e->opt.kernel == BEM_KERNEL_REFERENCE) flow_reference(e, wb, b, ws, xq, j0, m, fl);
    else flow_fast(e, ws, xq, j0, m, fl);
}

/* acc[i] += frame x[i] for the three vectors x given in frame components. */
static void frame_add(const double frame[9], double x[3][3], double *acc[3])
{
    for (int v = 0; v < 3; v++)
        for (int i = 0; i < 3; i++)
            acc[v][i] += frame[3 * i] * x[v][0] + frame[3 * i + 1] * x[v][1] +
                         frame[3 * i + 2] * x[v][2];
}

/* ---- stroke averages (MODEL.md §6-§7) ---- */

/* sigma_Pa = q w_n n, sigma_D0 = q u = q (w_c e_c + w_n n), sigma_A = ka (a.n) n
 * with q = 1/2 rho c dr U (MODEL.md §6), summed over the m elements of a
 * planar flow into x (frame axes). Even and odd elements go to two partial
 * sums, added at the end: a fixed order, the same on every run and for any
 * thread count. With GCC and Clang the two partial sums are the lanes of
 * vector registers (the compiler will not form them itself, as that would
 * reorder the sums); the plain loop below computes the same, bitwise. */
#if defined(__GNUC__)
typedef double lane2 __attribute__((vector_size(16)));

static lane2 load2(const double *p)
{
    lane2 v;
    memcpy(&v, p, sizeof v);
    return v;
}
#endif

static void sum_planar(size_t m, const double *restrict kq, const double *restrict ka,
                       const double *restrict wc, const double *restrict wn,
                       const double *restrict an, const double *restrict cs,
                       const double *restrict sn, double x[3][3])
{
    double px[2] = {0}, pz[2] = {0}, dx[2] = {0}, dz[2] = {0}, ax[2] = {0}, az[2] = {0};
    size_t k = 0;
#if defined(__GNUC__)
    lane2 vpx = {0, 0}, vpz = vpx, vdx = vpx, vdz = vpx, vax = vpx, vaz = vpx;
    for (; k + 2 <= m; k += 2) {
        const lane2 c = load2(cs + k), s = load2(sn + k), w_c = load2(wc + k), w_n = load2(wn + k);
        const lane2 u2 = w_c * w_c + w_n * w_n, u = {sqrt(u2[0]), sqrt(u2[1])};
        const lane2 q = load2(kq + k) * u, qn = q * w_n, a = load2(ka + k) * load2(an + k);
        vpx += qn * s;
        vpz += qn * c;
        vdx += q * (w_c * c + w_n * s);
        vdz += q * (w_n * c - w_c * s);
        vax += a * s;
        vaz += a * c;
    }
    for (int l = 0; l < 2; l++) {
        px[l] = vpx[l], pz[l] = vpz[l], dx[l] = vdx[l];
        dz[l] = vdz[l], ax[l] = vax[l], az[l] = vaz[l];
    }
#else
    for (; k + 2 <= m; k += 2)
        for (size_t l = 0; l < 2; l++) {
            const double c = cs[k + l], s = sn[k + l], w_c = wc[k + l], w_n = wn[k + l];
            const double q = kq[k + l] * sqrt(w_c * w_c + w_n * w_n);
            const double qn = q * w_n, a = ka[k + l] * an[k + l];
            px[l] += qn * s;
            pz[l] += qn * c;
            dx[l] += q * (w_c * c + w_n * s);
            dz[l] += q * (w_n * c - w_c * s);
            ax[l] += a * s;
            az[l] += a * c;
        }
#endif
    if (k < m) {
        const double c = cs[k], s = sn[k], w_c = wc[k], w_n = wn[k];
        const double q = kq[k] * sqrt(w_c * w_c + w_n * w_n);
        const double qn = q * w_n, a = ka[k] * an[k];
        px[0] += qn * s;
        pz[0] += qn * c;
        dx[0] += q * (w_c * c + w_n * s);
        dz[0] += q * (w_n * c - w_c * s);
        ax[0] += a * s;
        az[0] += a * c;
    }
    x[0][0] += px[0] + px[1];
    x[0][2] += pz[0] + pz[1];
    x[1][0] += dx[0] + dx[1];
    x[1][2] += dz[0] + dz[1];
    x[2][0] += ax[0] + ax[1];
    x[2][2] += az[0] + az[1];
}

/* The same for any flow, one element at a time. */
static void sum_elements(const bem_engine *e, const wing_flow *fl, size_t j0, size_t m,
                         double x[3][3])
{
    if (fl->planar) {
        sum_planar(m, e->kq + j0, e->ka + j0, fl->wc, fl->wn, fl->an, fl->cs, fl->sn, x);
        return;
    }
    for (size_t k = 0; k < m; k++) {
        const double w_c = fl->wc[k], w_n = fl->wn[k];
        const double q = e->kq[j0 + k] * sqrt(w_c * w_c + w_n * w_n);
        const double qn = q * w_n, a = e->ka[j0 + k] * fl->an[k];
        double ec[3], n[3];
        flow_axes(fl, k, ec, n);
        for (int i = 0; i < 3; i++) {
            x[0][i] += qn * n[i];
            x[1][i] += q * (w_c * ec[i] + w_n * n[i]);
            x[2][i] += a * n[i];
        }
    }
}

/* sigma_A alone into x[2] (frame axes): what a chord sweep needs of the
 * sums, as the quasi-steady terms depend on the chord point. */
static void sum_added_mass(const bem_engine *e, const wing_flow *fl, size_t j0, size_t m,
                           double x[3][3])
{
    for (size_t k = 0; k < m; k++) {
        const double a = e->ka[j0 + k] * fl->an[k];
        double ec[3], n[3];
        flow_axes(fl, k, ec, n);
        for (int i = 0; i < 3; i++) x[2][i] += a * n[i];
    }
}

static int all_finite(const double *x, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(x[i])) return 0;
    return 1;
}

/* ---- hidden-effect regressors (effects.h) ---- */

static void copy_effects(bem_engine *to, const bem_engine *from)
{
    to->n_effects = from->n_effects;
    to->element_effects = from->element_effects;
    memcpy(to->terms, from->terms, sizeof to->terms);
    to->mean_chord_hat = from->mean_chord_hat;
}

bem_status bem_engine_set_terms(bem_engine *e, const bem_term *terms, int n, bem_error *err)
{
    if (n < 0 || n > BEM_MAX_EXTRA)
        return bem_error_set(err, BEM_ERR_RANGE, "terms: expected 0..%d of them, got %d",
                             BEM_MAX_EXTRA, n);
    for (int q = 0; q < n; q++) {
        if (terms[q].catalogue && !bem_effect_info_of(terms[q].effect))
            return bem_error_set(err, BEM_ERR_RANGE, "terms: unknown effect id %d",
                                 (int)terms[q].effect);
        for (int p = 0; p < q; p++)
            if (strcmp(terms[p].name, terms[q].name) == 0)
                return bem_error_set(err, BEM_ERR_RANGE, "terms: '%s' given twice", terms[q].name);
    }
    e->n_effects = n;
    e->element_effects = 0;
    memset(e->terms, 0, sizeof e->terms);
    for (int q = 0; q < n; q++) {
        e->terms[q] = terms[q];
        if (!bem_term_is_wingbeat(&terms[q])) e->element_effects = 1;
    }
    if (e->slots)
        for (int i = 1; i < e->opt.threads; i++) copy_effects(e->slots[i].eng, e);
    return BEM_OK;
}

bem_status bem_engine_set_effects(bem_engine *e, const bem_effect_id *ids, int n, bem_error *err)
{
    if (n < 0 || n > BEM_MAX_EFFECTS)
        return bem_error_set(err, BEM_ERR_RANGE, "effects: expected 0..%d of them, got %d",
                             BEM_MAX_EFFECTS, n);
    bem_term t[BEM_MAX_EFFECTS];
    memset(t, 0, sizeof t);
    for (int q = 0; q < n; q++) {
        const bem_effect_info *info = bem_effect_info_of(ids[q]);
        if (!info)
            return bem_error_set(err, BEM_ERR_RANGE, "effects: unknown effect id %d", (int)ids[q]);
        t[q].catalogue = 1;
        t[q].effect = ids[q];
        snprintf(t[q].name, sizeof t[q].name, "%s", info->name);
    }
    return bem_engine_set_terms(e, t, n, err);
}

int bem_engine_terms(const bem_engine *e, const bem_term **terms)
{
    if (terms) *terms = e->terms;
    return e->n_effects;
}

/* Regressors of elements j0..j0+m-1, added to acc[effect][axis] in lab axes
 * (N): the element layer of the state is formed from what the kernel
 * computed, so the effects cost no second pass over the kinematics. */
static void effect_elements(const bem_engine *e, const wing_step *ws, const wing_flow *fl,
                            size_t j0, size_t m, double dr, bem_element_state *st,
                            double acc[][3])
{
    for (size_t k = 0; k < m; k++) {
        const size_t j = j0 + k;
        double ec_f[3], n_f[3], ec[3], n[3], omega[3];
        flow_axes(fl, k, ec_f, n_f);
        bem_mat3_vec(ws->frame, ec_f, ec);
        bem_mat3_vec(ws->frame, n_f, n);
        for (int i = 0; i < 3; i++) omega[i] = ws->w.omega0[i] + ws->w.omegar[i] * e->rh[j];
        bem_element_state_element(st, e->r_hat[j], e->c_hat[j], dr, omega, ec, n, fl->wc[k],
                                  fl->wn[k], fl->an[k]);
        for (int q = 0; q < e->n_effects; q++) {
            double f[3];
            bem_term_element(&e->terms[q], st, f);
            for (int i = 0; i < 3; i++) acc[q][i] += f[i];
        }
    }
}

/* Stroke averages of the regressors into out (mN); wingbeat-level effects
 * add their force once, half to each wing. */
static void effect_finish(const bem_engine *e, const bem_element_state *st, const bem_wingbeat *wb,
                          double acc[][2][3], double scale, bem_sums *out)
{
    out->n_extra = e->n_effects;
    for (int q = 0; q < BEM_MAX_EXTRA; q++) {
        const int on = q < e->n_effects;
        double f[3] = {0.0, 0.0, 0.0};
        if (on) bem_term_wingbeat(&e->terms[q], st, wb, f);
        out->extra_id[q] = on && e->terms[q].catalogue ? e->terms[q].effect : (bem_effect_id)0;
        for (int side = 0; side < 2; side++)
            for (int i = 0; i < 3; i++)
                out->extra[q][side][i] = on ? acc[q][side][i] * scale + 0.5 * f[i] * MN : 0.0;
    }
}

/* The elements of one chunk of a wing as a chord sweep hands them on (see
 * bem_chord_element), from the flow fl at their leading edges. The
 * reference kernel's second flow, at the trailing edges, overwrites fl. */
static void chord_elements(bem_engine *e, const bem_wingbeat *wb, const bem_body_state *b,
                           const wing_step *ws, const double u[2][3], size_t j0, size_t m,
                           wing_flow *fl, bem_chord_element *o)
{
    for (size_t i = 0; i < m; i++) {
        o[i].q = e->kq[j0 + i] * MN;
        o[i].w_c = fl->wc[i];
        o[i].w_n = fl->wn[i];
    }
    if (fl->planar) {
        for (size_t i = 0; i < m; i++) {
            const size_t j = j0 + i;
            o[i].dw_n = flow_fast_dwn(ws, e->rh[j], e->x1[j] - e->x0[j]);
            o[i].c = fl->cs[i];
            o[i].s = fl->sn[i];
        }
        return;
    }
    for (size_t i = 0; i < m; i++) {
        double ec[3], nv[3];
        flow_axes(fl, i, ec, nv);
        o[i].c = ec[0] * u[0][0] + ec[1] * u[0][1] + ec[2] * u[0][2];
        o[i].s = nv[0] * u[0][0] + nv[1] * u[0][1] + nv[2] * u[0][2];
    }
    flow_eval(e, wb, b, ws, e->x1, j0, m, fl);
    for (size_t i = 0; i < m; i++) o[i].dw_n = fl->wn[i] - o[i].w_n;
}

/* The stroke averages of wb with the quasi-steady point at the offsets xq
 * (e->xq for f_q). With visit, at every step the elements of both wings go
 * to visit instead, at their leading edges (xq must then be e->x0), and of
 * the blade-element sums only Sigma_A is formed. */
static bem_status sweep(bem_engine *e, const bem_wingbeat *wb, const double *xq,
                        bem_chord_visit_fn visit, void *ctx, bem_sums *out, bem_error *err)
{
    const int n_t = e->opt.n_t;
    double pa[2][3] = {{0}}, d0[2][3] = {{0}}, am[2][3] = {{0}}, acc[3] = {0}, att[3] = {0};
    double extra[BEM_MAX_EXTRA][2][3] = {{{0}}};
    const double dr = wb->length / e->opt.n_e;
    bem_element_state est;
    if (e->n_effects) bem_element_state_wingbeat(&est, wb, e->mean_chord_hat, n_t);
    engine_begin(e, wb);
    for (int tau = 0; tau < n_t; tau++) {
        bem_kin k;
        bem_body_state b;
        body_step bs;
        double basis[2][2][3];
        bem_kin_sample(wb, e->sampler, tau, &k);
        body_prepare(e, &k, e->opt.kernel == BEM_KERNEL_REFERENCE || e->element_effects, &b, &bs);
        if (e->element_effects) bem_element_state_step(&est, &b, (double)tau / n_t);
        for (int i = 0; i < 3; i++) {
            acc[i] += k.q[BEM_VAR_X + i][2];
            att[i] += k.q[BEM_VAR_YAW + i][0];
        }
        for (int side = 0; side < 2; side++) {
            wing_step ws;
            double x[3][3] = {{0}}, xe[BEM_MAX_EXTRA][3], u[2][3];
            if (e->n_effects) memset(xe, 0, sizeof xe); /* not in every step without them */
            step_prepare(e, wb, &k, &bs, (bem_side)side, &ws);
            if (e->element_effects) bem_element_state_wing(&est, &k, &b, (bem_side)side);
            for (size_t j0 = 0; j0 < e->n; j0 += CHUNK) {
                const size_t m = e->n - j0 < CHUNK ? e->n - j0 : CHUNK;
                wing_flow fl;
                flow_eval(e, wb, &b, &ws, xq, j0, m, &fl);
                if (visit) sum_added_mass(e, &fl, j0, m, x);
                else sum_elements(e, &fl, j0, m, x);
                if (e->element_effects) effect_elements(e, &ws, &fl, j0, m, dr, &est, xe);
                if (!visit) continue;
                if (j0 == 0) { /* the basis: the frame's x and z axes, or the first element's axes */
                    if (fl.planar) {
                        const double u1[3] = {1.0, 0.0, 0.0}, u2[3] = {0.0, 0.0, 1.0};
                        memcpy(u[0], u1, sizeof u1);
                        memcpy(u[1], u2, sizeof u2);
                    } else {
                        flow_axes(&fl, 0, u[0], u[1]);
                    }
                    bem_mat3_vec(ws.frame, u[0], basis[side][0]);
                    bem_mat3_vec(ws.frame, u[1], basis[side][1]);
                }
                chord_elements(e, wb, &b, &ws, (const double(*)[3])u, j0, m, &fl,
                               e->chord + (size_t)side * e->n + j0);
            }
            for (int q = 0; q < e->n_effects; q++)
                for (int i = 0; i < 3; i++) extra[q][side][i] += xe[q][i];
            frame_add(ws.frame, x, (double *[3]){pa[side], d0[side], am[side]});
        }
        if (visit)
            visit(ctx, (const double(*)[2][3])basis, e->chord);
    }
    const double scale = MN / n_t;
    for (int side = 0; side < 2; side++)
        for (int i = 0; i < 3; i++) {
            out->pa[side][i] = pa[side][i] * scale;
            out->d0[side][i] = d0[side][i] * scale;
            out->am[side][i] = am[side][i] * scale;
        }
    /* F_meas = m (mean d2X_b/dt2 - g), g = (0, 0, -g0): MODEL.md §7. The
     * true body acceleration is used even under the no-body-motion ablation,
     * which changes the model, not the measurement. */
    out->fmeas_from_file = wb->has_force;
    for (int i = 0; i < 3; i++) {
        double f = wb->has_force ? wb->force[i]
                                 : wb->mass * (acc[i] / n_t + (i == 2 ? BEM_G0 : 0.0));
        out->fmeas[i] = f * MN;
        out->att_mean[i] = att[i] / n_t / BEM_DEG;
    }
    effect_finish(e, &est, wb, extra, scale, out);
    if (!all_finite(&out->pa[0][0], 18) || !all_finite(out->fmeas, 3) ||
        !all_finite(&out->extra[0][0][0], 6 * (size_t)BEM_MAX_EXTRA))
        return bem_error_set(err, BEM_ERR_NUMERIC, "blade-element sums are not finite");
    return BEM_OK;
}

bem_status bem_engine_sums(bem_engine *e, const bem_wingbeat *wb, bem_sums *out, bem_error *err)
{
    return sweep(e, wb, e->xq, NULL, NULL, out, err);
}

bem_status bem_engine_chord_sweep(bem_engine *e, const bem_wingbeat *wb, bem_chord_visit_fn visit,
                                  void *ctx, bem_sums *out, bem_error *err)
{
    return sweep(e, wb, e->x0, visit, ctx, out, err);
}

/* ---- many wingbeats on several threads ---- */

static void batch_one(void *p, int worker, size_t i)
{
    bem_engine *e = p;
    batch_slot *s = &e->slots[worker];
    if (bem_engine_sums(s->eng, &e->batch_wb[i], &e->batch_out[i], &s->tmp) != BEM_OK &&
        i < s->failed) {
        s->failed = i;
        s->err = s->tmp;
    }
}

/* The threads and one helper engine per extra thread, copies of e. */
static bem_status batch_start(bem_engine *e, bem_error *err)
{
    const int nt = e->opt.threads;
    bem_status st = BEM_OK;
    e->slots = calloc((size_t)nt, sizeof *e->slots);
    if (!e->slots) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for %d threads", nt);
    e->slots[0].eng = e;
    bem_options one = e->opt;
    one.threads = 1;
    for (int i = 1; i < nt && st == BEM_OK; i++) {
        bem_engine *h = engine_alloc(&one);
        e->slots[i].eng = h;
        if (!h) {
            st = bem_error_set(err, BEM_ERR_NOMEM,
                               "out of memory for the blade elements of thread %d", i + 1);
            break;
        }
        memcpy(h->c_hat, e->c_hat, e->n * sizeof *h->c_hat);
        memcpy(h->xle_hat, e->xle_hat, e->n * sizeof *h->xle_hat);
        copy_effects(h, e);
    }
    if (st == BEM_OK && !(e->workers = bem_workers_new(nt, err)))
        st = err ? err->code : BEM_ERR_NOMEM;
    if (st != BEM_OK) {
        for (int i = 1; i < nt; i++) bem_engine_free(e->slots[i].eng);
        free(e->slots);
        e->slots = NULL;
    }
    return st;
}

bem_status bem_engine_sums_start(bem_engine *e, size_t n, const bem_wingbeat *wb, bem_sums *out,
                                 bem_error *err)
{
    if (!e->workers) {
        bem_status st = batch_start(e, err);
        if (st != BEM_OK) return st;
    }
    for (int i = 0; i < e->opt.threads; i++) e->slots[i].failed = SIZE_MAX;
    e->batch_wb = wb;
    e->batch_out = out;
    bem_workers_start(e->workers, n, batch_one, e);
    return BEM_OK;
}

bem_status bem_engine_sums_finish(bem_engine *e, size_t *failed, bem_error *err)
{
    if (!e->workers) return BEM_OK; /* no batch was started */
    bem_workers_wait(e->workers);
    const batch_slot *first = NULL;
    for (int i = 0; i < e->opt.threads; i++)
        if (e->slots[i].failed != SIZE_MAX && (!first || e->slots[i].failed < first->failed))
            first = &e->slots[i];
    if (!first) return BEM_OK;
    if (failed) *failed = first->failed;
    if (err) *err = first->err;
    return first->err.code;
}

bem_status bem_engine_sums_batch(bem_engine *e, size_t n, const bem_wingbeat *wb, bem_sums *out,
                                 size_t *failed, bem_error *err)
{
    bem_status st = bem_engine_sums_start(e, n, wb, out, err);
    if (st != BEM_OK) {
        if (failed) *failed = 0;
        return st;
    }
    return bem_engine_sums_finish(e, failed, err);
}

/* ---- time histories (MODEL.md §6) ---- */

typedef struct {
    double c_pa, c_d0;
    size_t j_mid;
    double alpha_mid;    /* deg */
    bem_alpha_hist *hist;
} history_ctx;

/* Lift, drag and added mass over elements j0..j0+m-1, frame axes, N. */
static void history_elements(const bem_engine *e, const wing_flow *fl, size_t j0, size_t m,
                             history_ctx *h, double x[3][3])
{
    for (size_t k = 0; k < m; k++) {
        const double wc = fl->wc[k], wn = fl->wn[k];
        const double U = sqrt(wc * wc + wn * wn), q = e->kq[j0 + k] * U;
        const double alpha = atan2(fabs(wn), fabs(wc));
        double ec[3], n[3], pa[3], u[3], d0[3], amv[3], qs[3];
        flow_axes(fl, k, ec, n);
        for (int i = 0; i < 3; i++) {
            u[i] = wc * ec[i] + wn * n[i];
            pa[i] = q * wn * n[i];
            d0[i] = q * u[i];
            amv[i] = e->ka[j0 + k] * fl->an[k] * n[i];
        }
        /* The pressure term splits along u^ = u / U (u^ = 0 where U = 0). */
        double kd = 0.0;
        if (U > 0.0) kd = (pa[0] * u[0] + pa[1] * u[1] + pa[2] * u[2]) / (U * U);
        for (int i = 0; i < 3; i++) {
            const double d_p = kd * u[i], l_p = pa[i] - d_p;
            x[0][i] += h->c_pa * l_p;
            x[1][i] += h->c_pa * d_p + h->c_d0 * d0[i];
            x[2][i] += amv[i];
            qs[i] = h->c_pa * pa[i] + h->c_d0 * d0[i];
        }
        if (j0 + k == h->j_mid) h->alpha_mid = alpha / BEM_DEG;
        if (h->hist) {
            const double wgt = sqrt(qs[0] * qs[0] + qs[1] * qs[1] + qs[2] * qs[2]) * MN;
            int bin = (int)floor(alpha / BEM_DEG);
            if (bin >= BEM_ALPHA_BINS) bin = BEM_ALPHA_BINS - 1;
            h->hist->weight[bin] += wgt;
            h->hist->total += wgt;
        }
    }
}

bem_status bem_engine_history(bem_engine *e, const bem_wingbeat *wb, double c_pa, double c_d0,
                              int body_axes, bem_history_step *steps, bem_alpha_hist *hist,
                              bem_error *err)
{
    const int n_t = e->opt.n_t;
    /* The mid-span angle of attack is that of the element containing r = R/2
     * (for even n_e the inboard one of the two that meet there). */
    history_ctx h = {c_pa, c_d0, (e->n + 1) / 2 - 1, 0.0, hist};
    if (hist) {
        for (int i = 0; i < BEM_ALPHA_BINS; i++) hist->weight[i] = 0.0;
        hist->total = 0.0;
    }
    engine_begin(e, wb);
    for (int tau = 0; tau < n_t; tau++) {
        bem_history_step *st = &steps[tau];
        bem_kin k;
        bem_body_state b;
        body_step bs;
        bem_kin_sample(wb, e->sampler, tau, &k);
        body_prepare(e, &k, e->opt.kernel == BEM_KERNEL_REFERENCE, &b, &bs);
        st->s = (double)tau / n_t;
        st->t = st->s * wb->period;
        for (int i = 0; i < 3; i++) st->total[i] = 0.0;
        for (int side = 0; side < 2; side++) {
            wing_step ws;
            double x[3][3] = {{0}}, lift[3] = {0}, drag[3] = {0}, am[3] = {0};
            step_prepare(e, wb, &k, &bs, (bem_side)side, &ws);
            for (size_t j0 = 0; j0 < e->n; j0 += CHUNK) {
                const size_t m = e->n - j0 < CHUNK ? e->n - j0 : CHUNK;
                wing_flow fl;
                flow_eval(e, wb, &b, &ws, e->xq, j0, m, &fl);
                history_elements(e, &fl, j0, m, &h, x);
            }
            frame_add(ws.frame, x, (double *[3]){lift, drag, am});
            st->alpha_mid[side] = h.alpha_mid;
            for (int i = 0; i < 3; i++) {
                lift[i] *= MN;
                drag[i] *= MN;
                am[i] *= MN;
            }
            if (body_axes) {
                bem_mat3t_vec(bs.r, lift, st->lift[side]);
                bem_mat3t_vec(bs.r, drag, st->drag[side]);
                bem_mat3t_vec(bs.r, am, st->am[side]);
            } else {
                for (int i = 0; i < 3; i++) {
                    st->lift[side][i] = lift[i];
                    st->drag[side][i] = drag[i];
                    st->am[side][i] = am[i];
                }
            }
            for (int i = 0; i < 3; i++)
                st->total[i] += st->lift[side][i] + st->drag[side][i] + st->am[side][i];
        }
        if (!all_finite(st->total, 3))
            return bem_error_set(err, BEM_ERR_NUMERIC, "force history is not finite at step %d",
                                 tau + 1);
    }
    return BEM_OK;
}

/* ---- single elements (spanwise distributions, chord scan) ---- */

bem_status bem_engine_span(bem_engine *e, const bem_wingbeat *wb, const bem_kin *k,
                           bem_element *out, bem_error *err)
{
    bem_body_state b;
    body_step bs;
    const double dr = wb->length / e->opt.n_e;
    engine_begin(e, wb);
    body_prepare(e, k, e->opt.kernel == BEM_KERNEL_REFERENCE, &b, &bs);
    for (int side = 0; side < 2; side++) {
        wing_step ws;
        step_prepare(e, wb, k, &bs, (bem_side)side, &ws);
        for (size_t j0 = 0; j0 < e->n; j0 += CHUNK) {
            const size_t m = e->n - j0 < CHUNK ? e->n - j0 : CHUNK;
            wing_flow fl;
            flow_eval(e, wb, &b, &ws, e->xq, j0, m, &fl);
            for (size_t i = 0; i < m; i++) {
                const size_t j = j0 + i;
                bem_element *o = &out[(size_t)side * e->n + j];
                const double wc = fl.wc[i], wn = fl.wn[i];
                const double q = e->kq[j] * sqrt(wc * wc + wn * wn) * MN;
                double ec[3], nv[3];
                flow_axes(&fl, i, ec, nv);
                bem_mat3_vec(ws.frame, ec, o->e_c);
                bem_mat3_vec(ws.frame, nv, o->n);
                o->r = e->r[j];
                o->c = e->c_hat[j] * wb->length;
                o->dr = dr;
                o->w_c = wc;
                o->w_n = wn;
                for (int a = 0; a < 3; a++) {
                    o->pa[a] = q * wn * o->n[a];
                    o->d0[a] = q * (wc * o->e_c[a] + wn * o->n[a]);
                    o->am[a] = e->ka[j] * fl.an[i] * o->n[a] * MN;
                }
                if (!all_finite(o->pa, 3) || !all_finite(o->d0, 3) || !all_finite(o->am, 3))
                    return bem_error_set(err, BEM_ERR_NUMERIC, "element %zu of the %s wing is "
                                         "not finite", j + 1, side ? "left" : "right");
            }
        }
    }
    return BEM_OK;
}

void bem_lab_to_body(const double att_deg[3], const double f_lab[3], double f_body[3])
{
    double psi[3] = {att_deg[0] * BEM_DEG, 0, 0}, chi[3] = {att_deg[1] * BEM_DEG, 0, 0},
           eta[3] = {att_deg[2] * BEM_DEG, 0, 0};
    bem_rot rb;
    bem_rot_body(psi, chi, eta, &rb);
    bem_mat3t_vec(rb.r, f_lab, f_body);
}
