/* The screen of candidate terms (identifiability, CV gain, evidence) and the
 * residuals against covariates and in force bins (diagnose.h, docs/diagnose.md). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/diagnose.h"
#include "bemfit/core/array.h"
#include "bemfit/core/distributions.h"
#include "bemfit/core/error.h"
#include "bemfit/engine/blade.h"
#include "bemfit/engine/effects.h"
#include "bemfit/fit/design.h"
#include "bemfit/fit/lsq.h"

/* The effective number of sequences behind a column whose part outside the
 * base columns is r (3 n): the Satterthwaite degrees of freedom of the
 * clustered variance under independent errors (Bell & McCaffrey 2002), which
 * is a sum over sequences g of chi-square(1) scaled by a_g = ||r_g||^2, so
 * (sum a_g)^2 / sum a_g^2 (docs/diagnose.md, n_eff). A column that lives
 * in a few sequences has few, whatever the number of wingbeats. */
static double clusters_effective(const bem_design *d, const double *r, double *a)
{
    memset(a, 0, d->n_clusters * sizeof *a);
    for (size_t k = 0; k < 3 * d->n; k++) a[d->cluster[k / 3]] += r[k] * r[k];
    double s = 0.0, s2 = 0.0;
    for (size_t g = 0; g < d->n_clusters; g++) {
        s += a[g];
        s2 += a[g] * a[g];
    }
    return s2 > 0.0 ? s * s / s2 : 0.0;
}

/* The regression of a column y (3 n, stacked lab axes) on the base columns
 * Sigma_Pa, [Sigma_D0]: its share outside their span, the coefficients and
 * the effective number of sequences of that share. */
static bem_status identifiability_col(const bem_design *d, const bem_model *base, const double *y,
                                      bem_screen_row *row, bem_error *err)
{
    const int p = base->no_drag_offset ? 1 : 2;
    const size_t nr = 3 * d->n;
    double *x = calloc(nr * (size_t)p, sizeof *x);
    if (!x) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    double yy = 0.0;
    for (size_t i = 0; i < d->n; i++)
        for (int ax = 0; ax < 3; ax++) {
            size_t r = 3 * i + (size_t)ax;
            x[r] = bem_design_pa(d, i, ax);
            if (p == 2) x[nr + r] = bem_design_d0(d, i, ax);
            yy += y[r] * y[r];
        }
    double beta[2], rss;
    bem_status st = bem_lsq(nr, p, x, y, beta, NULL, &rss, NULL, err);
    double *r = st == BEM_OK ? malloc((nr + d->n_clusters) * sizeof *r) : NULL;
    if (st == BEM_OK && !r) st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    if (st != BEM_OK) {
        free(x);
        return st;
    }
    for (size_t k = 0; k < nr; k++)
        r[k] = y[k] - x[k] * beta[0] - (p == 2 ? x[nr + k] * beta[1] : 0.0);
    row->clusters_eff = clusters_effective(d, r, r + nr);
    free(r);
    free(x);
    row->orthogonal = yy > 0.0 ? rss / yy : 0.0;
    row->bias_pa = beta[0];
    row->bias_d0 = p == 2 ? beta[1] : (double)NAN;
    return BEM_OK;
}

static bem_status identifiability(const bem_design *d, const bem_model *base, int t,
                                  bem_screen_row *row, bem_error *err)
{
    double *y = malloc(3 * d->n * sizeof *y);
    if (!y) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    for (size_t i = 0; i < d->n; i++)
        memcpy(y + 3 * i, bem_design_term(d, i, t), 3 * sizeof *y);
    bem_status st = identifiability_col(d, base, y, row, err);
    free(y);
    return st;
}

static int screen_cmp(const void *a, const void *b)
{
    const bem_screen_row *x = a, *y = b;
    if (x->cv_gain_pct != y->cv_gain_pct) return x->cv_gain_pct < y->cv_gain_pct ? 1 : -1;
    return x->term - y->term;
}

static int model_has(const bem_model *m, int t)
{
    for (int k = 0; k < m->n_terms; k++)
        if (m->term[k] == t) return 1;
    return 0;
}

