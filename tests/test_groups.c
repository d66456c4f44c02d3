/* Grouped fits (analysis/groups.h): the Wald test and DerSimonian-Laird
 * s.d. against a hand computation on a design with known group
 * coefficients. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/groups.h"
#include "bemfit/core/distributions.h"
#include "check.h"

/* W = sum_g (b_g - b)' V_g^-1 (b_g - b) for p = 2 by explicit 2 x 2
 * inverses, V_g naive (cluster 0) or clustered, of the unconstrained fits. */
static double wald_by_hand(const bem_groups_result *r, int cluster)
{
    double A[4] = {0}, Ab[2] = {0}, ai[16][4];
    const size_t G = r->n_groups;
    for (size_t g = 0; g < G; g++) {
        const double *v = cluster ? r->g[g].fit.cov_cluster_u : r->g[g].fit.cov_u;
        const double *b = r->g[g].fit.beta_u, det = v[0] * v[3] - v[1] * v[2];
        ai[g][0] = v[3] / det, ai[g][1] = -v[1] / det, ai[g][2] = -v[2] / det, ai[g][3] = v[0] / det;
        for (int k = 0; k < 4; k++) A[k] += ai[g][k];
        Ab[0] += ai[g][0] * b[0] + ai[g][1] * b[1];
        Ab[1] += ai[g][2] * b[0] + ai[g][3] * b[1];
    }
    const double det = A[0] * A[3] - A[1] * A[2];
    const double b0 = (A[3] * Ab[0] - A[1] * Ab[1]) / det, b1 = (-A[2] * Ab[0] + A[0] * Ab[1]) / det;
    double w = 0;
    for (size_t g = 0; g < G; g++) {
        const double e0 = r->g[g].fit.beta_u[0] - b0, e1 = r->g[g].fit.beta_u[1] - b1;
        w += e0 * (ai[g][0] * e0 + ai[g][1] * e1) + e1 * (ai[g][2] * e0 + ai[g][3] * e1);
    }
    return w;
}

/* A design of G groups, each S sequences of W wingbeats, F_meas exactly
 * beta_g . (Sigma_Pa, Sigma_D0) plus a noise of known form, so the group
 * fits and the test can be recomputed from the group fits alone. */
