/*
 * The fast paths of issue 6 against the plain ones:
 *   - the fast kernel against the reference kernel (every element through
 *     bem_point_kinematics), for sums and time histories, with the ablations,
 *     another chord point and many elements (the twist recurrence);
 *   - bem_engine_sums_batch and _start/_finish on 1..7 threads against
 *     bem_engine_sums one wingbeat at a time: bitwise equal, and the first
 *     failing wingbeat reported whatever the thread count;
 *   - bem_engine_sums_iv_batch, the sums and instruments in one pass,
 *     against the two passes: bitwise equal;
 *   - the worker pool: every iteration exactly once.
 * Data: the golden wingbeats (argument: the tests/data directory).
 */
#include <stdlib.h>
#include <string.h>

#include "bemfit/engine/blade.h"
#include "bemfit/engine/effects.h"
#include "bemfit/core/parallel.h"
#include "bemfit/io/table.h"
#include "check.h"
#include "bemfit/io/wing_table.h"

#define MAX_WB 64

static char dir[4096];
static bem_wing_shape shape;
static bem_wingbeat wbs[MAX_WB];
static double coef[MAX_WB][512];
static size_t n_wb;

static const char *path(const char *name)
{
    static char buf[8192];
    snprintf(buf, sizeof buf, "%s/%s", dir, name);
    return buf;
}

static void load(void)
{
    bem_error err = {0};
    if (bem_wing_shape_load(path("golden_wing.csv"), &shape, &err) != BEM_OK) {
        fprintf(stderr, "%s\n", err.msg);
        exit(2);
    }
    bem_input *in = bem_input_open(path("golden_wingbeats.csv"), NULL, NULL, &err);
    if (!in) {
        fprintf(stderr, "%s\n", err.msg);
        exit(2);
    }
    for (;;) {
        bem_row row;
        int got = 0;
        if (bem_input_next(in, &row, &got, &err) != BEM_OK) {
            fprintf(stderr, "%s\n", err.msg);
            exit(2);
        }
        if (!got || n_wb == MAX_WB) break;
        if (bem_wingbeat_ncoef(&row.wb) > 512) exit(2);
        bem_wingbeat_copy(&wbs[n_wb], coef[n_wb], &row.wb);
        n_wb++;
    }
    bem_input_close(in);
}

static bem_engine *engine(const bem_options *o)
{
    bem_error err = {0};
    bem_engine *e = bem_engine_new(o, &shape, &err);
    if (!e) {
        fprintf(stderr, "%s\n", err.msg);
        exit(2);
    }
    return e;
}

static double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/* |a - b| <= tol |b| for 3-vectors (the scale of the whole vector, so that a
 * component that cancels to nearly zero is not held to a relative bound). */
static int close3(const double a[3], const double b[3], double tol)
{
    const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return norm3(d) <= tol * norm3(b) + 1e-300;
}

static void kernels_agree(const char *what, bem_options o, double tol)
{
    bem_options r = o;
    o.kernel = BEM_KERNEL_FAST;
    r.kernel = BEM_KERNEL_REFERENCE;
    bem_engine *ef = engine(&o), *er = engine(&r);
    bem_error err = {0};
    int bad = 0;
    for (size_t i = 0; i < n_wb; i++) {
        bem_sums sf, sr;
        if (bem_engine_sums(ef, &wbs[i], &sf, &err) != BEM_OK ||
            bem_engine_sums(er, &wbs[i], &sr, &err) != BEM_OK) {
            CHECK(0, "%s: wingbeat %zu: %s", what, i + 1, err.msg);
            continue;
        }
        for (int side = 0; side < 2; side++)
            if (!close3(sf.pa[side], sr.pa[side], tol) || !close3(sf.d0[side], sr.d0[side], tol) ||
                !close3(sf.am[side], sr.am[side], tol))
                bad++;
        if (memcmp(sf.fmeas, sr.fmeas, sizeof sf.fmeas) != 0) bad++;
    }
    CHECK(bad == 0, "%s: %d sums differ between the kernels by more than %g", what, bad, tol);
    bem_engine_free(ef);
    bem_engine_free(er);
}

