/* bemfit chordscan: the chordwise reference point of the quasi-steady terms (fig. 7). */
#include <stdio.h>
#include <time.h>

#include "commands.h"
#include "figures.h"
#include "groups.h"
#include "study.h"
#include "bemfit/analysis/chordscan.h"

static const char usage[] =
    "Usage: bemfit chordscan [OPTIONS] DATA\n"
    "\n"
    "Refit the model with the quasi-steady reference point at every chord position from\n"
    "the leading edge (0 %) to the trailing edge (100 %) in steps of --step, three ways:\n"
    "C_Pa and C_D0 free, C_D0 >= 0 enforced (MODEL.md section 7), and without the drag\n"
    "offset; then locate each optimum (least MSE) to 0.1 % of the chord. Walker & Taylor\n"
    "(2021, fig. 7) find the constrained optimum at 87 % chord. The velocity of a chord\n"
    "point is affine in its position, so the whole scan reads the table once and takes\n"
    "its kinematics twice (the scan, then the refinement). Needs a wingbeat table.\n"
    "\n"
    "Writes the scan as CSV (one row per chord position: chord, C_Pa, C_D0, MSE for the\n"
    "free fit; C_Pa_c, C_D0_c, MSE_c, constrained for C_D0 >= 0; C_Pa_noD0, MSE_noD0)\n"
    "and a summary of the optima on standard error.\n"
;

typedef struct {
    double step;
    int refine, summary;
} chordscan_own;

static void own_init(void *grp)
{
    chordscan_own *c = grp;
    c->step = BEM_CHORDSCAN_STEP;
    c->refine = 1;
}

static const cli_option chordscan_table[] = {
    {"--step", 0, "S", "scan step as a chord fraction", CLI_REAL, .off = offsetof(chordscan_own, step),
     .lo = BEM_CHORDSCAN_TOL, .hi = 0.5, .expect = "a chord fraction in 0.001..0.5"},
    {"--no-refine", 0, NULL, "report the best points of the scan itself, to --step, and skip\n"
     "the second pass that locates the optima to 0.1 %", CLI_UNSET,
     .off = offsetof(chordscan_own, refine)},
    {"--summary", 0, NULL, "print only the summary, on standard output", CLI_FLAG,
     .off = offsetof(chordscan_own, summary)},
};
static const cli_group chordscan_group =
    CLI_OWN_GROUP(chordscan_table, chordscan_own, own_init);
static const cli_use uses[] = {
    {&chordscan_group, NULL}, {&cli_output_group, NULL}, {&cli_model_group, NULL}};
const cli_command cmd_chordscan_command = {
    "chordscan", cmd_chordscan, "scan the chordwise reference point, 0 to 100 % (fig. 7)", usage,
    CLI_USES(uses), 1, NULL, "a wingbeat table, '-' for stdin"};

static void print_point_csv(FILE *fp, const bem_chord_point *p)
{
    const double v[9] = {p->f, p->c_pa, p->c_d0, p->mse, p->c_pa_c, p->c_d0_c, p->mse_c,
                         p->c_pa_1, p->mse_1};
    for (int k = 0; k < 9; k++) {
        if (k) fputc(',', fp);
        if (k == 7) fprintf(fp, "%d,", p->constrained);
        cli_csv_num(fp, v[k]);
    }
    fputc('\n', fp);
}

static void print_summary(FILE *fp, const bem_chordscan_result *r, double secs)
{
    fprintf(fp, "# chord scan: %zu points, step %.3g %%, optima to %.3g %% (%.2f s)\n", r->n,
            100.0 * r->step, 100.0 * r->tol, secs);
    fprintf(fp, "# C_D0 >= 0:      optimum %5.1f %% chord: C_Pa %.4f, C_D0 %.4f%s, MSE %.6g mN^2\n",
            100.0 * r->opt.f, r->opt.c_pa_c, r->opt.c_d0_c,
            r->opt.constrained ? " (at its bound)" : "", r->opt.mse_c);
    fprintf(fp, "# C_D0 free:      optimum %5.1f %% chord: C_Pa %.4f, C_D0 %.4f, MSE %.6g mN^2\n",
            100.0 * r->opt_free.f, r->opt_free.c_pa, r->opt_free.c_d0, r->opt_free.mse);
    fprintf(fp, "# no drag offset: optimum %5.1f %% chord: C_Pa %.4f, MSE %.6g mN^2\n",
            100.0 * r->opt_1.f, r->opt_1.c_pa_1, r->opt_1.mse_1);
}

