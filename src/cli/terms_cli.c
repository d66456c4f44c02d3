/* Command-line terms and the loading of a data set with their regressors,
 * shared by fit, diagnose and compare. */
#include <stdio.h>
#include <string.h>

#include "bemfit/analysis/profile.h"
#include "bemfit/fit/stream.h"
#include "cli.h"
#include "progress.h"

int cli_terms_add(const char *cmd, cli_terms *ts, const char *spec)
{
    if (bem_profile_is_family(spec)) {
        if (ts->n_family == CLI_MAX_FAMILY_TERMS) {
            cli_usage_error(cmd, "--term: at most %d terms with ${...} parameters", CLI_MAX_FAMILY_TERMS);
            return 0;
        }
        ts->family[ts->n_family++] = spec;
        return 1;
    }
    if (ts->n == BEM_MAX_TERMS + BEM_EFFECT_COUNT) {
        cli_usage_error(cmd, "--term: at most %d terms", BEM_MAX_TERMS + BEM_EFFECT_COUNT);
        return 0;
    }
    bem_error err = {0};
    bem_term *t = &ts->t[ts->n];
    if (bem_term_parse(spec, t, &err) != BEM_OK) {
        cli_usage_error(cmd, "--term: %s", err.msg);
        return 0;
    }
    for (int k = 0; k < ts->n; k++)
        if (!strcmp(ts->t[k].name, t->name)) {
            cli_usage_error(cmd, "--term: '%s' is given twice", t->name);
            bem_term_clear(t);
            return 0;
        }
    ts->names[ts->n] = t->name;
    ts->n++;
    return 1;
}

void cli_terms_add_catalogue(cli_terms *ts)
{
    for (int k = 0; k < BEM_EFFECT_COUNT && ts->n < BEM_MAX_EXTRA; k++) {
        const char *name = bem_effect_info_of((bem_effect_id)k)->name;
        int have = 0;
        for (int q = 0; q < ts->n; q++) have |= !strcmp(ts->t[q].name, name);
        if (have) continue;
        bem_term *t = &ts->t[ts->n];
        memset(t, 0, sizeof *t);
        t->catalogue = 1;
        t->effect = (bem_effect_id)k;
        snprintf(t->name, sizeof t->name, "%s", name);
        ts->names[ts->n] = t->name;
        ts->n++;
    }
}

void cli_terms_free(cli_terms *ts)
{
    for (int k = 0; k < ts->n; k++) bem_term_clear(&ts->t[k]);
    ts->n = 0;
}

/* A term with ${...} parameters is a family, which only diagnose profiles. */
static int family_ok(const char *cmd, const cli_terms *ts)
{
    if (!ts->n_family || !strcmp(cmd, "diagnose")) return 1;
    cli_msg(cmd, "--term: a term with ${...} parameters is profiled by 'bemfit diagnose'; here "
                 "give one value");
    return 0;
}

static bem_status stream_add(void *ctx, size_t n, const bem_sums *sums,
                             const unsigned char *moment_row, bem_error *err)
{
    return bem_fit_stream_add(ctx, n, sums, moment_row, err);
}

int cli_fit_streamed(const char *cmd, const char *data, const cli_model_opts *mo,
                     const cli_terms *ts, const char *steps, int quiet, const bem_model *m,
                     bem_fit *f, bem_tr_info *tr, bem_dataset *counts)
{
    char ctx[32]; /* the warning callback's mutable context */
    snprintf(ctx, sizeof ctx, "%s", cmd);
    memset(counts, 0, sizeof *counts);
    memset(tr, 0, sizeof *tr);
    if (!family_ok(cmd, ts)) return CLI_DATA;
    bem_engine *eng = cli_engine_wings(cmd, mo);
    if (!eng) return CLI_DATA;
    bem_error err = {0};
    bem_fit_stream *s = NULL;
    bem_status st = bem_engine_set_terms(eng, ts->t, ts->n, &err);
    if (st == BEM_OK && !(s = bem_fit_stream_new(m, ts->n, ts->names, &err))) st = err.code;
    if (st == BEM_OK)
        st = bem_tr_dataset_stream(data, steps, eng, NULL, quiet ? NULL : cli_warn, ctx, stream_add,
                                   s, tr, &err);
    if (st == BEM_OK) st = bem_fit_stream_finish(s, f, &err);
    bem_fit_stream_free(s);
    bem_engine_free(eng);
    if (st != BEM_OK) return cli_fail(cmd, &err);
    counts->n = tr->n_steps;
    counts->n_seq = tr->n_wingbeats;
    counts->n_insect = tr->n_insects;
    counts->kind = BEM_INPUT_WINGBEATS;
    return CLI_OK;
}

int cli_load_design(const char *cmd, cli_source *src, const cli_model_opts *mo,
                    const cli_terms *ts, bem_estimator est, const char *steps,
                    const bem_tr_moments *mom, int quiet, bem_dataset *ds, bem_design *d,
                    double **terms_buf, bem_tr_info *tr)
{
    bem_log_fn warn = quiet ? NULL : cli_source_warn;
    bem_engine *eng = cli_engine_wings(cmd, mo);
    *terms_buf = NULL;
    if (!eng) return CLI_DATA;
    bem_error err = {0};
    bem_status st = bem_engine_set_terms(eng, ts->t, ts->n, &err);
    cli_progress pr;
    cli_progress_init(&pr, cmd, quiet);
    cli_progress_begin(&pr, "reading wingbeats", 0);
    bem_tr_info own;
    if (!tr) tr = &own;
    memset(tr, 0, sizeof *tr);
    if (st == BEM_OK && steps)
        st = bem_tr_dataset_load(src->path, steps, eng, mom, warn, src, ds, tr, &err);
    else if (st == BEM_OK)
        st = (est == BEM_EST_OLS ? bem_dataset_load_no_iv : bem_dataset_load)(
            src->path, eng, warn, src, cli_progress_cb, &pr, ds, &err);
    cli_progress_done(&pr);
    bem_engine_free(eng);
    if (st != BEM_OK) return cli_source_fail(src, &err);
    if (tr == &own) bem_tr_info_free(&own);
    if (ts->n && ds->kind == BEM_INPUT_SUMS) {
        cli_msg(cmd, "%s: terms need the kinematics: give the wingbeat table, not a sums table",
                src->name);
        bem_dataset_free(ds);
        return CLI_DATA;
    }
    if (cli_design_of(cmd, ds, ts, d, terms_buf) != CLI_OK) {
        bem_dataset_free(ds);
        bem_tr_info_free(tr);
        return CLI_DATA;
    }
    return CLI_OK;
}

int cli_design_of(const char *cmd, const bem_dataset *ds, const cli_terms *ts, bem_design *d,
                  double **terms_buf)
{
    *terms_buf = NULL;
    if (!family_ok(cmd, ts)) return CLI_DATA;
    bem_error err = {0};
    if (bem_design_from_dataset(ds, ts->n, ts->names, d, terms_buf, &err) != BEM_OK)
        return cli_fail(cmd, &err);
    return CLI_OK;
}
