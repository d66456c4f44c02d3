/* bemfit polar: fitted force coefficients against the angle of attack
 * (figs 6 and 12 of Walker & Taylor 2021). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"
#include "figures.h"
#include "study.h"
#include "bemfit/analysis/hover.h"
#include "bemfit/analysis/polar.h"

const char cmd_polar_usage[] =
    "Usage: bemfit polar [OPTIONS] [DATA]\n"
    "\n"
    "The force coefficients the fitted model implies for a wing at angle of attack alpha\n"
    "(MODEL.md section 6; the paper's eqs 4.1-4.2):\n"
    "  C_L = C_Pa sin(a) cos(a) = (C_Pa/2) sin 2a\n"
    "  C_D = C_Pa sin^2(a) + C_D0 = (C_Pa/2 + C_D0) - (C_Pa/2) cos 2a\n"
    "and the angle gamma of the resultant to the chord, atan2((C_Pa + C_D0) sin a,\n"
    "C_D0 cos a) (fig. 12a), each with its s.d. from the covariance of the coefficients.\n"
    "Writes CSV (alpha_deg, C_L, C_L_sd, C_D, C_D_sd, gamma_deg, one row per degree) and,\n"
    "on standard error, the double-angle form with the numbers and how the quasi-steady\n"
    "force of the standard hovering wingbeat is spread over alpha (fig. 12b). With DATA\n"
    "the coefficients are fitted to it; without, --coef and --sd are used.\n"
    "\n"
    "Options:\n"
    "  --coef CPA,CD0     coefficients without DATA [default: 2.70,0.15]\n"
    "  --sd SPA,SD0       their s.d. without DATA (uncorrelated) [default: 0.04,0.07]\n"
    "  --distribution FILE  the share of |L + D| of the hovering wingbeat per 1-degree bin\n"
    "                     of alpha, as CSV\n"
    "  --svg DIR          figures: DIR/polar.svg, DIR/direction.svg (and their .csv)\n"
    "  -o, --output FILE  write the table to FILE (atomically) instead of standard output\n"
    "  -q, --quiet        no summary or progress on standard error\n"
    "\n"
    "Wingbeat (for the alpha distribution):\n"
    "  --wingbeat FILE    use a wingbeat of FILE instead of the built-in standard hovering\n"
    "                     wingbeat (data/hover.csv)\n"
    "  --row N            which row of FILE (1-based) [default: 1]\n"
    "\n"
    "Subsampling options (with DATA):\n"
    "  --draws R, --fraction F, --seed S   as for 'bemfit subsample'\n";

#define NPOLAR 91 /* one point per degree */

int cmd_polar(int argc, char **argv)
{
    static char cmd[] = "polar";
    const char *data = NULL, *svg = NULL, *output = "-", *dist = NULL, *file = NULL, *v;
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
        } else if (cli_value(&a, "--svg", &svg) || cli_value(&a, "--distribution", &dist) ||
                   cli_value(&a, "--output", &output) || cli_value(&a, "-o", &output)) {
            if (a.bad) return CLI_USAGE;
        } else if (!cli_operand(&a, &data)) {
            return CLI_USAGE;
        }
    }
    if (cli_same_file(output, data) || cli_same_file(dist, data))
        return cli_usage_error(cmd, "an output is the input file '%s'", data);
    if (cli_coef_resolve(cmd, data, &mo, &so, quiet, &co) != CLI_OK) return CLI_DATA;

    bem_polar_point pt[NPOLAR];
    bem_polar(co.c_pa, co.c_d0, co.cov, NPOLAR, pt);
    bem_wingbeat_set one = {0};
    bem_wing_shape shape = {0};
    bem_error err = {0};
    int rc = CLI_DATA;
    if (cli_load_wingbeat(cmd, file, row, &one) != CLI_OK) return CLI_DATA;
    bem_engine *eng = cli_engine(cmd, &mo, &shape);
    bem_hover_step *st = malloc((size_t)mo.opt.n_t * sizeof *st);
    bem_hover_summary sum;
    if (!eng) goto done;
    if (!st) {
        cli_msg(cmd, "out of memory");
        goto done;
    }
    if (bem_hover_run(eng, &one.wb[0], co.c_pa, co.c_d0, co.cov, st, &sum, &err) != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    if (svg && (!cli_mkdir(cmd, svg) || !cli_write_figure(cmd, svg, fig_polar(pt, NPOLAR)) ||
                !cli_write_figure(cmd, svg, fig_direction(pt, NPOLAR, &sum))))
        goto done;
    if (dist) {
        cli_out o;
        if (!cli_out_open(cmd, dist, &o)) goto done;
        fputs("alpha_lo_deg,alpha_hi_deg,weight_mN,share\n", o.fp);
        for (int b = 0; b < BEM_ALPHA_BINS; b++) {
            fprintf(o.fp, "%d,%d,", b, b + 1);
            cli_csv_num(o.fp, sum.hist.weight[b]);
            fputc(',', o.fp);
            cli_csv_num(o.fp, sum.hist.weight[b] / sum.hist.total);
            fputc('\n', o.fp);
        }
        if (!cli_out_close(cmd, &o, 1)) goto done;
    }
    cli_out o;
    if (!cli_out_open(cmd, output, &o)) goto done;
    fputs("alpha_deg,C_L,C_L_sd,C_D,C_D_sd,gamma_deg\n", o.fp);
    for (int i = 0; i < NPOLAR; i++) {
        const double x[6] = {pt[i].alpha, pt[i].c_l, pt[i].c_l_sd, pt[i].c_d, pt[i].c_d_sd,
                             pt[i].gamma};
        for (int k = 0; k < 6; k++) {
            if (k) fputc(',', o.fp);
            cli_csv_num(o.fp, x[k]);
        }
        fputc('\n', o.fp);
    }
    if (!cli_out_close(cmd, &o, 1)) goto done;
    if (!quiet) {
        fprintf(stderr, "# C_Pa %.4f, C_D0 %.4f (%s)\n", co.c_pa, co.c_d0,
                co.fitted ? "fitted" : "given");
        fprintf(stderr, "# C_L = %.4f sin 2a;  C_D = %.4f - %.4f cos 2a  (eqs 4.1-4.2)\n",
                co.c_pa / 2, co.c_pa / 2 + co.c_d0, co.c_pa / 2);
        fprintf(stderr, "# largest C_L %.4f at 45 deg; C_D from %.4f (0 deg) to %.4f (90 deg)\n",
                co.c_pa / 2, co.c_d0, co.c_pa + co.c_d0);
        fprintf(stderr, "# hovering wingbeat: %.1f %% of |L+D| below 45 deg, mode %d-%d deg\n",
                100.0 * sum.below45, sum.mode_alpha, sum.mode_alpha + 1);
    }
    rc = CLI_OK;
done:
    free(st);
    bem_engine_free(eng);
    bem_wing_shape_free(&shape);
    bem_wingbeat_set_free(&one);
    return rc;
}
