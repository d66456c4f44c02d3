/*
 * The engine's insides, shared by its modules (src/engine), not public:
 * engine.c (the object), kernel_fast.c and kernel_reference.c (the flow at
 * the elements), sums.c, chord_sweep.c, batch.c, history.c, span.c.
 */
#ifndef BEMFIT_ENGINE_INTERNAL_H
#define BEMFIT_ENGINE_INTERNAL_H

#include <math.h>
#include <stddef.h>

#include "bemfit/core/constants.h"
#include "bemfit/core/parallel.h"
#include "bemfit/core/simd.h"
#include "bemfit/engine/blade.h"
#include "bemfit/kin/kinematics.h"

#define MN 1e3 /* N to mN */

/* Elements are evaluated CHUNK at a time, so the per-step scratch stays in
 * the first-level cache and its size does not grow with n_e. */
#define CHUNK 256
/* The fast kernel evaluates cos and sin of the local pitch exactly at every
 * PITCH_ANCHOR-th element and by an angle-addition recurrence in between,
 * four interleaved chains of at most 8 steps. Each step adds about one
 * rounding error, so the cosines and sines stay within ~10 ulp (~1e-15) of
 * the exact ones. CHUNK is a multiple of PITCH_ANCHOR, so anchors do not
 * depend on the chunking. */
#define PITCH_ANCHOR 32

/* The coefficients and outputs of a bem_engine_history_batch. */
typedef struct {
    double c_pa, c_d0;
    int body_axes;
    bem_history_step *steps; /* n_t per wingbeat */
    bem_alpha_hist *hist;    /* one per wingbeat, or NULL */
} history_batch;

typedef struct {
    bem_engine *eng;
    size_t failed;  /* lowest failing wingbeat seen by this thread, or SIZE_MAX */
    bem_error err;  /* its message */
    bem_error tmp;
} batch_slot;

/* A name that selects each side's wing shape (bem_engine_name_shapes). */
typedef struct {
    char *name;
    int shape[2];
} bem_eng_name;

/* The body at one time step as the fast kernel needs it: R_b, and the
 * angular velocity, its rate and the centroid's velocity and acceleration in
 * body axes (all zero under the no-body-motion ablation, MODEL.md §5). */
typedef struct {
    double r[9];
    double om[3], dom[3];
    double vel[3], acc[3];
} body_step;

/* The hinge's velocity and acceleration in the pitch frame, x and z rows
 * (fast kernel, step_prepare): the only part of a wing step that the body
 * translation enters. */
typedef struct {
    double vx0, vz0, ax0, az0;
} wing_hinge;

typedef struct {
    bem_side side;
    bem_wing_state w;   /* reference kernel: all of it; fast kernel: the pitch only */
    double frame[9];
    /* fast kernel: see step_prepare */
    double b[9];                         /* B = Rz(-phi) Rx(-theta) */
    wing_hinge h;
    double vxr, vzr, rate;               /* span velocity terms, pitch-axis rate */
    double axr, azr;                     /* the same for the acceleration */
    double hxx, hxz, hzx;                /* H_xx - H_zz, H_xz, H_zx */
    double alpha[5], beta[5]; /* twist recurrence, q = 1..4: 1 - cos(q delta), sin(q delta) */
    const double *anchor_cs, *anchor_sn; /* the first chunk's, from the engine's block, or NULL */
} wing_step;

