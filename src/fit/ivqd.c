/*
 * The feedback-corrected estimator of docs/statistics.md (ivqd): quasi-
 * differenced (Cochrane-Orcutt) two-stage least squares in body axes, its
 * AR(1) coefficients, constrained solution and sequence-clustered errors,
 * and the per-sequence moment blocks that let a subsample draw use it.
 *
 * In body axes k at each wingbeat's mean attitude, with phi_k the AR(1)
 * coefficient of the residual along a sequence:
 *
 *   y~_n = y_n - phi y_{n-1},  X~_n = X_n - phi X_{n-1},  Z~_n = Z_n - phi X_{n-1}
 *
 * Z_n, the regressors of wingbeat n with its body translation frozen at its
 * start, and X_{n-1} are predetermined with respect to the innovation
 * eps_n - phi eps_{n-1}, so b = (Z~'X~)^-1 Z~'y~ is consistent where OLS is
 * biased by the body's response to the unmodelled force. A sequence's first
 * wingbeat (no predecessor) enters no differenced equation.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
#include "bemfit/core/error.h"
#include "bemfit/engine/blade.h"
#include "bemfit/fit/design.h"
#include "bemfit/kin/rotation.h"
#include "fit_internal.h"

/* Solve a x = b for q x q row-major a and nrhs right-hand sides (q x nrhs,
 * row-major) by Gaussian elimination with partial pivoting, on the matrix
 * scaled by its largest entry. Returns 0 when a is singular. */
static int lu_solve(int q, const double *a_in, int nrhs, const double *b_in, double *x)
{
    double a[BEM_MAX_REG * BEM_MAX_REG], b[BEM_MAX_REG * BEM_MAX_REG], amax = 0.0;
    memcpy(a, a_in, (size_t)(q * q) * sizeof *a);
    memcpy(b, b_in, (size_t)(q * nrhs) * sizeof *b);
    for (int i = 0; i < q * q; i++) amax = fmax(amax, fabs(a[i]));
    if (!(amax > 0.0) || !isfinite(amax)) return 0;
    for (int c = 0; c < q; c++) {
        int piv = c;
        for (int r = c + 1; r < q; r++)
            if (fabs(a[r * q + c]) > fabs(a[piv * q + c])) piv = r;
        if (!(fabs(a[piv * q + c]) > 1e-13 * amax)) return 0;
        if (piv != c) {
            for (int k = 0; k < q; k++) {
                const double t = a[c * q + k];
                a[c * q + k] = a[piv * q + k], a[piv * q + k] = t;
            }
            for (int k = 0; k < nrhs; k++) {
                const double t = b[c * nrhs + k];
                b[c * nrhs + k] = b[piv * nrhs + k], b[piv * nrhs + k] = t;
            }
        }
        for (int r = c + 1; r < q; r++) {
            const double f = a[r * q + c] / a[c * q + c];
            if (f == 0.0) continue;
            for (int k = c; k < q; k++) a[r * q + k] -= f * a[c * q + k];
            for (int k = 0; k < nrhs; k++) b[r * nrhs + k] -= f * b[c * nrhs + k];
        }
    }
    for (int r = q - 1; r >= 0; r--)
        for (int k = 0; k < nrhs; k++) {
            double s = b[r * nrhs + k];
            for (int c = r + 1; c < q; c++) s -= a[r * q + c] * x[c * nrhs + k];
            x[r * nrhs + k] = s / a[r * q + r];
        }
    return 1;
}

void bem_qd_data_free(bem_qd_data *q)
{
    if (!q) return;
    BEM_FREE(q->yb, q->xb, q->zb, q->prev);
    memset(q, 0, sizeof *q);
}

