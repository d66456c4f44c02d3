/* bemfit fit: the two-coefficient least-squares fit of MODEL.md §7. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/groups.h"
#include "bemfit/core/error.h"
#include "bemfit/fit/design.h"
#include "bemfit/fit/lsq.h"
#include "bemfit/fit/model.h"
#include "bemfit/io/dataset.h"
#include "bemfit/io/table.h"
#include "cli.h"
#include "commands.h"
#include "groups.h"

static const char usage[] =
    "Usage: bemfit fit [OPTIONS] DATA\n"
    "\n"
    "Fit  F_meas - Sigma_A = C_Pa Sigma_Pa + C_D0 Sigma_D0 + eps  over the three lab\n"
    "axes of every wingbeat, with C_D0 >= 0 enforced. By default (--estimator ivqd)\n"
    "by instrumental variables predetermined at the start of each wingbeat,\n"
    "quasi-differenced along each sequence: the body's response to the unmodelled\n"
    "force biases plain least squares (docs/statistics.md), which --estimator ols\n"
    "gives (the paper's fit, QR + SVD through LAPACK); the OLS row is shown too when\n"
    "it differs by more than 0.5 s.e. DATA is a wingbeat table or a sums table\n"
    "written by 'bemfit sums' (detected from the header; one without instrument\n"
    "columns is fitted by OLS, with a warning). Prints the coefficients with\n"
    "standard errors clustered by flight sequence and naive ones, 95 % intervals\n"
    "(one-sided [0, upper] for C_D0 at its bound), the MSE (mN^2) and, per body\n"
    "axis, slope, intercept and R^2 of fitted on measured force.\n"
    "With --time-resolved STEPS the same model is fitted to the forces measured at\n"
    "single steps of the wingbeats (docs/time-resolved.md): three rows per step, the\n"
    "terms evaluated at each step's phase, errors clustered by wingbeat. With\n"
    "--moments too the step table's measured moments Mx_uNm, My_uNm, Mz_uNm (body\n"
    "axes, about --moment-about) are fitted jointly: three moment rows per step,\n"
    "C_Pa mu_Pa + C_D0 mu_D0 + mu_A (MODEL.md section 9), divided by a length L so\n"
    "that they are in mN: by default L = RMS moment residual / RMS force residual of a\n"
    "first fit at L = the mean wing length, so that both kinds of row weigh by their\n"
    "noise; --moment-scale MM fixes L instead.\n"
    "\n"
    "With --by COLUMN (insect, sequence or any carried column), the model is fitted to\n"
    "each group of wingbeats: one row per group (N, coefficients, clustered s.e., MSE),\n"
    "a test of whether the groups share their coefficients (the Wald statistic with\n"
    "clustered covariances, its p-value by permuting the flight sequences among the\n"
    "groups) and each coefficient's between-group s.d. beyond its sampling error\n"
    "(DerSimonian-Laird); docs/statistics.md.\n";

typedef struct {
    const char *residuals;
    const char *by;
    const char *by_table;
    double moment_scale;
    int scale_given;
    bem_groups_opts groups; /* --permutations, --seed; threads from --threads */
    int perm_given, seed_given;
} fit_opts;

static void fit_init(void *grp) { bem_groups_opts_default(&((fit_opts *)grp)->groups); }

static const cli_option fit_table[] = {
    {"--residuals", 0, "FILE", "per-wingbeat CSV: ids, measured, model and residual force in\n"
     "lab and body axes (mN), and every input column not used", CLI_TEXT,
     .off = offsetof(fit_opts, residuals), .file = CLI_FILE_OUT_EXTRA},
    {"--moment-scale", 0, "MM", "with --moments: the length the moment rows are divided by\n"
     "(docs/time-resolved.md)", CLI_REAL, .off = offsetof(fit_opts, moment_scale),
     .lo = 1e-3, .hi = 1e4, .expect = "a length in mm, 0.001..10000",
     .def = "by their noise",
     .given = CLI_GIVEN(fit_opts, scale_given)},
    {"--by", 0, "COLUMN", "fit each group of wingbeats with the same COLUMN value and test\n"
     "whether the groups differ", CLI_TEXT, .off = offsetof(fit_opts, by)},
    {"--by-table", 0, "FILE", "with --by: the per-group rows as CSV", CLI_TEXT,
     .off = offsetof(fit_opts, by_table), .file = CLI_FILE_OUT_EXTRA},
    {"--permutations", 0, "B", "with --by: permutations of the sequences among the groups\n"
     "for the test's p-value (0: the chi-square reference, too liberal with few sequences)",
     CLI_LONG, .off = offsetof(fit_opts, groups.permutations), .lo = 0, .hi = 1000000,
     .given = CLI_GIVEN(fit_opts, perm_given)},
    {"--seed", 0, "S", "with --by: seed of the permutations; the same seed gives the same\n"
     "p-value", CLI_U64, .off = offsetof(fit_opts, groups.seed), .lo = 0, .hi = 2147483647,
     .given = CLI_GIVEN(fit_opts, seed_given)},
};
static const cli_group fit_group = CLI_OWN_GROUP(fit_table, fit_opts, fit_init);
static const cli_use fit_uses[] = {{&fit_group, NULL},
                                   {&cli_tr_group, NULL},
                                   {&cli_moments_group, NULL},
                                   {&cli_output_group, "--output --svg"},
                                   {&cli_model_flags_group, NULL},
                                   CLI_FIT_USES};