struct bem_engine {
    bem_options opt;
    bem_sampler *sampler;
    size_t n;        /* elements per wing */
    double *mem;     /* every array below, in one allocation */
    double *r_hat;   /* element centres (i + 1/2) / n_e */
    double *rh;      /* span coordinate of the local pitch: r_hat, or 1/2 for the flat plate */
    double *r;       /* span position r_i of the current wingbeat */
    /* The wing shapes, each discretised once at the element centres (MODEL.md
     * §4): shape k's chord / R and leading-edge offset / R are
     * shape_c[k n + i] and shape_xle[k n + i]; k = 0 is the default shape,
     * absent when !shape_ok[0]. */
    size_t n_shapes;
    double *shape_c, *shape_xle, *shape_mean; /* shape_mean: mean chord / R */
    unsigned char *shape_ok;
    size_t n_names;  /* names selecting shapes (bem_engine_name_shapes), sorted */
    bem_eng_name *names;
    /* The current wingbeat's per-element constants of each side (SI units),
     * in side_mem[side]; the left side reuses the right's when both wings
     * have the same shape. */
    double *side_mem[2];
    int wb_shape[2];          /* the shapes of the current wingbeat */
    /* per element, of the side being evaluated (bem_eng_side) */
    const double *c_hat;   /* chord / R at the centres */
    const double *xle_hat; /* leading-edge offset / R at the centres */
    double *xq, *xa; /* chordwise offset x_LE - f c of the points at f_q and f_a */
    double *x0, *x1; /* the same at the leading and trailing edge (chord scan) */
    double *kq;      /* 1/2 rho c dr: sigma_Pa = kq U w_n n, sigma_D0 = kq U u */
    double *ka;      /* -(pi/4) rho c^2 dr: sigma_A = ka (a.n) n */
    /* per element of the current chunk, step and wing */
    double *cs, *sn;              /* cos and sin of the local pitch */
    /* cos and sin of each wing's pitch at the anchors of the first chunk,
     * for the steps of the block being swept (bem_eng_kin_step):
     * anchor_cs[t][side][a], anchor_sn likewise */
    double anchor_cs[BEM_SAMPLER_BLOCK][2][CHUNK / PITCH_ANCHOR];
    double anchor_sn[BEM_SAMPLER_BLOCK][2][CHUNK / PITCH_ANCHOR];
    double *wc, *wn, *an;         /* w.e_c, w.n (m/s) and a(f_a).n (m/s^2) */
    double *wc2, *wn2, *an2;      /* the same of the frozen-translation copy (sums.c) */
    /* the frozen-translation copy of the current wingbeat (bem_eng_sums_pair) */
    bem_wingbeat frozen;
    double *frozen_coef;
    size_t frozen_cap;
    double *ec_ref[3], *n_ref[3]; /* reference kernel: e_c and n, lab */
    double pitch_step;            /* r_hat spacing of the pitch: 1/n_e, 0 for the flat plate */
    bem_chord_element *chord;     /* 2 n_e: the elements a chord sweep hands its visitor */
    /* bem_engine_sums_batch, started on first use */
    bem_workers *workers;
    batch_slot *slots;            /* one per thread; slot 0 is this engine */
    const bem_wingbeat *batch_wb; /* the batch in progress */
    bem_sums *batch_out;
    bem_sums *batch_iv;           /* with the instruments (bem_engine_sums_iv_start), or NULL */
    const history_batch *batch_history; /* histories instead of sums, or NULL */
    /* bem_engine_sums_keep's wingbeat, for bem_engine_sums_moved: at each
     * step its sampled kinematics, body, wing steps and pitch; its terms'
     * wingbeat layer; kept_n its steps, 0 before the first */
    bem_kin *kept;
    body_step *kept_bs;
    bem_body_state *kept_b;
    wing_step (*kept_ws)[2];
    double *kept_pitch;  /* fast kernel: n_t x 2 sides x (cos, sin) x n_e */
    bem_element_state kept_layer;
    int kept_n;
    /* extra regressors (terms.h), evaluated when n_effects > 0 */
    int n_effects;
    int element_effects;          /* some of them are per element (the rest per wingbeat) */
    bem_term terms[BEM_MAX_EXTRA];/* shallow copies: user expressions stay the caller's */
};

/* An engine with its arrays allocated, room for n_shapes shapes (none set)
 * and the element centres set. */
bem_engine *bem_eng_alloc(const bem_options *o, size_t n_shapes);
/* Per-element constants of one wingbeat, both sides (engine.c); the mean
 * chord / R of its wings (the average of the two sides') to *mean_chord.
 * BEM_ERR_RANGE when a side's shape is not in the engine. */
bem_status bem_eng_begin(bem_engine *e, const bem_wingbeat *wb, double *mean_chord,
                         bem_error *err);
/* Point the per-element arrays (c_hat ... ka) at one side's. */
void bem_eng_side(bem_engine *e, bem_side side);
void bem_eng_copy_effects(bem_engine *to, const bem_engine *from);

/* ---- the flow at the elements of one wing at one time step ----
 *
 * Both kernels produce, per element, w_c = w.e_c and w_n = w.n of the
 * relative air velocity w = -v(f_q) and the normal acceleration a(f_a).n
 * (MODEL.md §6 needs nothing else of the kinematics), together with the
 * element's axes e_c and n resolved in a frame whose axes, in lab
 * coordinates, are the columns of `frame`. The force terms are then formed
 * and summed in that frame by code shared by both kernels, and turned into
 * lab axes once per step. */