bem_status bem_qd_data_build(const bem_design *d, const bem_model *m, const unsigned char *mask,
                             const int *cl, size_t n_cl, int p, bem_qd_data *q, bem_error *err)
{
    memset(q, 0, sizeof *q);
    size_t n = 0;
    for (size_t i = 0; i < d->n; i++) n += !mask || mask[i];
    long *use = malloc((d->n ? d->n : 1) * sizeof *use);
    q->yb = malloc(3 * (n ? n : 1) * sizeof *q->yb);
    q->xb = malloc(3 * (n ? n : 1) * (size_t)p * sizeof *q->xb);
    q->zb = malloc(3 * (n ? n : 1) * (size_t)p * sizeof *q->zb);
    q->prev = malloc((n ? n : 1) * sizeof *q->prev);
    if (!use || !q->yb || !q->xb || !q->zb || !q->prev) {
        free(use);
        bem_qd_data_free(q);
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for the corrected fit");
    }
    q->n = n;
    q->p = p;
    q->cl = cl;
    q->n_cl = n_cl;
    size_t r = 0;
    for (size_t i = 0; i < d->n; i++) {
        use[i] = -1;
        if (mask && !mask[i]) continue;
        use[i] = (long)r;
        double x[3][BEM_MAX_REG], z[3][BEM_MAX_REG], y[3];
        for (int ax = 0; ax < 3; ax++) {
            bem_design_row(d, m, i, ax, x[ax], &y[ax]);
            bem_design_row_iv(d, m, i, ax, z[ax]);
        }
        /* R_b once per wingbeat for all its columns (bem_lab_to_body's, bitwise). */
        double tmp[9];
        const double *rb = bem_design_rotation(d, i, tmp);
        bem_mat3t_vec(rb, y, q->yb + 3 * r);
        for (int c = 0; c < p; c++) {
            const double xl[3] = {x[0][c], x[1][c], x[2][c]}, zl[3] = {z[0][c], z[1][c], z[2][c]};
            double xo[3], zo[3];
            bem_mat3t_vec(rb, xl, xo);
            bem_mat3t_vec(rb, zl, zo);
            for (int k = 0; k < 3; k++) {
                q->xb[(3 * r + (size_t)k) * (size_t)p + (size_t)c] = xo[k];
                q->zb[(3 * r + (size_t)k) * (size_t)p + (size_t)c] = zo[k];
            }
        }
        r++;
    }
    q->n_pairs = 0;
    for (size_t i = 0, k = 0; i < d->n; i++) {
        if (use[i] < 0) continue;
        const long j = d->prev ? d->prev[i] : -1;
        q->prev[k] = j >= 0 && (size_t)j < d->n ? use[j] : -1;
        q->n_pairs += q->prev[k] >= 0;
        k++;
    }
    free(use);
    return BEM_OK;
}

/* The pair vector of a wingbeat r with a predecessor j, per axis:
 * u = (x_r - x_j, z_r - x_j, y_r - y_j, x_j, y_j), so that at lambda =
 * 1 - phi the differenced row is x~ = dx + lambda x_j, z~ = dz + lambda x_j,
 * y~ = dy + lambda y_j. Its offsets in u: */
enum { QD_DX = 0 };
#define QD_DZ(p) (p)
#define QD_DY(p) (2 * (p))
#define QD_XJ(p) (2 * (p) + 1)
#define QD_YJ(p) (3 * (p) + 1)
/* and a first wingbeat's w = (x, z, y): x at 0, z at p, y at 2p. */

/* Entry (i, j) of a packed upper triangle of order m. */
static inline double tri(const double *t, size_t m, size_t i, size_t j)
{
    if (i > j) {
        const size_t k = i;
        i = j;
        j = k;
    }
    return t[i * (2 * m - i - 1) / 2 + j];
}

/* v v' added to the packed upper triangle t of order m. */
static void tri_add(double *t, size_t m, const double *v)
{
    for (size_t i = 0, k = 0; i < m; i++)
        for (size_t j = i; j < m; j++) t[k++] += v[i] * v[j];
}

void bem_qd_blocks_free(bem_qd_blocks *bl)
{
    if (!bl) return;
    BEM_FREE(bl->pair, bl->first, bl->n_pair, bl->n_first);
    memset(bl, 0, sizeof *bl);
}

