/* The design over a data set, the regression rows of a model, and the fit
 * of a model with its cross-validation (design.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
#include "bemfit/core/error.h"
#include "bemfit/core/rng.h"
#include "bemfit/engine/blade.h"
#include "bemfit/fit/design.h"
#include "bemfit/kin/rotation.h"
#include "bemfit/fit/lsq.h"
#include "bemfit/fit/model.h"
#include "bemfit/io/dataset.h"
#include "fit_internal.h"

bem_status bem_design_from_dataset(const bem_dataset *ds, int n_terms,
                                   const char *const *term_names, bem_design *d,
                                   double **terms_buf, bem_error *err)
{
    memset(d, 0, sizeof *d);
    *terms_buf = NULL;
    if (n_terms < 0 || n_terms > BEM_MAX_EXTRA)
        return bem_error_set(err, BEM_ERR_RANGE, "%d terms, at most %d", n_terms, BEM_MAX_EXTRA);
    const size_t per = ds->n * (size_t)n_terms * 3;
    if (n_terms > 0) {
        for (size_t i = 0; i < ds->n; i++)
            if (ds->sums[i].n_extra < n_terms || (ds->iv && ds->iv[i].n_extra < n_terms))
                return bem_error_set(err, BEM_ERR_RANGE,
                                     "wingbeat %zu carries %d term regressors, %d needed (terms "
                                     "need a wingbeat table)",
                                     i + 1, ds->sums[i].n_extra, n_terms);
        /* The terms, then their instruments: the same regressors of the
         * frozen-translation copies. */
        double *t = malloc((ds->iv ? 2 : 1) * per * sizeof *t);
        if (!t) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for the term regressors");
        for (int w = 0; w < (ds->iv ? 2 : 1); w++) {
            const bem_sums *s = w ? ds->iv : ds->sums;
            for (size_t i = 0; i < ds->n; i++)
                for (int k = 0; k < n_terms; k++)
                    for (int ax = 0; ax < 3; ax++)
                        t[(size_t)w * per + (i * (size_t)n_terms + (size_t)k) * 3 + (size_t)ax] =
                            s[i].extra[k][0][ax] + s[i].extra[k][1][ax];
        }
        *terms_buf = t;
    }
    d->n = ds->n;
    d->sums = ds->sums;
    d->n_terms = n_terms;
    d->term_names = term_names;
    d->terms = *terms_buf;
    d->cluster = ds->seq_id;
    d->n_clusters = ds->n_seq;
    d->iv = ds->iv;
    d->iv_terms = ds->iv && n_terms > 0 ? *terms_buf + per : NULL;
    d->prev = ds->prev;
    d->moment_row = ds->moment_row;
    return BEM_OK;
}


/* A row from sums s, with base columns pa and d0 on axis ax, and the
 * wingbeat's term block t (n_terms x 3): the response and regressors of
 * MODEL.md §7 (§9 per step). */
static int row_of(const bem_sums *s, double pa, double d0, const double *t, const bem_model *m,
                  int ax, double *x, double *y)
{
    int c = 0;
    x[c++] = pa;
    if (!m->no_drag_offset) x[c++] = d0;
    double v = s->fmeas[ax] - (m->no_added_mass ? 0.0 : bem_lr_sum(s->am, ax));
    for (int k = 0; k < m->n_terms; k++) {
        const double tk = t[(size_t)m->term[k] * 3 + (size_t)ax];
        if (m->fixed[k]) v -= m->strength[k] * tk;
        else x[c++] = tk;
    }
    *y = v;
    return c;
}

int bem_design_row_sums(const bem_sums *s, const bem_model *m, int ax, double *x, double *y)
{
    double t[BEM_MAX_EXTRA * 3];
    for (int k = 0; k < s->n_extra; k++)
        for (int a = 0; a < 3; a++) t[k * 3 + a] = s->extra[k][0][a] + s->extra[k][1][a];
    return row_of(s, bem_lr_sum(s->pa, ax), bem_lr_sum(s->d0, ax), t, m, ax, x, y);
}

