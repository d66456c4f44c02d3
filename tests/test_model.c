/*
 * Independent truths for the blade-element terms and the fit:
 * a closed-form wingbeat, mirror symmetry, invariance to yaw and position,
 * recovery of known coefficients (with the C_D0 >= 0 constraint), the
 * discretisation convergence of the hover wingbeat, and the least-squares
 * wrapper on NIST StRD problems (Norris, Longley) with certified values.
 */
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/engine/blade.h"
#include "bemfit/fit/design.h"
#include "bemfit/fit/lsq.h"
#include "bemfit/fit/model.h"
#include "bemfit/io/dataset.h"
#include "bemfit/io/shipped.h"
#include "bemfit/io/table.h"
#include "bemfit/kin/harmonic.h"
#include "bemfit/kin/wing.h"
#include "bemfit/kin/wingbeat.h"
#include "check.h"
#include "random_wingbeat.h"

#define PI_ 3.14159265358979323846264338327950288

static bem_engine *make_engine(const bem_options *o, const bem_wing_shape *shape)
{
    bem_error err = {0};
    bem_engine *e = bem_engine_new(o, shape, &err);
    if (!e) {
        fprintf(stderr, "engine: %s\n", err.msg);
        exit(2);
    }
    return e;
}

/* A rectangular wing of chord c_hat R, leading edge xle_hat R ahead of the axis. */
static void rect_wing(bem_wing_shape *s, double r[2], double c[2], double x[2], double c_hat,
                      double xle_hat)
{
    r[0] = 0, r[1] = 1, c[0] = c[1] = c_hat, x[0] = x[1] = xle_hat;
    *s = (bem_wing_shape){2, r, c, x};
}

/*
 * Closed form: body fixed at zero attitude, hinge at the centroid, both wings
 * turning at constant stroke rate through a full revolution (phi = 360 s deg,
 * phi' = 2π/T) at zero deviation and constant pitch omega, rectangular wing.
 * Then every element sees U = phi' r and alpha = omega, and over the
 * uniformly sampled revolution the horizontal parts average out exactly:
 *   Sigma_Pa,Z = 2 wings x sum_i 1/2 rho c dr phi'^2 r_i^2 sin(w) cos(w)
 *   Sigma_D0    = 0 (u is horizontal and turns with the wing)
 *   Sigma_A,Z  = -2 x sum_i (π/4) rho c^2 dr phi'^2 x_c sin(w) cos(w)^2, x_c = x_LE - c/2
 * with sum_i r_i^2 = dr^2 N (4N^2 - 1)/12 for the midpoint elements.
 */
