/*
 * Chordwise scan of the quasi-steady reference point (the paper's fig. 7).
 *
 * The point at chord fraction f of an element is r e_s + (x_LE - f c) e_c
 * (MODEL.md §4); its position, and so its velocity, is affine in f, while
 * e_c and n do not depend on f. The engine's flow at the leading and the
 * trailing edge (bem_engine_chord_span) therefore gives the relative flow
 * w(f) = w(0) + f (w(1) - w(0)) of every element exactly: the kinematics of
 * a time step are taken once for all the points of a pass, and each point
 * costs one square root per element and step. The added-mass term and the
 * measured force do not depend on f (the added-mass point is fixed at half
 * chord) and are taken from the data set.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/chordscan.h"
#include "bemfit/core/array.h"
#include "bemfit/core/error.h"
#include "bemfit/core/parallel.h"
#include "bemfit/core/simd.h"
#include "bemfit/engine/blade.h"
#include "bemfit/fit/normeq.h"
#include "bemfit/io/dataset.h"
#include "bemfit/kin/wing.h"
#include "bemfit/kin/wingbeat.h"

/* Wingbeats per work item: blocks are reduced in order, so the sums and
 * hence the scan do not depend on the thread count or the schedule. */
#define BLOCK 32
/* Blocks handed to the workers between two progress reports. */
#define ROUND 16

enum { NQ = 6 }; /* normal-equation sums per f: A00 A01 A11 b0 b1 yy */
enum { LANES = 8 }; /* doubles in the widest vector register (512 bits) */

typedef struct {
    bem_engine *eng;
    double *acc;           /* 10 x nf: Sigma_Pa (3), Sigma_D0 (3) of one wingbeat, SoA,
                            * then the four plane sums of one wing and step */
    const double *f;       /* of the pass in progress, nf */
    size_t nf;
    bem_error err;
    int failed;
} worker;

typedef struct {
    size_t n;
    const bem_wingbeat *wb;
    const double *f;
    size_t nf;
    int n_t;
    worker *w;
    double *block;       /* n_blocks x NQ x nf */
    size_t first_block;  /* of the current round */
} scan_ctx;

/* f values whose four plane sums stay in registers while the elements of a
 * step are added: one 512-bit or two 256-bit vectors per sum (more spill
 * the 256-bit registers). */
enum { TILE = 8 };

/* The four plane sums of one wing and step (see wing_step_sums) at the nf
 * (<= TILE) points f, element after element: the order of every f's sums is
 * the elements' whatever the tiling. */
static inline void plane_tile(size_t ne, const bem_chord_element *el, size_t nf,
                              const double *restrict f, double *restrict p1,
                              double *restrict p2, double *restrict d1, double *restrict d2)
{
    for (size_t j = 0; j < ne; j++) {
        /* n = (s, c) and w_c e_c = w_c (c, -s), times q: the constant factors
         * of the element, so that each f costs one product per sum. */
        const double wc2 = el[j].w_c * el[j].w_c, wn0 = el[j].w_n, dwn = el[j].dw_n;
        const double qc = el[j].q * el[j].c, qs = el[j].q * el[j].s;
        const double n1 = qs, n2 = qc, e1 = qc * el[j].w_c, e2 = -(qs * el[j].w_c);
        for (size_t i = 0; i < nf; i++) {
            const double wn = wn0 + f[i] * dwn;
            const double U = sqrt(wc2 + wn * wn), un = U * wn;
            p1[i] += un * n1;
            p2[i] += un * n2;
            d1[i] += U * e1;
            d2[i] += U * e2;
        }
    }
}

