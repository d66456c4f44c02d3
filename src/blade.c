#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/blade.h"
#include "bemfit/kinematics.h"
#include "bemfit/parallel.h"

#define PI 3.14159265358979323846264338327950288
#define DEG (PI / 180.0)
#define MN 1e3 /* N to mN */

/* Elements are evaluated CHUNK at a time, so the per-step scratch stays in
 * the first-level cache and its size does not grow with n_e. */
#define CHUNK 256
/* The fast kernel evaluates cos and sin of the local pitch exactly at every
 * PITCH_ANCHOR-th element and by an angle-addition recurrence in between.
 * Each recurrence step adds about one rounding error, so the cosines and
 * sines stay within ~PITCH_ANCHOR ulp (a few 1e-15) of the exact ones. CHUNK
 * is a multiple of PITCH_ANCHOR, so anchors do not depend on the chunking. */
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
    double *kq;      /* 1/2 rho c dr: sigma_Pa = kq U w_n n, sigma_D0 = kq U u */
    double *ka;      /* -(pi/4) rho c^2 dr: sigma_A = ka (a.n) n */
    /* per element of the current chunk, step and wing */
    double *cs, *sn, *msn, *zero; /* cos, sin, -sin of the local pitch; zeros */
    double *wc, *wn, *an;         /* w.e_c, w.n (m/s) and a(f_a).n (m/s^2) */
    double *ec_ref[3], *n_ref[3]; /* reference kernel: e_c and n, lab */
    double pitch_step;            /* r_hat spacing of the pitch: 1/n_e, 0 for the flat plate */
    /* bem_engine_sums_batch, started on first use */
    bem_workers *workers;
    batch_slot *slots;            /* one per thread; slot 0 is this engine */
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
    e->mem = malloc((9 * n + 13 * CHUNK) * sizeof *e->mem);
    if (!e->sampler || !e->mem) {
        bem_engine_free(e);
        return NULL;
    }
    double *p = e->mem;
    double **per_element[] = {&e->r_hat, &e->c_hat, &e->xle_hat, &e->rh, &e->r,
                              &e->xq,    &e->xa,    &e->kq,      &e->ka};
    for (size_t k = 0; k < sizeof per_element / sizeof *per_element; k++, p += n)
        *per_element[k] = p;
    double **per_chunk[] = {&e->cs,        &e->sn,        &e->msn,       &e->zero,
                            &e->wc,        &e->wn,        &e->an,        &e->ec_ref[0],
                            &e->ec_ref[1], &e->ec_ref[2], &e->n_ref[0],  &e->n_ref[1],
                            &e->n_ref[2]};
    for (size_t k = 0; k < sizeof per_chunk / sizeof *per_chunk; k++, p += CHUNK)
        *per_chunk[k] = p;
    for (size_t k = 0; k < CHUNK; k++) e->zero[k] = 0.0;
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
        e->kq[i] = 0.5 * rho * c * dr;
        e->ka[i] = -(PI / 4.0) * rho * c * c * dr;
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

typedef struct {
    bem_side side;
    bem_wing_state w;
    double frame[9];
    /* fast kernel: see flow_fast */
    double h0[2], h2[2];
    double g1[2][3], g2[2][3];
    double alpha, beta; /* twist recurrence: 2 sin^2(delta/2), sin(delta) */
} wing_step;

typedef struct {
    const double *ec[3], *n[3];
    const double *wc, *wn, *an;
} wing_flow;

static double col_dot(const double m[9], int col, const double x[3])
{
    return m[col] * x[0] + m[3 + col] * x[1] + m[6 + col] * x[2];
}

/*
 * The fast kernel resolves everything in the frame G = R_b S Rz(-phi)
 * Rx(-theta) (MODEL.md §1, §2, §5; S = I right, M left), in which the
 * element point is l = Ry(omega) (x_c, r, 0) = (c x_c, r, -s x_c),
 * c = cos omega, s = sin omega, and e_c = (c, 0, -s), n = (s, 0, c). From
 * P = X_b + R_b S h_R + G l, with G orthogonal:
 *
 *   G^T v = G^T V_h + (G^T G') l + l',
 *   G^T a = G^T A_h + (G^T G'') l + 2 (G^T G') l' + l'',
 *   l' = -omega' x_c n_l,  l'' = -omega'' x_c n_l - omega'^2 x_c e_l,
 *
 * where V_h, A_h are the hinge velocity and acceleration, n_l = (s, 0, c),
 * e_l = (c, 0, -s). Everything except the twist omega(r) is shared by the
 * elements of a step and is formed here once; only the x and z rows are
 * needed, because the span component of the flow is discarded (§6).
 */