static void test_closed_form(void)
{
    const int n_e = 20, n_t = 64;
    const double T = 5e-3, R = 0.011, rho = 1.2, omega_deg = 30.0, c_hat = 0.25, xle_hat = 0.05;
    double zero[10] = {0}, phi[10] = {0}, om0[10] = {0};
    phi[3] = 360.0; /* order 1: [c0, a1, b1, p1, p2, p3] */
    om0[0] = omega_deg;
    bem_wingbeat wb = {0};
    wb.period = T, wb.mass = 1.4e-4, wb.rho = rho, wb.length = R;
    for (int v = 0; v < BEM_NVAR; v++) wb.q[v] = (bem_series){1, zero};
    wb.q[BEM_VAR_PHI_R].coef = wb.q[BEM_VAR_PHI_L].coef = phi;
    wb.q[BEM_VAR_OMEGA0_R].coef = wb.q[BEM_VAR_OMEGA0_L].coef = om0;
    double r[2], c[2], x[2];
    bem_wing_shape shape;
    rect_wing(&shape, r, c, x, c_hat, xle_hat);
    bem_options o;
    bem_options_default(&o);
    o.n_e = n_e, o.n_t = n_t;
    bem_engine *e = make_engine(&o, &shape);
    bem_sums s;
    bem_error err = {0};
    CHECK(bem_engine_sums(e, &wb, &s, &err) == BEM_OK, "%s", err.msg);

    const double w = omega_deg * PI_ / 180, rate = 2 * PI_ / T, dr = R / n_e, ch = c_hat * R;
    const double sum_r2 = dr * dr * n_e * (4.0 * n_e * n_e - 1) / 12.0;
    const double pa_z = 2 * 0.5 * rho * ch * dr * rate * rate * sum_r2 * sin(w) * cos(w) * 1e3;
    const double xc = (xle_hat - 0.5 * c_hat) * R;
    const double am_z = -2 * n_e * (PI_ / 4) * rho * ch * ch * dr * rate * rate * xc * sin(w) *
                        cos(w) * cos(w) * 1e3;
    const double lr_pa[3] = {s.pa[0][0] + s.pa[1][0], s.pa[0][1] + s.pa[1][1], s.pa[0][2] + s.pa[1][2]};
    CHECK_CLOSE(lr_pa[2], pa_z, 1e-12, 0, "closed form Sigma_Pa,Z");
    CHECK(fabs(lr_pa[0]) < 1e-12 * pa_z && fabs(lr_pa[1]) < 1e-12 * pa_z, "Sigma_Pa horizontal %g %g",
          lr_pa[0], lr_pa[1]);
    for (int i = 0; i < 3; i++)
        CHECK(fabs(s.d0[0][i] + s.d0[1][i]) < 1e-12 * pa_z, "Sigma_D0 axis %d = %g, expected 0", i,
              s.d0[0][i] + s.d0[1][i]);
    CHECK_CLOSE(s.am[0][2] + s.am[1][2], am_z, 1e-12, 0, "closed form Sigma_A,Z");
    CHECK_CLOSE(s.fmeas[2], wb.mass * BEM_G0 * 1e3, 1e-14, 0, "F_meas = m g when nothing accelerates");

    /* Per step: |drag| = sum 1/2 rho c dr U^2 (C_D0 = 1), |lift| = that x sin w cos w (C_Pa = 1),
     * and the lift is vertical: along the body z axis. */
    const double d_mag = 0.5 * rho * ch * dr * rate * rate * sum_r2 * 1e3;
    double dmax = 0, lmax = 0, lxy = 0;
    bem_history_step drag_h[64], lift_h[64];
    CHECK(bem_engine_history(e, &wb, 0.0, 1.0, 1, drag_h, NULL, &err) == BEM_OK, "%s", err.msg);
    CHECK(bem_engine_history(e, &wb, 1.0, 0.0, 1, lift_h, NULL, &err) == BEM_OK, "%s", err.msg);
    for (int t = 0; t < n_t; t++)
        for (int side = 0; side < 2; side++) {
            const double *d = drag_h[t].drag[side], *l = lift_h[t].lift[side];
            dmax = fmax(dmax, fabs(sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) - d_mag) / d_mag);
            double lm = sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
            lmax = fmax(lmax, fabs(lm - d_mag * sin(w) * cos(w)) / (d_mag * sin(w) * cos(w)));
            lxy = fmax(lxy, hypot(l[0], l[1]) / lm);
        }
    CHECK(dmax < 1e-12, "per-step drag magnitude: rel err %.3g", dmax);
    CHECK(lmax < 1e-12, "per-step lift magnitude: rel err %.3g", lmax);
    CHECK(lxy < 1e-12, "lift not along the body z axis: %.3g", lxy);
    bem_engine_free(e);
}

static void copy_series(test_wingbeat *t, int dst, int src)
{
    memcpy(t->coef[dst], t->coef[src], sizeof t->coef[src]);
    t->wb.q[dst].order = t->wb.q[src].order;
}

static void zero_series(test_wingbeat *t, int v, double c0)
{
    memset(t->coef[v], 0, sizeof t->coef[v]);
    t->coef[v][0] = c0;
}

/* Both wings' total of a per-wing [2][3] array, given its first element. */
static double lr(const double *a, int axis) { return a[axis] + a[3 + axis]; }

