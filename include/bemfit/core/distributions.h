/*
 * Tail probabilities of the sampling distributions that bemfit's tests
 * refer to: chi-square (the groups' Wald test, analysis/groups.h) and
 * Fisher's F (the cubic-term test of harmonics, analysis/harmonics.h) and
 * Student's t (the evidence rule of the screen, analysis/diagnose.h).
 * Pure functions of their arguments, accurate to about 1e-13 relative.
 */
#ifndef BEMFIT_CORE_DISTRIBUTIONS_H
#define BEMFIT_CORE_DISTRIBUTIONS_H

#ifdef __cplusplus
extern "C" {
#endif

/* P(X > x) for X ~ chi-square with df degrees of freedom; 1 for x <= 0. */
double bem_chi2_sf(double x, int df);

/* P(F > f) for F ~ F(d1, d2); 1 for f <= 0, 0 for f = +inf. */
double bem_f_sf(double f, double d1, double d2);

/* The c > 0 with P(|T| > c) = p for T ~ Student t with df > 0 degrees of
 * freedom (df need not be whole), 0 < p < 1; +inf for df <= 0. */
double bem_t_critical(double p, double df);

#ifdef __cplusplus
}
#endif
#endif
