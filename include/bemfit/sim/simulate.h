/*
 * Synthetic free-flight data sets with a known truth (docs/simulate.md).
 *
 * Insects fly sequences of wingbeats around the standard hovering wingbeat
 * (data/hover.csv): a simple flight controller tracks a random programme of
 * hovering, forward flight, climbs, descents and saccades by body pitch, roll
 * and stroke amplitude, while slow random walks perturb the rest of the wing
 * kinematics. The aerodynamic force of every wingbeat is the truth model
 *
 *   F_true = C_Pa Sigma_Pa + C_D0 Sigma_D0 + Sigma_A + sum_e strength_e Sigma_e
 *
 * (blade.h, effects.h) evaluated on its kinematics, and the body moves under
 * it: the mean body acceleration a of each wingbeat (the p2 coefficients of
 * the body position, p3 = 0, so the discrete mean of MODEL.md §7 equals
 * 2 p2 / T^2 at any N_t) satisfies
 *
 *   m (a - g) = F_true(a) + noise,
 *
 * solved to self-consistency, because Sigma_A and the quasi-steady terms
 * depend on the body's own motion. Position, velocity, attitude and
 * attitude rate are continuous from one wingbeat of a sequence to the next.
 *
 * Every random draw comes from a private xoshiro256** stream seeded through
 * splitmix64 from the seed and the index of the insect or sequence (and a
 * purpose), so a data set is a function of its parameters alone, whatever
 * the thread count or the order in which sequences are generated.
 *
 * Ownership: bem_simulate fills a caller-provided bem_sim_data; release it
 * with bem_sim_data_free (which accepts a zeroed struct). The library never
 * prints; long runs report through a bem_progress_fn.
 */
#ifndef BEMFIT_SIMULATE_H
#define BEMFIT_SIMULATE_H

#include <stddef.h>
#include <stdint.h>

#include "bemfit/core/constants.h"
#include "bemfit/core/error.h"
#include "bemfit/engine/blade.h"
#include "bemfit/engine/effects.h"
#include "bemfit/fit/design.h"
#include "bemfit/io/dataset.h"
#include "bemfit/io/table_write.h"
#include "bemfit/kin/wing.h"
#include "bemfit/kin/wingbeat.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Defaults: the size of the paper's data set and its coefficients. */
#define BEM_SIM_SEED 1
#define BEM_SIM_INSECTS 36
#define BEM_SIM_SEQUENCES 854
#define BEM_SIM_WINGBEATS 26541
#define BEM_SIM_CPA BEM_PAPER_C_PA
#define BEM_SIM_CD0 BEM_PAPER_C_D0
#define BEM_SIM_SD_MAX 1e3  /* noise and coefficient s.d. are below it (mN, or as the coefficient) */
#define BEM_SIM_DELAY_MAX 4 /* longest controller delay, wingbeats */
#define BEM_SIM_NOISE_X 0.185 /* mN, body axes */
#define BEM_SIM_NOISE_Y 0.105
#define BEM_SIM_NOISE_Z 0.185
#define BEM_SIM_RHO 1.2      /* kg m^-3 */
#define BEM_SIM_TWIST_SD 3.0 /* deg: sd of the twist's slow random walk within a sequence */

