/* core/vecmath.h: the errors of bem_sincos against long double sinl and
 * cosl, measured where the reduction by pi/2 is easy and where it is
 * hardest, of bem_exp_n against expl and of bem_atan2_abs_n against
 * atan2l, near its reduction's cuts too; bitwise agreement of the block
 * and scalar versions; the symmetries they must keep exactly; and libm's
 * values where they hand over. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "bemfit/core/constants.h"
#include "bemfit/core/vecmath.h"
#include "check.h"

#define BLOCK 512

/* Error of got in units in the last place of the true value ref. */
static double ulp_error(double got, long double ref)
{
    int ex;
    frexpl(ref, &ex);
    const long double ulp = ldexpl(1.0L, (ex - 53 < -1074 ? -1074 : ex - 53));
    return (double)(fabsl((long double)got - ref) / ulp);
}

static uint64_t next_random(uint64_t *st)
{
    *st ^= *st << 13;
    *st ^= *st >> 7;
    *st ^= *st << 17;
    return *st;
}

static int same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

/* The angles of one class: 0 moderate, 1 large, 2 small, 3 within a few
 * ulp of a multiple of pi/2 (the reduction's hardest case: the result is
 * the small difference of two large numbers). */
static double angle(int cls, uint64_t *st)
{
    const double u = (double)(next_random(st) >> 11) * 0x1p-53;
    switch (cls) {
    case 0: return (u - 0.5) * 16.0;
    case 1: return (u - 0.5) * 4e5;
    case 2: return ldexp(u, -(int)(next_random(st) % 60)) * (u < 0.5 ? -1.0 : 1.0);
    default: {
        const double n = (double)((int64_t)(next_random(st) % (1u << 19)) - (1 << 18));
        double x = n * (BEM_PI / 2.0);
        for (int k = (int)(next_random(st) % 7) - 3; k != 0; k += k > 0 ? -1 : 1)
            x = nextafter(x, k > 0 ? INFINITY : -INFINITY);
        return x;
    }
    }
}

static void accuracy(void)
{
    static const char *name[4] = {"|x| < 8", "|x| < 2e5", "small", "near n pi/2"};
    uint64_t st = 0x9E3779B97F4A7C15u;
    double x[BLOCK], s[BLOCK], c[BLOCK];
    for (int cls = 0; cls < 4; cls++) {
        double worst = 0.0;
        for (int b = 0; b < 200; b++) {
            for (int i = 0; i < BLOCK; i++) x[i] = angle(cls, &st);
            bem_sincos_n(x, BLOCK, s, c);
            for (int i = 0; i < BLOCK; i++) {
                const double es = ulp_error(s[i], sinl(x[i])), ec = ulp_error(c[i], cosl(x[i]));
                if (es > worst) worst = es;
                if (ec > worst) worst = ec;
            }
        }
        /* fdlibm's kernels are below 1 ulp; 2e7 angles of these classes
         * gave at most 0.79. A reduction that drops a rounding error of its
         * second part gave 1.48. */
        printf("  %-12s worst %.3f ulp over %d angles\n", name[cls], worst, 200 * BLOCK);
        CHECK(worst < 0.9, "%s: error %.3f ulp", name[cls], worst);
    }
}

static void block_is_scalar(void)
{
    uint64_t st = 7;
    double x[37], s[37], c[37];
    int bad = 0;
    for (size_t n = 1; n <= 37; n++) {
        for (size_t i = 0; i < n; i++) x[i] = angle((int)(i % 4), &st);
        bem_sincos_n(x, n, s, c);
        for (size_t i = 0; i < n; i++) {
            double s1, c1;
            bem_sincos(x[i], &s1, &c1);
            bad += !same_bits(s1, s[i]) || !same_bits(c1, c[i]);
        }
    }
    CHECK(bad == 0, "%d block values differ from the scalar call", bad);
}

static void symmetry(void)
{
    uint64_t st = 11;
    int bad = 0;
    for (int i = 0; i < 100000; i++) {
        const double x = angle(i % 4, &st);
        double s, c, sm, cm;
        bem_sincos(x, &s, &c);
        bem_sincos(-x, &sm, &cm);
        bad += !same_bits(sm, -s) || !same_bits(cm, c);
    }
    CHECK(bad == 0, "%d angles break sin(-x) = -sin x or cos(-x) = cos x bitwise", bad);
}

