/* bemfit predict: force time histories (MODEL.md §6) and per-wingbeat forces. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/engine/blade.h"
#include "bemfit/fit/design.h"
#include "bemfit/io/dataset.h"
#include "bemfit/io/shipped.h"
#include "bemfit/io/table.h"
#include "bemfit/kin/wing.h"
#include "bemfit/kin/wingbeat.h"
#include "cli.h"
#include "commands.h"

const char cmd_predict_usage[] =
    "Usage: bemfit predict --hover [OPTIONS]\n"
    "       bemfit predict [OPTIONS] DATA\n"
    "\n"
    "With --hover: the time history of the standard hovering wingbeat (data/hover.csv):\n"
    "per step the phase s, time, and per wing lift, drag and added-mass force in body\n"
    "axes at the instantaneous attitude, the mid-span angle of attack, the total, and\n"
    "the vertical (lab Z) components, in mN. A summary follows on standard error: the\n"
    "stroke-averaged vertical force against the weight, the shares of lift, drag and\n"
    "added mass in it, and how much quasi-steady force arises below and above 45 deg.\n"
    "\n"
    "With DATA: predicted forces per wingbeat for the given coefficients, without\n"
    "fitting: ids, measured, model and residual force in lab and body axes (mN).\n"
    "\n"
    "Options:\n"
    "  --coef CPA,CD0     coefficients [default: 2.70,0.15, Walker & Taylor 2021]\n"
    "  --hover            the built-in standard hovering wingbeat\n"
    "  --history N        the time history of row N (1-based) of DATA instead\n"
    "  --summary          print only the summary, on standard output\n"
    "  --lab              time history in lab axes instead of body axes\n"
    "  --no-added-mass    per-wingbeat forces without Sigma_A\n"
    "  -o, --output FILE  write to FILE (atomically) instead of standard output\n";

typedef struct {
    double c_pa, c_d0;
    int summary, lab, with_am;
} predict_opts;

static void history_header(FILE *fp, int lab)
{
    const char *ax = lab ? "XYZ" : "xyz";
    fputs("s,t_ms", fp);
    for (int w = 0; w < 2; w++) {
        const char side = w == 0 ? 'R' : 'L';
        const char *kinds[3] = {"lift", "drag", "am"};
        for (int k = 0; k < 3; k++)
            for (int i = 0; i < 3; i++) fprintf(fp, ",%s_%c_%c", kinds[k], side, ax[i]);
        fprintf(fp, ",alpha_mid_%c_deg", side);
    }
    for (int i = 0; i < 3; i++) fprintf(fp, ",total_%c", ax[i]);
    fputs(",lift_vertical,drag_vertical,am_vertical,total_vertical\n", fp);
}

static int run_history(const char *cmd, bem_engine *eng, const bem_wingbeat *wb,
                       const predict_opts *po, FILE *fp)
{
    const int n_t = bem_engine_options(eng)->n_t;
    bem_history_step *st = malloc((size_t)n_t * sizeof *st);
    bem_history_step *lab = malloc((size_t)n_t * sizeof *lab);
    bem_alpha_hist hist;
    bem_error err = {0};
    int rc = CLI_DATA;
    if (!st || !lab) {
        cli_msg(cmd, "out of memory for %d time steps", n_t);
        goto done;
    }
    if (bem_engine_history(eng, wb, po->c_pa, po->c_d0, !po->lab, st, NULL, &err) != BEM_OK ||
        bem_engine_history(eng, wb, po->c_pa, po->c_d0, 0, lab, &hist, &err) != BEM_OK) {
        cli_fail(cmd, &err);
        goto done;
    }
    double vert[4] = {0}, mag = 0.0; /* lift, drag, am, total */
    for (int t = 0; t < n_t; t++) {
        double v[4] = {0};
        for (int w = 0; w < 2; w++) {
            v[0] += lab[t].lift[w][2];
            v[1] += lab[t].drag[w][2];
            v[2] += lab[t].am[w][2];
        }
        v[3] = lab[t].total[2];
        for (int k = 0; k < 4; k++) vert[k] += v[k] / n_t;
        mag += sqrt(lab[t].total[0] * lab[t].total[0] + lab[t].total[1] * lab[t].total[1] +
                    lab[t].total[2] * lab[t].total[2]) / n_t;
        if (po->summary) continue;
        if (t == 0) history_header(fp, po->lab);
        const bem_history_step *s = &st[t];
        cli_csv_num(fp, s->s);
        fputc(',', fp);
        cli_csv_num(fp, s->t * 1e3);
        for (int w = 0; w < 2; w++) {
            const double *parts[3] = {s->lift[w], s->drag[w], s->am[w]};
            for (int k = 0; k < 3; k++)
                for (int i = 0; i < 3; i++) {
                    fputc(',', fp);
                    cli_csv_num(fp, parts[k][i]);
                }
            fputc(',', fp);
            cli_csv_num(fp, s->alpha_mid[w]);
        }
        for (int i = 0; i < 3; i++) {
            fputc(',', fp);
            cli_csv_num(fp, s->total[i]);
        }
        for (int k = 0; k < 4; k++) {
            fputc(',', fp);
            cli_csv_num(fp, v[k]);
        }
        fputc('\n', fp);
    }
    double below = 0.0, mode_w = -1.0;
    int mode = 0;
    for (int b = 0; b < BEM_ALPHA_BINS; b++) {
        if (b < 45) below += hist.weight[b];
        if (hist.weight[b] > mode_w) {
            mode_w = hist.weight[b];
            mode = b;
        }
    }
    /* Shares of a zero total (a wing that does not move) are undefined:
     * print "-", not "nan". */
    char pct[5][16];
    const double share[5] = {vert[0] / vert[3], vert[1] / vert[3], vert[2] / vert[3],
                             below / hist.total, 1.0 - below / hist.total};
    for (int k = 0; k < 5; k++) {
        if (isfinite(share[k])) snprintf(pct[k], sizeof pct[k], "%.1f%%", 100.0 * share[k]);
        else snprintf(pct[k], sizeof pct[k], "-");
    }
    FILE *sf = po->summary ? fp : stderr;
    const double weight = wb->mass * BEM_G0 * 1e3;
    fprintf(sf, "# C_Pa %.4g, C_D0 %.4g; %d steps, %d elements\n", po->c_pa, po->c_d0, n_t,
            bem_engine_options(eng)->n_e);
    fprintf(sf, "# mean vertical force %.4f mN, weight %.4f mN (%.1f%% of weight)\n", vert[3],
            weight, 100.0 * vert[3] / weight);
    fprintf(sf, "# shares of the vertical force: lift %s, drag %s, added mass %s\n", pct[0],
            pct[1], pct[2]);
    if (hist.total > 0.0)
        fprintf(sf, "# quasi-steady force |L+D| below 45 deg: %s, above: %s; mode alpha %d-%d "
                    "deg\n",
                pct[3], pct[4], mode, mode + 1);
    else
        fprintf(sf, "# quasi-steady force |L+D| is zero: no angle-of-attack distribution\n");
    fprintf(sf, "# time mean of |L+D+A| (both wings): %.6f mN\n", mag);
    rc = CLI_OK;
