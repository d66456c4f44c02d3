/* bemfit calibrate: a parametric check of the intervals on the data's own design. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "bemfit/analysis/calibrate.h"
#include "commands.h"
#include "groups.h"
#include "shard.h"
#include "study.h"

static const char usage[] =
    "Usage: bemfit calibrate [OPTIONS] DATA\n"
    "\n"
    "Check the 95 % intervals of the fit on DATA's own design: take the fitted\n"
    "coefficients as the truth and a noise model estimated from the residuals (per-axis\n"
    "variances and correlations in body axes, AR(1) along each flight sequence), make R\n"
    "replicas of the data on its own wing kinematics, in which the noise is a force that\n"
    "moves the body (m da = noise + change of the true force, and the next wingbeat\n"
    "inherits the velocity), refit each, and print per coefficient the bias in s.e.\n"
    "units and how often the nominal 95 % interval holds the truth, with a verdict,\n"
    "for the estimator of --estimator (the default of every fit).\n"
    "The body's response is linearised once per wingbeat (the engine's sums at a\n"
    "perturbed start velocity and acceleration), so a replica costs a fit, not an\n"
    "evaluation of the engine. Needs a wingbeat table. docs/statistics.md.\n";

static void own_init(void *grp) { bem_calibrate_opts_default(grp); }

static const cli_option calibrate_table[] = {
    {"--reps", 0, "R", "replicas", CLI_LONG, .off = offsetof(bem_calibrate_opts, reps), .lo = 1,
     .hi = 1000000},
    {"--seed", 0, "S", "seed of the replicas' noise; the same seed gives the same replicas",
     CLI_U64, .off = offsetof(bem_calibrate_opts, seed), .lo = 0, .hi = 0x1p63},
};
static const cli_group calibrate_group =
    CLI_OWN_GROUP(calibrate_table, bem_calibrate_opts, own_init);
static const cli_use uses[] = {{&calibrate_group, NULL},
                               {&cli_output_group, "--output --svg"},
                               {&cli_model_flags_group, "--term"},
                               {&cli_shard_group, NULL},
                               CLI_FIT_USES};
const cli_command cmd_calibrate_command = {
    "calibrate", cmd_calibrate,
    "check the intervals on the data's own design by parametric replicas", usage,
    CLI_USES(uses), 1, NULL, "a wingbeat table"};

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The verdict in words: what is wrong and what to do, or that all is well. */
static void verdict(FILE *fp, const bem_calibrate_result *r)
{
    /* Not a flag: the data's intervals are then wider than the replicas',
     * but the replicas speak only for the noise they were given. */
    for (int k = 0; k < r->p; k++)
        if (r->wider[k])
            fprintf(fp, "note: the data's s.e. of %s, %.5g, is %.1f times the replicas': its "
                        "sequences differ by more than\n  the noise model carries (coefficients "
                        "that vary between sequences?); the replicas check\n  the intervals "
                        "against that noise alone (docs/calibrate.md)\n",
                    r->names[k], r->se_data[k], r->se_data[k] / r->se_mean[k]);
    if (r->trustworthy) {
        fprintf(fp, "verdict: intervals trustworthy on this design\n");
        return;
    }
    fprintf(fp, "verdict: intervals NOT trustworthy on this design\n");
    for (int k = 0; k < r->p; k++) {
        if (r->biased[k])
            fprintf(fp, "  %s is biased by %+.2f s.e. (replicas' mean %.5g, truth %.5g)\n",
                    r->names[k], r->bias_se[k], r->mean[k], r->truth[k]);
        if (r->under[k]) {
            fprintf(fp, "  %s: the 95 %% interval holds the truth in %.1f %% of replicas",
                    r->names[k], 100.0 * r->coverage[k]);
            if (isfinite(r->q95[k]))
                fprintf(fp, "; widen it by %.2f (95 %% of |error| / s.e. are below %.2f)",
                        r->q95[k] / BEM_Z95, r->q95[k]);
            fputc('\n', fp);
        }
    }
    int biased = 0;
    for (int k = 0; k < r->p; k++) biased |= r->biased[k];
    if (biased && r->fit.estimator == BEM_EST_OLS)
        fprintf(fp, "  what to do: least squares is biased by the body's response to the "
                    "unmodelled force on this design;\n  use the corrected estimator "
                    "(--estimator ivqd, the default) and calibrate again\n");
    else
        fprintf(fp, "  what to do: widen the intervals by the factors above, or record more "
                    "and longer sequences;\n  --reps sharpens these numbers but does not "
                    "change them (docs/calibrate.md)\n");
}