/* The evidence rule of docs/diagnose.md. Strong: the strength is as far
 * from zero as 5 s.e. are under a normal reference (two-sided p = 5.7e-7),
 * referred instead to Student's t with the column's effective number of
 * sequences less one (Carter, Schnepel & Steigerwald 2017): a clustered
 * s.e. from a few sequences is itself noisy, and a normal reference then
 * passes a shape confined to them on null data (the null study of
 * docs/diagnose.md). And the held-out error falls (for a family, with the
 * shape chosen inside each training fold), so that neither an in-sample
 * fluke nor the freedom of a shape passes. The fold z is not required: an
 * effect confined to some sequences (clap-and-fling at small tip
 * separations) gains unevenly across folds, and a z of 10 folds then misses
 * it at 10 s.e. Weak: the held-out error falls at all, with some support
 * (z >= 2 or the t of 3 s.e.). */
#define P_5SIGMA 5.733031437583878e-07 /* erfc(5 / sqrt 2) */
#define P_3SIGMA 2.699796063260207e-03 /* erfc(3 / sqrt 2) */

static void set_evidence(bem_screen_row *row)
{
    const double df = row->clusters_eff - 1.0, t_stat = fabs(row->t);
    row->t_strong = bem_t_critical(P_5SIGMA, df);
    row->detectable = row->t_strong * row->se;
    row->evidence = 0;
    if (row->cv_gain_pct > 0.0 && t_stat >= row->t_strong) row->evidence = 2;
    else if (row->cv_gain_pct > 0.0 && (row->cv_z >= 2.0 || t_stat >= bem_t_critical(P_3SIGMA, df)))
        row->evidence = 1;
}

/* Mean of the paired per-fold gains over its standard error across folds:
 * the same sequences are held out in both fits. */
static double fold_z(const bem_fit *f0, const bem_fit *f1)
{
    const int K = f0->cv_folds;
    double mean = 0.0, var = 0.0;
    for (int k = 0; k < K; k++) mean += (f0->cv_fold_sse[k] - f1->cv_fold_sse[k]) / K;
    for (int k = 0; k < K; k++) {
        double g = f0->cv_fold_sse[k] - f1->cv_fold_sse[k] - mean;
        var += g * g / (K - 1);
    }
    return var > 0.0 ? mean / sqrt(var / K) : 0.0;
}

/* The screen of every term not in m against m, whose fit (with its
 * cross-validation) is f0. */
/* The family whose member column t is, or -1. */
static int family_of(const bem_profile_spec *prof, int t)
{
    for (int f = 0; prof && f < prof->n_families; f++) {
        const bem_family *fa = &prof->fam[f];
        if (!fa->chord && t >= fa->first && t < fa->first + fa->n) return f;
    }
    return -1;
}

/* The row of plain term t added to m (fit f0 with its CV); *kept 0 when
 * t's column is collinear with m's (a copy of a member in it). */
static bem_status plain_row(const bem_design *d, const bem_model *m, const bem_fit *f0, int folds,
                            uint64_t seed, int t, bem_screen_row *row, int *kept, bem_error *err)
{
    bem_model base = *m;
    base.n_terms = 0;
    memset(row, 0, sizeof *row);
    row->term = t;
    *kept = 0;
    bem_model m1 = *m;
    bem_fit f1;
    bem_status st = bem_model_add(&m1, t, 0, 0.0, err);
    if (st == BEM_OK) st = bem_fit_model(d, &m1, NULL, &f1, err);
    if (st == BEM_ERR_RANK) return BEM_OK;
    if (st == BEM_OK) st = bem_fit_cross_validate(d, &m1, folds, seed, &f1, err);
    if (st == BEM_OK) st = identifiability(d, &base, t, row, err);
    if (st != BEM_OK) return bem_error_prefix(err, st, "term '%s'", d->term_names[t]);
    *kept = 1;
    row->coef = f1.coef_term[m1.n_terms - 1];
    row->se = f1.se_term[m1.n_terms - 1];
    row->mse_drop_pct = 100.0 * (f0->mse - f1.mse) / f0->mse;
    row->cv_gain_pct = 100.0 * (f0->cv_mse - f1.cv_mse) / f0->cv_mse;
    row->cv_z = fold_z(f0, &f1);
    row->d_aic = f1.aic - f0->aic;
    row->d_bic = f1.bic - f0->bic;
    row->t = row->se > 0.0 ? row->coef / row->se : 0.0;
    row->family = -1;
    row->d_c_pa = f1.c_pa - f0->c_pa;
    row->d_c_d0 = f1.c_d0 - f0->c_d0;
    /* Catalogue terms carry the sign their physics predicts; a user term
     * may not take a catalogue name (terms.h), so the name decides. */
    const int id = bem_effect_lookup(d->term_names[t]);
    row->sign_expected = id >= 0 ? bem_effect_info_of((bem_effect_id)id)->sign : 0;
    row->sign_opposite = row->sign_expected * row->coef < 0.0;
    set_evidence(row);
    return BEM_OK;
}

