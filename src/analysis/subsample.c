/* Subsampling by flight sequence (subsample.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/subsample.h"
#include "bemfit/core/array.h"
#include "bemfit/core/error.h"
#include "bemfit/core/parallel.h"
#include "bemfit/core/rng.h"
#include "bemfit/fit/lsq.h"
#include "bemfit/fit/normeq.h"

const double bem_subsample_pct[BEM_SUBSAMPLE_NPCT] = {2.5, 25.0, 50.0, 75.0, 97.5};

void bem_subsample_opts_default(bem_subsample_opts *o)
{
    o->draws = BEM_SUBSAMPLE_DRAWS;
    o->fraction = BEM_SUBSAMPLE_FRACTION;
    o->seed = BEM_SUBSAMPLE_SEED;
    o->threads = 1;
}

void bem_subsample_free(bem_subsample_result *r)
{
    if (!r) return;
    free(r->draw);
    memset(r, 0, sizeof *r);
}

/* The percentiles bem_subsample_pct of v[0..n) (reordered) into pct, each
 * by linear interpolation between order statistics (Hyndman & Fan type 7,
 * the default of R and NumPy). Only the order statistics they need are
 * selected, in ascending order, each in what lies above the one before:
 * the values a sort would give, in O(n) rather than O(n log n). */
static void percentiles(double *v, size_t n, double pct[BEM_SUBSAMPLE_NPCT])
{
    size_t lo[BEM_SUBSAMPLE_NPCT], hi[BEM_SUBSAMPLE_NPCT], pos[2 * BEM_SUBSAMPLE_NPCT], m = 0;
    double h[BEM_SUBSAMPLE_NPCT], at[2 * BEM_SUBSAMPLE_NPCT];
    for (int q = 0; q < BEM_SUBSAMPLE_NPCT; q++) {
        h[q] = (double)(n - 1) * bem_subsample_pct[q] / 100.0;
        lo[q] = (size_t)floor(h[q]);
        hi[q] = lo[q] + 1 < n ? lo[q] + 1 : lo[q];
        /* bem_subsample_pct ascends, so lo and hi do: pos stays sorted */
        if (m == 0 || pos[m - 1] < lo[q]) pos[m++] = lo[q];
        if (pos[m - 1] < hi[q]) pos[m++] = hi[q];
    }
    for (size_t i = 0, base = 0; i < m; base = pos[i++] + 1)
        at[i] = bem_select_double(v + base, n - base, pos[i] - base);
    for (int q = 0; q < BEM_SUBSAMPLE_NPCT; q++) {
        size_t a = 0, b;
        while (pos[a] != lo[q]) a++;
        b = pos[a] == hi[q] ? a : a + 1;
        pct[q] = at[a] + (h[q] - (double)lo[q]) * (at[b] - at[a]);
    }
}

static bem_status check_opts(const bem_subsample_opts *o, size_t g, bem_error *err)
{
    if (o->draws < 1)
        return bem_error_set(err, BEM_ERR_RANGE, "subsample: %ld draws, expected at least 1",
                             o->draws);
    if (!(o->fraction > 0.0 && o->fraction <= 1.0))
        return bem_error_set(err, BEM_ERR_RANGE,
                             "subsample: fraction %g of the sequences, expected (0, 1]",
                             o->fraction);
    if (o->threads < 1 || o->threads > BEM_MAX_THREADS)
        return bem_error_set(err, BEM_ERR_RANGE, "subsample: %d threads, expected 1..%d",
                             o->threads, BEM_MAX_THREADS);
    if (g > UINT32_MAX)
        return bem_error_set(err, BEM_ERR_RANGE, "subsample: %zu sequences is too many", g);
    return BEM_OK;
}

size_t bem_subsample_k(size_t n_groups, double fraction)
{
    size_t k = (size_t)floor(fraction * (double)n_groups + 0.5);
    if (k < 1) k = 1;
    if (k > n_groups) k = n_groups;
    return k;
}

/* Draws whose subsets are drawn together and then solved on the pool while
 * the next ones are drawn, at most SETS_MAX sequence indices in all. */
enum { CHUNK_DRAWS = 256, SETS_MAX = 1 << 20 };

typedef struct {
    const bem_normeq *ne;
    const size_t *sets; /* the chunk's subsets, k each */
    size_t k, p;
    double *rec;        /* the chunk's records */
} chunk_ctx;