const cli_command cmd_fit_command = {"fit", cmd_fit,
                                     "fit C_Pa and C_D0 to a data set (MODEL.md section 7)",
                                     usage, CLI_USES(fit_uses), 1, NULL, "a wingbeat or sums table, '-' for stdin"};

/* A number of the summary, or "-" where it is undefined (clustered errors
 * of a single flight sequence, the line fit of an axis whose measured force
 * does not vary), so that the text never shows "nan". */
static const char *num(char buf[32], int prec, double v, const char *unit)
{
    if (!isfinite(v)) return "-";
    snprintf(buf, 32, "%.*f%s", prec, v, unit);
    return buf;
}

/* Index of a model term's column in the fit, or -1 when its strength is fixed. */
static int term_column(const bem_model *m, int k)
{
    int c = m->no_drag_offset ? 1 : 2;
    for (int q = 0; q < k; q++) c += !m->fixed[q];
    return m->fixed[k] ? -1 : c;
}

static const char *const tr_axes[3] = {"free flight, m (a(t) - g)", "lab axes", "body axes"};

/* The RMS residual of the force rows (mN) and of the moment rows (uN m:
 * their residual, in mN after the division by L, times L) of a fit with
 * moments (MODEL.md §9, io/steps.h). */
static void split_rms(const bem_dataset *ds, const bem_design *d, const bem_model *m,
                      const bem_fit *f, double scale_mm, double *rms_f, double *rms_m)
{
    double ss[2] = {0, 0};
    size_t n[2] = {0, 0};
    for (size_t i = 0; i < ds->n; i++) {
        const int k = ds->moment_row && ds->moment_row[i];
        double pred[3];
        bem_fit_predict(d, m, f, i, pred);
        for (int ax = 0; ax < 3; ax++) {
            const double e = ds->sums[i].fmeas[ax] - pred[ax];
            ss[k] += e * e;
        }
        n[k] += 3;
    }
    *rms_f = n[0] ? sqrt(ss[0] / (double)n[0]) : (double)NAN;
    *rms_m = n[1] ? scale_mm * sqrt(ss[1] / (double)n[1]) : (double)NAN;
}

/* The coefficient rows of one estimator: per column its estimate, errors
 * and 95 % interval, one-sided [0, upper] at the bound; fixed terms from
 * coef_term (NULL: not shown). */
