/*
 * Alternatives of a forward selection (docs/diagnose.md, "Forward selection", (d)):
 * the candidate terms that explain the same residual as a selected one, so
 * that the data support either reading and the verdict must name both.
 */
#ifndef BEMFIT_ANALYSIS_ALTERNATIVES_H
#define BEMFIT_ANALYSIS_ALTERNATIVES_H

#include "bemfit/analysis/diagnose.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The rows of sw->screen[k] that had strong evidence on the model before
 * step k, were not selected, and have no evidence left on the model after
 * it: the selected term took all of their evidence. Their indices into
 * sw->screen[k], best first, at most max of them into idx; returns their
 * count (0 when k is not a step). */
int bem_stepwise_alternatives(const bem_stepwise *sw, int k, int *idx, int max);

/* Whether the CV gains of the selected row s and its alternative a differ
 * by less than the fold-to-fold s.e. of either gain (gain / z): the held-out
 * error then cannot order the two readings. */
int bem_alternative_ties(const bem_screen_row *s, const bem_screen_row *a);

#ifdef __cplusplus
}
#endif
#endif