/* bem_work_fn: the record of draw i of a chunk (BEM_SUBSAMPLE_NREC). */
static void solve_draw(void *ctx, int worker, size_t i)
{
    (void)worker;
    const chunk_ctx *c = ctx;
    const size_t p = c->p;
    double *r = c->rec + i * BEM_SUBSAMPLE_NREC(p);
    bem_normeq_fit f;
    memset(r, 0, BEM_SUBSAMPLE_NREC(p) * sizeof *r);
    if (bem_normeq_solve(c->ne, c->sets + i * c->k, c->k, &f, NULL) != BEM_OK) return;
    r[0] = 1.0;
    r[1] = f.mse;
    for (size_t j = 0; j < p; j++) {
        r[2 + j] = f.beta[j];
        r[2 + p + j] = f.clamped[j];
    }
}

/* The subsets of draws d0..d1-1 into sets (k each, NULL: drawn, not kept),
 * continuing the shuffle of idx by gen. A partial Fisher-Yates shuffle:
 * idx[0..k) becomes a uniform k-subset whatever order the previous draw
 * left idx in, so draw d is a function of the seed and d alone. */
static void draw_sets(bem_rng *gen, size_t *idx, size_t g, size_t k, size_t d0, size_t d1,
                      size_t *sets)
{
    for (size_t d = d0; d < d1; d++) {
        for (size_t i = 0; i < k; i++) {
            const size_t j = i + bem_rng_below(gen, (uint32_t)(g - i));
            const size_t t = idx[i];
            idx[i] = idx[j];
            idx[j] = t;
        }
        if (sets) memcpy(sets + (d - d0) * k, idx, k * sizeof *idx);
    }
}

bem_status bem_subsample_draws(const bem_normeq *ne, const bem_subsample_opts *o, size_t lo,
                               size_t hi, double *rec, bem_error *err)
{
    const size_t g = ne->n_groups, p = (size_t)ne->p;
    bem_status st = check_opts(o, g, err);
    if (st != BEM_OK) return st;
    if (hi > (size_t)o->draws || lo > hi)
        return bem_error_set(err, BEM_ERR_RANGE, "subsample: draws %zu..%zu of %ld", lo, hi,
                             o->draws);
    const size_t k = bem_subsample_k(g, o->fraction);
    size_t chunk = SETS_MAX / k;
    if (chunk > CHUNK_DRAWS) chunk = CHUNK_DRAWS;
    if (chunk < 1) chunk = 1;
    size_t *idx = malloc(g * sizeof *idx), *sets = malloc(2 * chunk * k * sizeof *sets);
    if (!idx || !sets) {
        BEM_FREE(idx, sets);
        return bem_error_set(err, BEM_ERR_NOMEM, "subsample: out of memory");
    }
    bem_workers *pool = bem_workers_new(o->threads, err); /* threads checked: only NOMEM */
    if (!pool) {
        BEM_FREE(idx, sets);
        return BEM_ERR_NOMEM;
    }
    for (size_t i = 0; i < g; i++) idx[i] = i;
    bem_rng gen;
    bem_rng_seed(&gen, o->seed);
    /* The draws before lo are drawn, not solved, so that a shard draws as
     * the whole run. Then each chunk is solved while the next is drawn. */
    draw_sets(&gen, idx, g, k, 0, lo, NULL);
    size_t d0 = lo, d1 = lo + chunk < hi ? lo + chunk : hi;
    draw_sets(&gen, idx, g, k, d0, d1, sets);
    for (int cur = 0; d0 < hi; cur ^= 1) {
        chunk_ctx c = {ne, sets + (size_t)cur * chunk * k, k, p,
                       rec + (d0 - lo) * BEM_SUBSAMPLE_NREC(p)};
        bem_workers_start(pool, d1 - d0, solve_draw, &c);
        const size_t n0 = d1, n1 = d1 + chunk < hi ? d1 + chunk : hi;
        draw_sets(&gen, idx, g, k, n0, n1, sets + (size_t)(cur ^ 1) * chunk * k);
        bem_workers_wait(pool);
        d0 = n0;
        d1 = n1;
    }
    bem_workers_free(pool);
    BEM_FREE(idx, sets);
    return BEM_OK;
}

