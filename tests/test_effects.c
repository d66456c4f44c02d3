/*
 * The hidden-effect catalogue (effects.h, docs/effects.md): each regressor's
 * own formula and limits, the exact pitch rate, the state layers, and the
 * engine's evaluation of the regressors inside its element loop.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/engine/blade.h"
#include "bemfit/engine/effects.h"
#include "bemfit/engine/terms.h"
#include "bemfit/io/shipped.h"
#include "bemfit/kin/kinematics.h"
#include "bemfit/kin/wing.h"
#include "bemfit/kin/wingbeat.h"
#include "bemfit/sim/simulate.h"
#include "check.h"
#include "random_wingbeat.h"

#define PI 3.14159265358979323846

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static double norm3(const double a[3]) { return sqrt(dot3(a, a)); }

/* The element layer as the engine forms it: the Wagner exponentials first
 * (when st->wagner), then the rest. */
static void element_layer(bem_element_state *st, double r_hat, double c_hat, double dr,
                          const double omega[3], const double e_c[3], const double n[3],
                          double w_c, double w_n, double a_n)
{
    double x[2], e[2] = {0.0, 0.0};
    bem_element_state_wagner(st, &r_hat, &c_hat, 1, x, e);
    bem_element_state_element(st, r_hat, c_hat, dr, omega, e_c, n, w_c, w_n, a_n, e);
}

/* A state of one element at one step, built from a wingbeat through the
 * public point kinematics (the reference path of MODEL.md §5). */
static void element_at(const bem_wingbeat *wb, double mean_chord_hat, double s, bem_side side,
                       double r_hat, double c_hat, double xle_hat, double f_q, bem_element_state *st)
{
    bem_kin k;
    bem_body_state b;
    bem_wing_state w;
    bem_kin_eval(wb, s, &k);
    bem_body_state_from(&k, 0, &b);
    bem_wing_state_from(&k, side, &w);
    bem_element_state_wingbeat(st, wb, mean_chord_hat, 100);
    bem_element_state_step(st, &b, s);
    bem_element_state_wing(st, &k, &b, side);
    const double R = wb->length, c = c_hat * R, xle = xle_hat * R;
    double omega[3], v[3], a[3], ec[3], n[3];
    bem_wing_pitch(&w, r_hat, 0, omega);
    bem_point_kinematics(&b, &w, side, wb->hinge, r_hat * R, xle - f_q * c, omega, NULL, v, NULL,
                         ec, n);
    bem_point_kinematics(&b, &w, side, wb->hinge, r_hat * R, xle - 0.5 * c, omega, NULL, NULL, a,
                         NULL, NULL);
    element_layer(st, r_hat, c_hat, R / 20.0, omega, ec, n, -dot3(v, ec), -dot3(v, n),
                              dot3(a, n));
}

/* Omega is the rate at which the normal flow changes along the chord:
 * w_n(x1) - w_n(x2) = Omega (x1 - x2) for any two chord points of a rigid
 * element, on a moving, rotating body and both wings. */
static void test_pitch_rate(void)
{
    uint64_t seed = 42;
    double worst = 0.0;
    for (int trial = 0; trial < 40; trial++) {
        test_wingbeat t;
        test_random_wingbeat(&t, &seed);
        const bem_wingbeat *wb = &t.wb;
        const double s = test_uniform(&seed, 0.0, 1.0), r_hat = test_uniform(&seed, 0.05, 0.95);
        for (int side = 0; side < 2; side++) {
            bem_element_state st;
            element_at(wb, 0.28, s, (bem_side)side, r_hat, 0.3, 0.02, 0.75, &st);
            bem_kin k;
            bem_body_state b;
            bem_wing_state w;
            bem_kin_eval(wb, s, &k);
            bem_body_state_from(&k, 0, &b);
            bem_wing_state_from(&k, (bem_side)side, &w);
            double omega[3], v1[3], v2[3], n[3], p0[3], p1[3];
            bem_wing_pitch(&w, r_hat, 0, omega);
            const double x1 = 2e-3, x2 = -3e-3;
            bem_point_kinematics(&b, &w, (bem_side)side, wb->hinge, r_hat * wb->length, x1, omega,
                                 NULL, v1, NULL, NULL, n);
            bem_point_kinematics(&b, &w, (bem_side)side, wb->hinge, r_hat * wb->length, x2, omega,
                                 NULL, v2, NULL, NULL, NULL);
            const double num = (-dot3(v1, n) + dot3(v2, n)) / (x1 - x2);
            const double err = fabs(st.pitch_rate - num) / (fabs(num) + 1.0);
            worst = fmax(worst, err);
            /* The span axis is the hinge-to-tip direction. */
            bem_point_kinematics(&b, &w, (bem_side)side, wb->hinge, 0.0, 0.0, omega, p0, NULL, NULL,
                                 NULL, NULL);
            bem_point_kinematics(&b, &w, (bem_side)side, wb->hinge, wb->length, 0.0, omega, p1,
                                 NULL, NULL, NULL, NULL);
            double e[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]}, ne = norm3(e);
            for (int i = 0; i < 3; i++)
                CHECK_CLOSE(st.e_s[i], e[i] / ne, 1e-12, 1e-12, "span axis");
        }
    }
    CHECK(worst < 1e-10, "pitch rate differs from the chordwise change of w_n by %.3g", worst);
}

