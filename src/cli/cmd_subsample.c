/* bemfit subsample: robustness of the coefficients over subsamples of flight sequences. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "commands.h"
#include "figures.h"
#include "groups.h"
#include "shard.h"
#include "study.h"

static const char usage[] =
    "Usage: bemfit subsample [OPTIONS] DATA\n"
    "\n"
    "Refit the model of MODEL.md section 7 on R random subsamples, each a fraction of the\n"
    "flight sequences drawn without replacement (Walker & Taylor 2021: 10^5 draws of\n"
    "10 %), and print per coefficient the all-data estimate, the subsample mean, s.d.\n"
    "and percentiles (2.5, 25, 50, 75, 97.5), and how often C_D0 is held at 0 by the\n"
    "constraint C_D0 >= 0. Each draw refits from per-sequence normal equations, so\n"
    "10^5 draws take a fraction of a second. The draws are a function of --seed alone.\n"
    "With --time-resolved STEPS the rows are the steps of the step table and the draws\n"
    "are of wingbeats, the clusters of the time-resolved fit (docs/time-resolved.md),\n"
    "fitted by plain least squares.\n"
;

typedef struct {
    const char *draws_out;
} subsample_own;

static const cli_option subsample_table[] = {
    {"--draws-out", 0, "FILE", "every draw's coefficients as CSV", CLI_TEXT,
     .off = offsetof(subsample_own, draws_out), .file = CLI_FILE_OUT_EXTRA},
};
static const cli_group subsample_group =
    CLI_OWN_GROUP(subsample_table, subsample_own, NULL);
static const cli_use uses[] = {{&subsample_group, NULL},
                               {&cli_output_group, "--output"},
                               {&cli_model_flags_group, "--term"},
                               {&cli_subsample_group, NULL},
                               {&cli_tr_group, NULL},
                               {&cli_shard_group, NULL},
                               CLI_FIT_USES};
const cli_command cmd_subsample_command = {
    "subsample", cmd_subsample, "robustness: refit on random subsamples of the flight sequences",
    usage, CLI_USES(uses), 1, NULL, "a wingbeat or sums table, '-' for stdin"};


static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void print_text(const char *data, const cli_study *s, const bem_subsample_opts *so,
                       const bem_fit *m, const bem_subsample_result *r, const char *steps,
                       const bem_tr_info *tr)
{
    printf("bemfit subsample: %s (%s)\n", cli_data_name(data),
           s->ds.kind == BEM_INPUT_SUMS ? "sums table" : "wingbeat table");
    if (steps)
        printf("  time-resolved: %s, %zu steps of %zu wingbeats, %zu flight sequences; %ld draws "
               "of %zu wingbeats (%.3g %%), seed %llu\n\n",
               steps, tr->n_steps, r->n_groups, tr->n_sequences, so->draws, r->k,
               100.0 * so->fraction, (unsigned long long)so->seed);
    else
        printf("  %zu wingbeats, %zu flight sequences; %ld draws of %zu sequences (%.3g %%), "
               "seed %llu\n\n",
               s->ds.n, r->n_groups, so->draws, r->k, 100.0 * so->fraction,
               (unsigned long long)so->seed);
    printf("  %-5s %10s %10s %9s", "", "all data", "mean", "s.d.");
    for (int q = 0; q < BEM_SUBSAMPLE_NPCT; q++) {
        char h[16];
        snprintf(h, sizeof h, "%g%%", bem_subsample_pct[q]);
        printf(" %9s", h);
    }
    printf(" %8s\n", "at 0");
    const double full[2] = {m->c_pa, m->c_d0};
    for (int j = 0; j < r->p; j++) {
        printf("  %-5s %10.5f %10.5f %9.5f", cli_coef_name[j], full[j], r->mean[j], r->sd[j]);
        for (int q = 0; q < BEM_SUBSAMPLE_NPCT; q++) printf(" %9.5f", r->pct[j][q]);
        if (j == BEM_COEF_D0) printf(" %7.1f%%", 100.0 * r->clamped_share[j]);
        printf("\n");
    }
    if (r->p == 2 && r->cov[0] > 0.0 && r->cov[3] > 0.0)
        printf("\n  correlation of C_Pa and C_D0 over the draws: %.3f\n",
               r->cov[1] / sqrt(r->cov[0] * r->cov[3]));
    printf("  mean in-subsample MSE %.6g mN^2 (all data %.6g mN^2)\n", r->mse_mean, m->mse);
    if (r->singular)
        printf("  %ld draws were singular (their sequences cannot determine the coefficients) "
               "and were skipped\n",
               r->singular);
}

static void print_json(const bem_subsample_opts *so, const bem_fit *m,
                       const bem_subsample_result *r, const char *steps, const bem_tr_info *tr)
{
    cli_json j;
    cli_json_begin(&j, stdout);
    cli_json_int(&j, "draws", r->draws);
    cli_json_int(&j, "singular_draws", r->singular);
    cli_json_num(&j, "fraction", so->fraction);
    /* Time-resolved draws are of wingbeats, the clusters of those rows. */
    cli_json_int(&j, steps ? "wingbeats_per_draw" : "sequences_per_draw", (long)r->k);
    cli_json_int(&j, steps ? "N_wingbeats" : "N_sequences", (long)r->n_groups);
    if (steps) cli_json_int(&j, "N_steps", (long)tr->n_steps);
    cli_json_int(&j, "seed", (long)so->seed);
    cli_json_num(&j, "MSE_mN2", m->mse);
    cli_json_num(&j, "mean_MSE_mN2", r->mse_mean);
    const double full[2] = {m->c_pa, m->c_d0};
    cli_json_object(&j, "coefficients");
    for (int k = 0; k < r->p; k++) {
        cli_estimate e = {0};
        cli_est_set(&e, CLI_E_VALUE, full[k]);
        cli_est_set(&e, CLI_E_MEAN, r->mean[k]);
        cli_est_set(&e, CLI_E_SD, r->sd[k]);
        if (k == BEM_COEF_D0) cli_est_set(&e, CLI_E_SHARE_AT_BOUND, r->clamped_share[k]);
        cli_json_object(&j, cli_coef_name[k]);
        cli_json_estimate_fields(&j, &e);
        cli_json_object(&j, "percentiles");
        for (int q = 0; q < BEM_SUBSAMPLE_NPCT; q++) {
            char key[16];
            snprintf(key, sizeof key, "%g", bem_subsample_pct[q]);
            cli_json_num(&j, key, r->pct[k][q]);
        }
        cli_json_close(&j);
        cli_json_close(&j);
    }
    cli_json_close(&j);
    cli_json_array(&j, "covariance");
    for (int a = 0; a < r->p; a++) {
        cli_json_array(&j, NULL);
        for (int b = 0; b < r->p; b++) cli_json_num(&j, NULL, r->cov[a * r->p + b]);
        cli_json_close(&j);
    }
    cli_json_close(&j);
    cli_json_end(&j);
}