/* Base column `col` (0: Sigma_Pa, 1: Sigma_D0) of wingbeat i on axis ax:
 * from a chord point's table (bem_design.chord or .chord_iv), else from
 * the sums s. */
static double base_column(const double *chord, size_t stride, const bem_sums *s, size_t i, int col,
                          int ax)
{
    if (chord) return chord[i * stride + 3 * (size_t)col + (size_t)ax];
    return bem_lr_sum(col ? s[i].d0 : s[i].pa, ax);
}

double bem_design_pa(const bem_design *d, size_t i, int ax)
{
    return base_column(d->chord, d->chord_stride, d->sums, i, 0, ax);
}

double bem_design_d0(const bem_design *d, size_t i, int ax)
{
    return base_column(d->chord, d->chord_stride, d->sums, i, 1, ax);
}

int bem_design_row(const bem_design *d, const bem_model *m, size_t i, int ax, double *x, double *y)
{
    const double *t = m->n_terms ? bem_design_term(d, i, 0) : NULL;
    return row_of(&d->sums[i], bem_design_pa(d, i, ax), bem_design_d0(d, i, ax), t, m, ax, x, y);
}

int bem_design_row_iv(const bem_design *d, const bem_model *m, size_t i, int ax, double *z)
{
    const double *t = m->n_terms ? d->iv_terms + i * (size_t)d->n_terms * 3 : NULL;
    double unused;
    return row_of(&d->iv[i], base_column(d->chord_iv, d->chord_stride, d->iv, i, 0, ax),
                  base_column(d->chord_iv, d->chord_stride, d->iv, i, 1, ax), t, m, ax, z, &unused);
}

void bem_fit_predict(const bem_design *d, const bem_model *m, const bem_fit *f, size_t i,
                     double out[3])
{
    for (int ax = 0; ax < 3; ax++) {
        out[ax] = bem_model_force_axis(f->c_pa, f->c_d0, bem_design_pa(d, i, ax),
                                       bem_design_d0(d, i, ax), !m->no_added_mass,
                                       bem_lr_sum(d->sums[i].am, ax));
        for (int k = 0; k < m->n_terms; k++)
            out[ax] += f->coef_term[k] * bem_design_term(d, i, m->term[k])[ax];
    }
}

bem_status bem_fit_name_columns(int n_terms, const char *const *term_names, const bem_model *m,
                                bem_fit *out, int col_term[BEM_MAX_REG], bem_error *err)
{
    int p = 0;
    out->names[p++] = "C_Pa";
    if (!m->no_drag_offset) out->names[p++] = "C_D0";
    for (int k = 0; k < m->n_terms; k++) {
        if (m->term[k] < 0 || m->term[k] >= n_terms)
            return bem_error_set(err, BEM_ERR_RANGE, "model term %d is not in the design", m->term[k]);
        col_term[k] = -1;
        if (m->fixed[k]) continue;
        if (p == BEM_MAX_REG)
            return bem_error_set(err, BEM_ERR_RANGE, "more than %d coefficients", BEM_MAX_REG);
        col_term[k] = p;
        out->names[p++] = term_names[m->term[k]];
    }
    out->p = p;
    return BEM_OK;
}

static bem_status too_few(const bem_fit *f, size_t n, bem_error *err)
{
    char list[256] = "";
    for (int k = 0, len = 0; k < f->p && len < 200; k++)
        len += snprintf(list + len, sizeof list - (size_t)len, "%s%s", k ? ", " : "", f->names[k]);
    return bem_error_set(err, BEM_ERR_RANK,
                         "%zu wingbeat%s for %d coefficients (%s): need at least %d wingbeats", n,
                         n == 1 ? "" : "s", f->p, list, f->p);
}