/* Properties of each regressor's own formula. */
static void test_formulas(void)
{
    bem_element_state st;
    memset(&st, 0, sizeof st);
    st.rho = 1.2;
    st.length = 10e-3;
    st.mean_chord = 3e-3;
    st.s_up = 0.5;
    st.period = 5e-3;
    st.side = BEM_WING_R;
    const double ec[3] = {1, 0, 0}, n[3] = {0, 0, 1}, om[3] = {0.5, 0.0, 0.0};
    double f[3];

    /* LEV: zero at alpha 0 and 90 deg; sin^2 cos at 45 deg, along the normal flow. */
    element_layer(&st, 0.5, 0.3, 0.5e-3, om, ec, n, 4.0, 0.0, 0.0);
    bem_effect_lev(&st, f);
    CHECK(norm3(f) == 0.0, "lev at alpha 0: %g", norm3(f));
    element_layer(&st, 0.5, 0.3, 0.5e-3, om, ec, n, 0.0, 4.0, 0.0);
    bem_effect_lev(&st, f);
    CHECK(norm3(f) == 0.0, "lev at alpha 90: %g", norm3(f));
    element_layer(&st, 0.5, 0.3, 0.5e-3, om, ec, n, -3.0, -3.0, 0.0);
    bem_effect_lev(&st, f);
    const double U = sqrt(18.0), q = 0.5 * 1.2 * st.c * st.dr * U * U;
    CHECK_CLOSE(f[2], -q * 0.5 * sqrt(0.5), 1e-14, 0, "lev at alpha 45");
    CHECK_CLOSE(bem_element_state_alpha(&st), PI / 4, 1e-15, 0, "alpha");

    /* Rotational: zero without pitch rate, -rho U Omega c^2 dr n otherwise. */
    st.spin = 0.0;
    double still[3] = {0.5, 0.0, 0.0};
    element_layer(&st, 0.5, 0.3, 0.5e-3, still, ec, n, -3.0, 1.0, 0.0);
    bem_effect_rotational(&st, f);
    CHECK(norm3(f) == 0.0, "rotational with zero pitch rate: %g", norm3(f));
    double turning[3] = {0.5, 100.0, 0.0};
    element_layer(&st, 0.5, 0.3, 0.5e-3, turning, ec, n, -3.0, 1.0, 0.0);
    bem_effect_rotational(&st, f);
    CHECK_CLOSE(f[2], -1.2 * sqrt(10.0) * 100.0 * st.c * st.c * st.dr, 1e-14, 0, "rotational");

    /* Wagner: Phi(0) = 1/2, Phi -> 1 long after the reversal; the regressor
     * is C_ref (Phi - 1) sigma_Pa. */
    CHECK_CLOSE(bem_wagner_phi(0.0), 0.5, 1e-15, 0, "Phi(0)");
    CHECK(1.0 - bem_wagner_phi(1000.0) < 1e-15, "Phi(1000) = %.17g", bem_wagner_phi(1000.0));
    st.phi_rev[0][0] = 0.0;
    st.phi[0] = 0.0;
    st.downstroke = 1;
    element_layer(&st, 0.5, 0.3, 0.5e-3, om, ec, n, -3.0, 1.0, 0.0);
    bem_effect_wagner(&st, f);
    CHECK_CLOSE(f[2], BEM_EFFECT_CPA_REF * -0.5 * st.sigma_pa[2], 1e-14, 0, "wagner at reversal");
    st.phi[0] = 3.0e3; /* a stroke arc of 30 000 semichords: long after */
    bem_effect_wagner(&st, f);
    CHECK(fabs(f[2]) < 1e-12 * fabs(st.sigma_pa[2]), "wagner long after: %g", f[2]);
    /* With the shared exponentials: Phi(0) = 1/2 at every k at the reversal,
     * and tau = 0 on an element without chord. */
    st.phi[0] = 0.0;
    st.wagner = 1;
    element_layer(&st, 0.5, 0.3, 0.5e-3, om, ec, n, -3.0, 1.0, 0.0);
    for (double k = 0.25; k <= 4.0; k *= 2.0) {
        const bem_effect_shape wag = {BEM_SHAPE_WAGNER, {k, 0, 0}};
        bem_effect_shaped(&wag, &st, f);
        CHECK(f[2] == BEM_EFFECT_CPA_REF * -0.5 * st.sigma_pa[2],
              "shared wagner k = %g at reversal: %.17g", k, f[2]);
    }
    st.phi[0] = 1.0;
    element_layer(&st, 0.5, 0.0, 0.5e-3, om, ec, n, -3.0, 1.0, 0.0);
    CHECK(st.wagner_e[0] == 1.0 && st.wagner_e[1] == 1.0,
          "wagner exponentials without chord: %g %g", st.wagner_e[0], st.wagner_e[1]);
    st.wagner = 0;

    /* Clap-and-fling: the full gain at zero separation at the start of the
     * downstroke, nothing at a large separation or in the upstroke. */
    bem_body_state b;
    memset(&b, 0, sizeof b);
    for (int i = 0; i < 9; i++) b.rb.r[i] = i % 4 == 0 ? 1.0 : 0.0;
    st.tip_sep[0] = 0.0;
    bem_element_state_step(&st, &b, 0.0);
    element_layer(&st, 0.5, 0.3, 0.5e-3, om, ec, n, -3.0, 1.0, 0.0);
    bem_effect_clapfling(&st, f);
    CHECK_CLOSE(f[2], BEM_EFFECT_CPA_REF / BEM_CLAPFLING_NORM * st.sigma_pa[2], 1e-14, 0,
                "clapfling at zero separation");
    st.tip_sep[0] = 60.0;
    bem_element_state_step(&st, &b, 0.0);
    bem_effect_clapfling(&st, f);
    CHECK(fabs(f[2]) < 1e-20, "clapfling at 60 chords: %g", f[2]);
    st.tip_sep[0] = 0.0;
    bem_element_state_step(&st, &b, 0.7);
    bem_effect_clapfling(&st, f);
    CHECK(norm3(f) == 0.0, "clapfling in the upstroke: %g", norm3(f));

    /* Added mass: sigma_A = -(pi/4) rho c^2 dr a_n n. */
    element_layer(&st, 0.5, 0.3, 0.5e-3, om, ec, n, -3.0, 1.0, 250.0);
    bem_effect_amscale(&st, f);
    CHECK_CLOSE(f[2], -(PI / 4) * 1.2 * st.c * st.c * st.dr * 250.0, 1e-14, 0, "amscale");

    /* Body drag: zero at hover, -|V| V (per mN/(m/s)^2) otherwise. */
    const double hover[3] = {0, 0, 0}, fwd[3] = {1.5, 0, -0.5};
    bem_effect_bodydrag(hover, f);
    CHECK(norm3(f) == 0.0, "body drag at hover");
    bem_effect_bodydrag(fwd, f);
    CHECK_CLOSE(f[0], -1e-3 * sqrt(2.5) * 1.5, 1e-15, 0, "body drag x");
    CHECK_CLOSE(f[2], 1e-3 * sqrt(2.5) * 0.5, 1e-15, 0, "body drag z");

    /* The catalogue: names round-trip and the levels are right. */
    for (int i = 0; i < BEM_EFFECT_COUNT; i++) {
        const bem_effect_info *info = bem_effect_info_of((bem_effect_id)i);
        CHECK(info && bem_effect_lookup(info->name) == i, "catalogue entry %d", i);
    }
    CHECK(bem_effect_lookup("nonsense") == -1, "unknown name");
    CHECK(bem_effect_info_of(BEM_EFFECT_BODYDRAG)->level == BEM_EFFECT_WINGBEAT, "body drag level");
}

