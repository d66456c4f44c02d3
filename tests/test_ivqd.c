/*
 * The corrected estimator (ivqd, docs/statistics.md §2) against its
 * definition, written out here row by row without the library's moment
 * blocks: in body axes at each wingbeat's mean attitude, the undifferenced
 * IV fit, three rounds of quasi-differencing with each phi from the previous
 * round's residuals over consecutive pairs, the solution b = (Z~'X~)^-1
 * Z~'y~, and the jackknife over sequences at the final phi. On simulated
 * sets (600 wingbeats, 20 sequences) with white and AR(1) 0.5 noise.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/engine/blade.h"
#include "bemfit/fit/design.h"
#include "bemfit/io/dataset.h"
#include "bemfit/io/shipped.h"
#include "bemfit/kin/wing.h"
#include "check.h"
#include "sim_size.h"

/* One wingbeat in body axes: regressors (C_Pa, C_D0), instruments, response. */
typedef struct {
    double x[3][2], z[3][2], y[3];
    long prev;
    int cluster;
} row;

static void rows_of(const bem_dataset *ds, row *r)
{
    for (size_t i = 0; i < ds->n; i++) {
        const bem_sums *s = &ds->sums[i], *v = &ds->iv[i];
        double lab[5][3], body[5][3];
        for (int ax = 0; ax < 3; ax++) {
            lab[0][ax] = bem_lr_sum(s->pa, ax);
            lab[1][ax] = bem_lr_sum(s->d0, ax);
            lab[2][ax] = bem_lr_sum(v->pa, ax);
            lab[3][ax] = bem_lr_sum(v->d0, ax);
            lab[4][ax] = s->fmeas[ax] - bem_lr_sum(s->am, ax); /* MODEL.md §7 */
        }
        for (int k = 0; k < 5; k++) bem_lab_to_body(s->att_mean, lab[k], body[k]);
        for (int ax = 0; ax < 3; ax++) {
            r[i].x[ax][0] = body[0][ax], r[i].x[ax][1] = body[1][ax];
            r[i].z[ax][0] = body[2][ax], r[i].z[ax][1] = body[3][ax];
            r[i].y[ax] = body[4][ax];
        }
        r[i].prev = ds->prev[i];
        r[i].cluster = ds->seq_id[i];
    }
}

/* b from sum z~ x~' b = sum z~ y~ over the rows (all of them undifferenced
 * with phi NULL, else the rows with a predecessor), less sequence skip. */
static int solve(const row *r, size_t n, const double *phi, int skip, double b[2])
{
    double a[2][2] = {{0}}, c[2] = {0};
    for (size_t i = 0; i < n; i++) {
        if (r[i].cluster == skip || (phi && r[i].prev < 0)) continue;
        const row *p = phi ? &r[r[i].prev] : NULL;
        for (int ax = 0; ax < 3; ax++) {
            const double f = phi ? phi[ax] : 0.0;
            double xt[2], zt[2];
            for (int u = 0; u < 2; u++) {
                const double lag = p ? f * p->x[ax][u] : 0.0;
                xt[u] = r[i].x[ax][u] - lag;
                zt[u] = r[i].z[ax][u] - lag;
            }
            const double yt = r[i].y[ax] - (p ? f * p->y[ax] : 0.0);
            for (int u = 0; u < 2; u++) {
                c[u] += zt[u] * yt;
                for (int v = 0; v < 2; v++) a[u][v] += zt[u] * xt[v];
            }
        }
    }
    const double det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    if (!(fabs(det) > 0.0)) return 0;
    b[0] = (a[1][1] * c[0] - a[0][1] * c[1]) / det;
    b[1] = (a[0][0] * c[1] - a[1][0] * c[0]) / det;
    return 1;
}

/* phi per body axis: sum e e_prev / sum e_prev^2 over consecutive pairs, in
 * [-0.95, 0.95]. */
static void phi_of(const row *r, size_t n, const double b[2], double phi[3])
{
    for (int ax = 0; ax < 3; ax++) {
        double num = 0.0, den = 0.0;
        for (size_t i = 0; i < n; i++) {
            if (r[i].prev < 0) continue;
            const row *p = &r[r[i].prev];
            const double e = r[i].y[ax] - r[i].x[ax][0] * b[0] - r[i].x[ax][1] * b[1];
            const double ep = p->y[ax] - p->x[ax][0] * b[0] - p->x[ax][1] * b[1];
            num += e * ep;
            den += ep * ep;
        }
        phi[ax] = den > 0.0 ? fmax(-0.95, fmin(0.95, num / den)) : 0.0;
    }
}