static void test_symmetry(uint64_t *rng, bem_engine *e)
{
    double worst_sym = 0, worst_swap = 0;
    for (int trial = 0; trial < 20; trial++) {
        test_wingbeat t;
        test_random_wingbeat(&t, rng);
        /* A body moving in its plane of symmetry: yaw 0 (so lab Y is -y_b), no roll, no Y. */
        zero_series(&t, BEM_VAR_YAW, 0.0);
        zero_series(&t, BEM_VAR_ROLL, 0.0);
        zero_series(&t, BEM_VAR_Y, 0.0);
        bem_sums a, b, c;
        bem_error err = {0};
        test_wingbeat sym = t;
        for (int v = 0; v < BEM_NVAR; v++) sym.wb.q[v].coef = sym.coef[v];
        copy_series(&sym, BEM_VAR_PHI_L, BEM_VAR_PHI_R);
        copy_series(&sym, BEM_VAR_THETA_L, BEM_VAR_THETA_R);
        copy_series(&sym, BEM_VAR_OMEGA0_L, BEM_VAR_OMEGA0_R);
        copy_series(&sym, BEM_VAR_OMEGAR_L, BEM_VAR_OMEGAR_R);
        CHECK(bem_engine_sums(e, &sym.wb, &a, &err) == BEM_OK, "%s", err.msg);
        const double scale = fabs(lr(&a.pa[0][0], 2)) + fabs(lr(&a.pa[0][0], 0));
        worst_sym = fmax(worst_sym, fmax(fabs(lr(&a.pa[0][0], 1)), fmax(fabs(lr(&a.d0[0][0], 1)), fabs(lr(&a.am[0][0], 1)))) / scale);
        CHECK(fabs(a.fmeas[1]) == 0.0, "lateral measured force %g", a.fmeas[1]);
        /* Swapping the wings' angles mirrors the lateral force. */
        test_wingbeat sw = t;
        for (int v = 0; v < BEM_NVAR; v++) sw.wb.q[v].coef = sw.coef[v];
        static const int pairs[4][2] = {{BEM_VAR_PHI_R, BEM_VAR_PHI_L}, {BEM_VAR_THETA_R, BEM_VAR_THETA_L},
                                        {BEM_VAR_OMEGA0_R, BEM_VAR_OMEGA0_L}, {BEM_VAR_OMEGAR_R, BEM_VAR_OMEGAR_L}};
        for (int k = 0; k < 4; k++) {
            copy_series(&sw, pairs[k][0], pairs[k][1]);
            memcpy(sw.coef[pairs[k][1]], t.coef[pairs[k][0]], sizeof t.coef[0]);
            sw.wb.q[pairs[k][1]].order = t.wb.q[pairs[k][0]].order;
        }
        CHECK(bem_engine_sums(e, &t.wb, &b, &err) == BEM_OK, "%s", err.msg);
        CHECK(bem_engine_sums(e, &sw.wb, &c, &err) == BEM_OK, "%s", err.msg);
        for (int ax = 0; ax < 3; ax++) {
            double sign = ax == 1 ? -1.0 : 1.0;
            worst_swap = fmax(worst_swap, fabs(lr(&c.pa[0][0], ax) - sign * lr(&b.pa[0][0], ax)) / scale);
            worst_swap = fmax(worst_swap, fabs(lr(&c.d0[0][0], ax) - sign * lr(&b.d0[0][0], ax)) / scale);
            worst_swap = fmax(worst_swap, fabs(lr(&c.am[0][0], ax) - sign * lr(&b.am[0][0], ax)) / scale);
            /* and each wing's sums become the other's, mirrored */
            worst_swap = fmax(worst_swap, fabs(c.pa[0][ax] - sign * b.pa[1][ax]) / scale);
        }
    }
    CHECK(worst_sym < 1e-13, "symmetric kinematics: lateral force / force = %.3g", worst_sym);
    CHECK(worst_swap < 1e-13, "swapped wings: mirror error %.3g", worst_swap);
}

/* Sums of random wingbeats in a hand-built data set (4 sequences). */
typedef struct {
    bem_dataset ds;
    bem_sums sums[60];
    int seq[60], ins[60];
} small_set;