/* The record columns of p coefficients (BEM_SUBSAMPLE_NREC). */
static void columns(int p, char *buf, size_t size)
{
    snprintf(buf, size, "solved,MSE_mN2,%s%s%s,%s_at_0%s%s%s", cli_coef_name[0], p > 1 ? "," : "",
             p > 1 ? cli_coef_name[1] : "", cli_coef_name[0], p > 1 ? "," : "", p > 1 ? cli_coef_name[1] : "",
             p > 1 ? "_at_0" : "");
}

/* The fit, and the draws of this run (all, a shard's, or none when merged)
 * and their result. CLI_OK with *done when a part was written. */
static int draws(const char *cmd, int argc, char **argv, const cli_opts *o, const cli_merged *mg,
                 const bem_dataset *ds, const bem_model *spec, bem_fit *m,
                 bem_subsample_result *r, int *done)
{
    bem_error err = {0};
    bem_normeq ne;
    if (bem_normeq_model(ds, spec, &ne, &err) != BEM_OK) return cli_fail(cmd, &err);
    char cols[128];
    columns(ne.p, cols, sizeof cols);
    cli_items it;
    int rc = cli_items_begin(cmd, &o->shard, mg, argc, argv, (size_t)o->sub.draws,
                             BEM_SUBSAMPLE_NREC(ne.p), cols, &it);
    if (rc == CLI_OK && it.hi > it.lo &&
        bem_subsample_draws(&ne, &o->sub, it.lo, it.hi, cli_item(&it, it.lo), &err) != BEM_OK)
        rc = cli_fail(cmd, &err);
    if (rc == CLI_OK && it.partial) {
        *done = 1;
        rc = cli_items_write_part(&it);
    } else if (rc == CLI_OK &&
               (bem_fit_dataset(ds, spec, m, &err) != BEM_OK ||
                bem_subsample_summarise(ne.p, ne.n_groups, &o->sub, it.rec, r, &err) != BEM_OK)) {
        rc = cli_fail(cmd, &err);
    }
    cli_items_free(&it);
    bem_normeq_free(&ne);
    return rc;
}

