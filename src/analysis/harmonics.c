/* Frames to harmonic coefficients (harmonics.h; Walker & Taylor 2021 §2.2):
 * the wingbeats of every sequence, found in parallel over sequences, then
 * projected in parallel over wingbeats. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/harmonics.h"
#include "bemfit/core/array.h"
#include "bemfit/core/distributions.h"
#include "bemfit/core/parallel.h"
#include "bemfit/core/quote.h"
#include "bemfit/kin/harmonic.h"
#include "bemfit/kin/project.h"
#include "bemfit/kin/segment.h"

#define WHY_MAX 256

/* The variables of each group are consecutive in bem_var. */
static const int group_first[BEM_NGROUPS + 1] = {BEM_VAR_X, BEM_VAR_PHI_R, BEM_VAR_OMEGA0_R,
                                                 BEM_NVAR};
static const char *const group_what[BEM_NGROUPS] = {"body position and attitude",
                                                    "wing-tip angles", "twist angles"};

int bem_var_group(bem_var v) { return v < BEM_VAR_PHI_R ? 0 : v < BEM_VAR_OMEGA0_R ? 1 : 2; }

void bem_harmonics_options_default(bem_harmonics_options *o)
{
    for (int g = 0; g < BEM_NGROUPS; g++) {
        o->order[g] = bem_var_default_order((bem_var)group_first[g]);
        o->cubic[g] = g == BEM_GROUP_BODY ? BEM_CUBIC_ON : BEM_CUBIC_OFF;
    }
    o->cubic_alpha = 1e-3;
    o->threads = 1;
}

void bem_harmonics_free(bem_harmonics_result *r)
{
    if (!r) return;
    free(r->wb);
    free(r->coef);
    memset(r, 0, sizeof *r);
}

typedef struct {
    double t0, period;  /* ms */
    size_t j0, j1;      /* frames in [t0, t0 + period) */
    int left_out;       /* segmentation failed: why */
    char why[WHY_MAX];
} interval;

typedef struct {
    interval *iv;
    size_t n, first;    /* its intervals, and the slot of the first */
    size_t outside;     /* frames in no interval */
    char why[WHY_MAX];  /* no wingbeat at all: why */
} seq_plan;

typedef struct {
    const bem_frames *f;
    const bem_bounds *b;
    const bem_harmonics_options *o;
    seq_plan *plan;
    int nomem;
    /* phase 2 */
    bem_harmonic_wb *wb;
    double *coef;
    size_t stride;
    char (*why)[WHY_MAX]; /* per slot; "" when projected */
    bem_projector **proj; /* per worker */
    double **buf;         /* per worker: s, then y, then the Fourier-only coefficients */
    size_t max_frames;
} run;