/* The wingbeat layer on the standard hovering wingbeat: upstroke at s = 1/2,
 * tip separations from the tip positions, the closed-form mean velocity. */
static void test_wingbeat_layer(const bem_wing_shape *shape)
{
    double coef[BEM_SIM_NCOEF];
    bem_wingbeat wb;
    bem_sim_hover_wingbeat(&wb, coef);
    const double mc = bem_wing_shape_mean_chord(shape);
    bem_element_state st;
    bem_element_state_wingbeat(&st, &wb, mc, 100);
    CHECK_CLOSE(st.s_up, 0.5, 0, 1e-12, "upstroke phase of the hover wingbeat");
    /* Tips at phi = 8 -/+ 41 deg, theta = -4 +/- 39 - 6 sin(4 pi s) deg: symmetric
     * wings, so the separation is twice the tip's y. */
    for (int k = 0; k < 2; k++) {
        const double phi = (8.0 + (k ? 41.0 : -41.0)) * PI / 180, theta = (-4.0 + (k ? -39.0 : 39.0)) * PI / 180;
        const double y = wb.hinge[1] + wb.length * cos(phi) * cos(theta);
        CHECK_CLOSE(st.tip_sep[k], 2.0 * y / (mc * wb.length), 1e-12, 0, "tip separation");
    }
    /* Mean body velocity against a brute-force mean over the grid. */
    uint64_t seed = 7;
    test_wingbeat t;
    test_random_wingbeat(&t, &seed);
    const int n_t = 37;
    bem_element_state_wingbeat(&st, &t.wb, mc, n_t);
    for (int i = 0; i < 3; i++) {
        double sum = 0.0;
        for (int tau = 0; tau < n_t; tau++) {
            bem_kin k;
            bem_kin_eval(&t.wb, (double)tau / n_t, &k);
            sum += k.q[BEM_VAR_X + i][1];
        }
        CHECK_CLOSE(st.v_body[i], sum / n_t, 1e-11, 1e-15, "mean body velocity");
    }
}

/* The Wagner terms of an element from its shared exponentials against the
 * direct exp on the same state: the catalogue's wagner and k = 1 bitwise
 * (the catalogue's output as before, and diagnose excludes an exact
 * duplicate column), k = 2^m to rounding, and the k the exponentials do not
 * serve (not a power of two, or 2^m beyond -4 <= m <= 2) the direct exp
 * itself. */
/* One trial's draws: a random wingbeat, a phase and an element. */
typedef struct {
    test_wingbeat t;
    double s, r_hat, c_hat, xle_hat;
} element_draw;

static void draw_element(const bem_wing_shape *shape, uint64_t *seed, element_draw *d)
{
    test_random_wingbeat(&d->t, seed);
    d->s = test_uniform(seed, 0.0, 1.0);
    d->r_hat = test_uniform(seed, 0.05, 0.95);
    bem_wing_shape_at(shape, d->r_hat, &d->c_hat, &d->xle_hat);
}

/* The drawn element's state on side, its element layer formed again with
 * (wagner 1) or without the shared Wagner exponentials. */
