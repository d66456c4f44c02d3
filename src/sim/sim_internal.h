/*
 * Declarations shared by the simulator's modules (src/sim), not public:
 * the random streams (random.c), the wingbeat builder (wingbeat.c), the
 * truth (truth.c), the individuals (insects.c), one flight sequence
 * (flight.c) and the sums of the written data (sums.c).
 */
#ifndef BEMFIT_SIM_INTERNAL_H
#define BEMFIT_SIM_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "bemfit/core/rng.h"
#include "bemfit/sim/simulate.h"

#define MN 1e3 /* N to mN */

/* ---- random numbers: xoshiro256** (Blackman & Vigna 2018) ---- */

typedef struct {
    bem_rng g;
    int has_spare; /* the second normal of a Box-Muller pair */
    double spare;
} rng;

/* Purposes of the streams: each (seed, purpose, index) is its own stream. */
enum { RNG_STRUCTURE = 1, RNG_INSECT, RNG_PROGRAMME, RNG_KINEMATICS, RNG_NOISE, RNG_KIN_NOISE,
       RNG_FRAME_NOISE, RNG_STEP_NOISE, RNG_TWIST, RNG_NOISE_LEVEL, RNG_COEF,
       RNG_STEP_MOMENT_NOISE, RNG_INSECT_COEF };

void bem_sim_rng_seed(rng *r, uint64_t seed, uint64_t purpose, uint64_t index);
double bem_sim_rng_uniform(rng *r);
double bem_sim_rng_range(rng *r, double lo, double hi);
double bem_sim_rng_normal(rng *r);
double bem_sim_rng_trunc_normal(rng *r, double mean, double sd, double lo, double hi);

/* ---- the standard hovering wingbeat, as scripts/make_hover.py builds it ---- */

#define HOVER_FREQ 188.0
#define HOVER_LENGTH 10.5e-3                  /* m */
#define HOVER_MASS 141.4e-6                   /* kg */
extern const double bem_sim_hover_hinge[3];   /* m, right wing, body axes */
#define HOVER_PITCH 43.6
#define HOVER_PHI_MEAN 8.0
#define HOVER_AMP 41.0
#define HOVER_THETA_MEAN -4.0
#define HOVER_DEV 39.0
#define HOVER_DEV2 -6.0
#define HOVER_PITCH_MEAN 47.0                 /* mid-span pitch m + W q(s) */
#define HOVER_FLIP -41.0
#define HOVER_TWIST 16.0
#define POP_PITCH 4.0                         /* population trim of the pitch offset, deg */

/* The wing kinematics of one wingbeat in the parameters of make_hover.py. */
typedef struct {
    double amp[2];      /* stroke amplitude (half peak-to-peak), right and left wing, deg */
    double phi_mean[2]; /* mean stroke angle, deg */
    double theta_mean;  /* mean deviation, deg */
    double dev_ratio;   /* deviation amplitude / stroke amplitude */
    double dev2_ratio;  /* second deviation harmonic / stroke amplitude */
    double pitch[2];    /* mean mid-span pitch, deg */
    double flip;        /* pitch swing W between half-strokes, deg */
    double twist;       /* root-to-tip twist T, deg */
} wing_knobs;

void bem_sim_hover_knobs(wing_knobs *k);

/* Coefficient layout of a wingbeat at the default orders of FORMAT.md
 * (K = 1 body, 4 stroke and deviation, 6 pitch and twist: 2K + 4 each);
 * test_simulate checks it against bem_var_default_order. */
extern const int bem_sim_var_offset[BEM_NVAR + 1];

/* Points the wingbeat's series at coef, laid out as bem_sim_var_offset. */
void bem_sim_wingbeat_views(bem_wingbeat *wb, double *coef);

/* Body position, velocity and mean acceleration; attitude and its rate and
 * acceleration; all constant-acceleration parabolas in s (p3 = 0). */
typedef struct {
    double x[3], v[3], a[3];       /* m, m/s, m/s^2, lab */
    double ang[3], rate[3], acc[3];/* yaw, pitch, roll: deg, deg/s, deg/s^2 */
} body_motion;

void bem_sim_write_body(double *coef, const body_motion *bm, double T);
void bem_sim_write_wings(double *coef, const wing_knobs *k);

/* The table reader's conversions from file units (table.c). */
static inline double from_ms(double v) { return v * 1e-3; }
static inline double from_mm(double v) { return v * 1e-3; }
static inline double from_mg(double v) { return v * 1e-6; }

/* ---- the truth (truth.c) ---- */

/* F_true of MODEL.md §7 plus the hidden effects, lab, mN. */
void bem_sim_truth_force(const bem_sim_params *p, const bem_sums *s, double f[3]);
void bem_sim_body_to_lab(const double att_deg[3], const double fb[3], double fl[3]);
double bem_sim_norm3(const double a[3]);

/* The Broyden Jacobian dF_true/da, carried from one wingbeat to the next. */
typedef struct {
    double J[9];   /* dF_true/da, mN per m/s^2 */
    int have_J;
} solver_state;

bem_status bem_sim_solve_acceleration(bem_engine *eng, const bem_sim_params *p, bem_wingbeat *wb,
                                      double *coef, const double noise_b[3], double tol,
                                      solver_state *sv, double a[3], bem_sums *s, double f[3],
                                      double noise_lab[3], int *evals, double *mismatch,
                                      bem_error *err);

/* ---- individuals (insects.c) ---- */

typedef struct {
    wing_knobs base;      /* the individual's hovering kinematics */
    double hinge[3];      /* m */
    double f_body[3];     /* its hover force, body axes, mN */
} insect_model;

/* Individuals: mass, wing length (isometric with mass, with scatter),
 * frequency (most of its variance is between individuals), their own
 * trim of the hover kinematics, and the amplitude that makes them hover. */
bem_status bem_sim_make_insects(const bem_sim_params *p, bem_engine *eng, bem_sim_data *d,
                                insect_model *im, bem_error *err);

/* ---- one sequence (flight.c) ---- */

/* Wingbeats of sequence si into d, on its own random streams, so that the
 * result does not depend on which worker runs it; tol is the
 * self-consistency tolerance, mN. */
bem_status bem_sim_gen_sequence(const bem_sim_params *p, bem_sim_data *d, const insect_model *ims,
                                double tol, bem_engine *eng, size_t si, bem_error *err);

/* ---- sums of the written data (sums.c) ---- */

/* Sums of the table as written under o with the effects ids[0..n_ids-1]:
 * the truth engine's when it computed exactly these (same options, same
 * effects in the same order, no kinematic noise), else evaluated afresh. */
bem_status bem_sim_sums_with(const bem_sim_data *d, const bem_options *o,
                             const bem_effect_id *ids, int n_ids, const bem_wing_shape *shape,
                             bem_sums *sums, bem_error *err);

/* bem_sim_dataset with the effects ids[0..n_ids-1] as term regressors of
 * the sums and of their instruments (the frozen-translation copies). */
bem_status bem_sim_dataset_with(const bem_sim_data *d, const bem_options *o,
                                const bem_effect_id *ids, int n_ids, const bem_wing_shape *shape,
                                bem_dataset *ds, bem_error *err);

#endif