/* The rows of the masked wingbeats into x, y, with clusters renumbered over
 * the wingbeats used, so that the CR1 factor counts only sequences that are
 * present; returns that count. remap: n_clusters + 1 scratch. */
static size_t fill_rows(const bem_design *d, const bem_model *m, const unsigned char *mask,
                        int p, double *x, double *y, int *cl, int *remap)
{
    for (size_t g = 0; g <= d->n_clusters; g++) remap[g] = -1;
    size_t n_cl = 0, r = 0;
    for (size_t i = 0; i < d->n; i++) {
        if (mask && !mask[i]) continue;
        int g = d->cluster ? d->cluster[i] : 0;
        if (remap[g] < 0) remap[g] = (int)n_cl++;
        cl[r] = remap[g];
        for (int ax = 0; ax < 3; ax++)
            bem_design_row(d, m, i, ax, x + (3 * r + (size_t)ax) * (size_t)p, y + 3 * r + (size_t)ax);
        r++;
    }
    return n_cl;
}

/* Identical design rows in every wingbeat make each term constant across
 * wingbeats: the coefficients would rest on one wingbeat's three axes and
 * the per-axis goodness of fit would be undefined. Real recordings never
 * do this; an export that repeats one row does. */
static bem_status check_rows_vary(size_t n, int p, const double *x, bem_error *err)
{
    size_t differ = 1;
    while (differ < n && memcmp(x, x + 3 * differ * (size_t)p, 3 * (size_t)p * sizeof *x) == 0)
        differ++;
    if (n > 1 && differ == n)
        return bem_error_set(err, BEM_ERR_RANK,
                             "rank deficient across wingbeats: all %zu wingbeats have the same "
                             "blade-element sums, so %s constant across wingbeats and the fit would "
                             "rest on one wingbeat (rows repeated in the export?)",
                             n, p == 1 ? "the term of C_Pa is" : p == 2 ? "the terms of C_Pa and C_D0 are"
                                                                          : "the model's terms are");
    return BEM_OK;
}

/* What follows from the fit's beta, errors and RSS per model term, the
 * information criteria and the 95 % intervals (bound rule of design.h). */
static void finish_solution(const bem_model *m, const int *col_term, const int *nonneg,
                            int clustered, bem_fit *out)
{
    out->c_pa = out->beta[BEM_COEF_PA];
    out->c_d0 = m->no_drag_offset ? 0.0 : out->beta[BEM_COEF_D0];
    out->c_d0_constrained = !m->no_drag_offset && out->clamped[BEM_COEF_D0];
    for (int k = 0; k < m->n_terms; k++) {
        const int c = col_term[k];
        out->coef_term[k] = m->fixed[k] ? m->strength[k] : out->beta[c];
        out->se_term[k] = m->fixed[k] ? 0.0 : clustered ? out->se_cluster[c] : out->se[c];
    }
    const double nobs = (double)out->n_obs, ll = nobs * log(out->rss / nobs);
    out->aic = ll + 2.0 * out->p_free;
    out->bic = ll + log(nobs) * out->p_free;
    for (int j = 0; j < out->p; j++) {
        if (nonneg[j]) { /* docs/statistics.md §4: the unconstrained interval clipped at 0 */
            out->lo[j] = fmax(0.0, out->beta_u[j] - BEM_Z95 * out->se_u[j]);
            out->hi[j] = fmax(0.0, out->beta_u[j] + BEM_Z95 * out->se_u[j]);
        } else {
            const double se = clustered ? out->se_cluster[j] : out->se[j];
            out->lo[j] = out->beta[j] - BEM_Z95 * se;
            out->hi[j] = out->beta[j] + BEM_Z95 * se;
        }
    }
}