/* The screen of every plain term not in m against m (fit f0 with its CV),
 * one after another: the screen without families. */
static bem_status screen_against(const bem_design *d, const bem_model *m, const bem_fit *f0,
                                 int folds, uint64_t seed, bem_screen_row *rows, int *n_rows,
                                 bem_error *err)
{
    bem_status st = BEM_OK;
    int n = 0;
    for (int t = 0; t < d->n_terms && st == BEM_OK; t++) {
        if (model_has(m, t)) continue;
        int kept;
        st = plain_row(d, m, f0, folds, seed, t, &rows[n], &kept, err);
        n += kept;
    }
    *n_rows = n;
    return st;
}

bem_status bem_design_screen_model(const bem_design *d, const bem_model *m, int folds,
                                   uint64_t seed, bem_screen_row *rows, int *n_rows,
                                   bem_error *err)
{
    bem_fit f0;
    bem_status st = bem_fit_model(d, m, NULL, &f0, err);
    if (st == BEM_OK) st = bem_fit_cross_validate(d, m, folds, seed, &f0, err);
    if (st == BEM_OK) st = screen_against(d, m, &f0, folds, seed, rows, n_rows, err);
    if (st == BEM_OK) qsort(rows, (size_t)*n_rows, sizeof *rows, screen_cmp);
    return st;
}

bem_status bem_design_screen(const bem_design *d, const bem_model *base, int folds,
                             uint64_t seed, bem_screen_row *rows, bem_error *err)
{
    if (base->n_terms != 0)
        return bem_error_set(err, BEM_ERR_RANGE, "the screen starts from a model without terms");
    int n;
    return bem_design_screen_model(d, base, folds, seed, rows, &n, err);
}

/* The design d with the base columns of chord member g (profile.h). */
static bem_design chord_design(const bem_design *d, const bem_profile_spec *prof,
                               const bem_family *fa, int g)
{
    bem_design v = *d;
    v.chord = prof->chord_sums + (size_t)g * 6;
    v.chord_iv = d->iv ? prof->chord_iv_sums + (size_t)g * 6 : NULL;
    v.chord_stride = (size_t)fa->n * 6;
    return v;
}

/* Scratch of a family's profile: per member its full fit, whether it left
 * the choice (member_exclude), and per fold the training RSS and the
 * held-out SSE. */
typedef struct {
    double train[BEM_FAMILY_MAX][BEM_MAX_FOLDS], held[BEM_FAMILY_MAX][BEM_MAX_FOLDS];
    bem_fit full[BEM_FAMILY_MAX];
    int excluded[BEM_FAMILY_MAX];
} family_work;

/* The clustered s.e. of the chord point at member b of family fa: the
 * Gauss-Newton column of the move, c_Pa dSigma_Pa/df + c_D0 dSigma_D0/df
 * (MODEL.md §7 with f_q free; the derivative by the differences of the
 * neighbouring grid points, both sides where there are two), fitted beside
 * model m on member b's sums; its coefficient is a step in f_q and its
 * clustered s.e. (CR1 by sequence, the estimator of m) that of f_q, the
 * linearised s.e. of a nonlinear parameter. NAN when it cannot be had. */
