/*
 * bemfit calibrate (analysis/calibrate.h): the linearised body response
 * against a full self-consistent re-evaluation of the engine, the noise
 * model against the simulator's known noise, and the verdict on data whose
 * intervals are known to fail (OLS under AR(1) noise 0.8).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bemfit/analysis/calibrate.h"
#include "bemfit/analysis/study.h"
#include "bemfit/core/rng.h"
#include "bemfit/io/shipped.h"
#include "bemfit/kin/wing.h"
#include "bemfit/sim/simulate.h"
#include "check.h"

static bem_wing_shape shape;

static int put(void *ctx, const char *p, size_t n) { return fwrite(p, 1, n, ctx) == n; }

/* A simulated table of n wingbeats in s sequences, written to path and read
 * back with its kinematics. */
static int load_sim(const char *path, long n, int s, double ar, uint64_t seed, bem_engine *eng,
                    bem_dataset *ds, bem_wingbeat_set *set)
{
    memset(ds, 0, sizeof *ds);
    memset(set, 0, sizeof *set);
    bem_sim_params p;
    bem_sim_params_default(&p);
    p.seed = seed;
    p.n_wingbeats = n;
    p.n_sequences = s;
    p.n_insects = s / 8 > 0 ? s / 8 : 1;
    p.noise_ar = ar;
    p.threads = 2;
    bem_sim_data d;
    memset(&d, 0, sizeof d);
    bem_error err = {0};
    bem_status st = bem_simulate(&p, &shape, NULL, NULL, &d, &err);
    CHECK(st == BEM_OK, "simulate: %s", err.msg);
    if (st != BEM_OK) return 0;
    FILE *fp = fopen(path, "w");
    st = fp ? bem_sim_write_table(&d, NULL, put, fp, &err) : BEM_ERR_IO;
    if (fp) fclose(fp);
    bem_sim_data_free(&d);
    CHECK(st == BEM_OK, "write %s: %s", path, err.msg);
    if (st != BEM_OK) return 0;
    st = bem_study_load(path, eng, NULL, NULL, NULL, NULL, ds, set, &err);
    CHECK(st == BEM_OK, "load %s: %s", path, err.msg);
    return st == BEM_OK;
}

/* A simulated data set read back with its kinematics and fitted by the base
 * model under an estimator: what every test here starts from. */
typedef struct {
    const char *path;
    bem_dataset ds;
    bem_wingbeat_set set;
    bem_model m;
    bem_fit f;
} fitted_sim;

static void fitted_sim_free(fitted_sim *x)
{
    bem_dataset_free(&x->ds);
    bem_wingbeat_set_free(&x->set);
    remove(x->path);
}

/* load_sim, then the fit; 0 (a failed CHECK, x released) if either fails. */
static int fitted_sim_make(fitted_sim *x, const char *path, long n, int s, double ar,
                           uint64_t seed, bem_estimator est, bem_engine *eng)
{
    memset(x, 0, sizeof *x);
    x->path = path;
    x->m.estimator = est;
    if (!load_sim(path, n, s, ar, seed, eng, &x->ds, &x->set)) return 0;
    bem_error err = {0};
    const bem_status st = bem_fit_dataset(&x->ds, &x->m, &x->f, &err);
    CHECK(st == BEM_OK, "fit of %ld wingbeats: %s", n, err.msg);
    if (st != BEM_OK) fitted_sim_free(x);
    return st == BEM_OK;
}

/* The truth's force of sums s with coefficients of f (MODEL.md §7). */
static void truth(const bem_fit *f, const bem_sums *s, double out[3])
{
    for (int ax = 0; ax < 3; ax++)
        out[ax] = f->c_pa * bem_lr_sum(s->pa, ax) + f->c_d0 * bem_lr_sum(s->d0, ax) +
                  bem_lr_sum(s->am, ax);
}

/* Full re-evaluation of one replica: along each sequence the start velocity
 * is carried from the last wingbeat's end, and each wingbeat's mean
 * acceleration change solves m da = noise + F_true(da) - F_true(data) by
 * fixed-point iteration with the engine (it contracts by ~1e-3 a step). */