/* One wing at one step: its Sigma_Pa and Sigma_D0 terms at every f added to
 * pa and d0 (lab axes, SoA by axis). In the basis (u1, u2) of the wing's
 * plane every force term has two components, so the innermost loop keeps
 * four sums at each f instead of six, p = sum q U w_n n and d = sum q U w_c
 * e_c (sigma_D0 = p + d), and the lab vectors are formed once. Innermost
 * over f: every f has its own accumulator, so the loop has no reduction and
 * vectorises without reassociation; TILE of them at a time, in registers
 * across the elements, so that the loop is bound by its square roots rather
 * than by loading and storing the sums. Nearly the whole cost of a scan, and
 * about four times faster with 512-bit vectors than with the x86-64
 * baseline's 128-bit ones: compiled for three instruction sets. */
BEM_CLONES_AVX512
static void wing_step_sums(size_t ne, const bem_chord_element *el, const double u[2][3],
                           size_t nf, const double *restrict f, double *restrict plane,
                           double *restrict pa, double *restrict d0)
{
    double *restrict p1 = plane, *restrict p2 = p1 + nf, *restrict d1 = p2 + nf,
           *restrict d2 = d1 + nf;
    size_t i0 = 0;
    for (; i0 + TILE <= nf; i0 += TILE) {
        double t1[TILE] = {0}, t2[TILE] = {0}, t3[TILE] = {0}, t4[TILE] = {0};
        plane_tile(ne, el, TILE, f + i0, t1, t2, t3, t4);
        memcpy(p1 + i0, t1, sizeof t1);
        memcpy(p2 + i0, t2, sizeof t2);
        memcpy(d1 + i0, t3, sizeof t3);
        memcpy(d2 + i0, t4, sizeof t4);
    }
    const size_t rest = nf - i0;
    for (double *p = p1; p <= d2; p += nf) memset(p + i0, 0, rest * sizeof *p);
    plane_tile(ne, el, rest, f + i0, p1 + i0, p2 + i0, d1 + i0, d2 + i0);
    for (size_t x = 0; x < 3; x++) {
        const double a = u[0][x], b = u[1][x];
        double *restrict px = pa + x * nf, *restrict dx = d0 + x * nf;
        for (size_t i = 0; i < nf; i++) {
            const double p = p1[i] * a + p2[i] * b;
            px[i] += p;
            dx[i] += p + d1[i] * a + d2[i] * b;
        }
    }
}

/* bem_chord_visit_fn: one time step into the worker's sums. */
static void visit_step(void *p, const double basis[2][2][3], const bem_chord_element *el)
{
    worker *w = p;
    const size_t nf = w->nf, ne = (size_t)bem_engine_options(w->eng)->n_e;
    for (size_t side = 0; side < 2; side++)
        wing_step_sums(ne, el + side * ne, basis[side], nf, w->f, w->acc + NQ * nf, w->acc,
                       w->acc + 3 * nf);
}

/* Sigma_Pa^LR and Sigma_D0^LR (mN) of one wingbeat at every f (MODEL.md §6)
 * into w->acc, and y = F_meas - Sigma_A^LR, which does not depend on f. */
static int wingbeat_sums(scan_ctx *c, worker *w, const bem_wingbeat *wb, double y[3])
{
    const size_t nf = c->nf;
    bem_sums s;
    memset(w->acc, 0, NQ * nf * sizeof *w->acc);
    if (bem_engine_chord_sweep(w->eng, wb, visit_step, w, &s, &w->err) != BEM_OK) return 0;
    const double inv = 1.0 / c->n_t;
    int finite = 1;
    for (size_t i = 0; i < NQ * nf; i++) {
        w->acc[i] *= inv;
        finite &= isfinite(w->acc[i]) != 0;
    }
    if (!finite) {
        bem_error_set(&w->err, BEM_ERR_NUMERIC, "blade-element sums are not finite");
        return 0;
    }
    for (int ax = 0; ax < 3; ax++) y[ax] = s.fmeas[ax] - (s.am[0][ax] + s.am[1][ax]);
    return 1;
}

