/*
 * Harmonic series of the kinematic variables (MODEL.md §3).
 *
 *   q(s) = c0 + sum_{k=1..K} (a_k cos 2πks + b_k sin 2πks) + p1 s + p2 s^2 + p3 s^3
 *
 * A series is a view on a coefficient array that the caller owns, laid out
 * as [c0, a1, b1, ..., aK, bK, p1, p2, p3] (2K + 4 values).
 */
#ifndef BEMFIT_HARMONIC_H
#define BEMFIT_HARMONIC_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    int order;          /* K, >= 0 */
    const double *coef; /* 2K + 4 values, see above */
} bem_series;

/* Number of coefficients of a series of order K. */
static inline int bem_series_ncoef(int order) { return 2 * order + 4; }

/* Value, first and second derivative with respect to normalised time s
 * (MODEL.md §3). Any output pointer may be NULL. */
void bem_series_eval(const bem_series *q, double s, double *val, double *d1, double *d2);
/* The value alone, with the harmonics cos, sin(2 pi k s) from those of k = 1
 * by angle addition: one sine and cosine whatever the order, for loops over
 * many phases; equal to bem_series_eval's value to a few ulp per harmonic. */
double bem_series_value(const bem_series *q, double s);
/* The least and the greatest value of q at the n phases s = i / n, i < n
 * (n >= 1), each as bem_series_value's from a block sine (core/vecmath.h):
 * to the last bit of a sine, bem_series_value's. NaN values are skipped;
 * *lo = +inf and *hi = -inf when every value is NaN. */
void bem_series_range(const bem_series *q, int n, double *lo, double *hi);

/*
 * Sampling table for evaluating many series at s_tau = tau / n_t,
 * tau = 0..n_t-1 (MODEL.md §3, "the kinematics are sampled at N_t steps").
 * The harmonics at those phases are exact table look-ups, cos(2πk tau/n_t)
 * = table[(k tau) mod n_t], so evaluating a series costs no trigonometry.
 */
typedef struct bem_sampler bem_sampler;

/* Allocate a sampler for n_t >= 1 steps; NULL if out of memory. */
bem_sampler *bem_sampler_new(int n_t);
void bem_sampler_free(bem_sampler *sm); /* accepts NULL */
int bem_sampler_steps(const bem_sampler *sm); /* n_t */

/* Value and derivatives of q with respect to s at step tau (0-based). */
void bem_sampler_eval(const bem_sampler *sm, const bem_series *q, int tau,
                      double *val, double *d1, double *d2);

/* The same for the nq series q[0..nq-1] at the m <= BEM_SAMPLER_BLOCK steps
 * t0..t0+m-1: out[i][d][t] is the value (d = 0) or derivative d of q[i] at
 * step t0 + t, bitwise as bem_sampler_eval, computed across the steps with
 * their harmonics looked up once for all the series. */
#define BEM_SAMPLER_BLOCK 16
void bem_sampler_eval_block(const bem_sampler *sm, const bem_series *q, int nq, int t0, int m,
                            double (*out)[3][BEM_SAMPLER_BLOCK]);

#ifdef __cplusplus
}
#endif
#endif
