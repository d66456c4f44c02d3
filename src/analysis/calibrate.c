/* The parametric check of the intervals on the data's own design
 * (calibrate.h): the residuals' noise model, the linearised response of the
 * sums to the body's translation, and the replicas with their verdict. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/calibrate.h"
#include "bemfit/core/array.h"
#include "bemfit/core/parallel.h"
#include "bemfit/core/rng.h"
#include "bemfit/kin/rotation.h"

#define MN 1e3 /* N to mN */

void bem_calibrate_opts_default(bem_calibrate_opts *o)
{
    o->reps = BEM_CALIBRATE_REPS;
    o->seed = BEM_CALIBRATE_SEED;
    o->threads = 1;
}

void bem_wilson95(long k, long n, double *lo, double *hi)
{
    const double z = BEM_Z95, p = (double)k / (double)n, z2n = z * z / (double)n;
    const double c = (p + z2n / 2.0) / (1.0 + z2n);
    const double h = z * sqrt(p * (1.0 - p) / (double)n + z2n / (4.0 * (double)n)) / (1.0 + z2n);
    *lo = fmax(0.0, c - h);
    *hi = fmin(1.0, c + h);
}

/* ---- the order along the sequences ---- */

/* order: every row once, each sequence's successive wingbeats together and
 * in order; chained[k] = 1 when order[k] is the wingbeat right after
 * order[k - 1] (ds->prev, io/dataset.h), so that it inherits its state. */
static bem_status seq_order(const bem_dataset *ds, size_t *order, unsigned char *chained,
                            bem_error *err)
{
    if (!ds->prev)
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "calibration needs the kinematics of every wingbeat (a wingbeat "
                             "table, not a sums table)");
    long *next = malloc(ds->n * sizeof *next);
    if (!next) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for the sequence order");
    for (size_t i = 0; i < ds->n; i++) next[i] = -1;
    for (size_t i = 0; i < ds->n; i++)
        if (ds->prev[i] >= 0) next[ds->prev[i]] = (long)i;
    size_t k = 0;
    for (size_t i = 0; i < ds->n; i++) {
        if (ds->prev[i] >= 0) continue;
        for (long j = (long)i; j >= 0; j = next[j]) {
            chained[k] = j != (long)i;
            order[k++] = (size_t)j;
        }
    }
    free(next);
    return BEM_OK;
}

/* ---- the noise model ---- */

/* The residual of row i in body axes (MODEL.md §7: F_meas - model force). */
static void residual_body(const bem_design *d, const bem_model *m, const bem_fit *f, size_t i,
                          double out[3])
{
    double fm[3], e[3];
    bem_fit_predict(d, m, f, i, fm);
    for (int ax = 0; ax < 3; ax++) e[ax] = d->sums[i].fmeas[ax] - fm[ax];
    bem_lab_to_body(d->sums[i].att_mean, e, out);
}

