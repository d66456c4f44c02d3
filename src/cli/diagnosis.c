/* The diagnosis of a data set, shared by `bemfit diagnose` and `bemfit report`. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
#include "bemfit/core/parallel.h"
#include "bemfit/kin/wingbeat.h"
#include "bemfit/io/table.h"
#include "diagnosis.h"
#include "progress.h"

const char *const cli_evidence_names[3] = {"none", "weak", "strong"};

/* The shape families (profile.h): the built-in ones and the user's terms
 * with ${...} parameters, their members counted after the design's terms. */
static int make_families(const char *cmd, cli_diagnosis *dg, double f_q)
{
    const int t0 = dg->d.n_terms;
    bem_error err = {0};
    int n = bem_profile_builtin(dg->members, CLI_MAX_MEMBERS, t0, 1, f_q, &dg->prof);
    if (n < 0) {
        cli_msg(cmd, "too many shape members");
        return CLI_DATA;
    }
    for (int k = 0; k < dg->ts.n_family; k++) {
        int got;
        if (dg->prof.n_families == BEM_MAX_FAMILIES) {
            cli_msg(cmd, "--term: at most %d families", BEM_MAX_FAMILIES);
            return CLI_DATA;
        }
        bem_family *fa = &dg->prof.fam[dg->prof.n_families];
        if (bem_profile_expand(dg->ts.family[k], dg->members + n, CLI_MAX_MEMBERS - n, &got, t0 + n,
                               fa, &err) != BEM_OK) {
            cli_msg(cmd, "--term: %s", err.msg);
            return CLI_DATA;
        }
        dg->prof.n_families++;
        n += got;
    }
    dg->n_members = n;
    return CLI_OK;
}

/* The design widened by the member columns: the plain terms' columns (and
 * their instruments) copied, the members' left for the second pass. */
static int widen_design(const char *cmd, cli_diagnosis *dg)
{
    const size_t n = dg->d.n, t0 = (size_t)dg->d.n_terms, nt = t0 + (size_t)dg->n_members;
    const int nw = dg->d.iv ? 2 : 1; /* the columns, then their instruments */
    dg->all_terms = malloc((size_t)nw * n * nt * 3 * sizeof *dg->all_terms);
    const bem_family *chord = NULL;
    for (int f = 0; f < dg->prof.n_families; f++)
        if (dg->prof.fam[f].chord) chord = &dg->prof.fam[f];
    if (chord) dg->chord_sums = malloc((size_t)nw * n * (size_t)chord->n * 6 * sizeof *dg->chord_sums);
    if (!dg->all_terms || (chord && !dg->chord_sums)) {
        cli_msg(cmd, "out of memory");
        return CLI_DATA;
    }
    for (int w = 0; w < nw; w++) {
        const double *src = w ? dg->d.iv_terms : dg->d.terms;
        double *dst = dg->all_terms + (size_t)w * n * nt * 3;
        for (size_t i = 0; i < n && t0; i++) memcpy(dst + i * nt * 3, src + i * t0 * 3, t0 * 3 * sizeof *dst);
    }
    for (size_t k = 0; k < t0; k++) dg->all_names[k] = dg->d.term_names[k];
    for (int k = 0; k < dg->n_members; k++) dg->all_names[t0 + (size_t)k] = dg->members[k].name;
    dg->prof.chord_sums = dg->chord_sums;
    dg->prof.chord_iv_sums = chord && dg->d.iv ? dg->chord_sums + n * (size_t)chord->n * 6 : NULL;
    /* The copies replace the design's own columns, which go. */
    free(dg->term_buf);
    dg->term_buf = NULL;
    dg->d.terms = dg->all_terms;
    dg->d.iv_terms = dg->d.iv ? dg->all_terms + n * nt * 3 : NULL;
    dg->d.term_names = dg->all_names;
    dg->d.n_terms = (int)nt;
    return CLI_OK;
}

/* The second pass evaluates rows COV_BATCH at a time on the engine's
 * threads, each row whole by one thread's evaluators and written to its own
 * place, so that the results do not depend on the thread count; the calling
 * thread reads the next batch meanwhile. */
#define COV_BATCH 256

