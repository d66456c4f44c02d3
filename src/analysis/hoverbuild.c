/* The standard hovering wingbeat from a data set (hoverbuild.h): selection
 * of the near-equilibrium, slowest wingbeats and the average of their
 * coefficients, by Walker & Taylor (2021) §2.3. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/hoverbuild.h"
#include "bemfit/kin/harmonic.h"

void bem_hover_build_default(bem_hover_build_opts *o)
{
    o->max_acc_vertical = BEM_HOVER_MAX_ACC;
    o->max_acc_horizontal = BEM_HOVER_MAX_ACC;
    o->slowest = BEM_HOVER_SLOWEST;
}

bem_status bem_hover_build_check(const bem_hover_build_opts *o, bem_error *err)
{
    if (!(o->max_acc_vertical > 0.0 && isfinite(o->max_acc_vertical)) ||
        !(o->max_acc_horizontal > 0.0 && isfinite(o->max_acc_horizontal)))
        return bem_error_set(err, BEM_ERR_RANGE,
                             "acceleration thresholds: expected finite values > 0 m/s^2");
    if (!(o->slowest > 0.0 && o->slowest <= 1.0))
        return bem_error_set(err, BEM_ERR_RANGE, "slowest: expected a share in (0, 1], got %g",
                             o->slowest);
    return BEM_OK;
}

/* The coefficient of the polynomial part p_j (j = 1..3) of a series. */
static double poly(const bem_series *q, int j) { return q->coef[2 * q->order + j]; }

/* MODEL.md §3: mean of q'' and of q' over s in [0, 1), per T^2 and T. */
void bem_wingbeat_mean_motion(const bem_wingbeat *wb, double acc[3], double vel[3])
{
    const double T = wb->period;
    for (int i = 0; i < 3; i++) {
        const bem_series *q = &wb->q[BEM_VAR_X + i];
        acc[i] = (2.0 * poly(q, 2) + 3.0 * poly(q, 3)) / (T * T);
        vel[i] = (poly(q, 1) + poly(q, 2) + poly(q, 3)) / T;
    }
}

typedef struct {
    double speed;
    size_t i;
} by_speed;

static int cmp_speed(const void *a, const void *b)
{
    const by_speed *x = a, *y = b;
    if (x->speed != y->speed) return x->speed < y->speed ? -1 : 1;
    return x->i < y->i ? -1 : x->i > y->i; /* ties in row order */
}

void bem_hover_build_free(bem_hover_build_result *r)
{
    free(r->used);
    free(r->coef);
    memset(r, 0, sizeof *r);
}

/* *k: the number of distinct values of id[i] over the used rows. */
static bem_status distinct(const int *id, const unsigned char *used, size_t n, size_t n_ids,
                           size_t *k, bem_error *err)
{
    unsigned char *seen = calloc(n_ids ? n_ids : 1, 1);
    *k = 0;
    if (!seen) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for %zu ids", n_ids);
    for (size_t i = 0; i < n; i++)
        if (used[i] && !seen[id[i]]) seen[id[i]] = 1, ++*k;
    free(seen);
    return BEM_OK;
}

