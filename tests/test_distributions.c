/* Tail probabilities (core/distributions.h) against closed forms, tabled
 * quantiles and the identities that tie them together. */
#include <math.h>
#include <stdio.h>

#include "bemfit/core/constants.h"
#include "bemfit/core/distributions.h"
#include "check.h"

static void test_chi2(void)
{
    for (double x = 0.1; x < 40.0; x *= 1.7) {
        CHECK_CLOSE(bem_chi2_sf(x, 2), exp(-0.5 * x), 1e-13, 1e-300, "df 2: exp(-x/2)");
        /* df 1: erfc(sqrt(x/2)); df 3: erfc(sqrt(x/2)) + sqrt(2x/pi) exp(-x/2) */
        CHECK_CLOSE(bem_chi2_sf(x, 1), erfc(sqrt(0.5 * x)), 1e-12, 1e-300, "df 1: erfc");
        CHECK_CLOSE(bem_chi2_sf(x, 3), erfc(sqrt(0.5 * x)) + sqrt(2.0 * x / BEM_PI) * exp(-0.5 * x),
                    1e-12, 1e-300, "df 3");
    }
    /* 95 % quantiles (Abramowitz & Stegun table 26.8) */
    CHECK_CLOSE(bem_chi2_sf(3.841458820694124, 1), 0.05, 1e-10, 0, "q95 df 1");
    CHECK_CLOSE(bem_chi2_sf(18.307038053275146, 10), 0.05, 1e-10, 0, "q95 df 10");
    CHECK_CLOSE(bem_chi2_sf(124.34211340400407, 100), 0.05, 1e-9, 0, "q95 df 100");
    CHECK(bem_chi2_sf(0.0, 4) == 1.0, "x = 0");
}

static void test_f(void)
{
    char what[96];
    for (double f = 0.01; f < 500.0; f *= 1.9) {
        for (double d = 1.0; d <= 40.0; d *= 3.0) {
            snprintf(what, sizeof what, "f %g, d %g", f, d);
            /* F(2, d): (1 + 2 f / d)^(-d/2); F(d, 2): 1 - (d f / (d f + 2))^(d/2) */
            CHECK_CLOSE(bem_f_sf(f, 2.0, d), pow(1.0 + 2.0 * f / d, -0.5 * d), 1e-12, 1e-300,
                        what);
            CHECK_CLOSE(bem_f_sf(f, d, 2.0), 1.0 - pow(d * f / (d * f + 2.0), 0.5 * d), 1e-11,
                        1e-300, what);
            /* the reciprocal of F(d1, d2) is F(d2, d1) */
            CHECK_CLOSE(bem_f_sf(f, 3.0, d), 1.0 - bem_f_sf(1.0 / f, d, 3.0), 1e-11, 1e-14,
                        what);
            CHECK(fabs(bem_f_sf(1.0, d, d) - 0.5) < 1e-13, "F(%g, %g) median 1", d, d);
        }
        /* F(1, 1) is the square of a Cauchy variable */
        CHECK_CLOSE(bem_f_sf(f, 1.0, 1.0), 1.0 - 2.0 / BEM_PI * atan(sqrt(f)), 1e-12, 1e-300,
                    "F(1, 1)");
        /* d2 -> infinity: d1 F tends to chi-square(d1), with an O(1/d2) gap */
        CHECK_CLOSE(bem_f_sf(f, 3.0, 1e6), bem_chi2_sf(3.0 * f, 3), 2e-5, 1e-7,
                    "F(3, inf)");
    }
    /* 99.9 % quantiles (Abramowitz & Stegun table 26.9, 4 digits) */
    CHECK_CLOSE(bem_f_sf(15.83, 3.0, 8.0), 0.001, 2e-3, 0, "F(3, 8) q999");
    CHECK_CLOSE(bem_f_sf(56.18, 3.0, 4.0), 0.001, 2e-3, 0, "F(3, 4) q999");
    CHECK(bem_f_sf(0.0, 3.0, 4.0) == 1.0 && bem_f_sf(-1.0, 3.0, 4.0) == 1.0, "f <= 0");
    CHECK(bem_f_sf(INFINITY, 3.0, 4.0) == 0.0, "f = inf");
}

static void test_t(void)
{
    char what[96];
    for (double p = 1e-9; p < 0.9; p *= 3.7) {
        snprintf(what, sizeof what, "p %g", p);
        /* df 1, Cauchy: P(|T| > c) = 1 - 2 atan(c) / pi; df 2: 1 - c / sqrt(2 + c^2) */
        CHECK_CLOSE(bem_t_critical(p, 1.0), 1.0 / tan(0.5 * BEM_PI * p), 1e-9, 0, what);
        CHECK_CLOSE(bem_t_critical(p, 2.0), sqrt(2.0) * (1.0 - p) / sqrt(p * (2.0 - p)), 1e-9, 0,
                    what);
        /* df -> infinity: the normal quantile, with an O(c^4 / df) gap */
        const double c = bem_t_critical(p, 1e7);
        CHECK_CLOSE(erfc(c / sqrt(2.0)), p, 1e-4, 0, what);
    }
    /* 97.5 % and 99.95 % quantiles (Abramowitz & Stegun table 26.10) */
    CHECK_CLOSE(bem_t_critical(0.05, 10.0), 2.228138852, 1e-9, 0, "t(10) q975");
    CHECK_CLOSE(bem_t_critical(0.001, 30.0), 3.645958635, 1e-9, 0, "t(30) q9995");
    CHECK(isinf(bem_t_critical(0.05, 0.0)) && isinf(bem_t_critical(0.05, -1.0)), "df <= 0");
    CHECK(bem_t_critical(1e-7, 60.0) > bem_t_critical(1e-7, 600.0), "falls with df");
}

int main(void)
{
    test_chi2();
    test_f();
    test_t();
    return check_summary("test_distributions");
}
