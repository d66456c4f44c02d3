/* Grouped fits (groups.h): the groups of a column, one fit per group
 * through bem_fit_model, the Wald test of equal coefficients with the
 * groups' clustered covariances, and the DerSimonian-Laird between-group
 * s.d. of each coefficient. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/groups.h"
#include "bemfit/core/distributions.h"
#include "bemfit/core/parallel.h"
#include "bemfit/core/quote.h"
#include "bemfit/core/rng.h"

bem_status bem_groups_of(const bem_dataset *ds, const char *by, int **group, const char ***names,
                         size_t *n_groups, bem_error *err)
{
    *group = NULL;
    *names = NULL;
    *n_groups = 0;
    const char *const *col = NULL;
    size_t stride = 1;
    if (strcmp(by, "insect") == 0) {
        col = ds->insect;
    } else if (strcmp(by, "sequence") == 0) {
        col = ds->sequence;
    } else {
        for (size_t j = 0; j < ds->n_extra; j++)
            if (strcmp(ds->extra_name[j], by) == 0) {
                col = ds->extra + j;
                stride = ds->n_extra;
            }
    }
    if (!col) {
        char list[512];
        size_t len = (size_t)snprintf(list, sizeof list, "insect, sequence");
        for (size_t j = 0; j < ds->n_extra && len < sizeof list; j++)
            len += (size_t)snprintf(list + len, sizeof list - len, ", %s", ds->extra_name[j]);
        char q[BEM_QUOTE_MAX];
        return bem_error_set(err, BEM_ERR_RANGE, "--by '%s': no such column; the data set has %s",
                             bem_quote(by, strlen(by), q), list);
    }
    int *g = malloc((ds->n ? ds->n : 1) * sizeof *g);
    const char **nm = malloc((ds->n ? ds->n : 1) * sizeof *nm);
    if (!g || !nm) {
        free(g);
        free((void *)nm);
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for the groups");
    }
    /* Groups in order of first appearance. Rows come in runs of one value
     * (an insect's sequences together), so the previous row's group is
     * tried first and the scan over all groups is rare. */
    size_t k = 0;
    for (size_t i = 0; i < ds->n; i++) {
        const char *v = col[i * stride];
        size_t j = 0;
        if (i && strcmp(nm[g[i - 1]], v) == 0) j = (size_t)g[i - 1];
        else
            while (j < k && strcmp(nm[j], v) != 0) j++;
        if (j == k) nm[k++] = v;
        g[i] = (int)j;
    }
    *group = g;
    *names = nm;
    *n_groups = k;
    return BEM_OK;
}

/* Cholesky inverse of a symmetric positive definite p x p row-major a into
 * inv; 0 when a is not positive definite. */
static int spd_inverse(int p, const double *a, double *inv)
{
    double l[BEM_MAX_REG * BEM_MAX_REG] = {0};
    for (int i = 0; i < p; i++)
        for (int j = 0; j <= i; j++) {
            double s = a[i * p + j];
            for (int k = 0; k < j; k++) s -= l[i * p + k] * l[j * p + k];
            if (i == j) {
                if (!(s > 0.0)) return 0;
                l[i * p + i] = sqrt(s);
            } else {
                l[i * p + j] = s / l[j * p + j];
            }
        }
    /* inv = L^-T L^-1, column by column of the identity */
    for (int c = 0; c < p; c++) {
        double y[BEM_MAX_REG];
        for (int i = 0; i < p; i++) {
            double s = i == c ? 1.0 : 0.0;
            for (int k = 0; k < i; k++) s -= l[i * p + k] * y[k];
            y[i] = s / l[i * p + i];
        }
        for (int i = p - 1; i >= 0; i--) {
            double s = y[i];
            for (int k = i + 1; k < p; k++) s -= l[k * p + i] * inv[k * p + c];
            inv[i * p + c] = s / l[i * p + i];
        }
    }
    return 1;
}


void bem_groups_free(bem_groups_result *r)
{
    free(r->g);
    memset(r, 0, sizeof *r);
}

void bem_groups_opts_default(bem_groups_opts *o)
{
    o->permutations = 999;
    o->seed = 1;
    o->threads = 1;
}

/* Fit each group k of the labels `group` (n_groups of them) into g[k]: its
 * counts, its fit and whether it can enter the test. mask and seen are
 * scratch of d->n and d->n_clusters bytes. */