/* A solver's coefficients, errors and constraints into the fit's headline. */
static void set_solution(bem_fit *out, const double *beta, const double *se, const double *se_cl,
                         const double *cov, const double *cov_cl, const int *clamped, int p_free)
{
    memcpy(out->beta, beta, sizeof out->beta);
    memcpy(out->se, se, sizeof out->se);
    memcpy(out->se_cluster, se_cl, sizeof out->se_cluster);
    memcpy(out->cov, cov, sizeof out->cov);
    memcpy(out->cov_cluster, cov_cl, sizeof out->cov_cluster);
    memcpy(out->clamped, clamped, sizeof out->clamped);
    out->p_free = p_free;
}

void bem_fit_take_ols(const bem_model *m, const bem_fit_result *r, const bem_fit_result *u,
                      const int *col_term, const int *nonneg, int clustered, bem_fit *out)
{
    set_solution(out, r->beta, r->se, r->se_cluster, r->cov, r->cov_cluster, r->clamped, r->p_free);
    out->n_obs = r->n_obs;
    out->rss = r->rss;
    out->mse = r->mse;
    out->cond = r->cond;
    for (int j = 0; j < r->p; j++) {
        out->beta_u[j] = u->beta[j];
        out->se_u[j] = clustered ? u->se_cluster[j] : u->se[j];
    }
    memcpy(out->cov_u, u->cov, sizeof out->cov_u);
    memcpy(out->cov_cluster_u, u->cov_cluster, sizeof out->cov_cluster_u);
    out->estimator = BEM_EST_OLS;
    finish_solution(m, col_term, nonneg, clustered, out);
    bem_fit_ols *o = &out->ols;
    memcpy(o->beta, out->beta, sizeof o->beta);
    memcpy(o->se, out->se, sizeof o->se);
    memcpy(o->se_cluster, out->se_cluster, sizeof o->se_cluster);
    memcpy(o->lo, out->lo, sizeof o->lo);
    memcpy(o->hi, out->hi, sizeof o->hi);
    memcpy(o->beta_u, out->beta_u, sizeof o->beta_u);
    memcpy(o->se_u, out->se_u, sizeof o->se_u);
    memcpy(o->clamped, out->clamped, sizeof o->clamped);
    o->mse = out->mse;
}

/* The least-squares solution into the fit (the headline until ivqd
 * replaces it) and into its OLS record; the unconstrained refit when a
 * coefficient was held at its bound gives the interval there. */
static bem_status take_solution(const bem_model *m, const bem_fit_problem *pb,
                                const bem_fit_result *r, const int *col_term, int clustered,
                                bem_fit *out, bem_error *err)
{
    bem_fit_result u = *r;
    if (r->p_free < r->p) {
        bem_fit_problem free_pb = *pb;
        free_pb.nonneg = NULL;
        bem_status st = bem_fit_solve(&free_pb, &u, err);
        if (st != BEM_OK) return st;
    }
    bem_fit_take_ols(m, r, &u, col_term, pb->nonneg, clustered, out);
    return BEM_OK;
}

/* The corrected fit f as the headline, with its RSS and MSE on the fit's
 * lab rows x, y (n_obs x p). */
static void take_qd(bem_fit *out, const bem_qd_fit *f, const double *x, const double *y)
{
    set_solution(out, f->beta, f->se, f->se_cluster, f->cov, f->cov_cluster, f->clamped, f->p_free);
    memcpy(out->beta_u, f->beta_u, sizeof out->beta_u);
    memcpy(out->se_u, f->se_u, sizeof out->se_u);
    memcpy(out->cov_u, f->cov_u, sizeof out->cov_u);
    memcpy(out->cov_cluster_u, f->cov_cluster_u, sizeof out->cov_cluster_u);
    memcpy(out->phi, f->phi, sizeof out->phi);
    const size_t p = (size_t)out->p;
    double rss = 0.0;
    for (size_t i = 0; i < out->n_obs; i++) {
        double e = y[i];
        for (size_t j = 0; j < p; j++) e -= x[i * p + j] * out->beta[j];
        rss += e * e;
    }
    out->rss = rss;
    out->mse = rss / (double)out->n_obs;
    out->estimator = BEM_EST_IVQD;
}

