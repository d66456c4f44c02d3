/* bemfit converge: discretisation convergence of the hovering wingbeat (fig. S2). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/convergence.h"
#include "bemfit/core/error.h"
#include "bemfit/io/wbset.h"
#include "bemfit/kin/wing.h"
#include "commands.h"
#include "figures.h"
#include "study.h"

const char cmd_converge_usage[] =
    "Usage: bemfit converge [OPTIONS]\n"
    "\n"
    "How the time mean of |L + D + A| (both wings) through the standard hovering wingbeat\n"
    "depends on the discretisation: for 1 to 1000 blade elements per wing (at the time\n"
    "steps of --steps) and for 10 to 10 000 time steps (at the elements of --elements).\n"
    "Walker & Taylor (2021, fig. S2) report changes of 0.30 % from 20 to 1000 elements\n"
    "and 0.14 % from 100 to 10 000 steps. Writes CSV (kind, n, mean_abs_F_mN,\n"
    "change_pct from the default 20 elements or 100 steps) and a summary on standard\n"
    "error.\n"
    "\n"
    "Options:\n"
    "  --coef CPA,CD0     coefficients [default: 2.70,0.15, Walker & Taylor 2021]\n"
    "  --element-counts LIST  elements to try [default: 1,2,5,10,20,50,100,200,500,1000]\n"
    "  --step-counts LIST     time steps to try [default: 10,20,50,100,200,500,1000,2000,\n"
    "                     5000,10000]\n"
    "  --svg DIR          the figure: DIR/convergence.svg and DIR/convergence.csv\n"
    "  -o, --output FILE  write the table to FILE (atomically) instead of standard output\n"
    "  -q, --quiet        no summary on standard error\n"
    "\n"
    "Wingbeat:\n"
    "  --wingbeat FILE    use a wingbeat of FILE instead of the built-in standard hovering\n"
    "                     wingbeat (data/hover.csv)\n"
    "  --row N            which row of FILE (1-based) [default: 1]\n";

#define MAX_COUNTS 64
static const int default_elements[] = {1, 2, 5, 10, 20, 50, 100, 200, 500, 1000};
static const int default_steps[] = {10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000};

static int parse_list(const char *cmd, const char *opt, const char *s, int *out, size_t *n)
{
    *n = 0;
    while (*s) {
        char item[32];
        size_t len = strcspn(s, ",");
        if (len == 0 || len >= sizeof item || *n == MAX_COUNTS) {
            cli_usage_error(cmd, "%s: expected a comma-separated list of at most %d counts",
                            opt, MAX_COUNTS);
            return 0;
        }
        memcpy(item, s, len);
        item[len] = '\0';
        long v;
        if (!cli_parse_int(cmd, opt, item, 1, 1000000, &v)) return 0;
        out[(*n)++] = (int)v;
        s += len + (s[len] == ',');
    }
    if (*n == 0) {
        cli_usage_error(cmd, "%s: empty list", opt);
        return 0;
    }
    return 1;
}

int cmd_converge(int argc, char **argv)
{
    static char cmd[] = "converge";
    const char *svg = NULL, *output = "-", *file = NULL, *v;
    long row = 1;
    int quiet = 0;
    cli_coef co;
    cli_coef_default(&co);
    int el[MAX_COUNTS], st[MAX_COUNTS];
    size_t n_el = sizeof default_elements / sizeof *default_elements,
           n_st = sizeof default_steps / sizeof *default_steps;
    memcpy(el, default_elements, sizeof default_elements);
    memcpy(st, default_steps, sizeof default_steps);
    cli_model_opts mo;
    cli_model_opts_init(&mo);
    cli_args a = {argc, argv, 1, cmd, 0};
    while (a.i < argc) {
        const char *arg = argv[a.i];
        int r = cli_model_opts_parse(&a, &mo);
        if (r == 0) r = cli_wingbeat_opts_parse(&a, &file, &row);
        if (r < 0) return CLI_USAGE;
        if (r > 0) continue;
        if (cli_flag(&a, "--quiet") || cli_flag(&a, "-q")) quiet = 1;
        else if (cli_value(&a, "--coef", &v)) {
            if (a.bad || !cli_parse_pair(cmd, "--coef", CLI_COEF_FORM, v, &co.c_pa, &co.c_d0))
                return CLI_USAGE;
        } else if (cli_value(&a, "--element-counts", &v)) {
            if (a.bad || !parse_list(cmd, "--element-counts", v, el, &n_el)) return CLI_USAGE;
        } else if (cli_value(&a, "--step-counts", &v)) {
            if (a.bad || !parse_list(cmd, "--step-counts", v, st, &n_st)) return CLI_USAGE;
        } else if (cli_value(&a, "--svg", &svg) || cli_value(&a, "--output", &output) ||
                   cli_value(&a, "-o", &output)) {
            if (a.bad) return CLI_USAGE;
        } else if (arg[0] == '-' && arg[1] != '\0') {
            return cli_usage_error(cmd, "unknown option '%s'", arg);
        } else {
            return cli_usage_error(cmd, "unexpected argument '%s' (the wingbeat is given with "
                                        "--wingbeat FILE)", arg);
        }
    }
    bem_wingbeat_set one = {0};
    bem_wing_shape shape = {0};
    bem_error err = {0};
    int rc = CLI_DATA;
    bem_conv_point pe[MAX_COUNTS], ps[MAX_COUNTS];
    if (cli_load_wingbeat(cmd, file, row, &one) != CLI_OK) return CLI_DATA;
    if (!cli_wing_shape(cmd, &mo, &shape)) goto done;
    if (bem_convergence_run(&one.wb[0], &shape, &mo.opt, co.c_pa, co.c_d0, el, n_el, st, n_st,
                            pe, ps, &err) != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    if (svg && (!cli_mkdir(cmd, svg) ||
                !cli_write_figure(cmd, svg, fig_convergence(pe, n_el, ps, n_st))))
        goto done;
    cli_out o;
    if (!cli_out_open(cmd, output, &o)) goto done;
    fputs("kind,n,mean_abs_F_mN,change_pct\n", o.fp);
    for (int k = 0; k < 2; k++) {
        const bem_conv_point *p = k ? ps : pe;
        for (size_t i = 0; i < (k ? n_st : n_el); i++) {
            fprintf(o.fp, "%s,%d,", k ? "steps" : "elements", p[i].n);
            cli_csv_num(o.fp, p[i].mean_abs_f);
            fputc(',', o.fp);
            cli_csv_num(o.fp, p[i].change_pct);
            fputc('\n', o.fp);
        }
    }
    if (!cli_out_close(cmd, &o, 1)) goto done;
    if (!quiet)
        fprintf(stderr,
                "# mean |F| changes by %+.3f %% from 20 to %d elements (at %d steps) and by "
                "%+.4f %% from 100 to %d steps (at %d elements)\n",
                pe[n_el - 1].change_pct, pe[n_el - 1].n, mo.opt.n_t, ps[n_st - 1].change_pct,
                ps[n_st - 1].n, mo.opt.n_e);
    rc = CLI_OK;
done:
    bem_wing_shape_free(&shape);
    bem_wingbeat_set_free(&one);
    return rc;
}