bem_status bem_chord_sums(bem_engine *eng, const bem_wingbeat *wb, size_t nf, const double *f,
                          double *scratch, double *out, bem_error *err)
{
    worker w = {.eng = eng, .acc = scratch, .f = f, .nf = nf};
    scan_ctx c = {.nf = nf, .n_t = bem_engine_options(eng)->n_t};
    double y[3];
    if (!wingbeat_sums(&c, &w, wb, y)) {
        if (err) *err = w.err;
        return w.err.code;
    }
    for (size_t i = 0; i < nf; i++)
        for (size_t k = 0; k < 6; k++) out[6 * i + k] = scratch[k * nf + i];
    return BEM_OK;
}

static void scan_block(void *p, int wi, size_t item)
{
    scan_ctx *c = p;
    worker *w = &c->w[wi];
    const size_t blk = c->first_block + item, nf = c->nf;
    const size_t lo = blk * BLOCK, hi = lo + BLOCK < c->n ? lo + BLOCK : c->n;
    double *out = c->block + blk * NQ * nf;
    memset(out, 0, NQ * nf * sizeof *out);
    if (w->failed) return;
    for (size_t n = lo; n < hi; n++) {
        double yv[3];
        if (!wingbeat_sums(c, w, &c->wb[n], yv)) {
            w->failed = 1;
            bem_error_prefix(&w->err, w->err.code, "chord scan: wingbeat %zu", n + 1);
            return;
        }
        for (int ax = 0; ax < 3; ax++) {
            const double y = yv[ax];
            const double *xp = w->acc + (size_t)ax * nf, *xd = w->acc + (size_t)(3 + ax) * nf;
            for (size_t i = 0; i < nf; i++) {
                out[0 * nf + i] += xp[i] * xp[i];
                out[1 * nf + i] += xp[i] * xd[i];
                out[2 * nf + i] += xd[i] * xd[i];
                out[3 * nf + i] += xp[i] * y;
                out[4 * nf + i] += xd[i] * y;
                out[5 * nf + i] += y * y;
            }
        }
    }
}

/* Fits at one f from the summed normal equations, through the solver of
 * the subsampling (bem_normeq_solve) with a single group. */
static void fit_point(double f, const double q[NQ], size_t n_obs, bem_chord_point *pt)
{
    double a2[4] = {q[0], q[1], q[1], q[2]}, b2[2] = {q[3], q[4]}, yy = q[5];
    size_t no = n_obs;
    bem_normeq ne = {.p = 2, .n_groups = 1, .xtx = a2, .xty = b2, .yty = &yy, .n_obs = &no};
    bem_normeq_fit r;
    pt->f = f;
    if (bem_normeq_solve(&ne, NULL, 0, &r, NULL) == BEM_OK) {
        pt->c_pa = r.beta[0];
        pt->c_d0 = r.beta[1];
        pt->mse = r.mse;
    } else {
        pt->c_pa = pt->c_d0 = pt->mse = (double)NAN;
    }
    ne.nonneg[1] = 1;
    if (bem_normeq_solve(&ne, NULL, 0, &r, NULL) == BEM_OK) {
        pt->c_pa_c = r.beta[0];
        pt->c_d0_c = r.beta[1];
        pt->mse_c = r.mse;
        pt->constrained = r.clamped[1];
    } else {
        pt->c_pa_c = pt->c_d0_c = pt->mse_c = (double)NAN;
        pt->constrained = 0;
    }
    bem_normeq one = {.p = 1, .n_groups = 1, .xtx = a2, .xty = b2, .yty = &yy, .n_obs = &no};
    if (bem_normeq_solve(&one, NULL, 0, &r, NULL) == BEM_OK) {
        pt->c_pa_1 = r.beta[0];
        pt->mse_1 = r.mse;
    } else {
        pt->c_pa_1 = pt->mse_1 = (double)NAN;
    }
}

typedef struct {
    int nt;
    worker *w;
    bem_workers *pool;
} scan_state;