static void small_set_init(small_set *s, size_t n)
{
    memset(s, 0, sizeof *s);
    s->ds.n = n;
    s->ds.sums = s->sums;
    s->ds.seq_id = s->seq;
    s->ds.insect_id = s->ins;
    for (size_t i = 0; i < n; i++) s->seq[i] = (int)(i % 6), s->ins[i] = (int)(i % 2);
    s->ds.n_seq = 6;
    s->ds.n_insect = 2;
}

static void fit_of(const small_set *s, bem_model spec, bem_fit *m)
{
    bem_error err = {0};
    CHECK(bem_fit_dataset(&s->ds, &spec, m, &err) == BEM_OK, "%s", err.msg);
}

static void test_invariance_and_recovery(uint64_t *rng, bem_engine *e)
{
    enum { N = 60 };
    small_set base, yawed, moved, truth, neg;
    small_set_init(&base, N), small_set_init(&yawed, N), small_set_init(&moved, N);
    small_set_init(&truth, N), small_set_init(&neg, N);
    bem_error err = {0};
    for (int i = 0; i < N; i++) {
        test_wingbeat t;
        test_random_wingbeat(&t, rng);
        CHECK(bem_engine_sums(e, &t.wb, &base.sums[i], &err) == BEM_OK, "%s", err.msg);
        /* Turning the whole flight about the vertical: yaw + D, and since
         * F Rz(D) F = Rz(-D), the lab trajectory turned by Rz(-D). A yaw
         * change alone would turn the body against its own path, which is
         * different aerodynamics, not an invariance. */
        test_wingbeat turned = t;
        const double d = 37.0 * PI_ / 180;
        for (int v = 0; v < BEM_NVAR; v++) turned.wb.q[v].coef = turned.coef[v];
        turned.coef[BEM_VAR_YAW][0] += 37.0;
        for (int k = 0; k < 2 * TEST_MAX_ORDER + 4; k++) {
            double x = t.coef[BEM_VAR_X][k], y = t.coef[BEM_VAR_Y][k];
            turned.coef[BEM_VAR_X][k] = cos(d) * x + sin(d) * y;
            turned.coef[BEM_VAR_Y][k] = -sin(d) * x + cos(d) * y;
        }
        CHECK(bem_engine_sums(e, &turned.wb, &yawed.sums[i], &err) == BEM_OK, "%s", err.msg);
        t.coef[BEM_VAR_X][0] += 0.5;
        t.coef[BEM_VAR_Z][0] -= 0.25;
        CHECK(bem_engine_sums(e, &t.wb, &moved.sums[i], &err) == BEM_OK, "%s", err.msg);
        /* Known coefficients, no noise; and a negative true C_D0. */
        truth.sums[i] = neg.sums[i] = base.sums[i];
        bem_model_force(&base.sums[i], 2.70, 0.15, 1, truth.sums[i].fmeas);
        bem_model_force(&base.sums[i], 2.70, -0.40, 1, neg.sums[i].fmeas);
    }
    bem_model full = {0}, no_d0 = {.no_drag_offset = 1};
    bem_fit a, b, c;
    fit_of(&base, full, &a);
    fit_of(&yawed, full, &b);
    fit_of(&moved, full, &c);
    CHECK_CLOSE(b.c_pa, a.c_pa, 1e-10, 0, "yaw-invariant C_Pa");
    CHECK_CLOSE(b.c_d0, a.c_d0, 1e-9, 1e-12, "yaw-invariant C_D0");
    CHECK_CLOSE(b.mse, a.mse, 1e-10, 0, "yaw-invariant MSE");
    CHECK_CLOSE(c.c_pa, a.c_pa, 1e-12, 0, "translation-invariant C_Pa");
    CHECK_CLOSE(c.mse, a.mse, 1e-12, 0, "translation-invariant MSE");

    bem_fit r, q, q1;
    fit_of(&truth, full, &r);
    CHECK_CLOSE(r.c_pa, 2.70, 1e-8, 0, "recovered C_Pa");
    CHECK_CLOSE(r.c_d0, 0.15, 1e-8, 0, "recovered C_D0");
    CHECK(r.mse < 1e-20, "noise-free MSE %.3g", r.mse);
    fit_of(&neg, full, &q);
    fit_of(&neg, no_d0, &q1);
    CHECK(q.c_d0_constrained && q.c_d0 == 0.0, "negative C_D0 not constrained: %g", q.c_d0);
    CHECK_CLOSE(q.c_pa, q1.c_pa, 1e-13, 0, "constrained fit is the one-parameter optimum");
    CHECK_CLOSE(q.mse, q1.mse, 1e-13, 0, "constrained MSE");
}