static void print_rows(const bem_design *d, const bem_model *m, const double *beta,
                       const double *se_cl, const double *se, const double *lo, const double *hi,
                       const int *clamped, const double *beta_u, const double *se_u,
                       const double *coef_term)
{
    char b[4][32];
    const char *names[BEM_MAX_REG];
    int col[BEM_MAX_REG], n = 0;
    names[n] = "C_Pa", col[n++] = 0;
    if (!m->no_drag_offset) names[n] = "C_D0", col[n++] = 1;
    for (int k = 0; k < m->n_terms; k++) {
        const int c = term_column(m, k);
        if (c < 0) {
            if (coef_term)
                printf("  %-6s %12.5g %14s %12s   (fixed)\n", d->term_names[m->term[k]],
                       coef_term[k], "-", "-");
            continue;
        }
        names[n] = d->term_names[m->term[k]], col[n++] = c;
    }
    for (int r = 0; r < n; r++) {
        const int c = col[r];
        if (clamped[c]) {
            printf("  %-6s %12.5f %14s %12s   [0, %s]   (held at its bound: the unconstrained "
                   "fit gave %s < 0)\n",
                   names[r], 0.0, "-", "-", num(b[2], 5, hi[c], ""), names[r]);
            /* [0, 0] reads like a bug; it is the data rejecting the model's sign. */
            if (hi[c] <= 0.0)
                printf("  (the unconstrained %s is %.5f +/- %.5f: its whole 95 %% interval lies below 0,\n"
                       "  so the data reject %s >= 0 and the model misfits them; bemfit diagnose shows where)\n",
                       names[r], beta_u[c], se_u[c], names[r]);
            continue;
        }
        /* The coefficients in fixed point, term strengths of any size in %g. */
        char est[32];
        snprintf(est, sizeof est, c < 2 ? "%.5f" : "%.5g", beta[c]);
        printf("  %-6s %12s %14s %12s   [%s, %s]\n", names[r], est, num(b[0], 5, se_cl[c], ""),
               num(b[1], 5, se[c], ""), num(b[2], 5, lo[c], ""), num(b[3], 5, hi[c], ""));
    }
}

static void print_summary(const char *data, const bem_dataset *ds, const cli_model_opts *mo,
                          const bem_design *d, const bem_model *m, const bem_fit *f,
                          const char *steps, const bem_tr_info *tr, bem_moment_about mo_about,
                          int scale_given)
{
    char b[4][32];
    printf("bemfit fit: %s (%s)\n", cli_data_name(data),
           ds->kind == BEM_INPUT_SUMS ? "sums table" : "wingbeat table");
    if (steps) {
        printf("  time-resolved: %s, %zu steps (by %s) of %zu wingbeats, %zu flight sequences, "
               "%zu insects\n", steps, tr->n_steps, tr->by_time ? "time" : "step index",
               tr->n_wingbeats, tr->n_sequences, ds->n_insect);
        printf("  measured force: %s; errors clustered by wingbeat\n", tr_axes[tr->axes]);
        if (tr->n_moment_rows)
            printf("  measured moments: %zu steps, body axes, about the %s; rows divided by L = "
                   "%.4g mm (%s; MODEL.md section 9)\n", tr->n_moment_rows,
                   mo_about == BEM_MOMENT_HINGE ? "hinge of each wing"
                   : tr->com_missing ? "body origin" : "centre of mass", tr->moment_scale_mm,
                   scale_given ? "--moment-scale" : "weighted by their noise");
    } else {
        printf("  %zu wingbeats, %zu flight sequences, %zu insects\n", ds->n, ds->n_seq,
               ds->n_insect);
    }
    printf("  model: F_meas%s = C_Pa Sigma_Pa%s", m->no_added_mass ? "" : " - Sigma_A",
           m->no_drag_offset ? "" : " + C_D0 Sigma_D0");
    for (int k = 0; k < m->n_terms; k++) printf(" + %s", d->term_names[m->term[k]]);
    putchar('\n');
    if (ds->kind == BEM_INPUT_WINGBEATS)
        printf("  %d time steps, %d elements per wing, reference point %.3g chord%s%s\n",
               mo->opt.n_t, mo->opt.n_e, mo->opt.f_q, mo->opt.flat_plate ? ", flat plate" : "",
               mo->opt.no_body_motion ? ", no body motion" : "");
    if (f->estimator == BEM_EST_IVQD)
        printf("  estimator: ivqd (instrumental variables; AR(1) %.3f, %.3f, %.3f in x_b, y_b, "
               "z_b)\n",
               f->phi[0], f->phi[1], f->phi[2]);
    else
        printf("  estimator: ols (the paper's least squares)%s\n",
               f->fallback ? ": the corrected fit was not possible" : "");
    printf("\n  %-6s %12s %14s %12s   %s\n", "", "estimate", "s.e. cluster", "s.e. naive",
           "95 % interval");
    print_rows(d, m, f->beta, f->se_cluster, f->se, f->lo, f->hi, f->clamped, f->beta_u, f->se_u,
               f->coef_term);
    if (f->estimator == BEM_EST_IVQD && f->ols_shift > 0.5) {
        printf("\n  ols, the paper's least squares (differs by up to %.1f s.e.; "
               "--estimator ols alone):\n", f->ols_shift);
        print_rows(d, m, f->ols.beta, f->ols.se_cluster, f->ols.se, f->ols.lo, f->ols.hi,
                   f->ols.clamped, f->ols.beta_u, f->ols.se_u, NULL);
    }
    printf("\n  MSE %.6g mN^2 (RMS error %.4g mN over %zu axis-%s)\n", f->mse, sqrt(f->mse),
           f->n_obs, steps ? (tr->n_moment_rows ? "rows of forces and moments / L" : "steps")
                           : "wingbeats");
    if (steps && tr->n_moment_rows) {
        double rf, rm;
        split_rms(ds, d, m, f, tr->moment_scale_mm, &rf, &rm);
        printf("  RMS error of the forces %.4g mN, of the moments %.4g uN m\n", rf, rm);
    }
    printf("\n  fitted on measured force, body axes (%s attitude):\n",
           steps ? "instantaneous" : "mean");
    printf("  %-5s %8s %14s %8s %18s %18s\n", "axis", "slope", "intercept/mN", "R^2",
           "measured mean sd", "fitted mean sd");
    int undefined = 0;
    for (int ax = 0; ax < 3; ax++) {
        const bem_line_fit *l = &f->axis[ax];
        undefined |= !isfinite(l->r2);
        printf("  %-5s %8s %14s %8s %9.4f %8.4f %9.4f %8.4f\n", cli_body_axis_name[ax],
               num(b[0], 4, l->slope, ""), num(b[1], 4, l->intercept, ""),
               num(b[2], 1, 100.0 * l->r2, "%"), l->x_mean, l->x_sd, l->y_mean, l->y_sd);
    }
    if (undefined)
        printf("\n  note: '-': slope or R^2 undefined, the measured or the fitted force does "
               "not vary on that axis.\n");
    if (ds->n_seq < 30)
        printf("\n  note: only %zu %s; clustered standard errors need many of them to be "
               "reliable.\n",
               ds->n_seq, steps ? "wingbeats (the clusters)" : "flight sequences");
}

