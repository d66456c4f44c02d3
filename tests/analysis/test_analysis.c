/*
 * The analyses of analysis.h on synthetic data with a known truth (synth.h):
 * per-sequence normal equations, subsampling, chord scan, ablations, hover
 * histories with bands, spanwise distributions, polars and convergence.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bemfit/analysis/ablate.h"
#include "bemfit/analysis/chordscan.h"
#include "bemfit/analysis/convergence.h"
#include "bemfit/analysis/hover.h"
#include "bemfit/analysis/describe.h"
#include "bemfit/analysis/polar.h"
#include "bemfit/analysis/subsample.h"
#include "bemfit/core/error.h"
#include "bemfit/engine/blade.h"
#include "bemfit/fit/lsq.h"
#include "bemfit/fit/model.h"
#include "bemfit/fit/normeq.h"
#include "bemfit/io/dataset.h"
#include "bemfit/io/shipped.h"
#include "bemfit/io/wbset.h"
#include "bemfit/kin/wing.h"
#include "bemfit/kin/wingbeat.h"
#include "bemfit/plot/plot.h"
#include "../check.h"
#include "synth.h"

typedef struct {
    bem_dataset ds;
    bem_wingbeat_set set;
    bem_wing_shape shape;
    bem_options opt;
} data;

static char dir[] = "/tmp/bemfit-analysis-XXXXXX";

static int load(const char *name, const synth_opts *so, data *d)
{
    char path[256];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if (!synth_write(path, so)) return 0;
    bem_error err = {0};
    bem_options_default(&d->opt);
    if (bem_wing_shape_default(&d->shape, &err) != BEM_OK) return 0;
    bem_engine *e = bem_engine_new(&d->opt, &d->shape, &err);
    const int ok = e && bem_dataset_load(path, e, NULL, NULL, NULL, NULL, &d->ds, &err) == BEM_OK &&
                   bem_wingbeat_set_load(path, NULL, NULL, &d->set, &err) == BEM_OK &&
                   d->set.n == d->ds.n;
    bem_engine_free(e);
    unlink(path);
    if (!ok) fprintf(stderr, "load %s: %s\n", name, err.msg);
    return ok;
}

static void unload(data *d)
{
    bem_dataset_free(&d->ds);
    bem_wingbeat_set_free(&d->set);
    bem_wing_shape_free(&d->shape);
}

/* Summed per-sequence normal equations reproduce the QR fit of model.c. */
static void test_normeq(const data *d)
{
    const bem_model specs[3] = {{0}, {.no_drag_offset = 1}, {.no_drag_offset = 1, .no_added_mass = 1}};
    for (int k = 0; k < 3; k++) {
        bem_error err = {0};
        bem_fit m;
        bem_normeq ne;
        bem_normeq_fit f;
        CHECK(bem_fit_dataset(&d->ds, &specs[k], &m, &err) == BEM_OK, "fit: %s", err.msg);
        CHECK(bem_normeq_model(&d->ds, &specs[k], &ne, &err) == BEM_OK, "normeq: %s", err.msg);
        CHECK(ne.n_groups == d->ds.n_seq, "one block per sequence");
        CHECK(bem_normeq_solve(&ne, NULL, 0, &f, &err) == BEM_OK, "solve: %s", err.msg);
        CHECK_CLOSE(f.beta[0], m.c_pa, 1e-10, 0, "normal equations C_Pa");
        if (!specs[k].no_drag_offset) CHECK_CLOSE(f.beta[1], m.c_d0, 1e-10, 1e-12, "normal equations C_D0");
        CHECK_CLOSE(f.mse, m.mse, 1e-8, 0, "normal equations MSE");
        CHECK(f.n_obs == 3 * d->ds.n, "3N rows");
        bem_normeq_free(&ne);
    }
    /* The generic builder from a bem_fit_problem gives the same blocks. */
    const size_t n = d->ds.n;
    double *x = malloc(6 * n * sizeof *x), *y = malloc(3 * n * sizeof *y);
    for (size_t i = 0; i < n; i++)
        for (int a = 0; a < 3; a++) {
            const bem_sums *s = &d->ds.sums[i];
            x[(3 * i + (size_t)a) * 2] = s->pa[0][a] + s->pa[1][a];
            x[(3 * i + (size_t)a) * 2 + 1] = s->d0[0][a] + s->d0[1][a];
            y[3 * i + (size_t)a] = s->fmeas[a] - s->am[0][a] - s->am[1][a];
        }
    const int nonneg[2] = {0, 1};
    bem_fit_problem pb = {n, 2, x, y, d->ds.seq_id, d->ds.n_seq, nonneg, NULL};
    bem_normeq a, b;
    bem_error err = {0};
    const bem_model full = {0};
    CHECK(bem_normeq_build(&pb, &a, &err) == BEM_OK, "build: %s", err.msg);
    CHECK(bem_normeq_model(&d->ds, &full, &b, &err) == BEM_OK, "model: %s", err.msg);
    double maxd = 0.0;
    for (size_t i = 0; i < 4 * d->ds.n_seq; i++) maxd = fmax(maxd, fabs(a.xtx[i] - b.xtx[i]));
    CHECK(maxd < 1e-12, "bem_normeq_build and bem_normeq_model agree (%g)", maxd);
    bem_normeq_free(&a);
    bem_normeq_free(&b);
    free(x);
    free(y);
}

