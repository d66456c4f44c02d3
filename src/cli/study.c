/* Shared pieces of the analysis commands (study.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/study.h"
#include "bemfit/analysis/subsample.h"
#include "bemfit/core/error.h"
#include "bemfit/engine/blade.h"
#include "bemfit/fit/model.h"
#include "bemfit/io/dataset.h"
#include "bemfit/io/steps.h"
#include "bemfit/io/table.h"
#include "bemfit/io/wbset.h"
#include "bemfit/kin/wing.h"
#include "bemfit/plot/plot.h"
#include "study.h"

int cli_study_has_kinematics(const cli_study *s) { return s->set.n > 0; }

void cli_study_free(cli_study *s)
{
    cli_source_close(&s->src);
    bem_dataset_free(&s->ds);
    bem_wingbeat_set_free(&s->set);
    bem_wing_shape_free(&s->shape);
}

int cli_study_load(const char *cmd, const char *data, const cli_model_opts *mo, cli_load what,
                   int quiet, cli_study *s)
{
    return cli_study_load_terms(cmd, data, mo, what, NULL, quiet, s);
}

int cli_study_load_terms(const char *cmd, const char *data, const cli_model_opts *mo,
                         cli_load what, const cli_terms *ts, int quiet, cli_study *s)
{
    const int need_kin = what == CLI_LOAD_KINEMATICS;
    memset(s, 0, sizeof *s);
    s->mo = *mo;
    /* Only the two readings of CLI_LOAD_BOTH need a file that can be read
     * twice; the copy stays for the analyses that read the rows again. */
    if (cli_source_open(cmd, data, what == CLI_LOAD_BOTH, &s->src) != CLI_OK) return CLI_DATA;
    cli_source *src = &s->src;
    bem_log_fn warn = quiet ? NULL : cli_source_warn;
    bem_error err = {0};
    int rc = CLI_DATA;
    if (need_kin) { /* one reading, no engine: the analysis computes its own sums */
        if (!cli_wing_shape(cmd, mo, &s->shape)) goto done;
        if (bem_dataset_load_kinematics(src->path, warn, src, &s->ds, &s->set, &err) != BEM_OK) {
            cli_source_fail(src, &err);
            goto done;
        }
        rc = CLI_OK;
        goto done;
    }
    bem_engine *eng = cli_engine(cmd, mo, &s->shape);
    if (!eng) goto done;
    if (ts && bem_engine_set_terms(eng, ts->t, ts->n, &err) != BEM_OK) {
        bem_engine_free(eng);
        cli_fail(cmd, &err);
        goto done;
    }
    cli_progress pr;
    cli_progress_init(&pr, cmd, quiet);
    cli_progress_begin(&pr, "reading wingbeats", 0);
    bem_status st = what == CLI_LOAD_SUMS
                        ? bem_dataset_load(src->path, eng, warn, src, cli_progress_cb, &pr,
                                           &s->ds, &err)
                        : bem_study_load(src->path, eng, warn, src, cli_progress_cb, &pr,
                                         &s->ds, &s->set, &err);
    cli_progress_done(&pr);
    bem_engine_free(eng);
    if (st != BEM_OK) {
        cli_source_fail(src, &err);
        goto done;
    }
    if (s->ds.kind == BEM_INPUT_SUMS && mo->any && !quiet)
        cli_source_warn(src, "model options (--steps, --chord, ...) have no effect on a "
                        "sums table: its sums were computed when it was written");
    rc = CLI_OK;
done:
    if (rc != CLI_OK) cli_study_free(s);
    return rc;
}

int cli_study_load_steps(const char *cmd, cli_source *src, const char *steps,
                         const cli_model_opts *mo, int quiet, cli_study *s, bem_tr_info *tr)
{
    memset(s, 0, sizeof *s);
    memset(tr, 0, sizeof *tr);
    s->mo = *mo;
    bem_engine *eng = cli_engine_wings(cmd, mo);
    if (!eng) return CLI_DATA;
    bem_error err = {0};
    const bem_status st = bem_tr_dataset_load(src->path, steps, eng, NULL,
                                              quiet ? NULL : cli_source_warn, src, &s->ds,
                                              tr, &err);
    bem_engine_free(eng);
    if (st != BEM_OK) return cli_source_fail(src, &err);
    return CLI_OK;
}