bem_status bem_qd_blocks_build(const bem_qd_data *q, bem_qd_blocks *bl, bem_error *err)
{
    const size_t p = (size_t)q->p, m = 3 * p + 2, f = 2 * p + 1, G = q->n_cl ? q->n_cl : 1;
    memset(bl, 0, sizeof *bl);
    bl->p = q->p;
    bl->n_cl = G;
    bl->tp = m * (m + 1) / 2;
    bl->tf = f * (f + 1) / 2;
    bl->pair = calloc(G * 3 * bl->tp, sizeof *bl->pair);
    bl->first = calloc(G * 3 * bl->tf, sizeof *bl->first);
    bl->n_pair = calloc(G, sizeof *bl->n_pair);
    bl->n_first = calloc(G, sizeof *bl->n_first);
    if (!bl->pair || !bl->first || !bl->n_pair || !bl->n_first) {
        bem_qd_blocks_free(bl);
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for the corrected fit");
    }
    bl->within = 1;
    for (size_t r = 0; r < q->n; r++) {
        const long j = q->prev[r];
        const size_t g = q->cl ? (size_t)q->cl[r] : 0;
        if (j >= 0 && q->cl && q->cl[j] != q->cl[r]) bl->within = 0;
        for (size_t k = 0; k < 3; k++) {
            const double *x = q->xb + (3 * r + k) * p, *z = q->zb + (3 * r + k) * p;
            const double y = q->yb[3 * r + k];
            double v[3 * BEM_MAX_REG + 2];
            if (j >= 0) {
                const double *xj = q->xb + (3 * (size_t)j + k) * p, yj = q->yb[3 * (size_t)j + k];
                for (size_t c = 0; c < p; c++) {
                    v[QD_DX + c] = x[c] - xj[c];
                    v[QD_DZ(p) + c] = z[c] - xj[c];
                    v[QD_XJ(p) + c] = xj[c];
                }
                v[QD_DY(p)] = y - yj;
                v[QD_YJ(p)] = yj;
                tri_add(bl->pair + (g * 3 + k) * bl->tp, m, v);
            } else {
                for (size_t c = 0; c < p; c++) v[c] = x[c], v[p + c] = z[c];
                v[2 * p] = y;
                tri_add(bl->first + (g * 3 + k) * bl->tf, f, v);
            }
        }
        if (j >= 0) bl->n_pair[g]++;
        else bl->n_first[g]++;
    }
    return BEM_OK;
}

size_t bem_qd_blocks_pairs(const bem_qd_blocks *bl, const unsigned char *keep)
{
    size_t n = 0;
    for (size_t g = 0; g < bl->n_cl; g++) n += !keep || keep[g] ? bl->n_pair[g] : 0;
    return n;
}

/* sum a' + lambda (b' + c') + lambda^2 d' of the differenced products, the
 * entries of the pair block t of order m. */
static inline double lagged(const double *t, size_t m, double lam, size_t a1, size_t a2, size_t b1,
                            size_t b2, size_t c1, size_t c2, size_t d1, size_t d2)
{
    return tri(t, m, a1, a2) + lam * (tri(t, m, b1, b2) + tri(t, m, c1, c2)) +
           lam * lam * tri(t, m, d1, d2);
}

/* The differenced products of one cluster and axis at lambda = 1 - phi into
 * its blocks and the totals: (z~ x~', z~ y~) and (x~ x~', z~ z~', x~ y~, y~^2). */
static void add_pairs(const double *t, size_t p, double lam, double *a, double *c, bem_qd_moments *mo)
{
    const size_t m = 3 * p + 2, dz = QD_DZ(p), dy = QD_DY(p), xj = QD_XJ(p), yj = QD_YJ(p);
    for (size_t u = 0; u < p; u++) {
        for (size_t v = 0; v < p; v++)
            a[u * p + v] += lagged(t, m, lam, dz + u, v, dz + u, xj + v, xj + u, v, xj + u, xj + v);
        for (size_t v = u; v < p; v++) {
            mo->xx[u * p + v] += lagged(t, m, lam, u, v, u, xj + v, xj + u, v, xj + u, xj + v);
            mo->zz[u * p + v] +=
                lagged(t, m, lam, dz + u, dz + v, dz + u, xj + v, xj + u, dz + v, xj + u, xj + v);
        }
        c[u] += lagged(t, m, lam, dz + u, dy, dz + u, yj, xj + u, dy, xj + u, yj);
        mo->xy[u] += lagged(t, m, lam, u, dy, u, yj, xj + u, dy, xj + u, yj);
    }
    mo->yy += lagged(t, m, lam, dy, dy, dy, yj, yj, dy, yj, yj);
}

/* The first wingbeats' products of one cluster and axis, as they are. */
static void add_firsts(const double *t, size_t p, double *a, double *c, bem_qd_moments *mo)
{
    const size_t f = 2 * p + 1;
    for (size_t u = 0; u < p; u++) {
        for (size_t v = 0; v < p; v++) a[u * p + v] += tri(t, f, p + u, v);
        for (size_t v = u; v < p; v++) {
            mo->xx[u * p + v] += tri(t, f, u, v);
            mo->zz[u * p + v] += tri(t, f, p + u, p + v);
        }
        c[u] += tri(t, f, p + u, 2 * p);
        mo->xy[u] += tri(t, f, u, 2 * p);
    }
    mo->yy += tri(t, f, 2 * p, 2 * p);
}