typedef struct {
    int planar;                 /* e_c = (c, 0, -s), n = (s, 0, c) from the pitch */
    const double *cs, *sn;      /* planar: c and s */
    const double *ec[3], *n[3]; /* otherwise: the axes' components */
    const double *wc, *wn, *an;
} wing_flow;

static inline void flow_axes(const wing_flow *fl, size_t k, double ec[3], double n[3])
{
    if (fl->planar) {
        ec[0] = fl->cs[k], ec[1] = 0.0, ec[2] = -fl->sn[k];
        n[0] = fl->sn[k], n[1] = 0.0, n[2] = fl->cs[k];
        return;
    }
    for (int i = 0; i < 3; i++) {
        ec[i] = fl->ec[i][k];
        n[i] = fl->n[i][k];
    }
}

/* flow_axes for a loop over the chunk that vectorises: the components of
 * n and e_c as arrays. A planar flow's y components are read from zeros (a
 * select of the load would be a masked load from NULL, which the CPU
 * assists slowly), and the z of its e_c is its sine times *ec_z_sign = -1,
 * exactly flow_axes' -s; otherwise the sign is 1. */
static inline void flow_axis_arrays(const wing_flow *fl, const double *n[3], const double *ec[3],
                                    double *ec_z_sign)
{
    static const double zeros[CHUNK];
    const int p = fl->planar;
    n[0] = p ? fl->sn : fl->n[0], n[1] = p ? zeros : fl->n[1], n[2] = p ? fl->cs : fl->n[2];
    ec[0] = p ? fl->cs : fl->ec[0], ec[1] = p ? zeros : fl->ec[1], ec[2] = p ? fl->sn : fl->ec[2];
    *ec_z_sign = p ? -1.0 : 1.0;
}

/* acc[i] += frame x[i] for the three vectors x given in frame components. */
static inline void frame_add(const double frame[9], double x[3][3], double *acc[3])
{
    for (int v = 0; v < 3; v++)
        for (int i = 0; i < 3; i++)
            acc[v][i] += frame[3 * i] * x[v][0] + frame[3 * i + 1] * x[v][1] +
                         frame[3 * i + 2] * x[v][2];
}

static inline int all_finite(const double *x, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(x[i])) return 0;
    return 1;
}

/* kernel_fast.c: a sweep's kinematics at step tau, sampled with the block
 * of steps it starts (bem_kin_step) and, for the fast kernel, the pitch at
 * the block's anchors (e->anchor_cs, anchor_sn). */
const bem_kin *bem_eng_kin_step(bem_engine *e, const bem_wingbeat *wb, int tau,
                                bem_kin blk[BEM_SAMPLER_BLOCK]);
/* The body's part of a step, the wing's part (the full state b is formed
 * only when full: reference kernel, hidden effects), and the flow of
 * elements j0..j0+m-1 at chord offsets xq. tau: the step of k in a sweep by
 * bem_eng_kin_step, or -1 for kinematics from elsewhere. */
void bem_eng_body_prepare(const bem_engine *e, const bem_kin *k, int full, bem_body_state *b,
                          body_step *bs);
void bem_eng_step_prepare(const bem_engine *e, const bem_wingbeat *wb, const bem_kin *k, int tau,
                          const body_step *bs, bem_side side, wing_step *ws);
/* The parts of bs and ws that the body translation enters, again for the
 * translation of k (fast kernel; the rest as prepared): the body's in bs,
 * the hinge of wing step ws into h. */
void bem_eng_body_translation(const bem_engine *e, const bem_kin *k, body_step *bs);
void bem_eng_step_translation(const bem_wingbeat *wb, const body_step *bs, const wing_step *ws,
                              wing_hinge *h);
/* The flow at the reference points f_q of a step ws and of its frozen-
 * translation copy (the same step but for the hinge hf of
 * bem_eng_step_translation), sharing the pitch; each bitwise as
 * bem_eng_flow_fast gives it. */
void bem_eng_flow_fast_pair(bem_engine *e, const wing_step *ws, const wing_hinge *hf, size_t j0,
                            size_t m, wing_flow *fl, wing_flow *flf);
