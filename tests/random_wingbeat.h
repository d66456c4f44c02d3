/* Randomised but plausible wingbeats for property tests: moving, rotating
 * body, asymmetric twisted wings, harmonic orders up to 7. */
#ifndef BEMFIT_TEST_RANDOM_WINGBEAT_H
#define BEMFIT_TEST_RANDOM_WINGBEAT_H

#include <stdint.h>
#include <string.h>

#include "bemfit/kin/wingbeat.h"
#include "test_rng.h"

#define TEST_MAX_ORDER 7

typedef struct {
    double coef[BEM_NVAR][2 * TEST_MAX_ORDER + 4];
    bem_wingbeat wb;
} test_wingbeat;


/* Uniform in [lo, hi). */
static double test_uniform(uint64_t *s, double lo, double hi)
{
    return lo + (hi - lo) * (double)(test_rng_next(s) >> 11) * 0x1.0p-53;
}

static void test_series(test_wingbeat *t, int v, int order, double c0, double amp1, double amp,
                        double poly, uint64_t *s)
{
    double *c = t->coef[v];
    memset(c, 0, sizeof t->coef[v]);
    c[0] = c0;
    for (int k = 1; k <= order; k++) {
        double a = k == 1 ? amp1 : amp / k;
        c[2 * k - 1] = test_uniform(s, -a, a);
        c[2 * k] = test_uniform(s, -a, a);
    }
    for (int j = 0; j < 3; j++) c[2 * order + 1 + j] = test_uniform(s, -poly, poly);
    t->wb.q[v].order = order;
    t->wb.q[v].coef = c;
}

static void test_random_wingbeat(test_wingbeat *t, uint64_t *s)
{
    memset(&t->wb, 0, sizeof t->wb);
    t->wb.period = test_uniform(s, 4e-3, 7e-3);
    t->wb.mass = test_uniform(s, 100e-6, 175e-6);
    t->wb.rho = test_uniform(s, 1.1, 1.25);
    t->wb.length = test_uniform(s, 9e-3, 12e-3);
    t->wb.hinge[0] = test_uniform(s, 0.5e-3, 1.5e-3);
    t->wb.hinge[1] = test_uniform(s, 1.5e-3, 2.5e-3);
    t->wb.hinge[2] = test_uniform(s, -1.5e-3, -0.5e-3);
    /* One order for the three position series, so that they can be rotated
     * coefficient by coefficient. */
    const int pos_order = 1 + (int)(test_rng_next(s) % 2);
    for (int v = BEM_VAR_X; v <= BEM_VAR_Z; v++)
        test_series(t, v, pos_order, test_uniform(s, -0.1, 0.1), 2e-4, 1e-4, 2e-3, s);
    test_series(t, BEM_VAR_YAW, 1, test_uniform(s, -180, 180), 3, 1, 10, s);
    test_series(t, BEM_VAR_PITCH, 1, test_uniform(s, 30, 60), 3, 1, 5, s);
    test_series(t, BEM_VAR_ROLL, 1, test_uniform(s, -20, 20), 3, 1, 5, s);
    for (int w = 0; w < 2; w++) {
        int off = w ? BEM_VAR_PHI_L - BEM_VAR_PHI_R : 0, off2 = w ? BEM_VAR_OMEGA0_L - BEM_VAR_OMEGA0_R : 0;
        test_series(t, BEM_VAR_PHI_R + off, 3 + (int)(test_rng_next(s) % 5), test_uniform(s, -10, 10),
                    55, 6, 3, s);
        test_series(t, BEM_VAR_THETA_R + off, 4, test_uniform(s, -5, 5), 40, 4, 2, s);
        test_series(t, BEM_VAR_OMEGA0_R + off2, 6, test_uniform(s, 30, 60), 45, 10, 3, s);
        test_series(t, BEM_VAR_OMEGAR_R + off2, 1 + (int)(test_rng_next(s) % TEST_MAX_ORDER),
                    test_uniform(s, -5, 5), 15, 4, 2, s);
    }
}

#endif