int cli_mkdir(const char *cmd, const char *dir) { return cli_outdir(cmd, dir); }

static int write_text(const char *cmd, const char *path, const char *text, size_t len)
{
    cli_out o;
    if (!cli_out_open(cmd, path, &o)) return 0;
    const int ok = fwrite(text, 1, len, o.fp) == len;
    return cli_out_close(cmd, &o, ok);
}

int cli_write_figure(const char *cmd, const char *dir, bem_plot *p)
{
    bem_error err = {0};
    char *svg = NULL, *csv = NULL;
    size_t ns = 0, nc = 0;
    int ok = 0;
    if (!p) {
        cli_msg(cmd, "out of memory for a figure");
        return 0;
    }
    if (bem_plot_svg(p, 1, &svg, &ns, &err) != BEM_OK || bem_plot_csv(p, &csv, &nc, &err) != BEM_OK) {
        cli_fail(cmd, &err);
    } else {
        const char *id = bem_plot_id(p);
        const size_t n = strlen(dir) + strlen(id) + 8;
        char *path = malloc(n);
        if (path) {
            snprintf(path, n, "%s/%s.svg", dir, id);
            ok = write_text(cmd, path, svg, ns);
            snprintf(path, n, "%s/%s.csv", dir, id);
            ok = ok && write_text(cmd, path, csv, nc);
            free(path);
        } else {
            cli_msg(cmd, "out of memory");
        }
    }
    free(svg);
    free(csv);
    bem_plot_free(p);
    return ok;
}

const char *cli_pm(char buf[64], double v, double sd, int prec)
{
    if (!isfinite(v)) snprintf(buf, 64, "-");
    else if (!isfinite(sd)) snprintf(buf, 64, "%.*f", prec, v);
    else snprintf(buf, 64, "%.*f \xc2\xb1 %.*f", prec, v, prec, sd);
    return buf;
}

int cli_coef_resolve(const char *cmd, const char *data, const cli_model_opts *mo,
                     const bem_subsample_opts *so, int quiet, cli_coef *c)
{
    if (!data) {
        c->cov[0] = c->sd_pa * c->sd_pa;
        c->cov[1] = c->cov[2] = 0.0;
        c->cov[3] = c->sd_d0 * c->sd_d0;
        c->fitted = 0;
        return CLI_OK;
    }
    cli_study s;
    if (cli_study_load(cmd, data, mo, CLI_LOAD_SUMS, quiet, &s) != CLI_OK) return CLI_DATA;
    bem_error err = {0};
    const bem_model spec = {0};
    bem_fit m;
    bem_subsample_result r;
    int rc = CLI_DATA;
    if (bem_subsample_fit(&s.ds, &spec, so, &m, &r, &err) != BEM_OK) {
        cli_fail(cmd, &err);
    } else {
        c->c_pa = m.c_pa;
        c->c_d0 = m.c_d0;
        memcpy(c->cov, r.cov, 4 * sizeof *c->cov);
        c->sd_pa = r.sd[0];
        c->sd_d0 = r.sd[1];
        c->fitted = 1;
        rc = CLI_OK;
    }
    bem_subsample_free(&r);
    cli_study_free(&s);
    return rc;
}

int cli_load_wingbeat(const char *cmd, const cli_wingbeat_sel *sel, bem_wingbeat_set *one)
{
    const char *file = sel->file;
    const long row = sel->row;
    bem_error err = {0};
    if (!file) {
        if (bem_wingbeat_set_hover(one, &err) != BEM_OK) return cli_fail(cmd, &err);
        return CLI_OK;
    }
    char name[64]; /* the warning callback's context */
    snprintf(name, sizeof name, "%s", cmd);
    size_t nrows = 0;
    const bem_status st = bem_wingbeat_set_load_row(file, row, cli_warn, name, one, &nrows, &err);
    if (st == BEM_ERR_RANGE) {
        cli_msg(cmd, "%s: %s %ld: the table has only %zu rows", file, sel->row_opt, row, nrows);
        return CLI_DATA;
    }
    if (st != BEM_OK) return cli_fail(cmd, &err);
    return CLI_OK;
}