static void state_free(scan_state *s)
{
    bem_workers_free(s->pool);
    if (s->w)
        for (int i = 0; i < s->nt; i++) {
            bem_engine_free(s->w[i].eng);
            free(s->w[i].acc);
        }
    free(s->w);
}

/* The fits at f[0..nf) into pt. The points are padded to a multiple of
 * LANES with copies of the last one, so that the loops over them run in
 * whole vectors. */
static bem_status scan_pass(scan_state *s, size_t n, const bem_wingbeat *wb,
                            const bem_options *o, const double *f, size_t nf,
                            bem_chord_point *pt, bem_progress_fn progress, void *pctx,
                            size_t done0, bem_error *err)
{
    const size_t nb = (n + BLOCK - 1) / BLOCK, np = (nf + LANES - 1) / LANES * LANES;
    double *fp = malloc(np * sizeof *fp);
    scan_ctx c = {n, wb, fp, np, o->n_t, s->w, NULL, 0};
    c.block = malloc(nb * NQ * np * sizeof *c.block);
    bem_status st = BEM_OK;
    for (int i = 0; i < s->nt && st == BEM_OK; i++) {
        s->w[i].f = fp;
        s->w[i].nf = np;
        free(s->w[i].acc);
        if (!(s->w[i].acc = malloc((NQ + 4) * np * sizeof *s->w[i].acc))) st = BEM_ERR_NOMEM;
    }
    if (!fp || !c.block || st != BEM_OK) {
        st = bem_error_set(err, BEM_ERR_NOMEM, "chord scan: out of memory");
        goto done;
    }
    for (size_t i = 0; i < np; i++) fp[i] = f[i < nf ? i : nf - 1];
    for (size_t b0 = 0; b0 < nb; b0 += ROUND) {
        c.first_block = b0;
        bem_workers_run(s->pool, b0 + ROUND < nb ? ROUND : nb - b0, scan_block, &c);
        for (int i = 0; i < s->nt; i++)
            if (s->w[i].failed) {
                if (err) *err = s->w[i].err;
                st = s->w[i].err.code;
                goto done;
            }
        if (progress) {
            const size_t hi = (b0 + ROUND) * BLOCK;
            progress(pctx, done0 + (hi < n ? hi : n));
        }
    }
    for (size_t i = 0; i < nf; i++) {
        double q[NQ] = {0};
        for (size_t b = 0; b < nb; b++)
            for (int k = 0; k < NQ; k++) q[k] += c.block[(b * NQ + (size_t)k) * np + i];
        fit_point(f[i], q, 3 * n, &pt[i]);
    }
done:
    free(fp);
    free(c.block);
    return st;
}

static double crit(const bem_chord_point *p, int which)
{
    const double v = which == 0 ? p->mse_c : which == 1 ? p->mse : p->mse_1;
    return isnan(v) ? (double)INFINITY : v;
}

static size_t argmin(const bem_chord_point *pt, size_t n, int which)
{
    size_t best = 0;
    for (size_t i = 1; i < n; i++)
        if (crit(&pt[i], which) < crit(&pt[best], which)) best = i;
    return best;
}

/* The fine grid: f = k / FINE, k = 0..FINE. */
#define FINE ((size_t)(1.0 / BEM_CHORDSCAN_TOL + 0.5))
/* Half width, in fine steps, of the first search window. */
#define HALF 2

/* Where the minimum of criterion `which` lies between the neighbours of the
 * coarse optimum i0: the vertex of the parabola through the three points
 * (within half a coarse step of i0), or i0 itself at an end of the scan. */
static double predict(const bem_chord_point *pt, size_t n, size_t i0, int which)
{
    if (i0 == 0 || i0 + 1 == n) return pt[i0].f;
    const double ym = crit(&pt[i0 - 1], which), y0 = crit(&pt[i0], which),
                 yp = crit(&pt[i0 + 1], which), den = ym - 2.0 * y0 + yp;
    if (!isfinite(ym) || !isfinite(yp) || !(den > 0.0)) return pt[i0].f;
    return pt[i0].f + 0.5 * (pt[i0 + 1].f - pt[i0].f) * (ym - yp) / den;
}