/* The corrected fit (ivqd.c) as the headline, over the OLS one; without
 * instruments or consecutive wingbeats the OLS fit stays, and
 * out->fallback says why. x, y: the lab rows of the fit (for the MSE). */
static bem_status take_ivqd(const bem_design *d, const bem_model *m, const unsigned char *mask,
                            const int *cl, size_t n_cl, const int *nonneg, const int *col_term,
                            int clustered, const double *x, const double *y, bem_fit *out,
                            bem_error *err)
{
    if (!d->iv) {
        out->fallback = "the data carry no instruments (a sums table without IPa_*, ID0_* "
                        "columns): "
                        "coefficients by OLS, which the feedback of the body's motion biases";
        return BEM_OK;
    }
    const int p = out->p;
    bem_qd_data q;
    bem_status st = bem_qd_data_build(d, m, mask, d->cluster ? cl : NULL, d->cluster ? n_cl : 1,
                                      p, &q, err);
    if (st != BEM_OK) return st;
    bem_qd_blocks bl = {0};
    bem_qd_fit f;
    bem_error e2 = {0};
    if (q.n_pairs < (size_t)p) {
        out->fallback = "too few wingbeats follow another of their sequence (by wingbeat "
                        "number) for the corrected fit: coefficients by OLS";
    } else if ((st = bem_qd_blocks_build(&q, &bl, err)) != BEM_OK) {
        /* out of memory, said */
    } else if ((st = bem_qd_fit_blocks(&bl, NULL, nonneg, &f, &e2)) == BEM_ERR_RANK) {
        out->fallback = "the instruments do not identify the coefficients: coefficients by OLS";
        st = BEM_OK;
    } else if (st != BEM_OK) {
        *err = e2;
    } else {
        take_qd(out, &f, x, y);
        finish_solution(m, col_term, nonneg, clustered, out);
        for (int j = 0; j < p; j++) {
            const double se = out->clamped[j] ? out->se_u[j] : clustered ? out->se_cluster[j] : out->se[j];
            if (se > 0.0) out->ols_shift = fmax(out->ols_shift, fabs(out->beta[j] - out->ols.beta[j]) / se);
        }
    }
    bem_qd_blocks_free(&bl);
    bem_qd_data_free(&q);
    return st;
}

/* Body-axis goodness of fit of the whole model force (MODEL.md §7). */
static bem_status fit_axes(const bem_design *d, const bem_model *m, const unsigned char *mask,
                           bem_fit *out, bem_error *err)
{
    const size_t n_all = out->n;
    double *meas = malloc(3 * n_all * sizeof *meas), *fit = malloc(3 * n_all * sizeof *fit);
    if (!meas || !fit) {
        free(meas);
        free(fit);
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    }
    size_t r = 0;
    for (size_t i = 0; i < d->n; i++) {
        if ((mask && !mask[i]) || (d->moment_row && d->moment_row[i])) continue;
        double pred[3];
        bem_fit_predict(d, m, out, i, pred);
        double tmp[9];
        const double *rb = bem_design_rotation(d, i, tmp);
        bem_mat3t_vec(rb, d->sums[i].fmeas, meas + 3 * r);
        bem_mat3t_vec(rb, pred, fit + 3 * r);
        r++;
    }
    const size_t n = r; /* the force rows */
    for (int ax = 0; ax < 3; ax++) bem_line_fit_compute(n, meas + ax, fit + ax, 3, &out->axis[ax]);
    free(meas);
    free(fit);
    return BEM_OK;
}

