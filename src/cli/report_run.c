/* Every analysis `bemfit report` shows, each run once on the data set
 * (report.h): fit, subsampling, chord scan, ablations, the hovering
 * wingbeat in detail, polars, discretisation, the missing-effect screen. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "report.h"

void report_results_free(report_results *r)
{
    bem_subsample_free(&r->sub);
    bem_ablation_free(r->abl);
    bem_chordscan_free(&r->scan);
    bem_wingbeat_set_free(&r->hover);
    bem_kin_density_free(&r->density);
    bem_hover_detail_free(&r->hd);
    free(r->cov_own);
    if (r->dg) cli_diagnosis_free(r->dg);
    free(r->dg);
    cli_study_free(&r->s);
    cli_study_free(&r->trs);
    bem_tr_info_free(&r->tr);
}

const bem_dataset *report_fit_rows(const report_results *r)
{
    return r->steps ? &r->trs.ds : &r->s.ds;
}

static void stage(cli_progress *pr, int k, int n, const char *what, size_t total)
{
    char buf[160];
    snprintf(buf, sizeof buf, "[%d/%d] %s", k, n, what);
    cli_progress_stage(pr, buf, total);
}

int report_run(const char *cmd, const char *data, const cli_model_opts *mo,
               const cli_wingbeat_sel *sel, double chord_step, bem_estimator est, int quiet,
               report_results *r)
{
    bem_error err = {0};
    /* Time-resolved rows by plain least squares, as fit does (docs/time-resolved.md). */
    if (r->steps) est = BEM_EST_OLS;
    const bem_model full = {.estimator = est};
    cli_progress pr;
    cli_progress_init(&pr, cmd, quiet);
    const int N = 8;
    stage(&pr, 1, N, "reading the data", 0);
    /* One reading for every section: the sums carry the screen's catalogue
     * terms, and its second pass takes the kinematics from memory. Step rows
     * are the screen's own design, loaded there. */
    cli_terms cand = {0};
    cli_terms_add_catalogue(&cand);
    if (cli_study_load_terms(cmd, data, mo, CLI_LOAD_BOTH, r->steps ? NULL : &cand, quiet, &r->s) !=
        CLI_OK)
        return 0;
    if (r->steps &&
        cli_study_load_steps(cmd, &r->s.src, r->steps, mo, quiet, &r->trs, &r->tr) != CLI_OK)
        return 0;
    if (r->sequence && bem_dataset_sequence(&r->s.ds, r->sequence) < 0) { /* before the analyses */
        cli_msg(cmd, "%s: no flight sequence '%s'", r->s.src.name, r->sequence);
        return 0;
    }
    const int kin = cli_study_has_kinematics(&r->s);
    const bem_dataset *rows = report_fit_rows(r);
    stage(&pr, 2, N, "fitting the model", 0);
    if (bem_fit_dataset(rows, &full, &r->fit, &err) != BEM_OK) goto fail;
    char what[128];
    snprintf(what, sizeof what, "subsampling (%ld draws)", r->so.draws);
    stage(&pr, 3, N, what, 0);
    if (bem_subsample_model(rows, &full, &r->so, &r->sub, &err) != BEM_OK) goto fail;
    bem_ablation_opts ao = {r->s.mo.opt, &r->s.shape, r->so, (double)NAN, est};
    if (r->steps) {
        stage(&pr, 4, N, "chord scan skipped: it refits stroke averages, not time-resolved rows", 0);
    } else if (kin) {
        stage(&pr, 4, N, "chord scan (two passes)", 2 * r->s.ds.n);
        if (bem_chordscan_run(r->s.ds.n, r->s.set.wb, &r->s.mo.opt, &r->s.shape, chord_step, 1,
                              cli_progress_cb, &pr, &r->scan, &err) != BEM_OK)
            goto fail;
        cli_progress_done(&pr);
        r->have_scan = 1;
        ao.chord_opt = r->scan.opt.f;
    } else {
        stage(&pr, 4, N, "chord scan skipped: a sums table has no kinematics", 0);
    }
    /* On step rows only the model ablations: the kinematic ones recompute sums. */
    const int kin_abl = kin && !r->steps;
    stage(&pr, 5, N, "ablations", kin_abl ? 3 * r->s.ds.n : 0);
    if (bem_ablation_run(rows, kin_abl ? r->s.set.wb : NULL, &ao, cli_progress_cb, &pr, r->abl,
                         &err) != BEM_OK)
        goto fail;
    cli_progress_done(&pr);

    stage(&pr, 6, N, "hovering wingbeat: histories, span, polars, convergence", 0);
    if (cli_load_wingbeat(cmd, sel, &r->hover) != CLI_OK) return 0;
    const bem_options *o = &r->s.mo.opt;
    bem_engine *eng = bem_engine_new(o, &r->s.shape, &err);
    if (!eng) goto fail;
    const bem_wingbeat *wb = &r->hover.wb[0];
    bem_status st = bem_hover_detail_run(eng, wb, r->fit.c_pa, r->fit.c_d0,
                                         r->sub.p == 2 ? r->sub.cov : NULL,
                                         BEM_HOVER_SPAN | BEM_HOVER_ANIMATION, &r->hd, &err);
    if (st == BEM_OK && kin) {
        /* One pass of histories for both: the density's angles are those
         * at any coefficients. */
        r->alpha_all = (bem_alpha_hist){0};
        st = bem_kin_density_run(eng, r->s.ds.n, r->s.set.wb, wb, r->fit.c_pa, r->fit.c_d0,
                                 &r->alpha_all, &r->density, &err);
        bem_alpha_hist_summary(&r->alpha_all, &r->below45_all, &r->mode_all);
        r->have_alpha_all = r->have_density = st == BEM_OK;
    }
    bem_engine_free(eng);
    if (st != BEM_OK) goto fail;
    bem_polar(r->fit.c_pa, r->fit.c_d0, r->sub.cov, BEM_POLAR_POINTS, r->polar);
    if (bem_convergence_run(wb, &r->s.shape, o, r->fit.c_pa, r->fit.c_d0, bem_conv_elements,
                            BEM_CONV_GRID, bem_conv_steps, BEM_CONV_GRID, r->conv_el, r->conv_st, &err) != BEM_OK)
        goto fail;
    /* The screen's second pass takes the study's kinematics; a sums table
     * has none and skips it, and says so. */
    if (rows->n_seq < 2) {
        /* A single robotic-wing cycle: one cluster, no cross-validation. */
        stage(&pr, 7, N, "screen skipped: its cross-validation needs at least 2 clusters", 0);
    } else if (kin) {
        stage(&pr, 7, N, "screening candidate terms (diagnose)", 0);
        const bem_model base = {.estimator = est};
        r->dg = calloc(1, sizeof *r->dg);
        if (!r->dg || cli_diagnosis_run(cmd, &r->s.src, &r->s, mo, &base, &cand, r->steps, CLI_CV_FOLDS,
                                        CLI_CV_SEED, BEM_STEPWISE_MAX, 1, r->dg) != CLI_OK) {
            cli_progress_done(&pr);
            return 0;
        }
    } else {
        stage(&pr, 7, N, "screen skipped: it needs the kinematics of a wingbeat table", 0);
    }
    /* Fig. 13 reads the tip separations and amplitudes the screen computed,
     * or computes them when it did not run. */
    if (r->dg) r->cov = r->dg->cov;
    else if (kin && !(r->cov = r->cov_own = fig_covariates(&r->s, r->fit.c_pa, r->fit.c_d0, &err)))
        goto fail;
    stage(&pr, 8, N, "writing the page", 0);
    return 1;
fail:
    cli_progress_done(&pr);
    cli_fail(cmd, &err);
    return 0;
}
