/*
 * A parametric check of the reported intervals on the data's own design
 * (`bemfit calibrate`, docs/statistics.md "Calibration on your design").
 *
 * The fitted coefficients are taken as the truth, a noise model is
 * estimated from the residuals (body-axis covariance, AR(1) along each
 * sequence per axis), and R replicas of the data are made on the data's
 * own wing kinematics: each draws a noise history, the noise is a force,
 * the body responds to it (m da = noise + dF_true within the wingbeat, and
 * the next wingbeat inherits the velocity, as the simulator's body does),
 * and the regressors, the instruments and the measured force move with that
 * response. Each replica is refitted through the one fit entry point
 * (bem_fit_model), and the bias and the coverage of the nominal 95 %
 * intervals are counted.
 *
 * Evaluating the engine for every replica would cost R full data sets, so
 * the response is linearised: the engine gives once per wingbeat the
 * sensitivity of its sums to the body's start velocity and its mean
 * acceleration (forward differences), and a replica is then O(N)
 * arithmetic plus the fit. tests/test_calibrate.c checks the linearisation
 * against a full self-consistent re-evaluation.
 *
 * Ownership: *_free release what the matching function allocated into a
 * caller-provided struct (and accept a zeroed one). Nothing here prints;
 * progress goes through bem_progress_fn (io/dataset.h).
 */
#ifndef BEMFIT_ANALYSIS_CALIBRATE_H
#define BEMFIT_ANALYSIS_CALIBRATE_H

#include <stddef.h>
#include <stdint.h>

#include "bemfit/core/error.h"
#include "bemfit/engine/blade.h"
#include "bemfit/fit/design.h"
#include "bemfit/fit/model.h"
#include "bemfit/io/dataset.h"
#include "bemfit/io/wbset.h"

