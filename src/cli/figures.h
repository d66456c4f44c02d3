/*
 * The figures of the analysis commands and the report, each built from the
 * library's results with the shared plot module. Every builder returns a
 * new bem_plot (NULL when out of memory; the caller frees it, or hands it to
 * cli_write_figure) whose id names its files: ID.svg and ID.csv.
 */
#ifndef BEMFIT_CLI_FIGURES_H
#define BEMFIT_CLI_FIGURES_H

#include "study.h"
#include "bemfit/analysis/ablate.h"
#include "bemfit/analysis/chordscan.h"
#include "bemfit/analysis/convergence.h"
#include "bemfit/analysis/describe.h"
#include "bemfit/analysis/hover.h"
#include "bemfit/analysis/polar.h"

/* Figure ids, as they appear in file names and in the report's DOM. */
#define FIG_FORCES "forces"           /* fig. 3 */
#define FIG_INDIVIDUALS "individuals" /* fig. 4 */
#define FIG_FIT "fit"                 /* fig. 8 */
#define FIG_SEQUENCE "sequence"       /* fig. 9 */
#define FIG_SUBSAMPLE "subsample"
#define FIG_ABLATION "ablation"       /* table 1 */
#define FIG_CHORDSCAN "chordscan"     /* fig. 7 */
#define FIG_CONVERGENCE "convergence" /* fig. S2 */
#define FIG_HOVER "hover"             /* fig. 10 */
#define FIG_SPAN "span"               /* fig. 11 */
#define FIG_SPAN_ARROWS "span-arrows" /* fig. 11, as arrows */
#define FIG_POLAR "polar"             /* fig. 6 */
#define FIG_DIRECTION "direction"     /* fig. 12 */
#define FIG_KINEMATICS "kinematics"   /* fig. 5 */
#define FIG_ALPHA "alpha"             /* fig. 6b */
#define FIG_TIP_SEPARATION "tip-separation" /* fig. 13 */
#define FIG_ABLATION_DRAWS "ablation-draws" /* fig. S3 */
#define FIG_SPAN_ANIMATION "span-animation" /* fig. 11 animated, videos S2-S3 */

/* Measured force (and, with kinematics, body acceleration) per body axis. */
bem_plot *fig_forces(const cli_study *s);
/* Wingbeat frequency and stroke amplitude, all wingbeats and per
 * individual (mean and 5-95 % range); needs kinematics (NULL without).
 * hover (may be NULL): the wingbeat marked as a reference line. */
bem_plot *fig_individuals(const cli_study *s, const bem_wingbeat *hover);
/* Fitted against measured force, 2-D histograms per body axis. */
bem_plot *fig_fit(const bem_dataset *ds, const bem_fit *m);
/* Measured and fitted force over one flight sequence; seq NULL: the
 * longest. *chosen receives the sequence's index. */
bem_plot *fig_sequence(const cli_study *s, const bem_fit *m, const char *seq,
                       size_t *chosen);
bem_plot *fig_subsample(const bem_subsample_result *r, const bem_fit *m);
bem_plot *fig_ablation(const bem_ablation_row rows[BEM_ABL_COUNT]);
bem_plot *fig_chordscan(const bem_chordscan_result *r);
bem_plot *fig_convergence(const bem_conv_point *el, size_t n_el, const bem_conv_point *st,
                          size_t n_st);
/* s_up: phase of the start of the upstroke (bem_stroke_phases). */
bem_plot *fig_hover(const bem_hover_step *st, int n_t, double period, double s_up);
bem_plot *fig_span(const bem_span_point *const sp[4], int n_e, const double phase[4]);
/* The same forces as arrows at their elements in the body's transverse
 * plane (y_b sideways, -z_b up), one scale in both directions. */
bem_plot *fig_span_arrows(const bem_span_point *const sp[4], int n_e, const double phase[4]);
/* pt0 (may be NULL): the polar of the model refitted without C_D0. */
bem_plot *fig_polar(const bem_polar_point *p, const bem_polar_point *pt0, size_t n);
/* all (may be NULL): the distribution over all wingbeats, drawn as bars
 * with the hovering wingbeat's as a line over them. */
bem_plot *fig_direction(const bem_polar_point *p, size_t n, const bem_hover_summary *sum,
                        const bem_alpha_hist *all);

/* The density of the right wing's phi, theta, omega_0 and alpha against
 * the phase over all wingbeats, with the hovering wingbeat over it. */
bem_plot *fig_kinematics(const bem_kin_density *d);

/* How often the wing meets each angle of attack (element-steps of both
 * wings), over all wingbeats (may be NULL) and for the hovering wingbeat,
 * per degree and cumulated. */
bem_plot *fig_alpha(const bem_alpha_hist *all, const bem_alpha_hist *hover);
/* The median angle (deg, linear within its bin) and the share below 45 deg
 * of a's element-steps (NAN for none), as fig_alpha notes them. */
void fig_alpha_steps_summary(const bem_alpha_hist *a, double *median, double *below45);
/* The subsample distributions of C_Pa and C_D0 of every available row;
 * NULL when no row kept its draws (or out of memory). */
bem_plot *fig_ablation_draws(const bem_ablation_row rows[BEM_ABL_COUNT]);
/* Histograms of the tip separation at both reversals, and the -z_b force
 * (measured, and the residual of m) against stroke amplitude and the
 * separations, each with its least-squares line and R^2. cov: ds->n rows
 * of BEM_NCOV covariates (analysis/covariates.h). */
bem_plot *fig_tip_separation(const bem_dataset *ds, const bem_fit *m, const double *cov);
/* The arrows of fig_span_arrows at `frames` phases (sp: frames x n_e,
 * phase[frames]) as an SVG animation of 0.1 s a frame, beside the right wing's total force
 * of the history st (n_t steps, period s) with the instant marked. */
bem_plot *fig_span_animation(const bem_span_point *sp, int frames, int n_e, const double *phase,
                             const bem_hover_step *st, int n_t, double period);

/* The covariates of every wingbeat of s (ds.n rows of BEM_NCOV, malloc'd)
 * at c_pa, c_d0; NULL with err set on failure. */
double *fig_covariates(const cli_study *s, double c_pa, double c_d0, bem_error *err);

/* Index of the longest flight sequence of ds (first of equals). */
size_t fig_longest_sequence(const bem_dataset *ds);

#endif