bem_status bem_hover_build(const bem_dataset *ds, const bem_wingbeat_set *set,
                           const bem_hover_build_opts *o, bem_hover_build_result *r,
                           bem_error *err)
{
    memset(r, 0, sizeof *r);
    bem_status st = bem_hover_build_check(o, err);
    if (st != BEM_OK) return st;
    const size_t n = set->n;
    r->n_total = n;
    by_speed *eq = malloc((n ? n : 1) * sizeof *eq);
    r->used = calloc(n ? n : 1, 1);
    int order[BEM_NVAR] = {0};
    for (size_t i = 0; i < n; i++)
        for (int v = 0; v < BEM_NVAR; v++)
            if (set->wb[i].q[v].order > order[v]) order[v] = set->wb[i].q[v].order;
    size_t ncoef = 0;
    for (int v = 0; v < BEM_NVAR; v++) ncoef += (size_t)bem_series_ncoef(order[v]);
    r->coef = calloc(ncoef, sizeof *r->coef);
    if (!eq || !r->used || !r->coef) {
        free(eq);
        bem_hover_build_free(r);
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for %zu wingbeats", n);
    }
    double min_v = INFINITY, min_h = INFINITY;
    for (size_t i = 0; i < n; i++) {
        double a[3], v[3];
        bem_wingbeat_mean_motion(&set->wb[i], a, v);
        const double av = fabs(a[2]), ah = hypot(a[0], a[1]);
        min_v = fmin(min_v, av);
        min_h = fmin(min_h, ah);
        if (av < o->max_acc_vertical && ah < o->max_acc_horizontal)
            eq[r->n_equilibrium++] = (by_speed){sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), i};
    }
    if (r->n_equilibrium == 0) {
        free(eq);
        bem_hover_build_free(r);
        return bem_error_set(err, BEM_ERR_RANGE,
                             "no wingbeat near equilibrium: none has |vertical acceleration| < %g "
                             "and |horizontal acceleration| < %g m/s^2 (the smallest are %.3g and "
                             "%.3g m/s^2)",
                             o->max_acc_vertical, o->max_acc_horizontal, min_v, min_h);
    }
    qsort(eq, r->n_equilibrium, sizeof *eq, cmp_speed);
    size_t keep = (size_t)ceil(o->slowest * (double)r->n_equilibrium - 1e-9);
    if (keep < 1) keep = 1;
    r->n_used = keep;
    r->speed_max = eq[keep - 1].speed;
    for (size_t k = 0; k < keep; k++) r->used[eq[k].i] = 1;
    free(eq);
    if ((st = distinct(ds->seq_id, r->used, n, ds->n_seq, &r->n_sequences, err)) != BEM_OK ||
        (st = distinct(ds->insect_id, r->used, n, ds->n_insect, &r->n_insects, err)) != BEM_OK) {
        bem_hover_build_free(r);
        return st;
    }

    /* The average, in row order so that the sum is reproducible. */
    bem_wingbeat *h = &r->wb;
    double *c[BEM_NVAR], pitch = 0.0;
    for (int v = 0, off = 0; v < BEM_NVAR; off += bem_series_ncoef(order[v]), v++) {
        c[v] = r->coef + off;
        h->q[v].order = order[v];
        h->q[v].coef = c[v];
    }
    for (size_t i = 0; i < n; i++) {
        if (!r->used[i]) continue;
        const bem_wingbeat *w = &set->wb[i];
        h->period += w->period;
        h->mass += w->mass;
        h->rho += w->rho;
        h->length += w->length;
        for (int k = 0; k < 3; k++) h->hinge[k] += w->hinge[k];
        /* the mean pitch over the wingbeat: the harmonics average to zero */
        const bem_series *p = &w->q[BEM_VAR_PITCH];
        pitch += p->coef[0] + poly(p, 1) / 2.0 + poly(p, 2) / 3.0 + poly(p, 3) / 4.0;
        for (int v = BEM_VAR_PHI_R; v < BEM_NVAR; v++)
            for (int k = 0; k <= 2 * w->q[v].order; k++) {
                /* a_k at 2k - 1, b_k at 2k: the same place in any order */
                c[v][k] += w->q[v].coef[k];
            }
    }
    const double m = (double)keep;
    h->period /= m;
    h->mass /= m;
    h->rho /= m;
    h->length /= m;
    for (int k = 0; k < 3; k++) h->hinge[k] /= m;
    for (int v = BEM_VAR_PHI_R; v < BEM_NVAR; v++)
        for (int k = 0; k <= 2 * order[v]; k++) c[v][k] /= m; /* the cubic terms stay 0 */
    /* The body still: position and yaw zero, pitch its mean, roll zero. */
    c[BEM_VAR_PITCH][0] = pitch / m;
    return BEM_OK;
}

static void hover_record(const void *ctx, size_t i, bem_table_record *rec)
{
    const bem_wingbeat *wb = ctx;
    (void)i;
    snprintf(rec->insect, sizeof rec->insect, "hover");
    snprintf(rec->sequence, sizeof rec->sequence, "hover");
    rec->wingbeat = 1;
    /* FORMAT.md's file units */
    rec->period_ms = wb->period * 1e3;
    rec->mass_mg = wb->mass * 1e6;
    rec->rho_kgm3 = wb->rho;
    rec->wing_length_mm = wb->length * 1e3;
    for (int k = 0; k < 3; k++) rec->hinge_mm[k] = wb->hinge[k] * 1e3;
    rec->wb = wb;
}

bem_status bem_hover_build_write(const bem_hover_build_result *r, const char *comment,
                                 bem_write_fn write, void *write_ctx, bem_error *err)
{
    return bem_table_write(1, hover_record, &r->wb, comment, 1, write, write_ctx, err);
}