static bem_status chord_se(const bem_design *cur, const bem_model *m, const bem_profile_spec *prof,
                           const bem_family *fa, const bem_fit *fb, int b, double *se,
                           bem_error *err)
{
    *se = (double)NAN;
    if (fa->n < 2 || m->n_terms + 1 > BEM_MAX_REG) return BEM_OK;
    const int lo = b > 0 ? b - 1 : b, hi = b + 1 < fa->n ? b + 1 : b;
    const double df = fa->param[hi][0] - fa->param[lo][0];
    /* A design of m's own terms, in model order, and the move's column last. */
    const size_t nt = (size_t)m->n_terms + 1, n = cur->n;
    double *t = malloc((cur->iv ? 2 : 1) * n * nt * 3 * sizeof *t);
    if (!t) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    const char *names[BEM_MAX_REG];
    bem_model ma = *m;
    for (int k = 0; k < m->n_terms; k++) names[k] = cur->term_names[m->term[k]], ma.term[k] = k;
    names[nt - 1] = "chord_step";
    for (int w = 0; w < (cur->iv ? 2 : 1); w++) {
        const double *src = w ? cur->iv_terms : cur->terms;
        const double *cs = w ? prof->chord_iv_sums : prof->chord_sums;
        double *dst = t + (size_t)w * n * nt * 3;
        for (size_t i = 0; i < n; i++) {
            for (int k = 0; k < m->n_terms; k++)
                memcpy(dst + (i * nt + (size_t)k) * 3, src + (i * (size_t)cur->n_terms + (size_t)m->term[k]) * 3,
                       3 * sizeof *dst);
            const double *vl = cs + (i * (size_t)fa->n + (size_t)lo) * 6;
            const double *vh = cs + (i * (size_t)fa->n + (size_t)hi) * 6;
            for (int ax = 0; ax < 3; ax++)
                dst[(i * nt + nt - 1) * 3 + (size_t)ax] =
                    (fb->c_pa * (vh[ax] - vl[ax]) + fb->c_d0 * (vh[3 + ax] - vl[3 + ax])) / df;
        }
    }
    bem_design da = chord_design(cur, prof, fa, b);
    da.n_terms = (int)nt;
    da.term_names = names;
    da.terms = t;
    da.iv_terms = cur->iv ? t + n * nt * 3 : NULL;
    bem_fit fit;
    bem_status st = bem_model_add(&ma, (int)nt - 1, 0, 0.0, err);
    if (st == BEM_OK) st = bem_fit_model(&da, &ma, NULL, &fit, err);
    if (st == BEM_OK) *se = fit.se_term[ma.n_terms - 1];
    free(t);
    return st;
}

/* The screen row of the chord family fa, whose member b fits best (full fits
 * in w) on model m: f_q is the vertex of the parabola through the least MSE
 * and its neighbours, its s.e. the clustered one of chord_se. The
 * identifiability is that of the force the move changes, at the fitted
 * coefficients, over model base. */
static bem_status chord_row(const bem_design *cur, const bem_model *m, const bem_model *base,
                            const bem_profile_spec *prof, const bem_family *fa,
                            const family_work *w, int b, bem_screen_row *row, bem_error *err)
{
    const bem_fit *fb = &w->full[b];
    row->term = -1;
    double f = fa->param[b][0], se = (double)NAN;
    if (b > 0 && b + 1 < fa->n) {
        const double ym = w->full[b - 1].rss, y0 = fb->rss, yp = w->full[b + 1].rss;
        if (ym - 2.0 * y0 + yp > 0.0) {
            const double h = fa->param[b + 1][0] - fa->param[b][0];
            f += 0.5 * h * (ym - yp) / (ym - 2.0 * y0 + yp);
            bem_status st = chord_se(cur, m, prof, fa, fb, b, &se, err);
            if (st != BEM_OK) return st;
        }
    }
    row->coef = f;
    row->se = se;
    row->t = isfinite(se) && se > 0.0 ? (f - prof->f_q) / se : 0.0;
    bem_design moved = chord_design(cur, prof, fa, b);
    double *y = malloc(3 * cur->n * sizeof *y);
    if (!y) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    for (size_t i = 0; i < cur->n; i++)
        for (int ax = 0; ax < 3; ax++)
            y[3 * i + (size_t)ax] =
                fb->c_pa * (bem_design_pa(&moved, i, ax) - bem_design_pa(cur, i, ax)) +
                fb->c_d0 * (bem_design_d0(&moved, i, ax) - bem_design_d0(cur, i, ax));
    const bem_status st = identifiability_col(cur, base, y, row, err);
    free(y);
    return st;
}

/* Member g of a family leaves the choice: its column is (a copy of) one in
 * the model, so the full fit is rank-deficient and it adds nothing. It is
 * never the best in-sample and never chosen in a fold, where it scores as
 * the model without it. */
static void member_exclude(bem_profile_curve *pc, family_work *w, const bem_fit *f0, int g)
{
    w->excluded[g] = 1;
    pc->mse_drop_pct[g] = pc->cv_gain_pct[g] = pc->coef[g] = pc->se[g] = (double)NAN;
    for (int k = 0; k < f0->cv_folds; k++) {
        w->train[g][k] = (double)INFINITY;
        w->held[g][k] = f0->cv_fold_sse[k];
    }
}

/* Member g of family fi added to model m (fit f0 with its CV) on design
 * cur: its full fit, and per outer fold its training RSS and held-out SSE,
 * into w and pc. */