bem_status bem_subsample_summarise(int n_coef, size_t n_groups, const bem_subsample_opts *o,
                                   const double *rec, bem_subsample_result *r, bem_error *err)
{
    memset(r, 0, sizeof *r);
    const size_t g = n_groups, p = (size_t)n_coef;
    bem_status st = check_opts(o, g, err);
    if (st != BEM_OK) return st;
    const size_t k = bem_subsample_k(g, o->fraction);
    const size_t R = (size_t)o->draws, nrec = BEM_SUBSAMPLE_NREC(p);
    double *col = malloc(R * sizeof *col);
    r->draw = malloc(R * p * sizeof *r->draw);
    if (!col || !r->draw) {
        free(col);
        bem_subsample_free(r);
        return bem_error_set(err, BEM_ERR_NOMEM, "subsample: out of memory for %ld draws",
                             o->draws);
    }
    r->p = n_coef;
    r->k = k;
    r->n_groups = g;
    long clamped[BEM_MAX_REG] = {0};
    double mse_sum = 0.0;
    size_t got = 0;
    for (size_t d = 0; d < R; d++) {
        const double *x = rec + d * nrec;
        if (x[0] == 0.0) {
            r->singular++;
            continue;
        }
        memcpy(r->draw + got * p, x + 2, p * sizeof *x);
        for (size_t j = 0; j < p; j++) clamped[j] += x[2 + p + j] != 0.0;
        mse_sum += x[1];
        got++;
    }
    r->draws = (long)got;
    if (got == 0) {
        free(col);
        bem_subsample_free(r);
        return bem_error_set(err, BEM_ERR_RANK,
                             "subsample: no draw of %zu of the %zu sequences determines the "
                             "coefficients; use a larger --fraction",
                             k, g);
    }
    for (size_t j = 0; j < p; j++) {
        double m = 0.0;
        for (size_t d = 0; d < got; d++) m += r->draw[d * p + j];
        r->mean[j] = m / (double)got;
        r->clamped_share[j] = (double)clamped[j] / (double)got;
    }
    for (size_t a = 0; a < p; a++)
        for (size_t b = 0; b <= a; b++) {
            double s = 0.0;
            for (size_t d = 0; d < got; d++)
                s += (r->draw[d * p + a] - r->mean[a]) * (r->draw[d * p + b] - r->mean[b]);
            s = got > 1 ? s / (double)(got - 1) : 0.0;
            r->cov[a * p + b] = r->cov[b * p + a] = s;
        }
    for (size_t j = 0; j < p; j++) {
        r->sd[j] = sqrt(r->cov[j * p + j]);
        for (size_t d = 0; d < got; d++) col[d] = r->draw[d * p + j];
        percentiles(col, got, r->pct[j]);
    }
    r->mse_mean = mse_sum / (double)got;
    free(col);
    return BEM_OK;
}

bem_status bem_subsample_run(const bem_normeq *ne, const bem_subsample_opts *o,
                             bem_subsample_result *r, bem_error *err)
{
    memset(r, 0, sizeof *r);
    bem_status st = check_opts(o, ne->n_groups, err);
    if (st != BEM_OK) return st;
    const size_t R = (size_t)o->draws;
    double *rec = malloc(R * BEM_SUBSAMPLE_NREC((size_t)ne->p) * sizeof *rec);
    if (!rec)
        return bem_error_set(err, BEM_ERR_NOMEM, "subsample: out of memory for %ld draws",
                             o->draws);
    st = bem_subsample_draws(ne, o, 0, R, rec, err);
    if (st == BEM_OK) st = bem_subsample_summarise(ne->p, ne->n_groups, o, rec, r, err);
    free(rec);
    return st;
}

bem_status bem_subsample_model(const bem_dataset *ds, const bem_model *m,
                               const bem_subsample_opts *o, bem_subsample_result *r,
                               bem_error *err)
{
    memset(r, 0, sizeof *r);
    bem_normeq ne;
    bem_status st = bem_normeq_model(ds, m, &ne, err);
    if (st == BEM_OK) st = bem_subsample_run(&ne, o, r, err);
    bem_normeq_free(&ne);
    return st;
}

bem_status bem_subsample_fit(const bem_dataset *ds, const bem_model *m,
                             const bem_subsample_opts *o, bem_fit *fit,
                             bem_subsample_result *r, bem_error *err)
{
    memset(r, 0, sizeof *r);
    bem_status st = bem_fit_dataset(ds, m, fit, err);
    return st == BEM_OK ? bem_subsample_model(ds, m, o, r, err) : st;
}