static void edges(void)
{
    double s, c;
    bem_sincos(0.0, &s, &c);
    CHECK(same_bits(s, 0.0) && c == 1.0, "sincos(0) = %a, %a", s, c);
    bem_sincos(-0.0, &s, &c);
    CHECK(same_bits(s, -0.0) && c == 1.0, "sincos(-0) = %a, %a", s, c);
    bem_sincos(0x1p-30, &s, &c);
    CHECK(s == 0x1p-30 && c == 1.0, "sincos(2^-30) = %a, %a", s, c);
    bem_sincos(DBL_TRUE_MIN, &s, &c);
    CHECK(s == DBL_TRUE_MIN && c == 1.0, "sincos(denormal) = %a, %a", s, c);
    const double past[] = {nextafter(BEM_SINCOS_FAST_MAX, INFINITY), -1e300, 1e22};
    for (size_t i = 0; i < sizeof past / sizeof *past; i++) {
        bem_sincos(past[i], &s, &c);
        CHECK(same_bits(s, sin(past[i])) && same_bits(c, cos(past[i])),
              "beyond the bound, %g is not libm's", past[i]);
    }
    bem_sincos(BEM_SINCOS_FAST_MAX, &s, &c);
    CHECK(ulp_error(s, sinl(BEM_SINCOS_FAST_MAX)) < 0.9 && ulp_error(c, cosl(BEM_SINCOS_FAST_MAX)) < 0.9,
          "at the bound: %a %a", s, c);
    const double bad[] = {NAN, INFINITY, -INFINITY};
    double xs[3], ss[3], cs[3];
    memcpy(xs, bad, sizeof xs);
    bem_sincos_n(xs, 3, ss, cs);
    for (int i = 0; i < 3; i++) CHECK(isnan(ss[i]) && isnan(cs[i]), "sincos(%g) not NaN", bad[i]);
}

/* Exponents of four classes: 0 moderate, 1 the Wagner terms' -B tau, 2 the
 * whole fast range, 3 small. */
static double exponent(int cls, uint64_t *st)
{
    const double u = (double)(next_random(st) >> 11) * 0x1p-53;
    switch (cls) {
    case 0: return 2.0 * u - 1.0;
    case 1: return -60.0 * u;
    case 2: return (2.0 * u - 1.0) * BEM_EXP_FAST_MAX;
    default: return ldexp(u - 0.5, -(int)(next_random(st) % 60));
    }
}

static void exp_accuracy(void)
{
    static const char *name[4] = {"|x| < 1", "-60 < x < 0", "|x| < 707", "small"};
    uint64_t st = 0xD1B54A32D192ED03u;
    double x[BLOCK], y[BLOCK];
    for (int cls = 0; cls < 4; cls++) {
        double worst = 0.0;
        for (int b = 0; b < 200; b++) {
            for (int i = 0; i < BLOCK; i++) x[i] = exponent(cls, &st);
            bem_exp_n(x, BLOCK, y);
            for (int i = 0; i < BLOCK; i++) {
                const double e = ulp_error(y[i], expl(x[i]));
                if (e > worst) worst = e;
            }
        }
        /* fdlibm's exp is below 1 ulp, the bound checked; 2e7 exponents of
         * these classes gave at most 0.89. */
        printf("  exp %-12s worst %.3f ulp over %d values\n", name[cls], worst, 200 * BLOCK);
        CHECK(worst < 1.0, "exp %s: error %.3f ulp", name[cls], worst);
    }
}

static void exp_edges(void)
{
    /* One value at a time against the block: the lanes and the loop's
     * remainder give the same bits. */
    uint64_t st = 3;
    double x[37], y[37];
    int bad = 0;
    for (int i = 0; i < 37; i++) x[i] = exponent(i % 4, &st);
    bem_exp_n(x, 37, y);
    for (int i = 0; i < 37; i++) {
        double one;
        bem_exp_n(&x[i], 1, &one);
        bad += !same_bits(one, y[i]);
    }
    CHECK(bad == 0, "%d block exponentials differ from one-value calls", bad);
    const double in[] = {0.0, -0.0, 708.5, -720.0, -1e300, INFINITY, -INFINITY, NAN};
    enum { N = sizeof in / sizeof *in };
    double out[N];
    bem_exp_n(in, N, out);
    CHECK(out[0] == 1.0 && out[1] == 1.0, "exp(+-0) = %a, %a", out[0], out[1]);
    for (int i = 2; i < N; i++)
        CHECK(same_bits(out[i], exp(in[i])), "exp(%g) = %a, libm %a", in[i], out[i], exp(in[i]));
}

/* Pairs (y, x) of five classes: 0 both in (-1, 1), so every quotient; 1
 * quotients within a few ulp of the reduction's thresholds 7/16, 11/16,
 * 19/16, 39/16; 2 small quotients down to 2^-1000; 3 large ones up to the
 * bound; 4 w_n, w_c of wings (|w| to 10 m/s, either sign). */
