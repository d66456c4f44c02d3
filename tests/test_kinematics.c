/*
 * Exact derivatives (MODEL.md §3, §5) against central finite differences:
 * harmonic series, rotations, and the lab-frame velocity and acceleration of
 * element points with body translation and rotation, both wings, twist and
 * the flat-plate variant, on randomised wingbeats.
 */
#include <math.h>
#include <string.h>

#include "bemfit/kin/kinematics.h"
#include "check.h"
#include "random_wingbeat.h"

#define TWO_PI_ 6.283185307179586476925286766559

static double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

static double dist3(const double a[3], const double b[3])
{
    double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return norm3(d);
}

static void test_series_derivatives(uint64_t *rng)
{
    test_wingbeat t;
    bem_sampler *sm = bem_sampler_new(100);
    for (int trial = 0; trial < 20; trial++) {
        test_random_wingbeat(&t, rng);
        for (int v = 0; v < BEM_NVAR; v++) {
            const bem_series *q = &t.wb.q[v];
            /* Fourth-order central differences: harmonics up to k = 7 have
             * large higher derivatives, and the second-order formula's
             * truncation error would dominate. */
            double s = test_uniform(rng, 0, 1), h = 1e-4, val, d1, d2, f[4], g[4];
            const double off[4] = {2 * h, h, -h, -2 * h};
            bem_series_eval(q, s, &val, &d1, &d2);
            for (int i = 0; i < 4; i++) bem_series_eval(q, s + off[i], &f[i], &g[i], NULL);
            double fd1 = (8 * (f[1] - f[2]) - (f[0] - f[3])) / (12 * h);
            double fd2 = (8 * (g[1] - g[2]) - (g[0] - g[3])) / (12 * h);
            double scale1 = fabs(d1) + 1e-3 * (fabs(val) + 1), scale2 = fabs(d2) + 1e-3 * (fabs(d1) + 1);
            CHECK(fabs(fd1 - d1) <= 1e-6 * scale1, "series %d d1: fd %.12g analytic %.12g", v, fd1, d1);
            CHECK(fabs(fd2 - d2) <= 1e-6 * scale2, "series %d d2: fd %.12g analytic %.12g", v, fd2, d2);
            /* Direct formula for the value, independent of the implementation. */
            double direct = q->coef[0];
            for (int k = 1; k <= q->order; k++)
                direct += q->coef[2 * k - 1] * cos(TWO_PI_ * k * s) + q->coef[2 * k] * sin(TWO_PI_ * k * s);
            const double *p = q->coef + 2 * q->order + 1;
            direct += p[0] * s + p[1] * s * s + p[2] * s * s * s;
            CHECK_CLOSE(val, direct, 1e-12, 1e-12, "series value vs direct sum");
            /* The value by angle addition (harmonics up to k = 7 here). */
            CHECK_CLOSE(bem_series_value(q, s), direct, 1e-13, 1e-13, "bem_series_value vs direct sum");
            /* The sampler's table look-up equals the evaluation at s_tau. */
            int tau = (int)(test_rng_next(rng) % 100);
            double sv, s1, s2, ev, e1, e2;
            bem_sampler_eval(sm, q, tau, &sv, &s1, &s2);
            bem_series_eval(q, tau / 100.0, &ev, &e1, &e2);
            CHECK_CLOSE(sv, ev, 1e-12, 1e-12, "sampler value");
            CHECK_CLOSE(s1, e1, 1e-12, 1e-10, "sampler d1");
            CHECK_CLOSE(s2, e2, 1e-12, 1e-8, "sampler d2");
        }
    }
    bem_sampler_free(sm);
}

/* The range of a series over a grid of phases against that of the direct
 * sums at the same phases: grids of one phase, within one block of sines,
 * across blocks and the stroke amplitude's; and a pure harmonic's peak to
 * peak, 2 A cos(pi/n) <= range <= 2 A on any grid of n phases (n even). */
static void test_series_range(uint64_t *rng)
{
    test_wingbeat t;
    static const int grid[] = {1, 7, 64, 65, 720};
    for (int trial = 0; trial < 10; trial++) {
        test_random_wingbeat(&t, rng);
        for (int v = 0; v < BEM_NVAR; v++) {
            const bem_series *q = &t.wb.q[v];
            for (size_t g = 0; g < sizeof grid / sizeof *grid; g++) {
                const int n = grid[g];
                double lo = INFINITY, hi = -INFINITY, rlo, rhi;
                for (int i = 0; i < n; i++) {
                    const double s = (double)i / n, *p = q->coef + 2 * q->order + 1;
                    double direct = q->coef[0] + p[0] * s + p[1] * s * s + p[2] * s * s * s;
                    for (int k = 1; k <= q->order; k++)
                        direct += q->coef[2 * k - 1] * cos(TWO_PI_ * k * s) + q->coef[2 * k] * sin(TWO_PI_ * k * s);
                    lo = fmin(lo, direct);
                    hi = fmax(hi, direct);
                }
                bem_series_range(q, n, &rlo, &rhi);
                CHECK(fabs(rlo - lo) <= 1e-12 * (1 + fabs(lo)) && fabs(rhi - hi) <= 1e-12 * (1 + fabs(hi)),
                      "series %d on %d phases: range %.17g..%.17g, direct %.17g..%.17g", v, n, rlo, rhi,
                      lo, hi);
            }
        }
    }
    double coef[6] = {0.3, 0.6, -0.8}; /* bem_series_ncoef(1) */
    const bem_series one = {1, coef};
    for (int n = 2; n <= 720; n += 2) {
        double lo, hi;
        bem_series_range(&one, n, &lo, &hi);
        CHECK(hi - lo <= 2.0 + 1e-14 && hi - lo >= 2.0 * cos(TWO_PI_ / 2 / n) - 1e-14,
              "peak to peak of a unit harmonic on %d phases: %.17g", n, hi - lo);
    }
}