static void histories_agree(double tol)
{
    bem_options o;
    bem_options_default(&o);
    bem_options r = o;
    r.kernel = BEM_KERNEL_REFERENCE;
    bem_engine *ef = engine(&o), *er = engine(&r);
    bem_history_step *hf = malloc((size_t)o.n_t * sizeof *hf);
    bem_history_step *hr = malloc((size_t)o.n_t * sizeof *hr);
    bem_alpha_hist af, ar;
    bem_error err = {0};
    int bad = 0;
    for (size_t i = 0; i < n_wb && hf && hr; i += 5) {
        for (int body = 0; body < 2; body++) {
            if (bem_engine_history(ef, &wbs[i], 2.7, 0.15, body, hf, &af, &err) != BEM_OK ||
                bem_engine_history(er, &wbs[i], 2.7, 0.15, body, hr, &ar, &err) != BEM_OK) {
                CHECK(0, "history of wingbeat %zu: %s", i + 1, err.msg);
                continue;
            }
            for (int t = 0; t < o.n_t; t++) {
                if (!close3(hf[t].total, hr[t].total, tol)) bad++;
                for (int side = 0; side < 2; side++) {
                    if (!close3(hf[t].lift[side], hr[t].lift[side], tol) ||
                        !close3(hf[t].drag[side], hr[t].drag[side], tol) ||
                        !close3(hf[t].am[side], hr[t].am[side], tol))
                        bad++;
                    if (fabs(hf[t].alpha_mid[side] - hr[t].alpha_mid[side]) > 1e-9) bad++;
                }
            }
            if (fabs(af.total - ar.total) > tol * ar.total) bad++;
        }
    }
    CHECK(bad == 0, "time histories: %d values differ between the kernels", bad);
    free(hf);
    free(hr);
    bem_engine_free(ef);
    bem_engine_free(er);
}

/* n wingbeats: the golden ones over and over. */
static bem_wingbeat *many(size_t n)
{
    bem_wingbeat *w = malloc(n * sizeof *w);
    if (!w) exit(2);
    for (size_t i = 0; i < n; i++) w[i] = wbs[i % n_wb];
    return w;
}

static void batches_identical(void)
{
    enum { N = 500 };
    bem_wingbeat *w = many(N);
    bem_sums *want = malloc(N * sizeof *want), *got = malloc(N * sizeof *got);
    bem_options o;
    bem_options_default(&o);
    bem_engine *one = engine(&o);
    bem_error err = {0};
    if (!want || !got) exit(2);
    memset(want, 0, N * sizeof *want);
    for (size_t i = 0; i < N; i++) bem_engine_sums(one, &w[i], &want[i], &err);
    for (int nt = 1; nt <= 7; nt++) {
        o.threads = nt;
        bem_engine *e = engine(&o);
        for (int rep = 0; rep < 2; rep++) {
            size_t failed = 99;
            memset(got, 0, N * sizeof *got);
            bem_status st = rep == 0 ? bem_engine_sums_batch(e, N, w, got, &failed, &err)
                                     : bem_engine_sums_start(e, N, w, got, &err);
            if (rep == 1 && st == BEM_OK) st = bem_engine_sums_finish(e, &failed, &err);
            CHECK(st == BEM_OK && failed == 99, "%d threads: status %d", nt, (int)st);
            CHECK(memcmp(got, want, N * sizeof *got) == 0,
                  "%d threads (%s): sums differ from one wingbeat at a time", nt,
                  rep ? "start/finish" : "batch");
        }
        /* Two bad wingbeats: the first in input order is reported. */
        w[37].period = 1e-300;
        w[300].period = 1e-300;
        size_t failed = 0;
        bem_status st = bem_engine_sums_batch(e, N, w, got, &failed, &err);
        CHECK(st == BEM_ERR_NUMERIC && failed == 37, "%d threads: failure %d at %zu, want 37",
              nt, (int)st, failed);
        w[37] = wbs[37 % n_wb];
        w[300] = wbs[300 % n_wb];
        bem_engine_free(e);
    }
    bem_engine_free(one);
    free(w);
    free(want);
    free(got);
}

/* bem_engine_sums_iv_batch against bem_engine_sums of each wingbeat and of
 * its frozen-translation copy, bitwise, on 1, 2 and 5 threads: the fused
 * sweep of the fast kernel, with and without terms (every catalogue
 * effect), and the two sweeps of the reference kernel; options o. */
