/* Harmonic series of the kinematic variables and their sampling at the
 * time steps, with first and second derivatives (harmonic.h, MODEL.md §3). */
#include <math.h>
#include <stdlib.h>

#include "bemfit/core/array.h"
#include "bemfit/core/constants.h"
#include "bemfit/core/simd.h"
#include "bemfit/core/vecmath.h"
#include "bemfit/kin/harmonic.h"

#define TWO_PI (2.0 * BEM_PI) /* exact: doubling only moves the exponent */

struct bem_sampler {
    int n_t;
    double *cos_tab; /* cos(2π j / n_t), j = 0..n_t-1 */
    double *sin_tab;
};

/* Polynomial part p1 s + p2 s^2 + p3 s^3 of MODEL.md §3 and its s-derivatives. */
static void poly_eval(const double *p, double s, double *v, double *d1, double *d2)
{
    *v = s * (p[0] + s * (p[1] + s * p[2]));
    *d1 = p[0] + s * (2.0 * p[1] + 3.0 * s * p[2]);
    *d2 = 2.0 * p[1] + 6.0 * s * p[2];
}

/* Harmonic k of a series of MODEL.md §3: 2 pi k, a_k, b_k. */
typedef struct {
    double w, a, b;
} harmonic;

static inline harmonic harmonic_of(const double *c, int k)
{
    return (harmonic){TWO_PI * k, c[2 * k - 1], c[2 * k]};
}

/* Harmonic h at cos(2 pi k s) = ck, sin(2 pi k s) = sk added to the value
 * and its two s-derivatives; one expression for the direct evaluation and
 * the sampled ones, so that they round alike. */
static inline void fourier_add(harmonic h, double ck, double sk, double *v, double *d1, double *d2)
{
    const double f = h.a * ck + h.b * sk;
    *v += f;
    *d1 += h.w * (h.b * ck - h.a * sk);
    *d2 -= h.w * h.w * f;
}

/* tau mod n_t in [0, n_t): the grid step of any tau. */
static int grid_step(int tau, int n) { return tau >= 0 && tau < n ? tau : (tau % n + n) % n; }

/* (k tau) mod n_t from j = ((k - 1) tau) mod n_t and step = tau mod n_t,
 * without a division. */
static int next_index(int j, int step, int n) { return j + step >= n ? j + step - n : j + step; }

static void store(const double acc[3], double *val, double *d1, double *d2)
{
    if (val) *val = acc[0];
    if (d1) *d1 = acc[1];
    if (d2) *d2 = acc[2];
}

void bem_series_eval(const bem_series *q, double s, double *val, double *d1, double *d2)
{
    const double *c = q->coef;
    double v, a1, a2;
    poly_eval(c + 1 + 2 * q->order, s, &v, &a1, &a2);
    v += c[0];
    double acc[3] = {v, a1, a2};
    for (int k = 1; k <= q->order; k++) {
        const harmonic h = harmonic_of(c, k);
        fourier_add(h, cos(h.w * s), sin(h.w * s), &acc[0], &acc[1], &acc[2]);
    }
    store(acc, val, d1, d2);
}

/* Phases evaluated together by series_values. */
enum { PHASE_BLOCK = 64 };

/* The values at the m <= PHASE_BLOCK phases s[i] from c1 = cos 2 pi s,
 * s1 = sin 2 pi s, the harmonics of k > 1 by angle addition; the phases
 * innermost, so that the loops run across them in vector registers (each
 * phase's operations in the same order whatever m). */
BEM_CLONES_AVX2
static void series_values(const bem_series *q, int m, const double *restrict s,
                          const double *restrict c1, const double *restrict s1,
                          double *restrict v)
{
    const double *c = q->coef;
    double ck[PHASE_BLOCK], sk[PHASE_BLOCK];
    for (int i = 0; i < m; i++) {
        double a1, a2;
        poly_eval(c + 1 + 2 * q->order, s[i], &v[i], &a1, &a2);
        v[i] += c[0];
        ck[i] = c1[i];
        sk[i] = s1[i];
    }
    for (int k = 1; k <= q->order; k++) {
        const double a = c[2 * k - 1], b = c[2 * k];
        for (int i = 0; i < m; i++) {
            v[i] += a * ck[i] + b * sk[i];
            const double cn = ck[i] * c1[i] - sk[i] * s1[i];
            sk[i] = sk[i] * c1[i] + ck[i] * s1[i];
            ck[i] = cn;
        }
    }
}

double bem_series_value(const bem_series *q, double s)
{
    const double c1 = cos(TWO_PI * s), s1 = sin(TWO_PI * s);
    double v;
    series_values(q, 1, &s, &c1, &s1, &v);
    return v;
}