static int full_replica(bem_engine *eng, const bem_dataset *ds, const bem_wingbeat_set *set,
                        const bem_fit *f, const double *noise, bem_sums *out, bem_sums *iv)
{
    double coef[1024];
    double dv[3] = {0};
    bem_error err = {0};
    for (size_t i = 0; i < ds->n; i++) {
        if (i == 0 || ds->seq_id[i] != ds->seq_id[i - 1]) dv[0] = dv[1] = dv[2] = 0.0;
        const bem_wingbeat *w = &set->wb[i];
        const double T = w->period, m = w->mass * 1e3;
        double f0[3], da[3] = {0}, f1[3];
        truth(f, &ds->sums[i], f0);
        for (int it = 0; it < 8; it++) {
            bem_wingbeat c;
            bem_wingbeat_copy(&c, coef, w);
            for (int ax = 0; ax < 3; ax++) {
                const int K = w->q[BEM_VAR_X + ax].order;
                double *q = coef + (c.q[BEM_VAR_X + ax].coef - coef);
                q[2 * K + 1] += dv[ax] * T;
                q[2 * K + 2] += 0.5 * da[ax] * T * T;
            }
            if (bem_engine_sums(eng, &c, &out[i], &err) != BEM_OK) return 0;
            if (it == 7 && bem_engine_sums_frozen_batch(eng, 1, &c, &iv[i], NULL, &err) != BEM_OK)
                return 0;
            truth(f, &out[i], f1);
            for (int ax = 0; ax < 3; ax++)
                da[ax] = (noise[3 * i + (size_t)ax] + f1[ax] - f0[ax]) / m;
        }
        /* The replica's measured force: the data's model force plus the
         * change of the true force plus the noise (calibrate.h). */
        for (int ax = 0; ax < 3; ax++)
            out[i].fmeas[ax] = f0[ax] + (f1[ax] - f0[ax]) + noise[3 * i + (size_t)ax];
        for (int ax = 0; ax < 3; ax++) dv[ax] += da[ax] * T;
    }
    return 1;
}