static void fit_each(const bem_design *d, const bem_model *m, const int *group, size_t n_groups,
                     bem_group_fit *g, unsigned char *mask, unsigned char *seen)
{
    for (size_t k = 0; k < n_groups; k++) {
        bem_group_fit *gk = &g[k];
        const char *name = gk->name;
        memset(gk, 0, sizeof *gk);
        gk->name = name;
        memset(seen, 0, d->n_clusters ? d->n_clusters : 1);
        for (size_t i = 0; i < d->n; i++) {
            mask[i] = group[i] == (int)k;
            if (!mask[i]) continue;
            gk->n++;
            if (!seen[d->cluster[i]]) gk->n_seq++;
            seen[d->cluster[i]] = 1;
        }
        bem_error ferr = {0};
        if (gk->n == 0 || bem_fit_model(d, m, mask, &gk->fit, &ferr) != BEM_OK) {
            gk->fit_failed = 1;
            snprintf(gk->why, sizeof gk->why, "%s", gk->n ? ferr.msg : "no wingbeats");
            continue;
        }
        gk->has_se = gk->n_seq >= BEM_GROUP_MIN_SEQUENCES;
        for (int j = 0; j < gk->fit.p; j++) gk->clamped |= gk->fit.clamped[j];
        /* The test compares the unconstrained estimates, so a group with
         * C_D0 at its bound takes part with its unconstrained C_D0. */
        gk->in_test = gk->n_seq > (size_t)gk->fit.p;
        gk->out_why = !gk->has_se ? "too few flight sequences for a clustered s.e."
                      : !gk->in_test ? "fewer flight sequences than coefficients + 1, so its "
                                       "clustered covariance is singular"
                                     : NULL;
    }
}

/* The Wald-type statistic over the groups with in_test (docs/statistics.md,
 * "Grouped fits"): W = sum_g (b_g - b)' V_g^-1 (b_g - b), b the precision-
 * weighted mean, V_g each group's naive covariance (cluster = 0: stable, as
 * it comes from every row of the group, and the permutations make the test
 * honest whatever it ignores) or its clustered covariance (cluster = 1: the
 * chi-square Wald test, kept for comparison). A group whose V_g is singular
 * leaves the test. ainv is scratch of n_groups p^2 doubles. Returns the
 * number of groups tested; below 2 (or a singular summed precision) *w is
 * 0, no evidence. */
static size_t wald_of(int p, int cluster, bem_group_fit *g, size_t n_groups, double *ainv,
                      double *w)
{
    double A[BEM_MAX_REG * BEM_MAX_REG] = {0}, Ab[BEM_MAX_REG] = {0};
    size_t n_tested = 0;
    *w = 0.0;
    for (size_t k = 0; k < n_groups; k++) {
        bem_group_fit *gk = &g[k];
        if (!gk->in_test) continue;
        double *ai = ainv + k * (size_t)(p * p);
        if (!spd_inverse(p, cluster ? gk->fit.cov_cluster_u : gk->fit.cov_u, ai)) {
            gk->in_test = 0;
            gk->out_why = "its clustered covariance is singular";
            continue;
        }
        n_tested++;
        for (int i = 0; i < p; i++)
            for (int j = 0; j < p; j++) {
                A[i * p + j] += ai[i * p + j];
                Ab[i] += ai[i * p + j] * gk->fit.beta_u[j];
            }
    }
    double Ainv[BEM_MAX_REG * BEM_MAX_REG], bbar[BEM_MAX_REG] = {0};
    if (n_tested < 2 || !spd_inverse(p, A, Ainv)) return n_tested < 2 ? n_tested : 0;
    for (int i = 0; i < p; i++)
        for (int j = 0; j < p; j++) bbar[i] += Ainv[i * p + j] * Ab[j];
    for (size_t k = 0; k < n_groups; k++) {
        if (!g[k].in_test) continue;
        const double *ai = ainv + k * (size_t)(p * p), *b = g[k].fit.beta_u;
        for (int i = 0; i < p; i++)
            for (int j = 0; j < p; j++) *w += (b[i] - bbar[i]) * ai[i * p + j] * (b[j] - bbar[j]);
    }
    return n_tested;
}

/* One worker's scratch for the permutations. */
typedef struct {
    int *group, *seq_label;
    unsigned char *mask, *seen;
    bem_group_fit *g;
    double *ainv;
} perm_scratch;

