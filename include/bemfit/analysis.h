/*
 * The analyses of Walker & Taylor (2021) on a user's data: subsampling by
 * flight sequence, the ablations of their table 1, the chordwise scan of the
 * reference point (fig. 7), discretisation convergence (fig. S2), hover time
 * histories with uncertainty bands (fig. 10), spanwise distributions
 * (fig. 11), polars and force direction (figs 6, 12) and per-wingbeat
 * descriptors for the data figures (figs 3, 4).
 *
 * Ownership: every *_free below releases what the matching function
 * allocated into a caller-provided struct and accepts a zeroed struct.
 * Inputs are const and never kept. Nothing here prints: long runs report
 * through a bem_progress_fn (dataset.h) that may be NULL.
 *
 * Units: forces mN, angles deg, chord positions as fractions of the chord
 * (0 leading edge, 1 trailing edge), MSE mN^2 (MODEL.md §7).
 */
#ifndef BEMFIT_ANALYSIS_H
#define BEMFIT_ANALYSIS_H

#include <stddef.h>
#include <stdint.h>

#include "bemfit/blade.h"
#include "bemfit/dataset.h"
#include "bemfit/fit.h"
#include "bemfit/kinematics.h"
#include "bemfit/model.h"
#include "bemfit/wing.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Wingbeats kept in memory ----------------------------------------
 * The analyses that recompute the blade-element sums under other options
 * (ablations, chord scan) need every wingbeat's kinematics, not just its
 * sums. A set owns deep copies of the rows of a wingbeat table, in file
 * order, so wb[i] belongs to row i of a bem_dataset loaded from the same
 * file. */
typedef struct {
    size_t n;
    bem_wingbeat *wb; /* n; their series view coef */
    double *coef;
    size_t cap, coef_used, coef_cap; /* allocated and used sizes */
} bem_wingbeat_set;

/* Read every row of a wingbeat table (BEM_ERR_FORMAT for a sums table,
 * which carries no kinematics). */
bem_status bem_wingbeat_set_load(const char *path, bem_log_fn warn, void *warn_ctx,
                                 bem_wingbeat_set *set, bem_error *err);
/* The rows of a wingbeat table checked and indexed as bem_dataset_load does
 * them (ds, but with sums NULL: none are computed) and their kinematics
 * (set), in one reading: for analyses that compute their own sums, such as
 * the chord scan. BEM_ERR_FORMAT for a sums table. */
bem_status bem_dataset_load_kinematics(const char *path, bem_log_fn warn, void *warn_ctx,
                                       bem_dataset *ds, bem_wingbeat_set *set, bem_error *err);
/* The built-in standard hovering wingbeat (data/hover.csv), n = 1. */
bem_status bem_wingbeat_set_hover(bem_wingbeat_set *set, bem_error *err);
/* A copy of wb appended to set; 0 when out of memory (set unchanged). */
int bem_wingbeat_set_push(bem_wingbeat_set *set, const bem_wingbeat *wb);
void bem_wingbeat_set_free(bem_wingbeat_set *set);

/* ---- Per-sequence normal equations -----------------------------------
 * For a linear model fitted by least squares, X^T X, X^T y and y^T y of any
 * subset of flight sequences are the sums of the per-sequence blocks, so a
 * refit on a subsample costs O(sequences p^2), not O(rows p). */
typedef struct {
    int p;           /* regressors */
    size_t n_groups; /* flight sequences */
    double *xtx;     /* n_groups blocks of p x p, row-major */
    double *xty;     /* n_groups x p */
    double *yty;     /* n_groups */
    size_t *n_obs;   /* rows (3 per wingbeat) per group */
    int nonneg[BEM_MAX_REG]; /* 1: coefficient constrained >= 0 (MODEL.md §7) */
} bem_normeq;

/* From a regression problem with clusters (pb->cluster required). */
bem_status bem_normeq_build(const bem_fit_problem *pb, bem_normeq *ne, bem_error *err);
/* The regression of MODEL.md §7 on ds for spec: column 0 C_Pa, column 1 C_D0
 * (unless no_drag_offset), C_D0 >= 0, groups = flight sequences. */
