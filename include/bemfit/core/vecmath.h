/*
 * Sine, cosine and exponential of many values at once. The engine needs
 * nine sines and cosines per time step (body attitude, stroke planes, pitch
 * anchors) and, with Wagner terms, two exponentials per element; libm takes
 * them one call at a time (an eighth of a fit, a tenth of diagnose). These
 * evaluate a block of values in one loop that vectorises, each lane doing
 * the operations of the scalar call in its order, so that every version,
 * and the scalar call, gives the same bits (core/simd.h).
 *
 * Errors below 1 ulp (at most 0.79 for sin and cos and 0.89 for exp over
 * 2e7 values; tests/test_vecmath.c measures them against long double), so
 * not always libm's last bit: 1.6 % of sines and cosines and 7 % of
 * exponentials differ from it by one ulp. Values beyond the
 * ranges below, NaN and infinities go to libm.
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

#ifdef __cplusplus
}
#endif
#endif