/* The coefficients of one estimator as estimate objects (docs/json.md):
 * C_Pa, C_D0 and every term, fitted or fixed (coef_term: the fixed
 * strengths, NULL for the OLS record, whose terms are all fitted). */
static void json_coefficients(cli_json *j, const bem_design *d, const bem_model *m,
                              const double *beta, const double *se_naive, const double *se_cl,
                              const double *lo, const double *hi, const double *beta_u,
                              const double *se_u, const int *clamped, const double *coef_term)
{
    const int constrained = !m->no_drag_offset && clamped[BEM_COEF_D0];
    cli_json_object(j, "coefficients");
    for (int k = -2; k < m->n_terms; k++) {
        /* k = -2: C_Pa, -1: C_D0, then the terms */
        const int c = k == -2 ? BEM_COEF_PA : k == -1 ? BEM_COEF_D0 : term_column(m, k);
        cli_estimate e = {0};
        if (k == -1 && m->no_drag_offset) { /* the model without it: held at 0 */
            cli_est_set(&e, CLI_E_VALUE, 0.0);
            cli_est_set(&e, CLI_E_FIXED, 1);
        } else if (c < 0) {
            cli_est_set(&e, CLI_E_VALUE, coef_term ? coef_term[k] : m->strength[k]);
            cli_est_set(&e, CLI_E_FIXED, 1);
        } else {
            const int bound = k == -1 && constrained;
            cli_est_set(&e, CLI_E_VALUE, beta[c]);
            cli_est_set(&e, CLI_E_SE, bound ? (double)NAN : se_cl[c]);
            cli_est_set(&e, CLI_E_SE_NAIVE, bound ? (double)NAN : se_naive[c]);
            cli_est_set(&e, CLI_E_CI_LOW, lo[c]);
            cli_est_set(&e, CLI_E_CI_HIGH, hi[c]);
            if (k == -1) { /* what the interval of C_D0 comes from, at the bound too */
                cli_est_set(&e, CLI_E_AT_BOUND, bound);
                cli_est_set(&e, CLI_E_UNCONSTRAINED, beta_u[BEM_COEF_D0]);
                cli_est_set(&e, CLI_E_SE_UNCONSTRAINED, se_u[BEM_COEF_D0]);
            }
        }
        cli_json_estimate(j, k < 0 ? cli_coef_name[c] : d->term_names[m->term[k]], &e);
    }
    cli_json_close(j);
}