bem_status bem_normeq_model(const bem_dataset *ds, const bem_model_spec *spec, bem_normeq *ne,
                            bem_error *err);
void bem_normeq_free(bem_normeq *ne);

typedef struct {
    int p;
    double beta[BEM_MAX_REG];
    int clamped[BEM_MAX_REG]; /* held at 0 by its constraint */
    double rss, mse;          /* mN^2; mse = rss / n_obs */
    size_t n_obs;
} bem_normeq_fit;

/* Solve over the groups listed in `groups` (n_sel of them; NULL for all),
 * with the constraints of ne->nonneg enforced as bem_fit_solve does.
 * BEM_ERR_RANK when the selected X^T X is singular. */
bem_status bem_normeq_solve(const bem_normeq *ne, const size_t *groups, size_t n_sel,
                            bem_normeq_fit *out, bem_error *err);

/* ---- Subsampling by flight sequence (the paper's robustness test) ----- */
#define BEM_SUBSAMPLE_DRAWS 100000
#define BEM_SUBSAMPLE_FRACTION 0.10
#define BEM_SUBSAMPLE_SEED 20210103u
#define BEM_SUBSAMPLE_NPCT 5
/* Percentiles reported for every coefficient: 2.5, 25, 50, 75, 97.5. */
extern const double bem_subsample_pct[BEM_SUBSAMPLE_NPCT];

typedef struct {
    long draws;      /* R >= 1 */
    double fraction; /* of the flight sequences per draw, (0, 1] */
    uint64_t seed;   /* the draws are a function of the seed alone */
} bem_subsample_opts;

void bem_subsample_opts_default(bem_subsample_opts *o);

typedef struct {
    int p;
    long draws;         /* draws solved */
    long singular;      /* draws skipped: X^T X of the subsample singular */
    size_t k;           /* sequences per draw: round(fraction * groups), at least 1 */
    size_t n_groups;
    double mean[BEM_MAX_REG], sd[BEM_MAX_REG]; /* sd with the R - 1 divisor */
    double cov[BEM_MAX_REG * BEM_MAX_REG];     /* row-major, R - 1 divisor */
    double pct[BEM_MAX_REG][BEM_SUBSAMPLE_NPCT];
    double clamped_share[BEM_MAX_REG];         /* share of draws with the coefficient at 0 */
    double mse_mean;                           /* mean in-subsample MSE, mN^2 */
    double *draw;                              /* draws x p coefficients, row-major */
} bem_subsample_result;

/* R draws of k sequences without replacement (partial Fisher-Yates on a
 * private xoshiro256** generator seeded through splitmix64); each draw is
 * refitted from the summed normal equations with C_D0 >= 0 enforced (a
 * negative C_D0 refits without it, MODEL.md §7). BEM_ERR_RANK when no draw
 * could be solved. */
bem_status bem_subsample_run(const bem_normeq *ne, const bem_subsample_opts *o,
                             bem_subsample_result *r, bem_error *err);
void bem_subsample_free(bem_subsample_result *r);

/* ---- Chord scan of the quasi-steady reference point (fig. 7) ---------- */
#define BEM_CHORDSCAN_STEP 0.01
#define BEM_CHORDSCAN_TOL 0.001 /* the optimum is located to 0.1 % of the chord */

typedef struct {
    double f;                   /* chord fraction of the reference point */
    double c_pa, c_d0, mse;     /* two coefficients, unconstrained (C_D0 may be < 0) */
    double c_pa_c, c_d0_c, mse_c; /* under C_D0 >= 0 (MODEL.md §7) */
    int constrained;            /* the constraint is active: c_d0_c = 0 */
    double c_pa_1, mse_1;       /* no drag offset: C_Pa alone */
} bem_chord_point;

typedef struct {
    size_t n;
    bem_chord_point *pt;    /* the scan grid, 0 to 1 */
    bem_chord_point opt;    /* minimum of mse_c, the paper's "optimised under C_D0 >= 0" */
    bem_chord_point opt_free; /* minimum of mse */
    bem_chord_point opt_1;  /* minimum of mse_1 */
    double step;
    double tol;             /* the optima are located to this: BEM_CHORDSCAN_TOL, or step */
    size_t n_obs;           /* 3N */
} bem_chordscan_result;

