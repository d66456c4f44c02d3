/* bemfit ablate: the ablation table of Walker & Taylor (2021), table 1. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "commands.h"
#include "figures.h"
#include "groups.h"
#include "study.h"
#include "bemfit/analysis/ablate.h"
#include "bemfit/analysis/chordscan.h"

static const char usage[] =
    "Usage: bemfit ablate [OPTIONS] DATA\n"
    "\n"
    "The rows of Walker & Taylor's table 1 on DATA: the full model; no drag offset\n"
    "(C_D0 = 0); no drag offset or added mass; a flat-plate wing (mid-span pitch at every\n"
    "element); no body motion (hinge held still); and the chordwise reference point\n"
    "optimised under C_D0 >= 0 (by a chord scan, as 'bemfit chordscan'). Each row gives\n"
    "the reference point, the number of fitted parameters, C_Pa and C_D0 +/- their s.d.\n"
    "over subsamples of the flight sequences, the MSE, its change from the full model\n"
    "and R^2 per body axis. The last three rows recompute the blade-element sums and need\n"
    "a wingbeat table; for a sums table they are reported as unavailable.\n"
;

static void own_init(void *grp) { ((bem_ablation_opts *)grp)->chord_opt = (double)NAN; }

static const cli_option ablate_table[] = {
    {"--chord-opt", 0, "F", "take the optimised reference point as F instead of scanning",
     CLI_REAL, .off = offsetof(bem_ablation_opts, chord_opt), .lo = 0.0, .hi = 1.0,
     .expect = "a chord fraction in [0, 1]", .def = ""},
};
static const cli_group ablate_group = CLI_OWN_GROUP(ablate_table, bem_ablation_opts, own_init);
static const cli_use uses[] = {{&ablate_group, NULL},
                               {&cli_output_group, "--output"},
                               {&cli_subsample_group, NULL},
                               CLI_FIT_USES};
const cli_command cmd_ablate_command = {"ablate", cmd_ablate,
                                        "the ablation table (the paper's table 1)", usage,
                                        CLI_USES(uses), 1, NULL, "a wingbeat or sums table, '-' for stdin"};

static void print_text(const char *data, const cli_study *s, const bem_subsample_opts *so,
                       const bem_ablation_row *rows)
{
    char b[2][64];
    printf("bemfit ablate: %s (%s), %zu wingbeats, %zu flight sequences\n",
           cli_data_name(data),
           s->ds.kind == BEM_INPUT_SUMS ? "sums table" : "wingbeat table", s->ds.n, s->ds.n_seq);
    printf("  +/- : s.d. over %ld subsamples of %.3g %% of the flight sequences (seed %llu)\n\n",
           so->draws, 100.0 * so->fraction, (unsigned long long)so->seed);
    printf("  %-29s %7s %6s %17s %17s %11s %8s   %s\n", "model", "ref.pt", "param", "C_Pa",
           "C_D0", "MSE (mN^2)", "change", "R^2 x_b   y_b   z_b");
    for (int k = 0; k < BEM_ABL_COUNT; k++) {
        const bem_ablation_row *r = &rows[k];
        printf("  %-29s", bem_ablation_name(r->kind));
        if (!r->available) {
            printf(" %7s  needs the kinematics of a wingbeat table\n", "-");
            continue;
        }
        char ch[32];
        if (k == BEM_ABL_FULL) snprintf(ch, sizeof ch, "-");
        else snprintf(ch, sizeof ch, "%+.1f%%", r->mse_change_pct);
        const int d0 = k != BEM_ABL_NO_D0 && k != BEM_ABL_NO_D0_AM;
        /* "±" is two bytes but one column: widths count bytes, so add one. */
        const char *pa = cli_pm(b[0], r->c_pa, r->sd_pa, 3);
        const char *dd = d0 ? cli_pm(b[1], r->c_d0, r->c_d0_constrained ? (double)NAN : r->sd_d0, 3) : "-";
        printf(" %6.1f%% %6d %*s %*s %11.6f %8s   %5.1f %5.1f %5.1f%s\n", 100.0 * r->f_q,
               r->n_param, 17 + (strstr(pa, "\xc2\xb1") != NULL), pa,
               17 + (strstr(dd, "\xc2\xb1") != NULL), dd, r->mse, ch, 100.0 * r->r2[0],
               100.0 * r->r2[1], 100.0 * r->r2[2], r->c_d0_constrained ? "  (C_D0 at its bound)" : "");
    }
}