typedef struct {
    bem_engine *eng;       /* the covariates' engine (worker 0: the caller's) */
    bem_covariates *cv;
    bem_profile_eval *pe;
    size_t failed;         /* lowest failing row of this worker, or SIZE_MAX */
    bem_error err;
} cov_worker;

typedef struct {
    cov_worker *w;
    const bem_wingbeat *wb; /* the rows of the batch in progress */
    size_t base, n, nt, t0, nc;
    int fam, iv;
    double c_pa, c_d0;
    double *cov, *terms, *chord_sums;
} cov_job;

static void cov_one(void *ctx, int worker, size_t j)
{
    const cov_job *job = ctx;
    cov_worker *w = &job->w[worker];
    const size_t i = job->base + j, n = job->n;
    const bem_wingbeat *wb = &job->wb[j];
    bem_error err = {0};
    double *cols = job->terms + (i * job->nt + job->t0) * 3;
    double *chord = job->nc ? job->chord_sums + i * job->nc : NULL;
    bem_status st = bem_covariates_eval(w->cv, wb, job->c_pa, job->c_d0, job->cov + i * BEM_NCOV, &err);
    if (st == BEM_OK && job->fam && job->iv) /* with the frozen copy's, the instruments */
        st = bem_profile_eval_pair(w->pe, wb, cols, chord, cols + n * job->nt * 3,
                                   chord ? chord + n * job->nc : NULL, &err);
    else if (st == BEM_OK && job->fam)
        st = bem_profile_eval_wingbeat(w->pe, wb, cols, chord, &err);
    if (st != BEM_OK && i < w->failed) w->failed = i, w->err = err;
}

/* A batch of rows read for the second pass, and their lines. */
typedef struct {
    bem_wingbeat_batch b;
    long line[COV_BATCH];
    int end; /* the table ended with (or, beyond row n, before) this batch */
} cov_batch;

/* The rows of DATA from row i on (at most COV_BATCH) into cb; a row beyond
 * the n of the first pass, or too few, mean the table changed. */
static bem_status cov_read(const char *name, bem_input *in, size_t i, size_t n, cov_batch *cb,
                           bem_error *err)
{
    cb->b.n = 0;
    cb->end = 0;
    while (cb->b.n < COV_BATCH) {
        bem_row row;
        int got;
        bem_status st = bem_input_next(in, &row, &got, err);
        if (st != BEM_OK) return st;
        if (!got) {
            cb->end = 1;
            break;
        }
        if (i + cb->b.n >= n) break;
        cb->line[cb->b.n] = row.line;
        if (!bem_wingbeat_batch_push(&cb->b, &row.wb)) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    }
    if (cb->end ? i + cb->b.n != n : i + cb->b.n >= n && cb->b.n < COV_BATCH)
        return bem_error_set(err, BEM_ERR_FORMAT, "%s changed while it was read", name);
    return BEM_OK;
}

/* Second pass over the rows: the covariates of every wingbeat, in row
 * order, and the regressors of the shape families' members. The rows are
 * those of set when given (a study in memory), else SRC's read again. */
