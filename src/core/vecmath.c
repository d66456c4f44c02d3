/* Sine, cosine, exponential and first-quadrant arctangent of blocks of
 * values (vecmath.h), each by Cody and Waite's reduction or fdlibm's and
 * the polynomials of fdlibm (Sun Microsystems 1993, as in FreeBSD's msun:
 * k_sin.c, k_cos.c, e_exp.c, s_atan.c). No branch on the value, so that a
 * block of lanes runs together. */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "bemfit/core/simd.h"
#include "bemfit/core/vecmath.h"

/* 2/pi, and pi/2 as 33 + 33 + 33 + 53 bits (fdlibm's e_rem_pio2.c): the
 * products of a quadrant count below 2^20 with the first three are exact,
 * and the four carry pi/2 to 2^-150. */
#define INVPIO2 0x1.45f306dc9c883p-1
#define PIO2_1 0x1.921fb544p+0
#define PIO2_2 0x1.0b4611a6p-34
#define PIO2_3 0x1.3198a2ep-69
#define PIO2_3T 0x1.b839a252049c1p-104
/* Adding it rounds a double below 2^51 to an integer, held in the low bits. */
#define ROUNDER 0x1.8p52

/* Minimax coefficients of sin x / x and cos x on [-pi/4, pi/4], error below
 * 2^-58 (fdlibm). */
static const double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                    S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                    S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
static const double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                    C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                    C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;

/* sin and cos of x + y, |x| <= pi/4, |y| below half an ulp of x. */
static inline double kernel_sin(double x, double y)
{
    const double z = x * x, w = z * z, v = z * x;
    const double r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    return x - ((z * (0.5 * y - v * r) - y) - v * S1);
}

static inline double kernel_cos(double x, double y)
{
    const double z = x * x, w = z * z;
    const double r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    const double hz = 0.5 * z, u = 1.0 - hz;
    return u + (((1.0 - u) - hz) + (z * r - x * y));
}

/* r - fn p for an exact product fn p, its rounding error added to *e
 * (Knuth's TwoSum, which holds whatever the operands' sizes). */
static inline double subtract_part(double r, double fn, double p, double *e)
{
    const double q = -(fn * p), t = r + q, qv = t - r, rv = t - qv;
    *e += (r - rv) + (q - qv);
    return t;
}

static inline uint64_t bits_of(double x)
{
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    return b;
}

static inline double of_bits(uint64_t b)
{
    double x;
    memcpy(&x, &b, sizeof x);
    return x;
}

/* For |x| <= BEM_SINCOS_FAST_MAX. x = n pi/2 + y: sin x is +-sin y or +-cos
 * y by n mod 4, the sign going into the sign bit. */
static inline void sincos_reduced(double x, double *s, double *c)
{
    const double big = x * INVPIO2 + ROUNDER, fn = big - ROUNDER;
    const uint64_t n = bits_of(big) & 3;
    double e = 0.0, r = x - fn * PIO2_1; /* exact: Sterbenz */
    r = subtract_part(r, fn, PIO2_2, &e);
    r = subtract_part(r, fn, PIO2_3, &e);
    const double w = fn * PIO2_3T - e; /* x - fn pi/2 = r - w */
    const double y0 = r - w, y1 = (r - y0) - w;
    const double ks = kernel_sin(y0, y1), kc = kernel_cos(y0, y1);
    const uint64_t odd = n & 1;
    *s = of_bits(bits_of(odd ? kc : ks) ^ ((n & 2) << 62));
    *c = of_bits(bits_of(odd ? ks : kc) ^ (((n + 1) & 2) << 62));
}

void bem_sincos(double x, double *s, double *c)
{
    if (fabs(x) <= BEM_SINCOS_FAST_MAX) {
        sincos_reduced(x, s, c);
    } else {
        *s = sin(x);
        *c = cos(x);
    }
}

/* Static: Clang emits a clone's dispatcher only where it is called. */
BEM_CLONES_AVX512
static void sincos_block(const double *x, size_t n, double *restrict s, double *restrict c)
{
    for (size_t i = 0; i < n; i++) sincos_reduced(x[i], &s[i], &c[i]);
}

void bem_sincos_n(const double *x, size_t n, double *restrict s, double *restrict c)
{
    sincos_block(x, n, s, c);
    for (size_t i = 0; i < n; i++)
        if (!(fabs(x[i]) <= BEM_SINCOS_FAST_MAX)) {
            s[i] = sin(x[i]);
            c[i] = cos(x[i]);
        }
}

/* ln 2 as 32 + 53 bits (the product of the first with an exponent below
 * 2^21 is exact), and the minimax coefficients of the rational form of
 * exp on [-ln2/2, ln2/2], error below 2^-59 (fdlibm's e_exp.c). */
#define INVLN2 0x1.71547652b82fep+0
#define LN2_HI 0x1.62e42feep-1
#define LN2_LO 0x1.a39ef35793c76p-33
static const double P1 = 1.66666666666666019037e-01, P2 = -2.77777777770155933842e-03,
                    P3 = 6.61375632143793436117e-05, P4 = -1.65339022054652515390e-06,
                    P5 = 4.13813679705723846039e-08;

/* For |x| <= BEM_EXP_FAST_MAX: x = k ln2 + r, exp r by fdlibm's
 * 1 - ((lo - r c / (2 - c)) - hi), then times 2^k built from its bits. */