typedef struct {
    uint64_t seed;
    int n_insects;           /* >= 1 */
    int n_sequences;         /* >= n_insects */
    long n_wingbeats;        /* >= 2 n_sequences */
    double c_pa, c_d0;       /* true coefficients */
    double insect_sd[2];     /* s.d. of each insect's own C_Pa, C_D0 about them (normal,
                              * one draw per insect); 0 (default): all share them */
    bem_options opt;         /* truth engine: n_t, n_e, f_q (the true reference point) */
    int n_effects;           /* hidden effects, 0..BEM_MAX_EFFECTS */
    bem_effect_id effect[BEM_MAX_EFFECTS];
    double strength[BEM_MAX_EFFECTS];
    double noise_sd[3];      /* force noise per body axis, mN, >= 0 */
    double noise_ar;         /* AR(1) coefficient of the noise within a sequence, [0, 1) */
    double kin_noise;        /* sd of the measurement noise added to the written wing-angle
                              * coefficients (c0, a_k, b_k of phi, theta, omega0, omegar),
                              * deg; the truth is computed without it */
    double rho;              /* air density, kg m^-3 */
    double twist_sd;         /* sd of the slow random walk of the wing twist within a
                              * sequence, deg (BEM_SIM_TWIST_SD) */
    double twist_add;        /* deg added to every individual's root-to-tip twist (hover.csv: 16) */
    double twist_jitter;     /* sd of an independent wingbeat-to-wingbeat twist change, deg */
    double coef_seq_sd;      /* relative sd of a per-sequence factor on the true C_Pa and
                              * C_D0 (mean 1): the quasi-steady force of each sequence its
                              * own, as wear, damage or unsteady state would make it */
    double noise_seq_sd;     /* sd of the log of a per-sequence scale of the noise sd
                              * (each sequence its own noise level), 0: one level */
    int control_delay;       /* wingbeats between the state the controller sees and the
                              * wingbeat it sets, 0..BEM_SIM_DELAY_MAX: 0 (default) steers
                              * from the state at the start of this wingbeat (velocity,
                              * last wingbeat's force, amplitude); 1 from the state one
                              * wingbeat older (docs/statistics.md: causality) */
    int threads;             /* 1..BEM_MAX_THREADS; the result does not depend on it */
} bem_sim_params;

void bem_sim_params_default(bem_sim_params *p);
/* The "paper" preset (docs/simulate.md, Realism of the paper's spread): over
 * p, the truth and noise whose subsample spread, R^2, MSE and ablations match
 * Walker & Taylor's table 1 within 25 %: true reference point 0.80 of the
 * chord, a twisted wing (twist +50 deg, walk sd 12, jitter 12), per-sequence
 * coefficients (sd 8 %), AR(1) noise 0.75 of sd 0.172, 0.09, 0.172 mN. The
 * structure, seed and threads are left as they are. */
void bem_sim_params_paper(bem_sim_params *p);
/* BEM_ERR_RANGE naming the parameter that is out of range. */
bem_status bem_sim_params_check(const bem_sim_params *p, bem_error *err);

/* Flight modes of the programme the controller tracks. */
typedef enum {
    BEM_SIM_HOVER, BEM_SIM_FORWARD, BEM_SIM_CLIMB, BEM_SIM_DESCENT, BEM_SIM_SACCADE,
    BEM_SIM_NMODES
} bem_sim_mode;
const char *bem_sim_mode_name(bem_sim_mode m);

/* Quantities that the table carries in file units (mg, mm, ms) are kept in
 * those units too, and the SI values derived from them exactly as the table
 * reader does, so that a written table reads back to the same doubles. */
typedef struct {
    double mass_mg, length_mm, hinge_mm[3];
    double mass;       /* kg */
    double length;     /* wing length R, m */
    double freq;       /* mean wingbeat frequency, Hz */
    double amp_hover;  /* stroke amplitude that supports the weight in hover, deg */
    double pitch_hover;/* body pitch at which that force is vertical, deg */
    double c_pa, c_d0; /* its true coefficients: c_pa, c_d0 of the parameters plus its
                        * own deviation (insect_sd) */
    int n_sequences;
} bem_sim_insect;

typedef struct {
    int insect;        /* index into insects */
    size_t first, n;   /* wingbeats first..first+n-1 */
} bem_sim_sequence;