static void step_prepare(const bem_engine *e, const bem_wingbeat *wb, const bem_kin *k,
                         const bem_body_state *b, bem_side side, wing_step *ws)
{
    ws->side = side;
    bem_wing_state_from(k, side, &ws->w);
    if (e->opt.kernel == BEM_KERNEL_REFERENCE) {
        for (int m = 0; m < 9; m++) ws->frame[m] = m % 4 == 0 ? 1.0 : 0.0;
        return;
    }
    const double sy = side == BEM_WING_R ? 1.0 : -1.0;
    bem_rot bs = b->rb, g;
    for (int i = 0; i < 3; i++) {
        bs.r[3 * i + 1] *= sy;
        bs.d1[3 * i + 1] *= sy;
        bs.d2[3 * i + 1] *= sy;
    }
    bem_rot_mul(&bs, &ws->w.stroke, &g);
    double vh[3], ah[3], t[3];
    bem_mat3_vec(bs.d1, wb->hinge, t);
    for (int i = 0; i < 3; i++) vh[i] = b->dx[i] + t[i];
    bem_mat3_vec(bs.d2, wb->hinge, t);
    for (int i = 0; i < 3; i++) ah[i] = b->ddx[i] + t[i];
    memcpy(ws->frame, g.r, sizeof ws->frame);
    for (int row = 0; row < 2; row++) {
        const int c = 2 * row; /* local x, then z */
        ws->h0[row] = col_dot(g.r, c, vh);
        ws->h2[row] = col_dot(g.r, c, ah);
        for (int m = 0; m < 3; m++) {
            const double d1[3] = {g.d1[m], g.d1[3 + m], g.d1[6 + m]};
            const double d2[3] = {g.d2[m], g.d2[3 + m], g.d2[6 + m]};
            ws->g1[row][m] = col_dot(g.r, c, d1);
            ws->g2[row][m] = col_dot(g.r, c, d2);
        }
    }
    const double half = 0.5 * ws->w.omegar[0] * e->pitch_step, sh = sin(half);
    ws->alpha = 2.0 * sh * sh;
    ws->beta = 2.0 * sh * cos(half);
}

/* cos and sin of omega(r_hat) = omega0 + omegar r_hat at elements j0..j0+m-1.
 * Between anchors: cos/sin(x + delta) = cos/sin x - (alpha cos/sin x
 * -/+ beta sin/cos x), the form that loses least to rounding when delta is
 * small (Press et al., Numerical Recipes, §5.4). */
static void pitch_cos_sin(bem_engine *e, const wing_step *ws, size_t j0, size_t m)
{
    const double om0 = ws->w.omega0[0], omr = ws->w.omegar[0];
    const double alpha = ws->alpha, beta = ws->beta;
    double c = 0.0, s = 0.0;
    for (size_t k = 0; k < m; k++) {
        if ((j0 + k) % PITCH_ANCHOR == 0) {
            const double om = om0 + omr * e->rh[j0 + k];
            c = cos(om);
            s = sin(om);
        } else {
            const double cn = c - (alpha * c + beta * s);
            s = s - (alpha * s - beta * c);
            c = cn;
        }
        e->cs[k] = c;
        e->sn[k] = s;
        e->msn[k] = -s;
    }
}

static void flow_fast(bem_engine *e, const wing_step *ws, size_t j0, size_t m, wing_flow *fl)
{
    pitch_cos_sin(e, ws, j0, m);
    const double *restrict cs = e->cs, *restrict sn = e->sn, *restrict rh = e->rh + j0;
    const double *restrict r = e->r + j0, *restrict xq = e->xq + j0, *restrict xa = e->xa + j0;
    double *restrict wc = e->wc, *restrict wn = e->wn, *restrict an = e->an;
    const double h0x = ws->h0[0], h0z = ws->h0[1], h2x = ws->h2[0], h2z = ws->h2[1];
    const double g1x0 = ws->g1[0][0], g1x1 = ws->g1[0][1], g1x2 = ws->g1[0][2];
    const double g1z0 = ws->g1[1][0], g1z1 = ws->g1[1][1], g1z2 = ws->g1[1][2];
    const double g2x0 = ws->g2[0][0], g2x1 = ws->g2[0][1], g2x2 = ws->g2[0][2];
    const double g2z0 = ws->g2[1][0], g2z1 = ws->g2[1][1], g2z2 = ws->g2[1][2];
    const double d1_0 = ws->w.omega0[1], d1_r = ws->w.omegar[1];
    const double d2_0 = ws->w.omega0[2], d2_r = ws->w.omegar[2];
    for (size_t k = 0; k < m; k++) {
        const double c = cs[k], s = sn[k];
        const double om1 = d1_0 + d1_r * rh[k], om2 = d2_0 + d2_r * rh[k];
        const double vx = h0x + r[k] * g1x1 + xq[k] * (c * g1x0 - s * g1x2 - om1 * s);
        const double vz = h0z + r[k] * g1z1 + xq[k] * (c * g1z0 - s * g1z2 - om1 * c);
        const double px = c * g2x0 - s * g2x2 - 2.0 * om1 * (s * g1x0 + c * g1x2) - om2 * s -
                          om1 * om1 * c;
        const double pz = c * g2z0 - s * g2z2 - 2.0 * om1 * (s * g1z0 + c * g1z2) - om2 * c +
                          om1 * om1 * s;
        const double ax = h2x + r[k] * g2x1 + xa[k] * px;
        const double az = h2z + r[k] * g2z1 + xa[k] * pz;
        wc[k] = s * vz - c * vx;
        wn[k] = -(s * vx + c * vz);
        an[k] = s * ax + c * az;
    }
    *fl = (wing_flow){{e->cs, e->zero, e->msn}, {e->sn, e->zero, e->cs}, e->wc, e->wn, e->an};
}