bem_status bem_noise_model_estimate(const bem_dataset *ds, const bem_model *m, const bem_fit *f,
                                    bem_noise_model *nm, bem_error *err)
{
    memset(nm, 0, sizeof *nm);
    if (ds->n < BEM_CALIBRATE_MIN_WINGBEATS)
        return bem_error_set(err, BEM_ERR_RANGE,
                             "%zu wingbeats: a noise model needs at least %d", ds->n,
                             BEM_CALIBRATE_MIN_WINGBEATS);
    bem_design d;
    double *terms = NULL;
    bem_status st = bem_design_from_dataset(ds, 0, NULL, &d, &terms, err);
    size_t *order = malloc(ds->n * sizeof *order);
    unsigned char *chained = malloc(ds->n);
    double *e = malloc(ds->n * 3 * sizeof *e);
    if (st == BEM_OK && (!order || !chained || !e))
        st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory for the residuals");
    if (st == BEM_OK) st = seq_order(ds, order, chained, err);
    if (st == BEM_OK) {
        for (size_t i = 0; i < ds->n; i++) residual_body(&d, m, f, i, e + 3 * i);
        for (size_t i = 0; i < ds->n; i++)
            for (size_t a = 0; a < 3; a++)
                for (size_t b = 0; b < 3; b++) nm->cov[3 * a + b] += e[3 * i + a] * e[3 * i + b];
        for (int k = 0; k < 9; k++) nm->cov[k] /= (double)ds->n;
        /* Lag-1 correlation pooled over the pairs, about zero (the
         * residuals' mean): no per-sequence demeaning, whose bias of about
         * -(1 + 3 phi)/n would be large for sequences of ~20 wingbeats. */
        double sxy[3] = {0}, sxx[3] = {0}, syy[3] = {0};
        for (size_t k = 1; k < ds->n; k++) {
            if (!chained[k]) continue;
            const double *x = e + 3 * order[k - 1], *y = e + 3 * order[k];
            for (int a = 0; a < 3; a++) {
                sxy[a] += x[a] * y[a];
                sxx[a] += x[a] * x[a];
                syy[a] += y[a] * y[a];
            }
            nm->pairs++;
        }
        nm->n = ds->n;
        if (nm->pairs < BEM_CALIBRATE_MIN_PAIRS)
            st = bem_error_set(err, BEM_ERR_RANGE,
                               "%zu pairs of successive wingbeats in a sequence: the noise's "
                               "correlation along a sequence needs at least %d",
                               nm->pairs, BEM_CALIBRATE_MIN_PAIRS);
        for (int a = 0; a < 3 && st == BEM_OK; a++) {
            const double q = sqrt(sxx[a] * syy[a]);
            nm->phi[a] = q > 0.0 ? fmax(-0.99, fmin(0.99, sxy[a] / q)) : 0.0;
        }
    }
    free(order);
    free(chained);
    free(e);
    free(terms);
    return st;
}

/* ---- the linearisation ---- */

/* The perturbed quantities of a replica: Sigma_Pa, Sigma_D0, Sigma_A of
 * both wings, [quantity][side][axis]. */
#define NQ 18
#define NIN 6 /* start velocity x, y, z; mean acceleration x, y, z */

struct bem_calib_lin {
    size_t n;
    int has_iv;
    size_t *order;          /* n: rows by sequence */
    unsigned char *chained; /* n, per position in order */
    double *D;              /* n x NIN x NQ: d quantity / d input, per row */
    double *Div;            /* n x 3 x NQ: the instruments / d start velocity, or NULL
                             * without instruments */
    double *minv;           /* n x 9: (m I - dF_true/da)^-1, mN^-1 m/s^2 */
    double *gv;             /* n x 9: dF_true/dv0, mN per m/s */
    double *rot;            /* n x 9: body to lab at the mean attitude */
    double *fmodel;         /* n x 3: the truth's force at the data's kinematics, mN */
    double *period;         /* n, s */
    const bem_sums *base, *base_iv;
    double c_pa, c_d0;
    int added_mass;
};

static void quantities(const bem_sums *s, double q[NQ])
{
    for (int w = 0; w < 2; w++)
        for (int ax = 0; ax < 3; ax++) {
            q[0 + 3 * w + ax] = s->pa[w][ax];
            q[6 + 3 * w + ax] = s->d0[w][ax];
            q[12 + 3 * w + ax] = s->am[w][ax];
        }
}

/* The truth's force of a change dq of the quantities (MODEL.md §7). */
static void truth_force(const bem_calib_lin *L, const double dq[NQ], double f[3])
{
    for (int ax = 0; ax < 3; ax++)
        f[ax] = L->c_pa * (dq[ax] + dq[3 + ax]) + L->c_d0 * (dq[6 + ax] + dq[9 + ax]) +
                (L->added_mass ? dq[12 + ax] + dq[15 + ax] : 0.0);
}

void bem_calib_lin_free(bem_calib_lin *L)
{
    if (!L) return;
    BEM_FREE(L->order, L->chained, L->D, L->Div, L->minv, L->gv, L->rot, L->fmodel, L->period, L);
}

