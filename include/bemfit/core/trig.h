/*
 * Sine and cosine of many angles at once. The engine needs nine of each per
 * time step (body attitude, stroke planes, pitch anchors); libm's sincos
 * takes them one call at a time and was an eighth of a fit. These evaluate
 * a block of angles in one loop that vectorises, each lane doing the
 * operations of the scalar bem_sincos in its order, so that every version,
 * and the scalar call, gives the same bits (core/simd.h).
 *
 * Error below 1 ulp (0.79 at most over 2e7 angles; tests/test_trig.c
 * measures it against long double), so not always libm's last bit: 1.6 %
 * of those angles differ from it by one ulp. Angles beyond BEM_TRIG_FAST_MAX in magnitude,
 * and NaN or infinities, go to libm.
 */
#ifndef BEMFIT_CORE_TRIG_H
#define BEMFIT_CORE_TRIG_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The largest |x| (rad) reduced here: the quadrant count then has at most
 * 19 bits, so that its products with the 33-bit parts of pi/2 are exact. */
#define BEM_TRIG_FAST_MAX 0x1p19

void bem_sincos(double x, double *s, double *c);

/* s[i] = sin x[i], c[i] = cos x[i], i < n, bitwise bem_sincos's. */
void bem_sincos_n(const double *x, size_t n, double *restrict s, double *restrict c);

#ifdef __cplusplus
}
#endif
#endif