static void test_subsample(const data *d)
{
    bem_error err = {0};
    const bem_model full = {0};
    bem_fit m;
    bem_normeq ne;
    bem_fit_dataset(&d->ds, &full, &m, &err);
    bem_normeq_model(&d->ds, &full, &ne, &err);
    bem_subsample_opts o;
    bem_subsample_opts_default(&o);
    o.draws = 20000;

    /* The whole data set in every draw: the all-data fit, no spread. */
    bem_subsample_result r;
    o.fraction = 1.0;
    CHECK(bem_subsample_run(&ne, &o, &r, &err) == BEM_OK, "subsample: %s", err.msg);
    CHECK_CLOSE(r.mean[0], m.c_pa, 1e-10, 0, "fraction 1: mean C_Pa");
    CHECK_CLOSE(r.mean[1], m.c_d0, 1e-9, 1e-12, "fraction 1: mean C_D0");
    CHECK(r.sd[0] < 1e-9 * m.c_pa, "fraction 1: no spread (%g)", r.sd[0]);
    bem_subsample_free(&r);

    /* Means converge to the all-data estimate as the fraction grows, and
     * the s.d. falls as 1/sqrt(fraction) times the finite-population
     * factor sqrt(1 - fraction) of drawing without replacement. */
    const double frac[4] = {0.1, 0.2, 0.3, 0.5};
    double sd[4], bias[4];
    for (int k = 0; k < 4; k++) {
        o.fraction = frac[k];
        CHECK(bem_subsample_run(&ne, &o, &r, &err) == BEM_OK, "subsample: %s", err.msg);
        sd[k] = r.sd[0];
        bias[k] = fabs(r.mean[0] - m.c_pa);
        CHECK(bias[k] < 0.1 * sd[k] + 1e-3 * m.c_pa, "fraction %g: mean C_Pa %.5f near the all-data %.5f (sd %.5f)",
              frac[k], r.mean[0], m.c_pa, sd[k]);
        CHECK(r.pct[0][0] < m.c_pa && m.c_pa < r.pct[0][4], "all-data C_Pa inside the 95 %% range");
        CHECK(r.draws + r.singular == o.draws, "every draw accounted for");
        bem_subsample_free(&r);
    }
    /* The corrected estimator is a ratio, not linear in the blocks: a
     * subset's mean may sit off the all-data fit by a small fraction of its
     * spread, never more. */
    CHECK(bias[3] < 0.05 * sd[3] + 1e-5 * m.c_pa, "bias at the largest fraction %g, s.d. %g",
          bias[3], sd[3]);
    for (int k = 1; k < 4; k++) {
        const double got = sd[0] / sd[k];
        const double naive = sqrt(frac[k] / frac[0]);
        const double fpc = sqrt(frac[k] / frac[0] * (1 - frac[0]) / (1 - frac[k]));
        printf("subsample: s.d. ratio %.3f for fractions %g/%g (1/sqrt %.3f, with FPC %.3f)\n", got,
               frac[0], frac[k], naive, fpc);
        CHECK(got > 0.8 * naive && got < 1.25 * fpc,
              "s.d. ratio %.3f for fractions %g/%g: 1/sqrt gives %.3f, with the finite-population "
              "factor %.3f", got, frac[0], frac[k], naive, fpc);
    }

    /* Determinism: a seed gives the same draws; another seed other draws. */
    bem_subsample_result r1, r2, r3;
    o.fraction = 0.1;
    o.draws = 500;
    bem_subsample_run(&ne, &o, &r1, &err);
    bem_subsample_run(&ne, &o, &r2, &err);
    o.seed++;
    bem_subsample_run(&ne, &o, &r3, &err);
    CHECK(memcmp(r1.draw, r2.draw, 500 * 2 * sizeof *r1.draw) == 0, "same seed, same draws");
    CHECK(memcmp(r1.draw, r3.draw, 500 * 2 * sizeof *r1.draw) != 0, "other seed, other draws");
    bem_subsample_free(&r2);
    bem_subsample_free(&r3);

    /* The draws are solved in chunks on a pool while the next are drawn:
     * their records do not depend on the thread count, and a shard's are the
     * whole run's (700 draws: several chunks, the last one short). */
    o.seed--;
    o.draws = 700;
    const size_t nrec = BEM_SUBSAMPLE_NREC(2);
    double *one = calloc(700 * nrec, sizeof *one), *three = calloc(700 * nrec, sizeof *three);
    CHECK(one && three, "out of memory");
    if (one && three) {
        CHECK(bem_subsample_draws(&ne, &o, 0, 700, one, &err) == BEM_OK, "%s", err.msg);
        o.threads = 3;
        CHECK(bem_subsample_draws(&ne, &o, 0, 700, three, &err) == BEM_OK, "%s", err.msg);
        CHECK(memcmp(one, three, 700 * nrec * sizeof *one) == 0, "records on 1 and 3 threads");
        CHECK(bem_subsample_draws(&ne, &o, 300, 611, three, &err) == BEM_OK, "%s", err.msg);
        CHECK(memcmp(one + 300 * nrec, three, 311 * nrec * sizeof *one) == 0,
              "draws 300..610 on 3 threads are the whole run's");
        CHECK(bem_subsample_summarise(2, ne.n_groups, &o, one, &r, &err) == BEM_OK, "%s", err.msg);
        CHECK(memcmp(r.draw, r1.draw, 500 * 2 * sizeof *r.draw) == 0,
              "bem_subsample_run's draws are the records'");
        bem_subsample_free(&r);
        o.threads = 0;
        CHECK(bem_subsample_draws(&ne, &o, 0, 700, one, &err) == BEM_ERR_RANGE, "0 threads rejected");
        o.threads = 1;
    }
    free(one);
    free(three);
    bem_subsample_free(&r1);

    /* Bad options are errors, not crashes. */
    o.fraction = 0.0;
    CHECK(bem_subsample_run(&ne, &o, &r, &err) == BEM_ERR_RANGE, "fraction 0 rejected");
    o.fraction = 0.1;
    o.draws = 0;
    CHECK(bem_subsample_run(&ne, &o, &r, &err) == BEM_ERR_RANGE, "0 draws rejected");
    bem_normeq_free(&ne);
}

static void same_fit(double f, const char *how, double c_pa, double c_d0, double mse,
                     const bem_normeq_fit *r, double tol)
{
    char what[96];
    snprintf(what, sizeof what, "f = %.3f, %s: C_Pa", f, how);
    CHECK_CLOSE(c_pa, r->beta[0], tol, 0, what);
    snprintf(what, sizeof what, "f = %.3f, %s: C_D0", f, how);
    CHECK_CLOSE(c_d0, r->beta[1], tol, 1e-13, what);
    snprintf(what, sizeof what, "f = %.3f, %s: MSE", f, how);
    CHECK_CLOSE(mse, r->mse, tol, 0, what);
}

/* The scan's fits at chord point f against the same fits of the engine's own
 * sums with the reference point there (bem_engine_sums at f_q = f), through
 * the same normal-equation solver: the flow is affine in f, so only rounding
 * separates them. Returns the constrained MSE of the engine's fit. */
/* The engine's sums of d's wingbeats with the reference point at f (the
 * caller frees them), or NULL after a failed check. */
static bem_sums *sums_at(const data *d, const bem_options *opt, double f)
{
    bem_options o = *opt;
    o.f_q = f;
    bem_error err = {0};
    bem_engine *e = bem_engine_new(&o, &d->shape, &err);
    bem_sums *s = malloc(d->ds.n * sizeof *s);
    if (!e || !s || bem_engine_sums_batch(e, d->ds.n, d->set.wb, s, NULL, &err) != BEM_OK) {
        CHECK(0, "engine sums at f = %.3f: %s", f, err.msg);
        free(s);
        s = NULL;
    }
    bem_engine_free(e);
    return s;
}