/* A copy of wb into coef with the body's start velocity moved by dv (m/s)
 * and its mean acceleration by da (m/s^2): p1 += dv T, p2 += da T^2 / 2 of
 * X, Y, Z (MODEL.md §3), so the velocity is v(t) + dv + da t. */
static void perturbed(bem_wingbeat *dst, double *coef, const bem_wingbeat *src, int axis,
                      double dv, double da)
{
    bem_wingbeat_copy(dst, coef, src);
    const int K = src->q[BEM_VAR_X + axis].order;
    double *c = coef + (dst->q[BEM_VAR_X + axis].coef - coef);
    c[2 * K + 1] += dv * src->period;
    c[2 * K + 2] += 0.5 * da * src->period * src->period;
}

/* 3x3 inverse by cofactors (m I - J is diagonally dominant: m ~ 0.15 mN per
 * m/s^2, J ~ 1e-3 of it). */
static void inverse3(const double a[9], double out[9])
{
    const double c00 = a[4] * a[8] - a[5] * a[7], c01 = a[5] * a[6] - a[3] * a[8],
                 c02 = a[3] * a[7] - a[4] * a[6];
    const double det = a[0] * c00 + a[1] * c01 + a[2] * c02;
    out[0] = c00 / det;
    out[3] = c01 / det;
    out[6] = c02 / det;
    out[1] = (a[2] * a[7] - a[1] * a[8]) / det;
    out[4] = (a[0] * a[8] - a[2] * a[6]) / det;
    out[7] = (a[1] * a[6] - a[0] * a[7]) / det;
    out[2] = (a[1] * a[5] - a[2] * a[4]) / det;
    out[5] = (a[2] * a[3] - a[0] * a[5]) / det;
    out[8] = (a[0] * a[4] - a[1] * a[3]) / det;
}

/* Wingbeats evaluated per batch of perturbed copies. */
#define CHUNK 256