static void pairs_identical(const char *what, bem_options o, int with_term)
{
    enum { N = 60 };
    bem_wingbeat *w = many(N), fz[N];
    static double fcoef[N][512];
    bem_sums want[N], want_iv[N], got[N], got_iv[N];
    bem_effect_id all[BEM_EFFECT_COUNT];
    for (int q = 0; q < BEM_EFFECT_COUNT; q++) all[q] = (bem_effect_id)q;
    bem_error err = {0};
    bem_engine *one = engine(&o);
    if (with_term) bem_engine_set_effects(one, all, BEM_EFFECT_COUNT, &err);
    memset(want, 0, sizeof want);
    memset(want_iv, 0, sizeof want_iv);
    for (size_t i = 0; i < N; i++) {
        bem_wingbeat_frozen(&fz[i], fcoef[i], &w[i]);
        CHECK(bem_engine_sums(one, &w[i], &want[i], &err) == BEM_OK &&
                  bem_engine_sums(one, &fz[i], &want_iv[i], &err) == BEM_OK,
              "%s: wingbeat %zu: %s", what, i, err.msg);
    }
    /* The test has teeth: the instruments differ from the sums (their
     * Sigma_Pa too, but for the no-body-motion ablation). */
    CHECK(memcmp(want[0].fmeas, want_iv[0].fmeas, sizeof want[0].fmeas) != 0 &&
              (o.no_body_motion || memcmp(want[0].pa, want_iv[0].pa, sizeof want[0].pa) != 0),
          "%s: the frozen copy's sums equal the wingbeat's", what);
    for (int nt = 1; nt <= 5; nt += nt == 1 ? 1 : 3) {
        o.threads = nt;
        bem_engine *e = engine(&o);
        if (with_term) bem_engine_set_effects(e, all, BEM_EFFECT_COUNT, &err);
        memset(got, 0, sizeof got);
        memset(got_iv, 0, sizeof got_iv);
        size_t failed = 99;
        bem_status st = bem_engine_sums_iv_batch(e, N, w, got, got_iv, &failed, &err);
        CHECK(st == BEM_OK && failed == 99, "%s, %d threads: status %d", what, nt, (int)st);
        CHECK(memcmp(got, want, sizeof got) == 0 && memcmp(got_iv, want_iv, sizeof got) == 0,
              "%s, %d threads: sums or instruments differ from the two sweeps", what, nt);
        /* A bad wingbeat: its sums (2 i), the first in the interleaved order. */
        w[23].period = 1e-300;
        w[41].period = 1e-300;
        st = bem_engine_sums_iv_batch(e, N, w, got, got_iv, &failed, &err);
        CHECK(st == BEM_ERR_NUMERIC && failed == 46, "%s, %d threads: failure %d at %zu, want 46",
              what, nt, (int)st, failed);
        w[23] = wbs[23 % n_wb];
        w[41] = wbs[41 % n_wb];
        bem_engine_free(e);
    }
    bem_engine_free(one);
    free(w);
}

static void count_one(void *ctx, int worker, size_t i)
{
    int *count = ctx;
    (void)worker;
    count[i]++;
}

static void pool_covers(void)
{
    enum { N = 10007 };
    static int count[N];
    bem_error err = {0};
    for (int nt = 1; nt <= 4; nt++) {
        bem_workers *w = bem_workers_new(nt, &err);
        CHECK(w != NULL, "pool of %d: %s", nt, err.msg);
        if (!w) continue;
        for (size_t n = 0; n <= N; n = n ? 10 * n + 7 : 1) {
            memset(count, 0, sizeof count);
            bem_workers_run(w, n, count_one, count);
            int ok = 1;
            for (size_t i = 0; i < N; i++) ok &= count[i] == (i < n ? 1 : 0);
            CHECK(ok, "pool of %d, %zu iterations: not each exactly once", nt, n);
        }
        bem_workers_free(w);
    }
    CHECK(bem_workers_new(0, &err) == NULL && err.code == BEM_ERR_RANGE, "0 threads refused");
    bem_options o;
    bem_options_default(&o);
    o.threads = BEM_MAX_THREADS + 1;
    CHECK(bem_options_check(&o, &err) == BEM_ERR_RANGE, "too many threads refused");
}

/* bem_engine_sums_moved against bem_engine_sums on a fresh engine, bitwise:
 * wingbeats whose translation alone differs from the kept one's (its
 * frozen copy, and the body's acceleration changed as the simulator's
 * solver changes it), twice after one keep, with and without terms (every
 * catalogue effect); options o. */