static void json_point(cli_json *j, const char *key, const bem_chord_point *p, int which)
{
    cli_json_object(j, key);
    cli_json_num(j, "chord", p->f);
    cli_estimate e[2] = {{0}, {0}};
    cli_est_set(&e[0], CLI_E_VALUE, which == 0 ? p->c_pa_c : which == 1 ? p->c_pa : p->c_pa_1);
    cli_est_set(&e[1], CLI_E_VALUE, which == 0 ? p->c_d0_c : which == 1 ? p->c_d0 : 0.0);
    if (which == 0) cli_est_set(&e[1], CLI_E_AT_BOUND, p->constrained);
    if (which == 2) cli_est_set(&e[1], CLI_E_FIXED, 1);
    cli_json_object(j, "coefficients");
    for (int c = 0; c < 2; c++) cli_json_estimate(j, cli_coef_name[c], &e[c]);
    cli_json_close(j);
    cli_json_num(j, "MSE_mN2", which == 0 ? p->mse_c : which == 1 ? p->mse : p->mse_1);
    cli_json_close(j);
}

int cmd_chordscan(char *cmd, cli_opts *o, void *arg)
{
    chordscan_own *own = arg;
    const char *data = o->p.data, *svg = o->out.svg, *output = o->out.output;
    const int json = o->out.json, quiet = o->p.quiet, summary = own->summary, refine = own->refine;
    const double step = own->step;
    if (o->mo.any && o->mo.opt.f_q != BEM_DEFAULT_CHORD)
        return cli_usage_error(cmd, "--chord has no meaning here: the scan varies the reference point");

    cli_study s;
    if (cli_study_load(cmd, data, &o->mo, CLI_LOAD_KINEMATICS, quiet, &s) != CLI_OK) return CLI_DATA;
    bem_error err = {0};
    int rc = CLI_DATA;
    bem_chordscan_result r = {0};
    cli_progress pr;
    cli_progress_init(&pr, cmd, quiet);
    cli_progress_stage(&pr, refine ? "chord scan (two passes)" : "chord scan",
                       (refine ? 2 : 1) * s.ds.n);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    bem_status st = bem_chordscan_run(s.ds.n, s.set.wb, &s.mo.opt, &s.shape, step, refine,
                                      cli_progress_cb, &pr, &r, &err);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    cli_progress_done(&pr);
    if (st != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    const double secs = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    if (svg && (!cli_mkdir(cmd, svg) || !cli_write_figure(cmd, svg, fig_chordscan(&r)))) goto done;
    if (json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_int(&j, "points", (long)r.n);
        cli_json_num(&j, "step", r.step);
        cli_json_num(&j, "tolerance", r.tol);
        json_point(&j, "optimum_constrained", &r.opt, 0);
        json_point(&j, "optimum_free", &r.opt_free, 1);
        json_point(&j, "optimum_no_drag_offset", &r.opt_1, 2);
        cli_json_end(&j);
    } else if (summary) {
        print_summary(stdout, &r, secs);
    } else {
        cli_out f;
        if (!cli_out_open(cmd, output, &f)) goto done;
        fputs("chord,C_Pa,C_D0,MSE,C_Pa_c,C_D0_c,MSE_c,constrained,C_Pa_noD0,MSE_noD0\n", f.fp);
        for (size_t i = 0; i < r.n; i++) print_point_csv(f.fp, &r.pt[i]);
        if (!cli_out_close(cmd, &f, 1)) goto done;
        if (!quiet) print_summary(stderr, &r, secs);
    }
    rc = CLI_OK;
done:
    bem_chordscan_free(&r);
    cli_study_free(&s);
    return rc;
}
