/*
 * Intervals that cover (issue 12, docs/statistics.md): over many simulated
 * data sets with a known truth, the 95 % intervals of the default estimator
 * (ivqd) must contain C_Pa and C_D0 in 92-98 % of the sets, with white noise
 * and with AR(1) noise of 0.5 along the sequences. Each set is simulated,
 * its instruments computed and fitted in process (bem_simulate,
 * bem_sim_dataset, bem_fit_dataset), sets spread over the workers.
 *
 * The suite's run (no arguments) keeps the 200 sets of 2 000 wingbeats per
 * condition but a coarse engine, 40 steps and 8 elements for the simulated
 * truth and the fit alike: the intervals' coverage is a property of the
 * estimator and the noise, not of the discretisation, and the coarse engine
 * makes a set about 6 times cheaper (the suite's time limit). Why 200 sets:
 * a rate from n = 200 sets at the true 95 % has s.d. sqrt(.95 .05 / 200) =
 * 1.5 points, so the 92-98 % band is +-1.95 s.d.; an estimator that really
 * covers only 90 % (s.d. 2.1 points at n = 200) passes the lower bound with
 * probability P(z > (92 - 90) / 2.1) = 0.17, so a 5-point undercoverage of
 * either coefficient in either condition fails the test in 83 % of seed
 * choices (69 % at 100 sets, 50 % at 50: fewer sets would not mean much).
 * `--steps 100 --elements 20` is the full engine of docs/statistics.md's
 * table (94.5 / 93.5 % white).
 *
 * With arguments it is the paper-sized study of scripts/coverage_paper.sh:
 *   test_coverage [--wingbeats N] [--sequences S] [--sets K] [--seed0 A]
 *                 [--ar PHI] [--threads T] [--steps N] [--elements N]
 *                 [--no-assert]
 * prints one line per set and the summary of the condition.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/constants.h"
#include "bemfit/core/error.h"
#include "bemfit/core/parallel.h"
#include "bemfit/fit/design.h"
#include "bemfit/fit/model.h"
#include "bemfit/io/dataset.h"
#include "bemfit/io/shipped.h"
#include "bemfit/kin/wing.h"
#include "bemfit/sim/simulate.h"
#include "check.h"

typedef struct {
    double b[2], lo[2], hi[2], se[2]; /* se: clustered; C_D0 unconstrained */
    int clamped, ok;
} est;

typedef struct {
    est iv, ols;
    double phi[3];
    int estimator;
    char msg[BEM_ERROR_MSG_MAX + 16];
} set_result;

typedef struct {
    const bem_wing_shape *shape;
    long wingbeats;
    int sequences, n_t, n_e;
    double ar;
    uint64_t seed0;
    set_result *res;
} job;

static void take(const double *b, const double *lo, const double *hi, const double *se_cl,
                 const double *se_u, const int *clamped, est *e)
{
    for (int k = 0; k < 2; k++) {
        e->b[k] = b[k];
        e->lo[k] = lo[k];
        e->hi[k] = hi[k];
    }
    e->se[0] = se_cl[0];
    e->se[1] = se_u[1];
    e->clamped = clamped[1];
    e->ok = 1;
}

static void one_set(void *ctx, int worker, size_t k)
{
    (void)worker;
    const job *j = ctx;
    set_result *r = &j->res[k];
    memset(r, 0, sizeof *r);
    bem_sim_params p;
    bem_sim_params_default(&p);
    p.seed = j->seed0 + k;
    p.n_wingbeats = j->wingbeats;
    p.n_sequences = j->sequences;
    p.n_insects = (int)fmax(1.0, floor(36.0 / 854.0 * j->sequences + 0.5));
    p.noise_ar = j->ar;
    p.threads = 1;
    p.opt.n_t = j->n_t;
    p.opt.n_e = j->n_e;
    bem_error err = {0};
    bem_sim_data d;
    bem_dataset ds;
    const bem_options o = p.opt; /* the fit's engine is the truth's */
    if (bem_simulate(&p, j->shape, NULL, NULL, &d, &err) != BEM_OK) {
        snprintf(r->msg, sizeof r->msg, "simulate: %s", err.msg);
        return;
    }
    if (bem_sim_dataset(&d, &o, j->shape, &ds, &err) == BEM_OK) {
        const bem_model m = {0}; /* the default estimator */
        bem_fit f;
        if (bem_fit_dataset(&ds, &m, &f, &err) == BEM_OK) {
            take(f.beta, f.lo, f.hi, f.se_cluster, f.se_u, f.clamped, &r->iv);
            /* The OLS record's unconstrained s.e. is not kept: its bias is
             * shown over the clustered s.e. of the reported fit. */
            double se_ols[2] = {f.ols.se_cluster[0], f.ols.se_cluster[1]};
            take(f.ols.beta, f.ols.lo, f.ols.hi, se_ols, se_ols, f.ols.clamped, &r->ols);
            memcpy(r->phi, f.phi, sizeof r->phi);
            r->estimator = f.estimator;
        } else {
            snprintf(r->msg, sizeof r->msg, "fit: %s", err.msg);
        }
        bem_dataset_free(&ds);
    } else {
        snprintf(r->msg, sizeof r->msg, "dataset: %s", err.msg);
    }
    bem_sim_data_free(&d);
}

typedef struct {
    int n, cover[2], bound;
    double bias[2], se[2];
} summary;

