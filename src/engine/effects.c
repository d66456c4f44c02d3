/* The catalogue of hidden effects as regressors (effects.h, docs/effects.md). */
#include <math.h>
#include <string.h>

#include "bemfit/engine/effects.h"
#include "bemfit/core/constants.h"
#include "bemfit/core/simd.h"
#include "bemfit/core/vecmath.h"


static const bem_effect_info catalogue[BEM_EFFECT_COUNT] = {
    [BEM_EFFECT_CLAPFLING] = {"clapfling", BEM_EFFECT_ELEMENT, "1", 0.17, +1,
                              "clap-and-fling: (C_ref/N_cf) exp(-d/d_cf) exp(-(s/s_up)/x_cf) "
                              "sigma_Pa in the downstroke, d = tip separation at its start"},
    [BEM_EFFECT_ROTATIONAL] = {"rotational", BEM_EFFECT_ELEMENT, "1", 1.0, +1,
                               "rotational circulation: -rho U Omega c^2 dr n, Omega = pitch "
                               "rate about the span"},
    [BEM_EFFECT_LEV] = {"lev", BEM_EFFECT_ELEMENT, "1", 1.0, +1,
                        "leading-edge vortex (Polhamus): 1/2 rho U^2 c dr sin^2(alpha) "
                        "cos(alpha) along the normal flow"},
    [BEM_EFFECT_WAGNER] = {"wagner", BEM_EFFECT_ELEMENT, "1", 0.5, +1,
                           "Wagner delay: C_ref (Phi(tau) - 1) sigma_Pa, tau = semichords "
                           "travelled since the last stroke reversal"},
    [BEM_EFFECT_BODYDRAG] = {"bodydrag", BEM_EFFECT_WINGBEAT, "mN/(m/s)^2", 0.02, +1,
                             "body drag: -|V| V per mN/(m/s)^2, V = mean body velocity"},
    [BEM_EFFECT_AMSCALE] = {"amscale", BEM_EFFECT_ELEMENT, "1", 0.2, 0,
                            "added-mass scale: sigma_A, strength = scale - 1"},
};

const bem_effect_info *bem_effect_info_of(bem_effect_id id)
{
    if ((int)id < 0 || id >= BEM_EFFECT_COUNT) return NULL;
    return &catalogue[id];
}