bem_status bem_qd_moments_build(const bem_qd_blocks *bl, const unsigned char *keep,
                                const double phi[3], int undifferenced, bem_qd_moments *mo,
                                bem_error *err)
{
    const size_t p = (size_t)bl->p, pp = p * p;
    size_t G = 0;
    for (size_t g = 0; g < bl->n_cl; g++) G += !keep || keep[g];
    memset(mo, 0, sizeof *mo);
    mo->p = bl->p;
    mo->n_cl = G;
    mo->a = calloc((G ? G : 1) * pp, sizeof *mo->a);
    mo->c = calloc((G ? G : 1) * p, sizeof *mo->c);
    mo->rows = calloc(G ? G : 1, sizeof *mo->rows);
    if (!mo->a || !mo->c || !mo->rows) {
        bem_qd_moments_free(mo);
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for the corrected fit");
    }
    for (size_t g = 0, o = 0; g < bl->n_cl; g++) {
        if (keep && !keep[g]) continue;
        double *a = mo->a + o * pp, *c = mo->c + o * p;
        for (size_t k = 0; k < 3; k++) {
            add_pairs(bl->pair + (g * 3 + k) * bl->tp, p, undifferenced ? 1.0 : 1.0 - phi[k], a, c, mo);
            if (undifferenced) add_firsts(bl->first + (g * 3 + k) * bl->tf, p, a, c, mo);
        }
        mo->rows[o++] = 3 * (bl->n_pair[g] + (undifferenced ? bl->n_first[g] : 0));
    }
    for (size_t u = 0; u < p; u++)
        for (size_t v = 0; v < u; v++) {
            mo->xx[u * p + v] = mo->xx[v * p + u];
            mo->zz[u * p + v] = mo->zz[v * p + u];
        }
    return BEM_OK;
}

/* Body-axis residuals e = y - X b along each sequence: the AR(1)
 * coefficient per axis, sum e_r e_j / sum e_j^2 over consecutive pairs
 * (e_r = e_j + h, h = dy - dx b, from the pair blocks), kept inside
 * [-0.95, 0.95] so that the differencing never removes the signal. */
void bem_qd_phi(const bem_qd_blocks *bl, const unsigned char *keep, const double *b, double phi[3])
{
    const size_t p = (size_t)bl->p, m = 3 * p + 2, dy = QD_DY(p), xj = QD_XJ(p), yj = QD_YJ(p);
    double num[3] = {0}, den[3] = {0};
    for (size_t g = 0; g < bl->n_cl; g++) {
        if (keep && !keep[g]) continue;
        for (size_t k = 0; k < 3; k++) {
            const double *t = bl->pair + (g * 3 + k) * bl->tp;
            double ee = tri(t, m, yj, yj), he = tri(t, m, dy, yj);
            for (size_t u = 0; u < p; u++) {
                ee -= 2.0 * b[u] * tri(t, m, xj + u, yj);
                he -= b[u] * (tri(t, m, u, yj) + tri(t, m, dy, xj + u));
                for (size_t v = 0; v < p; v++) {
                    ee += b[u] * b[v] * tri(t, m, xj + u, xj + v);
                    he += b[u] * b[v] * tri(t, m, u, xj + v);
                }
            }
            den[k] += ee;
            num[k] += ee + he;
        }
    }
    for (int k = 0; k < 3; k++)
        phi[k] = den[k] > 0.0 ? fmax(-0.95, fmin(0.95, num[k] / den[k])) : 0.0;
}

void bem_qd_moments_free(bem_qd_moments *mo)
{
    if (!mo) return;
    BEM_FREE(mo->a, mo->c, mo->rows);
    memset(mo, 0, sizeof *mo);
}

/* The free columns' square system of the summed blocks. */
static void free_system(const bem_qd_moments *mo, const int *idx, int q, double *a, double *c)
{
    const size_t p = (size_t)mo->p;
    memset(a, 0, (size_t)(q * q) * sizeof *a);
    memset(c, 0, (size_t)q * sizeof *c);
    for (size_t g = 0; g < mo->n_cl; g++) {
        const double *ag = mo->a + g * p * p, *cg = mo->c + g * p;
        for (int u = 0; u < q; u++) {
            c[u] += cg[idx[u]];
            for (int v = 0; v < q; v++) a[u * q + v] += ag[(size_t)idx[u] * p + (size_t)idx[v]];
        }
    }
}