static void drawn_state(const element_draw *d, double mc, bem_side side, int wagner,
                        bem_element_state *st)
{
    element_at(&d->t.wb, mc, d->s, side, d->r_hat, d->c_hat, d->xle_hat, 0.75, st);
    const double om[3] = {st->omega[0], st->omega[1], st->omega[2]};
    const double ec[3] = {st->e_c[0], st->e_c[1], st->e_c[2]};
    const double n[3] = {st->n[0], st->n[1], st->n[2]};
    st->wagner = wagner;
    element_layer(st, d->r_hat, d->c_hat, st->dr, om, ec, n, st->w_c, st->w_n, st->a_n);
}

static void test_wagner_shared(const bem_wing_shape *shape)
{
    const double rounded_k[] = {1.0 / 16, 1.0 / 8, 0.25, 0.5, 2.0, 4.0};
    const double exact_k[] = {1.0, 3.0, 1.0 / 32, 8.0};
    const int n_rounded = (int)(sizeof rounded_k / sizeof rounded_k[0]);
    const int n_exact = (int)(sizeof exact_k / sizeof exact_k[0]);
    const double mc = bem_wing_shape_mean_chord(shape);
    uint64_t seed = 5;
    int rounded_apart = 0;
    for (int trial = 0; trial < 40; trial++) {
        element_draw d;
        draw_element(shape, &seed, &d);
        for (int side = 0; side < 2; side++) {
            bem_element_state st, direct;
            drawn_state(&d, mc, (bem_side)side, 1, &st);
            direct = st;
            direct.wagner = 0;
            double f[3], g[3];
            bem_effect_wagner(&st, f);
            bem_effect_wagner(&direct, g);
            CHECK(norm3(g) > 0.0, "wagner is zero at s = %g", d.s);
            CHECK(!memcmp(f, g, sizeof f), "shared wagner is not bitwise the direct one");
            for (int i = 0; i < n_rounded + n_exact; i++) {
                const double k = i < n_rounded ? rounded_k[i] : exact_k[i - n_rounded];
                const bem_effect_shape wag = {BEM_SHAPE_WAGNER, {k, 0, 0}};
                bem_effect_shaped(&wag, &st, f);
                bem_effect_shaped(&wag, &direct, g);
                if (i >= n_rounded) {
                    CHECK(!memcmp(f, g, sizeof f), "wagner k = %g: not bitwise the direct exp", k);
                    continue;
                }
                for (int a = 0; a < 3; a++)
                    CHECK_CLOSE(f[a], g[a], 1e-13, 0, "wagner k = 2^m, shared exponentials");
                rounded_apart += memcmp(f, g, sizeof f) != 0;
            }
        }
    }
    CHECK(rounded_apart > 0, "the state's shared exponentials were never used");
}

/* bem_effect_factor_block, the chunk-at-once evaluation the engine uses when
 * every term is from the catalogue, against bem_effect_element on a state
 * filled per element: bitwise, with and without the shared Wagner
 * exponentials, on elements of drawn wingbeats, phases and spans (U = 0
 * among them for lev), in blocks of one and of several elements. */
static void test_factor_block(const bem_wing_shape *shape)
{
    enum { M = 7 };
    const double mc = bem_wing_shape_mean_chord(shape);
    uint64_t seed = 23;
    int bad = 0, checked = 0;
    for (int trial = 0; trial < 30; trial++) {
        for (int side = 0; side < 2; side++)
            for (int wagner = 0; wagner < 2; wagner++) {
                bem_element_state st[M];
                double r[M], c[M], U[M], wn[M], wc[M], an[M], pr[M], we[2 * M];
                for (int k = 0; k < M; k++) {
                    element_draw d;
                    draw_element(shape, &seed, &d);
                    drawn_state(&d, mc, (bem_side)side, wagner, &st[k]);
                    if (k > 0) { /* the block shares the first element's step and wing layers */
                        bem_element_state one = st[0];
                        const double om[3] = {st[k].omega[0], st[k].omega[1], st[k].omega[2]};
                        const double ec[3] = {st[k].e_c[0], st[k].e_c[1], st[k].e_c[2]};
                        const double n[3] = {st[k].n[0], st[k].n[1], st[k].n[2]};
                        const double w_n = k == M - 1 ? 0.0 : st[k].w_n, w_c = k == M - 1 ? 0.0 : st[k].w_c;
                        bem_element_state_element(&one, st[k].r_hat, st[k].c / one.length, one.dr, om, ec, n,
                                                  w_c, w_n, st[k].a_n, st[k].wagner_e);
                        st[k] = one;
                    }
                    r[k] = st[k].r, c[k] = st[k].c, U[k] = st[k].U, wn[k] = st[k].w_n, wc[k] = st[k].w_c;
                    an[k] = st[k].a_n, pr[k] = st[k].pitch_rate;
                    we[2 * k] = st[k].wagner_e[0], we[2 * k + 1] = st[k].wagner_e[1];
                }
                const bem_element_block b = {st[0].dr, r, c, U, wn, wc, an, pr, we};
                for (int id = 0; id < BEM_EFFECT_COUNT; id++) {
                    if (!bem_effect_has_block((bem_effect_id)id)) continue;
                    double fac[M];
                    for (int len = 1; len <= M; len += M - 1) {
                        bem_effect_factor_block((bem_effect_id)id, &st[0], (size_t)len, &b, fac);
                        for (int k = 0; k < len; k++) {
                            double want[3], got[3];
                            bem_effect_element((bem_effect_id)id, &st[k], want);
                            const double *v = bem_effect_on_sigma_pa((bem_effect_id)id) ? st[k].sigma_pa : st[k].n;
                            for (int i = 0; i < 3; i++) got[i] = fac[k] * v[i];
                            bad += memcmp(got, want, sizeof got) != 0;
                            checked++;
                        }
                    }
                }
            }
    }
    CHECK(bad == 0, "%d of %d block forces differ from bem_effect_element", bad, checked);
    CHECK(!bem_effect_has_block(BEM_EFFECT_BODYDRAG), "body drag has no force per element");
}

