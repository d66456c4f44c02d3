/* bemfit hover: time histories with uncertainty bands (fig. 10) and spanwise
 * distributions (fig. 11) of the standard hovering wingbeat. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"
#include "figures.h"
#include "study.h"
#include "bemfit/analysis/hover.h"

const char cmd_hover_usage[] =
    "Usage: bemfit hover [OPTIONS] [DATA]\n"
    "\n"
    "Lift, drag, added mass and total force through the standard hovering wingbeat, in\n"
    "body axes at the instantaneous attitude and vertically (lab Z), both wings together,\n"
    "each with its +/- 1 s.d. from the uncertainty of the coefficients: the forces are\n"
    "linear in C_Pa and C_D0, so var(F) = g^T Cov g per component (Walker & Taylor 2021,\n"
    "fig. 10). With DATA the coefficients are fitted to it and Cov is their covariance\n"
    "over subsamples of the flight sequences; without, --coef and --sd are used.\n"
    "\n"
    "Writes CSV: s, t_ms, then PART_COMP_mN and PART_COMP_sd for PART lift, drag, am,\n"
    "total and COMP xb, yb, zb, vertical, then the mid-span angle of attack of each wing.\n"
    "A summary follows on standard error (vertical force against the weight, shares of\n"
    "lift, drag and added mass, force below 45 deg).\n"
    "\n"
    "Options:\n"
    "  --coef CPA,CD0     coefficients without DATA [default: 2.70,0.15]\n"
    "  --sd SPA,SD0       their s.d. without DATA (uncorrelated) [default: 0.04,0.07]\n"
    "  --span FILE        the spanwise distribution of the right wing at the start and\n"
    "                     middle of each half-stroke (fig. 11) as CSV\n"
    "  --svg DIR          figures: DIR/hover.svg, DIR/span.svg (and their .csv)\n"
    "  -o, --output FILE  write the history to FILE (atomically) instead of standard output\n"
    "  -q, --quiet        no summary or progress on standard error\n"
    "\n"
    "Wingbeat:\n"
    "  --wingbeat FILE    use a wingbeat of FILE instead of the built-in standard hovering\n"
    "                     wingbeat (data/hover.csv)\n"
    "  --row N            which row of FILE (1-based) [default: 1]\n"
    "\n"
    "Subsampling options (with DATA):\n"
    "  --draws R, --fraction F, --seed S   as for 'bemfit subsample'\n";

static const char *const part_key[BEM_NPART] = {"lift", "drag", "am", "total"};
static const char *const comp_key[BEM_NCOMP] = {"xb", "yb", "zb", "vertical"};

static void write_history(FILE *fp, const bem_hover_step *st, int n_t)
{
    fputs("s,t_ms", fp);
    for (int p = 0; p < BEM_NPART; p++)
        for (int c = 0; c < BEM_NCOMP; c++)
            fprintf(fp, ",%s_%s_mN,%s_%s_sd", part_key[p], comp_key[c], part_key[p], comp_key[c]);
    fputs(",alpha_mid_R_deg,alpha_mid_L_deg\n", fp);
    for (int t = 0; t < n_t; t++) {
        cli_csv_num(fp, st[t].s);
        fputc(',', fp);
        cli_csv_num(fp, st[t].t * 1e3);
        for (int p = 0; p < BEM_NPART; p++)
            for (int c = 0; c < BEM_NCOMP; c++) {
                fputc(',', fp);
                cli_csv_num(fp, st[t].f[p][c]);
                fputc(',', fp);
                cli_csv_num(fp, st[t].sd[p][c]);
            }
        for (int w = 0; w < 2; w++) {
            fputc(',', fp);
            cli_csv_num(fp, st[t].alpha_mid[w]);
        }
        fputc('\n', fp);
    }
}

static void write_span(FILE *fp, const bem_span_point *const sp[4], int n_e, const double ph[4])
{
    static const char *const phase_name[4] = {"downstroke_start", "downstroke_mid",
                                              "upstroke_start", "upstroke_mid"};
    fputs("phase,s,r_hat,alpha_deg,speed_m_s", fp);
    for (int p = 0; p < BEM_NPART; p++)
        for (int c = 0; c < 3; c++) fprintf(fp, ",%s_%s_mN_per_mm", part_key[p], comp_key[c]);
    fputc('\n', fp);
    for (int k = 0; k < 4; k++)
        for (int j = 0; j < n_e; j++) {
            const bem_span_point *x = &sp[k][j];
            fprintf(fp, "%s,", phase_name[k]);
            const double v[4] = {ph[k], x->r_hat, x->alpha, x->speed};
            for (int i = 0; i < 4; i++) {
                if (i) fputc(',', fp);
                cli_csv_num(fp, v[i]);
            }
            for (int p = 0; p < BEM_NPART; p++)
                for (int c = 0; c < 3; c++) {
                    fputc(',', fp);
                    cli_csv_num(fp, x->f[p][c]);
                }
            fputc('\n', fp);
        }
}

int cmd_hover(int argc, char **argv)
{
    static char cmd[] = "hover";
    const char *data = NULL, *svg = NULL, *output = "-", *span = NULL, *file = NULL, *v;
    long row = 1;
    int quiet = 0;
    cli_coef co;
    cli_coef_default(&co);
    bem_subsample_opts so;
    bem_subsample_opts_default(&so);
    cli_model_opts mo;
    cli_model_opts_init(&mo);
    cli_args a = {argc, argv, 1, cmd, 0};
    while (a.i < argc) {
        int r = cli_model_opts_parse(&a, &mo);
        if (r == 0) r = cli_subsample_opts_parse(&a, &so);
        if (r == 0) r = cli_wingbeat_opts_parse(&a, &file, &row);
        if (r < 0) return CLI_USAGE;
        if (r > 0) continue;
        if (cli_flag(&a, "--quiet") || cli_flag(&a, "-q")) quiet = 1;
        else if (cli_value(&a, "--coef", &v)) {
            if (a.bad || !cli_parse_pair(cmd, "--coef", CLI_COEF_FORM, v, &co.c_pa, &co.c_d0))
                return CLI_USAGE;
        } else if (cli_value(&a, "--sd", &v)) {
            if (a.bad || !cli_parse_pair(cmd, "--sd", CLI_SD_FORM, v, &co.sd_pa, &co.sd_d0))
                return CLI_USAGE;
        } else if (cli_value(&a, "--svg", &svg) || cli_value(&a, "--span", &span) ||
                   cli_value(&a, "--output", &output) || cli_value(&a, "-o", &output)) {
            if (a.bad) return CLI_USAGE;
        } else if (!cli_operand(&a, &data)) {
            return CLI_USAGE;
        }
    }
    if (cli_same_file(output, data) || cli_same_file(span, data))
        return cli_usage_error(cmd, "an output is the input file '%s'", data);
    if (cli_coef_resolve(cmd, data, &mo, &so, quiet, &co) != CLI_OK) return CLI_DATA;

    bem_wingbeat_set one = {0};
    bem_wing_shape shape = {0};
    bem_error err = {0};
    int rc = CLI_DATA;
    if (cli_load_wingbeat(cmd, file, row, &one) != CLI_OK) return CLI_DATA;
    bem_engine *eng = cli_engine(cmd, &mo, &shape);
    const int n_t = mo.opt.n_t, n_e = mo.opt.n_e;
    bem_hover_step *st = malloc((size_t)n_t * sizeof *st);
    bem_span_point *spm = malloc(4 * (size_t)n_e * sizeof *spm);
    bem_hover_summary sum;
    double ph[4];
    if (!eng) goto done;
    if (!st || !spm) {
        cli_msg(cmd, "out of memory");
        goto done;
    }
    const bem_wingbeat *wb = &one.wb[0];
    const bem_span_point *sp[4] = {spm, spm + n_e, spm + 2 * n_e, spm + 3 * n_e};
    bem_stroke_phases(wb, ph);
    if (bem_hover_run(eng, wb, co.c_pa, co.c_d0, co.cov, st, &sum, &err) != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    for (int k = 0; k < 4; k++)
        if (bem_span_run(eng, wb, ph[k], BEM_WING_R, co.c_pa, co.c_d0, spm + k * n_e, &err) !=
            BEM_OK) {
            cli_fail(cmd, &err);
            goto done;
        }
    if (svg && (!cli_mkdir(cmd, svg) ||
                !cli_write_figure(cmd, svg, fig_hover(st, n_t, wb->period, ph[2])) ||
                !cli_write_figure(cmd, svg, fig_span(sp, n_e, ph))))
        goto done;
    if (span) {
        cli_out o;
        if (!cli_out_open(cmd, span, &o)) goto done;
        write_span(o.fp, sp, n_e, ph);
        if (!cli_out_close(cmd, &o, 1)) goto done;
    }
    cli_out o;
    if (!cli_out_open(cmd, output, &o)) goto done;
    write_history(o.fp, st, n_t);
    if (!cli_out_close(cmd, &o, 1)) goto done;
    if (!quiet) {
        fprintf(stderr, "# C_Pa %.4f \xc2\xb1 %.4f, C_D0 %.4f \xc2\xb1 %.4f (%s); %d steps, %d elements\n",
                co.c_pa, co.sd_pa, co.c_d0, co.sd_d0,
                co.fitted ? "fitted, s.d. over subsamples" : "given", n_t, n_e);
        fprintf(stderr, "# mean vertical force %.4f mN, weight %.4f mN (%.1f %% of weight)\n",
                sum.vert[BEM_PART_TOTAL], sum.weight, 100.0 * sum.vert[BEM_PART_TOTAL] / sum.weight);
        fprintf(stderr, "# shares of the vertical force: lift %.1f %%, drag %.1f %%, added mass "
                        "%.1f %%\n",
                100.0 * sum.share[0], 100.0 * sum.share[1], 100.0 * sum.share[2]);
        fprintf(stderr, "# quasi-steady force |L+D| below 45 deg: %.1f %%, mode alpha %d-%d deg; "
                        "upstroke starts at s = %.3f\n",
                100.0 * sum.below45, sum.mode_alpha, sum.mode_alpha + 1, ph[2]);
    }
    rc = CLI_OK;
done:
    free(st);
    free(spm);
    bem_engine_free(eng);
    bem_wing_shape_free(&shape);
    bem_wingbeat_set_free(&one);
    return rc;
}