static summary summarise(const set_result *res, int sets, int ols)
{
    const double truth[2] = {BEM_PAPER_C_PA, BEM_PAPER_C_D0};
    summary s = {0};
    for (int k = 0; k < sets; k++) {
        const est *e = ols ? &res[k].ols : &res[k].iv;
        if (!e->ok) continue;
        s.n++;
        s.bound += e->clamped;
        for (int c = 0; c < 2; c++) {
            s.cover[c] += e->lo[c] <= truth[c] && truth[c] <= e->hi[c];
            s.bias[c] += e->b[c] - truth[c];
            s.se[c] += e->se[c];
        }
    }
    for (int c = 0; c < 2 && s.n; c++) s.bias[c] /= s.n, s.se[c] /= s.n;
    return s;
}

static void print_summary(const char *what, double ar, const summary *s)
{
    printf("%s AR %.2g: %d sets, coverage C_Pa %.1f %%, C_D0 %.1f %%; mean bias C_Pa %+.5f "
           "(%+.2f s.e.), C_D0 %+.5f (%+.2f s.e.); %d at the bound\n",
           what, ar, s->n, 100.0 * s->cover[0] / s->n, 100.0 * s->cover[1] / s->n, s->bias[0],
           s->bias[0] / s->se[0], s->bias[1], s->bias[1] / s->se[1], s->bound);
}

/* Run one condition; returns the ivqd summary. */
static summary condition(const bem_wing_shape *shape, bem_workers *w, long wingbeats,
                         int sequences, const int engine[2], int sets, uint64_t seed0, double ar,
                         int verbose)
{
    set_result *res = calloc((size_t)sets, sizeof *res);
    job j = {shape, wingbeats, sequences, engine[0], engine[1], ar, seed0, res};
    bem_workers_run(w, (size_t)sets, one_set, &j);
    for (int k = 0; k < sets; k++) {
        CHECK(res[k].iv.ok, "seed %llu: %s", (unsigned long long)(seed0 + (uint64_t)k), res[k].msg);
        CHECK(!res[k].iv.ok || res[k].estimator == BEM_EST_IVQD, "seed %llu: not fitted by ivqd",
              (unsigned long long)(seed0 + (uint64_t)k));
        /* Never a missing interval: finite, ordered, and [0, upper] at the bound. */
        for (int c = 0; c < 2 && res[k].iv.ok; c++)
            CHECK(isfinite(res[k].iv.lo[c]) && res[k].iv.lo[c] <= res[k].iv.b[c] &&
                      res[k].iv.b[c] <= res[k].iv.hi[c] && res[k].iv.hi[c] > res[k].iv.lo[c],
                  "seed %llu: interval %d [%g, %g] around %g", (unsigned long long)(seed0 + (uint64_t)k),
                  c, res[k].iv.lo[c], res[k].iv.hi[c], res[k].iv.b[c]);
        if (verbose && res[k].iv.ok)
            printf("seed %llu ivqd %.6f [%.6f, %.6f] %.6f [%.6f, %.6f] bound %d phi %.3f %.3f %.3f "
                   "ols %.6f %.6f bound %d\n",
                   (unsigned long long)(seed0 + (uint64_t)k), res[k].iv.b[0], res[k].iv.lo[0],
                   res[k].iv.hi[0], res[k].iv.b[1], res[k].iv.lo[1], res[k].iv.hi[1],
                   res[k].iv.clamped, res[k].phi[0], res[k].phi[1], res[k].phi[2],
                   res[k].ols.b[0], res[k].ols.b[1], res[k].ols.clamped);
    }
    const summary s = summarise(res, sets, 0), so = summarise(res, sets, 1);
    print_summary("ivqd", ar, &s);
    print_summary("ols ", ar, &so);
    fflush(stdout);
    free(res);
    return s;
}

int main(int argc, char **argv)
{
    long wingbeats = 2000;
    int sequences = 60, sets = 200, threads = 2, assert_cov = 1, given_ar = 0;
    int engine[2] = {40, 8}; /* steps, elements */
    uint64_t seed0 = 1;
    double ar = 0.0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : "";
        if (!strcmp(a, "--no-assert")) { assert_cov = 0; continue; }
        if (!strcmp(a, "--wingbeats")) wingbeats = atol(v);
        else if (!strcmp(a, "--sequences")) sequences = atoi(v);
        else if (!strcmp(a, "--sets")) sets = atoi(v);
        else if (!strcmp(a, "--seed0")) seed0 = strtoull(v, NULL, 10);
        else if (!strcmp(a, "--ar")) ar = atof(v), given_ar = 1;
        else if (!strcmp(a, "--threads")) threads = atoi(v);
        else if (!strcmp(a, "--steps")) engine[0] = atoi(v);
        else if (!strcmp(a, "--elements")) engine[1] = atoi(v);
        else {
            fprintf(stderr, "test_coverage: unknown option %s\n", a);
            return 2;
        }
        i++;
    }
    bem_error err = {0};
    bem_wing_shape shape;
    bem_workers *w = bem_workers_new(threads, &err);
    if (!w || bem_wing_shape_default(&shape, &err) != BEM_OK) {
        fprintf(stderr, "test_coverage: %s\n", err.msg);
        return 2;
    }
    const double conditions[2] = {0.0, 0.5};
    for (int c = 0; c < 2; c++) {
        const double phi = given_ar ? ar : conditions[c];
        const summary s = condition(&shape, w, wingbeats, sequences, engine, sets, seed0, phi,
                                    !assert_cov);
        for (int k = 0; k < 2 && assert_cov; k++) {
            const double cov = (double)s.cover[k] / s.n;
            CHECK(s.n == sets && cov >= 0.92 && cov <= 0.98,
                  "AR %.2g: the 95 %% intervals of %s cover in %.1f %% of %d sets, want 92-98 %%",
                  phi, k ? "C_D0" : "C_Pa", 100.0 * cov, s.n);
        }
        if (given_ar) break;
    }
    bem_workers_free(w);
    bem_wing_shape_free(&shape);
    return check_summary("test_coverage");
}