static void test_linearisation(bem_engine *eng)
{
    fitted_sim x;
    /* Correlated noise (AR 0.8), which moves the body most. */
    if (!fitted_sim_make(&x, "calib_lin.csv", 600, 20, 0.8, 1, BEM_EST_IVQD, eng)) return;
    bem_error err = {0};
    bem_calib_lin *L = NULL;
    bem_status st = bem_calib_lin_build(&x.ds, &x.set, eng, &x.m, &x.f, NULL, NULL, &L, &err);
    CHECK(st == BEM_OK, "linearisation: %s", err.msg);
    const size_t n = x.ds.n;
    double *noise = malloc(n * 3 * sizeof *noise), *dv = malloc(n * 3 * sizeof *dv);
    bem_sums *lin = malloc(n * sizeof *lin), *full = malloc(n * sizeof *full);
    bem_sums *lin_iv = malloc(n * sizeof *lin_iv), *full_iv = malloc(n * sizeof *full_iv);
    CHECK(x.ds.iv != NULL, "the data set has no instruments");
    if (st == BEM_OK && noise && dv && lin && full && lin_iv && full_iv && x.ds.iv) {
        /* A noise history: AR(1) 0.8, 0.2 mN per axis, in lab axes. */
        uint64_t s = 11;
        double u[3] = {0};
        for (size_t i = 0; i < n; i++)
            for (int ax = 0; ax < 3; ax++) {
                const double a = (double)(bem_splitmix64(&s) >> 11) * 0x1p-53;
                const double b = (double)(bem_splitmix64(&s) >> 11) * 0x1p-53;
                const double z = sqrt(-2.0 * log(1.0 - a)) * cos(6.283185307179586 * b);
                u[ax] = (i == 0 || x.ds.seq_id[i] != x.ds.seq_id[i - 1] ? 0.0 : 0.8 * u[ax]) +
                        0.2 * 0.6 * z;
                noise[3 * i + (size_t)ax] = u[ax];
            }
        memcpy(lin, x.ds.sums, n * sizeof *lin);
        memcpy(lin_iv, x.ds.iv, n * sizeof *lin_iv);
        bem_calib_lin_replica(L, noise, lin, lin_iv, dv);
        CHECK(full_replica(eng, &x.ds, &x.set, &x.f, noise, full, full_iv), "full replica");
        /* The instruments: they move with the start velocity only. */
        double iv_err = 0.0, iv_resp = 0.0;
        for (size_t i = 0; i < n; i++)
            for (int ax = 0; ax < 3; ax++) {
                const bem_sums *zb = &x.ds.iv[i], *zl = &lin_iv[i], *zg = &full_iv[i];
                iv_resp = fmax(iv_resp, fabs(bem_lr_sum(zg->pa, ax) - bem_lr_sum(zb->pa, ax)));
                iv_err = fmax(iv_err, fabs(bem_lr_sum(zl->pa, ax) - bem_lr_sum(zg->pa, ax)));
                iv_err = fmax(iv_err, fabs(bem_lr_sum(zl->d0, ax) - bem_lr_sum(zg->d0, ax)));
            }
        printf("instruments: response up to %.3g mN, linearisation error up to %.3g mN\n",
               iv_resp, iv_err);
        CHECK(iv_resp > 0.0 && iv_err < 0.05 * iv_resp, "instruments: error %.3g of %.3g mN",
              iv_err, iv_resp);
        /* The response of the regressors: linearised vs full, relative to
         * the size of the response itself. */
        double err_max = 0.0, resp_max = 0.0, vmax = 0.0, ferr = 0.0;
        for (size_t i = 0; i < n; i++)
            for (int ax = 0; ax < 3; ax++) {
                const bem_sums *sb = &x.ds.sums[i], *sl = &lin[i], *sg = &full[i];
                const double b[3] = {bem_lr_sum(sb->pa, ax), bem_lr_sum(sb->d0, ax),
                                     bem_lr_sum(sb->am, ax)};
                const double l[3] = {bem_lr_sum(sl->pa, ax), bem_lr_sum(sl->d0, ax),
                                     bem_lr_sum(sl->am, ax)};
                const double g[3] = {bem_lr_sum(sg->pa, ax), bem_lr_sum(sg->d0, ax),
                                     bem_lr_sum(sg->am, ax)};
                for (int q = 0; q < 3; q++) {
                    resp_max = fmax(resp_max, fabs(g[q] - b[q]));
                    err_max = fmax(err_max, fabs(l[q] - g[q]));
                }
                ferr = fmax(ferr, fabs(lin[i].fmeas[ax] - full[i].fmeas[ax]));
                vmax = fmax(vmax, fabs(dv[3 * i + (size_t)ax]));
            }
        printf("linearisation: body velocity change up to %.3g m/s, regressor response up to "
               "%.3g mN, linearisation error up to %.3g mN (%.2g of the response), of the "
               "measured force %.3g mN\n",
               vmax, resp_max, err_max, err_max / resp_max, ferr);
        CHECK(ferr < 0.05 * resp_max, "measured force: linearisation error %.3g mN", ferr);
        CHECK(vmax > 0.02, "the noise moved the body by %.3g m/s only", vmax);
        CHECK(err_max < 0.02 * resp_max, "linearisation error %.3g mN of a response %.3g mN",
              err_max, resp_max);
        /* The coefficients of the two replicas. */
        bem_dataset vl = x.ds, vf = x.ds;
        vl.sums = lin;
        vl.iv = lin_iv;
        vf.sums = full;
        vf.iv = full_iv;
        bem_fit fl, ff;
        st = bem_fit_dataset(&vl, &x.m, &fl, &err);
        if (st == BEM_OK) st = bem_fit_dataset(&vf, &x.m, &ff, &err);
        CHECK(st == BEM_OK, "replica fits: %s", err.msg);
        if (st == BEM_OK)
            for (int k = 0; k < fl.p; k++) {
                printf("  %s: linearised %.6f, full %.6f (difference %.2g s.e.)\n", fl.names[k],
                       fl.beta[k], ff.beta[k],
                       fabs(fl.beta[k] - ff.beta[k]) / ff.se_cluster[k]);
                CHECK(fabs(fl.beta[k] - ff.beta[k]) < 0.01 * ff.se_cluster[k],
                      "%s: linearised %.8g vs full %.8g", fl.names[k], fl.beta[k], ff.beta[k]);
            }
    }
    free(noise);
    free(dv);
    free(lin);
    free(full);
    free(lin_iv);
    free(full_iv);
    bem_calib_lin_free(L);
    fitted_sim_free(&x);
}

/* The noise model of simulated residuals finds the simulator's AR(1) and sd
 * (x_b, z_b 0.185 mN, y_b 0.105 mN), and the verdict on OLS under AR 0.8 is
 * the known failure of its C_D0 interval (issue 12's table: 69 % coverage). */