static double scan_vs_engine(const data *d, const bem_options *opt, const bem_chord_point *p,
                             double tol)
{
    bem_error err = {0};
    bem_sums *s = sums_at(d, opt, p->f);
    double mse_c = NAN;
    if (!s) return mse_c;
    bem_dataset at = d->ds;
    at.sums = s;
    /* The scan minimises the MSE: least squares, the paper's estimator. */
    const bem_model full = {.estimator = BEM_EST_OLS};
    bem_normeq ne;
    bem_normeq_fit r;
    if (bem_normeq_model(&at, &full, &ne, &err) != BEM_OK) {
        CHECK(0, "normal equations at f = %.3f: %s", p->f, err.msg);
        goto done;
    }
    CHECK(bem_normeq_solve(&ne, NULL, 0, &r, &err) == BEM_OK, "solve: %s", err.msg);
    same_fit(p->f, "C_D0 >= 0", p->c_pa_c, p->c_d0_c, p->mse_c, &r, tol);
    mse_c = r.mse;
    ne.nonneg[1] = 0;
    CHECK(bem_normeq_solve(&ne, NULL, 0, &r, &err) == BEM_OK, "solve: %s", err.msg);
    same_fit(p->f, "free", p->c_pa, p->c_d0, p->mse, &r, tol);
    bem_normeq_free(&ne);
done:
    free(s);
    return mse_c;
}

/* Every field bitwise (the struct has padding). */
static int same_point(const bem_chord_point *a, const bem_chord_point *b)
{
    const double x[] = {a->f, a->c_pa, a->c_d0, a->mse, a->c_pa_c, a->c_d0_c, a->mse_c,
                        a->c_pa_1, a->mse_1};
    const double y[] = {b->f, b->c_pa, b->c_d0, b->mse, b->c_pa_c, b->c_d0_c, b->mse_c,
                        b->c_pa_1, b->mse_1};
    return memcmp(x, y, sizeof x) == 0 && a->constrained == b->constrained;
}

/* The scan against the engine at grid points, the leading and trailing
 * edges included, and at its refined optimum, which must be a minimum of
 * the fine grid: both fine neighbours fit no better. The same scan on one
 * thread is bitwise the same, and the reference kernel (every point through
 * the plain point kinematics, both edges evaluated) agrees to rounding. */
static void test_chordscan_exact(const data *d)
{
    bem_error err = {0};
    bem_chordscan_result r2, r1;
    bem_options o = d->opt;
    o.threads = 2;
    CHECK(bem_chordscan_run(d->ds.n, d->set.wb, &o, &d->shape, BEM_CHORDSCAN_STEP, 1, NULL, NULL,
                            &r2, &err) == BEM_OK,
          "chord scan, 2 threads: %s", err.msg);
    o.threads = 1;
    CHECK(bem_chordscan_run(d->ds.n, d->set.wb, &o, &d->shape, BEM_CHORDSCAN_STEP, 1, NULL, NULL,
                            &r1, &err) == BEM_OK,
          "chord scan, 1 thread: %s", err.msg);
    int same = r1.n == r2.n && same_point(&r1.opt, &r2.opt) &&
               same_point(&r1.opt_free, &r2.opt_free) && same_point(&r1.opt_1, &r2.opt_1);
    for (size_t i = 0; same && i < r1.n; i++) same = same_point(&r1.pt[i], &r2.pt[i]);
    CHECK(same, "chord scan: 1 and 2 threads bitwise the same");
    const size_t at[] = {0, 13, 50, 88, 100};
    for (size_t k = 0; k < sizeof at / sizeof *at; k++) scan_vs_engine(d, &d->opt, &r2.pt[at[k]], 1e-11);
    const double best = scan_vs_engine(d, &d->opt, &r2.opt, 1e-11);
    for (int side = -1; side <= 1; side += 2) {
        bem_chord_point nb = r2.opt;
        nb.f = r2.opt.f + side * BEM_CHORDSCAN_TOL;
        if (nb.f < 0.0 || nb.f > 1.0) continue;
        bem_sums *s = sums_at(d, &d->opt, nb.f);
        if (!s) continue;
        bem_error e2 = {0};
        bem_fit m;
        bem_dataset ds = d->ds;
        ds.sums = s;
        const bem_model full = {.estimator = BEM_EST_OLS};
        const int fitted = bem_fit_dataset(&ds, &full, &m, &e2) == BEM_OK;
        CHECK(fitted, "fit at the optimum's neighbour: %s", e2.msg);
        if (fitted)
            CHECK(m.mse >= best * (1 - 1e-12), "optimum %.3f: its neighbour %.3f fits better "
                  "(%.12g < %.12g)", r2.opt.f, nb.f, m.mse, best);
        free(s);
    }
    bem_chordscan_free(&r1);
    bem_chordscan_free(&r2);
    /* The reference kernel on a part of the data set (it is ten times slower). */
    data part = *d;
    part.ds.n = part.set.n = d->ds.n < 300 ? d->ds.n : 300;
    o.kernel = BEM_KERNEL_REFERENCE;
    o.threads = 2;
    CHECK(bem_chordscan_run(part.ds.n, part.set.wb, &o, &d->shape, 0.05, 1, NULL, NULL, &r1, &err) ==
              BEM_OK,
          "chord scan, reference kernel: %s", err.msg);
    o.kernel = BEM_KERNEL_FAST;
    CHECK(bem_chordscan_run(part.ds.n, part.set.wb, &o, &d->shape, 0.05, 1, NULL, NULL, &r2, &err) ==
              BEM_OK,
          "chord scan, fast kernel: %s", err.msg);
    for (size_t i = 0; i < r1.n; i++) {
        CHECK_CLOSE(r1.pt[i].c_pa_c, r2.pt[i].c_pa_c, 1e-11, 0, "reference kernel: C_Pa");
        CHECK_CLOSE(r1.pt[i].mse_c, r2.pt[i].mse_c, 1e-11, 0, "reference kernel: MSE");
    }
    CHECK(r1.opt.f == r2.opt.f, "reference kernel: the same optimum (%.3f, %.3f)", r1.opt.f,
          r2.opt.f);
    scan_vs_engine(&part, &o, &r2.pt[7], 1e-11);
    bem_chordscan_free(&r1);
    bem_chordscan_free(&r2);
    /* The refinement finds the minimum of the whole fine grid: a scan at the
     * fine spacing itself (1001 points, no refinement) has the same optima. */
    CHECK(bem_chordscan_run(part.ds.n, part.set.wb, &o, &d->shape, BEM_CHORDSCAN_STEP, 1, NULL, NULL,
                            &r1, &err) == BEM_OK &&
              bem_chordscan_run(part.ds.n, part.set.wb, &o, &d->shape, BEM_CHORDSCAN_TOL, 1, NULL,
                                NULL, &r2, &err) == BEM_OK,
          "chord scans at 1 %% and 0.1 %%: %s", err.msg);
    CHECK(r2.n == 1001, "the fine grid has 1001 points");
    CHECK(fabs(r1.opt.f - r2.opt.f) < 1e-12 && fabs(r1.opt_free.f - r2.opt_free.f) < 1e-12 &&
              fabs(r1.opt_1.f - r2.opt_1.f) < 1e-12,
          "refined optima %.3f %.3f %.3f, fine-grid optima %.3f %.3f %.3f", r1.opt.f,
          r1.opt_free.f, r1.opt_1.f, r2.opt.f, r2.opt_free.f, r2.opt_1.f);
    CHECK_CLOSE(r1.opt.mse_c, r2.opt.mse_c, 1e-12, 0, "refined optimum's MSE");
    CHECK(r1.tol == BEM_CHORDSCAN_TOL, "refined to %g", r1.tol);
    bem_chordscan_free(&r2);
    /* A wingbeat whose flow overflows is an error that names it, not NaN in the scan. */
    bem_wingbeat bad[3] = {d->set.wb[0], d->set.wb[1], d->set.wb[2]};
    bad[1].length = 1e160;
    bem_chordscan_result r3;
    CHECK(bem_chordscan_run(3, bad, &o, &d->shape, BEM_CHORDSCAN_STEP, 1, NULL, NULL, &r3, &err) ==
              BEM_ERR_NUMERIC &&
              strstr(err.msg, "wingbeat 2") != NULL,
          "overflowing wingbeat: %s", err.msg);
    /* Without refining: the same grid, bitwise, and each optimum its best point. */
    CHECK(bem_chordscan_run(part.ds.n, part.set.wb, &o, &d->shape, BEM_CHORDSCAN_STEP, 0, NULL,
                            NULL, &r2, &err) == BEM_OK,
          "chord scan without refining: %s", err.msg);
    same = r1.n == r2.n && r2.tol == r2.step;
    for (size_t i = 0; same && i < r1.n; i++) same = same_point(&r1.pt[i], &r2.pt[i]);
    CHECK(same, "the grid does not depend on the refinement");
    for (size_t i = 0; i < r2.n; i++)
        CHECK(r2.opt.mse_c <= r2.pt[i].mse_c && r2.opt_free.mse <= r2.pt[i].mse &&
                  r2.opt_1.mse_1 <= r2.pt[i].mse_1,
              "unrefined optima are the best grid points (point %zu)", i);
    CHECK(same_point(&r2.opt, &r2.pt[(size_t)floor(r2.opt.f / r2.step + 0.5)]),
          "unrefined optimum is a grid point");
    bem_chordscan_free(&r1);
    bem_chordscan_free(&r2);
}