static void print_json(const bem_dataset *ds, const cli_model_opts *mo, const bem_design *d,
                       const bem_model *m, const bem_fit *f, const char *steps,
                       const bem_tr_info *tr, bem_moment_about mo_about)
{
    cli_json j;
    cli_json_begin(&j, stdout);
    json_coefficients(&j, d, m, f->beta, f->se, f->se_cluster, f->lo, f->hi, f->beta_u, f->se_u,
                      f->clamped, f->coef_term);
    cli_json_num(&j, "MSE_mN2", f->mse);
    cli_json_str(&j, "estimator", bem_estimator_name(f->estimator));
    if (f->fallback) cli_json_str(&j, "estimator_fallback", f->fallback);
    cli_axes ax = {0};
    for (int a = 0; a < 3; a++) {
        const bem_line_fit *l = &f->axis[a];
        cli_axes_set(&ax, a, CLI_A_SLOPE, l->slope);
        cli_axes_set(&ax, a, CLI_A_INTERCEPT_MN, l->intercept);
        cli_axes_set(&ax, a, CLI_A_R2, l->r2);
        cli_axes_set(&ax, a, CLI_A_MEASURED_MEAN_MN, l->x_mean);
        cli_axes_set(&ax, a, CLI_A_MEASURED_SD_MN, l->x_sd);
        cli_axes_set(&ax, a, CLI_A_FITTED_MEAN_MN, l->y_mean);
        cli_axes_set(&ax, a, CLI_A_FITTED_SD_MN, l->y_sd);
        if (f->estimator == BEM_EST_IVQD) cli_axes_set(&ax, a, CLI_A_PHI, f->phi[a]);
    }
    if (f->estimator == BEM_EST_IVQD) {
        cli_json_num(&j, "ols_shift_se", f->ols_shift);
        cli_json_object(&j, "ols");
        json_coefficients(&j, d, m, f->ols.beta, f->ols.se, f->ols.se_cluster, f->ols.lo,
                          f->ols.hi, f->ols.beta_u, f->ols.se_u, f->ols.clamped, NULL);
        cli_json_num(&j, "MSE_mN2", f->ols.mse);
        cli_json_close(&j);
    }
    /* A time-resolved fit's rows are steps and its clusters wingbeats: the
     * counts are of the data, as the text output gives them. */
    cli_json_int(&j, "N_wingbeats", (long)(steps ? tr->n_wingbeats : ds->n));
    cli_json_int(&j, "N_sequences", (long)(steps ? tr->n_sequences : ds->n_seq));
    cli_json_int(&j, "N_insects", (long)ds->n_insect);
    cli_json_num(&j, "condition_number", f->cond);
    cli_json_num(&j, "AIC", f->aic);
    cli_json_num(&j, "BIC", f->bic);
    cli_json_body_axes(&j, &ax);
    cli_json_str(&j, "source", ds->kind == BEM_INPUT_SUMS ? "sums table" : "wingbeat table");
    if (steps) {
        cli_json_object(&j, "time_resolved");
        cli_json_str(&j, "steps", steps);
        cli_json_int(&j, "N_steps", (long)tr->n_steps);
        cli_json_int(&j, "N_wingbeats", (long)tr->n_wingbeats);
        cli_json_int(&j, "N_partial", (long)tr->n_partial);
        cli_json_str(&j, "measured_force", tr_axes[tr->axes]);
        if (tr->n_moment_rows) {
            double rf, rm;
            split_rms(ds, d, m, f, tr->moment_scale_mm, &rf, &rm);
            cli_json_object(&j, "moments");
            cli_json_int(&j, "N_steps", (long)tr->n_moment_rows);
            cli_json_str(&j, "about", bem_moment_about_name(mo_about));
            cli_json_bool(&j, "body_origin", mo_about == BEM_MOMENT_COM && tr->com_missing);
            cli_json_num(&j, "scale_mm", tr->moment_scale_mm);
            cli_json_num(&j, "RMS_force_mN", rf);
            cli_json_num(&j, "RMS_moment_uNm", rm);
            cli_json_close(&j);
        }
        cli_json_close(&j);
    }
    cli_json_object(&j, "options");
    cli_json_engine_options(&j, &mo->opt);
    cli_json_bool(&j, "no_d0", m->no_drag_offset);
    cli_json_bool(&j, "no_am", m->no_added_mass);
    cli_json_close(&j);
    cli_json_end(&j);
}