int bem_qd_solve_sums(int p, const double *a, const double *c, const int *nonneg, double *beta,
                      double *beta_u, int *clamped)
{
    int free_col[BEM_MAX_REG], q = p;
    for (int j = 0; j < p; j++) free_col[j] = 1, clamped[j] = 0;
    for (int pass = 0;; pass++) {
        int idx[BEM_MAX_REG];
        double af[BEM_MAX_REG * BEM_MAX_REG], cf[BEM_MAX_REG], b[BEM_MAX_REG];
        q = 0;
        for (int j = 0; j < p; j++)
            if (free_col[j]) idx[q++] = j;
        for (int u = 0; u < q; u++) {
            cf[u] = c[idx[u]];
            for (int v = 0; v < q; v++) af[u * q + v] = a[idx[u] * p + idx[v]];
        }
        if (!lu_solve(q, af, 1, cf, b)) return -1;
        for (int j = 0; j < p; j++) beta[j] = 0.0;
        for (int u = 0; u < q; u++) beta[idx[u]] = b[u];
        if (pass == 0 && beta_u) memcpy(beta_u, beta, (size_t)p * sizeof *beta);
        int worst = -1;
        for (int j = 0; j < p; j++)
            if (free_col[j] && nonneg && nonneg[j] && beta[j] < 0.0 &&
                (worst < 0 || beta[j] < beta[worst]))
                worst = j;
        if (worst < 0) return q;
        if (q == 1) return 0;
        free_col[worst] = 0;
        clamped[worst] = 1;
    }
}

bem_status bem_qd_solve(const bem_qd_moments *mo, const int *nonneg, bem_qd_fit *out,
                        bem_error *err)
{
    const int p = mo->p;
    memset(out, 0, sizeof *out);
    int all[BEM_MAX_REG];
    for (int j = 0; j < p; j++) all[j] = j;
    double a[BEM_MAX_REG * BEM_MAX_REG], c[BEM_MAX_REG];
    free_system(mo, all, p, a, c);
    const int q = bem_qd_solve_sums(p, a, c, nonneg, out->beta, out->beta_u, out->clamped);
    if (q < 0)
        return bem_error_set(err, BEM_ERR_RANK, "the instruments do not identify the %d "
                             "coefficient%s", p, p == 1 ? "" : "s");
    if (q == 0)
        return bem_error_set(err, BEM_ERR_RANK,
                             "every coefficient is held at its bound: nothing to fit");
    out->p = p;
    out->p_free = q;
    return BEM_OK;
}

/* Covariances of the solution on the free columns idx[0..q) with
 * coefficients b (full p): naive sigma^2 A^-1 Z'Z A^-T and clustered by
 * sequence, into full-p row-major cov and cov_cl (NAN without 2 groups). */