/* Series sampled a block of steps at a time equal bem_sampler_eval's step by
 * step, bitwise: steps in and past the last, partial block of a grid that is
 * not a multiple of the block, and orders beyond the block table's (24). */
static void test_sampler_block(uint64_t *rng)
{
    enum { NQ = 5, ORDER_MAX = 24 };
    double coef[NQ][2 * ORDER_MAX + 4];
    bem_series q[NQ];
    const int grids[3] = {100, 37, 7};
    for (int trial = 0; trial < 12; trial++) {
        const int n_t = grids[trial % 3], wide = trial % 4 == 3;
        bem_sampler *sm = bem_sampler_new(n_t);
        for (int i = 0; i < NQ; i++) {
            q[i].order = (int)(test_rng_next(rng) % (wide ? ORDER_MAX + 1 : 8));
            q[i].coef = coef[i];
            for (int c = 0; c < bem_series_ncoef(q[i].order); c++) coef[i][c] = test_uniform(rng, -2, 2);
        }
        int mismatches = 0;
        for (int t0 = 0; t0 < n_t; t0 += BEM_SAMPLER_BLOCK) {
            const int m = n_t - t0 < BEM_SAMPLER_BLOCK ? n_t - t0 : BEM_SAMPLER_BLOCK;
            double out[NQ][3][BEM_SAMPLER_BLOCK];
            bem_sampler_eval_block(sm, q, NQ, t0, m, out);
            for (int i = 0; i < NQ; i++)
                for (int t = 0; t < m; t++) {
                    double d[3];
                    bem_sampler_eval(sm, &q[i], t0 + t, &d[0], &d[1], &d[2]);
                    for (int k = 0; k < 3; k++) mismatches += memcmp(&d[k], &out[i][k][t], sizeof d[k]) != 0;
                }
        }
        CHECK(mismatches == 0, "grid %d, orders up to %d: %d block values differ from bem_sampler_eval",
              n_t, wide ? ORDER_MAX : 7, mismatches);
        bem_sampler_free(sm);
    }
}

static void test_rotation_derivatives(uint64_t *rng)
{
    for (int trial = 0; trial < 50; trial++) {
        double ang[3][3], h = 1e-6;
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++) ang[i][k] = test_uniform(rng, -3, 3);
        bem_rot r0, rp, rm;
        bem_rot_body(ang[0], ang[1], ang[2], &r0);
        double rb[9];
        bem_rot_body_matrix(ang[0][0], ang[1][0], ang[2][0], rb);
        CHECK(!memcmp(rb, r0.r, sizeof rb), "bem_rot_body_matrix differs from bem_rot_body's r");
        double ap[3][3], am[3][3];
        for (int i = 0; i < 3; i++) { /* a(t +- h) to second order, a' and a'' at t +- h */
            ap[i][0] = ang[i][0] + ang[i][1] * h + 0.5 * ang[i][2] * h * h;
            am[i][0] = ang[i][0] - ang[i][1] * h + 0.5 * ang[i][2] * h * h;
            ap[i][1] = ang[i][1] + ang[i][2] * h;
            am[i][1] = ang[i][1] - ang[i][2] * h;
            ap[i][2] = am[i][2] = ang[i][2];
        }
        bem_rot_body(ap[0], ap[1], ap[2], &rp);
        bem_rot_body(am[0], am[1], am[2], &rm);
        double e1 = 0, e2 = 0, orth = 0;
        for (int m = 0; m < 9; m++) {
            e1 = fmax(e1, fabs((rp.r[m] - rm.r[m]) / (2 * h) - r0.d1[m]));
            e2 = fmax(e2, fabs((rp.d1[m] - rm.d1[m]) / (2 * h) - r0.d2[m]));
        }
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double d = 0;
                for (int k = 0; k < 3; k++) d += r0.r[3 * k + i] * r0.r[3 * k + j];
                orth = fmax(orth, fabs(d - (i == j)));
            }
        CHECK(e1 < 1e-6, "body rotation dR/dt: max error %.3g", e1);
        CHECK(e2 < 1e-5, "body rotation d2R/dt2: max error %.3g", e2);
        CHECK(orth < 1e-14, "body rotation not orthonormal: %.3g", orth);
    }
}

