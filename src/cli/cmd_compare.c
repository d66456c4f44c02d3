/* bemfit compare: models side by side, so the error can be seen to fall as
 * terms are added (docs/diagnose.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/fit/design.h"
#include "bemfit/fit/model.h"
#include "bemfit/io/dataset.h"
#include "cli.h"
#include "commands.h"
#include "groups.h"

static const char usage[] =
    "Usage: bemfit compare [OPTIONS] --model SPEC [--model SPEC ...] DATA\n"
    "\n"
    "Fit each model and print one table: parameters, coefficients +/- clustered s.e.,\n"
    "MSE and its change from the previous row, the cross-validated MSE (whole flight\n"
    "sequences held out), AIC, BIC and R^2 per body axis. A model SPEC is 'base'\n"
    "followed by '+'-separated terms: catalogue effects ({effects}),\n"
    "NAME=fixed, or names of user terms defined with --term; e.g. --model base\n"
    "--model base+clapfling --model 'base+clapfling+myterm'. 'base-d0' and 'base-am'\n"
    "drop C_D0 or Sigma_A from the base.\n";

static const cli_use uses[] = {{&cli_model_spec_group, NULL},
                               {&cli_tr_group, NULL},
                               {&cli_model_flags_group, "--no-drag-offset --no-added-mass"},
                               {&cli_output_group, "--output --svg"},
                               {&cli_cv_group, NULL},
                               CLI_FIT_USES};
const cli_command cmd_compare_command = {
    "compare", cmd_compare, "models side by side: watch the error fall as terms are added",
    usage, CLI_USES(uses), 1, NULL, "a wingbeat table"};


typedef struct {
    const char *spec;
    bem_model m;
    bem_fit f;
} model_row;

/* Resolve a model SPEC against the terms (bem_model_parse), first adding
 * the terms it names that are not defined yet, which only catalogue
 * effects may be (cli_terms_add says so otherwise). */
static int parse_model(const char *cmd, const char *spec, cli_terms *ts, bem_model *m)
{
    bem_error err = {0};
    bem_model_names names;
    if (bem_model_names_of(spec, &names, &err) != BEM_OK) goto bad;
    for (int q = 0; q < names.n; q++) {
        int k = 0;
        while (k < ts->n && strcmp(ts->t[k].name, names.name[q])) k++;
        if (k == ts->n && !cli_terms_add(cmd, ts, names.name[q])) return 0;
    }
    if (bem_model_parse(spec, ts->names, ts->n, m, &err) == BEM_OK) return 1;
bad:
    cli_usage_error(cmd, "--model '%s': %s", spec, err.msg);
    return 0;
}

static void print_table(const char *data, const bem_dataset *ds, const bem_design *d,
                        const model_row *rows, int n, int folds)
{
    printf("bemfit compare: %s\n  %zu wingbeats, %zu flight sequences; %d-fold cross-validation "
           "by sequence\n\n",
           cli_data_name(data), ds->n, ds->n_seq, folds);
    printf("  %2s  %-30s %2s %11s %8s %11s %8s %10s %10s %6s %6s %6s\n", "#", "model", "k",
           "MSE/mN^2", "change", "CV MSE", "change", "AIC", "BIC", "R2 x_b", "y_b", "z_b");
    for (int r = 0; r < n; r++) {
        const bem_fit *f = &rows[r].f;
        char ch[2][32] = {"-", "-"};
        if (r > 0) {
            snprintf(ch[0], 32, "%+.2f%%", 100 * (f->mse - rows[r - 1].f.mse) / rows[r - 1].f.mse);
            snprintf(ch[1], 32, "%+.2f%%",
                     100 * (f->cv_mse - rows[r - 1].f.cv_mse) / rows[r - 1].f.cv_mse);
        }
        printf("  %2d  %-30.30s %2d %11.5g %8s %11.5g %8s %10.1f %10.1f %5.1f%% %5.1f%% %5.1f%%\n",
               r + 1, rows[r].spec, f->p_free, f->mse, ch[0], f->cv_mse, ch[1], f->aic, f->bic,
               100 * f->axis[0].r2, 100 * f->axis[1].r2, 100 * f->axis[2].r2);
        printf("      C_Pa %.4f +/- %.4f", f->c_pa, f->se_cluster[0]);
        if (!rows[r].m.no_drag_offset) {
            if (f->clamped[1]) printf(", C_D0 0 (at its bound)");
            else printf(", C_D0 %.4f +/- %.4f", f->c_d0, f->se_cluster[1]);
        }
        for (int k = 0; k < rows[r].m.n_terms; k++) {
            const char *name = d->term_names[rows[r].m.term[k]];
            if (rows[r].m.fixed[k]) printf(", %s %.4g (fixed)", name, f->coef_term[k]);
            else printf(", %s %.4g +/- %.3g", name, f->coef_term[k], f->se_term[k]);
        }
        printf("\n");
    }
    printf("\n  (change: from the row above; CV MSE: error on held-out sequences, the honest\n"
           "  measure of a gain; AIC/BIC treat wingbeats as independent, which they are not\n"
           "  within a sequence, so they overstate the evidence)\n");
}