/* Mean |L + D + A| over the hover wingbeat (MODEL.md §8, discretisation). */
static double hover_mean_force(int n_t, int n_e, const bem_wing_shape *shape)
{
    bem_options o;
    bem_options_default(&o);
    o.n_t = n_t, o.n_e = n_e;
    bem_engine *e = make_engine(&o, shape);
    bem_error err = {0};
    const char *text = bem_hover_csv();
    bem_input *in = bem_input_open_mem("hover", text, strlen(text), NULL, NULL, &err);
    bem_row row;
    int got;
    CHECK(in && bem_input_next(in, &row, &got, &err) == BEM_OK && got, "hover: %s", err.msg);
    bem_history_step *st = malloc((size_t)n_t * sizeof *st);
    CHECK(bem_engine_history(e, &row.wb, 2.70, 0.15, 0, st, NULL, &err) == BEM_OK, "%s", err.msg);
    double m = 0;
    for (int t = 0; t < n_t; t++)
        m += sqrt(st[t].total[0] * st[t].total[0] + st[t].total[1] * st[t].total[1] +
                  st[t].total[2] * st[t].total[2]) / n_t;
    free(st);
    bem_input_close(in);
    bem_engine_free(e);
    return m;
}

static void test_convergence(void)
{
    bem_wing_shape shape;
    bem_error err = {0};
    CHECK(bem_wing_shape_default(&shape, &err) == BEM_OK, "%s", err.msg);
    double f20 = hover_mean_force(100, 20, &shape), f1000 = hover_mean_force(100, 1000, &shape);
    double f100 = f20, f10000 = hover_mean_force(10000, 20, &shape);
    double de = 100 * fabs(f1000 - f20) / f1000, dt = 100 * fabs(f10000 - f100) / f10000;
    printf("hover mean |F|: 20 -> 1000 elements %.3f %%, 100 -> 10000 steps %.3f %%\n", de, dt);
    CHECK(de < 1.0, "20 -> 1000 elements changes mean |F| by %.3f %%", de);
    CHECK(dt < 0.2, "100 -> 10000 steps changes mean |F| by %.3f %%", dt);
    bem_wing_shape_free(&shape);
}

static void nist_check(const char *name, size_t n, int p, const double *x, const double *y,
                       const double *cert_b, const double *cert_se, double tol)
{
    double beta[BEM_MAX_REG], inv[BEM_MAX_REG * BEM_MAX_REG], rss;
    bem_error err = {0};
    CHECK(bem_lsq(n, p, x, y, beta, inv, &rss, NULL, &err) == BEM_OK, "%s: %s", name, err.msg);
    double s2 = rss / (double)(n - (size_t)p), worst = 0;
    for (int j = 0; j < p; j++) {
        CHECK_CLOSE(beta[j], cert_b[j], tol, 0, name);
        CHECK_CLOSE(sqrt(s2 * inv[j * p + j]), cert_se[j], tol, 0, name);
        worst = fmax(worst, fabs(beta[j] - cert_b[j]) / fabs(cert_b[j]));
    }
    printf("NIST %s: worst relative error of the coefficients %.2e\n", name, worst);
}