int cmd_subsample(char *cmd, cli_opts *o, void *arg)
{
    subsample_own *own = arg;
    const char *data = o->p.data, *draws_out = own->draws_out, *svg = o->out.svg;
    const int json = o->out.json, quiet = o->p.quiet;
    const char *steps = o->tr.steps;
    bem_model spec;
    if (!cli_model_of_flags(cmd, &o->model, 0, &spec)) return CLI_DATA;
    /* Time-resolved rows are fitted by plain least squares, as by fit
     * (docs/time-resolved.md: a prescribed wing has no feedback). */
    spec.estimator = steps ? BEM_EST_OLS : o->est;

    cli_study s;
    bem_tr_info tr = {0};
    cli_source src;
    cli_source_once(cmd, data, &src);
    if ((steps ? cli_study_load_steps(cmd, &src, steps, &o->mo, quiet, &s, &tr)
               : cli_study_load(cmd, data, &o->mo, CLI_LOAD_SUMS, quiet, &s)) != CLI_OK)
        return CLI_DATA;
    int rc = CLI_DATA, done = 0;
    bem_fit m;
    bem_subsample_result r = {0};
    const double t0 = now();
    rc = draws(cmd, o->p.argc, o->p.argv, o, o->merged, &s.ds, &spec, &m, &r, &done);
    if (rc != CLI_OK || done) goto done;
    rc = CLI_DATA;
    if (m.fallback && !quiet) cli_warn((void *)cmd, m.fallback);
    if (!quiet && !o->merged) cli_msg(cmd, "%ld draws in %.3f s", o->sub.draws, now() - t0);
    if (draws_out) {
        cli_out f;
        if (!cli_out_open(cmd, draws_out, &f)) goto done;
        fputs(r.p == 2 ? "draw,C_Pa,C_D0\n" : "draw,C_Pa\n", f.fp);
        for (long d = 0; d < r.draws; d++) {
            fprintf(f.fp, "%ld", d + 1);
            for (int k = 0; k < r.p; k++) {
                fputc(',', f.fp);
                cli_csv_num(f.fp, r.draw[(size_t)d * (size_t)r.p + (size_t)k]);
            }
            fputc('\n', f.fp);
        }
        if (!cli_out_close(cmd, &f, 1)) goto done;
    }
    if (svg && (!cli_mkdir(cmd, svg) || !cli_write_figure(cmd, svg, fig_subsample(&r, &m))))
        goto done;
    if (json) print_json(&o->sub, &m, &r, steps, &tr);
    else print_text(data, &s, &o->sub, &m, &r, steps, &tr);
    rc = CLI_OK;
done:
    bem_tr_info_free(&tr);
    bem_subsample_free(&r);
    cli_study_free(&s);
    return rc;
}