static void print_json(const bem_design *d, const model_row *rows, int n)
{
    cli_json j;
    cli_json_begin(&j, stdout);
    cli_json_array(&j, "models");
    for (int r = 0; r < n; r++) {
        const bem_fit *f = &rows[r].f;
        cli_json_object(&j, NULL);
        cli_json_str(&j, "model", rows[r].spec);
        cli_json_int(&j, "parameters", f->p_free);
        cli_json_object(&j, "coefficients");
        for (int k = -2; k < rows[r].m.n_terms; k++) { /* -2: C_Pa, -1: C_D0, then terms */
            cli_estimate e = {0};
            const int fixed = k == -1 ? rows[r].m.no_drag_offset : k >= 0 && rows[r].m.fixed[k];
            cli_est_set(&e, CLI_E_VALUE, k == -2 ? f->c_pa : k == -1 ? f->c_d0 : f->coef_term[k]);
            if (fixed) {
                cli_est_set(&e, CLI_E_FIXED, 1);
            } else {
                const int bound = k == -1 && f->clamped[BEM_COEF_D0];
                cli_est_set(&e, CLI_E_SE, bound ? (double)NAN
                                                : k < 0 ? f->se_cluster[k + 2] : f->se_term[k]);
                if (k == -1) cli_est_set(&e, CLI_E_AT_BOUND, bound);
            }
            cli_json_estimate(&j, k < 0 ? cli_coef_name[k + 2] : d->term_names[rows[r].m.term[k]], &e);
        }
        cli_json_close(&j);
        cli_json_num(&j, "MSE_mN2", f->mse);
        cli_json_num(&j, "CV_MSE_mN2", f->cv_mse);
        cli_json_num(&j, "AIC", f->aic);
        cli_json_num(&j, "BIC", f->bic);
        cli_axes ax = {0};
        for (int q = 0; q < 3; q++) cli_axes_set(&ax, q, CLI_A_R2, f->axis[q].r2);
        cli_json_body_axes(&j, &ax);
        cli_json_close(&j);
    }
    cli_json_close(&j);
    cli_json_end(&j);
}

int cmd_compare(char *cmd, cli_opts *o, void *arg)
{
    (void)arg; /* no options of its own */
    model_row *rows = NULL;
    int rc = CLI_USAGE;
    const char *data = o->p.data, *const *specs = o->model.models;
    const int n_models = o->model.n_models, json = o->out.json, quiet = o->p.quiet;
    const long folds = o->cv.folds;
    const uint64_t seed = o->cv.seed;
    cli_terms *ts = &o->model.terms;
    if (!n_models) {
        cli_usage_error(cmd, "no --model given (e.g. --model base --model base+clapfling)");
        goto out;
    }
    rows = calloc((size_t)n_models, sizeof *rows);
    if (!rows) {
        cli_msg(cmd, "out of memory");
        rc = CLI_DATA;
        goto out;
    }
    for (int r = 0; r < n_models; r++) {
        rows[r].spec = specs[r];
        if (!parse_model(cmd, specs[r], ts, &rows[r].m)) goto out;
        /* Time-resolved rows come from tethered or robotic wings, whose
         * body does not respond to the force: plain least squares. */
        rows[r].m.estimator = o->tr.steps ? BEM_EST_OLS : o->est;
    }
    bem_dataset ds;
    bem_design d;
    double *term_buf = NULL;
    cli_source src;
    cli_source_once(cmd, data, &src);
    rc = cli_load_design(cmd, &src, &o->mo, ts, o->est, o->tr.steps, NULL, quiet, &ds, &d,
                         &term_buf, NULL);
    if (rc != CLI_OK) goto out;
    rc = CLI_DATA;
    bem_error err = {0};
    const int k_folds = (int)(folds < (long)ds.n_seq ? folds : (long)ds.n_seq);
    for (int r = 0; r < n_models; r++)
        if (bem_fit_model(&d, &rows[r].m, NULL, &rows[r].f, &err) != BEM_OK ||
            bem_fit_cross_validate(&d, &rows[r].m, k_folds, (uint64_t)seed, &rows[r].f, &err) !=
                BEM_OK) {
            cli_msg(cmd, "model '%s': %s", specs[r], err.msg);
            goto done;
        }
    if (n_models && rows[0].f.fallback && !quiet) cli_warn((void *)cmd, rows[0].f.fallback);
    if (json) print_json(&d, rows, n_models);
    else print_table(data, &ds, &d, rows, n_models, k_folds);
    rc = CLI_OK;
done:
    free(term_buf);
    bem_dataset_free(&ds);
out:
    free(rows);
    return rc;
}
