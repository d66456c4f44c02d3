/*
 * Subsampling by flight sequence, the paper's robustness test (§2.7).
 * Ownership: every *_free releases what the matching function allocated
 * into a caller-provided struct and accepts a zeroed struct. Nothing here
 * prints; long runs report through a bem_progress_fn (io/dataset.h).
 */
#ifndef BEMFIT_ANALYSIS_SUBSAMPLE_H
#define BEMFIT_ANALYSIS_SUBSAMPLE_H

#include <stddef.h>
#include <stdint.h>
#include "bemfit/fit/design.h"
#include "bemfit/fit/model.h"
#include "bemfit/fit/normeq.h"
#include "bemfit/io/dataset.h"

#ifdef __cplusplus
extern "C" {
#endif

#define BEM_SUBSAMPLE_DRAWS 100000
#define BEM_SUBSAMPLE_FRACTION 0.10
#define BEM_SUBSAMPLE_SEED 20210103u
#define BEM_SUBSAMPLE_NPCT 5
/* Percentiles reported for every coefficient: 2.5, 25, 50, 75, 97.5. */
extern const double bem_subsample_pct[BEM_SUBSAMPLE_NPCT];

typedef struct {
    long draws;      /* R >= 1 */
    double fraction; /* of the flight sequences per draw, (0, 1] */
    uint64_t seed;   /* the draws are a function of the seed alone */
    int threads;     /* solving the draws, 1..BEM_MAX_THREADS; the result does not depend on it */
} bem_subsample_opts;

void bem_subsample_opts_default(bem_subsample_opts *o);

typedef struct {
    int p;
    long draws;         /* draws solved */
    long singular;      /* draws skipped: X^T X of the subsample singular */
    size_t k;           /* sequences per draw: round(fraction * groups), at least 1 */
    size_t n_groups;
    double mean[BEM_MAX_REG], sd[BEM_MAX_REG]; /* sd with the R - 1 divisor */
    double cov[BEM_MAX_REG * BEM_MAX_REG];     /* row-major, R - 1 divisor */
    double pct[BEM_MAX_REG][BEM_SUBSAMPLE_NPCT];
    double clamped_share[BEM_MAX_REG];         /* share of draws with the coefficient at 0 */
    double mse_mean;                           /* mean in-subsample MSE, mN^2 */
    double *draw;                              /* draws x p coefficients, row-major */
} bem_subsample_result;

/* R draws of k sequences without replacement (partial Fisher-Yates on a
 * private xoshiro256** generator seeded through splitmix64); each draw is
 * refitted from the summed normal equations with C_D0 >= 0 enforced (a
 * negative C_D0 refits without it, MODEL.md §7). BEM_ERR_RANK when no draw
 * could be solved. */
bem_status bem_subsample_run(const bem_normeq *ne, const bem_subsample_opts *o,
                             bem_subsample_result *r, bem_error *err);
void bem_subsample_free(bem_subsample_result *r);

/* Sequences per draw: round(fraction * n_groups), at least 1, at most all. */
size_t bem_subsample_k(size_t n_groups, double fraction);

/* bem_subsample_run in two steps, for a run split into shards (core/shard.h):
 * the records of draws lo..hi-1 of the run o on ne, and the result of all
 * o->draws records. Draw d is a function of o->seed and d alone (the draws
 * before lo are drawn, not solved), so the records of any split are those
 * of the whole run. A record holds BEM_SUBSAMPLE_NREC(p) numbers: 1 when
 * solved (0: singular, the rest 0), the in-subsample MSE, the p
 * coefficients and, per coefficient, 1 when it was held at 0. */
#define BEM_SUBSAMPLE_NREC(p) (2 + 2 * (p))
bem_status bem_subsample_draws(const bem_normeq *ne, const bem_subsample_opts *o, size_t lo,
                               size_t hi, double *rec, bem_error *err);
bem_status bem_subsample_summarise(int n_coef, size_t n_groups, const bem_subsample_opts *o,
                                   const double *rec, bem_subsample_result *r, bem_error *err);

/* The subsampling of the base model m on ds: its per-sequence normal
 * equations (normeq.h) through bem_subsample_run. *r is to be freed with
 * bem_subsample_free, also after an error. */
bem_status bem_subsample_model(const bem_dataset *ds, const bem_model *m,
                               const bem_subsample_opts *o, bem_subsample_result *r,
                               bem_error *err);

/* The fit of the base model m on ds (bem_fit_dataset) and its subsampling
 * (bem_subsample_model): the coefficients with their spread that subsample,
 * ablate, the report and the single-wingbeat analyses start from. */
bem_status bem_subsample_fit(const bem_dataset *ds, const bem_model *m,
                             const bem_subsample_opts *o, bem_fit *fit,
                             bem_subsample_result *r, bem_error *err);

#ifdef __cplusplus
}
#endif
#endif
