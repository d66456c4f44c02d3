/* The diagnosis of a data set, shared by `bemfit diagnose` and `bemfit report`. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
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
    dg->d.terms = dg->all_terms;
    dg->d.iv_terms = dg->d.iv ? dg->all_terms + n * nt * 3 : NULL;
    dg->d.term_names = dg->all_names;
    dg->d.n_terms = (int)nt;
    return CLI_OK;
}

/* Second pass over DATA: the covariates of every wingbeat, in row order, and
 * the regressors of the shape families' members. */
static int compute_covariates(const char *cmd, const char *data, const cli_model_opts *mo, double c_pa,
                              double c_d0, size_t n, double *cov, cli_diagnosis *fam,
                              cli_progress *pr)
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
    const size_t nt = (size_t)dg->d.n_terms;
    bem_profile_eval *pe = rc == CLI_OK ? bem_profile_eval_new(bem_engine_options(eng), &shape,
                                                               dg->members, dg->n_members, chord, &err)
                                        : NULL;
    if (rc == CLI_OK && !pe) cli_fail(cmd, &err);
    rc = CLI_DATA;
    bem_covariates *cv = pe ? bem_covariates_new(eng, bem_wing_shape_mean_chord(&shape), &err) : NULL;
    bem_input *in = cv ? bem_input_open(data, NULL, NULL, &err) : NULL;
    if (!in) {
        cli_fail(cmd, &err);
        goto done;
    }
    for (size_t i = 0;; i++) {
        bem_row row;
        int got;
        if (bem_input_next(in, &row, &got, &err) != BEM_OK) {
            cli_fail(cmd, &err);
            goto done;
        }
        if (!got || i >= n) {
            if (got || i != n) cli_msg(cmd, "%s changed while it was read", data);
            else rc = CLI_OK;
            break;
        }
        cli_progress_cb(pr, i);
        const size_t nc = chord ? (size_t)chord->n * 6 : 0;
        if (bem_covariates_eval(cv, &row.wb, c_pa, c_d0, cov + i * BEM_NCOV, &err) != BEM_OK ||
            (fam && bem_profile_eval_wingbeat(pe, &row.wb, dg->all_terms + (i * nt + t0) * 3,
                                              chord ? dg->chord_sums + i * nc : NULL, &err) != BEM_OK) ||
            (fam && dg->d.iv &&
             bem_profile_eval_frozen(pe, &row.wb, dg->all_terms + (n * nt + i * nt + t0) * 3,
                                     chord ? dg->chord_sums + (n + i) * nc : NULL, &err) != BEM_OK)) {
            cli_msg(cmd, "%s:%ld: %s", bem_input_name(in), row.line, err.msg);
            goto done;
        }
    }
done:
    bem_profile_eval_free(pe);
    bem_input_close(in);
    bem_covariates_free(cv);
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

int cli_diagnosis_run(const char *cmd, const char *data, const cli_model_opts *mo,
                      const bem_model *spec, cli_terms *ts, const char *steps, int folds,
                      uint64_t seed, int max_steps, int quiet, cli_diagnosis *dg)
{
    memset(dg, 0, sizeof *dg);
    dg->ts = *ts;
    memset(ts, 0, sizeof *ts);
    for (int k = 0; k < dg->ts.n; k++) dg->ts.names[k] = dg->ts.t[k].name;
    cli_terms_add_catalogue(&dg->ts);
    dg->steps = steps;
    int rc = cli_load_design(cmd, data, mo, &dg->ts, steps, NULL, quiet, &dg->ds, &dg->d,
                             &dg->term_buf, &dg->tr);
    if (rc != CLI_OK) return rc;
    bem_error err = {0};
    dg->cov = malloc(dg->ds.n * BEM_NCOV * sizeof *dg->cov);
    if (!dg->cov) {
        cli_msg(cmd, "out of memory");
        return CLI_DATA;
    }
    dg->base = *spec;
    dg->folds = folds < (int)dg->ds.n_seq ? folds : (int)dg->ds.n_seq;
    if (bem_fit_model(&dg->d, &dg->base, NULL, &dg->f0, &err) != BEM_OK ||
        bem_fit_cross_validate(&dg->d, &dg->base, dg->folds, seed, &dg->f0, &err) != BEM_OK)
        return cli_fail(cmd, &err);
    /* At paper size each stage takes minutes: lines when one runs long. */
    cli_progress pr;
    cli_progress_init(&pr, cmd, quiet);
    cli_progress_begin(&pr, "covariates and shape families", steps ? dg->tr.n_table : dg->ds.n);
    if (steps) { /* per wingbeat of the table, then each step gets its wingbeat's */
        const size_t nt = dg->tr.n_table;
        double *wcov = malloc((nt ? nt : 1) * BEM_NCOV * sizeof *wcov);
        rc = wcov ? compute_covariates(cmd, data, mo, dg->f0.c_pa, dg->f0.c_d0, nt, wcov, NULL, &pr)
                  : (cli_msg(cmd, "out of memory"), CLI_DATA);
        for (size_t i = 0; rc == CLI_OK && i < dg->ds.n; i++)
            memcpy(dg->cov + i * BEM_NCOV, wcov + dg->tr.row[i] * BEM_NCOV,
                   BEM_NCOV * sizeof *wcov);
        free(wcov);
    } else {
        rc = compute_covariates(cmd, data, mo, dg->f0.c_pa, dg->f0.c_d0, dg->ds.n, dg->cov, dg, &pr);
    }
    cli_progress_done(&pr);
    if (rc != CLI_OK) return rc;
    for (int k = 0; k < BEM_NCOV; k++) dg->cov_names[k] = bem_covariate_name((bem_covariate)k);
    dg->d.n_cov = BEM_NCOV;
    dg->d.cov_names = dg->cov_names;
    dg->d.cov = dg->cov;
    dg->screen = dg->sw.screen[0];
    cli_progress_begin(&pr, "screening the candidate terms and forward selection", 0);
    if (bem_design_stepwise(&dg->d, &dg->base, dg->folds, seed, max_steps, &dg->prof, &dg->sw, &err) !=
            BEM_OK ||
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
    bem_dataset_free(&dg->ds);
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