static size_t fine_index(double f) { return (size_t)floor(f * (double)FINE + 0.5); }

/* A search window [lo, hi] of fine indices inside the bracket [blo, bhi],
 * and how far each end moves when it has to (doubling each time). */
typedef struct {
    size_t lo, hi, blo, bhi, grow_lo, grow_hi;
} window;

static size_t window_best(const window *w, const bem_chord_point *fp, int which)
{
    return w->lo + argmin(fp + w->lo, w->hi - w->lo + 1, which);
}

/* Each optimum of the coarse scan r located on the fine grid. The minimum
 * lies between the coarse optimum's neighbours (the bracket); the MSE is
 * smooth in f, so the vertex of the parabola through the three coarse
 * points predicts it to well under a fine step, and a window of 2 HALF + 1
 * fine points around the vertex is evaluated in one more pass. A window
 * whose least point is at an end short of the bracket is widened there, by
 * twice as much each time, and the new points evaluated in a further pass,
 * until every minimum is inside its window or at the bracket: a few points
 * per criterion instead of the whole bracket, and as a rule one pass. */
static bem_status refine(scan_state *s, size_t n_wb, const bem_wingbeat *wb,
                         const bem_options *o, bem_chordscan_result *r, bem_progress_fn progress,
                         void *pctx, bem_error *err)
{
    const size_t n = r->n;
    bem_chord_point *fp = malloc((FINE + 1) * sizeof *fp), *tmp = malloc((FINE + 1) * sizeof *tmp);
    double *f = malloc((FINE + 1) * sizeof *f);
    size_t *idx = malloc((FINE + 1) * sizeof *idx);
    unsigned char *have = calloc(FINE + 1, 1);
    bem_status st = BEM_OK;
    if (!fp || !tmp || !f || !idx || !have) {
        st = bem_error_set(err, BEM_ERR_NOMEM, "chord scan: out of memory");
        goto done;
    }
    /* Coarse points on the fine grid are not computed again. */
    for (size_t i = 0; i < n; i++)
        if (FINE * i % (n - 1) == 0) {
            fp[FINE * i / (n - 1)] = r->pt[i];
            have[FINE * i / (n - 1)] = 1;
        }
    window w[3];
    for (int which = 0; which < 3; which++) {
        const size_t i0 = argmin(r->pt, n, which), c = fine_index(predict(r->pt, n, i0, which));
        w[which].blo = fine_index(r->pt[i0 > 0 ? i0 - 1 : 0].f);
        w[which].bhi = fine_index(r->pt[i0 + 1 < n ? i0 + 1 : i0].f);
        w[which].lo = c > w[which].blo + HALF ? c - HALF : w[which].blo;
        w[which].hi = c + HALF < w[which].bhi ? c + HALF : w[which].bhi;
        w[which].grow_lo = w[which].grow_hi = HALF;
    }
    for (int pass = 0;; pass++) {
        size_t nf = 0;
        for (int which = 0; which < 3; which++)
            for (size_t k = w[which].lo; k <= w[which].hi; k++)
                if (!have[k]) {
                    have[k] = 2; /* listed */
                    idx[nf] = k;
                    f[nf++] = (double)k / (double)FINE;
                }
        if (!nf) break;
        st = scan_pass(s, n_wb, wb, o, f, nf, tmp, pass ? NULL : progress, pctx, n_wb, err);
        if (st != BEM_OK) goto done;
        for (size_t i = 0; i < nf; i++) {
            fp[idx[i]] = tmp[i];
            have[idx[i]] = 1;
        }
        for (int which = 0; which < 3; which++) {
            window *v = &w[which];
            const size_t best = window_best(v, fp, which);
            if (best == v->lo && v->lo > v->blo) {
                v->lo = v->lo > v->blo + v->grow_lo ? v->lo - v->grow_lo : v->blo;
                v->grow_lo *= 2;
            }
            if (best == v->hi && v->hi < v->bhi) {
                v->hi = v->hi + v->grow_hi < v->bhi ? v->hi + v->grow_hi : v->bhi;
                v->grow_hi *= 2;
            }
        }
    }
    bem_chord_point *opt[3] = {&r->opt, &r->opt_free, &r->opt_1};
    for (int which = 0; which < 3; which++) {
        const bem_chord_point *best = &r->pt[argmin(r->pt, n, which)];
        const bem_chord_point *cand = &fp[window_best(&w[which], fp, which)];
        if (crit(cand, which) <= crit(best, which)) best = cand;
        *opt[which] = *best;
    }
done:
    BEM_FREE(fp, tmp, f, idx, have);
    return st;
}