/* The scan finds the reference point of the truth, and its sums at the
 * default point agree with the engine's. */
static void test_chordscan(double truth, double c_d0, int sequences)
{
    synth_opts so;
    synth_defaults(&so);
    so.chord = truth;
    so.c_d0 = c_d0;
    so.sequences = sequences;
    so.seed = 7 + (uint64_t)(truth * 100);
    /* Little noise: the test is of the scan, not of the estimator's spread. */
    so.noise_wb = 0.01;
    so.noise_seq = 0.005;
    data d;
    if (!load("scan.csv", &so, &d)) {
        CHECK(0, "synthetic data for the chord scan");
        return;
    }
    bem_error err = {0};
    bem_chordscan_result r;
    CHECK(bem_chordscan_run(d.ds.n, d.set.wb, &d.opt, &d.shape, BEM_CHORDSCAN_STEP, 1, NULL, NULL, &r,
                            &err) == BEM_OK,
          "chord scan: %s", err.msg);
    CHECK(r.n == 101, "101 points");
    printf("chord scan: truth %.2f, optimum %.3f (C_D0 >= 0), %.3f (free), C_Pa %.4f\n", truth,
           r.opt.f, r.opt_free.f, r.opt.c_pa_c);
    CHECK(fabs(r.opt.f - truth) <= 0.01, "truth %.2f: constrained optimum at %.4f", truth, r.opt.f);
    CHECK(fabs(r.opt_free.f - truth) <= 0.01, "truth %.2f: free optimum at %.4f", truth, r.opt_free.f);
    CHECK(fabs(r.opt.c_pa_c - so.c_pa) < 0.05 * so.c_pa, "C_Pa at the optimum %.4f, truth %.2f",
          r.opt.c_pa_c, so.c_pa);
    /* The grid point at the engine's default reference point is the fit of
     * the data set, which was computed there, by least squares. */
    const bem_model full = {.estimator = BEM_EST_OLS};
    bem_fit m;
    bem_fit_dataset(&d.ds, &full, &m, &err);
    const bem_chord_point *p = &r.pt[75];
    CHECK_CLOSE(p->f, 0.75, 1e-15, 0, "grid point 75");
    CHECK_CLOSE(p->c_pa_c, m.c_pa, 1e-9, 0, "scan at 75 % = fit: C_Pa");
    CHECK_CLOSE(p->c_d0_c, m.c_d0, 1e-8, 1e-12, "scan at 75 % = fit: C_D0");
    CHECK_CLOSE(p->mse_c, m.mse, 1e-8, 0, "scan at 75 % = fit: MSE");
    CHECK(r.opt.mse_c <= p->mse_c, "the optimum is no worse than the default point");
    for (size_t i = 0; i < r.n; i++) {
        CHECK(r.pt[i].mse_c >= r.pt[i].mse - 1e-12, "the constraint cannot lower the MSE");
        CHECK(r.pt[i].mse_1 >= r.pt[i].mse - 1e-12, "dropping C_D0 cannot lower the MSE");
        if (!r.pt[i].constrained) CHECK(r.pt[i].c_d0 >= 0, "unconstrained points have C_D0 >= 0");
    }
    test_chordscan_exact(&d);
    bem_chordscan_free(&r);
    CHECK(bem_chordscan_run(d.ds.n, NULL, &d.opt, &d.shape, 0.01, 1, NULL, NULL, &r, &err) ==
              BEM_ERR_FORMAT,
          "no kinematics: a clear error");
    unload(&d);
}

static void progress_count(void *ctx, size_t done) { *(size_t *)ctx = done; }

