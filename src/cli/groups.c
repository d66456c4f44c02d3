/* The option groups several commands share (groups.h): the model and the
 * models of compare, given coefficients, subsampling, cross-validation, the
 * one-wingbeat selection and the outputs, each default from its constant. */
#include <stdio.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/core/numbers.h"

#include "bemfit/core/constants.h"
#include "groups.h"

static int add_term(const char *cmd, const char *opt, const char *v, void *grp)
{
    (void)opt;
    return cli_terms_add(cmd, &((cli_model *)grp)->terms, v);
}

static int add_model(const char *cmd, const char *opt, const char *v, void *grp)
{
    cli_model *m = grp;
    (void)opt;
    if (m->n_models == CLI_MAX_MODELS) {
        cli_usage_error(cmd, "at most %d models", CLI_MAX_MODELS);
        return 0;
    }
    m->models[m->n_models++] = v;
    return 1;
}

void cli_model_free(cli_model *m) { cli_terms_free(&m->terms); }

int cli_model_of_flags(const char *cmd, const cli_model *md, int with_terms, bem_model *m)
{
    char text[2048];
    size_t len = (size_t)snprintf(text, sizeof text, "base%s%s", md->no_drag_offset ? "-d0" : "",
                                  md->no_added_mass ? "-am" : "");
    for (int k = 0; with_terms && k < md->terms.n && len < sizeof text; k++) {
        const bem_term *t = &md->terms.t[k];
        len += (size_t)snprintf(text + len, sizeof text - len, "+%s", t->name);
        if (t->fixed && len < sizeof text) {
            char num[BEM_NUMBER_MAX];
            bem_format_double(t->strength, num);
            len += (size_t)snprintf(text + len, sizeof text - len, "=%s", num);
        }
    }
    bem_error err = {0};
    if (len >= sizeof text) bem_error_set(&err, BEM_ERR_RANGE, "the model is too long");
    else if (bem_model_parse(text, md->terms.names, md->terms.n, m, &err) == BEM_OK) return 1;
    cli_fail(cmd, &err);
    return 0;
}

static const cli_option model_table[] = {
    {"--no-drag-offset", 0, NULL, "fit C_Pa alone (C_D0 = 0)", CLI_FLAG,
     .off = offsetof(cli_model, no_drag_offset)},
    {"--no-added-mass", 0, NULL, "leave Sigma_A out of the model", CLI_FLAG,
     .off = offsetof(cli_model, no_added_mass)},
    {"--term", 0, "SPEC", "add a term with its own coefficient (repeatable): a catalogue\n"
     "effect ({effects}),\n"
     "NAME=fixed for its documented strength, or a user term\n"
     "'NAME = EXPR @ DIRECTION' (docs/terms.md; 'bemfit terms')", CLI_CALL, .call = add_term},
};
const cli_group cli_model_flags_group = CLI_GROUP("Model options", model_table, cli_model, NULL, offsetof(cli_opts, model));

static const cli_option model_spec_table[] = {
    {"--model", 0, "SPEC", "a model (repeatable, in the order of the table): 'base', 'base-d0'\n"
     "or 'base-am', then '+'-separated terms: catalogue effects, NAME=fixed,\n"
     "or names of user terms defined with --term", CLI_CALL, .call = add_model},
};
const cli_group cli_model_spec_group =
    CLI_GROUP("Models", model_spec_table, cli_model, NULL, offsetof(cli_opts, model));

static void estimator_init(void *grp) { *(bem_estimator *)grp = BEM_EST_IVQD; }

static int set_estimator(const char *cmd, const char *opt, const char *v, void *grp)
{
    const int e = bem_estimator_lookup(v);
    if (e < 0) {
        cli_usage_error(cmd, "%s: expected 'ivqd' or 'ols', got '%s'", opt, v);
        return 0;
    }
    *(bem_estimator *)grp = (bem_estimator)e;
    return 1;
}

static void show_estimator(const void *grp, char *buf, size_t size)
{
    snprintf(buf, size, "%s", bem_estimator_name(*(const bem_estimator *)grp));
}