static void test_wald(void)
{
    enum { G = 4, S = 6, W = 8, N = G * S * W };
    static bem_sums sums[N];
    static int cluster[N], group[N];
    const char *names[G] = {"a", "b", "c", "d"};
    uint64_t s = 12345;
    for (int i = 0; i < N; i++) {
        memset(&sums[i], 0, sizeof sums[i]);
        const int g = i / (S * W);
        group[i] = g;
        cluster[i] = i / W;
        const double cpa = 2.7 + 0.1 * g, cd0 = 0.2;
        for (int ax = 0; ax < 3; ax++) {
            s = s * 6364136223846793005ull + 1442695040888963407ull;
            const double u1 = (double)(s >> 11) * 0x1.0p-53;
            s = s * 6364136223846793005ull + 1442695040888963407ull;
            const double u2 = (double)(s >> 11) * 0x1.0p-53;
            sums[i].pa[0][ax] = 0.2 + u1;
            sums[i].d0[0][ax] = 0.3 * u2 - 0.1;
            sums[i].fmeas[ax] = cpa * sums[i].pa[0][ax] + cd0 * sums[i].d0[0][ax] +
                                0.01 * (u1 - u2) * (1 + cluster[i] % 3);
        }
    }
    bem_design d = {.n = N, .sums = sums, .cluster = cluster, .n_clusters = G * S};
    bem_model m;
    memset(&m, 0, sizeof m);
    m.no_added_mass = 0;
    bem_groups_result r;
    bem_error err = {0};
    bem_groups_opts o;
    bem_groups_opts_default(&o);
    o.permutations = 0; /* the chi-square p of W; the permutations are tested below */
    CHECK(bem_groups_fit(&d, &m, group, names, G, &o, &r, &err) == BEM_OK, "%s", err.msg);
    CHECK(r.tested && r.n_tested == G && r.df == 2 * (G - 1), "tested, df %d", r.df);
    /* each group's fit is bem_fit_model on its rows */
    unsigned char mask[N];
    for (int g = 0; g < G; g++) {
        for (int i = 0; i < N; i++) mask[i] = group[i] == g;
        bem_fit f;
        bem_fit_model(&d, &m, mask, &f, &err);
        CHECK(memcmp(f.beta, r.g[g].fit.beta, sizeof f.beta) == 0, "group %d == masked fit", g);
        CHECK_CLOSE(r.g[g].fit.beta[0], 2.7 + 0.1 * g, 0.02, 0, "group C_Pa recovered");
    }
    /* W by hand for p = 2 from the groups' 2x2 covariances: naive for the
     * statistic the permutations refer, clustered for the chi-square one */
    CHECK_CLOSE(r.wald, wald_by_hand(&r, 0), 1e-9, 0, "W (naive covariances) by hand");
    CHECK_CLOSE(r.wald_cluster, wald_by_hand(&r, 1), 1e-9, 0, "W (clustered) by hand");
    CHECK_CLOSE(r.p_chi2, bem_chi2_sf(r.wald_cluster, r.df), 1e-15, 0, "chi-square p of W");
    CHECK(r.p_value < 1e-6, "a real difference of 0.1 in C_Pa is found: p %g", r.p_value);
    CHECK(r.tau[0] > 0.05 && r.tau[0] < 0.2, "between-group s.d. of C_Pa ~0.13: %g", r.tau[0]);
    bem_groups_free(&r);
    /* The permutation p-value: a difference far beyond the noise is never
     * matched by a shuffle of the sequences, so p is its least, 1/(B + 1);
     * the same seed gives the same p on any thread count. */
    o.permutations = 99;
    o.seed = 7;
    CHECK(bem_groups_fit(&d, &m, group, names, G, &o, &r, &err) == BEM_OK, "%s", err.msg);
    CHECK(r.n_perm == 99 && r.p_value == 0.01, "permutation p %g of %ld", r.p_value, r.n_perm);
    bem_groups_free(&r);
    /* with no difference (every group's response the same function of its
     * sums) the permutation p is far from 0, and does not depend on threads */
    static bem_sums null_sums[N];
    memcpy(null_sums, sums, sizeof sums);
    for (int i = 0; i < N; i++)
        for (int ax = 0; ax < 3; ax++)
            null_sums[i].fmeas[ax] = sums[i].fmeas[ax] - 0.1 * group[i] * sums[i].pa[0][ax];
    bem_design dn = d;
    dn.sums = null_sums;
    bem_groups_result r1, r2;
    o.threads = 1;
    CHECK(bem_groups_fit(&dn, &m, group, names, G, &o, &r1, &err) == BEM_OK, "%s", err.msg);
    o.threads = 3;
    CHECK(bem_groups_fit(&dn, &m, group, names, G, &o, &r2, &err) == BEM_OK, "%s", err.msg);
    CHECK(r1.tested && r1.p_value > 0.05 && r1.p_value == r2.p_value,
          "no difference: p %g (1 thread), %g (3 threads)", r1.p_value, r2.p_value);
    bem_groups_free(&r1);
    bem_groups_free(&r2);
    o.permutations = 0;
    o.threads = 1;
    /* one sequence per group: no clustered s.e., no test, said why */
    for (int i = 0; i < N; i++) group[i] = cluster[i];
    const char *many[G * S];
    for (int k = 0; k < G * S; k++) many[k] = "seq";
    CHECK(bem_groups_fit(&d, &m, group, many, G * S, &o, &r, &err) == BEM_OK, "%s", err.msg);
    CHECK(!r.tested && r.why_not[0] && !r.g[0].has_se && r.g[0].out_why,
          "one sequence per group: no test (%s)", r.why_not);
    bem_groups_free(&r);
    /* groups that share a sequence are not independent */
    for (int i = 0; i < N; i++) group[i] = i % 2;
    CHECK(bem_groups_fit(&d, &m, group, names, 2, &o, &r, &err) == BEM_OK, "%s", err.msg);
    CHECK(!r.tested && strstr(r.why_not, "span"), "sequences spanning groups: %s", r.why_not);
    bem_groups_free(&r);
}

int main(void)
{
    test_wald();
    return check_summary("test_groups");
}