bem_status bem_calib_lin_build(const bem_dataset *ds, const bem_wingbeat_set *set,
                               bem_engine *eng, const bem_model *m, const bem_fit *f,
                               bem_progress_fn progress, void *progress_ctx,
                               bem_calib_lin **out, bem_error *err)
{
    *out = NULL;
    if (!set || set->n != ds->n)
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "calibration needs the kinematics of every wingbeat (a wingbeat "
                             "table, not a sums table)");
    const size_t n = ds->n;
    bem_calib_lin *L = calloc(1, sizeof *L);
    if (!L) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for the linearisation");
    L->n = n;
    L->base = ds->sums;
    L->base_iv = ds->iv;
    L->has_iv = ds->iv != NULL;
    L->c_pa = f->c_pa;
    L->c_d0 = f->c_d0;
    L->added_mass = !m->no_added_mass;
    L->order = malloc(n * sizeof *L->order);
    L->chained = malloc(n);
    L->D = malloc(n * NIN * NQ * sizeof *L->D);
    L->minv = malloc(n * 9 * sizeof *L->minv);
    L->gv = malloc(n * 9 * sizeof *L->gv);
    L->rot = malloc(n * 9 * sizeof *L->rot);
    L->fmodel = malloc(n * 3 * sizeof *L->fmodel);
    L->period = malloc(n * sizeof *L->period);
    if (L->has_iv) L->Div = malloc(n * 3 * NQ * sizeof *L->Div);
    size_t stride = 0;
    for (size_t i = 0; i < n; i++) {
        const size_t nc = bem_wingbeat_ncoef(&set->wb[i]);
        if (nc > stride) stride = nc;
    }
    const size_t per = NIN, cap = CHUNK * per;
    bem_wingbeat *wb = malloc(cap * sizeof *wb), *wbv = malloc(CHUNK * 3 * sizeof *wbv);
    double *coef = malloc(cap * stride * sizeof *coef);
    bem_sums *s = malloc(cap * sizeof *s);
    bem_status st = BEM_OK;
    if (!L->order || !L->chained || !L->D || !L->minv || !L->gv || !L->rot || !L->fmodel ||
        !L->period || (L->has_iv && !L->Div) || !wb || !wbv || !coef || !s)
        st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory for the linearisation");
    if (st == BEM_OK) st = seq_order(ds, L->order, L->chained, err);
    bem_design d;
    double *terms = NULL;
    if (st == BEM_OK) st = bem_design_from_dataset(ds, 0, NULL, &d, &terms, err);
    for (size_t i0 = 0; st == BEM_OK && i0 < n; i0 += CHUNK) {
        const size_t i1 = i0 + CHUNK < n ? i0 + CHUNK : n;
        for (size_t i = i0; i < i1; i++)
            for (int k = 0; k < NIN; k++) {
                const size_t j = (i - i0) * per + (size_t)k;
                perturbed(&wb[j], coef + j * stride, &set->wb[i], k % 3,
                          k < 3 ? BEM_CALIBRATE_DV : 0.0, k < 3 ? 0.0 : BEM_CALIBRATE_DA);
            }
        size_t failed = 0;
        /* The instruments see only the start velocity (the translation is
         * frozen at s = 0): its three copies, evaluated frozen. */
        if (L->has_iv) {
            for (size_t i = i0; i < i1; i++)
                for (size_t k = 0; k < 3; k++) wbv[(i - i0) * 3 + k] = wb[(i - i0) * per + k];
            st = bem_engine_sums_frozen_batch(eng, (i1 - i0) * 3, wbv, s, &failed, err);
            if (st != BEM_OK) break;
            for (size_t i = i0; i < i1; i++) {
                double q0[NQ], q[NQ];
                quantities(&ds->iv[i], q0);
                for (int k = 0; k < 3; k++) {
                    quantities(&s[(i - i0) * 3 + (size_t)k], q);
                    for (int c = 0; c < NQ; c++)
                        L->Div[(i * 3 + (size_t)k) * NQ + (size_t)c] = (q[c] - q0[c]) / BEM_CALIBRATE_DV;
                }
            }
        }
        st = bem_engine_sums_batch(eng, (i1 - i0) * per, wb, s, &failed, err);
        if (st != BEM_OK) break;
        for (size_t i = i0; i < i1; i++) {
            double q0[NQ], q[NQ];
            quantities(&ds->sums[i], q0);
            double *Di = L->D + i * NIN * NQ;
            for (int k = 0; k < NIN; k++) {
                quantities(&s[(i - i0) * per + (size_t)k], q);
                const double h = k < 3 ? BEM_CALIBRATE_DV : BEM_CALIBRATE_DA;
                for (int c = 0; c < NQ; c++) Di[k * NQ + c] = (q[c] - q0[c]) / h;
            }
            /* dF_true/dv0 and dF_true/da, columns per input axis. */
            double ga[9], ma[9];
            for (int k = 0; k < 3; k++) {
                double fv[3], fa[3];
                truth_force(L, Di + k * NQ, fv);
                truth_force(L, Di + (3 + k) * NQ, fa);
                for (int ax = 0; ax < 3; ax++) {
                    L->gv[i * 9 + (size_t)(3 * ax + k)] = fv[ax];
                    ga[3 * ax + k] = fa[ax];
                }
            }
            const double mass = set->wb[i].mass * MN;
            for (int k = 0; k < 9; k++) ma[k] = (k % 4 == 0 ? mass : 0.0) - ga[k];
            inverse3(ma, L->minv + i * 9);
            bem_body_rotation(ds->sums[i].att_mean, L->rot + i * 9);
            bem_fit_predict(&d, m, f, i, L->fmodel + i * 3);
            L->period[i] = set->wb[i].period;
        }
        if (progress) progress(progress_ctx, i1);
    }
    free(terms);
    free(wb);
    free(wbv);
    free(coef);
    free(s);
    if (st != BEM_OK) {
        bem_calib_lin_free(L);
        return st;
    }
    *out = L;
    return BEM_OK;
}