static void test_ablation(const data *d)
{
    bem_error err = {0};
    bem_ablation_opts o = {d->opt, &d->shape, {2000, 0.2, 3, 1}, 0.75, BEM_EST_IVQD};
    bem_ablation_row rows[BEM_ABL_COUNT];
    size_t done = 0;
    CHECK(bem_ablation_run(&d->ds, d->set.wb, &o, progress_count, &done, rows, &err) == BEM_OK,
          "ablation: %s", err.msg);
    const double full = rows[BEM_ABL_FULL].mse;
    printf("ablation: MSE x %.2f flat plate, x %.2f no body motion, x %.2f no drag offset\n",
           rows[BEM_ABL_FLAT_PLATE].mse / full, rows[BEM_ABL_NO_BODY].mse / full,
           rows[BEM_ABL_NO_D0].mse / full);
    for (int k = 0; k < BEM_ABL_COUNT; k++) {
        CHECK(rows[k].available, "%s available", bem_ablation_name((bem_ablation)k));
        CHECK(isfinite(rows[k].sd_pa) && rows[k].sd_pa > 0, "%s: subsample s.d.",
              bem_ablation_name((bem_ablation)k));
    }
    /* The directions of the paper's table 1, on data whose truth is the
     * full model: every ablation fits worse, the kinematic ones much worse. */
    CHECK(rows[BEM_ABL_NO_D0].mse >= full, "no drag offset: MSE up");
    CHECK(rows[BEM_ABL_NO_D0_AM].mse > rows[BEM_ABL_NO_D0].mse, "no added mass: MSE up further");
    CHECK(rows[BEM_ABL_FLAT_PLATE].mse > 1.2 * full, "flat plate raises the MSE substantially "
          "(%.3g vs %.3g)", rows[BEM_ABL_FLAT_PLATE].mse, full);
    CHECK(rows[BEM_ABL_NO_BODY].mse > 1.5 * full, "no body motion raises the MSE substantially "
          "(%.3g vs %.3g)", rows[BEM_ABL_NO_BODY].mse, full);
    CHECK(rows[BEM_ABL_CHORD_OPT].f_q == 0.75 && rows[BEM_ABL_CHORD_OPT].n_param == 3,
          "chord row: the given optimum, three parameters");
    CHECK(rows[BEM_ABL_NO_D0].n_param == 1 && rows[BEM_ABL_FULL].n_param == 2, "parameter counts");
    CHECK(fabs(rows[BEM_ABL_FLAT_PLATE].mse_change_pct - 100 * (rows[BEM_ABL_FLAT_PLATE].mse / full - 1)) < 1e-9,
          "%% change from the full model");
    CHECK(done == 3 * d->ds.n, "progress over the three recomputations (%zu)", done);
    /* The draws kept for fig. S3 are those the s.d. came from: their sample
     * s.d. (R - 1 divisor) is the row's, and C_D0 is absent where dropped. */
    for (int k = 0; k < BEM_ABL_COUNT; k++) {
        const bem_ablation_row *r = &rows[k];
        double m = 0.0, ss = 0.0;
        for (long i = 0; i < r->n_draw; i++) m += r->draw[2 * i] / (double)r->n_draw;
        for (long i = 0; i < r->n_draw; i++) ss += (r->draw[2 * i] - m) * (r->draw[2 * i] - m);
        const double sd = r->n_draw > 1 ? sqrt(ss / (double)(r->n_draw - 1)) : (double)NAN;
        CHECK(r->n_draw > 1000 && fabs(sd - r->sd_pa) < 1e-9 * r->sd_pa,
              "%s: %ld draws kept, s.d. %.6g = %.6g", bem_ablation_name((bem_ablation)k), r->n_draw,
              sd, r->sd_pa);
        CHECK((k == BEM_ABL_NO_D0 || k == BEM_ABL_NO_D0_AM) == (r->n_draw > 0 && isnan(r->draw[1])),
              "%s: C_D0 draws present exactly where it is fitted", bem_ablation_name((bem_ablation)k));
    }
    bem_ablation_free(rows);
    /* A sums table: the kinematic rows are unavailable, the rest computed. */
    CHECK(bem_ablation_run(&d->ds, NULL, &o, NULL, NULL, rows, &err) == BEM_OK, "sums-only ablation");
    CHECK(rows[BEM_ABL_NO_D0].available && !rows[BEM_ABL_FLAT_PLATE].available &&
              !rows[BEM_ABL_CHORD_OPT].available && rows[BEM_ABL_FLAT_PLATE].n_draw == 0,
          "kinematic rows unavailable without kinematics");
    bem_ablation_free(rows);
}