void bem_eng_flow_fast(bem_engine *e, const wing_step *ws, const double *xq, size_t j0, size_t m,
                       wing_flow *fl);
/* The same with the pitch's cosines and sines already in e->cs, e->sn (as
 * bem_eng_flow_fast forms them for this step and chunk). */
void bem_eng_flow_fast_pitched(bem_engine *e, const wing_step *ws, const double *xq, size_t j0,
                               size_t m, wing_flow *fl);
/* d w_n for a change dx of the chord offset at pitch coordinate rh. */
double bem_eng_flow_fast_dwn(const wing_step *ws, double rh, double dx);

/* kernel_reference.c */
void bem_eng_flow_reference(bem_engine *e, const bem_wingbeat *wb, const bem_body_state *b,
                            const wing_step *ws, const double *xq, size_t j0, size_t m,
                            wing_flow *fl);
/* The flow by the engine's kernel. */
void bem_eng_flow_eval(bem_engine *e, const bem_wingbeat *wb, const bem_body_state *b,
                       const wing_step *ws, const double *xq, size_t j0, size_t m, wing_flow *fl);

/* element_sums.c: sigma_Pa, sigma_D0 and sigma_A of elements j0..j0+m-1 of
 * a flow added to x[0..2] (frame axes), each sum in a fixed order; or
 * sigma_A alone (a chord sweep's, whose other terms depend on the chord
 * point). */
void bem_eng_sum_elements(const bem_engine *e, const wing_flow *fl, size_t j0, size_t m,
                          double x[3][3]);
void bem_eng_sum_added_mass(const bem_engine *e, const wing_flow *fl, size_t j0, size_t m,
                            double x[3][3]);

/* kept.c: where a sweep's step comes from. BEM_KIN_SAMPLE: sampled and
 * prepared; BEM_KIN_KEEP: the same, kept in the engine (after
 * bem_eng_keep_alloc); BEM_KIN_MOVED: the kept step with the translation
 * of wb (whose other series are the kept wingbeat's) sampled into it and
 * the parts it enters formed again, bitwise as BEM_KIN_SAMPLE would. The
 * kinematics of step tau; its body (b formed when full); a wing's step;
 * the flow of elements j0..j0+m-1 of that wing at chord offsets xq. */
typedef enum { BEM_KIN_SAMPLE, BEM_KIN_KEEP, BEM_KIN_MOVED } bem_sweep_kin;
bem_status bem_eng_keep_alloc(bem_engine *e, bem_error *err);
const bem_kin *bem_eng_sweep_kin(bem_engine *e, const bem_wingbeat *wb, int tau,
                                 bem_sweep_kin mode, bem_kin blk[BEM_SAMPLER_BLOCK]);
void bem_eng_sweep_body(bem_engine *e, const bem_kin *k, int full, int tau, bem_sweep_kin mode,
                        bem_body_state *b, body_step *bs);
void bem_eng_sweep_wing(bem_engine *e, const bem_wingbeat *wb, const bem_kin *k, int tau,
                        int side, const body_step *bs, bem_sweep_kin mode, wing_step *ws);
void bem_eng_sweep_flow(bem_engine *e, const bem_wingbeat *wb, const bem_body_state *b,
                        const wing_step *ws, const double *xq, int tau, int side, size_t j0,
                        size_t m, bem_sweep_kin mode, wing_flow *fl);

/* sums.c: the stroke averages with the quasi-steady point at f_q; with
 * visit, a chord sweep (chord_sweep.c). */
bem_status bem_eng_sweep(bem_engine *e, const bem_wingbeat *wb,
                         bem_chord_visit_fn visit, void *ctx, bem_sums *out, bem_error *err);
/* The sums of wb into out and those of its frozen-translation copy
 * (bem_wingbeat_frozen) into iv, each bitwise as bem_engine_sums gives it;
 * on failure *which says whose (0: wb's, 1: the copy's). */
bem_status bem_eng_sums_pair(bem_engine *e, const bem_wingbeat *wb, bem_sums *out, bem_sums *iv,
                             int *which, bem_error *err);
/* chord_sweep.c: the elements of one chunk as the visitor sees them. */
void bem_eng_chord_elements(bem_engine *e, const bem_wingbeat *wb, const bem_body_state *b,
                            const wing_step *ws, const double u[2][3], size_t j0, size_t m,
                            wing_flow *fl, bem_chord_element *o);

#endif
