/* bemfit fit: the two-coefficient least-squares fit of MODEL.md §7. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "bemfit/dataset.h"
#include "bemfit/model.h"
#include "cli.h"
#include "commands.h"

const char cmd_fit_usage[] =
    "Usage: bemfit fit [OPTIONS] DATA\n"
    "\n"
    "Fit  F_meas - Sigma_A = C_Pa Sigma_Pa + C_D0 Sigma_D0 + eps  over the three lab\n"
    "axes of every wingbeat by linear least squares (QR + SVD through LAPACK), with\n"
    "C_D0 >= 0 enforced. DATA is a wingbeat table or a sums table written by\n"
    "'bemfit sums' (detected from the header). Prints the coefficients with standard\n"
    "errors clustered by flight sequence and naive ones, the MSE (mN^2) and, per body\n"
    "axis, slope, intercept and R^2 of fitted on measured force.\n"
    "\n"
    "Options:\n"
    "  --json             one JSON object on standard output instead of the summary\n"
    "  --residuals FILE   per-wingbeat CSV: ids, measured, model and residual force in\n"
    "                     lab and body axes (mN), and every input column not used\n"
    "  --no-drag-offset   fit C_Pa alone (C_D0 = 0)\n"
    "  --no-added-mass    leave Sigma_A out of the model\n"
    "  -q, --quiet        no progress or warnings on standard error\n";

static const char *const axis_names[3] = {"x_b", "y_b", "z_b"};

static void progress(void *ctx, size_t done)
{
    fprintf(stderr, "\rbemfit %s: %zu wingbeats...", (const char *)ctx, done);
}

/* A number of the summary, or "-" where it is undefined (clustered errors
 * of a single flight sequence, the line fit of an axis whose measured force
 * does not vary), so that the text never shows "nan". */
static const char *num(char buf[32], int prec, double v, const char *unit)
{
    if (!isfinite(v)) return "-";
    snprintf(buf, 32, "%.*f%s", prec, v, unit);
    return buf;
}

static void print_summary(const char *data, const bem_dataset *ds, const cli_model_opts *mo,
                          const bem_model_fit *m)
{
    const bem_fit_result *f = &m->fit;
    char b[4][32];
    printf("bemfit fit: %s (%s)\n", strcmp(data, "-") ? data : "<stdin>",
           ds->kind == BEM_INPUT_SUMS ? "sums table" : "wingbeat table");
    printf("  %zu wingbeats, %zu flight sequences, %zu insects\n", m->n, m->n_seq, m->n_insect);
    printf("  model: F_meas%s = C_Pa Sigma_Pa%s\n", m->spec.no_added_mass ? "" : " - Sigma_A",
           m->spec.no_drag_offset ? "" : " + C_D0 Sigma_D0");
    if (ds->kind == BEM_INPUT_WINGBEATS)
        printf("  %d time steps, %d elements per wing, reference point %.3g chord%s%s\n",
               mo->opt.n_t, mo->opt.n_e, mo->opt.f_q, mo->opt.flat_plate ? ", flat plate" : "",
               mo->opt.no_body_motion ? ", no body motion" : "");
    printf("\n  %-6s %12s %14s %12s\n", "", "estimate", "s.e. cluster", "s.e. naive");
    printf("  %-6s %12.5f %14s %12s\n", "C_Pa", m->c_pa, num(b[0], 5, f->se_cluster[0], ""),
           num(b[1], 5, f->se[0], ""));
    if (!m->spec.no_drag_offset) {
        if (m->c_d0_constrained)
            printf("  %-6s %12.5f %14s %12s   (held at its bound: the unconstrained fit "
                   "gave C_D0 < 0)\n",
                   "C_D0", 0.0, "-", "-");
        else
            printf("  %-6s %12.5f %14s %12s\n", "C_D0", m->c_d0,
                   num(b[0], 5, f->se_cluster[1], ""), num(b[1], 5, f->se[1], ""));
    }
    printf("\n  MSE %.6g mN^2 (RMS error %.4g mN over %zu axis-wingbeats)\n", f->mse, sqrt(f->mse),
           f->n_obs);
    printf("\n  fitted on measured force, body axes (mean attitude):\n");
    printf("  %-5s %8s %14s %8s %18s %18s\n", "axis", "slope", "intercept/mN", "R^2",
           "measured mean sd", "fitted mean sd");
    int undefined = 0;
    for (int ax = 0; ax < 3; ax++) {
        const bem_line_fit *l = &m->axis[ax];
        undefined |= !isfinite(l->r2);
        printf("  %-5s %8s %14s %8s %9.4f %8.4f %9.4f %8.4f\n", axis_names[ax],
               num(b[0], 4, l->slope, ""), num(b[1], 4, l->intercept, ""),
               num(b[2], 1, 100.0 * l->r2, "%"), l->x_mean, l->x_sd, l->y_mean, l->y_sd);
    }
    if (undefined)
        printf("\n  note: '-': slope or R^2 undefined, the measured or the fitted force does "
               "not vary on that axis.\n");
    if (m->n_seq < 30)
        printf("\n  note: only %zu flight sequences; clustered standard errors need many "
               "sequences to be reliable.\n",
               m->n_seq);
}