static bem_status member_fits(const bem_design *cur, const bem_model *m, const bem_fit *f0,
                              const int *fold, const bem_profile_spec *prof, int fi, int g,
                              family_work *w, bem_profile_curve *pc,
                              bem_error *err)
{
    const bem_family *fa = &prof->fam[fi];
    const int K = f0->cv_folds;
    bem_design dg = *cur;
    bem_model mg = *m;
    bem_status st = BEM_OK;
    w->excluded[g] = 0;
    if (fa->chord) dg = chord_design(cur, prof, fa, g);
    else st = bem_model_add(&mg, fa->first + g, 0, 0.0, err);
    if (st == BEM_OK) st = bem_fit_model(&dg, &mg, NULL, &w->full[g], err);
    if (st == BEM_ERR_RANK) {
        member_exclude(pc, w, f0, g);
        return BEM_OK;
    }
    bem_fit *tr = st == BEM_OK ? malloc((size_t)K * sizeof *tr) : NULL;
    if (st == BEM_OK && !tr) st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    if (st == BEM_OK) st = bem_fit_folds(&dg, &mg, fold, K, tr, err);
    for (int k = 0; k < K && st == BEM_OK; k++) {
        w->train[g][k] = tr[k].rss;
        w->held[g][k] = bem_fit_fold_sse(&dg, &mg, &tr[k], fold, k);
    }
    free(tr);
    if (st != BEM_OK) return bem_error_prefix(err, st, "family '%s'", fa->name);
    double cv = 0.0;
    for (int k = 0; k < K; k++) cv += w->held[g][k];
    cv /= 3.0 * (double)cur->n;
    pc->mse_drop_pct[g] = 100.0 * (f0->mse - w->full[g].mse) / f0->mse;
    pc->cv_gain_pct[g] = 100.0 * (f0->cv_mse - cv) / f0->cv_mse;
    pc->coef[g] = fa->chord ? 0.0 : w->full[g].coef_term[mg.n_terms - 1];
    pc->se[g] = fa->chord ? 0.0 : w->full[g].se_term[mg.n_terms - 1];
    return BEM_OK;
}

/* Family fi added to model m (fit f0 with its CV) on design cur, by nested
 * cross-validation, from its members' fits in w (member_fits): in each
 * outer fold the member is chosen by least training RSS, on the training
 * sequences alone, and that choice is scored on the held-out fold; so the
 * shape's freedom is paid for in the CV gain (docs/diagnose.md "Shapes").
 * When no member adds a column the model lacks, pc->n is 0, as for a
 * family not screened, and row is unset. */
static bem_status family_row(const bem_design *cur, const bem_model *m, const bem_fit *f0,
                             const bem_profile_spec *prof, int fi, const family_work *w,
                             bem_screen_row *row, bem_profile_curve *pc, bem_error *err)
{
    const bem_family *fa = &prof->fam[fi];
    const int K = f0->cv_folds;
    pc->n = fa->n;
    pc->best = -1;
    for (int g = 0; g < fa->n; g++)
        if (!w->excluded[g] && (pc->best < 0 || w->full[g].rss < w->full[pc->best].rss)) pc->best = g;
    if (pc->best < 0) {
        pc->n = 0;
        return BEM_OK;
    }
    /* Nested: per fold the member of least training RSS. */
    bem_fit nested = *f0;
    double total = 0.0;
    for (int k = 0; k < K; k++) {
        int gk = 0;
        for (int g = 1; g < fa->n; g++)
            if (w->train[g][k] < w->train[gk][k]) gk = g;
        nested.cv_fold_sse[k] = w->held[gk][k];
        total += w->held[gk][k];
    }
    nested.cv_mse = total / (3.0 * (double)cur->n);
    const int b = pc->best;
    const bem_fit *fb = &w->full[b];
    memset(row, 0, sizeof *row);
    row->family = fi;
    row->member = b;
    row->mse_drop_pct = pc->mse_drop_pct[b];
    row->cv_gain_pct = 100.0 * (f0->cv_mse - nested.cv_mse) / f0->cv_mse;
    row->cv_z = fold_z(f0, &nested);
    row->d_aic = fb->aic - f0->aic;
    row->d_bic = fb->bic - f0->bic;
    row->d_c_pa = fb->c_pa - f0->c_pa;
    row->d_c_d0 = fb->c_d0 - f0->c_d0;
    row->sign_expected = fa->sign_expected;
    bem_model base = *m;
    base.n_terms = 0;
    bem_status st;
    if (fa->chord) {
        st = chord_row(cur, m, &base, prof, fa, w, b, row, err);
    } else {
        row->term = fa->first + b;
        row->coef = pc->coef[b];
        row->se = pc->se[b];
        row->t = row->se > 0.0 ? row->coef / row->se : 0.0;
        row->sign_opposite = row->sign_expected * row->coef < 0.0;
        st = identifiability(cur, &base, row->term, row, err);
    }
    set_evidence(row);
    return st;
}