bem_status bem_fit_model(const bem_design *d, const bem_model *m, const unsigned char *mask,
                         bem_fit *out, bem_error *err)
{
    memset(out, 0, sizeof *out);
    out->model = *m;
    out->cv_mse = (double)NAN;
    int col_term[BEM_MAX_REG];
    bem_status st = bem_fit_name_columns(d->n_terms, d->term_names, m, out, col_term, err);
    if (st != BEM_OK) return st;
    const int p = out->p;
    size_t n = 0;
    for (size_t i = 0; i < d->n; i++) n += !mask || mask[i];
    if (n < (size_t)p) return too_few(out, n, err);
    double *x = malloc(3 * n * (size_t)p * sizeof *x), *y = malloc(3 * n * sizeof *y);
    int *cl = malloc(n * sizeof *cl), *remap = malloc((d->n_clusters + 1) * sizeof *remap);
    if (!x || !y || !cl || !remap) {
        st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory for %zu wingbeats", n);
        goto done;
    }
    const size_t n_cl = fill_rows(d, m, mask, p, x, y, cl, remap);
    st = check_rows_vary(n, p, x, err);
    if (st != BEM_OK) goto done;
    int nonneg[BEM_MAX_REG] = {0};
    if (!m->no_drag_offset) nonneg[BEM_COEF_D0] = 1; /* C_D0 >= 0 (MODEL.md §7) */
    bem_fit_problem pb = {.n = n, .p = p, .x = x, .y = y, .cluster = d->cluster ? cl : NULL,
                          .n_clusters = n_cl, .nonneg = nonneg, .names = out->names};
    bem_fit_result r;
    st = bem_fit_solve(&pb, &r, err);
    if (st != BEM_OK) goto done;
    out->n = n;
    out->n_clusters = n_cl;
    const int clustered = d->cluster && n_cl > 1;
    st = take_solution(m, &pb, &r, col_term, clustered, out, err);
    if (st == BEM_OK && m->estimator == BEM_EST_IVQD)
        st = take_ivqd(d, m, mask, cl, n_cl, nonneg, col_term, clustered, x, y, out, err);
    if (st == BEM_OK) st = fit_axes(d, m, mask, out, err);
done:
    BEM_FREE(x, y, cl, remap);
    return st;
}

bem_status bem_fit_dataset(const bem_dataset *ds, const bem_model *m, bem_fit *out,
                           bem_error *err)
{
    memset(out, 0, sizeof *out);
    bem_design d;
    double *terms = NULL;
    bem_status st = bem_design_from_dataset(ds, 0, NULL, &d, &terms, err);
    if (st == BEM_OK) st = bem_fit_model(&d, m, NULL, out, err);
    free(terms);
    return st;
}

/* fold[g] for every sequence g: a seeded Fisher-Yates shuffle dealt round robin. */
int *bem_cv_assign_folds(size_t n_clusters, int folds, uint64_t seed)
{
    size_t *perm = malloc(n_clusters * sizeof *perm);
    int *fold = malloc(n_clusters * sizeof *fold);
    if (!perm || !fold) {
        free(perm);
        free(fold);
        return NULL;
    }
    for (size_t g = 0; g < n_clusters; g++) perm[g] = g;
    uint64_t s = seed;
    for (size_t g = n_clusters; g > 1; g--) {
        size_t j = (size_t)(bem_splitmix64(&s) % g), t = perm[g - 1];
        perm[g - 1] = perm[j];
        perm[j] = t;
    }
    for (size_t k = 0; k < n_clusters; k++) fold[perm[k]] = (int)(k % (size_t)folds);
    free(perm);
    return fold;
}

/* What the folds of one model share: the rows of every wingbeat, lab axes
 * (fill_rows' numbering), and the corrected fit's per-sequence blocks;
 * usable when the model is fitted by ivqd and every predecessor lies in its
 * wingbeat's sequence, so that a fold's training set is whole blocks. */
typedef struct {
    int usable, p;
    double *x, *y, *xt, *yt; /* all rows; a fold's training rows */
    int *cl, *remap;
    unsigned char *keep;     /* per block cluster: in the fold's training set */
    bem_qd_data q;
    bem_qd_blocks bl;
} fold_share;