/* The per-group rows as CSV: group, N, sequences, per coefficient its
 * estimate and clustered s.e. (empty where the group has too few sequences
 * or the fit failed), MSE, and a note. */
static void write_groups_csv(FILE *fp, const char *by, const bem_groups_result *r)
{
    cli_csv_text(fp, by);
    fputs(",N_wingbeats,N_sequences", fp);
    for (int j = 0; j < r->p; j++) fprintf(fp, ",%s,se_cluster_%s", r->names[j], r->names[j]);
    fputs(",MSE_mN2,in_test,note\n", fp);
    for (size_t k = 0; k < r->n_groups; k++) {
        const bem_group_fit *g = &r->g[k];
        cli_csv_text(fp, g->name);
        fprintf(fp, ",%zu,%zu", g->n, g->n_seq);
        for (int j = 0; j < r->p; j++) {
            fputc(',', fp);
            if (!g->fit_failed) cli_csv_num(fp, g->fit.beta[j]);
            fputc(',', fp);
            if (!g->fit_failed && g->has_se && !g->fit.clamped[j]) cli_csv_num(fp, g->fit.se_cluster[j]);
        }
        fputc(',', fp);
        if (!g->fit_failed) cli_csv_num(fp, g->fit.mse);
        fprintf(fp, ",%d,", g->in_test);
        cli_csv_text(fp, g->fit_failed ? g->why : g->out_why ? g->out_why : "");
        fputc('\n', fp);
    }
}

static void print_groups_json(const char *by, const bem_groups_result *r)
{
    cli_json j;
    cli_json_begin(&j, stdout);
    cli_json_str(&j, "by", by);
    cli_json_array(&j, "groups");
    for (size_t k = 0; k < r->n_groups; k++) {
        const bem_group_fit *g = &r->g[k];
        cli_json_object(&j, NULL);
        cli_json_str(&j, "name", g->name);
        cli_json_int(&j, "N_wingbeats", (long)g->n);
        cli_json_int(&j, "N_sequences", (long)g->n_seq);
        if (g->fit_failed) {
            cli_json_str(&j, "error", g->why);
        } else {
            cli_json_object(&j, "coefficients");
            for (int c = 0; c < r->p; c++) {
                cli_estimate e = {0};
                cli_est_set(&e, CLI_E_VALUE, g->fit.beta[c]);
                cli_est_set(&e, CLI_E_SE, g->has_se && !g->fit.clamped[c] ? g->fit.se_cluster[c]
                                                                           : (double)NAN);
                cli_json_estimate(&j, r->names[c], &e);
            }
            cli_json_close(&j);
            cli_json_num(&j, "MSE_mN2", g->fit.mse);
        }
        cli_json_bool(&j, "in_test", g->in_test);
        cli_json_close(&j);
    }
    cli_json_close(&j);
    cli_json_object(&j, "test");
    cli_json_bool(&j, "done", r->tested);
    if (r->tested) {
        cli_json_str(&j, "kind", r->n_perm ? "Wald-type, naive covariances, permutation of sequences"
                                            : "Wald, clustered covariances, chi-square");
        cli_json_int(&j, "groups", (long)r->n_tested);
        cli_json_num(&j, "W", r->n_perm ? r->wald : r->wald_cluster);
        cli_json_num(&j, "p", r->p_value);
        cli_json_int(&j, "permutations", r->n_perm);
        cli_json_num(&j, "W_cluster", r->wald_cluster);
        cli_json_int(&j, "df", r->df);
        cli_json_num(&j, "p_chi2", r->p_chi2);
    } else {
        cli_json_str(&j, "why_not", r->why_not);
    }
    cli_json_close(&j);
    if (r->tested) {
        cli_json_object(&j, "coefficients");
        for (int c = 0; c < r->p; c++) {
            cli_estimate e = {0};
            cli_est_set(&e, CLI_E_BETWEEN_GROUP_SD, r->tau[c]);
            cli_est_set(&e, CLI_E_Q, r->q[c]);
            cli_json_estimate(&j, r->names[c], &e);
        }
        cli_json_close(&j);
    }
    cli_json_end(&j);
}

