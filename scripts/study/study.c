/*
 * Issue 12 study: bias and coverage of C_Pa, C_D0 estimators on simulated data.
 *
 * For every seed: simulate in memory (bem_simulate, one thread), then fit
 *
 *   ols    plain least squares, C_D0 >= 0, CR1 by sequence (= `bemfit fit`)
 *   ivf    2SLS, instruments: the sums with the body translation frozen at
 *          the start of the wingbeat (x(0) + x'(0) t), attitude as recorded
 *   ivqd   quasi-differenced (Cochrane-Orcutt) 2SLS in body axes: the AR(1)
 *          coefficient of each body axis estimated from the residuals,
 *          y~_n = y_n - phi y_{n-1}, X~_n = X_n - phi X_{n-1}, instruments
 *          Z_n - phi X_{n-1} (predetermined with respect to the innovation),
 *          first wingbeat of each sequence dropped; 3 iterations on phi
 *   ac0    analytic first-order correction, within-wingbeat channel only:
 *          X'X b = X'y - sum_n tr(H_n Sigma_n), H_n = dX_n/da (m I - J_n)^-1,
 *          Sigma_n the body-axis residual covariance turned into lab axes
 *   ac1    ac0 plus the inherited velocity: v0_n moves by T (m I - J)^-1 dF
 *          for every earlier force of the sequence (pure inertia, no
 *          controller), covariance phi^j from the residuals
 *
 * and print one line per seed and estimator: estimate, CR1 s.e. (constrained
 * as reported), the unconstrained C_D0 and its s.e., and for ivf/ivqd a
 * cluster-bootstrap (B = 499) of the unconstrained C_D0.
 *
 * Usage: study [--wingbeats N] [--sequences S] [--seed0 A] [--sets K] [--ar PHI]
 *              [--delay D] [--cd0 X] [--boot B] [--ac 0|1]
 * (--ac 0 skips the analytic corrections and their 6 extra engine
 * evaluations per wingbeat, for the paper-sized runs)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/constants.h"
#include "bemfit/core/rng.h"
#include "bemfit/engine/blade.h"
#include "bemfit/fit/lsq.h"
#include "bemfit/io/shipped.h"
#include "bemfit/kin/harmonic.h"
#include "bemfit/sim/simulate.h"

typedef struct {
    double x[3][2], y[3], z[3][2];   /* lab rows: regressors, response, instruments */
    double rt[3][3];                 /* lab -> body at the mean attitude */
    double ga[3][3][3];              /* d(pa, d0, am)_i / d a_j, mN per m/s^2 */
    double gv[2][3][3];              /* d(pa, d0)_i / d v0_j, mN per m/s */
    double T, m;                     /* s, mN per m/s^2 */
    int seq, pos;
    double noise[3];                 /* true noise, lab (diagnostics) */
} row;

typedef struct {
    double b[2], se[2];     /* reported (constrained) */
    int clamped;
    double bu[2], seu[2];   /* unconstrained */
    double phi[3];
    double boot_lo, boot_hi, boot_up; /* percentile 2.5, 97.5, 95 of unconstrained C_D0 */
} est;

static void die(const char *msg, const bem_error *err)
{
    fprintf(stderr, "study: %s: %s\n", msg, err ? err->msg : "");
    exit(1);
}

static void mat_vec(const double a[3][3], const double v[3], double o[3])
{
    for (int i = 0; i < 3; i++) o[i] = a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2];
}

static void inv3(const double a[3][3], double o[3][3])
{
    const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                       a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                       a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    o[0][0] = (a[1][1] * a[2][2] - a[1][2] * a[2][1]) / det;
    o[0][1] = (a[0][2] * a[2][1] - a[0][1] * a[2][2]) / det;
    o[0][2] = (a[0][1] * a[1][2] - a[0][2] * a[1][1]) / det;
    o[1][0] = (a[1][2] * a[2][0] - a[1][0] * a[2][2]) / det;
    o[1][1] = (a[0][0] * a[2][2] - a[0][2] * a[2][0]) / det;
    o[1][2] = (a[0][2] * a[1][0] - a[0][0] * a[1][2]) / det;
    o[2][0] = (a[1][0] * a[2][1] - a[1][1] * a[2][0]) / det;
    o[2][1] = (a[0][1] * a[2][0] - a[0][0] * a[2][1]) / det;
    o[2][2] = (a[0][0] * a[1][1] - a[0][1] * a[1][0]) / det;
}