/* One screen of the stepwise selection as independent jobs on the pool:
 * each plain term not in the model and each member of each family not yet
 * used, every job writing only its own slots, so that the screen does not
 * depend on the thread count. A failing job stops nothing; the first in
 * job order is reported, the error the serial screen would have met first. */
typedef struct {
    int family, index;  /* family -1: plain term `index`; else its member `index` */
    bem_screen_row row; /* a plain term's row */
    int kept;           /* the plain row is kept */
    bem_status st;
    bem_error err;
} screen_job;

typedef struct {
    const bem_design *cur;
    const bem_model *m;
    const bem_fit *f0;
    int folds;
    uint64_t seed;
    const bem_profile_spec *prof;
    const int *fold;
    screen_job *job;
    family_work *w;             /* per family */
    bem_profile_curve *pc;      /* per family: the screen's profiles */
} screen_run;

static void screen_one(void *ctx, int worker, size_t j)
{
    (void)worker; /* each job is whole: nothing per thread */
    const screen_run *r = ctx;
    screen_job *jb = &r->job[j];
    if (jb->family < 0)
        jb->st = plain_row(r->cur, r->m, r->f0, r->folds, r->seed, jb->index, &jb->row, &jb->kept,
                           &jb->err);
    else
        jb->st = member_fits(r->cur, r->m, r->f0, r->fold, r->prof, jb->family, jb->index,
                             &r->w[jb->family], &r->pc[jb->family], &jb->err);
}

static void sort_rows(bem_screen_row *rows, int n)
{
    qsort(rows, (size_t)n, sizeof *rows, screen_cmp);
}

/* The screen's design cur over d, with the body rotations that each of its
 * fits would otherwise form again in *rb (caller frees; NULL when d has
 * them or on failure), and the fit of m on it with its CV into f. */
static bem_status screen_start(const bem_design *d, const bem_model *m, int folds, uint64_t seed,
                               bem_design *cur, double **rb, bem_fit *f, bem_error *err)
{
    *cur = *d;
    *rb = NULL;
    if (!d->rb && !(*rb = bem_design_rotations(d)))
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    if (*rb) cur->rb = *rb;
    bem_status st = bem_fit_model(cur, m, NULL, f, err);
    if (st == BEM_OK) st = bem_fit_cross_validate(cur, m, folds, seed, f, err);
    if (st != BEM_OK) {
        free(*rb);
        *rb = NULL;
    }
    return st;
}

