/*
 * Chordwise scan of the quasi-steady reference point (the paper's fig. 7).
 *
 * The point at chord fraction f of an element is r e_s + (x_LE - f c) e_c
 * (MODEL.md §4); its position, and so its velocity, is affine in f, while
 * e_c and n do not depend on f. Two engines with their reference points at
 * the leading (f = 0) and trailing edge (f = 1) therefore give the relative
 * flow w_c(f), w_n(f) = w(0) + f (w(1) - w(0)) of every element exactly, and
 * all the reference points of a scan cost two element evaluations (one per
 * engine) per element and time step. The added-mass term and the measured force do not
 * depend on f (the added-mass point is fixed at half chord) and are taken
 * from the data set.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis.h"
#include "bemfit/parallel.h"

/* Wingbeats per work item: blocks are reduced in order, so the sums and
 * hence the scan do not depend on the thread count or the schedule. */
#define BLOCK 32
/* Blocks handed to the workers between two progress reports. */
#define ROUND 16

enum { NQ = 6 }; /* normal-equation sums per f: A00 A01 A11 b0 b1 yy */

typedef struct {
    bem_engine *le, *te;
    bem_element *el0, *el1; /* 2 n_e each */
    double *acc;            /* 10 x nf: Sigma_Pa (3), Sigma_D0 (3) of one wingbeat, SoA,
                             * then the four plane sums of one wing and step */
    bem_error err;
    int failed;
} worker;

typedef struct {
    const bem_dataset *ds;
    const bem_wingbeat *wb;
    const double *f;
    size_t nf;
    bem_sampler *sm;
    int n_t, n_e;
    worker *w;
    double *block;       /* n_blocks x NQ x nf */
    size_t first_block;  /* of the current round */
} scan_ctx;

/* Sigma_Pa^LR and Sigma_D0^LR (mN) of one wingbeat at every f.
 *
 * All elements of a wing at an instant have e_c and n in the plane normal
 * to the span axis (they differ only by the pitch about it, MODEL.md §2), so
 * in a basis (u1, u2) of that plane each force term has two components: the
 * innermost loop accumulates four sums instead of six, and the lab vectors
 * are formed once per wing and step. */
static int wingbeat_sums(scan_ctx *c, worker *w, const bem_wingbeat *wb)
{
    const size_t nf = c->nf, ne = (size_t)c->n_e;
    double *restrict pa = w->acc, *restrict d0 = w->acc + 3 * nf;
    double *restrict a1 = w->acc + NQ * nf, *restrict a2 = a1 + nf, *restrict c1 = a2 + nf,
           *restrict c2 = c1 + nf;
    memset(w->acc, 0, NQ * nf * sizeof *w->acc);
    const double *restrict f = c->f;
    for (int tau = 0; tau < c->n_t; tau++) {
        bem_kin k;
        bem_kin_sample(wb, c->sm, tau, &k);
        if (bem_engine_span(w->le, wb, &k, w->el0, &w->err) != BEM_OK ||
            bem_engine_span(w->te, wb, &k, w->el1, &w->err) != BEM_OK)
            return 0;
        for (size_t side = 0; side < 2; side++) {
            const bem_element *e0 = w->el0 + side * ne, *e1 = w->el1 + side * ne;
            const double *u1 = e0[0].e_c, *u2 = e0[0].n;
            memset(a1, 0, 4 * nf * sizeof *a1);
            for (size_t j = 0; j < ne; j++) {
                const bem_element *a = &e0[j], *b = &e1[j];
                /* 1/2 rho c dr in mN s^2 m^-2, so that q U is the prefactor of
                 * sigma_Pa = q U w_n n and sigma_D0 = q U u (MODEL.md §6). */
                const double q = 0.5 * wb->rho * a->c * a->dr * 1e3;
                const double wc0 = a->w_c, dwc = b->w_c - a->w_c;
                const double wn0 = a->w_n, dwn = b->w_n - a->w_n;
                const double n1 = a->n[0] * u1[0] + a->n[1] * u1[1] + a->n[2] * u1[2];
                const double n2 = a->n[0] * u2[0] + a->n[1] * u2[1] + a->n[2] * u2[2];
                const double e1c = a->e_c[0] * u1[0] + a->e_c[1] * u1[1] + a->e_c[2] * u1[2];
                const double e2c = a->e_c[0] * u2[0] + a->e_c[1] * u2[1] + a->e_c[2] * u2[2];
                /* Innermost over f: every f has its own accumulator, so the
                 * loop has no reduction and vectorises without reassociation. */
                for (size_t i = 0; i < nf; i++) {
                    const double wc = wc0 + f[i] * dwc, wn = wn0 + f[i] * dwn;
                    const double qu = q * sqrt(wc * wc + wn * wn), qn = qu * wn, qc = qu * wc;
                    a1[i] += qn * n1;
                    a2[i] += qn * n2;
                    c1[i] += qc * e1c;
                    c2[i] += qc * e2c;
                }
            }
            for (size_t i = 0; i < nf; i++)
                for (int x = 0; x < 3; x++) {
                    const double p = a1[i] * u1[x] + a2[i] * u2[x];
                    pa[(size_t)x * nf + i] += p;
                    d0[(size_t)x * nf + i] += p + c1[i] * u1[x] + c2[i] * u2[x];
                }
        }
    }
    const double inv = 1.0 / c->n_t;
    for (size_t i = 0; i < NQ * nf; i++) w->acc[i] *= inv;
    return 1;
}