static void print_json(const bem_dataset *ds, const cli_model_opts *mo, const bem_model_fit *m)
{
    const bem_fit_result *f = &m->fit;
    cli_json j;
    cli_json_begin(&j, stdout);
    cli_json_num(&j, "C_Pa", m->c_pa);
    cli_json_num(&j, "C_D0", m->c_d0);
    cli_json_bool(&j, "C_D0_constrained", m->c_d0_constrained);
    cli_json_num(&j, "MSE_mN2", f->mse);
    const char *const se_kind[2] = {"se_naive", "se_cluster"};
    for (int k = 0; k < 2; k++) {
        const double *se = k == 0 ? f->se : f->se_cluster;
        cli_json_object(&j, se_kind[k]);
        cli_json_num(&j, "C_Pa", se[0]);
        cli_json_num(&j, "C_D0", m->spec.no_drag_offset || m->c_d0_constrained ? (double)NAN : se[1]);
        cli_json_close(&j);
    }
    cli_json_int(&j, "N_wingbeats", (long)m->n);
    cli_json_int(&j, "N_sequences", (long)m->n_seq);
    cli_json_int(&j, "N_insects", (long)m->n_insect);
    cli_json_num(&j, "condition_number", f->cond);
    cli_json_object(&j, "body_axes");
    for (int ax = 0; ax < 3; ax++) {
        const bem_line_fit *l = &m->axis[ax];
        cli_json_object(&j, axis_names[ax]);
        cli_json_num(&j, "slope", l->slope);
        cli_json_num(&j, "intercept_mN", l->intercept);
        cli_json_num(&j, "R2", l->r2);
        cli_json_num(&j, "measured_mean_mN", l->x_mean);
        cli_json_num(&j, "measured_sd_mN", l->x_sd);
        cli_json_num(&j, "fitted_mean_mN", l->y_mean);
        cli_json_num(&j, "fitted_sd_mN", l->y_sd);
        cli_json_close(&j);
    }
    cli_json_close(&j);
    cli_json_str(&j, "source", ds->kind == BEM_INPUT_SUMS ? "sums table" : "wingbeat table");
    cli_json_object(&j, "options");
    cli_json_int(&j, "n_t", mo->opt.n_t);
    cli_json_int(&j, "n_e", mo->opt.n_e);
    cli_json_num(&j, "f_q", mo->opt.f_q);
    cli_json_bool(&j, "flat_plate", mo->opt.flat_plate);
    cli_json_bool(&j, "no_body_motion", mo->opt.no_body_motion);
    cli_json_bool(&j, "no_d0", m->spec.no_drag_offset);
    cli_json_bool(&j, "no_am", m->spec.no_added_mass);
    cli_json_close(&j);
    cli_json_end(&j);
}

int cmd_fit(int argc, char **argv)
{
    static char cmd[] = "fit";
    const char *data = NULL, *residuals = NULL;
    int json = 0, quiet = 0;
    bem_model_spec spec = {0};
    cli_model_opts mo;
    cli_model_opts_init(&mo);
    cli_args a = {argc, argv, 1, cmd, 0};
    while (a.i < argc) {
        const char *arg = argv[a.i];
        int r = cli_model_opts_parse(&a, &mo);
        if (r < 0) return CLI_USAGE;
        if (r > 0) continue;
        if (cli_flag(&a, "--json")) json = 1;
        else if (cli_flag(&a, "--quiet") || cli_flag(&a, "-q")) quiet = 1;
        else if (cli_flag(&a, "--no-drag-offset")) spec.no_drag_offset = 1;
        else if (cli_flag(&a, "--no-added-mass")) spec.no_added_mass = 1;
        else if (cli_value(&a, "--residuals", &residuals)) {
            if (a.bad) return CLI_USAGE;
        } else if (arg[0] == '-' && arg[1] != '\0') {
            return cli_usage_error(cmd, "unknown option '%s'", arg);
        } else if (!data) {
            data = arg;
            a.i++;
        } else {
            return cli_usage_error(cmd, "more than one DATA file ('%s', '%s')", data, arg);
        }
    }
    if (!data) return cli_usage_error(cmd, "missing DATA (a wingbeat or sums table, '-' for stdin)");
    if (cli_same_file(residuals, data) || cli_same_file(residuals, mo.wing))
        return cli_usage_error(cmd, "--residuals '%s' is an input file; it would be replaced",
                               residuals);

    bem_wing_shape shape;
    bem_engine *eng = cli_engine(cmd, &mo, &shape);
    if (!eng) return CLI_DATA;
    bem_error err = {0};
    bem_dataset ds;
    int rc = CLI_DATA;
    int show_progress = !quiet && isatty(2);
    bem_status st = bem_dataset_load(data, eng, quiet ? NULL : cli_warn, (void *)cmd,
                                     show_progress ? progress : NULL, (void *)cmd, &ds, &err);
    if (show_progress) fputs("\r\033[K", stderr);
    bem_engine_free(eng);
    bem_wing_shape_free(&shape);
    if (st != BEM_OK) return cli_fail(cmd, &err);
    if (ds.kind == BEM_INPUT_SUMS && mo.any && !quiet)
        cli_warn((void *)cmd, "model options (--steps, --chord, ...) have no effect on a sums "
                              "table: its sums were computed when it was written");
    bem_model_fit m;
    if (bem_model_fit_run(&ds, &spec, &m, &err) != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    if (residuals) {
        cli_out out;
        if (!cli_out_open(cmd, residuals, &out)) goto done;
        cli_write_wingbeat_forces(out.fp, &ds, m.c_pa, m.c_d0, !spec.no_added_mass);
        if (!cli_out_close(cmd, &out, 1)) goto done;
    }
    if (json) print_json(&ds, &mo, &m);
    else print_summary(data, &ds, &mo, &m);
    rc = CLI_OK;
done:
    bem_dataset_free(&ds);
    return rc;
}
