/*
 * What the analysis commands (subsample, ablate, chordscan, converge, hover,
 * polar, plot, report) share: loading a data set together with its
 * kinematics, the coefficients and the wingbeat of the single-wingbeat
 * analyses, progress lines, and writing figures
 * as FILE.svg + FILE.csv.
 */
#ifndef BEMFIT_CLI_STUDY_H
#define BEMFIT_CLI_STUDY_H

#include "bemfit/analysis/subsample.h"
#include "bemfit/io/dataset.h"
#include "bemfit/io/wbset.h"
#include "bemfit/kin/wing.h"
#include "bemfit/plot/plot.h"
#include "cli.h"
#include "groups.h"
#include "progress.h"
#include "source.h"

/* A data set in memory: sums (ds) and, for a wingbeat table, the kinematics
 * of the same rows (set.n == ds.n; set.n == 0 for a sums table). */
typedef struct {
    cli_source src;     /* the data argument, spooled when read twice */
    cli_model_opts mo;
    bem_wing_shape shape;
    bem_dataset ds;
    bem_wingbeat_set set;
} cli_study;

/* What cli_study_load reads: the sums and the kinematics of the same rows
 * (two readings, standard input spooled to a file), the kinematics alone
 * (for an analysis that computes its own sums: a sums table is an error and
 * ds.sums is NULL), or the sums alone (one reading; set stays empty). */
typedef enum { CLI_LOAD_BOTH, CLI_LOAD_KINEMATICS, CLI_LOAD_SUMS } cli_load;

/* Load DATA with the model options. quiet: no warnings. With
 * CLI_LOAD_BOTH s->src.path can be read again until cli_study_free, also
 * when DATA was standard input. Prints its own errors; returns CLI_OK or
 * CLI_DATA. */
int cli_study_load(const char *cmd, const char *data, const cli_model_opts *mo, cli_load what,
                   int quiet, cli_study *s);
/* cli_study_load with the terms ts (NULL: none) on the engine, so that the
 * sums carry their regressors, in ts's order. */
int cli_study_load_terms(const char *cmd, const char *data, const cli_model_opts *mo,
                         cli_load what, const cli_terms *ts, int quiet, cli_study *s);
void cli_study_free(cli_study *s);
int cli_study_has_kinematics(const cli_study *s);
/* The time-resolved rows of the data SRC and the step table STEPS
 * (docs/time-resolved.md): s->ds holds one row per step, its clusters the
 * wingbeats, and s->set is empty (the rows are not wingbeats); *tr says what
 * the step table held (free with bem_tr_info_free). Prints its own errors;
 * CLI_OK or CLI_DATA. */
int cli_study_load_steps(const char *cmd, cli_source *src, const char *steps,
                         const cli_model_opts *mo, int quiet, cli_study *s, bem_tr_info *tr);



/* The directory output DIR, staged until the command succeeds (outfile.h,
 * cli_outdir). 1 on success, after printing the error otherwise. */
int cli_mkdir(const char *cmd, const char *dir);
/* Write DIR/ID.svg and DIR/ID.csv atomically. Takes ownership of p (frees it). */
int cli_write_figure(const char *cmd, const char *dir, bem_plot *p);


/* The coefficients of --coef and --sd (groups.h) with data NULL, their
 * covariance from the s.d.; else fitted to DATA and subsampled. */
int cli_coef_resolve(const char *cmd, const char *data, const cli_model_opts *mo,
                     const bem_subsample_opts *so, int quiet, cli_coef *c);

/* The wingbeat of the single-wingbeat analyses (groups.h). On success *one
 * holds exactly that wingbeat (n = 1). */
int cli_load_wingbeat(const char *cmd, const cli_wingbeat_sel *sel, bem_wingbeat_set *one);

/* "2.7015 ± 0.0412"-style text of a value and its s.d. (s.d. NAN: value only). */
const char *cli_pm(char buf[64], double v, double sd, int prec);

#endif