/* The base sums q0 of one wingbeat moved by dq into s (pa, d0, am). */
static void moved(const double q0[NQ], const double dq[NQ], bem_sums *s)
{
    for (int w = 0; w < 2; w++)
        for (int ax = 0; ax < 3; ax++) {
            s->pa[w][ax] = q0[3 * w + ax] + dq[3 * w + ax];
            s->d0[w][ax] = q0[6 + 3 * w + ax] + dq[6 + 3 * w + ax];
            s->am[w][ax] = q0[12 + 3 * w + ax] + dq[12 + 3 * w + ax];
        }
}

void bem_calib_lin_replica(const bem_calib_lin *L, const double *noise_lab, bem_sums *sums,
                           bem_sums *iv, double *dv_out)
{
    double dv[3] = {0};
    for (size_t k = 0; k < L->n; k++) {
        const size_t i = L->order[k];
        if (!L->chained[k]) dv[0] = dv[1] = dv[2] = 0.0;
        if (dv_out) memcpy(dv_out + 3 * i, dv, sizeof dv);
        /* m da = noise + dF_true(dv, da): da = (m I - G_a)^-1 (noise + G_v dv). */
        double rhs[3], da[3];
        const double *u = noise_lab + 3 * i, *gv = L->gv + 9 * i;
        for (int ax = 0; ax < 3; ax++)
            rhs[ax] = u[ax] + gv[3 * ax] * dv[0] + gv[3 * ax + 1] * dv[1] + gv[3 * ax + 2] * dv[2];
        bem_mat3_vec(L->minv + 9 * i, rhs, da);
        double dq[NQ] = {0}, q0[NQ];
        const double *Di = L->D + i * NIN * NQ;
        for (int k3 = 0; k3 < 3; k3++)
            for (int c = 0; c < NQ; c++)
                dq[c] += Di[k3 * NQ + c] * dv[k3] + Di[(3 + k3) * NQ + c] * da[k3];
        quantities(&L->base[i], q0);
        bem_sums *s = &sums[i];
        moved(q0, dq, s);
        if (iv && L->has_iv) {
            double dz[NQ] = {0};
            const double *Dz = L->Div + i * 3 * NQ;
            for (int k3 = 0; k3 < 3; k3++)
                for (int c = 0; c < NQ; c++) dz[c] += Dz[k3 * NQ + c] * dv[k3];
            quantities(&L->base_iv[i], q0);
            moved(q0, dz, &iv[i]);
        }
        double df[3];
        truth_force(L, dq, df);
        for (int ax = 0; ax < 3; ax++) s->fmeas[ax] = L->fmodel[3 * i + (size_t)ax] + df[ax] + u[ax];
        for (int ax = 0; ax < 3; ax++) dv[ax] += da[ax] * L->period[i];
    }
}

/* ---- the replicas ---- */

/* Standard normal deviates by Marsaglia's polar method, two at a time. */
static void normals(bem_rng *g, double *z, size_t n)
{
    for (size_t k = 0; k < n; k += 2) {
        double u, v, q;
        do {
            u = 2.0 * bem_rng_uniform(g) - 1.0;
            v = 2.0 * bem_rng_uniform(g) - 1.0;
            q = u * u + v * v;
        } while (q >= 1.0 || q == 0.0);
        const double c = sqrt(-2.0 * log(q) / q);
        z[k] = u * c;
        if (k + 1 < n) z[k + 1] = v * c;
    }
}

/* Lower Cholesky factor of a 3x3 covariance (a zero variance gives a zero
 * column: that axis draws no noise). */
static void cholesky3(const double a[9], double l[9])
{
    memset(l, 0, 9 * sizeof *l);
    for (int j = 0; j < 3; j++) {
        double d = a[4 * j];
        for (int k = 0; k < j; k++) d -= l[3 * j + k] * l[3 * j + k];
        l[4 * j] = d > 0.0 ? sqrt(d) : 0.0;
        for (int i = j + 1; i < 3; i++) {
            double s = a[3 * i + j];
            for (int k = 0; k < j; k++) s -= l[3 * i + k] * l[3 * j + k];
            l[3 * i + j] = l[4 * j] > 0.0 ? s / l[4 * j] : 0.0;
        }
    }
}