/* bem_effect_shaped_add, the kind-at-once evaluation the engine uses for
 * diagnose's stall and Wagner members, against one bem_effect_shaped_at per
 * shape added to the same sums: bitwise, with and without the state's
 * shared exponentials, past and short of each stall angle. */
static void test_shaped_add(const bem_wing_shape *shape)
{
    enum { NSTALL = 4, NWAG = 7 };
    const double stall_deg[NSTALL] = {20, 35, 50, 70};
    const double mc = bem_wing_shape_mean_chord(shape);
    uint64_t seed = 11;
    int stalled = 0, unstalled = 0;
    for (int trial = 0; trial < 40; trial++) {
        element_draw d;
        draw_element(shape, &seed, &d);
        for (int shared = 0; shared < 2; shared++) {
            bem_element_state st;
            drawn_state(&d, mc, (bem_side)(trial % 2), shared, &st);
            enum { N = NSTALL + NWAG };
            bem_effect_shape sh[N];
            double k_step[N], got[3][N], want[3][N]; /* sums by axis, of shape i at [.][i] */
            for (int i = 0; i < N; i++) {
                memset(&sh[i], 0, sizeof sh[i]);
                sh[i].kind = i < NSTALL ? BEM_SHAPE_STALL : BEM_SHAPE_WAGNER;
                sh[i].p[0] = i < NSTALL ? stall_deg[i] * BEM_PI / 180 : ldexp(1.0, i - NSTALL - 4);
                int zero;
                k_step[i] = bem_effect_shaped_step(&sh[i], &st, &zero);
                for (int a = 0; a < 3; a++) got[a][i] = want[a][i] = test_uniform(&seed, -1e-3, 1e-3);
            }
            bem_effect_shaped_add(BEM_SHAPE_STALL, &st, NSTALL, k_step, got[0], got[1], got[2]);
            bem_effect_shaped_add(BEM_SHAPE_WAGNER, &st, NWAG, k_step + NSTALL, got[0] + NSTALL,
                                  got[1] + NSTALL, got[2] + NSTALL);
            for (int i = 0; i < N; i++) {
                double f[3];
                bem_effect_shaped_at(&sh[i], &st, k_step[i], f);
                for (int a = 0; a < 3; a++) want[a][i] += f[a];
                if (i < NSTALL) *(norm3(f) > 0.0 ? &stalled : &unstalled) += 1;
            }
            CHECK(!memcmp(got, want, sizeof got), "shaped_add is not bitwise the shapes one by one "
                                                   "(trial %d, shared %d)", trial, shared);
        }
    }
    CHECK(stalled > 10 && unstalled > 10, "stall past/short of its angle: %d/%d", stalled, unstalled);
}

/* The stroke sum (mN, lab) of n regressors, each the force f(q, st) of an
 * element, by a plain loop over 100 steps, both wings and 20 elements
 * through the reference point kinematics: what the engine must equal. */
typedef void (*element_force_fn)(const void *ctx, int q, const bem_element_state *st, double f[3]);

static void plain_sum(const bem_wingbeat *wb, const bem_wing_shape *shape, int n,
                      element_force_fn force, const void *ctx, double acc[][3])
{
    const double mc = bem_wing_shape_mean_chord(shape);
    for (int q = 0; q < n; q++) acc[q][0] = acc[q][1] = acc[q][2] = 0.0;
    for (int tau = 0; tau < 100; tau++)
        for (int side = 0; side < 2; side++)
            for (int j = 0; j < 20; j++) {
                const double rh = (j + 0.5) / 20;
                double ch, xh;
                bem_wing_shape_at(shape, rh, &ch, &xh);
                bem_element_state st;
                element_at(wb, mc, tau / 100.0, (bem_side)side, rh, ch, xh, 0.75, &st);
                for (int q = 0; q < n; q++) {
                    double f[3];
                    force(ctx, q, &st, f);
                    for (int i = 0; i < 3; i++) acc[q][i] += f[i] * 1e3 / 100;
                }
            }
}

static void catalogue_force(const void *ctx, int q, const bem_element_state *st, double f[3])
{
    (void)ctx;
    bem_effect_element((bem_effect_id)q, st, f);
}

static void shaped_force(const void *ctx, int q, const bem_element_state *st, double f[3])
{
    bem_effect_shaped(&((const bem_term *)ctx)[q].shape, st, f);
}

/* The engine: sums without effects unchanged bitwise, the regressors equal
 * to a plain per-element sum, batches equal to single calls, the clap-and-
 * fling normalisation, and amscale equal to Sigma_A. */