static void fold_share_free(fold_share *sh)
{
    BEM_FREE(sh->x, sh->y, sh->xt, sh->yt, sh->cl, sh->remap, sh->keep);
    bem_qd_blocks_free(&sh->bl);
    bem_qd_data_free(&sh->q);
}

/* Out of memory leaves the share unusable: every fold then fits alone, and
 * says so itself. */
static void fold_share_build(const bem_design *d, const bem_model *m, fold_share *sh)
{
    memset(sh, 0, sizeof *sh);
    bem_fit names;
    int col_term[BEM_MAX_REG];
    bem_error ignored = {0};
    if (m->estimator != BEM_EST_IVQD || !d->iv || !d->cluster ||
        bem_fit_name_columns(d->n_terms, d->term_names, m, &names, col_term, &ignored) != BEM_OK)
        return;
    const size_t n = d->n, p = (size_t)names.p;
    sh->p = names.p;
    sh->x = malloc(3 * (n ? n : 1) * p * sizeof *sh->x);
    sh->y = malloc(3 * (n ? n : 1) * sizeof *sh->y);
    sh->xt = malloc(3 * (n ? n : 1) * p * sizeof *sh->xt);
    sh->yt = malloc(3 * (n ? n : 1) * sizeof *sh->yt);
    sh->cl = malloc((n ? n : 1) * sizeof *sh->cl);
    sh->remap = malloc((d->n_clusters + 1) * sizeof *sh->remap);
    sh->keep = malloc(d->n_clusters + 1);
    if (!sh->x || !sh->y || !sh->xt || !sh->yt || !sh->cl || !sh->remap || !sh->keep) return;
    const size_t n_cl = fill_rows(d, m, NULL, names.p, sh->x, sh->y, sh->cl, sh->remap);
    if (bem_qd_data_build(d, m, NULL, sh->cl, n_cl, names.p, &sh->q, &ignored) != BEM_OK ||
        bem_qd_blocks_build(&sh->q, &sh->bl, &ignored) != BEM_OK)
        return;
    sh->usable = sh->bl.within;
}

/* The corrected fit of the wingbeats of mask (whole sequences, those of
 * sh->keep) from the shared blocks, bitwise bem_fit_model's headline (the
 * same rows and sequences, summed in the same order); *done 0 when it
 * needs bem_fit_model itself: too few wingbeats or pairs, rows that do not
 * vary, instruments that do not identify, or any error, each of which
 * bem_fit_model reports or answers with OLS. */
static void fold_fit_shared(const bem_design *d, const bem_model *m, const unsigned char *mask,
                            fold_share *sh, bem_fit *out, int *done)
{
    *done = 0;
    memset(out, 0, sizeof *out);
    out->model = *m;
    out->cv_mse = (double)NAN;
    int col_term[BEM_MAX_REG];
    bem_error ignored = {0};
    if (bem_fit_name_columns(d->n_terms, d->term_names, m, out, col_term, &ignored) != BEM_OK) return;
    const size_t p = (size_t)out->p;
    size_t n = 0, n_cl = 0;
    for (size_t i = 0; i < d->n; i++) {
        if (!mask[i]) continue;
        memcpy(sh->xt + 3 * n * p, sh->x + 3 * i * p, 3 * p * sizeof *sh->xt);
        memcpy(sh->yt + 3 * n, sh->y + 3 * i, 3 * sizeof *sh->yt);
        n++;
    }
    for (size_t g = 0; g < sh->bl.n_cl; g++) n_cl += sh->keep[g];
    if (n < p || check_rows_vary(n, out->p, sh->xt, &ignored) != BEM_OK ||
        bem_qd_blocks_pairs(&sh->bl, sh->keep) < p)
        return;
    int nonneg[BEM_MAX_REG] = {0};
    if (!m->no_drag_offset) nonneg[BEM_COEF_D0] = 1; /* C_D0 >= 0 (MODEL.md §7) */
    bem_qd_fit f;
    if (bem_qd_fit_blocks(&sh->bl, sh->keep, nonneg, &f, &ignored) != BEM_OK) return;
    out->n = n;
    out->n_clusters = n_cl;
    out->n_obs = 3 * n;
    take_qd(out, &f, sh->xt, sh->yt);
    finish_solution(m, col_term, nonneg, n_cl > 1, out);
    *done = 1;
}