/* First frame of s at or after time t (binary search over sorted times). */
static size_t lower(const double *t, size_t lo, size_t hi, double at)
{
    while (lo < hi) {
        const size_t mid = lo + (hi - lo) / 2;
        if (t[mid] < at) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

/* Wingbeats between consecutive downstroke starts; a wingbeat whose period
 * is far from the sequence's median is a failed segmentation (a missed or
 * spurious reversal), reported and left out. */
static void segment_seq(const bem_frames *f, const bem_frame_seq *s, seq_plan *p, int *nomem)
{
    const size_t n = s->n;
    double *work = malloc(4 * n * sizeof *work);
    bem_reversal *rev = malloc(n * sizeof *rev);
    if (!work || !rev) {
        *nomem = 1;
        free(work);
        free(rev);
        return;
    }
    const double *q = &f->q[s->first * BEM_NVAR];
    const size_t nr = bem_segment(&f->t_ms[s->first], q + BEM_VAR_PHI_R, q + BEM_VAR_THETA_R,
                                  q + BEM_VAR_PHI_L, q + BEM_VAR_THETA_L, n, BEM_NVAR, work, rev, n);
    size_t nd = 0;
    for (size_t i = 0; i < nr; i++)
        if (rev[i].down) work[nd++] = rev[i].t;
    if (nd < 2) {
        snprintf(p->why, sizeof p->why,
                 "shorter than one wingbeat: %zu frames over %g ms with %zu downstroke start%s "
                 "found",
                 n, f->t_ms[s->first + n - 1] - f->t_ms[s->first], nd, nd == 1 ? "" : "s");
    } else {
        p->n = nd - 1;
        p->iv = calloc(p->n, sizeof *p->iv);
        if (!p->iv) *nomem = 1;
        for (size_t i = 0; p->iv && i < p->n; i++) {
            p->iv[i].t0 = work[i];
            p->iv[i].period = work[i + 1] - work[i];
            work[n + i] = p->iv[i].period;
        }
        if (p->iv) {
            qsort(work + n, p->n, sizeof *work, bem_cmp_double);
            const double median = work[n + p->n / 2];
            for (size_t i = 0; i < p->n; i++) {
                interval *v = &p->iv[i];
                if (v->period < 0.6 * median || v->period > 1.5 * median) {
                    v->left_out = 1;
                    snprintf(v->why, sizeof v->why,
                             "segmentation failed: a period of %g ms against the sequence's "
                             "median %g ms (a missed or spurious stroke reversal)",
                             v->period, median);
                }
            }
        }
    }
    free(work);
    free(rev);
}

static void bounds_seq(const bem_bounds *b, const bem_frame_seq *s, seq_plan *p, int *nomem)
{
    const long k = bem_bounds_find(b, s->sequence);
    if (k < 0) {
        snprintf(p->why, sizeof p->why, "no wingbeat boundaries for it in the --wingbeats file");
        return;
    }
    p->n = b->n[k];
    p->iv = calloc(p->n, sizeof *p->iv);
    if (!p->iv) {
        *nomem = 1;
        return;
    }
    for (size_t i = 0; i < p->n; i++) {
        p->iv[i].t0 = b->t_start_ms[b->first[k] + i];
        p->iv[i].period = b->period_ms[b->first[k] + i];
    }
}

static void plan_seq(void *ctx, int worker, size_t k)
{
    (void)worker; /* each sequence writes its own plan */
    run *r = ctx;
    const bem_frame_seq *s = &r->f->seq[k];
    seq_plan *p = &r->plan[k];
    if (r->b) bounds_seq(r->b, s, p, &r->nomem);
    else segment_seq(r->f, s, p, &r->nomem);
    const size_t end = s->first + s->n;
    size_t inside = 0;
    for (size_t i = 0; i < p->n; i++) {
        interval *v = &p->iv[i];
        v->j0 = lower(r->f->t_ms, s->first, end, v->t0);
        v->j1 = lower(r->f->t_ms, v->j0, end, v->t0 + v->period);
        inside += v->j1 - v->j0;
    }
    p->outside = s->n - inside;
}

/* BEM_CUBIC_TEST on the nq series y, already fitted with the cubic into
 * coef and fit: the Fourier-only fit replaces a series' where the partial F
 * statistic ((SS0 - SS1) / 3) / (SS1 / (n - m1)) of its three cubic
 * coefficients does not reach level alpha. With no residual degree of
 * freedom the cubic cannot be tested and is dropped. */
static bem_status test_cubic(const run *r, int worker, int K, int n, const double *sv, int nq,
                             const double *y, double *coef, bem_projection_fit *fit,
                             bem_harmonic_wb *h, bem_error *err)
{
    const int ncoef = bem_series_ncoef(K), df = n - ncoef;
    double *coef0 = r->buf[worker] + 7 * r->max_frames;
    bem_projection_fit fit0[6];
    bem_status st = bem_project(r->proj[worker], K, 0, n, sv, nq, y, coef0, fit0, err);
    if (st != BEM_OK) return st;
    for (int q = 0; q < nq; q++) {
        const double ss1 = fit[q].ss_res, ss0 = fit0[q].ss_res;
        int keep = 0;
        if (df >= 1 && ss0 > ss1) {
            const double F = ss1 > 0.0 ? (ss0 - ss1) / 3.0 / (ss1 / df) : (double)INFINITY;
            keep = bem_f_sf(F, 3.0, df) < r->o->cubic_alpha;
        }
        h->n_cubic_tested++;
        h->n_cubic_kept += keep;
        if (keep) continue;
        memcpy(coef + (size_t)q * (size_t)ncoef, coef0 + (size_t)q * (size_t)ncoef,
               (size_t)ncoef * sizeof *coef);
        fit[q] = fit0[q];
    }
    return BEM_OK;
}

/* Project wingbeat slot i (MODEL.md §3 basis, least squares). */
static void project_one(void *ctx, int worker, size_t i)
{
    run *r = ctx;
    const bem_frames *f = r->f;
    size_t k = 0;
    while (!(i >= r->plan[k].first && i < r->plan[k].first + r->plan[k].n)) k++;
    const interval *v = &r->plan[k].iv[i - r->plan[k].first];
    const bem_frame_seq *s = &f->seq[k];
    bem_harmonic_wb *h = &r->wb[i];
    char *why = r->why[i];
    memset(h, 0, sizeof *h);
    h->seq = k;
    h->wingbeat = (long)(i - r->plan[k].first) + 1;
    h->t_start_ms = v->t0;
    h->period_ms = v->period;
    h->n_frames = (int)(v->j1 - v->j0);
    for (size_t j = v->j0; j < v->j1; j++)
        for (int q = 0; q < BEM_NVAR; q++)
            if (isnan(f->q[j * BEM_NVAR + (size_t)q])) {
                h->n_missing++;
                break;
            }
    if (v->left_out) {
        snprintf(why, WHY_MAX, "%s", v->why);
        return;
    }
    bem_wingbeat *wb = &h->wb;
    wb->period = v->period * 1e-3;
    wb->mass = s->mass_mg * 1e-6;
    wb->rho = s->rho_kgm3;
    wb->length = s->wing_length_mm * 1e-3;
    for (int a = 0; a < 3; a++) wb->hinge[a] = s->hinge_mm[a] * 1e-3;
    double *coef = r->coef + i * r->stride, *sv = r->buf[worker];
    double *y = sv + r->max_frames;
    double ss_res = 0.0, ss_tot = 0.0;
    for (int g = 0; g < BEM_NGROUPS; g++) {
        const int v0 = group_first[g], nq = group_first[g + 1] - v0, K = r->o->order[g];
        const bem_cubic_mode mode = r->o->cubic[g];
        const int cubic = mode != BEM_CUBIC_OFF, m = bem_series_ncoef(K) - (cubic ? 0 : 3);
        int n = 0;
        for (size_t j = v->j0; j < v->j1; j++) {
            const double *fq = &f->q[j * BEM_NVAR];
            int ok = 1;
            for (int q = 0; q < nq; q++) ok &= !isnan(fq[v0 + q]);
            if (!ok) continue;
            sv[n] = (f->t_ms[j] - v->t0) / v->period;
            for (int q = 0; q < nq; q++) y[(size_t)q * r->max_frames + (size_t)n] = fq[v0 + q];
            n++;
        }
        /* bem_project takes the series packed n apart. */
        for (int q = 1; q < nq; q++)
            memmove(y + (size_t)q * (size_t)n, y + (size_t)q * r->max_frames, (size_t)n * sizeof *y);
        bem_projection_fit fit[6];
        bem_error e = {0};
        bem_status st = bem_project(r->proj[worker], K, cubic, n, sv, nq, y, coef, fit, &e);
        if (st == BEM_OK && mode == BEM_CUBIC_TEST)
            st = test_cubic(r, worker, K, n, sv, nq, y, coef, fit, h, &e);
        if (st != BEM_OK) {
            if (e.code == BEM_ERR_RANK && n < m)
                snprintf(why, WHY_MAX,
                         "%d frames with the %s, fewer than the %d coefficients of order %d",
                         n, group_what[g], m, K);
            else
                snprintf(why, WHY_MAX, "the %s: %.200s", group_what[g], e.msg);
            return;
        }
        for (int q = 0; q < nq; q++) {
            wb->q[v0 + q] = (bem_series){K, coef};
            coef += bem_series_ncoef(K);
            h->rms[v0 + q] = fit[q].rms;
            if (v0 + q >= BEM_VAR_YAW) {
                ss_res += fit[q].ss_res;
                ss_tot += fit[q].ss_tot;
            }
        }
    }
    h->preserved = ss_tot > 0.0 ? 1.0 - ss_res / ss_tot : 1.0;
}

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static void report(bem_log_fn warn, void *ctx, const char *fmt, ...)
{
    if (!warn) return;
    char msg[BEM_ERROR_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    warn(ctx, msg);
}

static void free_run(run *r, int threads)
{
    for (size_t k = 0; r->plan && k < r->f->n_seq; k++) free(r->plan[k].iv);
    free(r->plan);
    free(r->why);
    for (int w = 0; r->proj && w < threads; w++) bem_projector_free(r->proj[w]);
    for (int w = 0; r->buf && w < threads; w++) free(r->buf[w]);
    free(r->proj);
    free(r->buf);
}

bem_status bem_harmonics(const bem_frames *f, const bem_bounds *bounds,
                         const bem_harmonics_options *o, bem_log_fn warn, void *warn_ctx,
                         bem_harmonics_result *out, bem_error *err)
{
    memset(out, 0, sizeof *out);
    for (int g = 0; g < BEM_NGROUPS; g++)
        if (o->order[g] < 0 || o->order[g] > BEM_MAX_ORDER)
            return bem_error_set(err, BEM_ERR_RANGE, "harmonic order %d out of 0..%d",
                                 o->order[g], BEM_MAX_ORDER);
    for (int g = 0; g < BEM_NGROUPS; g++)
        if (o->cubic[g] < BEM_CUBIC_OFF || o->cubic[g] > BEM_CUBIC_TEST)
            return bem_error_set(err, BEM_ERR_RANGE, "cubic mode %d of group %d unknown",
                                 (int)o->cubic[g], g);
    if (!(o->cubic_alpha > 0.0 && o->cubic_alpha < 1.0))
        return bem_error_set(err, BEM_ERR_RANGE, "cubic test level %g outside (0, 1)",
                             o->cubic_alpha);
    bem_workers *pool = bem_workers_new(o->threads, err);
    if (!pool) return err ? err->code : BEM_ERR_NOMEM;
    run r = {f, bounds, o, calloc(f->n_seq, sizeof *r.plan), 0, NULL, NULL, 0, NULL, NULL, NULL, 0};
    bem_status st = BEM_OK;
    if (!r.plan) st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    if (st == BEM_OK) bem_workers_run(pool, f->n_seq, plan_seq, &r);
    if (st == BEM_OK && r.nomem) st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    size_t total = 0;
    int max_order = 0;
    for (int g = 0; g < BEM_NGROUPS; g++)
        if (o->order[g] > max_order) max_order = o->order[g];
    r.stride = 0;
    for (int v = 0; v < BEM_NVAR; v++) r.stride += (size_t)bem_series_ncoef(o->order[bem_var_group((bem_var)v)]);
    for (size_t k = 0; st == BEM_OK && k < f->n_seq; k++) {
        r.plan[k].first = total;
        total += r.plan[k].n;
        for (size_t i = 0; i < r.plan[k].n; i++)
            if (r.plan[k].iv[i].j1 - r.plan[k].iv[i].j0 > r.max_frames)
                r.max_frames = r.plan[k].iv[i].j1 - r.plan[k].iv[i].j0;
    }
    if (r.max_frames < (size_t)bem_series_ncoef(max_order)) r.max_frames = (size_t)bem_series_ncoef(max_order);
    if (st == BEM_OK && total > 0) {
        r.wb = malloc(total * sizeof *r.wb);
        r.coef = malloc(total * r.stride * sizeof *r.coef);
        r.why = calloc(total, sizeof *r.why);
        r.proj = calloc((size_t)o->threads, sizeof *r.proj);
        r.buf = calloc((size_t)o->threads, sizeof *r.buf);
        int ok = r.wb && r.coef && r.why && r.proj && r.buf;
        for (int w = 0; ok && w < o->threads; w++) {
            r.proj[w] = bem_projector_new((int)r.max_frames, 6, max_order);
            r.buf[w] = malloc((7 * r.max_frames + 6 * (size_t)bem_series_ncoef(max_order)) *
                              sizeof *r.buf[w]);
            ok = r.proj[w] && r.buf[w];
        }
        if (!ok) st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
        else bem_workers_run(pool, total, project_one, &r);
    }
    bem_workers_free(pool);
    if (st != BEM_OK) {
        free(r.wb);
        free(r.coef);
        free_run(&r, o->threads);
        return st;
    }
    /* Reports in sequence and time order, and the kept wingbeats packed to
     * the front (their series point into coef, which stays where it is). */
    size_t kept = 0;
    for (size_t k = 0; k < f->n_seq; k++) {
        const seq_plan *p = &r.plan[k];
        const bem_frame_seq *s = &f->seq[k];
        char id[BEM_QUOTE_MAX];
        bem_quote(s->sequence, strlen(s->sequence), id);
        out->n_outside += p->outside;
        if (p->why[0]) {
            out->n_seq_none++;
            report(warn, warn_ctx, "sequence '%s' (line %ld): %s; left out", id, s->line, p->why);
            continue;
        }
        size_t seq_kept = 0;
        for (size_t i = p->first; i < p->first + p->n; i++) {
            if (r.why[i][0]) {
                out->n_left_out++;
                report(warn, warn_ctx, "sequence '%s', wingbeat %ld at t = %g ms: %s; left out",
                       id, r.wb[i].wingbeat, r.wb[i].t_start_ms, r.why[i]);
                continue;
            }
            out->n_cubic_tested += (size_t)r.wb[i].n_cubic_tested;
            out->n_cubic_kept += (size_t)r.wb[i].n_cubic_kept;
            r.wb[kept++] = r.wb[i];
            seq_kept++;
        }
        if (seq_kept == 0 && p->n > 0) out->n_seq_none++;
    }
    out->n = kept;
    out->wb = r.wb;
    out->coef = r.coef;
    free_run(&r, o->threads);
    if (kept == 0) {
        bem_harmonics_free(out);
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "no wingbeat could be made from the %zu frames of %zu sequence%s",
                             f->n, f->n_seq, f->n_seq == 1 ? "" : "s");
    }
    return BEM_OK;
}