static int compute_covariates(const char *cmd, cli_source *src, const bem_wingbeat_set *set,
                              const cli_model_opts *mo, double c_pa, double c_d0, size_t n,
                              double *cov, cli_diagnosis *fam, cli_progress *pr)
{
    /* fam NULL (time-resolved rows): covariates only, no shape families. */
    cli_diagnosis none = {0}, *dg = fam ? fam : &none;
    bem_wing_shape shape;
    bem_engine *eng = cli_engine(cmd, mo, &shape);
    if (!eng) return CLI_DATA;
    bem_error err = {0};
    int rc = fam ? make_families(cmd, dg, bem_engine_options(eng)->f_q) : CLI_OK;
    const size_t t0 = (size_t)dg->d.n_terms;
    if (rc == CLI_OK && fam) rc = widen_design(cmd, dg);
    const bem_family *chord = NULL;
    for (int f = 0; f < dg->prof.n_families; f++)
        if (dg->prof.fam[f].chord) chord = &dg->prof.fam[f];
    const int nth = bem_engine_options(eng)->threads;
    bem_options one = *bem_engine_options(eng);
    one.threads = 1;
    cov_worker *w = calloc((size_t)nth, sizeof *w);
    bem_workers *pool = rc == CLI_OK && w ? bem_workers_new(nth, &err) : NULL;
    cov_batch *cb = calloc(2, sizeof *cb);
    bem_input *in = NULL;
    if (rc == CLI_OK && (!w || !cb)) rc = (cli_msg(cmd, "out of memory"), CLI_DATA);
    else if (rc == CLI_OK && !pool) rc = cli_fail(cmd, &err);
    for (int k = 0; rc == CLI_OK && k < nth; k++) {
        w[k].failed = SIZE_MAX;
        w[k].eng = k ? bem_engine_new(&one, &shape, &err) : eng;
        w[k].pe = w[k].eng ? bem_profile_eval_new(&one, &shape, dg->members, dg->n_members, chord, &err) : NULL;
        w[k].cv = w[k].pe ? bem_covariates_new(w[k].eng, bem_wing_shape_mean_chord(&shape), &err) : NULL;
        if (!w[k].cv) rc = cli_fail(cmd, &err);
    }
    if (rc == CLI_OK && set && set->n != n) {
        cli_msg(cmd, "%s: %zu wingbeats in memory for %zu rows", src->name, set->n, n);
        rc = CLI_DATA;
    }
    if (rc == CLI_OK && !set && !(in = bem_input_open(src->path, NULL, NULL, &err))) rc = cli_source_fail(src, &err);
    cov_job job = {w, NULL, 0, n, (size_t)dg->d.n_terms, t0, chord ? (size_t)chord->n * 6 : 0,
                   fam != NULL, dg->d.iv != NULL, c_pa, c_d0, cov, dg->all_terms, dg->chord_sums};
    for (int k = 0; cb && k < 2; k++) cb[k].b.cap = COV_BATCH;
    if (rc == CLI_OK && in && cov_read(src->name, in, 0, n, &cb[0], &err) != BEM_OK) rc = cli_source_fail(src, &err);
    for (size_t i = 0, cur = 0; rc == CLI_OK && i < n;) {
        /* This batch on the workers while the next one is read; a row that
         * fails in it comes before anything wrong in the next. */
        const size_t rows = in ? cb[cur].b.n : (n - i < COV_BATCH ? n - i : COV_BATCH);
        if (!rows) break;
        job.wb = in ? cb[cur].b.wb : set->wb + i;
        job.base = i;
        bem_workers_start(pool, rows, cov_one, &job);
        bem_status next = BEM_OK;
        cb[1 - cur].b.n = 0;
        if (in && !cb[cur].end) next = cov_read(src->name, in, i + rows, n, &cb[1 - cur], &err);
        bem_workers_wait(pool);
        int bad = -1;
        for (int k = 0; k < nth; k++)
            if (w[k].failed != SIZE_MAX && (bad < 0 || w[k].failed < w[bad].failed)) bad = k;
        if (bad >= 0) {
            if (in) cli_msg(cmd, "%s:%ld: %s", src->name, cb[cur].line[w[bad].failed - i], w[bad].err.msg);
            else cli_msg(cmd, "%s: wingbeat %zu: %s", src->name, w[bad].failed + 1, w[bad].err.msg);
            rc = CLI_DATA;
        } else if (next != BEM_OK) {
            rc = cli_source_fail(src, &err);
        }
        i += rows;
        cli_progress_cb(pr, i);
        cur = 1 - cur;
    }
    for (int k = 0; w && k < nth; k++) {
        bem_profile_eval_free(w[k].pe);
        bem_covariates_free(w[k].cv);
        if (k) bem_engine_free(w[k].eng);
    }
    bem_workers_free(pool);
    for (int k = 0; cb && k < 2; k++) bem_wingbeat_batch_free(&cb[k].b);
    BEM_FREE(w, cb);
    bem_input_close(in);
    bem_engine_free(eng);
    bem_wing_shape_free(&shape);
    return rc;
}