/* Point state at time t = s T by the public reference path. */
static void point_at(const bem_wingbeat *wb, double s, int side, double r_hat, double f,
                     int flat, int nbm, double p[3], double v[3], double a[3], double ec[3],
                     double n[3])
{
    bem_kin k;
    bem_body_state b;
    bem_wing_state w;
    double omega[3];
    bem_kin_eval(wb, s, &k);
    bem_body_state_from(&k, nbm, &b);
    bem_wing_state_from(&k, (bem_side)side, &w);
    bem_wing_pitch(&w, r_hat, flat, omega);
    const double c = 0.3 * wb->length, xle = 0.03 * wb->length;
    bem_point_kinematics(&b, &w, (bem_side)side, wb->hinge, r_hat * wb->length, xle - f * c, omega,
                         p, v, a, ec, n);
}

static void test_point_derivatives(uint64_t *rng)
{
    test_wingbeat t;
    double worst_v = 0, worst_a = 0;
    for (int trial = 0; trial < 200; trial++) {
        test_random_wingbeat(&t, rng);
        const bem_wingbeat *wb = &t.wb;
        int side = trial % 2, flat = (trial / 2) % 2;
        double s = test_uniform(rng, 0, 1), r_hat = test_uniform(rng, 0.02, 1), f = test_uniform(rng, 0, 1);
        double hs = 1e-5, h = hs * wb->period;
        double p[3], v[3], a[3], ec[3], n[3], pp[3], vp[3], pm[3], vm[3];
        point_at(wb, s, side, r_hat, f, flat, 0, p, v, a, ec, n);
        point_at(wb, s + hs, side, r_hat, f, flat, 0, pp, vp, NULL, NULL, NULL);
        point_at(wb, s - hs, side, r_hat, f, flat, 0, pm, vm, NULL, NULL, NULL);
        double vfd[3], afd[3];
        for (int i = 0; i < 3; i++) {
            vfd[i] = (pp[i] - pm[i]) / (2 * h);
            afd[i] = (vp[i] - vm[i]) / (2 * h);
        }
        double ev = dist3(vfd, v) / norm3(v), ea = dist3(afd, a) / norm3(a);
        worst_v = fmax(worst_v, ev);
        worst_a = fmax(worst_a, ea);
        CHECK(ev < 1e-6, "trial %d: velocity vs finite difference: rel err %.3g", trial, ev);
        CHECK(ea < 1e-6, "trial %d: acceleration vs finite difference: rel err %.3g", trial, ea);
        /* e_c, n orthonormal; e_c x e_s = +n for the right wing and -n for the
         * mirrored left wing (M = diag(1,-1,1) reverses handedness). */
        CHECK(fabs(norm3(ec) - 1) < 1e-14 && fabs(norm3(n) - 1) < 1e-14, "axes not unit");
        CHECK(fabs(ec[0] * n[0] + ec[1] * n[1] + ec[2] * n[2]) < 1e-14, "e_c not normal to n");
    }
    printf("finite differences: worst relative error velocity %.2e, acceleration %.2e\n", worst_v,
           worst_a);
}

/* With no body motion the hinge is fixed: the velocity is the wing's motion
 * relative to the body only, so a point on the span axis at r = 0 is at rest. */
static void test_no_body_motion(uint64_t *rng)
{
    test_wingbeat t;
    test_random_wingbeat(&t, rng);
    bem_kin k;
    bem_body_state b;
    bem_wing_state w;
    bem_kin_eval(&t.wb, 0.3, &k);
    bem_body_state_from(&k, 1, &b);
    bem_wing_state_from(&k, BEM_WING_R, &w);
    double omega[3], v[3], a[3];
    bem_wing_pitch(&w, 0.0, 0, omega);
    bem_point_kinematics(&b, &w, BEM_WING_R, t.wb.hinge, 0.0, 0.0, omega, NULL, v, a, NULL, NULL);
    CHECK(norm3(v) == 0.0 && norm3(a) == 0.0, "hinge moves without body motion: |v| %.3g", norm3(v));
    bem_body_state_from(&k, 0, &b);
    bem_point_kinematics(&b, &w, BEM_WING_R, t.wb.hinge, 0.0, 0.0, omega, NULL, v, a, NULL, NULL);
    CHECK(norm3(v) > 0.0, "hinge at rest with body motion");
}

int main(void)
{
    uint64_t rng = 20261213;
    test_series_derivatives(&rng);
    test_series_range(&rng);
    test_sampler_block(&rng);
    test_rotation_derivatives(&rng);
    test_point_derivatives(&rng);
    test_no_body_motion(&rng);
    return check_summary("test_kinematics");
}