static void print_json(const bem_ablation_row *rows)
{
    cli_json j;
    cli_json_begin(&j, stdout);
    cli_json_array(&j, "rows");
    for (int k = 0; k < BEM_ABL_COUNT; k++) {
        const bem_ablation_row *r = &rows[k];
        cli_json_object(&j, NULL);
        cli_json_str(&j, "model", bem_ablation_name(r->kind));
        cli_json_bool(&j, "available", r->available);
        cli_json_num(&j, "reference_point", r->f_q);
        cli_json_int(&j, "parameters", r->n_param);
        cli_json_object(&j, "coefficients");
        for (int c = 0; c < 2; c++) {
            cli_estimate e = {0};
            cli_est_set(&e, CLI_E_VALUE, c ? r->c_d0 : r->c_pa);
            cli_est_set(&e, CLI_E_SD, c ? r->sd_d0 : r->sd_pa);
            if (c) cli_est_set(&e, CLI_E_AT_BOUND, r->c_d0_constrained);
            cli_json_estimate(&j, cli_coef_name[c], &e);
        }
        cli_json_close(&j);
        cli_json_num(&j, "MSE_mN2", r->mse);
        cli_json_num(&j, "MSE_change_pct", r->mse_change_pct);
        cli_axes ax = {0};
        for (int q = 0; q < 3; q++) cli_axes_set(&ax, q, CLI_A_R2, r->r2[q]);
        cli_json_body_axes(&j, &ax);
        cli_json_close(&j);
    }
    cli_json_close(&j);
    cli_json_end(&j);
}

int cmd_ablate(char *cmd, cli_opts *o, void *arg)
{
    bem_ablation_opts *ao = arg;
    ao->sub = o->sub;
    ao->estimator = o->est;
    const char *data = o->p.data, *svg = o->out.svg;
    const int json = o->out.json, quiet = o->p.quiet;

    cli_study s;
    if (cli_study_load(cmd, data, &o->mo, CLI_LOAD_BOTH, quiet, &s) != CLI_OK) return CLI_DATA;
    ao->base = s.mo.opt;
    ao->shape = &s.shape;
    bem_error err = {0};
    int rc = CLI_DATA;
    bem_ablation_row rows[BEM_ABL_COUNT] = {{0}};
    bem_status st;
    cli_progress pr;
    cli_progress_init(&pr, cmd, quiet);
    if (cli_study_has_kinematics(&s) && isnan(ao->chord_opt)) {
        bem_chordscan_result cs;
        cli_progress_stage(&pr, "chord scan (two passes)", 2 * s.ds.n);
        st = bem_chordscan_run(s.ds.n, s.set.wb, &ao->base, &s.shape, BEM_CHORDSCAN_STEP, 1,
                               cli_progress_cb, &pr, &cs, &err);
        cli_progress_done(&pr);
        if (st != BEM_OK) {
            cli_fail(cmd, &err);
            goto done;
        }
        ao->chord_opt = cs.opt.f;
        bem_chordscan_free(&cs);
    }
    if (cli_study_has_kinematics(&s))
        cli_progress_stage(&pr, "recomputing the sums for the kinematic ablations", 3 * s.ds.n);
    st = bem_ablation_run(&s.ds, cli_study_has_kinematics(&s) ? s.set.wb : NULL, ao,
                                     cli_progress_cb, &pr, rows, &err);
    cli_progress_done(&pr);
    if (st != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    if (svg && (!cli_mkdir(cmd, svg) || !cli_write_figure(cmd, svg, fig_ablation(rows)) ||
                !cli_write_figure(cmd, svg, fig_ablation_draws(rows))))
        goto done;
    if (json) print_json(rows);
    else print_text(data, &s, &ao->sub, rows);
    rc = CLI_OK;
done:
    bem_ablation_free(rows);
    cli_study_free(&s);
    return rc;
}