bem_status bem_design_stepwise(const bem_design *d, const bem_model *base, int folds,
                               uint64_t seed, int max_steps, const bem_profile_spec *prof,
                               bem_workers *pool, bem_stepwise *out, bem_error *err)
{
    memset(out, 0, sizeof *out);
    out->f_q = (double)NAN;
    if (base->n_terms != 0)
        return bem_error_set(err, BEM_ERR_RANGE, "the screen starts from a model without terms");
    if (max_steps < 0 || max_steps > BEM_STEPWISE_MAX)
        return bem_error_set(err, BEM_ERR_RANGE, "stepwise: %d steps, expected 0..%d", max_steps,
                             BEM_STEPWISE_MAX);
    const int n_fam = prof ? prof->n_families : 0;
    int n_plain = 0;
    for (int t = 0; t < d->n_terms; t++) n_plain += family_of(prof, t) < 0;
    if (n_plain > BEM_MAX_EXTRA)
        return bem_error_set(err, BEM_ERR_RANGE, "screen: %d terms, at most %d", n_plain,
                             BEM_MAX_EXTRA);
    bem_design cur;
    double *rb;
    bem_model m = *base;
    bem_fit f;
    bem_status st = screen_start(d, &m, folds, seed, &cur, &rb, &f, err);
    if (st != BEM_OK) return st;
    out->c_pa0 = f.c_pa, out->c_d00 = f.c_d0, out->mse0 = f.mse, out->cv_mse0 = f.cv_mse;
    int has_chord = 0;
    size_t max_jobs = (size_t)d->n_terms;
    for (int fi = 0; fi < n_fam; fi++) {
        has_chord |= prof->fam[fi].chord;
        if (prof->fam[fi].chord) max_jobs += (size_t)prof->fam[fi].n;
    }
    if (has_chord && d->iv && !prof->chord_iv_sums) {
        free(rb);
        return bem_error_set(err, BEM_ERR_RANGE, "stepwise: the chord family needs the instruments' sums");
    }
    int *fold = n_fam ? bem_cv_assign_folds(d->n_clusters, f.cv_folds, seed) : NULL;
    family_work *w = n_fam ? malloc((size_t)n_fam * sizeof *w) : NULL;
    screen_job *job = malloc((max_jobs ? max_jobs : 1) * sizeof *job);
    int used[BEM_MAX_FAMILIES] = {0};
    if (!job || (n_fam && (!fold || !w))) {
        st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
        goto done;
    }
    for (int k = 0;; k++) {
        bem_screen_row *rows = out->screen[k];
        size_t nj = 0, fam_end[BEM_MAX_FAMILIES];
        for (int t = 0; t < d->n_terms; t++)
            if (!model_has(&m, t) && family_of(prof, t) < 0)
                job[nj++] = (screen_job){.family = -1, .index = t};
        const size_t n_plain_jobs = nj;
        for (int fi = 0; fi < n_fam; fi++) {
            for (int g = 0; !used[fi] && g < prof->fam[fi].n; g++)
                job[nj++] = (screen_job){.family = fi, .index = g};
            fam_end[fi] = nj;
        }
        screen_run run = {&cur, &m, &f, folds, seed, prof, fold, job, w, out->profile[k]};
        if (pool) bem_workers_run(pool, nj, screen_one, &run);
        else
            for (size_t j = 0; j < nj; j++) screen_one(&run, 0, j);
        /* In job order: the plain rows, then each family after its members;
         * j is the first job that failed (nj: none). */
        int n = 0;
        size_t j = 0;
        while (j < nj && job[j].st == BEM_OK) j++;
        for (size_t i = 0; i < n_plain_jobs && i < j; i++)
            if (job[i].kept) rows[n++] = job[i].row;
        for (int fi = 0; fi < n_fam && st == BEM_OK && fam_end[fi] <= j; fi++) {
            if (used[fi]) continue;
            st = family_row(&cur, &m, &f, prof, fi, &w[fi], &rows[n],
                            &out->profile[k][fi], err);
            n += out->profile[k][fi].n > 0;
        }
        if (st == BEM_OK && j < nj) {
            st = job[j].st;
            if (err) *err = job[j].err;
        }
        if (st != BEM_OK) goto done;
        sort_rows(rows, n);
        out->n_screen[k] = n;
        out->n_screens = k + 1;
        /* Rows are sorted by CV gain: the first strong one is the best that passes. */
        const bem_screen_row *best = NULL;
        for (int r = 0; r < n && !best; r++)
            if (rows[r].evidence == 2) best = &rows[r];
        if (!best || k == max_steps) break;
        if (best->family >= 0) used[best->family] = 1;
        if (best->family >= 0 && prof->fam[best->family].chord) {
            cur = chord_design(&cur, prof, &prof->fam[best->family], best->member);
            out->f_q = prof->fam[best->family].param[best->member][0];
        } else {
            st = bem_model_add(&m, best->term, 0, 0.0, err);
        }
        if (st == BEM_OK) st = bem_fit_model(&cur, &m, NULL, &f, err);
        if (st == BEM_OK) st = bem_fit_cross_validate(&cur, &m, folds, seed, &f, err);
        if (st != BEM_OK) goto done;
        bem_screen_step *s = &out->step[k];
        s->model = m;
        s->row = *best;
        s->c_pa = f.c_pa, s->c_d0 = f.c_d0, s->mse = f.mse, s->cv_mse = f.cv_mse;
        out->n_steps = k + 1;
    }
    out->selected = m;
done:
    BEM_FREE(fold, w, job, rb);
    return st;
}

static void residual_body(const bem_design *d, const bem_model *m, const bem_fit *f,
                          size_t i, double r[3])
{
    double pred[3], e[3];
    bem_fit_predict(d, m, f, i, pred);
    for (int ax = 0; ax < 3; ax++) e[ax] = d->sums[i].fmeas[ax] - pred[ax];
    bem_lab_to_body(d->sums[i].att_mean, e, r);
}