static void print_groups_text(const char *data, const char *by, const bem_groups_result *r)
{
    char b[2][32];
    printf("bemfit fit: %s by %s: %zu groups\n\n", cli_data_name(data), by,
           r->n_groups);
    printf("  %-16s %7s %5s", by, "N", "seq");
    for (int c = 0; c < r->p; c++) printf(" %10s %10s", r->names[c], "s.e.");
    printf(" %10s\n", "MSE/mN^2");
    const char *why[8];
    int n_why = 0;
    for (size_t k = 0; k < r->n_groups; k++) {
        const bem_group_fit *g = &r->g[k];
        printf("  %-16.16s %7zu %5zu", g->name, g->n, g->n_seq);
        if (g->fit_failed) {
            printf("   (not fitted: %s)\n", g->why);
            continue;
        }
        for (int c = 0; c < r->p; c++)
            printf(" %10.5f %10s", g->fit.beta[c],
                   g->has_se && !g->fit.clamped[c] ? num(b[0], 5, g->fit.se_cluster[c], "") : "-");
        int w = -1;
        for (int q = 0; q < n_why && g->out_why; q++)
            if (why[q] == g->out_why) w = q;
        if (g->out_why && w < 0 && n_why < 8) why[w = n_why++] = g->out_why;
        printf(" %10.5g", g->fit.mse);
        if (g->out_why) printf(" %.*s", w + 1, "********");
        putchar('\n');
    }
    if (n_why) putchar('\n');
    for (int q = 0; q < n_why; q++)
        printf("  %.*s left out of the test: %s%s\n", q + 1, "********", why[q],
               why[q] == why[0] && strstr(why[q], "s.e.") ? " ('-')" : "");
    if (!r->tested) {
        printf("\n  no test of whether the groups differ: %s.\n", r->why_not);
        return;
    }
    printf("\n  test, H0: the %zu groups share their coefficients:\n", r->n_tested);
    if (r->n_perm)
        printf("  W = %.4g (naive covariances), p = %.3g by %ld permutations of the flight\n"
               "  sequences among the groups (the chi-square Wald test with clustered covariances,\n"
               "  W = %.4g on %d degrees of freedom, would say p = %.3g: too liberal with few\n"
               "  sequences per group)\n",
               r->wald, r->p_value, r->n_perm, r->wald_cluster, r->df, r->p_chi2);
    else
        printf("  Wald W = %.4g (clustered covariances), chi-square with %d degrees of freedom,\n"
               "  p = %.3g\n", r->wald_cluster, r->df, r->p_value);
    printf("\n  between-group s.d. beyond sampling error (DerSimonian-Laird):\n");
    for (int c = 0; c < r->p; c++)
        printf("  %-6s %10.5f   (Q = %.4g on %zu degrees of freedom)\n", r->names[c], r->tau[c],
               r->q[c], r->n_tested - 1);
}