static inline double exp_reduced(double x)
{
    const double big = x * INVLN2 + ROUNDER, kf = big - ROUNDER;
    const uint64_t k = bits_of(big) - bits_of(ROUNDER); /* two's complement */
    const double hi = x - kf * LN2_HI, lo = kf * LN2_LO, r = hi - lo;
    const double t = r * r, c = r - t * (P1 + t * (P2 + t * (P3 + t * (P4 + t * P5))));
    const double y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
    return y * of_bits((k + 1023) << 52);
}

BEM_CLONES_AVX512
static void exp_block(const double *x, size_t n, double *restrict y)
{
    for (size_t i = 0; i < n; i++) y[i] = exp_reduced(x[i]);
}

void bem_exp_n(const double *x, size_t n, double *restrict y)
{
    exp_block(x, n, y);
    for (size_t i = 0; i < n; i++)
        if (!(fabs(x[i]) <= BEM_EXP_FAST_MAX)) y[i] = exp(x[i]);
}

/* atan of 1/2, 1, 3/2 and infinity, each as a double and the rest below
 * it, and the minimax coefficients of (atan t - t) / t on [-7/16, 7/16]
 * in t^2, error below 2^-61 (fdlibm's s_atan.c). */
#define ATAN_HALF_HI 4.63647609000806093515e-01
#define ATAN_HALF_LO 2.26987774529616870924e-17
#define ATAN_ONE_HI 7.85398163397448278999e-01
#define ATAN_ONE_LO 3.06161699786838301793e-17
#define ATAN_3HALF_HI 9.82793723247329054082e-01
#define ATAN_3HALF_LO 1.39033110312309984516e-17
#define ATAN_INF_HI 1.57079632679489655800e+00
#define ATAN_INF_LO 6.12323399573676603587e-17
static const double AT0 = 3.33333333333329318027e-01, AT1 = -1.99999999998764832476e-01,
                    AT2 = 1.42857142725034663711e-01, AT3 = -1.11111104054623557880e-01,
                    AT4 = 9.09088713343650656196e-02, AT5 = -7.69187620504482999495e-02,
                    AT6 = 6.66107313738753120669e-02, AT7 = -5.83357013379057348645e-02,
                    AT8 = 4.97687799461593236017e-02, AT9 = -3.65315727442169155270e-02,
                    AT10 = 1.62858201153657823623e-02;

/* atan t for 0 <= t <= BEM_ATAN_FAST_MAX: t moved next to c = 0, 1/2, 1,
 * 3/2 or infinity, u = (t - c) / (1 + c t) (or -1/t), atan t = atan c +
 * atan u. Each candidate is formed and then chosen, with no branch. Near 0
 * u = t / 1 exactly and atan 0 = 0 + 0 adds nothing; near 1/2, fdlibm's
 * (2t - 1) / (2 + t) is the same quotient scaled by 2, so the same bits. */
static inline double atan_reduced(double t)
{
    const int a = t >= 0.4375, b = t >= 0.6875, c = t >= 1.1875, d = t >= 2.4375;
    const double k = bem_select(c, 1.5, bem_select(b, 1.0, bem_select(a, 0.5, 0.0)));
    const double num = bem_select(d, -1.0, t - k), den = bem_select(d, t, 1.0 + k * t);
    const double hi = bem_select(d, ATAN_INF_HI,
                                 bem_select(c, ATAN_3HALF_HI,
                                            bem_select(b, ATAN_ONE_HI, bem_select(a, ATAN_HALF_HI, 0.0))));
    const double lo = bem_select(d, ATAN_INF_LO,
                                 bem_select(c, ATAN_3HALF_LO,
                                            bem_select(b, ATAN_ONE_LO, bem_select(a, ATAN_HALF_LO, 0.0))));
    const double u = num / den, z = u * u, w = z * z;
    const double s1 = z * (AT0 + w * (AT2 + w * (AT4 + w * (AT6 + w * (AT8 + w * AT10)))));
    const double s2 = w * (AT1 + w * (AT3 + w * (AT5 + w * (AT7 + w * AT9))));
    return hi - ((u * (s1 + s2) - lo) - u);
}

/* The ratio of the fast path: |y| / |x| when it is 0 or a normal double up
 * to BEM_ATAN_FAST_MAX, else NaN (zero x, an underflow, NaN, infinities). */
static inline double atan_ratio(double y, double x)
{
    const double t = fabs(y) / fabs(x);
    return bem_select((t == 0.0) | ((t >= 0x1p-1022) & (t <= BEM_ATAN_FAST_MAX)), t, (double)NAN);
}

double bem_atan2_abs(double y, double x)
{
    const double t = atan_ratio(y, x);
    return t == t ? atan_reduced(t) : atan2(fabs(y), fabs(x));
}

/* NaN marks the pairs that are not on the fast path, for libm: no fast
 * pair gives it. */
BEM_CLONES_AVX512
static void atan2_abs_block(const double *y, const double *x, size_t n, double *restrict a)
{
    for (size_t i = 0; i < n; i++) {
        const double t = atan_ratio(y[i], x[i]);
        const int fast = t == t;
        a[i] = bem_select(fast, atan_reduced(bem_select(fast, t, 0.0)), (double)NAN);
    }
}

void bem_atan2_abs_n(const double *y, const double *x, size_t n, double *restrict a)
{
    atan2_abs_block(y, x, n, a);
    for (size_t i = 0; i < n; i++)
        if (a[i] != a[i]) a[i] = atan2(fabs(y[i]), fabs(x[i]));
}