void bem_series_range(const bem_series *q, int n, double *lo, double *hi)
{
    double x[PHASE_BLOCK], ph[PHASE_BLOCK], sn[PHASE_BLOCK], cs[PHASE_BLOCK], v[PHASE_BLOCK];
    double l = INFINITY, h = -INFINITY;
    for (int i0 = 0; i0 < n; i0 += PHASE_BLOCK) {
        const int m = n - i0 < PHASE_BLOCK ? n - i0 : PHASE_BLOCK;
        for (int i = 0; i < m; i++) {
            ph[i] = (double)(i0 + i) / n;
            x[i] = TWO_PI * ph[i];
        }
        bem_sincos_n(x, (size_t)m, sn, cs);
        series_values(q, m, ph, cs, sn, v);
        for (int i = 0; i < m; i++) {
            /* fmin and fmax without their calls: NaN values are skipped alike. */
            l = v[i] < l ? v[i] : l;
            h = v[i] > h ? v[i] : h;
        }
    }
    *lo = l;
    *hi = h;
}

bem_sampler *bem_sampler_new(int n_t)
{
    if (n_t < 1) return NULL;
    bem_sampler *sm = malloc(sizeof *sm);
    if (!sm) return NULL;
    sm->n_t = n_t;
    sm->cos_tab = malloc((size_t)n_t * sizeof *sm->cos_tab);
    sm->sin_tab = malloc((size_t)n_t * sizeof *sm->sin_tab);
    if (!sm->cos_tab || !sm->sin_tab) {
        bem_sampler_free(sm);
        return NULL;
    }
    for (int j = 0; j < n_t; j++) {
        double a = TWO_PI * j / n_t;
        sm->cos_tab[j] = cos(a);
        sm->sin_tab[j] = sin(a);
    }
    return sm;
}

int bem_sampler_steps(const bem_sampler *sm) { return sm->n_t; }

void bem_sampler_free(bem_sampler *sm)
{
    if (!sm) return;
    BEM_FREE(sm->cos_tab, sm->sin_tab, sm);
}

void bem_sampler_eval(const bem_sampler *sm, const bem_series *q, int tau, double *val,
                      double *d1, double *d2)
{
    const double *c = q->coef;
    const int n = sm->n_t;
    double s = (double)tau / n, v, a1, a2;
    poly_eval(c + 1 + 2 * q->order, s, &v, &a1, &a2);
    v += c[0];
    const int step = grid_step(tau, n);
    double acc[3] = {v, a1, a2};
    for (int k = 1, j = 0; k <= q->order; k++) {
        j = next_index(j, step, n);
        fourier_add(harmonic_of(c, k), sm->cos_tab[j], sm->sin_tab[j], &acc[0], &acc[1], &acc[2]);
    }
    store(acc, val, d1, d2);
}

/* bem_sampler_eval_block. The clones are of a static function: Clang (14)
 * emits the dispatcher of an external one only where it is called. */
BEM_CLONES_AVX2
static void eval_block(const bem_sampler *sm, const bem_series *q, int nq, int t0, int m,
                       double (*out)[3][BEM_SAMPLER_BLOCK])
{
    enum { KMAX = 16 }; /* beyond it, step by step: the table would outgrow L1 */
    const int n = sm->n_t;
    int kmax = 0;
    for (int i = 0; i < nq; i++)
        if (q[i].order > kmax) kmax = q[i].order;
    if (kmax > KMAX) {
        for (int tau = t0; tau < t0 + m; tau++)
            for (int i = 0; i < nq; i++)
                bem_sampler_eval(sm, &q[i], tau, &out[i][0][tau - t0], &out[i][1][tau - t0],
                                 &out[i][2][tau - t0]);
        return;
    }
    /* The harmonics of the block's steps once for all series, so that the
     * loops below run across the steps, each step's operations those of
     * bem_sampler_eval in its order. */
    double ck[KMAX + 1][BEM_SAMPLER_BLOCK], sk[KMAX + 1][BEM_SAMPLER_BLOCK], s[BEM_SAMPLER_BLOCK];
    for (int t = 0; t < m; t++) {
        const int tau = t0 + t, step = grid_step(tau, n);
        s[t] = (double)tau / n;
        for (int k = 1, j = 0; k <= kmax; k++) {
            j = next_index(j, step, n);
            ck[k][t] = sm->cos_tab[j];
            sk[k][t] = sm->sin_tab[j];
        }
    }
    for (int i = 0; i < nq; i++) {
        const double *c = q[i].coef, *p = c + 1 + 2 * q[i].order;
        double *restrict v = out[i][0], *restrict d1 = out[i][1], *restrict d2 = out[i][2];
        for (int t = 0; t < m; t++) {
            poly_eval(p, s[t], &v[t], &d1[t], &d2[t]);
            v[t] += c[0];
        }
        for (int k = 1; k <= q[i].order; k++) {
            const harmonic h = harmonic_of(c, k); /* before the loop: out might alias c */
            for (int t = 0; t < m; t++) fourier_add(h, ck[k][t], sk[k][t], &v[t], &d1[t], &d2[t]);
        }
    }
}

void bem_sampler_eval_block(const bem_sampler *sm, const bem_series *q, int nq, int t0, int m,
                            double (*out)[3][BEM_SAMPLER_BLOCK])
{
    eval_block(sm, q, nq, t0, m, out);
}