static void test_engine(const bem_wing_shape *shape)
{
    bem_error err = {0};
    bem_options o;
    bem_options_default(&o);
    bem_engine *plain = bem_engine_new(&o, shape, &err), *fx = bem_engine_new(&o, shape, &err);
    o.threads = 2;
    bem_engine *batch = bem_engine_new(&o, shape, &err);
    CHECK(plain && fx && batch, "engines: %s", err.msg);
    if (!plain || !fx || !batch) return;
    bem_effect_id all[BEM_EFFECT_COUNT];
    for (int i = 0; i < BEM_EFFECT_COUNT; i++) all[i] = (bem_effect_id)i;
    CHECK(bem_engine_set_effects(fx, all, BEM_EFFECT_COUNT, &err) == BEM_OK, "%s", err.msg);
    CHECK(bem_engine_set_effects(batch, all, BEM_EFFECT_COUNT, &err) == BEM_OK, "%s", err.msg);
    const bem_effect_id twice[2] = {BEM_EFFECT_LEV, BEM_EFFECT_LEV};
    CHECK(bem_engine_set_effects(plain, twice, 2, &err) == BEM_ERR_RANGE, "a repeated effect");
    CHECK(bem_engine_set_effects(plain, NULL, 0, &err) == BEM_OK, "no effects");

    uint64_t seed = 11;
    enum { N = 6 };
    test_wingbeat t[N];
    bem_wingbeat wbs[N];
    bem_sums sb[N];
    for (int i = 0; i < N; i++) {
        test_random_wingbeat(&t[i], &seed);
        wbs[i] = t[i].wb;
    }
    CHECK(bem_engine_sums_batch(batch, N, wbs, sb, NULL, &err) == BEM_OK, "batch: %s", err.msg);
    for (int i = 0; i < N; i++) {
        bem_sums s0, s1;
        CHECK(bem_engine_sums(plain, &wbs[i], &s0, &err) == BEM_OK, "%s", err.msg);
        CHECK(bem_engine_sums(fx, &wbs[i], &s1, &err) == BEM_OK, "%s", err.msg);
        CHECK(s0.n_extra == 0 && s1.n_extra == BEM_EFFECT_COUNT, "n_extra %d %d", s0.n_extra,
              s1.n_extra);
        CHECK(!memcmp(s0.pa, s1.pa, sizeof s0.pa) && !memcmp(s0.d0, s1.d0, sizeof s0.d0) &&
                  !memcmp(s0.am, s1.am, sizeof s0.am) && !memcmp(s0.fmeas, s1.fmeas, sizeof s0.fmeas),
              "the base sums change when effects are on");
        double zero = 0.0;
        for (int q = 0; q < BEM_MAX_EFFECTS; q++)
            for (int k = 0; k < 6; k++) zero += fabs((&s0.extra[q][0][0])[k]);
        CHECK(zero == 0.0, "extras without effects");
        CHECK(!memcmp(s1.pa, sb[i].pa, sizeof s1.pa) && !memcmp(s1.am, sb[i].am, sizeof s1.am) &&
                  !memcmp(s1.extra, sb[i].extra, sizeof s1.extra) && s1.n_extra == sb[i].n_extra,
              "batch of %d threads differs", o.threads);
        for (int side = 0; side < 2; side++)
            for (int ax = 0; ax < 3; ax++)
                CHECK_CLOSE(s1.extra[BEM_EFFECT_AMSCALE][side][ax], s1.am[side][ax], 1e-12, 1e-15,
                            "amscale regressor = Sigma_A");
    }

    /* The regressors against a plain loop over steps and elements through
     * the reference point kinematics. */
    {
        const bem_wingbeat *wb = &wbs[0];
        bem_sums s1;
        bem_engine_sums(fx, wb, &s1, &err);
        double acc[BEM_EFFECT_COUNT][3];
        plain_sum(wb, shape, BEM_EFFECT_COUNT, catalogue_force, NULL, acc);
        const double mc = bem_wing_shape_mean_chord(shape);
        bem_element_state st;
        bem_element_state_wingbeat(&st, wb, mc, 100);
        double fw[3];
        bem_effect_wingbeat(BEM_EFFECT_BODYDRAG, &st, fw);
        for (int i = 0; i < 3; i++) acc[BEM_EFFECT_BODYDRAG][i] = fw[i] * 1e3;
        for (int q = 0; q < BEM_EFFECT_COUNT; q++) {
            double scale = 0.0;
            for (int i = 0; i < 3; i++) scale = fmax(scale, fabs(acc[q][i]));
            for (int i = 0; i < 3; i++)
                CHECK_CLOSE(s1.extra[q][0][i] + s1.extra[q][1][i], acc[q][i], 0, 1e-9 * scale + 1e-18,
                            bem_effect_info_of((bem_effect_id)q)->name);
        }
    }

    /* The shaped terms of diagnose's families through bem_engine_columns
     * (clap-and-fling summed per step as its factor times the step's
     * Sigma_Pa) against the same plain loop, element by element. */
    {
        const bem_wingbeat *wb = &wbs[1];
        enum { NS = 5 };
        const double p[NS][4] = {{BEM_SHAPE_CLAPFLING, 0, 0.2, 1.0}, {BEM_SHAPE_CLAPFLING, 1, 0.3, 0.5},
                                 {BEM_SHAPE_CLAPFLING, 1, 0.5, 2.0}, {BEM_SHAPE_WAGNER, 0.5, 0, 0},
                                 {BEM_SHAPE_STALL, 0.7, 0, 0}};
        bem_term terms[NS];
        for (int q = 0; q < NS; q++) {
            memset(&terms[q], 0, sizeof terms[q]);
            terms[q].shape.kind = (bem_shape_kind)p[q][0];
            for (int k = 0; k < 3; k++) terms[q].shape.p[k] = p[q][k + 1];
        }
        double scratch[BEM_COLUMNS_SCRATCH(NS)], cols[3 * NS], acc[NS][3];
        CHECK(bem_engine_columns(plain, wb, terms, NS, scratch, cols, &err) == BEM_OK, "columns: %s",
              err.msg);
        plain_sum(wb, shape, NS, shaped_force, terms, acc);
        for (int q = 0; q < NS; q++) {
            double scale = 0.0;
            for (int i = 0; i < 3; i++) scale = fmax(scale, fabs(acc[q][i]));
            CHECK(scale > 0.0, "shaped term %d is zero on this wingbeat", q);
            for (int i = 0; i < 3; i++)
                CHECK(fabs(cols[3 * q + i] - acc[q][i]) <= 1e-9 * scale, "shaped term %d: %.17g, %.17g",
                      q, cols[3 * q + i], acc[q][i]);
        }
    }

    /* The chunk path (every live term from the catalogue or a stall or
     * Wagner shape) against the element-by-element path the same terms take
     * beside a user term: the same columns, bitwise, on the fast and the
     * reference kernels. */
    {
        enum { NC = 7 };
        const bem_effect_id ids[5] = {BEM_EFFECT_CLAPFLING, BEM_EFFECT_ROTATIONAL, BEM_EFFECT_LEV,
                                      BEM_EFFECT_WAGNER, BEM_EFFECT_AMSCALE};
        bem_term terms[NC + 1];
        memset(terms, 0, sizeof terms);
        for (int q = 0; q < 5; q++) terms[q].catalogue = 1, terms[q].effect = ids[q];
        terms[5].shape.kind = BEM_SHAPE_STALL;
        terms[5].shape.p[0] = 0.3;
        terms[6].shape.kind = BEM_SHAPE_WAGNER;
        terms[6].shape.p[0] = 0.5;
        CHECK(bem_term_parse("user = rho * U * w_n * c * dr @ normal", &terms[NC], &err) == BEM_OK,
              "user term: %s", err.msg);
        bem_options ro, wide;
        bem_options_default(&ro);
        ro.kernel = BEM_KERNEL_REFERENCE;
        bem_options_default(&wide);
        wide.n_e = 150; /* chunks longer than a shape block's 64 elements */
        bem_engine *ref = bem_engine_new(&ro, shape, &err), *many = bem_engine_new(&wide, shape, &err);
        CHECK(ref != NULL && many != NULL, "engines: %s", err.msg);
        for (int kern = 0; ref && many && kern < 3; kern++)
            for (int i = 0; i < N; i++) {
                bem_engine *en = kern == 2 ? many : kern ? ref : plain;
                double scratch[BEM_COLUMNS_SCRATCH(NC + 1)], alone[3 * NC], beside[3 * (NC + 1)];
                CHECK(bem_engine_columns(en, &wbs[i], terms, NC, scratch, alone, &err) == BEM_OK &&
                          bem_engine_columns(en, &wbs[i], terms, NC + 1, scratch, beside, &err) == BEM_OK,
                      "columns: %s", err.msg);
                CHECK(!memcmp(alone, beside, sizeof alone),
                      "%s, wingbeat %d: the chunk path is not bitwise the element path",
                      kern == 2 ? "150 elements" : kern ? "reference kernel" : "fast kernel", i);
            }
        bem_engine_free(ref);
        bem_engine_free(many);
        bem_term_clear(&terms[NC]);
    }

    /* The columns of a wingbeat and of its frozen-translation copy in one
     * pass (bem_engine_columns_iv) against bem_engine_columns of each,
     * bitwise: every catalogue term, body drag's wingbeat-level one among
     * them, shapes of the three kinds and two user terms (one per element
     * on the acceleration and the flow, one per wingbeat on the body's
     * velocity), on the fast kernel (with and without body motion) and the
     * reference one. */
    {
        enum { NT = BEM_EFFECT_COUNT + 5 };
        bem_term terms[NT];
        memset(terms, 0, sizeof terms);
        CHECK(bem_term_parse("acc = rho * c * dr * a_n * U @ normal", &terms[NT - 2], &err) == BEM_OK &&
                  bem_term_parse("vel = speed * V @ wingbeat", &terms[NT - 1], &err) == BEM_OK,
              "user terms: %s", err.msg);
        for (int q = 0; q < BEM_EFFECT_COUNT; q++) terms[q].catalogue = 1, terms[q].effect = (bem_effect_id)q;
        const bem_shape_kind kinds[3] = {BEM_SHAPE_CLAPFLING, BEM_SHAPE_WAGNER, BEM_SHAPE_STALL};
        const double p0[3] = {1, 0.5, 0.6}, p1[3] = {0.3, 0, 0}, p2[3] = {1.0, 0, 0};
        for (int k = 0; k < 3; k++) {
            bem_term *sh = &terms[BEM_EFFECT_COUNT + k];
            sh->shape.kind = kinds[k];
            sh->shape.p[0] = p0[k], sh->shape.p[1] = p1[k], sh->shape.p[2] = p2[k];
        }
        for (int kern = 0; kern < 3; kern++) {
            bem_options po;
            bem_options_default(&po);
            po.kernel = kern == 2 ? BEM_KERNEL_REFERENCE : BEM_KERNEL_FAST;
            po.no_body_motion = kern == 1;
            bem_engine *en = bem_engine_new(&po, shape, &err);
            CHECK(en != NULL, "engine: %s", err.msg);
            for (int i = 0; en && i < N; i++) {
                static double fcoef[4096];
                bem_wingbeat fz;
                CHECK(bem_wingbeat_ncoef(&wbs[i]) <= 4096, "wingbeat %d: too many coefficients", i);
                bem_wingbeat_frozen(&fz, fcoef, &wbs[i]);
                double scratch[2 * BEM_COLUMNS_SCRATCH(NT)], want[3 * NT], want_iv[3 * NT];
                double got[3 * NT], got_iv[3 * NT];
                int which = -1;
                CHECK(bem_engine_columns(en, &wbs[i], terms, NT, scratch, want, &err) == BEM_OK &&
                          bem_engine_columns(en, &fz, terms, NT, scratch, want_iv, &err) == BEM_OK &&
                          bem_engine_columns_iv(en, &wbs[i], terms, NT, scratch, got, got_iv, &which,
                                                &err) == BEM_OK,
                      "columns: %s", err.msg);
                CHECK(!memcmp(got, want, sizeof got) && !memcmp(got_iv, want_iv, sizeof got_iv),
                      "kernel %d, wingbeat %d: the paired columns are not bitwise each sweep's", kern, i);
                /* Teeth: the copy's columns are its own (not with the hinge held still,
                 * where only body drag and the translation's share differ). */
                CHECK(kern == 1 || memcmp(want, want_iv, sizeof want) != 0,
                      "kernel %d, wingbeat %d: the frozen copy's columns equal the wingbeat's", kern, i);
            }
            bem_engine_free(en);
        }
        bem_term_clear(&terms[NT - 2]);
        bem_term_clear(&terms[NT - 1]);
    }

    /* The Wagner terms of a sweep share the element's exponentials at k = 1:
     * each k = 2^m against k one ulp above it, which takes the direct exp
     * (tau / k moves by an ulp, far below the tolerance), and k = 1 bitwise
     * the catalogue's wagner, as diagnose excludes an exact duplicate column. */
    {
        const bem_wingbeat *wb = &wbs[2];
        enum { NK = 6, NW = 1 + 2 * NK };
        const double k[NK] = {1.0 / 16, 0.25, 0.5, 1.0, 2.0, 4.0};
        bem_term terms[NW];
        memset(terms, 0, sizeof terms);
        terms[0].catalogue = 1;
        terms[0].effect = BEM_EFFECT_WAGNER;
        for (int i = 0; i < NK; i++) {
            terms[1 + i].shape.kind = terms[1 + NK + i].shape.kind = BEM_SHAPE_WAGNER;
            terms[1 + i].shape.p[0] = k[i];
            terms[1 + NK + i].shape.p[0] = nextafter(k[i], 2.0 * k[i]);
        }
        double scratch[BEM_COLUMNS_SCRATCH(NW)], cols[3 * NW];
        CHECK(bem_engine_columns(plain, wb, terms, NW, scratch, cols, &err) == BEM_OK,
              "columns: %s", err.msg);
        CHECK(!memcmp(cols, cols + 3 * (1 + 3), 3 * sizeof *cols), /* k[3] = 1 */
              "wagner~k=1 is not bitwise wagner");
        for (int i = 0; i < NK; i++) {
            const double *shared = cols + 3 * (1 + i), *direct = cols + 3 * (1 + NK + i);
            double scale = 0.0;
            for (int a = 0; a < 3; a++) scale = fmax(scale, fabs(direct[a]));
            CHECK(scale > 0.0, "wagner k = %g is zero on this wingbeat", k[i]);
            for (int a = 0; a < 3; a++)
                CHECK(fabs(shared[a] - direct[a]) <= 1e-13 * scale,
                      "wagner k = %g, axis %d: shared %.17g, direct %.17g (%.3g of the column)",
                      k[i], a, shared[a], direct[a], fabs(shared[a] - direct[a]) / scale);
        }
    }

    /* Clap-and-fling normalisation: at zero separation the hover wingbeat's
     * vertical pressure force gains exactly the strength. */
    {
        double coef[BEM_SIM_NCOEF];
        bem_wingbeat wb;
        bem_sim_hover_wingbeat(&wb, coef);
        const bem_effect_id cf = BEM_EFFECT_CLAPFLING;
        bem_sums s;
        bem_engine_set_effects(fx, &cf, 1, &err);
        CHECK(bem_engine_sums(fx, &wb, &s, &err) == BEM_OK, "%s", err.msg);
        bem_element_state st;
        bem_element_state_wingbeat(&st, &wb, bem_wing_shape_mean_chord(shape), 100);
        const double gain = (s.extra[0][0][2] + s.extra[0][1][2]) *
                            exp(st.tip_sep[0] / BEM_CLAPFLING_DECAY_CHORDS) /
                            (BEM_EFFECT_CPA_REF * (s.pa[0][2] + s.pa[1][2]));
        CHECK_CLOSE(gain, 1.0, 1e-12, 0, "clap-and-fling gain per unit strength at zero separation");
    }
    bem_engine_free(plain);
    bem_engine_free(fx);
    bem_engine_free(batch);
}

int main(void)
{
    bem_error err = {0};
    bem_wing_shape shape;
    if (bem_wing_shape_default(&shape, &err) != BEM_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    test_pitch_rate();
    test_formulas();
    test_wingbeat_layer(&shape);
    test_wagner_shared(&shape);
    test_shaped_add(&shape);
    test_factor_block(&shape);
    test_engine(&shape);
    bem_wing_shape_free(&shape);
    return check_summary("test_effects");
}