static void print_text(const char *data, const bem_dataset *ds, const bem_calibrate_result *r,
                       const bem_calibrate_opts *o)
{
    const bem_noise_model *nm = &r->noise;
    printf("bemfit calibrate: %s, %zu wingbeats, %zu flight sequences\n",
           cli_data_name(data), ds->n, ds->n_seq);
    printf("  estimator %s%s%s; %ld replicas (seed %llu)", bem_estimator_name(r->fit.estimator),
           r->fit.fallback ? ": " : "", r->fit.fallback ? r->fit.fallback : "", r->reps,
           (unsigned long long)o->seed);
    if (r->failed) printf(", %ld could not be fitted", r->failed);
    printf("\n  noise model (body axes x_b, y_b, z_b): sd %.4f, %.4f, %.4f mN; correlation "
           "xy %.2f, xz %.2f, yz %.2f;\n",
           sqrt(nm->cov[0]), sqrt(nm->cov[4]), sqrt(nm->cov[8]),
           nm->cov[1] / sqrt(nm->cov[0] * nm->cov[4]), nm->cov[2] / sqrt(nm->cov[0] * nm->cov[8]),
           nm->cov[5] / sqrt(nm->cov[4] * nm->cov[8]));
    printf("  AR(1) along a sequence %.3f, %.3f, %.3f (%zu successive pairs)\n", nm->phi[0],
           nm->phi[1], nm->phi[2], nm->pairs);
    printf("  largest change of the body's velocity in a replica: %.3g m/s\n\n", r->max_dv);
    printf("  %-5s %10s %10s %9s %9s %9s %15s %8s\n", "", "truth", "mean", "s.d.", "mean s.e.",
           "bias/s.e.", "95% coverage", "q95|t|");
    for (int k = 0; k < r->p; k++) {
        char cov[32];
        snprintf(cov, sizeof cov, "%.1f (%.0f-%.0f)", 100.0 * r->coverage[k],
                 100.0 * r->cover_lo[k], 100.0 * r->cover_hi[k]);
        char q[16] = "-";
        if (isfinite(r->q95[k])) snprintf(q, sizeof q, "%.2f", r->q95[k]);
        printf("  %-5s %10.5f %10.5f %9.5f %9.5f %+5.2f±%.2f %15s %8s\n", r->names[k],
               r->truth[k], r->mean[k], r->sd[k], r->se_mean[k], r->bias_se[k], r->bias_mc[k],
               cov, q);
    }
    printf("\n");
    verdict(stdout, r);
}

static void print_json(const bem_calibrate_result *r, const bem_calibrate_opts *o)
{
    const bem_noise_model *nm = &r->noise;
    cli_json j;
    cli_json_begin(&j, stdout);
    cli_json_str(&j, "estimator", bem_estimator_name(r->fit.estimator));
    cli_json_int(&j, "replicas", r->reps);
    cli_json_int(&j, "failed", r->failed);
    cli_json_int(&j, "seed", (long)o->seed);
    cli_json_object(&j, "noise_model");
    cli_axes ax = {0};
    for (int a = 0; a < 3; a++) {
        cli_axes_set(&ax, a, CLI_A_SD_MN, sqrt(nm->cov[4 * a]));
        cli_axes_set(&ax, a, CLI_A_AR1, nm->phi[a]);
    }
    cli_json_body_axes(&j, &ax);
    cli_json_array(&j, "covariance_body_mN2");
    for (int a = 0; a < 3; a++) {
        cli_json_array(&j, NULL);
        for (int b = 0; b < 3; b++) cli_json_num(&j, NULL, nm->cov[3 * a + b]);
        cli_json_close(&j);
    }
    cli_json_close(&j);
    cli_json_int(&j, "pairs", (long)nm->pairs);
    cli_json_close(&j);
    cli_json_num(&j, "max_velocity_change_ms", r->max_dv);
    cli_json_object(&j, "coefficients");
    for (int k = 0; k < r->p; k++) {
        const struct {
            cli_estimate_key key;
            double v;
        } f[] = {{CLI_E_TRUTH, r->truth[k]},           {CLI_E_MEAN, r->mean[k]},
                 {CLI_E_SD, r->sd[k]},                 {CLI_E_MEAN_SE, r->se_mean[k]},
                 {CLI_E_BIAS_SE, r->bias_se[k]},       {CLI_E_BIAS_SE_MC, r->bias_mc[k]},
                 {CLI_E_COVERAGE, r->coverage[k]},     {CLI_E_COVERAGE_CI_LOW, r->cover_lo[k]},
                 {CLI_E_COVERAGE_CI_HIGH, r->cover_hi[k]}, {CLI_E_Q95_ABS_T, r->q95[k]},
                 {CLI_E_DATA_SE, r->se_data[k]},       {CLI_E_BIASED, r->biased[k]},
                 {CLI_E_UNDER_COVERED, r->under[k]},   {CLI_E_DATA_WIDER, r->wider[k]}};
        cli_estimate e = {0};
        for (size_t q = 0; q < sizeof f / sizeof f[0]; q++) cli_est_set(&e, f[q].key, f[q].v);
        cli_json_estimate(&j, r->names[k], &e);
    }
    cli_json_close(&j);
    cli_json_bool(&j, "trustworthy", r->trustworthy);
    cli_json_end(&j);
}

