/*
 * What the analysis commands (subsample, ablate, chordscan, converge, hover,
 * polar, plot, report) share: loading a data set together with its
 * kinematics, the subsampling options, progress lines, and writing figures
 * as FILE.svg + FILE.csv.
 */
#ifndef BEMFIT_CLI_STUDY_H
#define BEMFIT_CLI_STUDY_H

#include "bemfit/analysis.h"
#include "bemfit/plot.h"
#include "cli.h"

/* A data set in memory: sums (ds) and, for a wingbeat table, the kinematics
 * of the same rows (set.n == ds.n; set.n == 0 for a sums table). */
typedef struct {
    const char *data;   /* as given; "-" was spooled to a temporary file */
    cli_model_opts mo;
    bem_wing_shape shape;
    bem_dataset ds;
    bem_wingbeat_set set;
} cli_study;

/* Load DATA with the model options. need_kin: a sums table is an error.
 * quiet: no warnings. Prints its own errors; returns CLI_OK or CLI_DATA. */
int cli_study_load(const char *cmd, const char *data, const cli_model_opts *mo, int need_kin,
                   int quiet, cli_study *s);
void cli_study_free(cli_study *s);
int cli_study_has_kinematics(const cli_study *s);

/* --draws R, --fraction F, --seed S: 1 consumed, 0 not, -1 bad value. */
int cli_subsample_opts_parse(cli_args *a, bem_subsample_opts *o);
extern const char cli_subsample_opts_help[];

/* Progress on standard error: a line per stage, and a counter updated in
 * place when standard error is a terminal. */
typedef struct {
    const char *cmd;
    const char *stage;
    size_t total;
    int tty, quiet;
} cli_progress;

void cli_progress_stage(cli_progress *p, const char *stage, size_t total);
void cli_progress_cb(void *ctx, size_t done); /* a bem_progress_fn; ctx: cli_progress */
void cli_progress_done(cli_progress *p);

/* Create DIR if needed (one level). 1 on success, after printing the error otherwise. */
int cli_mkdir(const char *cmd, const char *dir);
/* Write DIR/ID.svg and DIR/ID.csv atomically. Takes ownership of p (frees it). */
int cli_write_figure(const char *cmd, const char *dir, bem_plot *p);

/* "2.7015 ± 0.0412"-style text of a value and its s.d. (s.d. NAN: value only). */
const char *cli_pm(char buf[64], double v, double sd, int prec);

#endif