static int qd_covariance(const bem_qd_moments *mo, const int *idx, int q, const double *b,
                         double *cov, double *cov_cl)
{
    const size_t p = (size_t)mo->p;
    double a[BEM_MAX_REG * BEM_MAX_REG], c[BEM_MAX_REG], eye[BEM_MAX_REG * BEM_MAX_REG],
        ai[BEM_MAX_REG * BEM_MAX_REG];
    free_system(mo, idx, q, a, c);
    for (int u = 0; u < q * q; u++) eye[u] = 0.0;
    for (int u = 0; u < q; u++) eye[u * q + u] = 1.0;
    if (!lu_solve(q, a, q, eye, ai)) return 0;
    size_t rows = 0;
    for (size_t g = 0; g < mo->n_cl; g++) rows += mo->rows[g];
    /* sum e~^2 = y'y - 2 b'X'y + b'X'X b */
    double sse = mo->yy;
    for (size_t u = 0; u < p; u++) {
        sse -= 2.0 * b[u] * mo->xy[u];
        for (size_t v = 0; v < p; v++) sse += b[u] * mo->xx[u * p + v] * b[v];
    }
    const double dof = (double)rows - q, sigma2 = dof > 0 ? fmax(sse, 0.0) / dof : (double)NAN;
    for (size_t u = 0; u < p * p; u++) cov[u] = 0.0, cov_cl[u] = (double)NAN;
    for (int u = 0; u < q; u++)
        for (int v = 0; v < q; v++) {
            double t = 0.0;
            for (int k = 0; k < q; k++)
                for (int l = 0; l < q; l++)
                    t += ai[u * q + k] * mo->zz[(size_t)idx[k] * p + (size_t)idx[l]] * ai[v * q + l];
            cov[(size_t)idx[u] * p + (size_t)idx[v]] = sigma2 * t;
        }
    if (mo->n_cl < 2) return 1;
    /* Clustered: the jackknife over sequences (CR3), b_(g) from the summed
     * blocks less sequence g, V = (G-1)/G sum (b_(g) - b)(b_(g) - b)'. It is
     * what CR2 approximates for few, unequal clusters, where CR1 is 2-10 %
     * optimistic (docs/statistics.md §4), and costs one q x q solve per
     * sequence. */
    const double G = (double)mo->n_cl;
    double v[BEM_MAX_REG * BEM_MAX_REG] = {0};
    for (size_t g = 0; g < mo->n_cl; g++) {
        /* The sums less sequence g as the total less its block: O(G) in
         * all, where summing the other G - 1 blocks anew was O(G^2). */
        double ag[BEM_MAX_REG * BEM_MAX_REG], cg[BEM_MAX_REG], bg[BEM_MAX_REG];
        const double *a_g = mo->a + g * p * p, *c_g = mo->c + g * p;
        for (int u = 0; u < q; u++) {
            cg[u] = c[u] - c_g[idx[u]];
            for (int w = 0; w < q; w++)
                ag[u * q + w] = a[u * q + w] - a_g[(size_t)idx[u] * p + (size_t)idx[w]];
        }
        if (!lu_solve(q, ag, 1, cg, bg)) return 0;
        for (int u = 0; u < q; u++) bg[u] -= b[idx[u]];
        for (int u = 0; u < q; u++)
            for (int w = 0; w < q; w++) v[u * q + w] += bg[u] * bg[w];
    }
    for (int u = 0; u < q; u++)
        for (int w = 0; w < q; w++)
            cov_cl[(size_t)idx[u] * p + (size_t)idx[w]] = (G - 1.0) / G * v[u * q + w];
    for (size_t u = 0; u < p * p; u++)
        if (isnan(cov_cl[u])) cov_cl[u] = 0.0;
    return 1;
}

bem_status bem_qd_errors(const bem_qd_moments *mo, bem_qd_fit *f, bem_error *err)
{
    const int p = mo->p;
    int idx[BEM_MAX_REG], q = 0, all[BEM_MAX_REG];
    for (int j = 0; j < p; j++) {
        all[j] = j;
        if (!f->clamped[j]) idx[q++] = j;
    }
    double *cov_u = f->cov_u, *cov_ucl = f->cov_cluster_u;
    if (!qd_covariance(mo, idx, q, f->beta, f->cov, f->cov_cluster) ||
        !qd_covariance(mo, all, p, f->beta_u, cov_u, cov_ucl))
        return bem_error_set(err, BEM_ERR_RANK, "the instruments do not identify the "
                             "coefficients of a jackknife replicate");
    const int clustered = mo->n_cl > 1;
    for (int j = 0; j < p; j++) {
        f->se[j] = sqrt(fmax(f->cov[j * p + j], 0.0));
        f->se_cluster[j] = clustered ? sqrt(fmax(f->cov_cluster[j * p + j], 0.0)) : (double)NAN;
        f->se_u[j] = sqrt(fmax(clustered ? cov_ucl[j * p + j] : cov_u[j * p + j], 0.0));
    }
    if (!clustered)
        for (int u = 0; u < p * p; u++) f->cov_cluster[u] = f->cov_cluster_u[u] = (double)NAN;
    return BEM_OK;
}

bem_status bem_qd_fit_blocks(const bem_qd_blocks *bl, const unsigned char *keep, const int *nonneg,
                             bem_qd_fit *out, bem_error *err)
{
    /* phi from the undifferenced IV (ivf), then three rounds of
     * differencing with phi from the previous round's unconstrained
     * residuals (docs/statistics.md §2). */
    bem_qd_moments mo;
    double phi[3] = {0, 0, 0};
    bem_status st = bem_qd_moments_build(bl, keep, phi, 1, &mo, err);
    for (int it = 0; st == BEM_OK && it <= 3; it++) {
        st = bem_qd_solve(&mo, nonneg, out, err);
        if (st != BEM_OK) break;
        if (it == 3) {
            st = bem_qd_errors(&mo, out, err);
            break;
        }
        bem_qd_phi(bl, keep, out->beta_u, phi);
        bem_qd_moments_free(&mo);
        st = bem_qd_moments_build(bl, keep, phi, 0, &mo, err);
    }
    bem_qd_moments_free(&mo);
    memcpy(out->phi, phi, sizeof out->phi);
    return st;
}