static void ratio_pair(int cls, uint64_t *st, double *y, double *x)
{
    const double u = (double)(next_random(st) >> 11) * 0x1p-53;
    const double v = (double)(next_random(st) >> 11) * 0x1p-53;
    static const double edge[4] = {0.4375, 0.6875, 1.1875, 2.4375};
    switch (cls) {
    case 0: *y = 2.0 * u - 1.0, *x = 2.0 * v - 1.0; break;
    case 1: {
        double t = edge[next_random(st) % 4];
        for (int k = (int)(next_random(st) % 9) - 4; k != 0; k += k > 0 ? -1 : 1)
            t = nextafter(t, k > 0 ? INFINITY : -INFINITY);
        *x = 0.5 + v, *y = t * *x; /* the quotient rounds to within an ulp of t */
        break;
    }
    case 2: *x = 1.0 + v, *y = ldexp(0.5 + u, -(int)(next_random(st) % 1000)); break;
    case 3: *y = 1.0 + u, *x = ldexp(0.5 + v, -(int)(next_random(st) % 60)); break;
    default: *y = 20.0 * u - 10.0, *x = 20.0 * v - 10.0; break;
    }
}

static void atan_accuracy(void)
{
    static const char *name[5] = {"any quotient", "near the cuts", "small", "large", "wing flows"};
    uint64_t st = 0x94D049BB133111EBu;
    double y[BLOCK], x[BLOCK], a[BLOCK];
    for (int cls = 0; cls < 5; cls++) {
        double worst = 0.0, worst_q = 0.0;
        for (int b = 0; b < 200; b++) {
            for (int i = 0; i < BLOCK; i++) ratio_pair(cls, &st, &y[i], &x[i]);
            bem_atan2_abs_n(y, x, BLOCK, a);
            for (int i = 0; i < BLOCK; i++) {
                const long double ay = fabsl((long double)y[i]), ax = fabsl((long double)x[i]);
                const double e = ulp_error(a[i], atan2l(ay, ax));
                const double q = fabs(y[i]) / fabs(x[i]); /* the rounded quotient's own arctangent */
                const double eq = ulp_error(a[i], atanl((long double)q));
                if (e > worst) worst = e;
                if (eq > worst_q) worst_q = eq;
            }
        }
        /* fdlibm's atan is below 1 ulp of its argument's (0.85 at most over
         * 2e7 pairs of these classes); the quotient's rounding can add up
         * to 1 ulp of the angle (at most 1.50 in all over those pairs). */
        printf("  atan2 %-13s worst %.3f ulp (%.3f of the rounded quotient's) over %d pairs\n",
               name[cls], worst, worst_q, 200 * BLOCK);
        CHECK(worst_q < 1.0 && worst < 2.0, "atan2 %s: error %.3f ulp, %.3f of the quotient's",
              name[cls], worst, worst_q);
    }
}

static void atan_edges(void)
{
    /* One pair at a time against the block, and the scalar call. */
    uint64_t st = 5;
    double y[37], x[37], a[37];
    int bad = 0;
    for (int i = 0; i < 37; i++) ratio_pair(i % 5, &st, &y[i], &x[i]);
    bem_atan2_abs_n(y, x, 37, a);
    for (int i = 0; i < 37; i++) {
        double one;
        bem_atan2_abs_n(&y[i], &x[i], 1, &one);
        bad += !same_bits(one, a[i]) || !same_bits(bem_atan2_abs(y[i], x[i]), a[i]);
        /* The signs do not matter: atan2(|y|, |x|). */
        bad += !same_bits(bem_atan2_abs(-y[i], x[i]), a[i]) || !same_bits(bem_atan2_abs(y[i], -x[i]), a[i]);
    }
    CHECK(bad == 0, "%d arctangents differ between block, one-pair and scalar calls or by sign", bad);
    CHECK(same_bits(bem_atan2_abs(0.0, 3.0), 0.0) && same_bits(bem_atan2_abs(-0.0, -3.0), 0.0),
          "atan2 of a zero w_n is +0");
    CHECK(bem_atan2_abs(1.0, 1.0) == BEM_PI / 4.0, "atan2(1, 1) = %a", bem_atan2_abs(1.0, 1.0));
    /* Past the fast path: libm's bits. */
    const double py[] = {2.0, 0.0, 1.0, INFINITY, 1.0, NAN, 1.0, 0x1p-1070, 1e300};
    const double px[] = {0.0, 0.0, 0x1p-70, 1.0, INFINITY, 1.0, NAN, 1.0, 1e-300};
    enum { N = sizeof py / sizeof *py };
    double out[N];
    bem_atan2_abs_n(py, px, N, out);
    for (int i = 0; i < N; i++) {
        const double want = atan2(fabs(py[i]), fabs(px[i]));
        CHECK(same_bits(out[i], want) || (isnan(out[i]) && isnan(want)), "atan2(|%g|, |%g|) = %a, libm %a",
              py[i], px[i], out[i], want);
    }
}

int main(void)
{
    accuracy();
    block_is_scalar();
    symmetry();
    edges();
    exp_accuracy();
    exp_edges();
    atan_accuracy();
    atan_edges();
    return check_summary("test_vecmath");
}