typedef struct {
    int insect, sequence;  /* indices */
    int wingbeat;          /* 1-based index within its sequence */
    bem_sim_mode mode;
    double period_ms;
    bem_wingbeat wb;       /* as written: wing angles with the kinematic noise */
    double amplitude;      /* true stroke amplitude, bem_stroke_amplitude (mean of both wings), deg */
    double f_true[3];      /* noise-free aerodynamic force, lab, mN */
    double f_meas[3];      /* m (mean acceleration - g), lab, mN */
    double noise[3];       /* f_meas - f_true, lab, mN */
    double noise_body[3];  /* the noise drawn, body axes at the mean attitude, mN */
    double effect_force[BEM_MAX_EFFECTS][3]; /* strength_e Sigma_e, lab, mN */
    double v_mean[3];      /* mean body velocity, lab, m/s */
    int evaluations;       /* engine evaluations spent on self-consistency */
    double mismatch;       /* |m (a - g) - F_true - noise drawn| left, largest axis, mN */
    bem_sums sums;         /* truth engine's sums at the true kinematics */
} bem_sim_wingbeat;

typedef struct {
    bem_sim_params params;
    size_t n;                  /* wingbeats */
    bem_sim_wingbeat *wb;      /* n, grouped by sequence, sequences by insect */
    double *coef;              /* the coefficients the wingbeats view */
    int n_insects;
    bem_sim_insect *insect;
    int n_sequences;
    bem_sim_sequence *seq;
    double max_mismatch;       /* largest |m (a - g) - F_true - noise| left, mN */
} bem_sim_data;

/* Coefficients of a wingbeat at the default orders (FORMAT.md). */
#define BEM_SIM_NCOEF 148

/* The standard hovering wingbeat as the generator builds it, from the
 * parameters of scripts/make_hover.py (so it equals data/hover.csv): coef
 * must hold BEM_SIM_NCOEF values, which wb views. */
void bem_sim_hover_wingbeat(bem_wingbeat *wb, double *coef);

/* Generate a data set for the wing shape. progress (may be NULL) is called
 * now and then with the number of wingbeats done. BEM_ERR_NUMERIC if the
 * self-consistency does not converge. */
bem_status bem_simulate(const bem_sim_params *p, const bem_wing_shape *shape,
                        bem_progress_fn progress, void *progress_ctx, bem_sim_data *out,
                        bem_error *err);
void bem_sim_data_free(bem_sim_data *d);

/* Text ids of the FORMAT.md columns: insect "I07", sequence "I07-S012". */
void bem_sim_insect_id(const bem_sim_data *d, int insect, char *buf, size_t size);
void bem_sim_sequence_id(const bem_sim_data *d, int sequence, char *buf, size_t size);

/* The wingbeat table of d (FORMAT.md, table_write.h), formatted on
 * d->params.threads workers; comment as for bem_table_write. */
bem_status bem_sim_write_table(const bem_sim_data *d, const char *comment, bem_write_fn write,
                               void *write_ctx, bem_error *err);

/* The per-frame kinematics behind d (FORMAT.md "Frame table"), sampled from
 * each written wingbeat's harmonic series: every sequence starts at t = 0
 * and its wingbeats follow each other, each with its own period; frames are
 * 1000 / fps ms apart (fps > 0). noise_deg > 0 adds independent normal
 * tracking noise of that s.d. to every angle of every frame (a stream of
 * its own per sequence, from d's seed); positions carry none. The frame
 * table is then the input `bemfit harmonics` turns back into d's table. */
#define BEM_SIM_FPS 3760.0 /* 20 frames per wingbeat at the paper's 188 Hz */
bem_status bem_sim_write_frames(const bem_sim_data *d, double fps, double noise_deg,
                                bem_write_fn write, void *write_ctx, bem_error *err);

