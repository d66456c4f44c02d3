/* What the files of `bemfit report` share (report_page.c, report_run.c,
 * cmd_report.c) and nothing else includes: the page being written and the
 * results of every analysis it shows. */
#ifndef BEMFIT_CLI_REPORT_H
#define BEMFIT_CLI_REPORT_H

#include <stdio.h>

#include "diagnosis.h"
#include "figures.h"
#include "groups.h"
#include "study.h"
#include "bemfit/analysis/ablate.h"
#include "bemfit/analysis/chordscan.h"
#include "bemfit/analysis/convergence.h"
#include "bemfit/analysis/covariates.h"
#include "bemfit/analysis/hover.h"
#include "bemfit/analysis/polar.h"

/* The page being written: index.html in dir, its figures beside it. */
typedef struct {
    const char *cmd;
    const char *dir;
    FILE *fp;
    int fig; /* figures so far */
    int ok;
} report_page;

/* The page's style sheet. */
extern const char report_css[];
/* s with &, <, > and " escaped. */
void esc(FILE *fp, const char *s);
/* Inline p as a numbered figure with its caption (trusted HTML), and write
 * its SVG and CSV beside the page. Takes ownership of p. */
void figure(report_page *pg, bem_plot *p, const char *caption);
/* A number for the page; undefined values (the clustered s.e. of a single
 * sequence, R^2 of an axis without variation) show as a dash. */
const char *fx(char buf[48], double v, int prec, const char *unit);
/* A numbered section's heading and its lead paragraph (or NULL). */
void section(report_page *pg, const char *id, int n, const char *title, const char *lead);
/* A note saying what is not shown and why. */
void unavailable(report_page *pg, const char *what);
/* A summary card: key, value, reference (or NULL); wide spans two columns. */
void card(FILE *fp, const char *key, const char *value, const char *ref, int wide);

/* Every analysis of the page, run once (report_run). */
typedef struct {
    cli_study s;
    /* --time-resolved: the step rows (steps != NULL), which the fit, the
     * subsampling and the model ablations use in place of s.ds; s keeps the
     * wingbeat table's stroke averages and kinematics for the rest. */
    const char *steps;
    const char *sequence; /* of the time-series figure, checked on loading; NULL: the longest */
    cli_study trs;
    bem_tr_info tr;
    bem_fit fit;
    bem_subsample_result sub;
    bem_subsample_opts so;
    int have_scan;
    bem_chordscan_result scan;
    bem_ablation_row abl[BEM_ABL_COUNT];
    bem_wingbeat_set hover;
    bem_hover_detail hd;     /* the hovering wingbeat: history, span, animation */
    int have_density;        /* fig. 5 (needs kinematics) */
    bem_kin_density density;
    int have_alpha_all;      /* the alpha distribution over all wingbeats (needs kinematics) */
    bem_alpha_hist alpha_all;
    double below45_all;
    int mode_all;
    double *cov_own;         /* covariates per wingbeat when the screen did not run */
    const double *cov;       /* = cov_own or the screen's; NULL without kinematics */
    bem_polar_point polar[BEM_POLAR_POINTS];
    bem_conv_point conv_el[BEM_CONV_GRID], conv_st[BEM_CONV_GRID];
    cli_diagnosis *dg; /* the missing-effect screen; NULL without kinematics */
} report_results;

/* Run every analysis of the page on DATA into r (zeroed, with so and steps
 * set), with progress on standard error unless quiet. Prints its errors;
 * 1 on success. Free r with report_results_free whatever the result. */
int report_run(const char *cmd, const char *data, const cli_model_opts *mo,
               const cli_wingbeat_sel *sel, double chord_step, bem_estimator est, int quiet,
               report_results *r);
void report_results_free(report_results *r);
/* The rows of the fit: the steps with --time-resolved, else the wingbeats. */
const bem_dataset *report_fit_rows(const report_results *r);

#endif
