/*
 * The alternatives of each step of a forward selection: candidates whose
 * evidence the selected term absorbs. Rotational circulation and a move of
 * the chord point are the catalogue's clearest pair (docs/effects.md: the
 * one is the other to first order), but any two terms with nearly the same
 * regressor behave so, and a verdict naming one of them alone would claim
 * more than the data say.
 */
#include <math.h>

#include "bemfit/analysis/alternatives.h"

/* The same candidate in two screens: a family by its index (its best
 * member may differ from screen to screen), a plain term by its own. */
static int same_candidate(const bem_screen_row *a, const bem_screen_row *b)
{
    return a->family >= 0 ? a->family == b->family : b->family < 0 && a->term == b->term;
}

static const bem_screen_row *find_candidate(const bem_screen_row *rows, int n,
                                            const bem_screen_row *r)
{
    for (int i = 0; i < n; i++)
        if (same_candidate(&rows[i], r)) return &rows[i];
    return NULL;
}

int bem_stepwise_alternatives(const bem_stepwise *sw, int k, int *idx, int max)
{
    if (k < 0 || k >= sw->n_steps) return 0;
    const bem_screen_row *chosen = &sw->step[k].row;
    int n = 0;
    for (int i = 0; i < sw->n_screen[k] && n < max; i++) {
        const bem_screen_row *r = &sw->screen[k][i];
        if (r->evidence != 2 || same_candidate(r, chosen)) continue;
        const bem_screen_row *after = find_candidate(sw->screen[k + 1], sw->n_screen[k + 1], r);
        if (after && after->evidence == 0) idx[n++] = i;
    }
    return n;
}

/* A gain's fold-to-fold s.e. is gain / z; the larger of the two bounds the
 * s.e. of their difference only loosely (the folds are shared, so the
 * paired difference is usually tighter), which errs towards "cannot tell". */
int bem_alternative_ties(const bem_screen_row *s, const bem_screen_row *a)
{
    const double se_s = s->cv_z > 0 ? s->cv_gain_pct / s->cv_z : (double)INFINITY;
    const double se_a = a->cv_z > 0 ? a->cv_gain_pct / a->cv_z : (double)INFINITY;
    return fabs(s->cv_gain_pct - a->cv_gain_pct) < fmax(se_s, se_a);
}
