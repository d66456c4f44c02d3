/* bemfit polar: fitted force coefficients against the angle of attack
 * (figs 6 and 12 of Walker & Taylor 2021). */
#include <stdio.h>

#include "commands.h"
#include "figures.h"
#include "single.h"
#include "study.h"
#include "bemfit/analysis/hover.h"
#include "bemfit/analysis/polar.h"

static const char usage[] =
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
    "the coefficients are fitted to it; without, --coef and --sd are used.\n";

CLI_SINGLE_COMMAND(polar, "--distribution",
                   "the share of |L + D| of the hovering wingbeat per 1-degree\n"
                   "bin of alpha, as CSV",
                   "fitted C_L, C_D and force direction against alpha (figs 6, 12)", usage);

int cmd_polar(char *cmd, cli_opts *o, void *arg)
{
    cli_single_own *own = arg;
    const char *svg = o->out.svg, *dist = own->file;
    cli_single h;
    int rc = cli_single_run(cmd, o, 0, &h);
    if (rc != CLI_OK) goto done;
    rc = CLI_DATA;
    const cli_coef co = h.co;
    const bem_hover_summary sum = h.d.sum;
    bem_polar_point pt[BEM_POLAR_POINTS];
    bem_polar(co.c_pa, co.c_d0, co.cov, BEM_POLAR_POINTS, pt);
    /* Figs 6b and 12b pool every wingbeat of DATA when it has kinematics. */
    bem_alpha_hist all;
    int have_all = 0;
    if (svg && o->p.data) {
        cli_study s;
        bem_error err = {0};
        if (cli_study_load(cmd, o->p.data, &o->mo, CLI_LOAD_BOTH, 1, &s) != CLI_OK) goto done;
        bem_status st = BEM_OK;
        if (cli_study_has_kinematics(&s)) {
            st = bem_alpha_hist_set(h.eng, s.ds.n, s.set.wb, co.c_pa, co.c_d0, &all, &err);
            have_all = st == BEM_OK;
        }
        cli_study_free(&s);
        if (st != BEM_OK) {
            cli_fail(cmd, &err);
            goto done;
        }
    }
    if (svg && (!cli_mkdir(cmd, svg) || !cli_write_figure(cmd, svg, fig_polar(pt, NULL, BEM_POLAR_POINTS)) ||
                !cli_write_figure(cmd, svg, fig_direction(pt, BEM_POLAR_POINTS, &sum,
                                                          have_all ? &all : NULL)) ||
                !cli_write_figure(cmd, svg, fig_alpha(have_all ? &all : NULL, &sum.hist))))
        goto done;
    if (dist) {
        cli_out d;
        if (!cli_out_open(cmd, dist, &d)) goto done;
        fputs("alpha_lo_deg,alpha_hi_deg,weight_mN,share\n", d.fp);
        for (int b = 0; b < BEM_ALPHA_BINS; b++) {
            fprintf(d.fp, "%d,%d,", b, b + 1);
            cli_csv_num(d.fp, sum.hist.weight[b]);
            fputc(',', d.fp);
            cli_csv_num(d.fp, sum.hist.weight[b] / sum.hist.total);
            fputc('\n', d.fp);
        }
        if (!cli_out_close(cmd, &d, 1)) goto done;
    }
    cli_out out;
    if (!cli_out_open(cmd, o->out.output, &out)) goto done;
    fputs("alpha_deg,C_L,C_L_sd,C_D,C_D_sd,gamma_deg\n", out.fp);
    for (int i = 0; i < BEM_POLAR_POINTS; i++) {
        const double x[6] = {pt[i].alpha, pt[i].c_l, pt[i].c_l_sd, pt[i].c_d, pt[i].c_d_sd,
                             pt[i].gamma};
        for (int k = 0; k < 6; k++) {
            if (k) fputc(',', out.fp);
            cli_csv_num(out.fp, x[k]);
        }
        fputc('\n', out.fp);
    }
    if (!cli_out_close(cmd, &out, 1)) goto done;
    if (!o->p.quiet) {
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
    cli_single_free(&h);
    return rc;
}