/* Mean residual (body axes) per phase of flight. */
static void phase_table(cli_diagnosis *dg)
{
    const bem_design *d = &dg->d;
    double s[BEM_NPHASE][3] = {{0}}, ss[BEM_NPHASE][3] = {{0}};
    size_t c[BEM_NPHASE] = {0};
    for (size_t i = 0; i < d->n; i++) {
        bem_phase ph = bem_flight_phase(d->cov + i * BEM_NCOV);
        double pred[3], e[3], eb[3];
        bem_fit_predict(d, &dg->base, &dg->f0, i, pred);
        for (int ax = 0; ax < 3; ax++) e[ax] = d->sums[i].fmeas[ax] - pred[ax];
        bem_lab_to_body(d->sums[i].att_mean, e, eb);
        c[ph]++;
        for (int ax = 0; ax < 3; ax++) s[ph][ax] += eb[ax], ss[ph][ax] += eb[ax] * eb[ax];
    }
    for (int ph = 0; ph < BEM_NPHASE; ph++) {
        dg->phase_n[ph] = c[ph];
        for (int ax = 0; ax < 3; ax++) {
            double n = (double)c[ph], m = n > 0 ? s[ph][ax] / n : (double)NAN;
            double var = n > 1 ? (ss[ph][ax] - n * m * m) / (n - 1) : (double)NAN;
            dg->phase_res[ph][ax] = m;
            dg->phase_se[ph][ax] = n > 1 ? sqrt(fmax(var, 0.0) / n) : (double)NAN;
        }
    }
}

int cli_diagnosis_run(const char *cmd, cli_source *src, const cli_study *study,
                      const cli_model_opts *mo, const bem_model *spec, cli_terms *ts,
                      const char *steps, int folds, uint64_t seed, int max_steps, int quiet,
                      cli_diagnosis *dg)
{
    memset(dg, 0, sizeof *dg);
    dg->ts = *ts;
    memset(ts, 0, sizeof *ts);
    for (int k = 0; k < dg->ts.n; k++) dg->ts.names[k] = dg->ts.t[k].name;
    cli_terms_add_catalogue(&dg->ts);
    dg->steps = steps;
    /* The study's sums carry the terms already; step rows are loaded here. */
    dg->ds = study && !steps ? &study->ds : &dg->own_ds;
    int rc = study && !steps ? cli_design_of(cmd, dg->ds, &dg->ts, &dg->d, &dg->term_buf)
                             : cli_load_design(cmd, src, mo, &dg->ts, spec->estimator, steps,
                                               NULL, quiet, &dg->own_ds, &dg->d, &dg->term_buf,
                                               &dg->tr);
    if (rc != CLI_OK) return rc;
    const bem_wingbeat_set *set = study ? &study->set : NULL;
    bem_error err = {0};
    dg->cov = malloc(dg->ds->n * BEM_NCOV * sizeof *dg->cov);
    if (!dg->cov) {
        cli_msg(cmd, "out of memory");
        return CLI_DATA;
    }
    dg->base = *spec;
    dg->folds = folds < (int)dg->ds->n_seq ? folds : (int)dg->ds->n_seq;
    if (bem_fit_model(&dg->d, &dg->base, NULL, &dg->f0, &err) != BEM_OK ||
        bem_fit_cross_validate(&dg->d, &dg->base, dg->folds, seed, &dg->f0, &err) != BEM_OK)
        return cli_fail(cmd, &err);
    /* At paper size each stage takes minutes: lines when one runs long. */
    cli_progress pr;
    cli_progress_init(&pr, cmd, quiet);
    cli_progress_begin(&pr, "covariates and shape families", steps ? dg->tr.n_table : dg->ds->n);
    if (steps) { /* per wingbeat of the table, then each step gets its wingbeat's */
        const size_t nt = dg->tr.n_table;
        double *wcov = malloc((nt ? nt : 1) * BEM_NCOV * sizeof *wcov);
        rc = wcov ? compute_covariates(cmd, src, set, mo, dg->f0.c_pa, dg->f0.c_d0, nt, wcov, NULL, &pr)
                  : (cli_msg(cmd, "out of memory"), CLI_DATA);
        for (size_t i = 0; rc == CLI_OK && i < dg->ds->n; i++)
            memcpy(dg->cov + i * BEM_NCOV, wcov + dg->tr.row[i] * BEM_NCOV,
                   BEM_NCOV * sizeof *wcov);
        free(wcov);
    } else {
        rc = compute_covariates(cmd, src, set, mo, dg->f0.c_pa, dg->f0.c_d0, dg->ds->n, dg->cov, dg, &pr);
    }
    cli_progress_done(&pr);
    if (rc != CLI_OK) return rc;
    for (int k = 0; k < BEM_NCOV; k++) dg->cov_names[k] = bem_covariate_name((bem_covariate)k);
    dg->d.n_cov = BEM_NCOV;
    dg->d.cov_names = dg->cov_names;
    dg->d.cov = dg->cov;
    dg->screen = dg->sw.screen[0];
    cli_progress_begin(&pr, "screening the candidate terms and forward selection", 0);
    bem_workers *pool = bem_workers_new(mo->opt.threads, &err);
    if (!pool) return cli_fail(cmd, &err);
    const bem_status sw_st =
        bem_design_stepwise(&dg->d, &dg->base, dg->folds, seed, max_steps, &dg->prof, pool, &dg->sw, &err);
    bem_workers_free(pool);
    if (sw_st != BEM_OK ||
        bem_design_covariates(&dg->d, &dg->base, &dg->f0, dg->cov_rank, &err) != BEM_OK ||
        bem_design_residual_bins(&dg->d, &dg->base, &dg->f0, BEM_BIN_MEASURED, dg->bins, &err) !=
            BEM_OK ||
        bem_design_residual_bins(&dg->d, &dg->base, &dg->f0, BEM_BIN_MODEL, dg->model_bins, &err) !=
            BEM_OK ||
        bem_design_residual_bins(&dg->d, &dg->base, &dg->f0, dg->cov_rank[0].cov, dg->top_bins,
                                 &err) != BEM_OK)
        return cli_fail(cmd, &err);
    cli_progress_done(&pr);
    phase_table(dg);
    return CLI_OK;
}