static void scan_block(void *p, int wi, size_t item)
{
    scan_ctx *c = p;
    worker *w = &c->w[wi];
    const size_t blk = c->first_block + item, nf = c->nf;
    const size_t lo = blk * BLOCK, hi = lo + BLOCK < c->ds->n ? lo + BLOCK : c->ds->n;
    double *out = c->block + blk * NQ * nf;
    memset(out, 0, NQ * nf * sizeof *out);
    if (w->failed) return;
    for (size_t n = lo; n < hi; n++) {
        if (!wingbeat_sums(c, w, &c->wb[n])) {
            w->failed = 1;
            char why[BEM_ERROR_MSG_MAX];
            memcpy(why, w->err.msg, sizeof why);
            bem_error_set(&w->err, w->err.code, "chord scan: wingbeat %zu: %s", n + 1, why);
            return;
        }
        const bem_sums *s = &c->ds->sums[n];
        for (int ax = 0; ax < 3; ax++) {
            const double y = s->fmeas[ax] - (s->am[0][ax] + s->am[1][ax]);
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
    bem_sampler *sm;
} scan_state;

static void state_free(scan_state *s)
{
    bem_workers_free(s->pool);
    if (s->w)
        for (int i = 0; i < s->nt; i++) {
            bem_engine_free(s->w[i].le);
            bem_engine_free(s->w[i].te);
            free(s->w[i].el0);
            free(s->w[i].el1);
            free(s->w[i].acc);
        }
    free(s->w);
    bem_sampler_free(s->sm);
}

/* The fits at f[0..nf) into pt. */
static bem_status scan_pass(scan_state *s, const bem_dataset *ds, const bem_wingbeat *wb,
                            const bem_options *o, const double *f, size_t nf,
                            bem_chord_point *pt, bem_progress_fn progress, void *pctx,
                            size_t done0, bem_error *err)
{
    const size_t nb = (ds->n + BLOCK - 1) / BLOCK;
    scan_ctx c = {ds, wb, f, nf, s->sm, o->n_t, o->n_e, s->w, NULL, 0};
    c.block = malloc(nb * NQ * nf * sizeof *c.block);
    bem_status st = BEM_OK;
    for (int i = 0; i < s->nt && st == BEM_OK; i++) {
        free(s->w[i].acc);
        if (!(s->w[i].acc = malloc((NQ + 4) * nf * sizeof *s->w[i].acc))) st = BEM_ERR_NOMEM;
    }
    if (!c.block || st != BEM_OK) {
        free(c.block);
        return bem_error_set(err, BEM_ERR_NOMEM, "chord scan: out of memory");
    }
    for (size_t b0 = 0; b0 < nb; b0 += ROUND) {
        c.first_block = b0;
        bem_workers_run(s->pool, b0 + ROUND < nb ? ROUND : nb - b0, scan_block, &c);
        for (int i = 0; i < s->nt; i++)
            if (s->w[i].failed) {
                if (err) *err = s->w[i].err;
                free(c.block);
                return s->w[i].err.code;
            }
        if (progress) {
            const size_t hi = (b0 + ROUND) * BLOCK;
            progress(pctx, done0 + (hi < ds->n ? hi : ds->n));
        }
    }
    for (size_t i = 0; i < nf; i++) {
        double q[NQ] = {0};
        for (size_t b = 0; b < nb; b++)
            for (int k = 0; k < NQ; k++) q[k] += c.block[(b * NQ + (size_t)k) * nf + i];
        fit_point(f[i], q, 3 * ds->n, &pt[i]);
    }
    free(c.block);
    return BEM_OK;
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

void bem_chordscan_free(bem_chordscan_result *r)
{
    if (!r) return;
    free(r->pt);
    memset(r, 0, sizeof *r);
}

bem_status bem_chordscan_run(const bem_dataset *ds, const bem_wingbeat *wb,
                             const bem_options *base, const bem_wing_shape *shape, double step,
                             bem_progress_fn progress, void *progress_ctx,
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
    if (ds->n < 2)
        return bem_error_set(err, BEM_ERR_RANK, "chord scan: %zu wingbeat: nothing to fit",
                             ds->n);
    bem_status st = bem_options_check(base, err);
    if (st != BEM_OK) return st;
    scan_state s = {.nt = base->threads};
    bem_options o = *base;
    o.threads = 1;
    s.sm = bem_sampler_new(o.n_t);
    s.w = calloc((size_t)s.nt, sizeof *s.w);
    if (!s.sm || !s.w) {
        st = bem_error_set(err, BEM_ERR_NOMEM, "chord scan: out of memory");
        goto done;
    }
    for (int i = 0; i < s.nt; i++) {
        worker *w = &s.w[i];
        o.f_q = 0.0;
        if (!(w->le = bem_engine_new(&o, shape, err))) goto fail;
        o.f_q = 1.0;
        if (!(w->te = bem_engine_new(&o, shape, err))) goto fail;
        w->el0 = malloc(2 * (size_t)o.n_e * sizeof *w->el0);
        w->el1 = malloc(2 * (size_t)o.n_e * sizeof *w->el1);
        if (!w->el0 || !w->el1) {
            st = bem_error_set(err, BEM_ERR_NOMEM, "chord scan: out of memory");
            goto done;
        }
    }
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
    r->n_obs = 3 * ds->n;
    st = scan_pass(&s, ds, wb, base, f, n, r->pt, progress, progress_ctx, 0, err);
    free(f);
    if (st != BEM_OK) goto done;

    /* Refine each optimum on a grid of BEM_CHORDSCAN_TOL spacing over the
     * two coarse intervals around it: all three grids in one more pass. */
    const int per = (int)floor(r->step / BEM_CHORDSCAN_TOL + 0.5);
    double fine[3 * 1001];
    size_t nfine = 0, at[3], len[3];
    for (int which = 0; which < 3; which++) {
        const double c0 = r->pt[argmin(r->pt, n, which)].f;
        /* Criteria with the same coarse optimum share one fine grid. */
        int same = -1;
        for (int k = 0; k < which && same < 0; k++)
            if (r->pt[argmin(r->pt, n, k)].f == c0) same = k;
        if (same >= 0) {
            at[which] = at[same];
            len[which] = len[same];
            continue;
        }
        at[which] = nfine;
        for (int k = -per; k <= per && per > 1; k++) {
            const double x = c0 + k * BEM_CHORDSCAN_TOL;
            if (x < -1e-12 || x > 1.0 + 1e-12) continue;
            fine[nfine++] = x < 0.0 ? 0.0 : x > 1.0 ? 1.0 : x;
        }
        len[which] = nfine - at[which];
    }
    bem_chord_point *fp = NULL;
    if (nfine) {
        fp = malloc(nfine * sizeof *fp);
        if (!fp) {
            st = bem_error_set(err, BEM_ERR_NOMEM, "chord scan: out of memory");
            goto done;
        }
        st = scan_pass(&s, ds, wb, base, fine, nfine, fp, progress, progress_ctx, ds->n, err);
        if (st != BEM_OK) {
            free(fp);
            goto done;
        }
    }
    bem_chord_point *opt[3] = {&r->opt, &r->opt_free, &r->opt_1};
    for (int which = 0; which < 3; which++) {
        const bem_chord_point *best = &r->pt[argmin(r->pt, n, which)];
        if (len[which]) {
            const bem_chord_point *cand = &fp[at[which] + argmin(fp + at[which], len[which], which)];
            if (crit(cand, which) <= crit(best, which)) best = cand;
        }
        *opt[which] = *best;
    }
    free(fp);
    goto done;
fail:
    st = err ? err->code : BEM_ERR_NOMEM;
done:
    state_free(&s);
    if (st != BEM_OK) bem_chordscan_free(r);
    return st;
}