/* The record columns of the coefficients of fit (BEM_CALIBRATE_NREC). */
static void columns(const bem_fit *fit, char *buf, size_t size)
{
    size_t n = (size_t)snprintf(buf, size, "fitted,max_velocity_change_ms");
    for (int k = 0; k < fit->p && n < size; k++)
        n += (size_t)snprintf(buf + n, size - n, ",%s,%s_se,%s_lo,%s_hi", fit->names[k],
                              fit->names[k], fit->names[k], fit->names[k]);
}

/* The replicas of this run: the linearisation and the replicas of a shard
 * or of the whole run, or (merged) none. */
static int replicas(const char *cmd, const cli_opts *o, const cli_study *s,
                    const bem_model *spec, const bem_fit *fit, const bem_noise_model *nm,
                    const bem_calibrate_opts *co, cli_items *it)
{
    if (it->lo == it->hi) return CLI_OK;
    bem_error err = {0};
    bem_calib_lin *lin = NULL;
    /* The study's own shape: cli_engine would load it again over it. */
    bem_engine *eng = bem_engine_new(&o->mo.opt, &s->shape, &err);
    if (!eng) return cli_fail(cmd, &err);
    cli_progress pr;
    cli_progress_init(&pr, cmd, o->p.quiet);
    cli_progress_stage(&pr, "linearising the body's response", s->ds.n);
    bem_status st = bem_calib_lin_build(&s->ds, &s->set, eng, spec, fit, cli_progress_cb, &pr,
                                        &lin, &err);
    cli_progress_done(&pr);
    if (st == BEM_OK) {
        cli_progress_stage(&pr, "fitting the replicas", it->hi - it->lo);
        pr.unit = "replicas";
        st = bem_calibrate_replicas(&s->ds, lin, spec, nm, co, fit->p, it->lo, it->hi,
                                    cli_progress_cb, &pr, cli_item(it, it->lo), &err);
        cli_progress_done(&pr);
    }
    bem_calib_lin_free(lin);
    bem_engine_free(eng);
    return st == BEM_OK ? CLI_OK : cli_fail(cmd, &err);
}

int cmd_calibrate(char *cmd, cli_opts *o, void *arg)
{
    bem_calibrate_opts *co = arg;
    const int quiet = o->p.quiet;
    bem_model spec;
    if (!cli_model_of_flags(cmd, &o->model, 0, &spec)) return CLI_DATA;
    spec.estimator = o->est;
    const double t0 = now();
    cli_study s;
    if (cli_study_load(cmd, o->p.data, &o->mo, CLI_LOAD_BOTH, quiet, &s) != CLI_OK) return CLI_DATA;
    int rc = CLI_DATA;
    bem_error err = {0};
    bem_calibrate_result r;
    memset(&r, 0, sizeof r);
    cli_items it = {0};
    if (!cli_study_has_kinematics(&s)) {
        cli_msg(cmd, "%s: a sums table has no kinematics; calibration needs a wingbeat table",
                s.src.name);
        goto done;
    }
    bem_fit fit;
    bem_noise_model nm;
    if (bem_fit_dataset(&s.ds, &spec, &fit, &err) != BEM_OK ||
        bem_noise_model_estimate(&s.ds, &spec, &fit, &nm, &err) != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    co->threads = o->mo.opt.threads;
    char cols[BEM_MAX_REG * 80 + 64];
    columns(&fit, cols, sizeof cols);
    if ((rc = cli_items_begin(cmd, &o->shard, o->merged, o->p.argc, o->p.argv, (size_t)co->reps,
                              BEM_CALIBRATE_NREC(fit.p), cols, &it)) != CLI_OK ||
        (rc = replicas(cmd, o, &s, &spec, &fit, &nm, co, &it)) != CLI_OK)
        goto done;
    if (it.partial) {
        rc = cli_items_write_part(&it);
        goto done;
    }
    rc = CLI_DATA;
    if (bem_calibrate_summarise(&s.ds, &spec, &nm, co, it.rec, &r, &err) != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    const double secs = now() - t0;
    if (!quiet && !o->merged) cli_msg(cmd, "%ld replicas in %.1f s", r.reps, secs);
    if (o->out.json) print_json(&r, co);
    else print_text(o->p.data, &s.ds, &r, co);
    rc = CLI_OK;
done:
    cli_items_free(&it);
    bem_calibrate_free(&r);
    cli_study_free(&s);
    return rc;
}