/* Scan wingbeats wb[0..n) on options base with the reference point
 * f = 0, step, 2 step, ..., 1; with refine_optima, then locate each optimum
 * on the grid of BEM_CHORDSCAN_TOL spacing (a second pass over the
 * kinematics), else the optima are the best points of the scan. The
 * velocity of a chord point is affine in its chord fraction (MODEL.md
 * §4-§5), so one evaluation of the kinematics per pass gives the flow at
 * every f exactly (bem_engine_chord_sweep); the sums at each f agree with
 * bem_engine_sums at that f to rounding, and F_meas and Sigma_A, which do
 * not depend on f, come from the same pass. Runs on base->threads threads;
 * results do not depend on the thread count. progress (may be NULL)
 * receives the wingbeats done, counting the scan and the first refining
 * pass (0 to 2 n; to n without refining). */
bem_status bem_chordscan_run(size_t n, const bem_wingbeat *wb, const bem_options *base,
                             const bem_wing_shape *shape, double step, int refine_optima,
                             bem_progress_fn progress, void *progress_ctx,
                             bem_chordscan_result *r, bem_error *err);
void bem_chordscan_free(bem_chordscan_result *r);

/* ---- Ablations (table 1) ----------------------------------------------- */
typedef enum {
    BEM_ABL_FULL,
    BEM_ABL_NO_D0,        /* no drag offset */
    BEM_ABL_NO_D0_AM,     /* no drag offset or added mass */
    BEM_ABL_FLAT_PLATE,   /* MODEL.md §2 */
    BEM_ABL_NO_BODY,      /* MODEL.md §5 */
    BEM_ABL_CHORD_OPT,    /* reference point optimised under C_D0 >= 0 */
    BEM_ABL_COUNT
} bem_ablation;

const char *bem_ablation_name(bem_ablation a); /* "full model", ... */

typedef struct {
    bem_ablation kind;
    int available;        /* 0: needs kinematics and the input is a sums table */
    double f_q;           /* reference point */
    int n_param;
    double c_pa, c_d0;    /* c_d0 = 0 when dropped or held at its bound */
    double sd_pa, sd_d0;  /* subsample s.d. (NAN where not estimated) */
    int c_d0_constrained;
    double mse, mse_change_pct; /* change from the full model, % */
    double r2[3];         /* body axes */
} bem_ablation_row;

typedef struct {
    bem_options base;        /* options ds was computed with */
    const bem_wing_shape *shape;
    bem_subsample_opts sub;
    double chord_opt;        /* optimum from a chord scan already run, or NAN to run one */
} bem_ablation_opts;

/* The six rows of table 1. wb (may be NULL: rows that need kinematics are
 * marked unavailable) holds the kinematics of the rows of ds. progress gets
 * the wingbeats recomputed so far. */
bem_status bem_ablation_run(const bem_dataset *ds, const bem_wingbeat *wb,
                            const bem_ablation_opts *o, bem_progress_fn progress,
                            void *progress_ctx, bem_ablation_row rows[BEM_ABL_COUNT],
                            bem_error *err);

/* ---- Discretisation (fig. S2) ------------------------------------------ */
typedef struct {
    int n;             /* elements or steps */
    double mean_abs_f; /* time mean of |L + D + A| of both wings, mN (MODEL.md §8) */
    double change_pct; /* from the default resolution (20 elements, 100 steps) */
} bem_conv_point;

/* mean |F| of wb at each of elements[0..n_el) (steps at base->n_t) and each
 * of steps[0..n_st) (elements at base->n_e), coefficients c_pa, c_d0. */
bem_status bem_convergence_run(const bem_wingbeat *wb, const bem_wing_shape *shape,
                               const bem_options *base, double c_pa, double c_d0,
                               const int *elements, size_t n_el, const int *steps, size_t n_st,
                               bem_conv_point *out_el, bem_conv_point *out_st, bem_error *err);

/* ---- Hover time histories with uncertainty (fig. 10) ------------------- */
enum { BEM_PART_LIFT, BEM_PART_DRAG, BEM_PART_AM, BEM_PART_TOTAL, BEM_NPART };
enum { BEM_COMP_XB, BEM_COMP_YB, BEM_COMP_ZB, BEM_COMP_VERT, BEM_NCOMP };

