/* Sine, cosine and exponential of blocks of values (vecmath.h), each by
 * Cody and Waite's reduction and the polynomials of fdlibm (Sun
 * Microsystems 1993, as in FreeBSD's msun: k_sin.c, k_cos.c, e_exp.c). No
 * branch on the value, so that a block of lanes runs together. */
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