/* fit --by: the groups of the column, their fits and the test. */
static int fit_groups(const char *cmd, const char *data, const fit_opts *fo, int json,
                      const bem_dataset *ds, const bem_design *d, const bem_model *m)
{
    bem_error err = {0};
    int *group = NULL;
    const char **names = NULL;
    size_t n_groups = 0;
    bem_groups_result r = {0};
    int rc = CLI_DATA;
    if (bem_groups_of(ds, fo->by, &group, &names, &n_groups, &err) != BEM_OK ||
        bem_groups_fit(d, m, group, names, n_groups, &fo->groups, &r, &err) != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    if (fo->by_table) {
        cli_out out;
        if (!cli_out_open(cmd, fo->by_table, &out)) goto done;
        write_groups_csv(out.fp, fo->by, &r);
        if (!cli_out_close(cmd, &out, 1)) goto done;
    }
    if (json) print_groups_json(fo->by, &r);
    else print_groups_text(data, fo->by, &r);
    rc = CLI_OK;
done:
    free(group);
    free((void *)names);
    bem_groups_free(&r);
    return rc;
}

int cmd_fit(char *cmd, cli_opts *o, void *arg)
{
    fit_opts *fo = arg;
    const char *data = o->p.data, *residuals = fo->residuals;
    const int json = o->out.json, quiet = o->p.quiet;
    cli_terms *ts = &o->model.terms;
    if (fo->by_table && !fo->by) return cli_usage_error(cmd, "--by-table needs --by COLUMN");
    if ((fo->perm_given || fo->seed_given) && !fo->by)
        return cli_usage_error(cmd, "%s needs --by COLUMN",
                               fo->perm_given ? "--permutations" : "--seed");
    fo->groups.threads = o->mo.opt.threads;
    if (fo->by && o->tr.steps)
        return cli_usage_error(cmd, "--by and --time-resolved cannot be combined");

    bem_dataset ds;
    bem_design d;
    double *term_buf = NULL;
    bem_tr_info tr;
    const char *steps = o->tr.steps;
    if (!cli_moments_check(cmd, &o->mom)) return CLI_USAGE;
    if (fo->scale_given && !o->mom.moments)
        return cli_usage_error(cmd, "--moment-scale needs --moments");
    if (o->mom.moments && !steps)
        return cli_usage_error(cmd, "--moments fits the measured moments of a step table: give "
                                    "--time-resolved STEPS");
    if (o->mom.moments && residuals)
        return cli_usage_error(cmd, "--residuals is per force row: not with --moments");
    const bem_tr_moments tm = {o->mom.about, fo->moment_scale};
    /* The flags' model; every --term is in it, in the order given. */
    bem_model m;
    if (!cli_model_of_flags(cmd, &o->model, 1, &m)) return CLI_DATA;
    /* Time-resolved rows come from tethered or robotic wings, whose body
     * does not respond to the force (docs/time-resolved.md): plain least squares. */
    m.estimator = steps ? BEM_EST_OLS : o->est;
    bem_fit f;
    /* Step rows are streamed, never held, unless every row is wanted
     * afterwards (--residuals) or refitted (the moments' noise weighting). */
    if (steps && !o->mom.moments && !residuals) {
        int rc = cli_fit_streamed(cmd, data, &o->mo, ts, steps, quiet, &m, &f, &tr, &ds);
        d = (bem_design){.n_terms = ts->n, .term_names = ts->names};
        if (rc == CLI_OK) {
            if (json) print_json(&ds, &o->mo, &d, &m, &f, steps, &tr, o->mom.about);
            else print_summary(data, &ds, &o->mo, &d, &m, &f, steps, &tr, o->mom.about, 0);
        }
        bem_tr_info_free(&tr);
        return rc;
    }
    cli_source src;
    cli_source_once(cmd, data, &src);
    int rc = cli_load_design(cmd, &src, &o->mo, ts, o->est, steps, o->mom.moments ? &tm : NULL,
                             quiet, &ds, &d, &term_buf, &tr);
    if (rc != CLI_OK) return rc;
    rc = CLI_DATA;
    bem_error err = {0};
    if (ds.kind == BEM_INPUT_SUMS && o->mo.any && !quiet)
        cli_warn((void *)cmd, "model options (--steps, --chord, ...) have no effect on a sums "
                              "table: its sums were computed when it was written");
    if (fo->by) {
        rc = fit_groups(cmd, data, fo, json, &ds, &d, &m);
        goto done;
    }
    if (bem_fit_model(&d, &m, NULL, &f, &err) != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    if (tr.n_moment_rows && !fo->scale_given) {
        /* The noise weighting (docs/time-resolved.md): refit with the moment
         * rows divided by L = RMS moment / RMS force residual of this fit. */
        double rf, rm;
        split_rms(&ds, &d, &m, &f, tr.moment_scale_mm, &rf, &rm);
        if (rf > 0.0 && rm > 0.0) {
            bem_tr_rescale_moments(&ds, &tr, rm / rf);
            free(term_buf);
            term_buf = NULL;
            if (bem_design_from_dataset(&ds, ts->n, ts->names, &d, &term_buf, &err) != BEM_OK ||
                bem_fit_model(&d, &m, NULL, &f, &err) != BEM_OK) {
                cli_fail(cmd, &err);
                goto done;
            }
        }
    }
    if (f.fallback && !quiet) cli_warn((void *)cmd, f.fallback);
    if (residuals) {
        cli_out out;
        if (!cli_out_open(cmd, residuals, &out)) goto done;
        cli_write_wingbeat_forces(out.fp, &ds, &d, &m, &f);
        if (!cli_out_close(cmd, &out, 1)) goto done;
    }
    if (json) print_json(&ds, &o->mo, &d, &m, &f, steps, &tr, o->mom.about);
    else print_summary(data, &ds, &o->mo, &d, &m, &f, steps, &tr, o->mom.about, fo->scale_given);
    rc = CLI_OK;
done:
    free(term_buf);
    bem_tr_info_free(&tr);
    bem_dataset_free(&ds);
    return rc;
}