bem_status bem_fit_folds(const bem_design *d, const bem_model *m, const int *fold, int folds,
                         bem_fit *train, bem_error *err)
{
    unsigned char *mask = malloc(d->n ? d->n : 1);
    if (!mask) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    fold_share sh;
    fold_share_build(d, m, &sh);
    bem_status st = BEM_OK;
    for (int k = 0; k < folds && st == BEM_OK; k++) {
        int done = 0;
        for (size_t i = 0; i < d->n; i++) mask[i] = fold[d->cluster[i]] != k;
        if (sh.usable) {
            for (size_t g = 0; g < d->n_clusters; g++)
                if (sh.remap[g] >= 0) sh.keep[sh.remap[g]] = fold[g] != k;
            fold_fit_shared(d, m, mask, &sh, &train[k], &done);
        }
        if (!done) st = bem_fit_model(d, m, mask, &train[k], err);
    }
    fold_share_free(&sh);
    free(mask);
    return st;
}

double bem_fit_fold_sse(const bem_design *d, const bem_model *m, const bem_fit *f, const int *fold,
                        int k)
{
    double sse = 0.0;
    for (size_t i = 0; i < d->n; i++) {
        if (fold[d->cluster[i]] != k) continue;
        double pred[3];
        bem_fit_predict(d, m, f, i, pred);
        for (int ax = 0; ax < 3; ax++) {
            const double e = d->sums[i].fmeas[ax] - pred[ax];
            sse += e * e;
        }
    }
    return sse;
}

bem_status bem_fit_cross_validate(const bem_design *d, const bem_model *m, int folds,
                                  uint64_t seed, bem_fit *out, bem_error *err)
{
    if (!d->cluster || d->n_clusters < 2)
        return bem_error_set(err, BEM_ERR_RANGE,
                             "cross-validation by sequence needs at least 2 flight sequences");
    if ((size_t)folds > d->n_clusters) folds = (int)d->n_clusters;
    if (folds > BEM_MAX_FOLDS) folds = BEM_MAX_FOLDS;
    if (folds < 2) folds = 2;
    int *fold = bem_cv_assign_folds(d->n_clusters, folds, seed);
    bem_fit *train = malloc((size_t)folds * sizeof *train);
    if (!fold || !train) {
        free(fold);
        free(train);
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    }
    bem_status st = bem_fit_folds(d, m, fold, folds, train, err);
    double sse_total = 0.0;
    for (int k = 0; k < folds && st == BEM_OK; k++) {
        const double sse = bem_fit_fold_sse(d, m, &train[k], fold, k);
        out->cv_fold_sse[k] = sse;
        sse_total += sse;
    }
    out->cv_folds = folds;
    out->cv_mse = sse_total / (3.0 * (double)d->n);
    free(fold);
    free(train);
    return st;
}

double *bem_design_rotations(const bem_design *d)
{
    double *rb = malloc((d->n ? d->n : 1) * 9 * sizeof *rb);
    for (size_t i = 0; rb && i < d->n; i++) bem_body_rotation(d->sums[i].att_mean, rb + 9 * i);
    return rb;
}

const double *bem_design_rotation(const bem_design *d, size_t i, double tmp[9])
{
    if (d->rb) return d->rb + 9 * i;
    bem_body_rotation(d->sums[i].att_mean, tmp);
    return tmp;
}

const double *bem_design_term(const bem_design *d, size_t i, int t)
{
    return d->terms + (i * (size_t)d->n_terms + (size_t)t) * 3;
}
