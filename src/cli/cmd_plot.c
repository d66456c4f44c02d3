/* bemfit plot: the data figures (figs 3, 4, 5, 8, 9 of Walker & Taylor 2021). */
#include <stdlib.h>

#include "commands.h"
#include "figures.h"
#include "groups.h"
#include "study.h"
#include "bemfit/io/wbset.h"

static const char usage[] =
    "Usage: bemfit plot [OPTIONS] --svg DIR DATA\n"
    "\n"
    "Fit the model to DATA and draw, as DIR/ID.svg with the plotted numbers in DIR/ID.csv:\n"
    "  forces       histograms of the measured force per body axis and, for a wingbeat\n"
    "               table, of the body acceleration (fig. 3)\n"
    "  individuals  wingbeat frequency and stroke amplitude over all wingbeats and per\n"
    "               individual, with the standard hovering wingbeat (fig. 4; needs a\n"
    "               wingbeat table)\n"
    "  kinematics   how often each stroke angle, deviation, root pitch and mid-span\n"
    "               angle of attack occurs at each phase of the wingbeat, with the\n"
    "               hovering wingbeat over it (fig. 5; needs a wingbeat table)\n"
    "  fit          fitted against measured force per body axis as 2-D histograms with\n"
    "               the 1:1 and least-squares lines (fig. 8)\n"
    "  sequence     measured and fitted force through one flight sequence (fig. 9)\n"
    "A sums table carries no kinematics: the figures that need them are skipped with a\n"
    "note, and the sequence is drawn against the wingbeat number instead of time.\n";

typedef struct {
    const char *sequence;
} plot_own;

static const cli_option plot_table[] = {
    {"--sequence", 0, "ID", "the flight sequence of the 'sequence' figure", CLI_TEXT,
     .off = offsetof(plot_own, sequence), .def = "the longest"},
};
static const cli_group plot_group = CLI_OWN_GROUP(plot_table, plot_own, NULL);
static const cli_use uses[] = {
    {&plot_group, NULL}, {&cli_output_group, "--output --json"},
    CLI_FIT_USES};
const cli_command cmd_plot_command = {
    "plot", cmd_plot, "figures of the data and the fit as SVG + CSV (figs 3, 4, 5, 8, 9)", usage,
    CLI_USES(uses), 1, NULL, "a wingbeat or sums table, '-' for stdin"};

int cmd_plot(char *cmd, cli_opts *o, void *arg)
{
    plot_own *own = arg;
    const char *data = o->p.data, *svg = o->out.svg, *seq = own->sequence;
    const int quiet = o->p.quiet;
    if (!svg) return cli_usage_error(cmd, "missing --svg DIR (where the figures go)");

    cli_study s;
    if (cli_study_load(cmd, data, &o->mo, CLI_LOAD_BOTH, quiet, &s) != CLI_OK) return CLI_DATA;
    bem_error err = {0};
    const bem_model spec = {.estimator = o->est};
    bem_fit m;
    int rc = CLI_DATA;
    if (bem_fit_dataset(&s.ds, &spec, &m, &err) != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    if (!cli_mkdir(cmd, svg)) goto done;
    bem_plot *seqfig = fig_sequence(&s, &m, seq, NULL);
    if (!seqfig && seq) {
        cli_msg(cmd, "%s: no flight sequence '%s'", s.src.name, seq);
        goto done;
    }
    if (!cli_write_figure(cmd, svg, seqfig) || !cli_write_figure(cmd, svg, fig_forces(&s)) ||
        !cli_write_figure(cmd, svg, fig_fit(&s.ds, &m)))
        goto done;
    if (cli_study_has_kinematics(&s)) {
        /* The standard hovering wingbeat (shipped) as the reference of figs 4 and 5. */
        bem_wingbeat_set hover = {0};
        bem_kin_density d;
        bem_engine *eng = NULL;
        int ok = bem_wingbeat_set_hover(&hover, &err) == BEM_OK &&
                 (eng = bem_engine_new(&s.mo.opt, &s.shape, &err)) != NULL &&
                 bem_kin_density_run(eng, s.ds.n, s.set.wb, &hover.wb[0], 1.0, 0.0, NULL, &d, &err) == BEM_OK;
        if (!ok) cli_fail(cmd, &err);
        ok = ok && cli_write_figure(cmd, svg, fig_individuals(&s, &hover.wb[0])) &&
             cli_write_figure(cmd, svg, fig_kinematics(&d));
        double *cov = ok ? fig_covariates(&s, m.c_pa, m.c_d0, &err) : NULL;
        if (ok && !cov) cli_fail(cmd, &err);
        ok = ok && cov && cli_write_figure(cmd, svg, fig_tip_separation(&s.ds, &m, cov));
        free(cov);
        if (eng) bem_kin_density_free(&d);
        bem_engine_free(eng);
        bem_wingbeat_set_free(&hover);
        if (!ok) goto done;
    } else if (!quiet) {
        cli_msg(cmd, "%s is a sums table: it carries no kinematics, so the acceleration panels "
                     "of 'forces' and the 'individuals' figure (frequency, stroke amplitude) are "
                     "left out",
                data);
    }
    rc = CLI_OK;
done:
    cli_study_free(&s);
    return rc;
}
