/*
 * The whole diagnosis of a data set (docs/diagnose.md), computed once for
 * `bemfit diagnose` to print and `bemfit report` to show: the base fit with
 * its cross-validation, the screen of candidate terms, the residuals against
 * the covariates, and the residual bins.
 */
#ifndef BEMFIT_CLI_DIAGNOSIS_H
#define BEMFIT_CLI_DIAGNOSIS_H

#include "bemfit/analysis/covariates.h"
#include "bemfit/analysis/diagnose.h"
#include "bemfit/engine/blade.h"
#include "bemfit/fit/design.h"
#include "bemfit/fit/model.h"
#include "bemfit/io/dataset.h"
#include "cli.h"
#include "study.h"

#define CLI_MAX_MEMBERS (64 + CLI_MAX_FAMILY_TERMS * BEM_FAMILY_MAX)
typedef struct {
    const bem_dataset *ds;        /* own_ds, or the study's the diagnosis was given */
    bem_dataset own_ds;
    bem_design d;
    cli_terms ts;                 /* candidates: the catalogue and the user's */
    double *term_buf, *cov;
    const char *cov_names[BEM_NCOV];
    bem_model base;
    bem_fit f0;
    int folds;
    bem_term members[CLI_MAX_MEMBERS]; /* the shape families' members (profile.h) */
    int n_members;
    bem_profile_spec prof;
    double *all_terms, *chord_sums;   /* the design's terms with the members' after them */
    const char *all_names[BEM_MAX_EXTRA + CLI_MAX_MEMBERS];
    bem_stepwise sw;              /* forward selection; sw.screen[0] is the screen on base */
    const bem_screen_row *screen; /* = sw.screen[0], d.n_terms rows */
    bem_covariate_row cov_rank[BEM_NCOV];
    bem_residual_bins bins[3];    /* by measured force */
    bem_residual_bins model_bins[3]; /* by model force */
    bem_residual_bins top_bins[3];/* by the best-ranked covariate */
    double phase_res[BEM_NPHASE][3], phase_se[BEM_NPHASE][3];
    size_t phase_n[BEM_NPHASE];
    const char *steps;            /* --time-resolved: the step table, or NULL */
    bem_tr_info tr;               /* what it held */
} cli_diagnosis;

/* Run the diagnosis of the data SRC (a wingbeat table), or with steps of
 * the per-step rows of that step table (docs/time-resolved.md: the screen's
 * orthogonal shares are then those of the time-resolved design, and each
 * step carries its wingbeat's covariates); ts (the user's --term
 * candidates) moves into dg, which receives the catalogue too
 * (cli_terms_add_catalogue). SRC is read twice (open it with twice set),
 * unless study (NULL: none) holds its rows in memory: then the second pass
 * takes the study's kinematics, and without steps the design is built on
 * the study's sums, which must carry the candidates, in their order (load
 * the study with cli_terms_add_catalogue(ts) applied to the same ts).
 * Prints errors; CLI_OK or CLI_DATA. Free with cli_diagnosis_free; the
 * study must outlive dg. */
int cli_diagnosis_run(const char *cmd, cli_source *src, const cli_study *study,
                      const cli_model_opts *mo, const bem_model *spec, cli_terms *ts,
                      const char *steps, int folds, uint64_t seed, int max_steps, int quiet,
                      cli_diagnosis *dg);
void cli_diagnosis_free(cli_diagnosis *dg);

extern const char *const cli_evidence_names[3];

/* One line: the selected model, or the best candidate and the strength of
 * its evidence when nothing was selected. */
void cli_diagnosis_verdict_line(const cli_diagnosis *dg, char *buf, size_t size);
/* The name of a screen row: its term, or the chord family's name. */
const char *cli_row_name(const cli_diagnosis *dg, const bem_screen_row *r);
/* The text form of a model with the chord point f_q when finite. */
void cli_diagnosis_model_text(const cli_diagnosis *dg, const bem_model *m, double f_q, char *buf,
                              size_t size);
/* The text form of the selected model ("base+lev+bodydrag"). */
void cli_diagnosis_selected(const cli_diagnosis *dg, char *buf, size_t size);

#endif
