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

#include "bemfit/core/error.h"
#include "bemfit/core/constants.h"
#include "bemfit/engine/effects.h"
#include "bemfit/engine/terms.h"
#include "bemfit/kin/kinematics.h"
#include "bemfit/kin/wing.h"
#include "bemfit/kin/wingbeat.h"

#ifdef __cplusplus
extern "C" {
#endif

#define BEM_DEFAULT_STEPS 100
#define BEM_DEFAULT_ELEMENTS 20
#define BEM_DEFAULT_CHORD 0.75
#define BEM_ADDED_MASS_CHORD 0.5   /* f_a, fixed by MODEL.md §4 */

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

/* Extra regressors one engine evaluates: every catalogue effect plus user terms. */
#define BEM_MAX_EXTRA (BEM_EFFECT_COUNT + BEM_MAX_TERMS)
/* The largest magnitude a stroke-averaged sum or F_meas may have, in mN. No
 * insect comes within 1e90 of it; beyond it the fit's squares and sums of
 * squares over millions of rows could overflow to inf (a "MSE inf" fit with
 * exit 0), so a row beyond it is an error naming the quantity. */
#define BEM_SUMS_LIMIT 1e100

/* Stroke-averaged blade-element sums of one wingbeat (MODEL.md §6) and its
 * measured force (§7). Index [side][axis], side BEM_WING_R or BEM_WING_L. */
typedef struct {
    double pa[2][3];      /* Sigma_Pa per wing */
    double d0[2][3];      /* Sigma_D0 per wing */
    double am[2][3];      /* Sigma_A per wing */
    double fmeas[3];      /* F_meas */
    int fmeas_from_file;  /* 1: supplied by the file; 0: m (mean acceleration - g) */
    double att_mean[3];   /* mean yaw, pitch, roll over the N_t samples, deg */
    /* Regressors of the engine's extra terms (bem_engine_set_effects or
     * bem_engine_set_terms), in its order: Sigma_T per unit strength,
     * stroke-averaged like pa. A wingbeat-level term's force is split equally
     * between the wings. Zero beyond n_extra (and n_extra = 0) when the
     * engine has no terms. extra_id is the effect of a catalogue term. */
    int n_extra;
    bem_effect_id extra_id[BEM_MAX_EXTRA];
    double extra[BEM_MAX_EXTRA][2][3];
} bem_sums;

/* Component ax of a sums pair of the right and left wings, both wings added. */
static inline double bem_lr_sum(const double pair[2][3], int ax) { return pair[0][ax] + pair[1][ax]; }

typedef struct bem_engine bem_engine;

/* An engine for one wing shape, of every wingbeat and both wings. */
bem_engine *bem_engine_new(const bem_options *o, const bem_wing_shape *shape, bem_error *err);

/* At most this many wing shapes in one engine. */
#define BEM_MAX_SHAPES 100000
/* An engine for several wing shapes (per insect, per side): a wingbeat's
 * side s uses shapes[wb->shape[s]] (wingbeat.h). shapes[0] is the default
 * shape, of wingbeats that select none, and may be NULL: then a wingbeat
 * without a shape is an error (BEM_ERR_RANGE) rather than silently given
 * another insect's wing. Each shape is discretised into the engine's
 * elements once, here, so a wingbeat's setup is a pass over its two
 * shapes' elements, allocation-free. With one shape for every side this is
 * bitwise bem_engine_new. */
bem_engine *bem_engine_new_shapes(const bem_options *o, size_t n_shapes,
                                  const bem_wing_shape *const *shapes, bem_error *err);
/* Names (insect ids) selecting the shapes of each side: names[k] selects
 * shapes shape[k][BEM_WING_R] and shape[k][BEM_WING_L]. Replaces any names
 * given before; copies them. BEM_ERR_RANGE for a name given twice or a
 * shape the engine does not have. */
bem_status bem_engine_name_shapes(bem_engine *e, size_t n, const char *const *names,
                                  const int (*shape)[2], bem_error *err);
/* The shapes that name selects into shape[2], or {0, 0} (the default) for a
 * name not given; 0 when it selects nothing: not given, and no default. */
int bem_engine_select(const bem_engine *e, const char *name, int shape[2]);
void bem_engine_free(bem_engine *e); /* accepts NULL */
const bem_options *bem_engine_options(const bem_engine *e);

/* Evaluate the regressors of these hidden effects (effects.h) in every later
 * bem_engine_sums and bem_engine_sums_batch, inside the element loop; n = 0
 * switches them off. The sums without effects are bitwise those of an engine
 * that never had any. BEM_ERR_RANGE for an unknown or repeated id, or n out
 * of 0..BEM_MAX_EFFECTS. */
bem_status bem_engine_set_effects(bem_engine *e, const bem_effect_id *ids, int n, bem_error *err);
/* The same for any terms (terms.h): catalogue effects and user expressions,
 * at most BEM_MAX_EXTRA. The engine keeps shallow copies: the terms' compiled
 * expressions must outlive their use by the engine. */
bem_status bem_engine_set_terms(bem_engine *e, const bem_term *terms, int n, bem_error *err);

/* Sums and measured force of one wingbeat. BEM_ERR_NUMERIC if anything is not finite. */
bem_status bem_engine_sums(bem_engine *e, const bem_wingbeat *wb, bem_sums *out, bem_error *err);
/* bem_engine_sums that also keeps what of wb's sweep does not depend on its
 * body translation (at every step the sampled kinematics, the body's
 * rotation, the wing steps and the pitch; the terms' wingbeat layer) for ... */
bem_status bem_engine_sums_keep(bem_engine *e, const bem_wingbeat *wb, bem_sums *out,
                                bem_error *err);
/* ... bem_engine_sums of a wingbeat whose series are those of the last kept
 * one but for the body translation's (X, Y, Z; as a solver that moves the
 * body sees them): only those sampled again, bitwise bem_engine_sums.
 * BEM_ERR_RANGE before any bem_engine_sums_keep, or after the terms changed. */
bem_status bem_engine_sums_moved(bem_engine *e, const bem_wingbeat *wb, bem_sums *out,
                                 bem_error *err);

/* The regressors of any number n of terms (terms.h) on wb, both wings
 * summed, into cols (n x 3, lab, mN per unit strength): bitwise what
 * bem_engine_sums gives as extra[q][0] + extra[q][1] on an engine with the
 * terms set, but in one pass over the steps and elements for all n, so that
 * the kinematics and the flow are formed once however many there are (the
 * members of diagnose's shape families). The engine's own terms are not
 * evaluated. scratch: BEM_COLUMNS_SCRATCH(n) doubles. BEM_ERR_NUMERIC if
 * anything is not finite. */
#define BEM_COLUMNS_SCRATCH(n) ((size_t)(n) * 18)
bem_status bem_engine_columns(bem_engine *e, const bem_wingbeat *wb, const bem_term *terms, int n,
                              double *scratch, double *cols, bem_error *err);
/* The same of wb into cols and of its frozen-translation copy (its
 * instruments, as the loader forms them) into cols_iv, in one pass with the
 * fast kernel; scratch: 2 BEM_COLUMNS_SCRATCH(n) doubles. On an error
 * *which says whose: 0 wb's, 1 the copy's. */
bem_status bem_engine_columns_iv(bem_engine *e, const bem_wingbeat *wb, const bem_term *terms,
                                 int n, double *scratch, double *cols, double *cols_iv, int *which,
                                 bem_error *err);

/* out[i] = the sums of wb[i], i < n, on the engine's options.threads threads
 * (the engine starts them, and one helper engine per thread, on first use and
 * keeps them until bem_engine_free). Each wingbeat is evaluated whole by one
 * engine with the code of bem_engine_sums, so out is bitwise the same for any
 * thread count. On failure the status and message are those of the first
 * failing wingbeat in input order, whose index goes to *failed (may be NULL);
 * the other entries of out are unspecified. */
bem_status bem_engine_sums_batch(bem_engine *e, size_t n, const bem_wingbeat *wb, bem_sums *out,
                                 size_t *failed, bem_error *err);

/* bem_engine_sums_batch of the frozen-translation copies of wb
 * (bem_wingbeat_frozen): the instrument sums of the corrected fit
 * (docs/statistics.md §2), bitwise the same for any thread count. */
bem_status bem_engine_sums_frozen_batch(bem_engine *e, size_t n, const bem_wingbeat *wb,
                                        bem_sums *out, size_t *failed, bem_error *err);

/* bem_engine_sums_batch in two halves, to overlap the evaluation with other
 * work of the calling thread, such as reading the next batch: _start hands
 * the wingbeats to the engine's other threads and returns at once (an error
 * only if the threads cannot be started, and then no _finish); _finish lends
 * the calling thread to what is left, waits for the rest and returns as
 * bem_engine_sums_batch.
 * In between, wb and out must be left alone and e not used otherwise. With
 * one thread, all the work happens in _finish. */
bem_status bem_engine_sums_start(bem_engine *e, size_t n, const bem_wingbeat *wb, bem_sums *out,
                                 bem_error *err);
bem_status bem_engine_sums_finish(bem_engine *e, size_t *failed, bem_error *err);

/* The sums of wb[i] into out[i] and, at once, those of its frozen-
 * translation copy (the instruments) into iv[i]: bitwise what
 * bem_engine_sums_batch and bem_engine_sums_frozen_batch give, for any
 * thread count, at about 1.3 times the cost of one of them with the fast
 * kernel and no terms (the copy differs only in the body translation, so
 * the rest of each step is shared; its flows and sums are the rest). A
 * failure is numbered in the interleaved order (2 i: wb[i]'s sums, 2 i + 1:
 * its instruments); the first in that order is reported. _start/_finish
 * split it as bem_engine_sums_start/_finish. */
bem_status bem_engine_sums_iv_batch(bem_engine *e, size_t n, const bem_wingbeat *wb,
                                    bem_sums *out, bem_sums *iv, size_t *failed, bem_error *err);
bem_status bem_engine_sums_iv_start(bem_engine *e, size_t n, const bem_wingbeat *wb,
                                    bem_sums *out, bem_sums *iv, bem_error *err);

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
 * of both wings weighted by |L + D| (mN), in 1-degree bins [k, k+1); and
 * unweighted, how often the wing meets each angle (element-steps: equal
 * span strips at equal time steps). */
#define BEM_ALPHA_BINS 90
typedef struct {
    double weight[BEM_ALPHA_BINS];
    double total;
    double steps[BEM_ALPHA_BINS];
    double n_steps;
} bem_alpha_hist;

/* Force history at the engine's n_t steps, coefficients c_pa and c_d0.
 * body_axes != 0 resolves each step with the instantaneous R_b(t)^T, else
 * lab axes. steps must hold n_t entries; hist may be NULL. */
bem_status bem_engine_history(bem_engine *e, const bem_wingbeat *wb, double c_pa, double c_d0,
                              int body_axes, bem_history_step *steps, bem_alpha_hist *hist,
                              bem_error *err);

/* Wingbeats an analysis hands bem_engine_history_batch at a time: work
 * for every thread, 2.6 MB of steps at 100 steps. */
#define BEM_HISTORY_BATCH 128

/* bem_engine_history of wb[i], i < n, into steps + i n_t and hist[i] (hist
 * may be NULL), on the engine's threads, as bem_engine_sums_batch: each
 * wingbeat whole by one engine, so bitwise the same for any thread count;
 * a failure is the first in input order, its index in *failed. */
bem_status bem_engine_history_batch(bem_engine *e, size_t n, const bem_wingbeat *wb, double c_pa,
                                   double c_d0, int body_axes, bem_history_step *steps,
                                   bem_alpha_hist *hist, size_t *failed, bem_error *err);

/* One blade element at one instant (MODEL.md §4, §6), lab axes: the terms
 * that the stroke averages sum, for spanwise distributions. */
typedef struct {
    double r, c, dr;            /* span position of the centre, chord, width; m */
    double e_c[3], n[3];        /* chord axis and normal */
    double w_c, w_n;            /* relative air velocity w = -v(f_q) along e_c and n, m/s */
    double pa[3], d0[3], am[3]; /* sigma_Pa, sigma_D0, sigma_A, mN */
} bem_element;

/* The n_e elements of each wing, out[side n_e + j], at the instant whose
 * kinematics are k (bem_kin_eval at any phase, bem_kin_step on the grid),
 * evaluated by the engine's kernel. */
bem_status bem_engine_span(bem_engine *e, const bem_wingbeat *wb, const bem_kin *k,
                           bem_element *out, bem_error *err);

/* One blade element as the chord scan needs it. The point at chord fraction
 * f moves with the element, so its velocity is affine in f (MODEL.md §4-§5):
 * the relative flow there is w_c along e_c and w_n + f dw_n along n. w_c does
 * not depend on f, as the velocity changes along the chord by a rotation of
 * e_c, which is normal to e_c. All the elements of a wing have e_c and n in
 * the plane normal to its span axis (they differ only by the pitch about it,
 * MODEL.md §2): in a basis (u1, u2) of that plane, e_c = (c, -s) and
 * n = (s, c). */
typedef struct {
    double q;        /* 1/2 rho c dr in mN s^2 m^-2: sigma_Pa = q U w_n n, sigma_D0 = q U u */
    double w_c;      /* relative air velocity along e_c, m/s */
    double w_n;      /* ... along n at the leading edge (f = 0), m/s */
    double dw_n;     /* the change of w_n from the leading to the trailing edge (f = 1) */
    double c, s;     /* the element's axes in the basis of its wing */
} bem_chord_element;

/* What a chord sweep hands on at each time step: the elements of both
 * wings, el[side n_e + j], and each wing's basis as lab unit vectors
 * basis[side][0] and basis[side][1]. Both stay valid only during the call. */
typedef void (*bem_chord_visit_fn)(void *ctx, const double basis[2][2][3],
                                   const bem_chord_element *el);

/* Walks the time steps of wb as bem_engine_sums does, calling visit at each
 * with the elements, so that one evaluation of the kinematics serves any
 * number of chord points. out receives what does not depend on the chord
 * point, F_meas, Sigma_A and the mean attitude; its Sigma_Pa and Sigma_D0
 * are zero, and terms set on e are evaluated at the leading edge. BEM_ERR_NUMERIC if out is not finite; the elements are handed
 * on unchecked (a visitor's sums of them are not finite either if any of
 * them is not). */
bem_status bem_engine_chord_sweep(bem_engine *e, const bem_wingbeat *wb, bem_chord_visit_fn visit,
                                  void *ctx, bem_sums *out, bem_error *err);

/* Body-axis resolution of a stroke-averaged lab vector: R_b(mean attitude)^T f
 * (MODEL.md §7), attitude in degrees (yaw, pitch, roll). */
void bem_lab_to_body(const double att_deg[3], const double f_lab[3], double f_body[3]);
/* R_b at that attitude, row-major: body to lab (MODEL.md §1). */
void bem_body_rotation(const double att_deg[3], double r[9]);

#ifdef __cplusplus
}
#endif
#endif
