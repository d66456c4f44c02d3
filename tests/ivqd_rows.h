/*
 * The rows of a simulated data set for the default estimator (ivqd,
 * docs/statistics.md §2): each wingbeat's sums, the sums of its
 * frozen-translation copy (the instruments), and its predecessor in its
 * sequence, as bem_sim_dataset makes them, through an engine that may carry
 * terms. Shared by the tests that build a design by hand.
 */
#ifndef BEMFIT_TESTS_IVQD_ROWS_H
#define BEMFIT_TESTS_IVQD_ROWS_H

#include <stdlib.h>

#include "bemfit/engine/blade.h"
#include "bemfit/kin/wingbeat.h"
#include "bemfit/sim/simulate.h"

/* sums, iv and prev hold sim->n entries. */
static int ivqd_rows(bem_engine *e, const bem_sim_data *sim, bem_sums *sums, bem_sums *iv, long *prev,
                     bem_error *err)
{
    bem_wingbeat frozen;
    double *coef = NULL;
    size_t cap = 0;
    int ok = 1;
    for (size_t i = 0; i < sim->n && ok; i++) {
        const bem_wingbeat *wb = &sim->wb[i].wb;
        if (bem_wingbeat_ncoef(wb) > cap) {
            free(coef);
            cap = bem_wingbeat_ncoef(wb);
            coef = malloc(cap * sizeof *coef);
            if (!coef) return 0;
        }
        bem_wingbeat_frozen(&frozen, coef, wb);
        prev[i] = i > 0 && sim->wb[i - 1].sequence == sim->wb[i].sequence &&
                          sim->wb[i - 1].wingbeat == sim->wb[i].wingbeat - 1
                      ? (long)i - 1
                      : -1;
        ok = bem_engine_sums(e, wb, &sums[i], err) == BEM_OK && bem_engine_sums(e, &frozen, &iv[i], err) == BEM_OK;
    }
    free(coef);
    return ok;
}

/* Term k of a sums record, both wings, axis ax. */
static inline double ivqd_term(const bem_sums *s, int k, int ax)
{
    return s->extra[k][0][ax] + s->extra[k][1][ax];
}

#endif
