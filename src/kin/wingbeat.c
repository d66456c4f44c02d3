/* The kinematic variables (names, default orders, lookup) and wingbeats as
 * values: coefficient counts, deep copies and growing batches (wingbeat.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/kin/harmonic.h"
#include "bemfit/kin/wingbeat.h"

static const struct {
    const char *name;
    int order;
} var_table[BEM_NVAR] = {
    [BEM_VAR_X] = {"x", 1},           [BEM_VAR_Y] = {"y", 1},
    [BEM_VAR_Z] = {"z", 1},           [BEM_VAR_YAW] = {"yaw", 1},
    [BEM_VAR_PITCH] = {"pitch", 1},   [BEM_VAR_ROLL] = {"roll", 1},
    [BEM_VAR_PHI_R] = {"phiR", 4},    [BEM_VAR_THETA_R] = {"thetaR", 4},
    [BEM_VAR_PHI_L] = {"phiL", 4},    [BEM_VAR_THETA_L] = {"thetaL", 4},
    [BEM_VAR_OMEGA0_R] = {"omega0R", 6}, [BEM_VAR_OMEGAR_R] = {"omegarR", 6},
    [BEM_VAR_OMEGA0_L] = {"omega0L", 6}, [BEM_VAR_OMEGAR_L] = {"omegarL", 6},
};

const char *bem_var_name(bem_var v) { return var_table[v].name; }
int bem_var_default_order(bem_var v) { return var_table[v].order; }

int bem_var_lookup(const char *s, size_t len)
{
    for (int v = 0; v < BEM_NVAR; v++)
        if (strlen(var_table[v].name) == len && memcmp(var_table[v].name, s, len) == 0) return v;
    return -1;
}

size_t bem_wingbeat_ncoef(const bem_wingbeat *wb)
{
    size_t n = 0;
    for (int v = 0; v < BEM_NVAR; v++) n += (size_t)bem_series_ncoef(wb->q[v].order);
    return n;
}

void bem_wingbeat_copy(bem_wingbeat *dst, double *coef, const bem_wingbeat *src)
{
    *dst = *src;
    for (int v = 0; v < BEM_NVAR; v++) {
        size_t m = (size_t)bem_series_ncoef(src->q[v].order);
        memcpy(coef, src->q[v].coef, m * sizeof *coef);
        dst->q[v].coef = coef;
        coef += m;
    }
}

void bem_wingbeat_frozen(bem_wingbeat *dst, double *coef, const bem_wingbeat *src)
{
    bem_wingbeat_copy(dst, coef, src);
    for (int v = 0; v < BEM_NVAR; v++) {
        const size_t m = (size_t)bem_series_ncoef(src->q[v].order);
        if (v == BEM_VAR_X || v == BEM_VAR_Y || v == BEM_VAR_Z) {
            /* MODEL.md §3: q(0) = c0 + sum a_k, q'(0) in s units; c0 and p1 hold them. */
            double q0, d1;
            bem_series_eval(&src->q[v], 0.0, &q0, &d1, NULL);
            memset(coef, 0, m * sizeof *coef);
            coef[0] = q0;
            coef[m - 3] = d1;
        }
        coef += m;
    }
}

static int batch_push(bem_wingbeat_batch *b, const bem_wingbeat *wb, int frozen)
{
    const size_t nc = bem_wingbeat_ncoef(wb);
    if (b->n >= b->cap) return 0;
    if (!b->wb && !(b->wb = malloc(b->cap * sizeof *b->wb))) return 0;
    if (nc > b->stride) {
        /* Rows of one table share their orders, so this happens once. */
        double *p = malloc(b->cap * nc * sizeof *p);
        if (!p) return 0;
        for (size_t k = 0; k < b->n; k++) {
            const bem_wingbeat old = b->wb[k];
            bem_wingbeat_copy(&b->wb[k], p + k * nc, &old);
        }
        free(b->coef);
        b->coef = p;
        b->stride = nc;
    }
    if (frozen) bem_wingbeat_frozen(&b->wb[b->n], b->coef + b->n * b->stride, wb);
    else bem_wingbeat_copy(&b->wb[b->n], b->coef + b->n * b->stride, wb);
    b->n++;
    return 1;
}

int bem_wingbeat_batch_push(bem_wingbeat_batch *b, const bem_wingbeat *wb)
{
    return batch_push(b, wb, 0);
}

int bem_wingbeat_batch_push_frozen(bem_wingbeat_batch *b, const bem_wingbeat *wb)
{
    return batch_push(b, wb, 1);
}

void bem_wingbeat_batch_free(bem_wingbeat_batch *b)
{
    if (!b) return;
    free(b->wb);
    free(b->coef);
    b->wb = NULL;
    b->coef = NULL;
    b->n = b->stride = 0;
}

double bem_stroke_amplitude(const bem_wingbeat *wb, int side)
{
    double lo, hi;
    bem_series_range(&wb->q[side ? BEM_VAR_PHI_L : BEM_VAR_PHI_R], BEM_AMPLITUDE_PHASES, &lo, &hi);
    return hi - lo;
}