typedef struct {
    const bem_design *d;
    const bem_model *m;
    const int *seq_group; /* observed group of each sequence */
    size_t n_groups;
    int p;
    uint64_t seed;
    perm_scratch *ws;
    double *w;            /* per permutation */
} perm_run;

/* Permutation b: the sequences' group labels shuffled (Fisher-Yates, from
 * a stream of (seed, b) alone, so any thread count gives the same draws),
 * every group refitted and W recomputed. */
static void permute_one(void *ctx, int worker, size_t b)
{
    const perm_run *r = ctx;
    const perm_scratch *s = &r->ws[worker];
    const size_t nc = r->d->n_clusters;
    uint64_t x = r->seed ^ (0x9E3779B97F4A7C15ull * (uint64_t)(b + 1));
    bem_rng rng;
    bem_rng_seed(&rng, bem_splitmix64(&x));
    memcpy(s->seq_label, r->seq_group, nc * sizeof *s->seq_label);
    for (size_t c = nc; c > 1; c--) {
        const size_t j = bem_rng_below(&rng, (uint32_t)c);
        const int t = s->seq_label[c - 1];
        s->seq_label[c - 1] = s->seq_label[j];
        s->seq_label[j] = t;
    }
    for (size_t i = 0; i < r->d->n; i++) s->group[i] = s->seq_label[r->d->cluster[i]];
    fit_each(r->d, r->m, s->group, r->n_groups, s->g, s->mask, s->seen);
    wald_of(r->p, 0, s->g, r->n_groups, s->ainv, &r->w[b]);
}

/* The permutation p-value of the observed W: (1 + #{W_b >= W}) / (1 + B). */
static bem_status permutation_test(const bem_design *d, const bem_model *m, const int *seq_group,
                                   const bem_groups_opts *o, bem_groups_result *r, bem_error *err)
{
    const size_t B = (size_t)o->permutations, nc = d->n_clusters;
    const int threads = o->threads;
    perm_scratch *ws = calloc((size_t)threads, sizeof *ws);
    double *w = malloc(B * sizeof *w);
    bem_workers *pool = ws && w ? bem_workers_new(threads, err) : NULL;
    int ok = pool != NULL;
    for (int t = 0; ok && t < threads; t++) {
        ws[t].group = malloc(d->n * sizeof *ws[t].group);
        ws[t].seq_label = malloc(nc * sizeof *ws[t].seq_label);
        ws[t].mask = malloc(d->n);
        ws[t].seen = malloc(nc);
        ws[t].g = calloc(r->n_groups, sizeof *ws[t].g);
        ws[t].ainv = malloc(r->n_groups * (size_t)(r->p * r->p) * sizeof *ws[t].ainv);
        ok = ws[t].group && ws[t].seq_label && ws[t].mask && ws[t].seen && ws[t].g && ws[t].ainv;
    }
    bem_status st = BEM_OK;
    if (ok) {
        perm_run run = {d, m, seq_group, r->n_groups, r->p, o->seed, ws, w};
        bem_workers_run(pool, B, permute_one, &run);
        size_t ge = 0;
        for (size_t b = 0; b < B; b++) ge += w[b] >= r->wald;
        r->n_perm = (long)B;
        r->p_value = (1.0 + (double)ge) / (1.0 + (double)B);
    } else if (pool || !err || err->code == BEM_OK) {
        st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory for %zu permutations", B);
    } else {
        st = err->code;
    }
    bem_workers_free(pool);
    for (int t = 0; ws && t < threads; t++) {
        free(ws[t].group);
        free(ws[t].seq_label);
        free(ws[t].mask);
        free(ws[t].seen);
        free(ws[t].g);
        free(ws[t].ainv);
    }
    free(ws);
    free(w);
    return st;
}

