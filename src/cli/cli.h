/*
 * The shared pieces of the bemfit command line, one header for the
 * commands: messages and exit codes (messages.h), the option parser
 * (options.h), the model options (model_opts.h), atomic output files
 * (outfile.h), the data argument (source.h), CSV/JSON writing (output.h), the
 * force table (forces.h),
 * and here the command-line terms.
 * Only the front end prints; the library reports through bem_error and
 * callbacks.
 */
#ifndef BEMFIT_CLI_H
#define BEMFIT_CLI_H

#include <stdio.h>

#include "bemfit/engine/terms.h"
#include "bemfit/fit/design.h"
#include "bemfit/io/dataset.h"
#include "bemfit/io/steps.h"
#include "forces.h"
#include "messages.h"
#include "source.h"
#include "model_opts.h"
#include "options.h"
#include "outfile.h"
#include "output.h"

/* Terms given on the command line (--term), and the catalogue; terms with
 * ${name=a:b:step} parameters are kept as text, for diagnose to profile. */
#define CLI_MAX_FAMILY_TERMS 4
typedef struct {
    bem_term t[BEM_MAX_EXTRA];
    const char *names[BEM_MAX_EXTRA];
    int n;
    const char *family[CLI_MAX_FAMILY_TERMS];
    int n_family;
} cli_terms;

/* Parse and add one --term; 0 after printing a usage error. */
int cli_terms_add(const char *cmd, cli_terms *ts, const char *spec);
/* Add every catalogue effect that is not there yet. */
void cli_terms_add_catalogue(cli_terms *ts);
void cli_terms_free(cli_terms *ts);

/* Load the data SRC with an engine carrying the terms, and the design over it
 * (*terms_buf to be freed by the caller). With steps (a step table; NULL:
 * none) the design's rows are DATA's steps (io/steps.h), and *tr (may be
 * NULL otherwise) says what was found; free it with bem_tr_info_free; mom
 * (NULL: forces only) adds the steps' moment rows (bem_tr_moments). For
 * est BEM_EST_OLS a wingbeat table's instruments are not computed
 * (bem_dataset_load_no_iv). Prints errors; CLI_OK or CLI_DATA. */
int cli_load_design(const char *cmd, cli_source *src, const cli_model_opts *mo,
                    const cli_terms *ts, bem_estimator est, const char *steps,
                    const bem_tr_moments *mom, int quiet, bem_dataset *ds, bem_design *d,
                    double **terms_buf, bem_tr_info *tr);
/* The design of the terms ts over ds, whose sums carry them in that order
 * (*terms_buf to be freed by the caller). Prints errors; CLI_OK or CLI_DATA. */
int cli_design_of(const char *cmd, const bem_dataset *ds, const cli_terms *ts, bem_design *d,
                  double **terms_buf);
/* The time-resolved fit of model m by plain least squares, streamed
 * (fit/stream.h): the rows of DATA's step table STEPS are reduced wingbeat
 * by wingbeat and never held. *counts receives the counts the summary
 * prints (n rows, n_seq clusters, n_insect; no rows), *tr what the step
 * table held. Prints errors; CLI_OK or CLI_DATA. */
int cli_fit_streamed(const char *cmd, const char *data, const cli_model_opts *mo,
                     const cli_terms *ts, const char *steps, int quiet, const bem_model *m,
                     bem_fit *f, bem_tr_info *tr, bem_dataset *counts);

#endif