static void test_verdict(bem_engine *eng, bem_estimator est, int want_trust)
{
    fitted_sim x;
    if (!fitted_sim_make(&x, "calib_ar.csv", 2000, 64, 0.8, 1, est, eng)) return;
    bem_noise_model nm;
    bem_error err = {0};
    bem_calib_lin *L = NULL;
    bem_calibrate_result r;
    memset(&r, 0, sizeof r);
    bem_status st = bem_noise_model_estimate(&x.ds, &x.m, &x.f, &nm, &err);
    if (st == BEM_OK)
        st = bem_calib_lin_build(&x.ds, &x.set, eng, &x.m, &x.f, NULL, NULL, &L, &err);
    bem_calibrate_opts o;
    bem_calibrate_opts_default(&o);
    o.reps = 100;
    o.threads = 2;
    if (st == BEM_OK) st = bem_calibrate_run(&x.ds, L, &x.m, &nm, &o, NULL, NULL, &r, &err);
    CHECK(st == BEM_OK, "calibrate: %s", err.msg);
    if (st == BEM_OK) {
        printf("%s at AR 0.8, 2000 wingbeats: phi %.3f %.3f %.3f, sd %.3f %.3f %.3f; C_Pa "
               "bias %+.2f s.e. coverage %.2f; C_D0 bias %+.2f s.e. coverage %.2f: %s\n",
               bem_estimator_name(est), nm.phi[0], nm.phi[1], nm.phi[2], sqrt(nm.cov[0]),
               sqrt(nm.cov[4]), sqrt(nm.cov[8]), r.bias_se[0], r.coverage[0], r.bias_se[1],
               r.coverage[1], r.trustworthy ? "trustworthy" : "not trustworthy");
        for (int a = 0; a < 3; a++) CHECK(fabs(nm.phi[a] - 0.8) < 0.1, "phi[%d] %.3f", a, nm.phi[a]);
        CHECK(fabs(sqrt(nm.cov[4]) - 0.105) < 0.02, "sd y_b %.4f", sqrt(nm.cov[4]));
        CHECK(r.trustworthy == want_trust, "%s: verdict %s, expected %s",
              bem_estimator_name(est), r.trustworthy ? "trustworthy" : "not trustworthy",
              want_trust ? "trustworthy" : "not");
        if (!want_trust) CHECK(r.under[1] || r.biased[1], "C_D0 not flagged");
    }
    bem_calibrate_free(&r);
    bem_calib_lin_free(L);
    fitted_sim_free(&x);
}

static void test_bad_input(bem_engine *eng)
{
    fitted_sim x;
    if (!fitted_sim_make(&x, "calib_small.csv", 16, 8, 0.0, 2, BEM_EST_IVQD, eng)) return;
    bem_noise_model nm;
    bem_error err = {0};
    bem_status st = bem_noise_model_estimate(&x.ds, &x.m, &x.f, &nm, &err);
    CHECK(st == BEM_ERR_RANGE && strstr(err.msg, "at least 20"), "16 wingbeats: %s", err.msg);
    bem_calibrate_opts o;
    bem_calibrate_opts_default(&o);
    o.reps = 0;
    bem_calibrate_result r;
    st = bem_calibrate_run(&x.ds, NULL, &x.m, &nm, &o, NULL, NULL, &r, &err);
    CHECK(st == BEM_ERR_RANGE && strstr(err.msg, "reps"), "reps 0: %s", err.msg);
    fitted_sim_free(&x);
}

int main(void)
{
    bem_error err = {0};
    if (bem_wing_shape_default(&shape, &err) != BEM_OK) {
        fprintf(stderr, "wing: %s\n", err.msg);
        return 1;
    }
    bem_options opt;
    bem_options_default(&opt);
    opt.threads = 2;
    bem_engine *eng = bem_engine_new(&opt, &shape, &err);
    CHECK(eng != NULL, "engine: %s", err.msg);
    if (eng) {
        test_linearisation(eng);
        test_bad_input(eng);
        test_verdict(eng, BEM_EST_OLS, 0);
        test_verdict(eng, BEM_EST_IVQD, 1);
    }
    bem_engine_free(eng);
    bem_wing_shape_free(&shape);
    return check_summary("test_calibrate");
}