int bem_effect_lookup(const char *name)
{
    for (int i = 0; i < BEM_EFFECT_COUNT; i++)
        if (strcmp(catalogue[i].name, name) == 0) return i;
    return -1;
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Span axis of a wing in its own frame (MODEL.md §2): W (0, 1, 0), from the
 * sines and cosines of the stroke and deviation angles. */
static void span_axis(double sp, double cp, double st, double ct, double e[3])
{
    e[0] = sp * ct;
    e[1] = cp * ct;
    e[2] = -st;
}

/* Mean stroke angle of the two wings and its s-derivatives, deg. */
static void mean_stroke(const bem_wingbeat *wb, double s, double *v, double *d1, double *d2)
{
    double vr, d1r, d2r, vl, d1l, d2l;
    bem_series_eval(&wb->q[BEM_VAR_PHI_R], s, &vr, &d1r, &d2r);
    bem_series_eval(&wb->q[BEM_VAR_PHI_L], s, &vl, &d1l, &d2l);
    *v = 0.5 * (vr + vl);
    *d1 = 0.5 * (d1r + d1l);
    *d2 = 0.5 * (d2r + d2l);
}

/* Phase of the upstroke start: the maximum of the mean stroke angle on a
 * grid of UP_GRID phases inside (0, 1), refined by Newton's method on its
 * derivative as long as the iterate stays within one grid step (so the
 * result does not depend on N_t). A wingbeat whose mean stroke angle has no
 * maximum inside the grid keeps the grid's best phase. */
#define UP_GRID 32
static double upstroke_phase(const bem_wingbeat *wb)
{
    double best = -(double)INFINITY, s_best = 0.5, v, d1, d2;
    for (int i = 1; i < UP_GRID; i++) {
        double s = (double)i / UP_GRID;
        mean_stroke(wb, s, &v, &d1, &d2);
        if (v > best) {
            best = v;
            s_best = s;
        }
    }
    double s = s_best;
    for (int it = 0; it < 20; it++) {
        mean_stroke(wb, s, &v, &d1, &d2);
        if (!(d2 < 0.0)) return s_best;
        double next = s - d1 / d2;
        if (fabs(next - s_best) > 1.0 / UP_GRID) return s_best;
        if (next == s) break;
        s = next;
    }
    return s;
}

/* Tip separation at phase s, m: the tips are h_R + R e_s (right) and
 * M (h_R + R e_s) (left) in body axes, e_s from each wing's own angles. */
static double tip_separation(const bem_wingbeat *wb, double s)
{
    double tip[2][3];
    for (int side = 0; side < 2; side++) {
        const bem_var vp = side == 0 ? BEM_VAR_PHI_R : BEM_VAR_PHI_L;
        const bem_var vt = side == 0 ? BEM_VAR_THETA_R : BEM_VAR_THETA_L;
        double phi, theta, sp, cp, s_t, c_t, e[3];
        bem_series_eval(&wb->q[vp], s, &phi, NULL, NULL);
        bem_series_eval(&wb->q[vt], s, &theta, NULL, NULL);
        bem_sincos(phi * BEM_DEG, &sp, &cp);
        bem_sincos(theta * BEM_DEG, &s_t, &c_t);
        span_axis(sp, cp, s_t, c_t, e);
        for (int i = 0; i < 3; i++) tip[side][i] = wb->hinge[i] + wb->length * e[i];
        if (side == 1) tip[side][1] = -tip[side][1];
    }
    double d[3] = {tip[0][0] - tip[1][0], tip[0][1] - tip[1][1], tip[0][2] - tip[1][2]};
    return sqrt(dot3(d, d));
}

/* The discrete mean of dX_b/dt at s_tau = tau/n_t, like F_meas (MODEL.md
 * §7), in closed form: a harmonic k averages to zero on the grid unless n_t
 * divides k (then it sits at s = 0), and the polynomial part needs the grid
 * means of s and s^2. */
static void mean_body_velocity(const bem_wingbeat *wb, int n_t, double v[3])
{
    const double n = n_t, ms = (n - 1.0) / (2.0 * n), ms2 = (n - 1.0) * (2.0 * n - 1.0) / (6.0 * n * n);
    for (int i = 0; i < 3; i++) {
        const bem_series *q = &wb->q[BEM_VAR_X + i];
        const double *p = q->coef + 1 + 2 * q->order;
        double d1 = p[0] + 2.0 * p[1] * ms + 3.0 * p[2] * ms2;
        for (int k = n_t; k <= q->order; k += n_t) d1 += 2.0 * BEM_PI * k * q->coef[2 * k];
        v[i] = d1 / wb->period;
    }
}

void bem_element_state_wingbeat(bem_element_state *st, const bem_wingbeat *wb,
                                double mean_chord_hat, int n_t)
{
    st->period = wb->period;
    st->rho = wb->rho;
    st->length = wb->length;
    st->mean_chord = mean_chord_hat * wb->length;
    st->s_up = upstroke_phase(wb);
    st->wagner = 0;
    const double rev[2] = {0.0, st->s_up};
    for (int k = 0; k < 2; k++) {
        const double d = tip_separation(wb, rev[k]);
        st->tip_sep[k] = st->mean_chord > 0.0 ? d / st->mean_chord : (double)INFINITY;
        for (int side = 0; side < 2; side++) {
            double phi;
            bem_series_eval(&wb->q[side == 0 ? BEM_VAR_PHI_R : BEM_VAR_PHI_L], rev[k], &phi,
                            NULL, NULL);
            st->phi_rev[side][k] = phi * BEM_DEG;
        }
    }
    mean_body_velocity(wb, n_t, st->v_body);
}

void bem_element_state_wingbeat_moved(bem_element_state *st, const bem_element_state *of,
                                      const bem_wingbeat *wb, int n_t)
{
    *st = *of;
    mean_body_velocity(wb, n_t, st->v_body);
}

void bem_element_state_step(bem_element_state *st, const bem_body_state *b, double s)
{
    st->s = s;
    st->t = s * st->period;
    st->downstroke = s < st->s_up;
    st->t_rev = (st->downstroke ? s : s - st->s_up) * st->period;
    /* [omega]x = R' R^T, a skew matrix; its antisymmetric part is taken so
     * that rounding in R' R^T cannot leak a symmetric part into omega. */
    const double *r = b->rb.r, *d = b->rb.d1;
    double w[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            w[3 * i + j] = d[3 * i] * r[3 * j] + d[3 * i + 1] * r[3 * j + 1] +
                           d[3 * i + 2] * r[3 * j + 2];
    st->omega_body[0] = 0.5 * (w[7] - w[5]);
    st->omega_body[1] = 0.5 * (w[2] - w[6]);
    st->omega_body[2] = 0.5 * (w[3] - w[1]);
    st->fling = st->downstroke ? exp(-st->tip_sep[0] / BEM_CLAPFLING_DECAY_CHORDS) *
                                     exp(-(s / st->s_up) / BEM_CLAPFLING_DECAY_DOWNSTROKE)
                               : 0.0;
}

void bem_element_state_wing(bem_element_state *st, const bem_kin *k, const bem_body_state *b,
                            bem_side side)
{
    const bem_var vp = side == BEM_WING_R ? BEM_VAR_PHI_R : BEM_VAR_PHI_L;
    const bem_var vt = side == BEM_WING_R ? BEM_VAR_THETA_R : BEM_VAR_THETA_L;
    st->side = side;
    for (int i = 0; i < 3; i++) {
        st->phi[i] = k->q[vp][i];
        st->theta[i] = k->q[vt][i];
    }
    double e[3], sp, cp, s_t, c_t; /* the instant's own, as the fast kernel's */
    bem_kin_sincos(k, vp, &sp, &cp);
    bem_kin_sincos(k, vt, &s_t, &c_t);
    span_axis(sp, cp, s_t, c_t, e);
    if (side == BEM_WING_L) e[1] = -e[1]; /* S = M for the left wing (MODEL.md §1) */
    bem_mat3_vec(b->rb.r, e, st->e_s);
    const double sgn = side == BEM_WING_R ? 1.0 : -1.0;
    st->spin = st->phi[1] * s_t + sgn * dot3(st->omega_body, st->e_s);
}

/* Distance travelled since the reversal in semichords by an element at
 * span r with chord c: the stroke-angle arc at radius r, exact while phi is
 * monotonic within the half-stroke. */
static double wagner_tau_at(const bem_element_state *st, double r, double c)
{
    const double phi_rev = st->phi_rev[st->side][st->downstroke ? 0 : 1];
    return c > 0.0 ? 2.0 * r * fabs(st->phi[0] - phi_rev) / c : 0.0;
}

static double wagner_tau(const bem_element_state *st) { return wagner_tau_at(st, st->r, st->c); }

void bem_element_state_wagner(const bem_element_state *st, const double *r_hat,
                              const double *c_hat, size_t m, double *restrict x,
                              double *restrict e)
{
    if (!st->wagner) return;
    for (size_t k = 0; k < m; k++) {
        /* r and c as bem_element_state_element forms them */
        const double tau = wagner_tau_at(st, r_hat[k] * st->length, c_hat[k] * st->length);
        x[2 * k] = -BEM_WAGNER_B1 * tau;
        x[2 * k + 1] = -BEM_WAGNER_B2 * tau;
    }
    bem_exp_n(x, 2 * m, e);
}

void bem_element_state_element(bem_element_state *st, double r_hat, double c_hat, double dr,
                               const double omega[3], const double e_c[3], const double n[3],
                               double w_c, double w_n, double a_n, const double wagner_e[2])
{
    st->r_hat = r_hat;
    st->r = r_hat * st->length;
    st->c = c_hat * st->length;
    st->dr = dr;
    for (int i = 0; i < 3; i++) {
        st->omega[i] = omega[i];
        st->e_c[i] = e_c[i];
        st->n[i] = n[i];
        st->u[i] = w_c * e_c[i] + w_n * n[i];
    }
    st->w_c = w_c;
    st->w_n = w_n;
    st->a_n = a_n;
    st->U = sqrt(w_c * w_c + w_n * w_n);
    st->pitch_rate = omega[1] + st->spin;
    const double q = 0.5 * st->rho * st->c * dr * st->U;
    for (int i = 0; i < 3; i++) st->sigma_pa[i] = q * w_n * n[i];
    if (st->wagner) {
        st->wagner_e[0] = wagner_e[0];
        st->wagner_e[1] = wagner_e[1];
    }
}

double bem_element_state_alpha(const bem_element_state *st)
{
    return bem_atan2_abs(st->w_n, st->w_c);
}

/* ---- regressors ---- */

static void scaled(const double v[3], double k, double f[3])
{
    for (int i = 0; i < 3; i++) f[i] = k * v[i];
}

/* Each effect's factor of n or sigma_Pa from the element's fields, the one
 * expression of the scalar call and the block (bem_effect_factor_block). */
static inline double clapfling_factor(const bem_element_state *st)
{
    return BEM_EFFECT_CPA_REF / BEM_CLAPFLING_NORM * st->fling;
}

static inline double rotational_factor(double rho, double U, double pitch_rate, double c, double dr)
{
    return -rho * U * pitch_rate * c * c * dr;
}

/* U^2 sin^2(alpha) cos(alpha) sign(w_n) = |w_n| w_n |w_c| / U. The quotient
 * is formed even at U = 0 and dropped, so that the block has no branch. */
static inline double lev_factor(double rho, double c, double dr, double w_n, double w_c, double U)
{
    const double k = 0.5 * rho * c * dr * fabs(w_n) * w_n * fabs(w_c) / U;
    return U > 0.0 ? k : 0.0;
}

/* The product in the order of the engine's sigma_A (MODEL.md §6). */
static inline double amscale_factor(double rho, double c, double dr, double a_n)
{
    const double ka = -(BEM_PI / 4.0) * rho * c * c * dr;
    return ka * a_n;
}

void bem_effect_clapfling(const bem_element_state *st, double f[3])
{
    scaled(st->sigma_pa, clapfling_factor(st), f);
}

void bem_effect_rotational(const bem_element_state *st, double f[3])
{
    scaled(st->n, rotational_factor(st->rho, st->U, st->pitch_rate, st->c, st->dr), f);
}

void bem_effect_lev(const bem_element_state *st, double f[3])
{
    scaled(st->n, lev_factor(st->rho, st->c, st->dr, st->w_n, st->w_c, st->U), f);
}

/* Jones' Phi from its two exponentials (docs/effects.md "wagner"), in one
 * order for every caller: the shared exponentials at k = 1 then give
 * bem_wagner_phi's value bitwise. */
static double jones_phi(double e1, double e2)
{
    return 1.0 - BEM_WAGNER_A1 * e1 - BEM_WAGNER_A2 * e2;
}

double bem_wagner_phi(double tau)
{
    /* The exponentials of bem_element_state_wagner: a state's shared ones
     * give this value bitwise. */
    const double x[2] = {-BEM_WAGNER_B1 * tau, -BEM_WAGNER_B2 * tau};
    double e[2];
    bem_exp_n(x, 2, e);
    return jones_phi(e[0], e[1]);
}

/* k = 2^m, -4 <= m <= 2: each squaring doubles the relative error (16 ulp
 * at m = -4), and three square roots per exponential cost as much as exp. */
#define WAGNER_M_MIN (-4)
#define WAGNER_M_MAX 2

/* Wagner's step factor (effects.h): m of k = 2^m, or NaN. */
static double wagner_log2(double k)
{
    int ex;
    const double mant = frexp(k, &ex); /* k = mant 2^ex, mant in [1/2, 1) */
    const int m = ex - 1;
    return mant == 0.5 && m >= WAGNER_M_MIN && m <= WAGNER_M_MAX ? (double)m : (double)NAN;
}

/* Phi(tau / 2^m) from the element's shared exponentials, as exp(-B tau /
 * 2^m) = exp(-B tau)^(2^-m): m square roots, or -m squarings, of each. */
static double wagner_phi_shared(const bem_element_state *st, int m)
{
    double e1 = st->wagner_e[0], e2 = st->wagner_e[1];
    for (int i = m; i > 0; i--) e1 = sqrt(e1), e2 = sqrt(e2);
    for (int i = m; i < 0; i++) e1 *= e1, e2 *= e2;
    return jones_phi(e1, e2);
}

/* Phi(tau / k) of the element, k = 2^m (docs/effects.md "Shapes"): from its
 * shared exponentials when it has them and m is in range, else from tau
 * itself. */
static double wagner_phi(const bem_element_state *st, double k, double m)
{
    if (!st->wagner || !(m >= WAGNER_M_MIN && m <= WAGNER_M_MAX))
        return bem_wagner_phi(wagner_tau(st) / k);
    return wagner_phi_shared(st, (int)m);
}

/* Wagner's factor of sigma_Pa, given Phi. */
static double wagner_factor(double phi)
{
    return BEM_EFFECT_CPA_REF * (phi - 1.0);
}

void bem_effect_wagner(const bem_element_state *st, double f[3])
{
    scaled(st->sigma_pa, wagner_factor(wagner_phi(st, 1.0, 0.0)), f);
}

/* docs/effects.md "Shapes": the factor common to a step's elements. */
double bem_effect_shaped_step(const bem_effect_shape *sh, const bem_element_state *st, int *zero)
{
    *zero = 0;
    switch (sh->kind) {
    case BEM_SHAPE_CLAPFLING: {
        double k = 0.0;
        if (st->downstroke) {
            const double u = st->s / st->s_up;
            const double env = sh->p[0] == 0.0 ? exp(-u / sh->p[1]) : (double)(u < sh->p[1]);
            k = BEM_EFFECT_CPA_REF * exp(-st->tip_sep[0] / sh->p[2]) * env;
        }
        *zero = k == 0.0;
        return k;
    }
    case BEM_SHAPE_STALL: return sin(sh->p[0]);
    case BEM_SHAPE_WAGNER: return wagner_log2(sh->p[0]);
    case BEM_SHAPE_NONE: break;
    }
    return 0.0;
}

/* |w_n| = U sin(alpha): past the stall angle the force is 1/2 rho c dr U
 * (|w_n| - U sin alpha_s) along sign(w_n) n; the gain 1/2 rho c dr U is
 * the element's, common to every angle. */
static double stall_gain(double rho, double c, double dr, double U)
{
    return 0.5 * rho * c * dr * U;
}

/* The factor of n of an element of flow w_n and U (selects, not branches,
 * so that a loop of them stays in vector lanes). */
static double stall_factor(double gain, double w_n, double U, double sin_as)
{
    const double excess = fabs(w_n) - U * sin_as;
    return bem_select(excess > 0.0, gain * excess * bem_select(w_n < 0, -1.0, 1.0), 0.0);
}

/* docs/effects.md "Shapes". */
void bem_effect_shaped_at(const bem_effect_shape *sh, const bem_element_state *st, double k_step,
                          double f[3])
{
    switch (sh->kind) {
    case BEM_SHAPE_CLAPFLING:
        scaled(st->sigma_pa, k_step, f);
        return;
    case BEM_SHAPE_WAGNER:
        scaled(st->sigma_pa, wagner_factor(wagner_phi(st, sh->p[0], k_step)), f);
        return;
    case BEM_SHAPE_STALL:
        scaled(st->n, stall_factor(stall_gain(st->rho, st->c, st->dr, st->U), st->w_n, st->U, k_step), f);
        return;
    case BEM_SHAPE_NONE: break;
    }
    f[0] = f[1] = f[2] = 0.0;
}

/* Elements a shape block takes at a time, so that its factors and Wagner
 * powers fit in arrays on the stack; the sums carry across them in order. */
enum { SHAPE_SUB = 64 };

/* The stall factors of the elements k < m for the stall angle's sine
 * sin_as, in lanes across the elements. */
BEM_CLONES_AVX2
static void stall_factors(double rho, double dr, size_t m, const bem_shape_block *b, double sin_as,
                          double *restrict fac)
{
    const double *restrict c = b->c, *restrict w_n = b->w_n, *restrict U = b->U;
    for (size_t k = 0; k < m; k++) fac[k] = stall_factor(stall_gain(rho, c[k], dr, U[k]), w_n[k], U[k], sin_as);
}

enum { WAGNER_M0 = -WAGNER_M_MIN, WAGNER_NM = WAGNER_M_MAX - WAGNER_M_MIN + 1 };

/* exp(-B_e tau / 2^m) of the elements k < m, for every m in range, from
 * their shared exponentials we (pairs): pw[m - WAGNER_M_MIN][e][k], by the
 * square roots or squarings of wagner_phi_shared, in its order. */
BEM_CLONES_AVX2
static void wagner_powers(size_t m, const double *restrict we, double (*restrict pw)[2][SHAPE_SUB])
{
    for (size_t k = 0; k < m; k++) pw[WAGNER_M0][0][k] = we[2 * k], pw[WAGNER_M0][1][k] = we[2 * k + 1];
    for (int l = WAGNER_M0 + 1; l < WAGNER_NM; l++)
        for (int e = 0; e < 2; e++)
            for (size_t k = 0; k < m; k++) pw[l][e][k] = sqrt(pw[l - 1][e][k]);
    for (int l = WAGNER_M0 - 1; l >= 0; l--)
        for (int e = 0; e < 2; e++)
            for (size_t k = 0; k < m; k++) pw[l][e][k] = pw[l + 1][e][k] * pw[l + 1][e][k];
}

BEM_CLONES_AVX2
static void wagner_factors(size_t m, double (*restrict p)[SHAPE_SUB], double *restrict fac)
{
    for (size_t k = 0; k < m; k++) fac[k] = wagner_factor(jones_phi(p[0][k], p[1][k]));
}

void bem_effect_add_block(size_t m, const double *fac, const double *const v[3], double acc[3])
{
    double a0 = acc[0], a1 = acc[1], a2 = acc[2];
    for (size_t k = 0; k < m; k++) {
        a0 += fac[k] * v[0][k];
        a1 += fac[k] * v[1][k];
        a2 += fac[k] * v[2][k];
    }
    acc[0] = a0, acc[1] = a1, acc[2] = a2;
}

/* Shapes whose sums shape_sums_group forms together. */
enum { SHAPE_GROUP = 4 };

/* The sums of SHAPE_GROUP shapes from i0 over the elements k < m, each in
 * the elements' order, as one element at a time adds to it: twelve
 * independent chains in one loop instead of one chain at a time, whose
 * latency bound the sums. */
static void shape_sums_group(size_t m, double (*fac)[SHAPE_SUB], const double *const *v,
                             double *const f[3], int i0)
{
    double acc[SHAPE_GROUP][3];
    for (int i = 0; i < SHAPE_GROUP; i++)
        for (int a = 0; a < 3; a++) acc[i][a] = f[a][i0 + i];
    for (size_t k = 0; k < m; k++)
        for (int i = 0; i < SHAPE_GROUP; i++)
            for (int a = 0; a < 3; a++) acc[i][a] += fac[i][k] * v[a][k];
    for (int i = 0; i < SHAPE_GROUP; i++)
        for (int a = 0; a < 3; a++) f[a][i0 + i] = acc[i][a];
}

void bem_effect_shaped_block(bem_shape_kind kind, const bem_element_state *st, size_t m,
                             const bem_shape_block *b, int n, const double *ks, double *restrict fx,
                             double *restrict fy, double *restrict fz)
{
    double *const f[3] = {fx, fy, fz};
    for (size_t k0 = 0; k0 < m; k0 += SHAPE_SUB) {
        const size_t mk = m - k0 < SHAPE_SUB ? m - k0 : SHAPE_SUB;
        const bem_shape_block sub = {b->c + k0, b->w_n + k0, b->U + k0,
                                     {b->n[0] + k0, b->n[1] + k0, b->n[2] + k0},
                                     {b->sg[0] + k0, b->sg[1] + k0, b->sg[2] + k0},
                                     b->we ? b->we + 2 * k0 : NULL, b->dr};
        double pw[WAGNER_NM][2][SHAPE_SUB], fac[SHAPE_GROUP][SHAPE_SUB];
        if (kind == BEM_SHAPE_WAGNER) wagner_powers(mk, sub.we, pw);
        const double *const *v = kind == BEM_SHAPE_STALL ? sub.n : sub.sg;
        for (int i0 = 0; i0 < n; i0 += SHAPE_GROUP) {
            const int g = n - i0 < SHAPE_GROUP ? n - i0 : SHAPE_GROUP;
            for (int i = 0; i < g; i++) {
                if (kind == BEM_SHAPE_STALL) stall_factors(st->rho, b->dr, mk, &sub, ks[i0 + i], fac[i]);
                else wagner_factors(mk, pw[(int)ks[i0 + i] + WAGNER_M0], fac[i]);
            }
            if (g == SHAPE_GROUP) {
                shape_sums_group(mk, fac, v, f, i0);
                continue;
            }
            for (int i = 0; i < g; i++) {
                double acc[3] = {f[0][i0 + i], f[1][i0 + i], f[2][i0 + i]};
                bem_effect_add_block(mk, fac[i], v, acc);
                for (int a = 0; a < 3; a++) f[a][i0 + i] = acc[a];
            }
        }
    }
}

void bem_effect_shaped_add(bem_shape_kind kind, const bem_element_state *st, int n,
                           const double *ks, double *restrict fx, double *restrict fy,
                           double *restrict fz)
{
    if (kind == BEM_SHAPE_WAGNER && !st->wagner) { /* no shared exponentials: k itself */
        for (int i = 0; i < n; i++) {
            const double k = wagner_factor(wagner_phi(st, ldexp(1.0, (int)ks[i]), ks[i]));
            fx[i] += k * st->sigma_pa[0];
            fy[i] += k * st->sigma_pa[1];
            fz[i] += k * st->sigma_pa[2];
        }
        return;
    }
    const bem_shape_block one = {&st->c, &st->w_n, &st->U, {&st->n[0], &st->n[1], &st->n[2]},
                                 {&st->sigma_pa[0], &st->sigma_pa[1], &st->sigma_pa[2]},
                                 st->wagner ? st->wagner_e : NULL, st->dr};
    bem_effect_shaped_block(kind, st, 1, &one, n, ks, fx, fy, fz);
}

int bem_effect_shape_scales_pa(const bem_effect_shape *sh) { return sh->kind == BEM_SHAPE_CLAPFLING; }

/* The envelope in s / s_up; the other kinds' factors are their constants. */
int bem_effect_shape_step_varies(const bem_effect_shape *sh) { return sh->kind == BEM_SHAPE_CLAPFLING; }

void bem_effect_shaped(const bem_effect_shape *sh, const bem_element_state *st, double f[3])
{
    int zero;
    bem_effect_shaped_at(sh, st, bem_effect_shaped_step(sh, st, &zero), f);
}

void bem_effect_amscale(const bem_element_state *st, double f[3])
{
    scaled(st->n, amscale_factor(st->rho, st->c, st->dr, st->a_n), f);
}

void bem_effect_bodydrag(const double v_body[3], double f[3])
{
    scaled(v_body, -1e-3 * sqrt(dot3(v_body, v_body)), f);
}

void bem_effect_element(bem_effect_id id, const bem_element_state *st, double f[3])
{
    switch (id) {
    case BEM_EFFECT_CLAPFLING: bem_effect_clapfling(st, f); return;
    case BEM_EFFECT_ROTATIONAL: bem_effect_rotational(st, f); return;
    case BEM_EFFECT_LEV: bem_effect_lev(st, f); return;
    case BEM_EFFECT_WAGNER: bem_effect_wagner(st, f); return;
    case BEM_EFFECT_AMSCALE: bem_effect_amscale(st, f); return;
    case BEM_EFFECT_BODYDRAG:
    case BEM_EFFECT_COUNT: break;
    }
    f[0] = f[1] = f[2] = 0.0;
}

int bem_effect_on_sigma_pa(bem_effect_id id)
{
    return id == BEM_EFFECT_CLAPFLING || id == BEM_EFFECT_WAGNER;
}

int bem_effect_has_block(bem_effect_id id)
{
    return catalogue[id].level == BEM_EFFECT_ELEMENT;
}

BEM_CLONES_AVX2
static void rotational_block(double rho, double dr, size_t m, const double *restrict c,
                             const double *restrict U, const double *restrict pitch_rate,
                             double *restrict fac)
{
    for (size_t k = 0; k < m; k++) fac[k] = rotational_factor(rho, U[k], pitch_rate[k], c[k], dr);
}

BEM_CLONES_AVX2
static void lev_block(double rho, double dr, size_t m, const double *restrict c,
                      const double *restrict w_n, const double *restrict w_c,
                      const double *restrict U, double *restrict fac)
{
    for (size_t k = 0; k < m; k++) fac[k] = lev_factor(rho, c[k], dr, w_n[k], w_c[k], U[k]);
}

void bem_effect_factor_block(bem_effect_id id, const bem_element_state *st, size_t m,
                             const bem_element_block *b, double *restrict fac)
{
    const double rho = st->rho, dr = b->dr;
    switch (id) {
    case BEM_EFFECT_CLAPFLING: {
        const double k = clapfling_factor(st);
        for (size_t j = 0; j < m; j++) fac[j] = k;
        return;
    }
    case BEM_EFFECT_ROTATIONAL: rotational_block(rho, dr, m, b->c, b->U, b->pitch_rate, fac); return;
    case BEM_EFFECT_LEV: lev_block(rho, dr, m, b->c, b->w_n, b->w_c, b->U, fac); return;
    case BEM_EFFECT_WAGNER:
        for (size_t j = 0; j < m; j++)
            fac[j] = wagner_factor(st->wagner ? jones_phi(b->wagner_e[2 * j], b->wagner_e[2 * j + 1])
                                              : bem_wagner_phi(wagner_tau_at(st, b->r[j], b->c[j])));
        return;
    case BEM_EFFECT_AMSCALE:
        for (size_t j = 0; j < m; j++) fac[j] = amscale_factor(rho, b->c[j], dr, b->a_n[j]);
        return;
    case BEM_EFFECT_BODYDRAG:
    case BEM_EFFECT_COUNT: break;
    }
    for (size_t j = 0; j < m; j++) fac[j] = 0.0;
}

void bem_effect_wingbeat(bem_effect_id id, const bem_element_state *st, double f[3])
{
    if (id == BEM_EFFECT_BODYDRAG) {
        bem_effect_bodydrag(st->v_body, f);
        return;
    }
    f[0] = f[1] = f[2] = 0.0;
}