typedef struct {
    const bem_dataset *ds;
    const bem_calib_lin *L;
    const bem_model *m;
    uint64_t seed;
    size_t first;  /* the global index of replica 0 of this run */
    int p;         /* coefficients */
    double chol_u[9], chol_e[9], phi[3]; /* stationary and innovation factors */
    /* per worker */
    bem_sums **sums, **iv;
    double **noise, **z, **dv;
    double *rec; /* per replica: BEM_CALIBRATE_NREC(p) */
    bem_progress_fn progress;
    void *progress_ctx;
    size_t reported; /* the last count the calling thread reported */
} rep_ctx;

/* The noise history of one replica, body axes drawn and turned into lab:
 * stationary at a chain's start, AR(1) along it. */
static void draw_noise(const rep_ctx *c, bem_rng *g, double *z, double *noise)
{
    const bem_calib_lin *L = c->L;
    normals(g, z, 3 * L->n);
    double u[3] = {0};
    for (size_t k = 0; k < L->n; k++) {
        const size_t i = L->order[k];
        const double *zk = z + 3 * k;
        double e[3];
        if (L->chained[k]) {
            bem_mat3_vec(c->chol_e, zk, e);
            for (int a = 0; a < 3; a++) u[a] = c->phi[a] * u[a] + e[a];
        } else {
            bem_mat3_vec(c->chol_u, zk, u);
        }
        bem_mat3_vec(L->rot + 9 * i, u, noise + 3 * i);
    }
}