/* The test and the between-group s.d. over the groups with in_test. */
static bem_status test_groups(const bem_design *d, const bem_model *m, const int *group,
                              const bem_groups_opts *o, bem_groups_result *r, bem_error *err)
{
    const int p = r->p;
    /* Independence: no flight sequence in two groups. */
    int *seq_group = malloc((d->n_clusters ? d->n_clusters : 1) * sizeof *seq_group);
    double *ainv = malloc((r->n_groups ? r->n_groups : 1) * (size_t)(p * p) * sizeof *ainv);
    bem_status st = BEM_OK;
    if (!seq_group || !ainv) {
        st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory for the test of the groups");
        goto done;
    }
    for (size_t c = 0; c < d->n_clusters; c++) seq_group[c] = -1;
    for (size_t i = 0; i < d->n; i++) {
        int *sg = &seq_group[d->cluster[i]];
        if (*sg >= 0 && *sg != group[i]) {
            snprintf(r->why_not, sizeof r->why_not,
                     "flight sequences span groups, so the groups' errors are not independent");
            goto done;
        }
        *sg = group[i];
    }
    /* A sequence with no wingbeat (a cluster index unused) keeps no group:
     * give it one, it carries no rows to any group. */
    for (size_t c = 0; c < d->n_clusters; c++)
        if (seq_group[c] < 0) seq_group[c] = 0;
    double w, w_cluster;
    r->n_tested = wald_of(p, 1, r->g, r->n_groups, ainv, &w_cluster);
    if (r->n_tested >= 2) r->n_tested = wald_of(p, 0, r->g, r->n_groups, ainv, &w);
    if (r->n_tested < 2) {
        snprintf(r->why_not, sizeof r->why_not,
                 "%zu group%s with at least %d flight sequences (p + 1); the test needs 2",
                 r->n_tested, r->n_tested == 1 ? "" : "s", p + 1);
        goto done;
    }
    r->tested = 1;
    r->wald = w;
    r->wald_cluster = w_cluster;
    r->df = p * (int)(r->n_tested - 1);
    r->p_chi2 = bem_chi2_sf(w_cluster, r->df);
    r->p_value = r->p_chi2;
    if (o->permutations > 0 && (st = permutation_test(d, m, seq_group, o, r, err)) != BEM_OK)
        goto done;
    /* DerSimonian & Laird (1986) per coefficient. */
    for (int j = 0; j < p; j++) {
        double sw = 0.0, sw2 = 0.0, swb = 0.0;
        for (size_t k = 0; k < r->n_groups; k++) {
            if (!r->g[k].in_test) continue;
            const double se = r->g[k].fit.se_u[j], wk = 1.0 / (se * se);
            sw += wk;
            sw2 += wk * wk;
            swb += wk * r->g[k].fit.beta_u[j];
        }
        const double bw = swb / sw;
        double q = 0.0;
        for (size_t k = 0; k < r->n_groups; k++) {
            if (!r->g[k].in_test) continue;
            const double se = r->g[k].fit.se_u[j], e = r->g[k].fit.beta_u[j] - bw;
            q += e * e / (se * se);
        }
        const double tau2 = (q - (double)(r->n_tested - 1)) / (sw - sw2 / sw);
        r->q[j] = q;
        r->tau[j] = tau2 > 0.0 ? sqrt(tau2) : 0.0;
    }
done:
    free(seq_group);
    free(ainv);
    return st;
}

bem_status bem_groups_fit(const bem_design *d, const bem_model *m, const int *group,
                          const char *const *names, size_t n_groups, const bem_groups_opts *o,
                          bem_groups_result *out, bem_error *err)
{
    memset(out, 0, sizeof *out);
    if (o->permutations < 0 || o->threads < 1)
        return bem_error_set(err, BEM_ERR_RANGE, "permutations %ld (>= 0), threads %d (>= 1)",
                             o->permutations, o->threads);
    out->g = calloc(n_groups ? n_groups : 1, sizeof *out->g);
    unsigned char *mask = malloc(d->n ? d->n : 1);
    unsigned char *seen = calloc(d->n_clusters ? d->n_clusters : 1, 1);
    if (!out->g || !mask || !seen) {
        free(mask);
        free(seen);
        bem_groups_free(out);
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for %zu groups", n_groups);
    }
    out->n_groups = n_groups;
    for (size_t k = 0; k < n_groups; k++) out->g[k].name = names[k];
    fit_each(d, m, group, n_groups, out->g, mask, seen);
    free(mask);
    free(seen);
    for (size_t k = 0; k < n_groups && !out->p; k++)
        if (!out->g[k].fit_failed) {
            out->p = out->g[k].fit.p;
            memcpy(out->names, out->g[k].fit.names, sizeof out->names);
        }
    if (!out->p) {
        snprintf(out->why_not, sizeof out->why_not, "no group could be fitted");
        return BEM_OK;
    }
    const bem_status st = test_groups(d, m, group, o, out, err);
    if (st != BEM_OK) bem_groups_free(out);
    return st;
}
