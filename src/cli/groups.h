/*
 * The option groups several commands share (groups.c), each a table for
 * cli_parse (options.h) over one of the structs below; the blade-element
 * options are in model_opts.h, the simulation's in sim_opts.h. A command
 * takes a group by listing it in its cli_command; cli_parse fills the
 * group's member of one cli_opts, the end of this file.
 */
#ifndef BEMFIT_CLI_GROUPS_H
#define BEMFIT_CLI_GROUPS_H

#include <stdint.h>

#include "bemfit/analysis/subsample.h"
#include "bemfit/core/shard.h"
#include "bemfit/engine/steps.h"
#include "bemfit/fit/model.h"
#include "cli.h"
#include "options.h"
#include "shard.h"
#include "sim_opts.h"

/* The model as flags give it (--no-drag-offset, --no-added-mass, --term
 * SPEC), and the models of 'compare' (--model SPEC, cli_model_spec_group,
 * over the same struct). */
#define CLI_MAX_MODELS 16
typedef struct {
    int no_drag_offset, no_added_mass;
    cli_terms terms;
    const char *models[CLI_MAX_MODELS];
    int n_models;
} cli_model;

extern const cli_group cli_model_flags_group;
extern const cli_group cli_model_spec_group;
/* Frees the terms; the struct may then be parsed into again. */
void cli_model_free(cli_model *m);
/* The model of the flags, through the one parser of model texts
 * (bem_model_parse, fit/model.h) as compare's --model: "base", "-d0",
 * "-am", then with_terms "+NAME" for each --term ("+NAME=S" when its
 * strength is fixed), term k being the design's term k. 0 after printing
 * the error. */
int cli_model_of_flags(const char *cmd, const cli_model *md, int with_terms, bem_model *m);

/* Coefficients for the single-wingbeat analyses (predict, converge, hover,
 * polar): given, --coef CPA,CD0 and --sd SD_PA,SD_D0 (the paper's
 * 2.70 +/- 0.04 and 0.15 +/- 0.07 by default, core/constants.h, taken as
 * uncorrelated), or fitted to DATA with their covariance over subsamples
 * (cli_coef_resolve, study.h). */
typedef struct {
    double c_pa, c_d0;
    double sd_pa, sd_d0; /* used when not fitted */
    double cov[4];       /* 2 x 2, C_Pa then C_D0 */
    int fitted;
} cli_coef;

extern const cli_group cli_coef_group;

/* --draws R, --fraction F, --seed S (analysis/subsample.h). */
extern const cli_group cli_subsample_group;

/* Cross-validation with whole flight sequences held out: --folds K, --seed N. */
typedef struct {
    int folds;
    uint64_t seed;
} cli_cv;

#define CLI_CV_FOLDS 10
#define CLI_CV_SEED 1
extern const cli_group cli_cv_group;

/* One wingbeat: row --row N (1-based) of --wingbeat FILE, or of the
 * built-in standard hovering wingbeat (data/hover.csv) without FILE. */
typedef struct {
    const char *file; /* NULL: built in */
    long row;
    int have_row;     /* --row was given */
    const char *row_opt; /* the name it was given as, for messages */
} cli_wingbeat_sel;

extern const cli_group cli_wingbeat_group;

/* --estimator ivqd|ols (fit/model.h): how every command that reports
 * coefficients fits them; the default from estimator_init. */
extern const cli_group cli_estimator_group;

/* The groups every command that fits takes, last in its cli_use list: the
 * estimator, then the model and engine options. A group that all fits
 * share is added here once. */
#define CLI_FIT_USES {&cli_estimator_group, NULL}, {&cli_model_group, NULL}


/* Where the results go: -o/--output FILE ("-": standard output), --json,
 * --svg DIR (figures as DIR/ID.svg with their numbers in DIR/ID.csv). */
typedef struct {
    const char *output;
    int json;
    const char *svg;
} cli_output;

extern const cli_group cli_output_group;

/* --time-resolved STEPS: fit the per-step rows of a step table joined to
 * DATA (docs/time-resolved.md) instead of the stroke averages. */
typedef struct {
    const char *steps;
} cli_tr;

extern const cli_group cli_tr_group;

/* --moments and --moment-about com|hinge (MODEL.md §9, engine/steps.h):
 * what the moments are of depends on the command (sums: the terms'
 * stroke averages; predict: the time history; fit: measured moments fitted
 * with the forces). */
typedef struct {
    int moments;
    bem_moment_about about;
    int about_given;
} cli_moments;

extern const cli_group cli_moments_group;
/* The usage error of --moment-about without --moments: 1 when fine. */
int cli_moments_check(const char *cmd, const cli_moments *m);

/* --shard K/N (core/shard.h): compute the K-th of N parts of the run and
 * write it as a part file for 'bemfit merge' (shard.h); n = 0 without it. */
extern const cli_group cli_shard_group;

/* Every shared group's struct, each at the slot its group names. */
typedef struct cli_opts {
    cli_parsed p; /* DATA and -q; first, as cli_parse wants */
    cli_output out;
    cli_model model;
    cli_coef coef;
    bem_subsample_opts sub;
    cli_cv cv;
    cli_wingbeat_sel wb;
    sim_opts sim;
    cli_model_opts mo;
    cli_tr tr;
    cli_moments mom;
    bem_estimator est;
    bem_shard shard;
    const cli_merged *merged; /* set by merge only: the records it re-runs the command on */
} cli_opts;

#endif