static const cli_option estimator_table[] = {
    {"--estimator", 0, "NAME", "'ivqd': instrumental variables predetermined at the start of\n"
     "each wingbeat, quasi-differenced for correlated noise, free of the bias\n"
     "of the body's response to unmodelled force; 'ols': the paper's least\n"
     "squares (docs/statistics.md)", CLI_CALL, .call = set_estimator, .show = show_estimator},
};
const cli_group cli_estimator_group =
    CLI_GROUP("Estimator", estimator_table, bem_estimator, estimator_init, offsetof(cli_opts, est));

static void coefs_init(void *grp)
{
    cli_coef *c = grp;
    c->c_pa = BEM_PAPER_C_PA;
    c->c_d0 = BEM_PAPER_C_D0;
    c->sd_pa = BEM_PAPER_SD_PA;
    c->sd_d0 = BEM_PAPER_SD_D0;
}

static const cli_option coef_table[] = {
    {"--coef", 0, "CPA,CD0", "the coefficients C_Pa, C_D0 (Walker & Taylor 2021)", CLI_PAIR,
     .off = offsetof(cli_coef, c_pa), offsetof(cli_coef, c_d0), .expect = "CPA,CD0 (e.g. 2.7,0.15)"},
    {"--sd", 0, "SPA,SD0", "their s.d., taken as uncorrelated", CLI_PAIR,
     .off = offsetof(cli_coef, sd_pa), offsetof(cli_coef, sd_d0),
     .expect = "SD_PA,SD_D0 (e.g. 0.04,0.07)"},
};
const cli_group cli_coef_group = CLI_GROUP("Coefficients", coef_table, cli_coef, coefs_init, offsetof(cli_opts, coef));

static void subsample_init(void *grp) { bem_subsample_opts_default(grp); }

static const cli_option subsample_table[] = {
    {"--draws", 0, "R", "subsamples", CLI_LONG, .off = offsetof(bem_subsample_opts, draws), .lo = 1,
     .hi = 10000000},
    {"--fraction", 0, "F", "share of the flight sequences in each subsample", CLI_REAL,
     .off = offsetof(bem_subsample_opts, fraction), .lo = 0.0, .hi = 1.0, .open = CLI_OPEN_LO,
     .expect = "a share in (0, 1]"},
    {"--seed", 0, "S", "seed of the draws; the same seed gives the same draws", CLI_U64,
     .off = offsetof(bem_subsample_opts, seed), .lo = 0, .hi = 2147483647},
};
const cli_group cli_subsample_group =
    CLI_GROUP("Subsampling options", subsample_table, bem_subsample_opts, subsample_init,
              offsetof(cli_opts, sub));

static void cv_init(void *grp)
{
    cli_cv *c = grp;
    c->folds = CLI_CV_FOLDS;
    c->seed = CLI_CV_SEED;
}

static const cli_option cv_table[] = {
    {"--folds", 0, "K", "cross-validation folds", CLI_INT, .off = offsetof(cli_cv, folds), .lo = 2,
     .hi = 64},
    {"--seed", 0, "N", "seed of the fold assignment", CLI_U64, .off = offsetof(cli_cv, seed), .lo = 0,
     .hi = 2147483647},
};
const cli_group cli_cv_group = CLI_GROUP("Cross-validation", cv_table, cli_cv, cv_init, offsetof(cli_opts, cv));

static void wingbeat_init(void *grp)
{
    cli_wingbeat_sel *w = grp;
    w->row = 1;
    w->row_opt = "--row";
}

static int set_row(const char *cmd, const char *opt, const char *v, void *grp)
{
    cli_wingbeat_sel *w = grp;
    w->row_opt = strcmp(opt, "--row") == 0 ? "--row" : "--history";
    return cli_parse_int(cmd, opt, v, 1, 1000000000L, &w->row);
}

static const cli_option wingbeat_table[] = {
    {"--wingbeat", 0, "FILE", "take the wingbeat from the wingbeat table FILE", CLI_TEXT,
     .off = offsetof(cli_wingbeat_sel, file), .file = CLI_FILE_IN, .def = "the built-in standard hovering wingbeat, "
     "data/hover.csv"},
    {"--row", 0, "N", "which row of FILE (1-based)", CLI_CALL, .call = set_row,
     .given = CLI_GIVEN(cli_wingbeat_sel, have_row), .def = "1", .alias = "--history"},
};
const cli_group cli_wingbeat_group =
    CLI_GROUP("Wingbeat", wingbeat_table, cli_wingbeat_sel, wingbeat_init, offsetof(cli_opts, wb));