/* The per-step force history of every wingbeat of d as a step table
 * (io/steps.h, docs/time-resolved.md): at each of the truth engine's n_t
 * steps, the truth C_Pa sigma_Pa + C_D0 sigma_D0 + sigma_A + sum of
 * strength x sigma_e at the wingbeat's kinematics as written, hidden
 * effects included, plus noise, lab axes, mN. The noise is stationary AR(1)
 * along the steps of a wingbeat, independent between axes and wingbeats:
 * what a low-pass filtered force sensor leaves, correlated over about
 * 1/(1 - ar) steps (docs/time-resolved.md says why). With moments, the
 * moments about the centre of mass (the body origin) too, body axes, uN m,
 * plus AR(1) noise of sd moment_noise_sd (default 0: noise-free) and the
 * same coefficient, on a stream of its own so that the forces do not
 * change with it. Seeded from d->params.seed on streams of their own, so
 * the wingbeat table does not change. */
#define BEM_SIM_STEP_NOISE 0.1 /* mN per axis and step */
#define BEM_SIM_STEP_AR 0.8
typedef struct {
    double noise_sd; /* mN, >= 0 */
    double ar;       /* [0, 1) */
    int moments;
    double moment_noise_sd; /* uN m, >= 0 */
} bem_sim_steps_opts;

void bem_sim_steps_default(bem_sim_steps_opts *o);
bem_status bem_sim_steps_check(const bem_sim_steps_opts *o, bem_error *err);
bem_status bem_sim_write_steps(const bem_sim_data *d, const bem_wing_shape *shape,
                               const bem_sim_steps_opts *o, bem_write_fn write, void *write_ctx,
                               bem_error *err);

/* The blade-element sums of the data as written, under options o (no
 * effects): those a fit of the written table computes. Reuses the truth
 * sums when o matches the truth engine and the kinematics carry no noise.
 * sums must hold d->n entries. */
bem_status bem_sim_sums(const bem_sim_data *d, const bem_options *o, const bem_wing_shape *shape,
                        bem_sums *sums, bem_error *err);

/* The data set a fit of the written table loads, in memory: the sums of
 * bem_sim_sums under o, the instruments (bem_engine_sums_frozen_batch) on
 * d->params.threads threads, the sequences and each wingbeat's
 * predecessor; no text ids. Release with bem_dataset_free. */
bem_status bem_sim_dataset(const bem_sim_data *d, const bem_options *o,
                           const bem_wing_shape *shape, bem_dataset *ds, bem_error *err);

/* ---- realism statistics (`bemfit simulate --stats`) ---- */

typedef struct {
    double mean, sd, min, max;
} bem_sim_summary;

typedef struct {
    size_t n_wingbeats;
    int n_insects, n_sequences;
    bem_sim_summary seq_length;   /* wingbeats per sequence */
    double seq_length_median;
    bem_sim_summary mass_mg, length_mm; /* per insect */
    bem_sim_summary freq_hz;      /* per wingbeat */
    double freq_between_share;    /* share of the frequency variance between insects */
    bem_sim_summary amplitude_deg;/* per wingbeat */
    double amplitude_between_share;
    bem_sim_summary pitch_deg, roll_deg; /* mean attitude per wingbeat */
    double roll_abs_p95;          /* 95th percentile of |roll|, deg */
    bem_sim_summary speed_ms;     /* |mean body velocity| */
    bem_sim_summary climb_ms;     /* vertical mean velocity */
    bem_sim_summary force_body[3];/* measured force, body axes, mN */
    bem_sim_summary tip_sep[2];   /* tip separation at downstroke / upstroke start, mean chords */
    double mode_share[BEM_SIM_NMODES];
    double noise_realised[3];     /* sd of the realised noise, body axes, mN */
    int max_evaluations;
    double mean_evaluations;
    bem_fit fit;            /* the base model on the written data */
} bem_sim_stats;

/* Statistics of d; the base-model fit uses the default engine options. */
bem_status bem_sim_stats_compute(const bem_sim_data *d, const bem_wing_shape *shape,
                                 bem_sim_stats *s, bem_error *err);

#ifdef __cplusplus
}
#endif
#endif