static void test_hover(void)
{
    bem_error err = {0};
    bem_wingbeat_set h;
    bem_wing_shape shape;
    bem_options o;
    bem_options_default(&o);
    CHECK(bem_wingbeat_set_hover(&h, &err) == BEM_OK, "hover: %s", err.msg);
    bem_wing_shape_default(&shape, &err);
    bem_engine *e = bem_engine_new(&o, &shape, &err);
    const double cpa = 2.7, cd0 = 0.15, cov[4] = {0.04 * 0.04, 0.0, 0.0, 0.07 * 0.07};
    bem_hover_step st[BEM_DEFAULT_STEPS];
    bem_history_step ref[BEM_DEFAULT_STEPS], lab[BEM_DEFAULT_STEPS];
    bem_hover_summary sum;
    CHECK(bem_hover_run(e, &h.wb[0], cpa, cd0, cov, st, &sum, &err) == BEM_OK, "hover run: %s", err.msg);
    bem_engine_history(e, &h.wb[0], cpa, cd0, 1, ref, NULL, &err);
    bem_engine_history(e, &h.wb[0], cpa, cd0, 0, lab, NULL, &err);
    double worst = 0.0, band_ok = 1;
    for (int t = 0; t < BEM_DEFAULT_STEPS; t++) {
        for (int c = 0; c < 3; c++) {
            double l = 0, dr = 0, a = 0;
            for (int w = 0; w < 2; w++) {
                l += ref[t].lift[w][c];
                dr += ref[t].drag[w][c];
                a += ref[t].am[w][c];
            }
            worst = fmax(worst, fabs(st[t].f[BEM_PART_LIFT][c] - l) + fabs(st[t].f[BEM_PART_DRAG][c] - dr) +
                                    fabs(st[t].f[BEM_PART_AM][c] - a) +
                                    fabs(st[t].f[BEM_PART_TOTAL][c] - ref[t].total[c]));
            /* lift is C_Pa l_P: its s.d. is |l_P| s.d.(C_Pa). */
            band_ok = band_ok && fabs(st[t].sd[BEM_PART_LIFT][c] - fabs(l) / cpa * 0.04) < 1e-12 + 1e-9 * fabs(l);
        }
        worst = fmax(worst, fabs(st[t].f[BEM_PART_TOTAL][BEM_COMP_VERT] - lab[t].total[2]));
        CHECK(st[t].sd[BEM_PART_AM][0] == 0.0, "added mass has no coefficient uncertainty");
    }
    CHECK(worst < 1e-9, "hover history = engine history at the coefficients (%g)", worst);
    CHECK(band_ok, "lift band = |l_P| s.d.(C_Pa)");
    CHECK_CLOSE(sum.share[0] + sum.share[1] + sum.share[2], 1.0, 1e-12, 0, "shares add to one");
    CHECK(sum.below45 > 0 && sum.below45 < 1, "share below 45 deg");

    /* Each wing alone (fig. 10): the two add up to both wings, and for a
     * mirror-symmetric wingbeat (left series = right, no yaw, roll or
     * sideways motion) the left wing mirrors the right: x_b and z_b equal,
     * y_b opposite, while y_b of one wing is far from zero. */
    double add = 0.0;
    for (int t = 0; t < BEM_DEFAULT_STEPS; t++)
        for (int p = 0; p < BEM_NPART; p++)
            for (int c = 0; c < 3; c++)
                add = fmax(add, fabs(st[t].wing[0][p][c] + st[t].wing[1][p][c] - st[t].f[p][c]));
    CHECK(add < 1e-12, "the wings add up to both (%g)", add);
    bem_wingbeat sym = h.wb[0];
    static const double zero[4] = {0};
    static const bem_var pair[4][2] = {{BEM_VAR_PHI_R, BEM_VAR_PHI_L}, {BEM_VAR_THETA_R, BEM_VAR_THETA_L},
                                       {BEM_VAR_OMEGA0_R, BEM_VAR_OMEGA0_L}, {BEM_VAR_OMEGAR_R, BEM_VAR_OMEGAR_L}};
    for (int k = 0; k < 4; k++) sym.q[pair[k][1]] = sym.q[pair[k][0]];
    static const bem_var flat[3] = {BEM_VAR_Y, BEM_VAR_YAW, BEM_VAR_ROLL};
    for (int k = 0; k < 3; k++) sym.q[flat[k]] = (bem_series){0, zero};
    bem_hover_step ss[BEM_DEFAULT_STEPS];
    bem_hover_summary ssum;
    CHECK(bem_hover_run(e, &sym, cpa, cd0, cov, ss, &ssum, &err) == BEM_OK, "symmetric hover: %s", err.msg);
    double mirror = 0.0, side = 0.0, both = 0.0;
    for (int t = 0; t < BEM_DEFAULT_STEPS; t++) {
        double (*r)[3] = ss[t].wing[0], (*l)[3] = ss[t].wing[1];
        for (int p = 0; p < BEM_NPART; p++)
            mirror = fmax(mirror, fabs(r[p][0] - l[p][0]) + fabs(r[p][1] + l[p][1]) + fabs(r[p][2] - l[p][2]));
        side = fmax(side, fabs(r[BEM_PART_TOTAL][1]));
        both = fmax(both, fabs(ss[t].f[BEM_PART_TOTAL][BEM_COMP_YB]));
    }
    CHECK(mirror < 1e-9 * side, "left wing = mirrored right wing (%g mN)", mirror);
    CHECK(side > 0.1 && both < 1e-9 * side, "y_b of one wing %.3f mN, of both %.2g mN", side, both);

    /* The alpha distribution pooled over wingbeats (fig. 12b) adds each
     * wingbeat's: two copies of the hovering wingbeat and the symmetric
     * one give the sum of their histograms, and the summary of the pool of
     * two copies is that of one. */
    const bem_wingbeat two[3] = {h.wb[0], h.wb[0], sym};
    bem_alpha_hist pool;
    CHECK(bem_alpha_hist_set(e, 3, two, cpa, cd0, &pool, &err) == BEM_OK, "alpha pool: %s", err.msg);
    double dw = fabs(pool.total - 2 * sum.hist.total - ssum.hist.total);
    for (int b = 0; b < BEM_ALPHA_BINS; b++)
        dw = fmax(dw, fabs(pool.weight[b] - 2 * sum.hist.weight[b] - ssum.hist.weight[b]));
    CHECK(dw < 1e-9 * pool.total, "pooled alpha histogram = sum of the wingbeats' (%g)", dw);
    CHECK(bem_alpha_hist_set(e, 2, two, cpa, cd0, &pool, &err) == BEM_OK, "alpha pool of two");
    double b45;
    int mode;
    bem_alpha_hist_summary(&pool, &b45, &mode);
    CHECK(fabs(b45 - sum.below45) < 1e-12 && mode == sum.mode_alpha, "two copies: the share below 45 deg and the mode of one");

    /* Fig. 5: three copies of one wingbeat put 3 counts (or a multiple, two
     * steps per phase bin) in the cell of each of its steps, and nothing
     * anywhere else. */
    const bem_wingbeat three[3] = {h.wb[0], h.wb[0], h.wb[0]};
    bem_kin_density kd;
    CHECK(bem_kin_density_run(e, 3, three, &h.wb[0], 1.0, 0.0, NULL, &kd, &err) == BEM_OK, "density: %s", err.msg);
    int in_cell = 1, multiple = 1;
    double counted = 0.0, inside = 0.0;
    for (int q = 0; q < BEM_NDENS; q++) {
        const double w = (kd.hi[q] - kd.lo[q]) / BEM_DENS_VALUE_BINS;
        for (int t = 0; t < kd.n_t; t++) {
            const int j = (int)floor((kd.ref[q * kd.n_t + t] - kd.lo[q]) / w);
            if (j < 0 || j >= BEM_DENS_VALUE_BINS) continue;
            inside += 3.0;
            in_cell = in_cell && kd.count[q][j][t * BEM_DENS_PHASE_BINS / kd.n_t] >= 3.0;
        }
        for (int j = 0; j < BEM_DENS_VALUE_BINS; j++)
            for (int i = 0; i < BEM_DENS_PHASE_BINS; i++) {
                counted += kd.count[q][j][i];
                multiple = multiple && fmod(kd.count[q][j][i], 3.0) == 0.0;
            }
    }
    CHECK(in_cell && multiple && counted == inside, "density of three copies: %g counted, %g in range",
          counted, inside);
    /* The report's single pass: the density at the fit's coefficients is
     * the density, and the alpha distribution it adds up is
     * bem_alpha_hist_set's, bitwise, on the three different wingbeats. */
    bem_kin_density kd2;
    bem_alpha_hist with = {0};
    CHECK(bem_alpha_hist_set(e, 3, two, cpa, cd0, &pool, &err) == BEM_OK, "alpha pool: %s", err.msg);
    CHECK(bem_kin_density_run(e, 3, three, &h.wb[0], cpa, cd0, NULL, &kd2, &err) == BEM_OK &&
              !memcmp(kd.count, kd2.count, sizeof kd.count) &&
              !memcmp(kd.ref, kd2.ref, BEM_NDENS * (size_t)kd.n_t * sizeof *kd.ref),
          "density at C_Pa, C_D0 is the density");
    bem_kin_density_free(&kd2);
    CHECK(bem_kin_density_run(e, 3, two, &h.wb[0], cpa, cd0, &with, &kd2, &err) == BEM_OK, "density: %s",
          err.msg);
    CHECK(!memcmp(&with, &pool, sizeof pool), "the density pass's alpha distribution is bem_alpha_hist_set's");
    /* Its histories run on the engine's threads, wingbeat by wingbeat. */
    bem_options o3 = o;
    o3.threads = 3;
    bem_engine *e3 = bem_engine_new(&o3, &shape, &err);
    bem_alpha_hist pool3;
    CHECK(e3 && bem_alpha_hist_set(e3, 3, two, cpa, cd0, &pool3, &err) == BEM_OK &&
              !memcmp(&pool3, &pool, sizeof pool),
          "alpha pool on 3 threads is bitwise the pool on %d", o.threads);
    bem_engine_free(e3);
    bem_kin_density_free(&kd2);
    bem_kin_density_free(&kd);
    CHECK(sum.vert[BEM_PART_TOTAL] > 0.5 * sum.weight && sum.vert[BEM_PART_TOTAL] < 2 * sum.weight,
          "hover supports roughly its weight (%.3f vs %.3f mN)", sum.vert[BEM_PART_TOTAL], sum.weight);

    /* Spanwise distribution at a grid phase: per-unit-span forces times the
     * element width give the history's per-wing force at that step. */
    double ph[4];
    bem_stroke_phases(&h.wb[0], ph);
    CHECK(ph[0] == 0.0 && ph[2] > 0.3 && ph[2] < 0.7 && ph[1] < ph[2] && ph[3] > ph[2],
          "stroke phases %.3f %.3f %.3f %.3f", ph[0], ph[1], ph[2], ph[3]);
    bem_span_point sp[BEM_DEFAULT_ELEMENTS];
    const int tau = 37;
    CHECK(bem_span_run(e, &h.wb[0], (double)tau / BEM_DEFAULT_STEPS, BEM_WING_R, cpa, cd0, sp,
                       &err) == BEM_OK,
          "span: %s", err.msg);
    const double dr_mm = h.wb[0].length * 1e3 / BEM_DEFAULT_ELEMENTS;
    double sum_l[3] = {0}, sum_t[3] = {0};
    for (int j = 0; j < BEM_DEFAULT_ELEMENTS; j++)
        for (int c = 0; c < 3; c++) {
            sum_l[c] += sp[j].f[BEM_PART_LIFT][c] * dr_mm;
            sum_t[c] += sp[j].f[BEM_PART_TOTAL][c] * dr_mm;
        }
    for (int c = 0; c < 3; c++) {
        CHECK_CLOSE(sum_l[c], ref[tau].lift[BEM_WING_R][c], 1e-9, 1e-12, "span lift sums to the history");
        CHECK_CLOSE(sum_t[c], ref[tau].lift[0][c] + ref[tau].drag[0][c] + ref[tau].am[0][c], 1e-9,
                    1e-12, "span total sums to the history");
    }
    CHECK(sp[0].r_hat < sp[BEM_DEFAULT_ELEMENTS - 1].r_hat && sp[0].speed < sp[BEM_DEFAULT_ELEMENTS - 1].speed,
          "the tip moves faster than the root");

    /* Convergence: finer discretisations change mean |F| little. */
    const int el[3] = {20, 100, 1000}, ns[3] = {100, 1000, 10000};
    bem_conv_point ce[3], cs[3];
    CHECK(bem_convergence_run(&h.wb[0], &shape, &o, cpa, cd0, el, 3, ns, 3, ce, cs, &err) == BEM_OK,
          "convergence: %s", err.msg);
    CHECK(ce[0].change_pct == 0.0 && cs[0].change_pct == 0.0, "relative to the defaults");
    CHECK_CLOSE(ce[0].mean_abs_f, sum.mean_abs_f, 1e-12, 0, "mean |F| as in the hover summary");
    CHECK(fabs(ce[2].change_pct) < 2.0, "20 -> 1000 elements: %.3f %%", ce[2].change_pct);
    CHECK(fabs(cs[2].change_pct) < 0.5, "100 -> 10000 steps: %.4f %%", cs[2].change_pct);
    printf("hover: mean |F| %+.3f %% from 20 to 1000 elements, %+.4f %% from 100 to 10000 steps\n",
           ce[2].change_pct, cs[2].change_pct);
    bem_engine_free(e);
    bem_wing_shape_free(&shape);
    bem_wingbeat_set_free(&h);
}