static void one_replica(void *vctx, int worker, size_t r)
{
    rep_ctx *c = vctx;
    const bem_calib_lin *L = c->L;
    bem_rng g;
    uint64_t x = c->seed;
    x = bem_splitmix64(&x) ^ (uint64_t)(c->first + r);
    bem_rng_seed(&g, bem_splitmix64(&x));
    draw_noise(c, &g, c->z[worker], c->noise[worker]);
    bem_calib_lin_replica(L, c->noise[worker], c->sums[worker], c->iv[worker], c->dv[worker]);
    double mx = 0.0;
    for (size_t i = 0; i < L->n; i++) {
        const double *v = c->dv[worker] + 3 * i;
        mx = fmax(mx, sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
    }
    double *rec = c->rec + r * (size_t)BEM_CALIBRATE_NREC(c->p);
    bem_dataset view = *c->ds;
    view.sums = c->sums[worker];
    view.iv = c->iv[worker];
    bem_fit f;
    bem_error err = {0};
    rec[0] = bem_fit_dataset(&view, c->m, &f, &err) == BEM_OK && f.p == c->p;
    rec[1] = mx;
    for (int k = 0; k < c->p; k++) {
        double *q = rec + 2 + 4 * k;
        q[0] = rec[0] != 0.0 ? f.beta[k] : 0.0;
        q[1] = rec[0] != 0.0 ? f.se_u[k] : 0.0;
        q[2] = rec[0] != 0.0 ? f.lo[k] : 0.0;
        q[3] = rec[0] != 0.0 ? f.hi[k] : 0.0;
    }
    if (c->progress && worker == 0) c->progress(c->progress_ctx, c->reported = r + 1);
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The statistics of the replicas and the verdict, in replica order. */
static void summarise(const double *rec, long reps, double *scratch, bem_calibrate_result *r)
{
    const size_t nrec = (size_t)BEM_CALIBRATE_NREC(r->p);
    for (int k = 0; k < r->p; k++) {
        long n = 0, nt = 0; /* replicas; those with an s.e. */
        double s = 0.0, ss = 0.0, se = 0.0;
        for (long q = 0; q < reps; q++) {
            const double *x = rec + (size_t)q * nrec;
            if (x[0] == 0.0) continue;
            const double b = x[2 + 4 * k], e = x[3 + 4 * k], lo = x[4 + 4 * k], hi = x[5 + 4 * k];
            s += b;
            ss += b * b;
            se += e;
            if (lo <= r->truth[k] && r->truth[k] <= hi) r->covered[k]++;
            if (e > 0.0) scratch[nt++] = fabs(b - r->truth[k]) / e;
            n++;
            r->beta[(size_t)q * (size_t)r->p + (size_t)k] = b;
        }
        r->mean[k] = s / (double)n;
        r->sd[k] = n > 1 ? sqrt(fmax(0.0, (ss - s * s / (double)n) / (double)(n - 1))) : 0.0;
        r->se_mean[k] = se / (double)n;
        r->bias_se[k] = r->se_mean[k] > 0.0 ? (r->mean[k] - r->truth[k]) / r->se_mean[k] : 0.0;
        r->bias_mc[k] = r->se_mean[k] > 0.0 ? r->sd[k] / sqrt((double)n) / r->se_mean[k] : 0.0;
        r->coverage[k] = (double)r->covered[k] / (double)n;
        bem_wilson95(r->covered[k], n, &r->cover_lo[k], &r->cover_hi[k]);
        qsort(scratch, (size_t)nt, sizeof *scratch, cmp_double);
        r->q95[k] = nt > 0 ? scratch[(size_t)ceil(0.95 * (double)nt) - 1] : (double)NAN;
        r->biased[k] = fabs(r->bias_se[k]) > BEM_CALIBRATE_BIAS_SE + 2.0 * r->bias_mc[k];
        r->under[k] = r->cover_hi[k] < BEM_CALIBRATE_COVER_MIN;
        r->se_data[k] = r->fit.se_u[k];
        r->wider[k] = r->se_data[k] > BEM_CALIBRATE_SPREAD_RATIO * r->se_mean[k];
        if (r->biased[k] || r->under[k]) r->trustworthy = 0;
    }
}

static void free_buffers(rep_ctx *c, int nw)
{
    for (int w = 0; c->sums && w < nw; w++)
        BEM_FREE(c->sums[w], c->iv[w], c->noise[w], c->z[w], c->dv[w]);
    BEM_FREE(c->sums, c->iv, c->noise, c->z, c->dv);
}

bem_status bem_calibrate_replicas(const bem_dataset *ds, const bem_calib_lin *L,
                                  const bem_model *m, const bem_noise_model *nm,
                                  const bem_calibrate_opts *o, int p, size_t lo, size_t hi,
                                  bem_progress_fn progress, void *progress_ctx, double *rec,
                                  bem_error *err)
{
    if (hi > (size_t)o->reps || lo > hi)
        return bem_error_set(err, BEM_ERR_RANGE, "replicas %zu..%zu of %ld", lo, hi, o->reps);
    const int nw = o->threads;
    rep_ctx c;
    memset(&c, 0, sizeof c);
    c.ds = ds;
    c.L = L;
    c.m = m;
    c.seed = o->seed;
    c.first = lo;
    c.p = p;
    c.rec = rec;
    c.progress = progress;
    c.progress_ctx = progress_ctx;
    cholesky3(nm->cov, c.chol_u);
    double ce[9];
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            ce[3 * a + b] = nm->cov[3 * a + b] * (1.0 - nm->phi[a] * nm->phi[b]);
    cholesky3(ce, c.chol_e);
    memcpy(c.phi, nm->phi, sizeof c.phi);
    const size_t n = ds->n;
    c.sums = calloc((size_t)nw, sizeof *c.sums);
    c.iv = calloc((size_t)nw, sizeof *c.iv);
    c.noise = calloc((size_t)nw, sizeof *c.noise);
    c.z = calloc((size_t)nw, sizeof *c.z);
    c.dv = calloc((size_t)nw, sizeof *c.dv);
    int ok = c.sums && c.iv && c.noise && c.z && c.dv;
    for (int w = 0; ok && w < nw; w++) {
        c.sums[w] = malloc(n * sizeof **c.sums);
        c.noise[w] = malloc(n * 3 * sizeof **c.noise);
        c.z[w] = malloc((n * 3 + 1) * sizeof **c.z);
        c.dv[w] = malloc(n * 3 * sizeof **c.dv);
        if (ds->iv) c.iv[w] = malloc(n * sizeof **c.iv);
        ok = c.sums[w] && c.noise[w] && c.z[w] && c.dv[w] && (!ds->iv || c.iv[w]);
        if (ok) memcpy(c.sums[w], ds->sums, n * sizeof **c.sums);
        if (ok && ds->iv) memcpy(c.iv[w], ds->iv, n * sizeof **c.iv);
    }
    bem_status st = BEM_OK;
    bem_workers *pool = NULL;
    if (!ok) st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory for %d replica buffers", nw);
    else if (!(pool = bem_workers_new(nw, err))) st = BEM_ERR_NOMEM;
    if (st == BEM_OK) bem_workers_run(pool, hi - lo, one_replica, &c);
    /* The calling thread reports the replicas it fitted, and it may have
     * fitted none: the count at the end is reported whoever fitted them. */
    if (st == BEM_OK && progress && c.reported != hi - lo) progress(progress_ctx, hi - lo);
    bem_workers_free(pool);
    free_buffers(&c, nw);
    return st;
}

bem_status bem_calibrate_summarise(const bem_dataset *ds, const bem_model *m,
                                   const bem_noise_model *nm, const bem_calibrate_opts *o,
                                   const double *rec, bem_calibrate_result *r, bem_error *err)
{
    memset(r, 0, sizeof *r);
    bem_status st = bem_fit_dataset(ds, m, &r->fit, err);
    if (st != BEM_OK) return st;
    r->p = r->fit.p;
    for (int k = 0; k < r->p; k++) {
        r->names[k] = r->fit.names[k];
        r->truth[k] = r->fit.beta[k];
    }
    r->noise = *nm;
    r->trustworthy = 1;
    const size_t R = (size_t)o->reps, nrec = (size_t)BEM_CALIBRATE_NREC(r->p);
    for (size_t q = 0; q < R; q++) {
        if (rec[q * nrec] == 0.0) r->failed++;
        else r->max_dv = fmax(r->max_dv, rec[q * nrec + 1]);
    }
    r->reps = (long)R - r->failed;
    if (r->reps < 1)
        return bem_error_set(err, BEM_ERR_RANK, "no replica could be fitted (%ld failed)",
                             r->failed);
    double *scratch = malloc(R * sizeof *scratch);
    r->beta = calloc(R * (size_t)r->p, sizeof *r->beta);
    if (!scratch || !r->beta) {
        free(scratch);
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for %zu replicas", R);
    }
    summarise(rec, (long)R, scratch, r);
    free(scratch);
    return BEM_OK;
}

bem_status bem_calibrate_run(const bem_dataset *ds, const bem_calib_lin *L, const bem_model *m,
                             const bem_noise_model *nm, const bem_calibrate_opts *o,
                             bem_progress_fn progress, void *progress_ctx,
                             bem_calibrate_result *r, bem_error *err)
{
    memset(r, 0, sizeof *r);
    if (o->reps < 1)
        return bem_error_set(err, BEM_ERR_RANGE, "reps: expected at least 1, got %ld", o->reps);
    bem_fit fit;
    bem_status st = bem_fit_dataset(ds, m, &fit, err);
    if (st != BEM_OK) return st;
    const size_t R = (size_t)o->reps;
    double *rec = malloc(R * (size_t)BEM_CALIBRATE_NREC(fit.p) * sizeof *rec);
    if (!rec) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for %zu replicas", R);
    st = bem_calibrate_replicas(ds, L, m, nm, o, fit.p, 0, R, progress, progress_ctx, rec, err);
    if (st == BEM_OK) st = bem_calibrate_summarise(ds, m, nm, o, rec, r, err);
    free(rec);
    return st;
}

void bem_calibrate_free(bem_calibrate_result *r)
{
    free(r->beta);
    r->beta = NULL;
}