void bem_chordscan_free(bem_chordscan_result *r)
{
    if (!r) return;
    free(r->pt);
    memset(r, 0, sizeof *r);
}

bem_status bem_chordscan_run(size_t n_wb, const bem_wingbeat *wb,
                             const bem_options *base, const bem_wing_shape *shape, double step,
                             int refine_optima, bem_progress_fn progress, void *progress_ctx,
                             bem_chordscan_result *r, bem_error *err)
{
    memset(r, 0, sizeof *r);
    if (!wb)
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "chord scan: needs the kinematics of every wingbeat; a sums table "
                             "has its reference point fixed when it was written");
    if (!(step >= BEM_CHORDSCAN_TOL && step <= 0.5))
        return bem_error_set(err, BEM_ERR_RANGE, "chord scan: step %g, expected %g..0.5", step,
                             BEM_CHORDSCAN_TOL);
    if (n_wb < 2)
        return bem_error_set(err, BEM_ERR_RANK, "chord scan: %zu wingbeat: nothing to fit",
                             n_wb);
    bem_status st = bem_options_check(base, err);
    if (st != BEM_OK) return st;
    scan_state s = {.nt = base->threads};
    bem_options o = *base;
    o.threads = 1;
    s.w = calloc((size_t)s.nt, sizeof *s.w);
    if (!s.w) {
        st = bem_error_set(err, BEM_ERR_NOMEM, "chord scan: out of memory");
        goto done;
    }
    for (int i = 0; i < s.nt; i++)
        if (!(s.w[i].eng = bem_engine_new(&o, shape, err))) goto fail;
    if (!(s.pool = bem_workers_new(s.nt, err))) goto fail;

    const size_t n = (size_t)floor(1.0 / step + 0.5) + 1;
    double *f = malloc(n * sizeof *f);
    r->pt = malloc(n * sizeof *r->pt);
    if (!f || !r->pt) {
        free(f);
        st = bem_error_set(err, BEM_ERR_NOMEM, "chord scan: out of memory");
        goto done;
    }
    for (size_t i = 0; i < n; i++) f[i] = (double)i / (double)(n - 1);
    r->n = n;
    r->step = 1.0 / (double)(n - 1);
    r->n_obs = 3 * n_wb;
    st = scan_pass(&s, n_wb, wb, base, f, n, r->pt, progress, progress_ctx, 0, err);
    free(f);
    if (st != BEM_OK) goto done;

    if (refine_optima) {
        r->tol = BEM_CHORDSCAN_TOL;
        st = refine(&s, n_wb, wb, base, r, progress, progress_ctx, err);
    } else {
        r->tol = r->step;
        r->opt = r->pt[argmin(r->pt, n, 0)];
        r->opt_free = r->pt[argmin(r->pt, n, 1)];
        r->opt_1 = r->pt[argmin(r->pt, n, 2)];
    }
    goto done;
fail:
    st = err ? err->code : BEM_ERR_NOMEM;
done:
    state_free(&s);
    if (st != BEM_OK) bem_chordscan_free(r);
    return st;
}