static void test_polar(void)
{
    bem_polar_point p[91];
    const double cov[4] = {0.0016, -0.001, -0.001, 0.0049};
    bem_polar(2.7, 0.15, cov, 91, p);
    CHECK_CLOSE(p[45].c_l, 1.35, 1e-12, 0, "C_L(45) = C_Pa/2");
    CHECK_CLOSE(p[90].c_d, 2.85, 1e-12, 0, "C_D(90) = C_Pa + C_D0");
    CHECK_CLOSE(p[0].c_d, 0.15, 1e-12, 0, "C_D(0) = C_D0");
    for (int i = 0; i < 91; i++) {
        const double a = p[i].alpha * 3.14159265358979323846 / 180.0;
        CHECK_CLOSE(p[i].c_l, 1.35 * sin(2 * a), 1e-12, 1e-15, "C_L = (C_Pa/2) sin 2a (eq. 4.1)");
        CHECK_CLOSE(p[i].c_d, 1.35 + 0.15 - 1.35 * cos(2 * a), 1e-12, 1e-14,
                    "C_D = (C_Pa/2 + C_D0) - (C_Pa/2) cos 2a (eq. 4.2)");
        const double g = sin(a) * sin(a);
        CHECK_CLOSE(p[i].c_d_sd, sqrt(g * g * cov[0] + 2 * g * cov[1] + cov[3]), 1e-12, 1e-15, "C_D band");
    }
    CHECK(p[0].gamma == 0.0 && fabs(p[90].gamma - 90.0) < 1e-12, "gamma from 0 to 90 deg");
    bem_polar(2.7, 0.0, NULL, 91, p);
    CHECK(fabs(p[30].gamma - 90.0) < 1e-12 && p[30].c_l_sd == 0.0,
          "without drag offset the force is normal to the wing");
}

static size_t count(const char *hay, const char *needle)
{
    size_t n = 0;
    for (const char *p = strstr(hay, needle); p; p = strstr(p + 1, needle)) n++;
    return n;
}

/* "#   axes: x LO to HI, y LO to HI, plot area W x H px" of panel k (1-based). */
static int axes_of(const char *csv, int k, double r[4], double *w, double *h)
{
    const char *at = csv;
    for (int i = 0; i < k && at; i++) at = strstr(at + 1, "#   axes: x ");
    return at && sscanf(at, "#   axes: x %lf to %lf, y %lf to %lf, plot area %lf x %lf", &r[0], &r[1], &r[2],
                        &r[3], w, h) == 6;
}

