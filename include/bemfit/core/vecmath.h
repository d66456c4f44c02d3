/*
 * Sine, cosine, exponential and first-quadrant arctangent of many values at
 * once. The engine needs nine sines and cosines per time step (body
 * attitude, stroke planes, pitch anchors), with Wagner terms two
 * exponentials per element, and for force histories an angle of attack per
 * element; libm takes them one call at a time (an eighth of a fit, a tenth
 * of diagnose). These evaluate a block of values in one loop that
 * vectorises, each lane doing the operations of the scalar call in its
 * order, so that every version, and the scalar call, gives the same bits
 * (core/simd.h).
 *
 * Errors below 1 ulp (at most 0.79 for sin and cos and 0.89 for exp over
 * 2e7 values; tests/test_vecmath.c measures them against long double), so
 * not always libm's last bit: 1.6 % of sines and cosines and 7 % of
 * exponentials differ from it by one ulp. The arctangent's are below.
 * Values beyond the ranges below, NaN and infinities go to libm.
 */
#ifndef BEMFIT_CORE_VECMATH_H
#define BEMFIT_CORE_VECMATH_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The largest |x| (rad) reduced here: the quadrant count then has at most
 * 19 bits, so that its products with the 33-bit parts of pi/2 are exact. */
#define BEM_SINCOS_FAST_MAX 0x1p19
/* The largest |x| of bem_exp_n's own path: exp x and its scale 2^k stay
 * normal doubles. */
#define BEM_EXP_FAST_MAX 707.0

void bem_sincos(double x, double *s, double *c);

/* s[i] = sin x[i], c[i] = cos x[i], i < n, bitwise bem_sincos's. */
void bem_sincos_n(const double *x, size_t n, double *restrict s, double *restrict c);

/* y[i] = exp x[i], i < n. */
void bem_exp_n(const double *x, size_t n, double *restrict y);

/* The largest |y / x| of the arctangent's own path; beyond it the angle is
 * pi/2 to the last bit, and libm gives it. */
#define BEM_ATAN_FAST_MAX 0x1p60

/* atan2(|y|, |x|), in [0, pi/2]: the angle of attack of MODEL.md §6 from
 * w_n and w_c. fdlibm's arctangent of the rounded quotient |y| / |x|, below
 * 1 ulp of that quotient's (at most 0.85 over 2e7 pairs), and within 2 ulp
 * of the true angle (at most 1.50 measured); libm's atan2 is within 1. */
double bem_atan2_abs(double y, double x);
/* a[i] = bem_atan2_abs(y[i], x[i]), i < n, bitwise. */
void bem_atan2_abs_n(const double *y, const double *x, size_t n, double *restrict a);

#ifdef __cplusplus
}
#endif
#endif