static void mat_mul(const double a[3][3], const double b[3][3], double o[3][3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) o[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
}

static void sums_x(const bem_sums *s, double x[3][2], double y[3], double am[3])
{
    for (int i = 0; i < 3; i++) {
        x[i][0] = s->pa[0][i] + s->pa[1][i];
        x[i][1] = s->d0[0][i] + s->d0[1][i];
        if (am) am[i] = s->am[0][i] + s->am[1][i];
        if (y) y[i] = s->fmeas[i] - (s->am[0][i] + s->am[1][i]);
    }
}

/* ---- instrumental variables on stacked rows (OLS when z = x) ---- */

typedef struct {
    size_t n;            /* rows */
    const double *x, *z; /* n x 2, row-major */
    const double *y;
    const int *cl;       /* cluster of each row */
    size_t ncl;
    const double *bias;  /* per cluster 2 (analytic correction) or NULL */
    const double *btot;  /* total 2 or NULL */
} ivp;

static void iv_solve(const ivp *p, est *o, int boot, uint64_t bseed)
{
    double A[4] = {0}, c[2] = {0};
    for (size_t r = 0; r < p->n; r++)
        for (int a = 0; a < 2; a++) {
            c[a] += p->z[2 * r + a] * p->y[r];
            for (int b = 0; b < 2; b++) A[2 * a + b] += p->z[2 * r + a] * p->x[2 * r + b];
        }
    if (p->btot) c[0] -= p->btot[0], c[1] -= p->btot[1];
    const double det = A[0] * A[3] - A[1] * A[2];
    const double Ai[4] = {A[3] / det, -A[1] / det, -A[2] / det, A[0] / det};
    double bu[2] = {Ai[0] * c[0] + Ai[1] * c[1], Ai[2] * c[0] + Ai[3] * c[1]};
    const double G = (double)p->ncl;
    double *sc = calloc(2 * p->ncl, sizeof *sc);
    for (int pass = 0; pass < 2; pass++) {
        /* pass 0: unconstrained; pass 1: C_D0 held at 0 if bu[1] < 0 */
        const int k = pass == 1 && bu[1] < 0.0 ? 1 : 2;
        double b[2] = {bu[0], bu[1]};
        if (pass == 1 && k == 1) b[0] = (c[0]) / A[0], b[1] = 0.0;
        if (pass == 1 && k == 2) break;
        memset(sc, 0, 2 * p->ncl * sizeof *sc);
        for (size_t r = 0; r < p->n; r++) {
            const double e = p->y[r] - p->x[2 * r] * b[0] - p->x[2 * r + 1] * b[1];
            for (int a = 0; a < 2; a++) sc[2 * (size_t)p->cl[r] + (size_t)a] += p->z[2 * r + a] * e;
        }
        if (p->bias)
            for (size_t g = 0; g < p->ncl; g++)
                for (int a = 0; a < 2; a++) sc[2 * g + (size_t)a] -= p->bias[2 * g + (size_t)a];
        double M[4] = {0};
        for (size_t g = 0; g < p->ncl; g++)
            for (int a = 0; a < 2; a++)
                for (int bb = 0; bb < 2; bb++) M[2 * a + bb] += sc[2 * g + (size_t)a] * sc[2 * g + (size_t)bb];
        const double fac = G / (G - 1.0) * ((double)p->n - 1.0) / ((double)p->n - k);
        if (k == 2) {
            double V[4];
            for (int a = 0; a < 2; a++)
                for (int bb = 0; bb < 2; bb++) {
                    double t = 0.0;
                    for (int i = 0; i < 2; i++)
                        for (int j = 0; j < 2; j++) t += Ai[2 * a + i] * M[2 * i + j] * Ai[2 * bb + j];
                    V[2 * a + bb] = fac * t;
                }
            o->bu[0] = bu[0], o->bu[1] = bu[1];
            o->seu[0] = sqrt(V[0]), o->seu[1] = sqrt(V[3]);
            o->b[0] = bu[0], o->b[1] = bu[1];
            o->se[0] = o->seu[0], o->se[1] = o->seu[1];
            o->clamped = 0;
        } else {
            o->b[0] = b[0], o->b[1] = 0.0;
            o->se[0] = sqrt(fac * M[0]) / fabs(A[0]);
            o->se[1] = 0.0;
            o->clamped = 1;
        }
    }
    o->boot_lo = o->boot_hi = o->boot_up = (double)NAN;
    if (boot > 0) {
        /* Cluster bootstrap of the unconstrained estimator from per-cluster moments. */
        double *Ag = calloc(4 * p->ncl, sizeof *Ag), *cg = calloc(2 * p->ncl, sizeof *cg);
        for (size_t r = 0; r < p->n; r++) {
            const size_t g = (size_t)p->cl[r];
            for (int a = 0; a < 2; a++) {
                cg[2 * g + (size_t)a] += p->z[2 * r + a] * p->y[r];
                for (int bb = 0; bb < 2; bb++) Ag[4 * g + 2 * (size_t)a + (size_t)bb] += p->z[2 * r + a] * p->x[2 * r + bb];
            }
        }
        if (p->bias)
            for (size_t g = 0; g < p->ncl; g++)
                for (int a = 0; a < 2; a++) cg[2 * g + (size_t)a] -= p->bias[2 * g + (size_t)a];
        bem_rng rg;
        uint64_t sx = bseed;
        for (int i = 0; i < 4; i++) rg.s[i] = bem_splitmix64(&sx);
        double *d0 = malloc((size_t)boot * sizeof *d0);
        for (int bi = 0; bi < boot; bi++) {
            double AA[4] = {0}, cc[2] = {0};
            for (size_t j = 0; j < p->ncl; j++) {
                size_t g = (size_t)(bem_rng_uniform(&rg) * (double)p->ncl);
                if (g >= p->ncl) g = p->ncl - 1;
                for (int a = 0; a < 4; a++) AA[a] += Ag[4 * g + (size_t)a];
                cc[0] += cg[2 * g], cc[1] += cg[2 * g + 1];
            }
            const double dt = AA[0] * AA[3] - AA[1] * AA[2];
            d0[bi] = (-AA[2] * cc[0] + AA[0] * cc[1]) / dt;
        }
        for (int i = 1; i < boot; i++) {
            const double v = d0[i];
            int j = i - 1;
            while (j >= 0 && d0[j] > v) d0[j + 1] = d0[j], j--;
            d0[j + 1] = v;
        }
        o->boot_lo = d0[(int)floor(0.025 * (boot - 1) + 0.5)];
        o->boot_hi = d0[(int)floor(0.975 * (boot - 1) + 0.5)];
        o->boot_up = d0[(int)floor(0.95 * (boot - 1) + 0.5)];
        free(d0);
        free(Ag);
        free(cg);
    }
    free(sc);
}

/* ---- the data set's rows ---- */

static void freeze_translation(bem_wingbeat *w)
{
    for (int v = BEM_VAR_X; v <= BEM_VAR_Z; v++) {
        double val, d1;
        bem_series_eval(&w->q[v], 0.0, &val, &d1, NULL);
        double *c = (double *)(size_t)w->q[v].coef; /* our own copy */
        const int nc = bem_series_ncoef(w->q[v].order);
        memset(c, 0, (size_t)nc * sizeof *c);
        c[0] = val;
        c[nc - 3] = d1; /* p1 */
    }
}

static void build_rows(const bem_sim_data *d, bem_engine *eng, int with_ac, row *rw)
{
    bem_error err;
    double buf[1024];
    for (size_t i = 0; i < d->n; i++) {
        const bem_sim_wingbeat *w = &d->wb[i];
        row *r = &rw[i];
        memset(r, 0, sizeof *r);
        sums_x(&w->sums, r->x, r->y, NULL);
        r->seq = w->sequence;
        r->pos = w->wingbeat;
        r->T = w->wb.period;
        r->m = w->wb.mass * 1e3;
        memcpy(r->noise, w->noise, sizeof r->noise);
        for (int j = 0; j < 3; j++) {
            double e[3] = {0, 0, 0}, o[3];
            e[j] = 1.0;
            bem_lab_to_body(w->sums.att_mean, e, o);
            for (int k = 0; k < 3; k++) r->rt[k][j] = o[k];
        }
        bem_wingbeat c;
        bem_sums s;
        bem_wingbeat_copy(&c, buf, &w->wb);
        freeze_translation(&c);
        if (bem_engine_sums(eng, &c, &s, &err) != BEM_OK) die("frozen sums", &err);
        sums_x(&s, r->z, NULL, NULL);
        double x0[3][2], am0[3];
        sums_x(&w->sums, x0, NULL, am0);
        const double da = 0.01, dv = 0.001; /* m/s^2, m/s */
        for (int j = 0; j < 3 && with_ac; j++) {
            bem_wingbeat_copy(&c, buf, &w->wb);
            double *q = (double *)(size_t)c.q[BEM_VAR_X + j].coef;
            const int nc = bem_series_ncoef(c.q[BEM_VAR_X + j].order);
            q[nc - 2] += 0.5 * da * r->T * r->T;
            if (bem_engine_sums(eng, &c, &s, &err) != BEM_OK) die("perturbed sums", &err);
            double x1[3][2], am1[3];
            sums_x(&s, x1, NULL, am1);
            for (int k = 0; k < 3; k++) {
                r->ga[0][k][j] = (x1[k][0] - x0[k][0]) / da;
                r->ga[1][k][j] = (x1[k][1] - x0[k][1]) / da;
                r->ga[2][k][j] = (am1[k] - am0[k]) / da;
            }
            bem_wingbeat_copy(&c, buf, &w->wb);
            q = (double *)(size_t)c.q[BEM_VAR_X + j].coef;
            q[nc - 3] += dv * r->T;
            if (bem_engine_sums(eng, &c, &s, &err) != BEM_OK) die("perturbed sums", &err);
            sums_x(&s, x1, NULL, NULL);
            for (int k = 0; k < 3; k++) {
                r->gv[0][k][j] = (x1[k][0] - x0[k][0]) / dv;
                r->gv[1][k][j] = (x1[k][1] - x0[k][1]) / dv;
            }
        }
    }
}

/* Residuals in body axes of coefficients b; phi per axis from consecutive pairs. */
static void resid_stats(const row *rw, size_t n, const double b[2], double cov[3][3], double phi[3])
{
    double num[3] = {0}, den[3] = {0}, eprev[3] = {0};
    memset(cov, 0, 9 * sizeof(double));
    for (size_t i = 0; i < n; i++) {
        double e[3], eb[3];
        for (int k = 0; k < 3; k++) e[k] = rw[i].y[k] - rw[i].x[k][0] * b[0] - rw[i].x[k][1] * b[1];
        mat_vec(rw[i].rt, e, eb);
        for (int k = 0; k < 3; k++)
            for (int l = 0; l < 3; l++) cov[k][l] += eb[k] * eb[l] / (double)n;
        if (i > 0 && rw[i].seq == rw[i - 1].seq)
            for (int k = 0; k < 3; k++) num[k] += eb[k] * eprev[k], den[k] += eprev[k] * eprev[k];
        memcpy(eprev, eb, sizeof eprev);
    }
    for (int k = 0; k < 3; k++) phi[k] = fmax(-0.95, fmin(0.95, num[k] / den[k]));
}

/* Quasi-differenced IV with phi per body axis. */
static void fit_ivqd(const row *rw, size_t n, size_t ncl, const double phi[3], int boot,
                     uint64_t bseed, est *o)
{
    double *x = malloc(6 * n * sizeof *x), *z = malloc(6 * n * sizeof *z), *y = malloc(3 * n * sizeof *y);
    int *cl = malloc(3 * n * sizeof *cl);
    size_t m = 0;
    for (size_t i = 1; i < n; i++) {
        if (rw[i].seq != rw[i - 1].seq) continue;
        double yb[3], yp[3], xb[2][3], xp[2][3], zb[2][3];
        mat_vec(rw[i].rt, rw[i].y, yb);
        mat_vec(rw[i - 1].rt, rw[i - 1].y, yp);
        for (int j = 0; j < 2; j++) {
            double v[3] = {rw[i].x[0][j], rw[i].x[1][j], rw[i].x[2][j]};
            double vp[3] = {rw[i - 1].x[0][j], rw[i - 1].x[1][j], rw[i - 1].x[2][j]};
            double vz[3] = {rw[i].z[0][j], rw[i].z[1][j], rw[i].z[2][j]};
            mat_vec(rw[i].rt, v, xb[j]);
            mat_vec(rw[i - 1].rt, vp, xp[j]);
            mat_vec(rw[i].rt, vz, zb[j]);
        }
        for (int k = 0; k < 3; k++, m++) {
            y[m] = yb[k] - phi[k] * yp[k];
            for (int j = 0; j < 2; j++) {
                x[2 * m + (size_t)j] = xb[j][k] - phi[k] * xp[j][k];
                z[2 * m + (size_t)j] = zb[j][k] - phi[k] * xp[j][k];
            }
            cl[m] = rw[i].seq;
        }
    }
    ivp p = {m, x, z, y, cl, ncl, NULL, NULL};
    iv_solve(&p, o, boot, bseed);
    memcpy(o->phi, phi, sizeof o->phi);
    free(x), free(z), free(y), free(cl);
}

/* Expected X'eps per wingbeat (2 values per wingbeat into bw). */
/* tr(A B C) of 3 x 3 matrices. */
static double trace3(const double a[3][3], double b[3][3], double c[3][3])
{
    double h[3][3], tr = 0.0;
    mat_mul(a, b, h);
    for (int k = 0; k < 3; k++)
        for (int l = 0; l < 3; l++) tr += h[k][l] * c[l][k];
    return tr;
}

static void ac_bias(const row *rw, size_t n, const double b[2], const double cov[3][3],
                    const double phi[3], int lags, double *bw)
{
    double (*Minv)[3][3] = malloc(n * sizeof *Minv);
    for (size_t i = 0; i < n; i++) {
        double M[3][3];
        for (int k = 0; k < 3; k++)
            for (int l = 0; l < 3; l++)
                M[k][l] = (k == l ? rw[i].m : 0.0) -
                          (b[0] * rw[i].ga[0][k][l] + b[1] * rw[i].ga[1][k][l] + rw[i].ga[2][k][l]);
        inv3(M, Minv[i]);
    }
    for (size_t i = 0; i < n; i++) {
        /* Sigma_lab = R cov R^T, R = rt^T */
        double R[3][3], t1[3][3], S[3][3];
        for (int k = 0; k < 3; k++)
            for (int l = 0; l < 3; l++) R[k][l] = rw[i].rt[l][k];
        mat_mul(R, cov, t1);
        mat_mul(t1, rw[i].rt, S);
        for (int j = 0; j < 2; j++) bw[2 * i + (size_t)j] = trace3(rw[i].ga[j], Minv[i], S);
        if (!lags) continue;
        /* earlier wingbeats of the sequence: dv0_i = T_q Minv_q eps_q */
        double phij[3] = {1, 1, 1};
        for (size_t q = i; q-- > 0 && rw[q].seq == rw[i].seq;) {
            for (int k = 0; k < 3; k++) phij[k] *= phi[k];
            /* E[eps_q eps_i^T] = R_q cov Phi^j R_i^T */
            double Rq[3][3], C[3][3], t2[3][3], E[3][3];
            for (int k = 0; k < 3; k++)
                for (int l = 0; l < 3; l++) Rq[k][l] = rw[q].rt[l][k], C[k][l] = cov[k][l] * phij[l];
            mat_mul(Rq, C, t2);
            mat_mul(t2, rw[i].rt, E);
            for (int j = 0; j < 2; j++)
                bw[2 * i + (size_t)j] += rw[q].T * trace3(rw[i].gv[j], Minv[q], E);
            if (fabs(phij[0]) + fabs(phij[1]) + fabs(phij[2]) < 1e-6) break;
        }
    }
    free(Minv);
}

static void fit_ac(const row *rw, size_t n, size_t ncl, const double *x, const double *y,
                   const int *cl, const est *start, int lags, est *o)
{
    double b[2] = {start->b[0], start->b[1]}, cov[3][3], phi[3];
    double *bw = malloc(2 * n * sizeof *bw), *bg = malloc(2 * ncl * sizeof *bg);
    for (int it = 0; it < 4; it++) {
        resid_stats(rw, n, b, cov, phi);
        if (!lags) phi[0] = phi[1] = phi[2] = 0.0;
        ac_bias(rw, n, b, cov, phi, lags, bw);
        double bt[2] = {0, 0};
        memset(bg, 0, 2 * ncl * sizeof *bg);
        for (size_t i = 0; i < n; i++)
            for (int j = 0; j < 2; j++) bt[j] += bw[2 * i + (size_t)j], bg[2 * (size_t)rw[i].seq + (size_t)j] += bw[2 * i + (size_t)j];
        ivp p = {3 * n, x, x, y, cl, ncl, bg, bt};
        iv_solve(&p, o, 0, 0);
        b[0] = o->b[0], b[1] = o->b[1];
    }
    memcpy(o->phi, phi, sizeof o->phi);
    free(bw), free(bg);
}

static void print_est(uint64_t seed, const char *name, const est *e)
{
    printf("%llu\t%s\t%.6f\t%.6f\t%.6f\t%.6f\t%d\t%.6f\t%.6f\t%.3f\t%.3f\t%.3f\t%.6f\t%.6f\t%.6f\n",
           (unsigned long long)seed, name, e->b[0], e->se[0], e->b[1], e->se[1], e->clamped,
           e->bu[1], e->seu[1], e->phi[0], e->phi[1], e->phi[2], e->boot_lo, e->boot_hi,
           e->boot_up);
}

int main(int argc, char **argv)
{
    long nwb = 2000;
    int nseq = 60, sets = 1, delay = 0, boot = 499, with_ac = 1;
    uint64_t seed0 = 1;
    double ar = 0.0, cd0 = 0.15;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--wingbeats")) nwb = atol(argv[i + 1]);
        else if (!strcmp(argv[i], "--sequences")) nseq = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--seed0")) seed0 = strtoull(argv[i + 1], NULL, 10);
        else if (!strcmp(argv[i], "--sets")) sets = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--ar")) ar = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--delay")) delay = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--cd0")) cd0 = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--boot")) boot = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--ac")) with_ac = atoi(argv[i + 1]);
        else {
            fprintf(stderr, "study: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    bem_error err;
    bem_wing_shape shape;
    if (bem_wing_shape_default(&shape, &err) != BEM_OK) die("wing", &err);
    bem_options o;
    bem_options_default(&o);
    bem_engine *eng = bem_engine_new(&o, &shape, &err);
    if (!eng) die("engine", &err);
    printf("seed\test\tcpa\tse_cpa\tcd0\tse_cd0\tclamped\tcd0_u\tse_cd0_u\tphi_x\tphi_y\tphi_z\tboot_lo\tboot_hi\tboot_up\n");
    for (int k = 0; k < sets; k++) {
        const uint64_t seed = seed0 + (uint64_t)k;
        bem_sim_params p;
        bem_sim_params_default(&p);
        p.seed = seed;
        p.n_wingbeats = nwb;
        p.n_sequences = nseq;
        p.n_insects = (int)fmax(1.0, floor(36.0 / 854.0 * nseq + 0.5));
        p.noise_ar = ar;
        p.control_delay = delay;
        p.c_d0 = cd0;
        p.threads = 1;
        bem_sim_data d;
        if (bem_simulate(&p, &shape, NULL, NULL, &d, &err) != BEM_OK) {
            fprintf(stderr, "study: seed %llu: %s\n", (unsigned long long)seed, err.msg);
            printf("%llu\tFAILED\n", (unsigned long long)seed);
            continue;
        }
        const size_t n = d.n, ncl = (size_t)d.n_sequences;
        row *rw = malloc(n * sizeof *rw);
        build_rows(&d, eng, with_ac, rw);
        double *x = malloc(6 * n * sizeof *x), *z = malloc(6 * n * sizeof *z), *y = malloc(3 * n * sizeof *y);
        int *cl = malloc(3 * n * sizeof *cl), *clw = malloc(n * sizeof *clw);
        for (size_t i = 0; i < n; i++) {
            clw[i] = rw[i].seq;
            for (int a = 0; a < 3; a++) {
                const size_t r = 3 * i + (size_t)a;
                y[r] = rw[i].y[a];
                cl[r] = rw[i].seq;
                for (int j = 0; j < 2; j++) x[2 * r + (size_t)j] = rw[i].x[a][j], z[2 * r + (size_t)j] = rw[i].z[a][j];
            }
        }
        /* OLS through the library (what `bemfit fit` reports) and through iv_solve. */
        static const char *const names[2] = {"C_Pa", "C_D0"};
        const int nonneg[2] = {0, 1};
        bem_fit_problem pb = {.n = n, .p = 2, .x = x, .y = y, .cluster = clw, .n_clusters = ncl,
                              .nonneg = nonneg, .names = names};
        bem_fit_result fr;
        if (bem_fit_solve(&pb, &fr, &err) != BEM_OK) die("ols", &err);
        est e_ols, e_ivf, e_qd, e_ac0, e_ac1;
        memset(&e_ols, 0, sizeof e_ols);
        ivp po = {3 * n, x, x, y, cl, ncl, NULL, NULL};
        iv_solve(&po, &e_ols, 0, 0);
        if (fabs(e_ols.b[0] - fr.beta[0]) > 1e-9 || fabs(e_ols.se[1] - fr.se_cluster[1]) > 1e-9)
            fprintf(stderr, "study: seed %llu: ols check %g %g vs %g %g\n", (unsigned long long)seed,
                    e_ols.b[0], e_ols.se[1], fr.beta[0], fr.se_cluster[1]);
        e_ols.b[0] = fr.beta[0], e_ols.b[1] = fr.beta[1];
        e_ols.se[0] = fr.se_cluster[0], e_ols.se[1] = fr.se_cluster[1];
        e_ols.clamped = fr.clamped[1];
        {
            double cov[3][3];
            resid_stats(rw, n, e_ols.b, cov, e_ols.phi);
        }
        print_est(seed, "ols", &e_ols);
        memset(&e_ivf, 0, sizeof e_ivf);
        ivp pz = {3 * n, x, z, y, cl, ncl, NULL, NULL};
        iv_solve(&pz, &e_ivf, boot, seed * 7919u + 1u);
        {
            double cov[3][3];
            resid_stats(rw, n, e_ivf.bu, cov, e_ivf.phi);
        }
        print_est(seed, "ivf", &e_ivf);
        double phi[3];
        memcpy(phi, e_ivf.phi, sizeof phi);
        for (int it = 0; it < 3; it++) {
            fit_ivqd(rw, n, ncl, phi, it == 2 ? boot : 0, seed * 7919u + 2u, &e_qd);
            double cov[3][3];
            if (it < 2) resid_stats(rw, n, e_qd.bu, cov, phi);
        }
        print_est(seed, "ivqd", &e_qd);
        if (with_ac) {
            fit_ac(rw, n, ncl, x, y, cl, &e_ols, 0, &e_ac0);
            print_est(seed, "ac0", &e_ac0);
            fit_ac(rw, n, ncl, x, y, cl, &e_ols, 1, &e_ac1);
            print_est(seed, "ac1", &e_ac1);
        }
        fflush(stdout);
        free(rw), free(x), free(z), free(y), free(cl), free(clw);
        bem_sim_data_free(&d);
    }
    bem_engine_free(eng);
    bem_wing_shape_free(&shape);
    return 0;
}
