/* bemfit converge: discretisation convergence of the hovering wingbeat (fig. S2). */
#include <stdio.h>
#include <string.h>

#include "bemfit/analysis/convergence.h"
#include "bemfit/core/error.h"
#include "bemfit/io/wbset.h"
#include "bemfit/kin/wing.h"
#include "commands.h"
#include "figures.h"
#include "groups.h"
#include "study.h"

static const char usage[] =
    "Usage: bemfit converge [OPTIONS]\n"
    "\n"
    "How the time mean of |L + D + A| (both wings) through the standard hovering wingbeat\n"
    "depends on the discretisation: for 1 to 1000 blade elements per wing (at the time\n"
    "steps of --steps) and for 10 to 10 000 time steps (at the elements of --elements).\n"
    "Walker & Taylor (2021, fig. S2) report changes of 0.30 % from 20 to 1000 elements\n"
    "and 0.14 % from 100 to 10 000 steps. Writes CSV (kind, n, mean_abs_F_mN,\n"
    "change_pct from the default " CLI_STR(BEM_DEFAULT_ELEMENTS) " elements or "
    CLI_STR(BEM_DEFAULT_STEPS) " steps) and a summary on standard\n"
    "error.\n";

#define MAX_COUNTS 64

typedef struct {
    int el[MAX_COUNTS], st[MAX_COUNTS];
    size_t n_el, n_st;
} converge_own;

static void own_init(void *grp)
{
    converge_own *c = grp;
    c->n_el = c->n_st = BEM_CONV_GRID;
    memcpy(c->el, bem_conv_elements, sizeof bem_conv_elements);
    memcpy(c->st, bem_conv_steps, sizeof bem_conv_steps);
}

/* A comma-separated list of counts into out[0..*n). */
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

static int set_elements(const char *cmd, const char *opt, const char *v, void *grp)
{
    converge_own *c = grp;
    return parse_list(cmd, opt, v, c->el, &c->n_el);
}

static int set_steps(const char *cmd, const char *opt, const char *v, void *grp)
{
    converge_own *c = grp;
    return parse_list(cmd, opt, v, c->st, &c->n_st);
}

static void show_list(char *buf, size_t size, const int *v, size_t n)
{
    size_t len = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < n && len < size; i++)
        len += (size_t)snprintf(buf + len, size - len, "%s%d", i ? "," : "", v[i]);
}

static void show_elements(const void *grp, char *buf, size_t size)
{
    const converge_own *c = grp;
    show_list(buf, size, c->el, c->n_el);
}

static void show_steps(const void *grp, char *buf, size_t size)
{
    const converge_own *c = grp;
    show_list(buf, size, c->st, c->n_st);
}

static const cli_option converge_table[] = {
    {"--element-counts", 0, "LIST", "elements to try", CLI_CALL, .call = set_elements,
     .show = show_elements},
    {"--step-counts", 0, "LIST", "time steps to try", CLI_CALL, .call = set_steps,
     .show = show_steps},
};
static const cli_group converge_group =
    CLI_OWN_GROUP(converge_table, converge_own, own_init);
static const cli_use uses[] = {{&converge_group, NULL},
                               {&cli_coef_group, "--sd"},
                               {&cli_wingbeat_group, NULL},
                               {&cli_output_group, "--json"},
                               {&cli_model_group, NULL}};
const cli_command cmd_converge_command = {
    "converge", cmd_converge, "discretisation: mean |F| against elements and steps (fig. S2)",
    usage, CLI_USES(uses), 0, " (the wingbeat is given with --wingbeat FILE)", NULL};

int cmd_converge(char *cmd, cli_opts *o, void *arg)
{
    converge_own *c = arg;
    const int *el = c->el, *st = c->st;
    const size_t n_el = c->n_el, n_st = c->n_st;
    bem_wingbeat_set one = {0};
    bem_wing_shape shape = {0};
    bem_error err = {0};
    int rc = CLI_DATA;
    bem_conv_point pe[MAX_COUNTS], ps[MAX_COUNTS];
    if (cli_load_wingbeat(cmd, &o->wb, &one) != CLI_OK) return CLI_DATA;
    if (!cli_wing_shape(cmd, &o->mo, &shape)) goto done;
    if (bem_convergence_run(&one.wb[0], &shape, &o->mo.opt, o->coef.c_pa, o->coef.c_d0, el, n_el,
                            st, n_st, pe, ps, &err) != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    if (o->out.svg && (!cli_mkdir(cmd, o->out.svg) ||
                       !cli_write_figure(cmd, o->out.svg, fig_convergence(pe, n_el, ps, n_st))))
        goto done;
    cli_out f;
    if (!cli_out_open(cmd, o->out.output, &f)) goto done;
    fputs("kind,n,mean_abs_F_mN,change_pct\n", f.fp);
    for (int k = 0; k < 2; k++) {
        const bem_conv_point *p = k ? ps : pe;
        for (size_t i = 0; i < (k ? n_st : n_el); i++) {
            fprintf(f.fp, "%s,%d,", k ? "steps" : "elements", p[i].n);
            cli_csv_num(f.fp, p[i].mean_abs_f);
            fputc(',', f.fp);
            cli_csv_num(f.fp, p[i].change_pct);
            fputc('\n', f.fp);
        }
    }
    if (!cli_out_close(cmd, &f, 1)) goto done;
    if (!o->p.quiet)
        fprintf(stderr,
                "# mean |F| changes by %+.3f %% from 20 to %d elements (at %d steps) and by "
                "%+.4f %% from 100 to %d steps (at %d elements)\n",
                pe[n_el - 1].change_pct, pe[n_el - 1].n, o->mo.opt.n_t, ps[n_st - 1].change_pct,
                ps[n_st - 1].n, o->mo.opt.n_e);
    rc = CLI_OK;
done:
    bem_wing_shape_free(&shape);
    bem_wingbeat_set_free(&one);
    return rc;
}