static int cov_cmp(const void *a, const void *b)
{
    const bem_covariate_row *x = a, *y = b;
    if (x->best_r2 != y->best_r2) return x->best_r2 < y->best_r2 ? 1 : -1;
    return x->cov - y->cov;
}

bem_status bem_design_covariates(const bem_design *d, const bem_model *m,
                                 const bem_fit *f, bem_covariate_row *rows, bem_error *err)
{
    double *x = malloc(d->n * sizeof *x), *res = malloc(3 * d->n * sizeof *res);
    if (!x || !res) {
        free(x);
        free(res);
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    }
    for (int c = 0; c < d->n_cov; c++) {
        bem_covariate_row *row = &rows[c];
        memset(row, 0, sizeof *row);
        row->cov = c;
        size_t k = 0;
        for (size_t i = 0; i < d->n; i++) {
            double v = d->cov[i * (size_t)d->n_cov + (size_t)c];
            if (!isfinite(v)) continue;
            x[k] = v;
            double r[3];
            residual_body(d, m, f, i, r);
            for (int ax = 0; ax < 3; ax++) res[(size_t)ax * d->n + k] = r[ax];
            k++;
        }
        row->n = k;
        for (int ax = 0; ax < 3 && k > 2; ax++) {
            bem_line_fit l;
            bem_line_fit_compute(k, x, res + (size_t)ax * d->n, 1, &l);
            row->slope[ax] = isfinite(l.slope) ? l.slope : 0.0;
            row->r2[ax] = isfinite(l.r2) ? l.r2 : 0.0;
            if (row->r2[ax] > row->best_r2) row->best_r2 = row->r2[ax], row->best_axis = ax;
        }
    }
    free(x);
    free(res);
    qsort(rows, (size_t)d->n_cov, sizeof *rows, cov_cmp);
    return BEM_OK;
}

typedef struct {
    double key;
    size_t i;
} keyed;

static int keyed_cmp(const void *a, const void *b)
{
    double x = ((const keyed *)a)->key, y = ((const keyed *)b)->key;
    return (x > y) - (x < y);
}

bem_status bem_design_residual_bins(const bem_design *d, const bem_model *m,
                                    const bem_fit *f, int cov, bem_residual_bins bins[3],
                                    bem_error *err)
{
    const size_t n = d->n;
    if (cov >= d->n_cov) return bem_error_set(err, BEM_ERR_RANGE, "no covariate %d", cov);
    double *meas = malloc(3 * n * sizeof *meas), *res = malloc(3 * n * sizeof *res);
    keyed *order = malloc(n * sizeof *order);
    if (!meas || !res || !order) {
        free(meas), free(res), free(order);
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    }
    for (size_t i = 0; i < n; i++) {
        double pred[3];
        bem_fit_predict(d, m, f, i, pred);
        bem_lab_to_body(d->sums[i].att_mean, cov == BEM_BIN_MODEL ? pred : d->sums[i].fmeas,
                        meas + 3 * i);
        residual_body(d, m, f, i, res + 3 * i);
    }
    for (int ax = 0; ax < 3; ax++) {
        bem_residual_bins *b = &bins[ax];
        memset(b, 0, sizeof *b);
        size_t k_n = 0;
        for (size_t i = 0; i < n; i++) {
            double key = cov < 0 ? meas[3 * i + (size_t)ax] : d->cov[i * (size_t)d->n_cov + (size_t)cov];
            if (isfinite(key)) order[k_n++] = (keyed){key, i};
        }
        qsort(order, k_n, sizeof *order, keyed_cmp);
        for (int k = 0; k < BEM_RESIDUAL_BINS; k++) {
            size_t lo = k_n * (size_t)k / BEM_RESIDUAL_BINS, hi = k_n * (size_t)(k + 1) / BEM_RESIDUAL_BINS;
            double sm = 0, sr = 0, srr = 0;
            for (size_t j = lo; j < hi; j++) {
                double r = res[3 * order[j].i + (size_t)ax];
                sm += order[j].key, sr += r, srr += r * r;
            }
            size_t c = hi - lo;
            b->count[k] = c;
            if (!c) continue;
            b->measured[k] = sm / (double)c;
            b->residual[k] = sr / (double)c;
            double var = c > 1 ? (srr - sr * sr / (double)c) / (double)(c - 1) : 0.0;
            b->se[k] = sqrt(fmax(var, 0.0) / (double)c);
        }
    }
    free(meas), free(res), free(order);
    return BEM_OK;
}