/* The reference kernel: every point through the public, generic path. */
static void flow_reference(bem_engine *e, const bem_wingbeat *wb, const bem_body_state *b,
                           const wing_step *ws, size_t j0, size_t m, wing_flow *fl)
{
    for (size_t k = 0; k < m; k++) {
        const size_t j = j0 + k;
        double omega[3], vq[3], aa[3], ec[3], n[3];
        bem_wing_pitch(&ws->w, e->r_hat[j], e->opt.flat_plate, omega);
        bem_point_kinematics(b, &ws->w, ws->side, wb->hinge, e->r[j], e->xq[j], omega, NULL, vq,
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
    *fl = (wing_flow){{e->ec_ref[0], e->ec_ref[1], e->ec_ref[2]},
                      {e->n_ref[0], e->n_ref[1], e->n_ref[2]},
                      e->wc,
                      e->wn,
                      e->an};
}

static void flow_eval(bem_engine *e, const bem_wingbeat *wb, const bem_body_state *b,
                      const wing_step *ws, size_t j0, size_t m, wing_flow *fl)
{
    if (e->opt.kernel == BEM_KERNEL_REFERENCE) flow_reference(e, wb, b, ws, j0, m, fl);
    else flow_fast(e, ws, j0, m, fl);
}

/* acc[i] += frame x[i] for the three vectors x given in frame components. */
static void frame_add(const double frame[9], double x[3][3], double *acc[3])
{
    for (int v = 0; v < 3; v++) {
        double t[3];
        bem_mat3_vec(frame, x[v], t);
        for (int i = 0; i < 3; i++) acc[v][i] += t[i];
    }
}

/* ---- stroke averages (MODEL.md §6-§7) ---- */

/* Sums of sigma_Pa, sigma_D0, sigma_A over elements j0..j0+m-1, frame axes. */
static void sum_elements(const bem_engine *e, const wing_flow *fl, size_t j0, size_t m,
                         double x[3][3])
{
    const double *restrict kq = e->kq + j0, *restrict ka = e->ka + j0;
    for (size_t k = 0; k < m; k++) {
        const double wc = fl->wc[k], wn = fl->wn[k];
        const double q = kq[k] * sqrt(wc * wc + wn * wn); /* 1/2 rho c dr U */
        const double qn = q * wn, am = ka[k] * fl->an[k];
        for (int i = 0; i < 3; i++) {
            const double ec = fl->ec[i][k], n = fl->n[i][k];
            x[0][i] += qn * n;                  /* sigma_Pa = q w_n n */
            x[1][i] += q * (wc * ec + wn * n);  /* sigma_D0 = q u */
            x[2][i] += am * n;                  /* sigma_A */
        }
    }
}

static int all_finite(const double *x, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(x[i])) return 0;
    return 1;
}

bem_status bem_engine_sums(bem_engine *e, const bem_wingbeat *wb, bem_sums *out, bem_error *err)
{
    const int n_t = e->opt.n_t;
    double pa[2][3] = {{0}}, d0[2][3] = {{0}}, am[2][3] = {{0}}, acc[3] = {0}, att[3] = {0};
    engine_begin(e, wb);
    for (int tau = 0; tau < n_t; tau++) {
        bem_kin k;
        bem_body_state b;
        bem_kin_sample(wb, e->sampler, tau, &k);
        bem_body_state_from(&k, e->opt.no_body_motion, &b);
        for (int i = 0; i < 3; i++) {
            acc[i] += k.q[BEM_VAR_X + i][2];
            att[i] += k.q[BEM_VAR_YAW + i][0];
        }
        for (int side = 0; side < 2; side++) {
            wing_step ws;
            double x[3][3] = {{0}};
            step_prepare(e, wb, &k, &b, (bem_side)side, &ws);
            for (size_t j0 = 0; j0 < e->n; j0 += CHUNK) {
                const size_t m = e->n - j0 < CHUNK ? e->n - j0 : CHUNK;
                wing_flow fl;
                flow_eval(e, wb, &b, &ws, j0, m, &fl);
                sum_elements(e, &fl, j0, m, x);
            }
            frame_add(ws.frame, x, (double *[3]){pa[side], d0[side], am[side]});
        }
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
        out->att_mean[i] = att[i] / n_t / DEG;
    }
    if (!all_finite(&out->pa[0][0], 18) || !all_finite(out->fmeas, 3))
        return bem_error_set(err, BEM_ERR_NUMERIC, "blade-element sums are not finite");
    return BEM_OK;
}

/* ---- many wingbeats on several threads ---- */

typedef struct {
    batch_slot *slots;
    const bem_wingbeat *wb;
    bem_sums *out;
} batch_ctx;

static void batch_one(void *p, int worker, size_t i)
{
    batch_ctx *c = p;
    batch_slot *s = &c->slots[worker];
    if (bem_engine_sums(s->eng, &c->wb[i], &c->out[i], &s->tmp) != BEM_OK && i < s->failed) {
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

bem_status bem_engine_sums_batch(bem_engine *e, size_t n, const bem_wingbeat *wb, bem_sums *out,
                                 size_t *failed, bem_error *err)
{
    if (!e->workers) {
        bem_status st = batch_start(e, err);
        if (st != BEM_OK) {
            if (failed) *failed = 0;
            return st;
        }
    }
    const int nt = e->opt.threads;
    for (int i = 0; i < nt; i++) e->slots[i].failed = SIZE_MAX;
    batch_ctx ctx = {e->slots, wb, out};
    bem_workers_run(e->workers, n, batch_one, &ctx);
    const batch_slot *first = NULL;
    for (int i = 0; i < nt; i++)
        if (e->slots[i].failed != SIZE_MAX && (!first || e->slots[i].failed < first->failed))
            first = &e->slots[i];
    if (!first) return BEM_OK;
    if (failed) *failed = first->failed;
    if (err) *err = first->err;
    return first->err.code;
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
        double pa[3], u[3], d0[3], amv[3], qs[3];
        for (int i = 0; i < 3; i++) {
            u[i] = wc * fl->ec[i][k] + wn * fl->n[i][k];
            pa[i] = q * wn * fl->n[i][k];
            d0[i] = q * u[i];
            amv[i] = e->ka[j0 + k] * fl->an[k] * fl->n[i][k];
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
        if (j0 + k == h->j_mid) h->alpha_mid = alpha / DEG;
        if (h->hist) {
            const double wgt = sqrt(qs[0] * qs[0] + qs[1] * qs[1] + qs[2] * qs[2]) * MN;
            int bin = (int)floor(alpha / DEG);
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
        bem_kin_sample(wb, e->sampler, tau, &k);
        bem_body_state_from(&k, e->opt.no_body_motion, &b);
        st->s = (double)tau / n_t;
        st->t = st->s * wb->period;
        for (int i = 0; i < 3; i++) st->total[i] = 0.0;
        for (int side = 0; side < 2; side++) {
            wing_step ws;
            double x[3][3] = {{0}}, lift[3] = {0}, drag[3] = {0}, am[3] = {0};
            step_prepare(e, wb, &k, &b, (bem_side)side, &ws);
            for (size_t j0 = 0; j0 < e->n; j0 += CHUNK) {
                const size_t m = e->n - j0 < CHUNK ? e->n - j0 : CHUNK;
                wing_flow fl;
                flow_eval(e, wb, &b, &ws, j0, m, &fl);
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
                bem_mat3t_vec(b.rb.r, lift, st->lift[side]);
                bem_mat3t_vec(b.rb.r, drag, st->drag[side]);
                bem_mat3t_vec(b.rb.r, am, st->am[side]);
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

void bem_lab_to_body(const double att_deg[3], const double f_lab[3], double f_body[3])
{
    double psi[3] = {att_deg[0] * DEG, 0, 0}, chi[3] = {att_deg[1] * DEG, 0, 0},
           eta[3] = {att_deg[2] * DEG, 0, 0};
    bem_rot rb;
    bem_rot_body(psi, chi, eta, &rb);
    bem_mat3t_vec(rb.r, f_lab, f_body);
}