/* Layout: equal aspect, legend entries as drawn, text kept off the data. */
static void test_plot_layout(void)
{
    bem_plot *p = bem_plot_new("lay", NULL, 1, 2);
    const double x[3] = {0.0, 1.0, 3.0}, y[3] = {0.0, 0.5, 0.2};
    bem_plot_line(p, 0, "curve", 3, x, y, NULL);
    bem_plot_equal_aspect(p, 0);
    /* Data filling the top-left corner of a fixed y range (no headroom to
     * gain): the note must go elsewhere. */
    const double tx[4] = {0.0, 0.1, 0.2, 0.3}, ty[4] = {10.0, 9.8, 9.9, 9.7}, bx[2] = {0.0, 1.0}, by[2] = {0.0, 0.0};
    bem_style blue = bem_style_of(BEM_C_BLUE), red = bem_style_of(BEM_C_VERMILLION);
    bem_plot_points(p, 1, "same name", 4, tx, ty, &blue);
    bem_plot_line(p, 1, "same name", 2, bx, by, &red);
    bem_plot_note(p, 1, "a note of some length");
    bem_plot_limits(p, 1, (double)NAN, (double)NAN, 0.0, 10.0);
    char *svg = NULL, *csv = NULL;
    bem_error err = {0};
    CHECK(bem_plot_svg(p, 1, &svg, NULL, &err) == BEM_OK && bem_plot_csv(p, &csv, NULL, &err) == BEM_OK,
          "layout figure: %s", err.msg);
    double r[4], w, h;
    if (csv && axes_of(csv, 1, r, &w, &h))
        CHECK_CLOSE((r[1] - r[0]) / w, (r[3] - r[2]) / h, 1e-12, 0, "equal aspect: units per px on x and y");
    else
        CHECK(0, "axes line of panel 1");
    if (svg) {
        CHECK(count(svg, "class=\"legend-entry\"") == 3, "a name in two colours: two legend entries");
        CHECK(strstr(svg, "data-series=\"same name\" data-colour=\"#0072B2\"") &&
                  strstr(svg, "data-series=\"same name\" data-colour=\"#D55E00\""),
              "each with its colour");
        /* The note is drawn with anchor "end" at the right when the top left is taken. */
        const char *n = strstr(svg, ">a note of some length<");
        const char *t = n;
        while (t && t > svg && strncmp(t, "<text", 5) != 0) t--;
        CHECK(t && strstr(t, "text-anchor=\"end\"") && strstr(t, "text-anchor=\"end\"") < n,
              "the note leaves the top-left corner to the data");
    }
    free(svg);
    free(csv);
    bem_plot_free(p);
}

/* The plot module: series counted and marked, text escaped, markup turned
 * into tspans in SVG and stripped in CSV, NaN gaps, bad input as errors. */
static void test_plot(void)
{
    bem_plot *p = bem_plot_new("t-1", "A <title> & \"quotes\"", 1, 2);
    const double x[5] = {1, 2, 3, 4, 5}, y[5] = {1, 4, (double)NAN, 16, 25};
    const double lo[5] = {0, 3, 8, 15, 24}, hi[5] = {2, 5, 10, 17, 26};
    bem_plot_panel(p, 0, "C_{Pa} vs x", "x (m s^{-1})", "y (mN)");
    bem_plot_line(p, 0, "line <1>", 5, x, y, NULL);
    bem_plot_band(p, 0, "band", 5, x, lo, hi, NULL);
    bem_plot_points(p, 0, "points", 5, x, y, NULL);
    bem_plot_ref(p, 0, BEM_REF_Y, 10.0, "ten", NULL);
    bem_plot_log(p, 1, 1, 0);
    const double edges[4] = {1, 10, 100, 1000}, h[3] = {3, 1, 2};
    bem_plot_bars(p, 1, "bars", 3, edges, h, NULL);
    const double z[4] = {0, 1, 5, 20};
    bem_plot_heatmap(p, 1, "heat", 2, 2, edges, edges, z, "count", 1);
    CHECK(bem_plot_series_count(p) == 5, "five series");
    char *svg = NULL, *csv = NULL;
    bem_error err = {0};
    CHECK(bem_plot_svg(p, 1, &svg, NULL, &err) == BEM_OK && svg, "svg: %s", err.msg);
    CHECK(bem_plot_csv(p, &csv, NULL, &err) == BEM_OK && csv, "csv: %s", err.msg);
    if (svg && csv) {
        CHECK(count(svg, "class=\"series\"") == 5, "every series marked");
        CHECK(strstr(svg, "A &lt;title&gt; &amp; &quot;quotes&quot;") != NULL, "title escaped");
        CHECK(strstr(svg, "data-series=\"line &lt;1&gt;\"") != NULL, "series name escaped");
        CHECK(strstr(svg, ">Pa</tspan>") != NULL, "subscript as a tspan");
        CHECK(strstr(svg, "C_{Pa}") == NULL, "no markup left in the SVG");
        CHECK(strstr(svg, "<?xml") == svg, "standalone file starts with the declaration");
        CHECK(strstr(svg, "nan") == NULL && strstr(svg, "inf") == NULL, "no NaN in coordinates");
        CHECK(strstr(csv, "# panel 1: C_Pa vs x") != NULL, "markup stripped in CSV comments");
        CHECK(strstr(csv, "1,C_Pa vs x,\"line <1>\",line,3,,,,,") == NULL, "NaN point written empty");
        CHECK(strstr(csv, "1,C_Pa vs x,line <1>,line,3,,,,,\n") != NULL, "NaN y left empty");
        CHECK(strstr(csv, ",heat,10,100,,10,100,20\n") != NULL, "heat cell with its edges");
        CHECK(count(csv, "\n") == 1 + 2 * 4 + 1 + 5 * 3 + 1 + 3 + 4, "one row per point, bar, cell, ref");
        CHECK(count(csv, "#   axes: x ") == 2, "the drawn ranges of each panel");
    }
    free(svg);
    free(csv);
    bem_plot_panel(p, 7, "no such panel", NULL, NULL);
    CHECK(bem_plot_status(p, &err) == BEM_ERR_RANGE, "bad panel index is an error");
    CHECK(bem_plot_svg(p, 0, &svg, NULL, &err) == BEM_ERR_RANGE, "and stops the rendering");
    bem_plot_free(p);
    CHECK(bem_plot_new("bad id!", NULL, 1, 1) == NULL, "ids are restricted to SVG-safe characters");
    test_plot_layout();

    bem_hist hh;
    const double v[6] = {0.1, 0.2, 0.25, 0.3, 0.9, (double)NAN};
    CHECK(bem_hist_make(6, v, 1, (double)NAN, (double)NAN, 5, &hh, &err) == BEM_OK, "histogram");
    double total = 0.0;
    for (size_t k = 0; k < hh.n; k++) total += hh.count[k];
    CHECK(total == 5 && hh.outside == 0, "every finite value counted once (%g)", total);
    CHECK(hh.edges[0] <= 0.1 && hh.edges[hh.n] >= 0.9, "edges cover the data");
    bem_hist_free(&hh);
}

int main(void)
{
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    synth_opts so;
    synth_defaults(&so);
    so.sequences = 80;
    data d;
    if (load("base.csv", &so, &d)) {
        test_normeq(&d);
        test_ablation(&d);
        unload(&d);
    } else {
        CHECK(0, "synthetic data");
    }
    /* Many sequences, so that even 10 % of them is a sizeable sample. */
    so.sequences = 300;
    so.min_len = 2;
    so.max_len = 6;
    if (load("many.csv", &so, &d)) {
        test_subsample(&d);
        unload(&d);
    } else {
        CHECK(0, "synthetic data");
    }
    test_chordscan(0.60, 0.15, 40);
    test_chordscan(0.87, 0.0, 40);
    test_hover();
    test_polar();
    test_plot();
    rmdir(dir);
    return check_summary("test_analysis");
}