static void output_init(void *grp) { ((cli_output *)grp)->output = "-"; }

static const cli_option output_table[] = {
    {"--output", 'o', "FILE", "write to FILE (atomically) instead of standard output",
     CLI_TEXT, .off = offsetof(cli_output, output), .def = "", .file = CLI_FILE_OUT},
    {"--json", 0, NULL, "one JSON object on standard output instead of the text", CLI_FLAG,
     .off = offsetof(cli_output, json)},
    {"--svg", 0, "DIR", "figures as DIR/ID.svg, with their numbers in DIR/ID.csv", CLI_TEXT,
     .off = offsetof(cli_output, svg), .file = CLI_DIR_OUT},
};
const cli_group cli_output_group = CLI_GROUP("Output", output_table, cli_output, output_init, offsetof(cli_opts, out));

static const cli_option tr_table[] = {
    {"--time-resolved", 0, "STEPS", "fit the per-step forces of the step table STEPS, joined to\n"
     "DATA on insect, sequence, wingbeat (docs/time-resolved.md), 3 rows per step,\n"
     "errors clustered by wingbeat", CLI_TEXT, .off = offsetof(cli_tr, steps),
     .file = CLI_FILE_IN},
};
const cli_group cli_tr_group =
    CLI_GROUP("Time-resolved options", tr_table, cli_tr, NULL, offsetof(cli_opts, tr));

static int set_about(const char *cmd, const char *opt, const char *v, void *grp)
{
    cli_moments *m = grp;
    if (bem_moment_about_parse(v, &m->about)) return 1;
    cli_usage_error(cmd, "%s: expected 'com' or 'hinge', got '%s'", opt, v);
    return 0;
}

static const cli_option moments_table[] = {
    {"--moments", 0, NULL, "the aerodynamic moments too (MODEL.md section 9): body axes,\n"
     "uN m", CLI_FLAG, .off = offsetof(cli_moments, moments)},
    {"--moment-about", 0, "POINT", "'com': the centre of mass of the table's com_x_mm,\n"
     "com_y_mm, com_z_mm (without them the body origin); 'hinge': each wing's own hinge",
     CLI_CALL, .call = set_about, .given = CLI_GIVEN(cli_moments, about_given), .def = "com"},
};
const cli_group cli_moments_group =
    CLI_GROUP("Moment options", moments_table, cli_moments, NULL, offsetof(cli_opts, mom));

int cli_moments_check(const char *cmd, const cli_moments *m)
{
    if (m->about_given && !m->moments) {
        cli_usage_error(cmd, "--moment-about needs --moments");
        return 0;
    }
    return 1;
}

/* "K/N" with 1 <= K <= N: the one parser of --shard. */
static int set_shard(const char *cmd, const char *opt, const char *v, void *grp)
{
    bem_shard *s = grp;
    const char *slash = strchr(v, '/');
    char k[32];
    if (!slash || (size_t)(slash - v) >= sizeof k) {
        cli_usage_error(cmd, "%s: expected K/N (the K-th of N parts, e.g. 3/10), got '%s'", opt, v);
        return 0;
    }
    snprintf(k, sizeof k, "%.*s", (int)(slash - v), v);
    if (!cli_parse_int(cmd, opt, slash + 1, 1, BEM_SHARD_MAX, &s->n) ||
        !cli_parse_int(cmd, opt, k, 1, s->n, &s->k))
        return 0;
    return 1;
}

static const cli_option shard_table[] = {
    {"--shard", 0, "K/N", "compute only the K-th of N parts of the run (1 <= K <= N) and write\n"
     "it to standard output as a part file; 'bemfit merge' joins the N parts into what\n"
     "the whole run prints (README.md, 'Running on a cluster')", CLI_CALL, .call = set_shard, .def = ""},
};
const cli_group cli_shard_group =
    CLI_GROUP("Cluster", shard_table, bem_shard, NULL, offsetof(cli_opts, shard));
