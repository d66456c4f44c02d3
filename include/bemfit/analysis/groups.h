/*
 * Grouped fits (`fit --by COLUMN`): the model fitted to each group of
 * wingbeats (an insect, a sequence, any carried column) through the one fit
 * entry point, bem_fit_model, a Wald test of whether the groups share their
 * coefficients, and each coefficient's between-group s.d. beyond sampling
 * error (docs/statistics.md, "Grouped fits").
 */
#ifndef BEMFIT_ANALYSIS_GROUPS_H
#define BEMFIT_ANALYSIS_GROUPS_H

#include <stddef.h>
#include <stdint.h>
#include "bemfit/core/error.h"
#include "bemfit/fit/design.h"
#include "bemfit/io/dataset.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A group needs this many flight sequences for clustered standard errors
 * (CR1 with one cluster is zero, not an error estimate), and p + 1 for a
 * clustered covariance of full rank (the cluster scores sum to zero, so G
 * clusters span at most G - 1 dimensions), which the test inverts. */
#define BEM_GROUP_MIN_SEQUENCES 2

typedef struct {
    const char *name;   /* the group's value of the column */
    size_t n, n_seq;    /* wingbeats and flight sequences in it */
    bem_fit fit;        /* bem_fit_model on the group's wingbeats */
    int has_se;         /* n_seq >= BEM_GROUP_MIN_SEQUENCES: fit.se_cluster is an error */
    int clamped;        /* a coefficient held at its bound (C_D0 = 0) */
    int in_test;        /* used by the test (n_seq > p, full rank), with the unconstrained
                         * estimate fit.beta_u and its covariances */
    const char *out_why;/* when not in_test: why (static text) */
    int fit_failed;     /* the group could not be fitted (too few wingbeats, rank) */
    char why[BEM_ERROR_MSG_MAX]; /* then why */
} bem_group_fit;

typedef struct {
    size_t n_groups;
    bem_group_fit *g;       /* n_groups, in order of first appearance */
    int p;                  /* coefficients per fit */
    const char *names[BEM_MAX_REG];
    /* Test of H0: every tested group has the same coefficients (groups
     * independent: no flight sequence in two groups). The statistic is
     * W = sum_g (b_g - b)' V_g^-1 (b_g - b), b the precision-weighted mean
     * and V_g the group's naive covariance, and p_value is that of a
     * permutation test: the sequences' group labels shuffled n_perm times,
     * every group refitted and W recomputed, p = (1 + #{W_perm >= W}) /
     * (1 + n_perm); exact under H0 whatever the number of sequences per group
     * or their autocorrelation. wald_cluster is the same sum with the
     * clustered covariances and p_chi2 its chi-square p with df = p (G - 1)
     * degrees of freedom, the asymptotic Wald test, kept for comparison: with
     * few sequences per group V_g is noisy and it rejects far more often
     * than it should (docs/statistics.md, "Grouped fits"). With n_perm = 0,
     * p_value = p_chi2. */
    int tested;             /* 0: fewer than two groups qualify, or sequences span groups */
    char why_not[160];      /* then why */
    size_t n_tested;
    double wald, wald_cluster, p_value, p_chi2;
    int df;
    long n_perm;
    /* Between-group s.d. of each coefficient beyond its sampling error, by
     * the DerSimonian-Laird method of moments over the tested groups:
     * Q = sum w_g (b_g - b_w)^2, w_g = 1 / s.e._g^2,
     * tau^2 = max(0, (Q - (G - 1)) / (sum w - sum w^2 / sum w)). */
    double tau[BEM_MAX_REG], q[BEM_MAX_REG];
} bem_groups_result;

/* The groups of data set ds by column `by`: "insect", "sequence" or a
 * carried column (ds->extra_name). BEM_ERR_RANGE naming the columns there
 * are when there is no such column. *group receives per wingbeat the group
 * index (caller frees), *names the groups' values (n_groups, caller frees the
 * array, not the strings, which live in ds). */
bem_status bem_groups_of(const bem_dataset *ds, const char *by, int **group, const char ***names,
                         size_t *n_groups, bem_error *err);

/* How the test is made: permutations (0: the chi-square reference only),
 * the seed of their stream (the same seed gives the same p-value) and the
 * threads they run on (the result does not depend on it). */
typedef struct {
    long permutations;
    uint64_t seed;
    int threads;
} bem_groups_opts;

/* 999 permutations, seed 1, one thread. */
void bem_groups_opts_default(bem_groups_opts *o);

/* Fit model m to each group and test them. d is the design over ds (its
 * clusters ds->seq_id). A group whose fit fails is reported (fit_failed)
 * and left out of the test; the call fails only for want of memory or threads,
 * or options out of range. */
bem_status bem_groups_fit(const bem_design *d, const bem_model *m, const int *group,
                          const char *const *names, size_t n_groups, const bem_groups_opts *o,
                          bem_groups_result *out, bem_error *err);
void bem_groups_free(bem_groups_result *r);


#ifdef __cplusplus
}
#endif
#endif
