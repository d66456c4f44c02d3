/* Chi-square, F and t tail probabilities (distributions.h) through the
 * regularised incomplete gamma and beta functions. */
#define _DEFAULT_SOURCE /* lgamma_r */
#include <math.h>

#include "bemfit/core/distributions.h"

#define CF_TINY 1e-300
#define CF_EPS 1e-16
#define CF_MAX_ITER 1000

/* log Gamma(a), a > 0, by lgamma_r: lgamma writes the global signgam, and
 * these functions run on worker threads (the screen of diagnose). */
static double log_gamma(double a)
{
    int sign;
    return lgamma_r(a, &sign);
}

/* Q(a, x), the regularised upper incomplete gamma function: the series of
 * P for x < a + 1, else the continued fraction of Q by the modified Lentz
 * method (Press et al., Numerical Recipes, 3rd ed., §6.2). */
static double gamma_q(double a, double x)
{
    if (!(x > 0.0)) return 1.0;
    const double lg = a * log(x) - x - log_gamma(a);
    if (x < a + 1.0) {
        double sum = 1.0 / a, term = sum;
        for (int n = 1; n < CF_MAX_ITER; n++) {
            term *= x / (a + n);
            sum += term;
            if (fabs(term) < fabs(sum) * CF_EPS) break;
        }
        return 1.0 - sum * exp(lg);
    }
    double b = x + 1.0 - a, c = 1.0 / CF_TINY, d = 1.0 / b, h = d;
    for (int i = 1; i < CF_MAX_ITER; i++) {
        const double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (fabs(d) < CF_TINY) d = CF_TINY;
        c = b + an / c;
        if (fabs(c) < CF_TINY) c = CF_TINY;
        d = 1.0 / d;
        const double del = d * c;
        h *= del;
        if (fabs(del - 1.0) < CF_EPS) break;
    }
    return exp(lg) * h;
}

double bem_chi2_sf(double x, int df) { return gamma_q(0.5 * df, 0.5 * x); }

/* The continued fraction of I_x(a, b) (Numerical Recipes §6.4, eq. 6.4.5)
 * by the modified Lentz method; converges fast for x < (a + 1)/(a + b + 2). */
static double beta_cf(double a, double b, double x)
{
    double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
    if (fabs(d) < CF_TINY) d = CF_TINY;
    d = 1.0 / d;
    double h = d;
    for (int m = 1; m < CF_MAX_ITER; m++) {
        const double m2 = 2.0 * m;
        double an = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
        d = 1.0 + an * d;
        if (fabs(d) < CF_TINY) d = CF_TINY;
        c = 1.0 + an / c;
        if (fabs(c) < CF_TINY) c = CF_TINY;
        d = 1.0 / d;
        h *= d * c;
        an = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
        d = 1.0 + an * d;
        if (fabs(d) < CF_TINY) d = CF_TINY;
        c = 1.0 + an / c;
        if (fabs(c) < CF_TINY) c = CF_TINY;
        d = 1.0 / d;
        const double del = d * c;
        h *= del;
        if (fabs(del - 1.0) < CF_EPS) break;
    }
    return h;
}

/* I_x(a, b), the regularised incomplete beta function, with the symmetry
 * I_x(a, b) = 1 - I_{1-x}(b, a) where the fraction converges slowly. The
 * caller gives y = 1 - x as well, computed without the cancellation of
 * 1 - x when x is near 1. */
static double beta_i(double a, double b, double x, double y)
{
    if (x <= 0.0) return 0.0;
    if (y <= 0.0) return 1.0;
    const double front = exp(log_gamma(a + b) - log_gamma(a) - log_gamma(b) + a * log(x) + b * log(y));
    if (x < (a + 1.0) / (a + b + 2.0)) return front * beta_cf(a, b, x) / a;
    return 1.0 - front * beta_cf(b, a, y) / b;
}

/* P(F > f) = I_x(d2 / 2, d1 / 2) at x = d2 / (d2 + d1 f). */
double bem_f_sf(double f, double d1, double d2)
{
    if (!(f > 0.0)) return 1.0;
    if (isinf(f)) return 0.0;
    const double den = d2 + d1 * f;
    return beta_i(0.5 * d2, 0.5 * d1, d2 / den, d1 * f / den);
}

/* T^2 ~ F(1, df), so P(|T| > c) = P(F > c^2), which falls with c: bracket
 * c by doubling, then bisect the bracket in log c (the heavy tails of small
 * df put c anywhere up to about p^(-1/df)) to the last bit. */
double bem_t_critical(double p, double df)
{
    if (!(df > 0.0)) return INFINITY;
    double lo = 0.0, hi = 1.0;
    while (bem_f_sf(hi * hi, 1.0, df) > p) {
        lo = hi;
        hi *= 2.0;
        if (isinf(hi * hi)) return INFINITY;
    }
    for (int i = 0; i < 200 && hi - lo > 4e-16 * hi; i++) {
        const double mid = lo > 0.0 ? sqrt(lo * hi) : 0.5 * hi;
        if (bem_f_sf(mid * mid, 1.0, df) > p) lo = mid;
        else hi = mid;
    }
    return 0.5 * (lo + hi);
}
