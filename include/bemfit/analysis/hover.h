/*
 * One wingbeat in detail: time histories with uncertainty bands (the
 * paper's fig. 10) and spanwise force distributions (fig. 11). Forces mN,
 * angles deg.
 */
#ifndef BEMFIT_ANALYSIS_HOVER_H
#define BEMFIT_ANALYSIS_HOVER_H

#include "bemfit/engine/blade.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { BEM_PART_LIFT, BEM_PART_DRAG, BEM_PART_AM, BEM_PART_TOTAL, BEM_NPART };
enum { BEM_COMP_XB, BEM_COMP_YB, BEM_COMP_ZB, BEM_COMP_VERT, BEM_NCOMP };

typedef struct {
    double s, t;                    /* phase, time (s) */
    double f[BEM_NPART][BEM_NCOMP]; /* both wings; body axes at the instantaneous
                                     * attitude, and lab Z (vertical) */
    double sd[BEM_NPART][BEM_NCOMP];/* sqrt(g^T Cov g): forces are linear in C_Pa, C_D0 */
    double wing[2][BEM_NPART][3];   /* each wing alone (R, L), body axes x_b, y_b, z_b */
    double wing_sd[2][BEM_NPART][3];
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

/* One wingbeat's distribution (bem_engine_history's hist) added into to. */
void bem_alpha_hist_add(bem_alpha_hist *to, const bem_alpha_hist *one);

/* The |L + D|-weighted distribution of the angle of attack over n
 * wingbeats (the paper's fig. 12b pools all wingbeats): each wingbeat's
 * element-steps at c_pa, c_d0 added into out, every wingbeat N_t steps, in
 * wingbeat order (bitwise the same on any number of the engine's threads). */
bem_status bem_alpha_hist_set(bem_engine *e, size_t n, const bem_wingbeat *wb, double c_pa,
                              double c_d0, bem_alpha_hist *out, bem_error *err);

/* Share of hist's weight below 45 deg and its modal 1-degree bin. */
void bem_alpha_hist_summary(const bem_alpha_hist *hist, double *below45, int *mode);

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

/* Frames of the spanwise animation (videos S2-S3): every 2 % of the wingbeat. */
#define BEM_HOVER_FRAMES 50

/* What bem_hover_detail_run computes beyond the history. */
enum { BEM_HOVER_SPAN = 1, BEM_HOVER_ANIMATION = 2 };

/* One wingbeat in detail, as hover, polar and the report show it. */
typedef struct {
    int n_t, n_e;                  /* the engine's steps and elements */
    bem_hover_step *steps;         /* n_t: the history with its band (bem_hover_run) */
    bem_hover_summary sum;
    double phase[4];               /* bem_stroke_phases */
    bem_span_point *span;          /* BEM_HOVER_SPAN: the right wing at phase[k] from
                                    * span + k n_e, 4 x n_e; else NULL */
    bem_span_point *anim;          /* BEM_HOVER_ANIMATION: the right wing at anim_phase[f]
                                    * from anim + f n_e, BEM_HOVER_FRAMES x n_e; else NULL */
    double anim_phase[BEM_HOVER_FRAMES]; /* f / BEM_HOVER_FRAMES */
} bem_hover_detail;

/* The history of wb on e for c_pa, c_d0 with covariance cov (as
 * bem_hover_run) and, as what asks (BEM_HOVER_SPAN | BEM_HOVER_ANIMATION),
 * the spanwise forces of the right wing (fig. 11). Free out with
 * bem_hover_detail_free whatever the result. */
bem_status bem_hover_detail_run(bem_engine *e, const bem_wingbeat *wb, double c_pa, double c_d0,
                                const double cov[4], int what, bem_hover_detail *out,
                                bem_error *err);
void bem_hover_detail_free(bem_hover_detail *d);

#ifdef __cplusplus
}
#endif
#endif
