/*
 * Blade-element force terms and their stroke averages (MODEL.md §6-§7).
 *
 * A bem_engine holds everything that does not change from one wingbeat to
 * the next (options, elements, sampling tables) plus its scratch space, so
 * evaluating a wingbeat allocates nothing. An engine is not thread safe; use
 * one per thread (bem_engine_sums_batch does so internally). Create with
 * bem_engine_new, release with bem_engine_free.
 *
 * Units of every output: mN for forces, lab axes unless stated.
 */
#ifndef BEMFIT_BLADE_H
#define BEMFIT_BLADE_H

#include "bemfit/error.h"
#include "bemfit/wing.h"
#include "bemfit/wingbeat.h"

#ifdef __cplusplus
extern "C" {
#endif

#define BEM_DEFAULT_STEPS 100
#define BEM_DEFAULT_ELEMENTS 20
#define BEM_DEFAULT_CHORD 0.75
#define BEM_ADDED_MASS_CHORD 0.5   /* f_a, fixed by MODEL.md §4 */
#define BEM_G0 9.81                /* m s^-2, MODEL.md §1 */

/* How the engine evaluates the elements; both give the same sums up to
 * rounding (a few 1e-15 relative). */
typedef enum {
    /* Rotations shared by all elements of a time step, the flow resolved in
     * the wing's own frame, the twist through an angle-addition recurrence. */
    BEM_KERNEL_FAST = 0,
    /* Every element point through bem_point_kinematics, the plain reading of
     * MODEL.md §5; an order of magnitude slower, kept as the reference that
     * tests and the benchmark compare against. */
    BEM_KERNEL_REFERENCE = 1
} bem_kernel;

typedef struct {
    int n_t;            /* time steps per wingbeat, >= 1 */
    int n_e;            /* blade elements per wing, >= 1 */
    double f_q;         /* chord fraction of the quasi-steady reference point, [0, 1] */
    int flat_plate;     /* mid-span pitch at every element (MODEL.md §2) */
    int no_body_motion; /* hinge held still (MODEL.md §5) */
    bem_kernel kernel;  /* default BEM_KERNEL_FAST */
    int threads;        /* threads of bem_engine_sums_batch, 1..BEM_MAX_THREADS
                         * (parallel.h); default 1. Results do not depend on it. */
} bem_options;

void bem_options_default(bem_options *o);
/* BEM_ERR_RANGE with a message naming the option when o is out of range. */
bem_status bem_options_check(const bem_options *o, bem_error *err);

/* Stroke-averaged blade-element sums of one wingbeat (MODEL.md §6) and its
 * measured force (§7). Index [side][axis], side BEM_WING_R or BEM_WING_L. */
typedef struct {
    double pa[2][3];      /* Sigma_Pa per wing */
    double d0[2][3];      /* Sigma_D0 per wing */
    double am[2][3];      /* Sigma_A per wing */
    double fmeas[3];      /* F_meas */
    int fmeas_from_file;  /* 1: supplied by the file; 0: m (mean acceleration - g) */
    double att_mean[3];   /* mean yaw, pitch, roll over the N_t samples, deg */
} bem_sums;

typedef struct bem_engine bem_engine;

bem_engine *bem_engine_new(const bem_options *o, const bem_wing_shape *shape, bem_error *err);
void bem_engine_free(bem_engine *e); /* accepts NULL */
const bem_options *bem_engine_options(const bem_engine *e);

/* Sums and measured force of one wingbeat. BEM_ERR_NUMERIC if anything is not finite. */
bem_status bem_engine_sums(bem_engine *e, const bem_wingbeat *wb, bem_sums *out, bem_error *err);

/* out[i] = the sums of wb[i], i < n, on the engine's options.threads threads
 * (the engine starts them, and one helper engine per thread, on first use and
 * keeps them until bem_engine_free). Each wingbeat is evaluated whole by one
 * engine with the code of bem_engine_sums, so out is bitwise the same for any
 * thread count. On failure the status and message are those of the first
 * failing wingbeat in input order, whose index goes to *failed (may be NULL);
 * the other entries of out are unspecified. */
bem_status bem_engine_sums_batch(bem_engine *e, size_t n, const bem_wingbeat *wb, bem_sums *out,
                                 size_t *failed, bem_error *err);

/* One time step of a force history (MODEL.md §6, "time histories"). */
typedef struct {
    double s, t;           /* phase s_tau and time, s */
    double lift[2][3];     /* L = C_Pa l_P per wing */
    double drag[2][3];     /* D = C_Pa d_P + C_D0 sigma_D0 per wing */
    double am[2][3];       /* A = sigma_A per wing */
    double total[3];       /* sum of the above over both wings */
    double alpha_mid[2];   /* angle of attack of the mid-span element (number
                            * ceil(n_e/2), at f_q) per wing, deg */
} bem_history_step;

/* Distribution of quasi-steady force over the angle of attack: element-steps
 * of both wings weighted by |L + D| (mN), in 1-degree bins [k, k+1). */
#define BEM_ALPHA_BINS 90
typedef struct {
    double weight[BEM_ALPHA_BINS];
    double total;
} bem_alpha_hist;

/* Force history at the engine's n_t steps, coefficients c_pa and c_d0.
 * body_axes != 0 resolves each step with the instantaneous R_b(t)^T, else
 * lab axes. steps must hold n_t entries; hist may be NULL. */
bem_status bem_engine_history(bem_engine *e, const bem_wingbeat *wb, double c_pa, double c_d0,
                              int body_axes, bem_history_step *steps, bem_alpha_hist *hist,
                              bem_error *err);

/* Body-axis resolution of a stroke-averaged lab vector: R_b(mean attitude)^T f
 * (MODEL.md §7), attitude in degrees (yaw, pitch, roll). */
void bem_lab_to_body(const double att_deg[3], const double f_lab[3], double f_body[3]);

#ifdef __cplusplus
}
#endif
#endif