static void test_nist(void)
{
    /* NIST StRD Norris: y = B0 + B1 x, 36 observations (lower difficulty). */
    static const double nx[36] = {0.2, 337.4, 118.2, 884.6, 10.1, 226.5, 666.3, 996.3, 448.6, 777.0,
                                  558.2, 0.4, 0.6, 775.5, 666.9, 338.0, 447.5, 11.6, 556.0, 228.1,
                                  995.8, 887.6, 120.2, 0.3, 0.3, 556.8, 339.1, 887.2, 999.0, 779.0,
                                  11.1, 118.3, 229.2, 669.1, 448.9, 0.5};
    static const double ny[36] = {0.1, 338.8, 118.1, 888.0, 9.2, 228.1, 668.5, 998.5, 449.1, 778.9,
                                  559.2, 0.3, 0.1, 778.1, 668.8, 339.3, 448.9, 10.8, 557.7, 228.3,
                                  998.0, 888.8, 119.6, 0.3, 0.6, 557.6, 339.3, 888.0, 998.5, 778.9,
                                  10.2, 117.6, 228.9, 668.4, 449.2, 0.2};
    double xn[72];
    for (int i = 0; i < 36; i++) xn[i] = 1.0, xn[36 + i] = nx[i];
    const double nb[2] = {-0.262323073774029, 1.00211681802045};
    const double nse[2] = {0.232818234301152, 0.429796848199937e-03};
    nist_check("Norris", 36, 2, xn, ny, nb, nse, 1e-12);

    /* NIST StRD Longley: 6 nearly collinear regressors (higher difficulty). */
    static const double L[16][7] = {
        {60323, 83.0, 234289, 2356, 1590, 107608, 1947}, {61122, 88.5, 259426, 2325, 1456, 108632, 1948},
        {60171, 88.2, 258054, 3682, 1616, 109773, 1949}, {61187, 89.5, 284599, 3351, 1650, 110929, 1950},
        {63221, 96.2, 328975, 2099, 3099, 112075, 1951}, {63639, 98.1, 346999, 1932, 3594, 113270, 1952},
        {64989, 99.0, 365385, 1870, 3547, 115094, 1953}, {63761, 100.0, 363112, 3578, 3350, 116219, 1954},
        {66019, 101.2, 397469, 2904, 3048, 117388, 1955}, {67857, 104.6, 419180, 2822, 2857, 118734, 1956},
        {68169, 108.4, 442769, 2936, 2798, 120445, 1957}, {66513, 110.8, 444546, 4681, 2637, 121950, 1958},
        {68655, 112.6, 482704, 3813, 2552, 123366, 1959}, {69564, 114.2, 502601, 3931, 2514, 125368, 1960},
        {69331, 115.7, 518173, 4806, 2572, 127852, 1961}, {70551, 116.9, 554894, 4007, 2827, 130081, 1962}};
    double xl[16 * 7], yl[16];
    for (int i = 0; i < 16; i++) {
        yl[i] = L[i][0];
        xl[i] = 1.0;
        for (int j = 1; j < 7; j++) xl[16 * j + i] = L[i][j];
    }
    const double lb[7] = {-3482258.63459582, 15.0618722713733, -0.358191792925910e-01, -2.02022980381683,
                          -1.03322686717359, -0.511041056535807e-01, 1829.15146461355};
    const double lse[7] = {890420.383607373, 84.9149257747669, 0.334910077722432e-01, 0.488399681651699,
                           0.214274163161675, 0.226073200069370, 455.478499142212};
    nist_check("Longley", 16, 7, xl, yl, lb, lse, 1e-9);

    /* A duplicated column is rank deficient and named as such. */
    double dup[3 * 16];
    for (int i = 0; i < 16; i++) dup[i] = 1.0, dup[16 + i] = L[i][1], dup[32 + i] = 2.0 * L[i][1];
    double beta[3];
    bem_lsq_info info;
    bem_error err = {0};
    CHECK(bem_lsq(16, 3, dup, yl, beta, NULL, NULL, &info, &err) == BEM_ERR_RANK && info.rank == 2,
          "duplicated column not detected (rank %d)", info.rank);
}

int main(void)
{
    uint64_t rng = 42;
    test_closed_form();
    bem_wing_shape shape;
    bem_error err = {0};
    CHECK(bem_wing_shape_default(&shape, &err) == BEM_OK, "%s", err.msg);
    bem_options o;
    bem_options_default(&o);
    bem_engine *e = make_engine(&o, &shape);
    test_symmetry(&rng, e);
    test_invariance_and_recovery(&rng, e);
    bem_engine_free(e);
    bem_wing_shape_free(&shape);
    test_convergence();
    test_nist();
    return check_summary("test_model");
}