/* The estimator with `rounds` rounds of differencing, and the jackknife s.e. */
static int ivqd(const row *r, size_t n, int n_seq, int rounds, double b[2], double phi[3],
                double se[2])
{
    if (!solve(r, n, NULL, -1, b)) return 0;
    for (int k = 0; k < rounds; k++) {
        phi_of(r, n, b, phi);
        if (!solve(r, n, phi, -1, b)) return 0;
    }
    double v[2] = {0, 0};
    for (int g = 0; g < n_seq; g++) {
        double bg[2];
        if (!solve(r, n, phi, g, bg)) return 0;
        for (int u = 0; u < 2; u++) v[u] += (bg[u] - b[u]) * (bg[u] - b[u]);
    }
    for (int u = 0; u < 2; u++) se[u] = sqrt((n_seq - 1.0) / n_seq * v[u]);
    return 1;
}

static void one_set(uint64_t seed, double ar, const bem_wing_shape *shape)
{
    bem_sim_params p;
    sim_params_sized(&p, seed, 3, 20, 600);
    p.noise_ar = ar;
    bem_error err = {0};
    bem_sim_data d;
    bem_dataset ds;
    if (bem_simulate(&p, shape, NULL, NULL, &d, &err) != BEM_OK) {
        CHECK(0, "seed %llu: simulate: %s", (unsigned long long)seed, err.msg);
        return;
    }
    const bem_options o = p.opt;
    const int have = bem_sim_dataset(&d, &o, shape, &ds, &err) == BEM_OK;
    CHECK(have, "seed %llu: data set: %s", (unsigned long long)seed, err.msg);
    bem_sim_data_free(&d);
    if (!have) return;
    const bem_model m = {0};
    bem_fit f;
    CHECK(bem_fit_dataset(&ds, &m, &f, &err) == BEM_OK, "seed %llu: fit: %s",
          (unsigned long long)seed, err.msg);
    row *r = malloc(ds.n * sizeof *r);
    double b[2], phi[3], se[2], b2[2], phi2[3], se2[2];
    CHECK(r != NULL, "out of memory");
    if (r) {
        rows_of(&ds, r);
        CHECK(f.estimator == BEM_EST_IVQD && !f.c_d0_constrained,
              "seed %llu: estimator %d, C_D0 constrained %d", (unsigned long long)seed,
              (int)f.estimator, f.c_d0_constrained);
        const int ok = ivqd(r, ds.n, (int)ds.n_seq, 3, b, phi, se);
        CHECK(ok, "seed %llu: the direct estimator is singular", (unsigned long long)seed);
        if (ok) {
            printf("seed %llu, AR %.1f: C_Pa %.10f (direct %.10f), C_D0 %.10f (%.10f), phi %.4f %.4f "
                   "%.4f, s.e. %.6f %.6f\n",
                   (unsigned long long)seed, ar, f.c_pa, b[0], f.c_d0, b[1], phi[0], phi[1], phi[2],
                   se[0], se[1]);
            CHECK_CLOSE(f.c_pa, b[0], 1e-10, 0.0, "C_Pa against the direct estimator");
            CHECK_CLOSE(f.c_d0, b[1], 1e-10, 0.0, "C_D0 against the direct estimator");
            for (int ax = 0; ax < 3; ax++) CHECK_CLOSE(f.phi[ax], phi[ax], 0.0, 1e-12, "phi");
            CHECK_CLOSE(f.se_cluster[0], se[0], 1e-9, 0.0, "jackknife s.e. of C_Pa");
            CHECK_CLOSE(f.se_cluster[1], se[1], 1e-9, 0.0, "jackknife s.e. of C_D0");
            /* The comparison can tell: one round fewer moves C_D0 by far more
             * than the tolerance when the noise is correlated. */
            if (ar > 0.0 && ivqd(r, ds.n, (int)ds.n_seq, 2, b2, phi2, se2))
                CHECK(fabs(b2[1] - f.c_d0) > 1e-8 * fabs(f.c_d0),
                      "seed %llu: two rounds give the same C_D0 as three (%.17g)",
                      (unsigned long long)seed, b2[1]);
        }
        free(r);
    }
    bem_dataset_free(&ds);
}

int main(void)
{
    bem_error err = {0};
    bem_wing_shape shape;
    CHECK(bem_wing_shape_default(&shape, &err) == BEM_OK, "%s", err.msg);
    one_set(41, 0.0, &shape);
    one_set(42, 0.5, &shape);
    one_set(43, 0.8, &shape);
    bem_wing_shape_free(&shape);
    return check_summary("test_ivqd");
}