void cli_diagnosis_free(cli_diagnosis *dg)
{
    for (int k = 0; k < dg->n_members; k++) bem_term_clear(&dg->members[k]);
    BEM_FREE(dg->all_terms, dg->chord_sums, dg->term_buf, dg->cov);
    bem_tr_info_free(&dg->tr);
    bem_dataset_free(&dg->own_ds);
    cli_terms_free(&dg->ts);
}

const char *cli_row_name(const cli_diagnosis *dg, const bem_screen_row *r)
{
    return r->term >= 0 ? dg->d.term_names[r->term] : dg->prof.fam[r->family].name;
}

void cli_diagnosis_model_text(const cli_diagnosis *dg, const bem_model *m, double f_q, char *buf,
                              size_t size)
{
    size_t len = bem_model_format(m, dg->d.term_names, buf, size);
    if (isfinite(f_q) && len < size) snprintf(buf + len, size - len, "+chord(f_q=%.2f)", f_q);
}

void cli_diagnosis_selected(const cli_diagnosis *dg, char *buf, size_t size)
{
    cli_diagnosis_model_text(dg, &dg->sw.selected, dg->sw.f_q, buf, size);
}

void cli_diagnosis_verdict_line(const cli_diagnosis *dg, char *buf, size_t size)
{
    const bem_screen_row *top = &dg->screen[0];
    const char *name = cli_row_name(dg, top);
    if (dg->sw.n_steps > 0) {
        size_t len = 0;
        cli_diagnosis_selected(dg, buf, size);
        len = strlen(buf);
        for (int k = 0; k < dg->sw.n_steps && len < size; k++) {
            const bem_screen_row *s = &dg->sw.step[k].row;
            len += (size_t)snprintf(buf + len, size - len,
                                    "%s%s %.3g \xc2\xb1 %.2g (CV MSE -%.2f %%, z %.1f%s)",
                                    k ? "; " : ": ", cli_row_name(dg, s), s->coef, s->se,
                                    s->cv_gain_pct, s->cv_z,
                                    s->sign_opposite ? ", sign opposite to its physics" : "");
        }
    } else if (top->evidence == 1)
        snprintf(buf, size, "%s, weakly (CV MSE -%.2f %%, z %.1f)", name, top->cv_gain_pct, top->cv_z);
    else
        snprintf(buf, size, "none beyond noise (best: %s, CV gain %.2f %%, z %.1f)", name,
                 top->cv_gain_pct, top->cv_z);
}