#ifdef __cplusplus
extern "C" {
#endif

#define BEM_CALIBRATE_REPS 200
#define BEM_CALIBRATE_SEED 1u
/* Fewer wingbeats, or fewer successive pairs, cannot give a noise model. */
#define BEM_CALIBRATE_MIN_WINGBEATS 20
#define BEM_CALIBRATE_MIN_PAIRS 10
/* Finite-difference steps of the linearisation: start velocity (m/s) and
 * mean acceleration (m/s^2); both move the wing's air speed by ~1e-3 m/s,
 * well inside the linear range and far above rounding. */
#define BEM_CALIBRATE_DV 1e-3
#define BEM_CALIBRATE_DA 0.2

/* The verdict's thresholds: a coefficient is biased when |bias| exceeds
 * 0.3 s.e. by more than twice its Monte Carlo error, and under-covered when
 * the Wilson interval of its coverage lies wholly below 93 %. */
#define BEM_CALIBRATE_BIAS_SE 0.3
#define BEM_CALIBRATE_COVER_MIN 0.93
/* The data's own clustered s.e. beyond this multiple of the replicas' mean
 * s.e.: the sequences differ by more than the noise model carries (say,
 * coefficients that vary between sequences), which the verdict says. */
#define BEM_CALIBRATE_SPREAD_RATIO 1.5

typedef struct {
    long reps;       /* R >= 1 */
    uint64_t seed;   /* the replicas are a function of the seed alone */
    int threads;     /* replicas fitted in parallel, 1..BEM_MAX_THREADS */
} bem_calibrate_opts;

void bem_calibrate_opts_default(bem_calibrate_opts *o);

/* The noise of the residuals, body axes at each wingbeat's mean attitude. */
typedef struct {
    double cov[9];   /* covariance, mN^2, row-major */
    double phi[3];   /* AR(1) coefficient between successive wingbeats, per axis */
    size_t n, pairs; /* wingbeats and successive pairs they were estimated from */
} bem_noise_model;

/* The noise model of the residuals F_meas - model force of fit f (model m)
 * on ds: the covariance of the body-axis residuals and, per axis, the lag-1
 * correlation pooled over the successive wingbeats of every sequence.
 * BEM_ERR_RANGE with fewer than BEM_CALIBRATE_MIN_WINGBEATS wingbeats or
 * BEM_CALIBRATE_MIN_PAIRS successive pairs. */
bem_status bem_noise_model_estimate(const bem_dataset *ds, const bem_model *m, const bem_fit *f,
                                    bem_noise_model *nm, bem_error *err);

/* The linearised response of a data set to the body's translation. */
typedef struct bem_calib_lin bem_calib_lin;

/* The sensitivities of every wingbeat of ds (kinematics in set, row for
 * row; sums computed with eng's options) with the truth of fit f (model m).
 * progress: wingbeats done. */
bem_status bem_calib_lin_build(const bem_dataset *ds, const bem_wingbeat_set *set,
                               bem_engine *eng, const bem_model *m, const bem_fit *f,
                               bem_progress_fn progress, void *progress_ctx,
                               bem_calib_lin **out, bem_error *err);
void bem_calib_lin_free(bem_calib_lin *L);

/* One replica from a noise history noise_lab (n x 3, lab axes, mN, row
 * order of ds): sums (n; only pa, d0, am and fmeas are written, the rest
 * must hold ds's) and, when iv is not NULL and ds has instruments, their
 * instruments. dv (n x 3, may be NULL) receives each wingbeat's start
 * velocity change, m/s. */
void bem_calib_lin_replica(const bem_calib_lin *L, const double *noise_lab, bem_sums *sums,
                           bem_sums *iv, double *dv);

typedef struct {
    int p;                         /* coefficients */
    const char *names[BEM_MAX_REG];
    long reps, failed;             /* replicas fitted; replicas whose fit failed */
    bem_fit fit;                   /* the data's fit: the replicas' truth */
    bem_noise_model noise;
    double truth[BEM_MAX_REG];
    double mean[BEM_MAX_REG], sd[BEM_MAX_REG]; /* of the replica estimates */
    double se_mean[BEM_MAX_REG];   /* mean reported s.e. (of the unconstrained estimate, whose
                                    * interval the constrained one's is, fit/design.h) */
    double bias_se[BEM_MAX_REG];   /* (mean - truth) / se_mean */
    double bias_mc[BEM_MAX_REG];   /* its Monte Carlo s.e.: sd / sqrt(R) / se_mean */
    long covered[BEM_MAX_REG];     /* replicas whose 95 % interval (bem_fit lo, hi) holds the truth */
    double coverage[BEM_MAX_REG], cover_lo[BEM_MAX_REG], cover_hi[BEM_MAX_REG]; /* Wilson 95 % */
    double q95[BEM_MAX_REG];       /* 95 % quantile of |estimate - truth| / s.e. over the
                                    * replicas with an s.e.; NAN: none */
    int biased[BEM_MAX_REG], under[BEM_MAX_REG]; /* the verdict's flags */
    double se_data[BEM_MAX_REG];   /* the data fit's s.e. of the unconstrained estimate */
    int wider[BEM_MAX_REG];        /* se_data > BEM_CALIBRATE_SPREAD_RATIO x se_mean */
    int trustworthy;               /* no flag raised */
    double max_dv;                 /* largest start-velocity change of any replica, m/s */
    double *beta;                  /* reps x p estimates */
} bem_calibrate_result;

/* R replicas on L, fitted with model m (its estimator), the truth being the
 * fit L was built with and the noise nm. progress: replicas done. */
bem_status bem_calibrate_run(const bem_dataset *ds, const bem_calib_lin *L, const bem_model *m,
                             const bem_noise_model *nm, const bem_calibrate_opts *o,
                             bem_progress_fn progress, void *progress_ctx,
                             bem_calibrate_result *r, bem_error *err);
void bem_calibrate_free(bem_calibrate_result *r);

/* bem_calibrate_run in two steps, for a run split into shards
 * (core/shard.h): the records of replicas lo..hi-1 of the run o (p: the
 * coefficients of m's fit of ds), and the result of all o->reps records.
 * Replica q's noise is a function of o->seed and q alone, so the records
 * of any split are those of the whole run. A record holds
 * BEM_CALIBRATE_NREC(p) numbers: 1 when its fit succeeded (0: failed, the
 * rest 0 but the next), the largest start-velocity change (m/s), then per
 * coefficient the estimate, its s.e. and its 95 % interval. */
#define BEM_CALIBRATE_NREC(p) (2 + 4 * (p))
bem_status bem_calibrate_replicas(const bem_dataset *ds, const bem_calib_lin *L,
                                  const bem_model *m, const bem_noise_model *nm,
                                  const bem_calibrate_opts *o, int p, size_t lo, size_t hi,
                                  bem_progress_fn progress, void *progress_ctx, double *rec,
                                  bem_error *err);
bem_status bem_calibrate_summarise(const bem_dataset *ds, const bem_model *m,
                                   const bem_noise_model *nm, const bem_calibrate_opts *o,
                                   const double *rec, bem_calibrate_result *r, bem_error *err);

/* Wilson score interval (95 %) of k successes in n trials. */
void bem_wilson95(long k, long n, double *lo, double *hi);

#ifdef __cplusplus
}
#endif
#endif