typedef struct {
    double s, t;                    /* phase, time (s) */
    double f[BEM_NPART][BEM_NCOMP]; /* both wings; body axes at the instantaneous
                                     * attitude, and lab Z (vertical) */
    double sd[BEM_NPART][BEM_NCOMP];/* sqrt(g^T Cov g): forces are linear in C_Pa, C_D0 */
    double alpha_mid[2];            /* mid-span angle of attack, R and L */
} bem_hover_step;

typedef struct {
    double weight;                /* m g0, mN */
    double vert[BEM_NPART];       /* stroke means of the vertical force */
    double share[3];              /* lift, drag, added mass shares of the mean vertical force */
    double mean_abs_f;            /* time mean of |L + D + A| */
    double below45;               /* share of |L + D| at alpha < 45 deg */
    int mode_alpha;               /* bin [mode, mode + 1) deg with the most |L + D| */
    bem_alpha_hist hist;
} bem_hover_summary;

/* History of wb on engine e (its n_t steps) for c_pa, c_d0 with covariance
 * cov (2 x 2 row-major, C_Pa then C_D0; NULL for no band). steps: n_t. */
bem_status bem_hover_run(bem_engine *e, const bem_wingbeat *wb, double c_pa, double c_d0,
                         const double cov[4], bem_hover_step *steps, bem_hover_summary *sum,
                         bem_error *err);

/* Phases of fig. 11: start and middle of the downstroke and of the upstroke.
 * The downstroke starts at s = 0 (MODEL.md §3); the upstroke starts where
 * the right wing's stroke angle phi is largest (the tip most anterior). */
void bem_stroke_phases(const bem_wingbeat *wb, double s[4]);

/* Force per unit span of one element, body axes at the instant, mN/mm. */
typedef struct {
    double r_hat;                   /* element centre r/R */
    double alpha;                   /* deg */
    double speed;                   /* U, m/s */
    double f[BEM_NPART][3];         /* lift, drag, added mass, total */
} bem_span_point;

/* Elements of wing `side` of wb at phase s; out: the engine's n_e entries. */
bem_status bem_span_run(bem_engine *e, const bem_wingbeat *wb, double s, bem_side side,
                        double c_pa, double c_d0, bem_span_point *out, bem_error *err);

/* ---- Polars and force direction (figs 6, 12a; paper eqs 4.1-4.2) -------
 * Per unit 1/2 rho U^2 c dr, from MODEL.md §6: the pressure term is
 * C_Pa sin(alpha) along the normal, the drag offset C_D0 along the flow, so
 *   C_L = C_Pa sin a cos a = (C_Pa/2) sin 2a,
 *   C_D = C_Pa sin^2 a + C_D0 = (C_Pa/2 + C_D0) - (C_Pa/2) cos 2a,
 * and the resultant makes gamma = atan2((C_Pa + C_D0) sin a, C_D0 cos a)
 * with the chord (90 deg for C_D0 = 0: pure pressure force). */
typedef struct {
    double alpha;          /* deg */
    double c_l, c_d;
    double c_l_sd, c_d_sd; /* from cov (0 without) */
    double gamma;          /* deg */
} bem_polar_point;

/* n >= 2 points from alpha 0 to 90 deg; cov as for bem_hover_run or NULL. */
void bem_polar(double c_pa, double c_d0, const double cov[4], size_t n, bem_polar_point *out);

/* ---- Per-wingbeat descriptors (figs 3, 4) ------------------------------- */
typedef struct {
    double freq;            /* wingbeat frequency 1/T, Hz */
    double amplitude[2];    /* stroke amplitude max phi - min phi, R and L, deg */
    double acc_body[3];     /* mean body acceleration over the N_t steps, body axes
                             * at the mean attitude, m s^-2 (gravity not included) */
    double speed;           /* mean body speed |dX_b/dt|, m/s */
} bem_wingbeat_stats;

void bem_wingbeat_describe(const bem_wingbeat *wb, int n_t, bem_wingbeat_stats *out);

#ifdef __cplusplus
}
#endif
#endif