static void moved_identical(const char *what, bem_options o, int with_term)
{
    enum { N = 12 };
    bem_wingbeat *w = many(N), var[2];
    static double vcoef[2][512];
    bem_effect_id all[BEM_EFFECT_COUNT];
    for (int q = 0; q < BEM_EFFECT_COUNT; q++) all[q] = (bem_effect_id)q;
    bem_error err = {0};
    bem_engine *e = engine(&o), *fresh = engine(&o);
    if (with_term) {
        bem_engine_set_effects(e, all, BEM_EFFECT_COUNT, &err);
        bem_engine_set_effects(fresh, all, BEM_EFFECT_COUNT, &err);
    }
    bem_sums kept, got, want;
    CHECK(bem_engine_sums_moved(e, &w[0], &got, &err) == BEM_ERR_RANGE,
          "%s: moved sums before any keep refused", what);
    int differ = 0, same = 1;
    for (size_t i = 0; i < N; i++) {
        bem_wingbeat_frozen(&var[0], vcoef[0], &w[i]);
        bem_wingbeat_copy(&var[1], vcoef[1], &w[i]);
        for (int a = 0; a < 3; a++) {
            const bem_series *q = &var[1].q[BEM_VAR_X + a];
            /* the s^2 term: the acceleration */
            vcoef[1][(size_t)(q->coef - vcoef[1]) + 2 * (size_t)q->order + 2] += 0.01 * (a + 1);
        }
        /* zeroed, so that memcmp sees no padding */
        memset(&kept, 0, sizeof kept);
        memset(&want, 0, sizeof want);
        CHECK(bem_engine_sums_keep(e, &w[i], &kept, &err) == BEM_OK &&
                  bem_engine_sums(fresh, &w[i], &want, &err) == BEM_OK,
              "%s: wingbeat %zu: %s", what, i, err.msg);
        same &= memcmp(&kept, &want, sizeof kept) == 0;
        for (int v = 0; v < 2; v++) {
            memset(&got, 0, sizeof got);
            memset(&want, 0, sizeof want);
            CHECK(bem_engine_sums_moved(e, &var[v], &got, &err) == BEM_OK &&
                      bem_engine_sums(fresh, &var[v], &want, &err) == BEM_OK,
                  "%s: wingbeat %zu, variant %d: %s", what, i, v, err.msg);
            same &= memcmp(&got, &want, sizeof got) == 0;
            differ += memcmp(got.pa, kept.pa, sizeof got.pa) != 0;
        }
    }
    CHECK(same, "%s: kept or moved sums differ from a fresh engine's", what);
    /* A keep is for the terms it was made with. */
    bem_engine_set_effects(e, all, with_term ? 0 : BEM_EFFECT_COUNT, &err);
    CHECK(bem_engine_sums_moved(e, &var[0], &got, &err) == BEM_ERR_RANGE,
          "%s: moved sums after the terms changed refused", what);
    /* The test has teeth: the variants' sums are not the kept wingbeat's. */
    CHECK(differ >= (o.no_body_motion ? 0 : 2 * N - 1), "%s: %d of %d variants moved Sigma_Pa", what,
          differ, 2 * N);
    bem_engine_free(e);
    bem_engine_free(fresh);
    free(w);
}

int main(int argc, char **argv)
{
    snprintf(dir, sizeof dir, "%s", argc > 1 ? argv[1] : "tests/data");
    load();
    CHECK(n_wb == 24, "golden wingbeats: got %zu, want 24", n_wb);
    bem_options o;
    bem_options_default(&o);
    kernels_agree("default", o, 1e-12);
    o.flat_plate = 1;
    kernels_agree("flat plate", o, 1e-12);
    o.flat_plate = 0;
    o.no_body_motion = 1;
    kernels_agree("no body motion", o, 1e-12);
    o.no_body_motion = 0;
    o.f_q = 0.6;
    kernels_agree("chord 0.6", o, 1e-12);
    o.f_q = 0.0;
    kernels_agree("chord 0", o, 1e-12);
    bem_options_default(&o);
    o.n_t = 37;
    o.n_e = 11;
    kernels_agree("37 steps, 11 elements", o, 1e-12);
    o.n_t = 10;
    o.n_e = 1000; /* anchors every 32 elements, chunks of 256 */
    kernels_agree("1000 elements", o, 1e-12);
    o.n_e = 1;
    kernels_agree("1 element", o, 1e-12);
    histories_agree(1e-12);
    bem_options_default(&o);
    pairs_identical("sums and instruments", o, 0);
    pairs_identical("with every catalogue term", o, 1);
    o.no_body_motion = 1;
    pairs_identical("no body motion", o, 0);
    pairs_identical("no body motion, with every catalogue term", o, 1);
    bem_options_default(&o);
    o.kernel = BEM_KERNEL_REFERENCE;
    pairs_identical("reference kernel", o, 0);
    pairs_identical("reference kernel, with every catalogue term", o, 1);
    bem_options_default(&o);
    o.n_e = 300;
    o.n_t = 17;
    pairs_identical("300 elements", o, 0);
    moved_identical("moved, 300 elements", o, 1);
    bem_options_default(&o);
    moved_identical("moved", o, 0);
    moved_identical("moved, with every catalogue term", o, 1);
    o.no_body_motion = 1;
    moved_identical("moved, no body motion, with every catalogue term", o, 1);
    bem_options_default(&o);
    o.kernel = BEM_KERNEL_REFERENCE;
    moved_identical("moved, reference kernel, with every catalogue term", o, 1);
    batches_identical();
    pool_covers();
    bem_wing_shape_free(&shape);
    return check_summary("test_speed");
}