done:
    free(st);
    free(lab);
    return rc;
}

/* Time history of row `row` (1-based) of an input. */
static int history_of(const char *cmd, bem_input *in, long row_no, bem_engine *eng,
                      const predict_opts *po, FILE *fp)
{
    bem_error err = {0};
    if (bem_input_kind_of(in) != BEM_INPUT_WINGBEATS) {
        cli_msg(cmd, "%s: a time history needs a wingbeat table, not a sums table",
                bem_input_name(in));
        return CLI_DATA;
    }
    bem_row row;
    int got = 0;
    for (long k = 0; k < row_no; k++) {
        if (bem_input_next(in, &row, &got, &err) != BEM_OK) return cli_fail(cmd, &err);
        if (!got) {
            cli_msg(cmd, "%s: --history %ld: the table has only %ld rows", bem_input_name(in),
                    row_no, k);
            return CLI_DATA;
        }
    }
    return run_history(cmd, eng, &row.wb, po, fp);
}

int cmd_predict(int argc, char **argv)
{
    static char cmd[] = "predict";
    const char *data = NULL, *output = "-", *v;
    int hover = 0;
    long history = 0;
    predict_opts po = {2.70, 0.15, 0, 0, 1};
    cli_model_opts mo;
    cli_model_opts_init(&mo);
    cli_args a = {argc, argv, 1, cmd, 0};
    while (a.i < argc) {
        int r = cli_model_opts_parse(&a, &mo);
        if (r < 0) return CLI_USAGE;
        if (r > 0) continue;
        if (cli_flag(&a, "--hover")) hover = 1;
        else if (cli_flag(&a, "--summary")) po.summary = 1;
        else if (cli_flag(&a, "--lab")) po.lab = 1;
        else if (cli_flag(&a, "--no-added-mass")) po.with_am = 0;
        else if (cli_value(&a, "--coef", &v)) {
            if (a.bad || !cli_parse_pair(cmd, "--coef", CLI_COEF_FORM, v, &po.c_pa, &po.c_d0))
                return CLI_USAGE;
        } else if (cli_value(&a, "--history", &v)) {
            if (a.bad || !cli_parse_int(cmd, "--history", v, 1, 1000000000L, &history))
                return CLI_USAGE;
        } else if (cli_value(&a, "--output", &output) || cli_value(&a, "-o", &output)) {
            if (a.bad) return CLI_USAGE;
        } else if (!cli_operand(&a, &data)) {
            return CLI_USAGE;
        }
    }
    if (hover == !!data)
        return cli_usage_error(cmd, "give either --hover or a DATA file");
    if (history && !data) return cli_usage_error(cmd, "--history needs a DATA file");
    if (cli_same_file(output, data) || cli_same_file(output, mo.wing))
        return cli_usage_error(cmd, "--output '%s' is an input file; it would be replaced", output);

    bem_wing_shape shape;
    bem_engine *eng = cli_engine(cmd, &mo, &shape);
    if (!eng) return CLI_DATA;
    bem_error err = {0};
    int rc = CLI_DATA;
    cli_out out = {0};
    bem_input *in = NULL;
    bem_dataset ds = {0};
    if (hover || history) {
        const char *text = bem_hover_csv();
        in = hover ? bem_input_open_mem("hover.csv (built in)", text, strlen(text), cli_warn,
                                        (void *)cmd, &err)
                   : bem_input_open(data, cli_warn, (void *)cmd, &err);
        if (!in) {
            cli_fail(cmd, &err);
            goto done;
        }
        if (!cli_out_open(cmd, output, &out)) goto done;
        rc = history_of(cmd, in, hover ? 1 : history, eng, &po, out.fp);
    } else {
        if (bem_dataset_load(data, eng, cli_warn, (void *)cmd, NULL, NULL, &ds, &err) != BEM_OK) {
            cli_fail(cmd, &err);
            goto done;
        }
        if (!cli_out_open(cmd, output, &out)) goto done;
        bem_design d;
        double *none = NULL;
        if (bem_design_from_dataset(&ds, 0, NULL, &d, &none, &err) != BEM_OK) {
            cli_fail(cmd, &err);
            goto done;
        }
        bem_design_model m = {.spec = {.no_added_mass = !po.with_am}};
        bem_design_fit given = {.coef_pa = po.c_pa, .coef_d0 = po.c_d0};
        cli_write_wingbeat_forces(out.fp, &ds, &d, &m, &given);
        rc = CLI_OK;
    }
    if (!cli_out_close(cmd, &out, rc == CLI_OK)) rc = CLI_DATA;
done:
    bem_dataset_free(&ds);
    bem_input_close(in);
    bem_engine_free(eng);
    bem_wing_shape_free(&shape);
    return rc;
}
