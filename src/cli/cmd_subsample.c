/* bemfit subsample: robustness of the coefficients over subsamples of flight sequences. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "commands.h"
#include "figures.h"
#include "study.h"

const char cmd_subsample_usage[] =
    "Usage: bemfit subsample [OPTIONS] DATA\n"
    "\n"
    "Refit the model of MODEL.md section 7 on R random subsamples, each a fraction of the\n"
    "flight sequences drawn without replacement (Walker & Taylor 2021: 10^5 draws of\n"
    "10 %), and print per coefficient the all-data estimate, the subsample mean, s.d.\n"
    "and percentiles (2.5, 25, 50, 75, 97.5), and how often C_D0 is held at 0 by the\n"
    "constraint C_D0 >= 0. Each draw refits from per-sequence normal equations, so\n"
    "10^5 draws take a fraction of a second. The draws are a function of --seed alone.\n"
    "\n"
    "Options:\n"
    "  --json             one JSON object on standard output instead of the table\n"
    "  --draws-out FILE   every draw's coefficients as CSV\n"
    "  --svg DIR          the figure: DIR/subsample.svg and the numbers in DIR/subsample.csv\n"
    "  --no-drag-offset   fit C_Pa alone\n"
    "  --no-added-mass    leave Sigma_A out of the model\n"
    "  -q, --quiet        no progress or warnings on standard error\n"
    "\n"
    "Subsampling options:\n"
    "  --draws R          subsamples [default: 100000]\n"
    "  --fraction F       share of the flight sequences in each subsample [default: 0.1]\n"
    "  --seed S           seed of the draws; the same seed gives the same draws [default: "
    "20210103]\n";

static const char *const coef_name[2] = {"C_Pa", "C_D0"};

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void print_text(const char *data, const cli_study *s, const bem_subsample_opts *so,
                       const bem_model_fit *m, const bem_subsample_result *r)
{
    printf("bemfit subsample: %s (%s)\n", strcmp(data, "-") ? data : "<stdin>",
           s->ds.kind == BEM_INPUT_SUMS ? "sums table" : "wingbeat table");
    printf("  %zu wingbeats, %zu flight sequences; %ld draws of %zu sequences (%.3g %%), seed "
           "%llu\n\n",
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
        printf("  %-5s %10.5f %10.5f %9.5f", coef_name[j], full[j], r->mean[j], r->sd[j]);
        for (int q = 0; q < BEM_SUBSAMPLE_NPCT; q++) printf(" %9.5f", r->pct[j][q]);
        if (j == BEM_COEF_D0) printf(" %7.1f%%", 100.0 * r->clamped_share[j]);
        printf("\n");
    }
    if (r->p == 2 && r->cov[0] > 0.0 && r->cov[3] > 0.0)
        printf("\n  correlation of C_Pa and C_D0 over the draws: %.3f\n",
               r->cov[1] / sqrt(r->cov[0] * r->cov[3]));
    printf("  mean in-subsample MSE %.6g mN^2 (all data %.6g mN^2)\n", r->mse_mean, m->fit.mse);
    if (r->singular)
        printf("  %ld draws were singular (their sequences cannot determine the coefficients) "
               "and were skipped\n",
               r->singular);
}

static void print_json(const bem_subsample_opts *so, const bem_model_fit *m,
                       const bem_subsample_result *r)
{
    cli_json j;
    cli_json_begin(&j, stdout);
    cli_json_int(&j, "draws", r->draws);
    cli_json_int(&j, "singular_draws", r->singular);
    cli_json_num(&j, "fraction", so->fraction);
    cli_json_int(&j, "sequences_per_draw", (long)r->k);
    cli_json_int(&j, "N_sequences", (long)r->n_groups);
    cli_json_int(&j, "seed", (long)so->seed);
    cli_json_num(&j, "MSE_mN2", m->fit.mse);
    cli_json_num(&j, "mean_subsample_MSE_mN2", r->mse_mean);
    const double full[2] = {m->c_pa, m->c_d0};
    cli_json_object(&j, "coefficients");
    for (int k = 0; k < r->p; k++) {
        cli_json_object(&j, coef_name[k]);
        cli_json_num(&j, "all_data", full[k]);
        cli_json_num(&j, "mean", r->mean[k]);
        cli_json_num(&j, "sd", r->sd[k]);
        cli_json_object(&j, "percentiles");
        for (int q = 0; q < BEM_SUBSAMPLE_NPCT; q++) {
            char key[16];
            snprintf(key, sizeof key, "%g", bem_subsample_pct[q]);
            cli_json_num(&j, key, r->pct[k][q]);
        }
        cli_json_close(&j);
        cli_json_num(&j, "share_at_zero", r->clamped_share[k]);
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

int cmd_subsample(int argc, char **argv)
{
    static char cmd[] = "subsample";
    const char *data = NULL, *draws_out = NULL, *svg = NULL;
    int json = 0, quiet = 0;
    bem_model_spec spec = {0};
    bem_subsample_opts so;
    bem_subsample_opts_default(&so);
    cli_model_opts mo;
    cli_model_opts_init(&mo);
    cli_args a = {argc, argv, 1, cmd, 0};
    while (a.i < argc) {
        int r = cli_model_opts_parse(&a, &mo);
        if (r == 0) r = cli_subsample_opts_parse(&a, &so);
        if (r < 0) return CLI_USAGE;
        if (r > 0) continue;
        if (cli_flag(&a, "--json")) json = 1;
        else if (cli_flag(&a, "--quiet") || cli_flag(&a, "-q")) quiet = 1;
        else if (cli_flag(&a, "--no-drag-offset")) spec.no_drag_offset = 1;
        else if (cli_flag(&a, "--no-added-mass")) spec.no_added_mass = 1;
        else if (cli_value(&a, "--draws-out", &draws_out) || cli_value(&a, "--svg", &svg)) {
            if (a.bad) return CLI_USAGE;
        } else if (!cli_operand(&a, &data)) {
            return CLI_USAGE;
        }
    }
    if (!data) return cli_usage_error(cmd, "missing DATA (a wingbeat or sums table, '-' for stdin)");
    if (cli_same_file(draws_out, data))
        return cli_usage_error(cmd, "--draws-out '%s' is the input file", draws_out);

    cli_study s;
    if (cli_study_load(cmd, data, &mo, 0, quiet, &s) != CLI_OK) return CLI_DATA;
    bem_error err = {0};
    int rc = CLI_DATA;
    bem_model_fit m;
    bem_normeq ne = {0};
    bem_subsample_result r = {0};
    if (bem_model_fit_run(&s.ds, &spec, &m, &err) != BEM_OK ||
        bem_normeq_model(&s.ds, &spec, &ne, &err) != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    const double t0 = now();
    if (bem_subsample_run(&ne, &so, &r, &err) != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    if (!quiet) cli_msg(cmd, "%ld draws in %.3f s", so.draws, now() - t0);
    if (draws_out) {
        cli_out o;
        if (!cli_out_open(cmd, draws_out, &o)) goto done;
        fputs(r.p == 2 ? "draw,C_Pa,C_D0\n" : "draw,C_Pa\n", o.fp);
        for (long d = 0; d < r.draws; d++) {
            fprintf(o.fp, "%ld", d + 1);
            for (int k = 0; k < r.p; k++) {
                fputc(',', o.fp);
                cli_csv_num(o.fp, r.draw[(size_t)d * (size_t)r.p + (size_t)k]);
            }
            fputc('\n', o.fp);
        }
        if (!cli_out_close(cmd, &o, 1)) goto done;
    }
    if (svg && (!cli_mkdir(cmd, svg) || !cli_write_figure(cmd, svg, fig_subsample(&r, &m))))
        goto done;
    if (json) print_json(&so, &m, &r);
    else print_text(data, &s, &so, &m, &r);
    rc = CLI_OK;
done:
    bem_subsample_free(&r);
    bem_normeq_free(&ne);
    cli_study_free(&s);
    return rc;
}
