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
#include "commands.h"
#include "groups.h"

static const char usage[] =
    "Usage: bemfit predict --hover [OPTIONS]\n"
    "       bemfit predict --wingbeat FILE [--row N] [OPTIONS]\n"
    "       bemfit predict [OPTIONS] DATA\n"
    "\n"
    "With --hover: the time history of the standard hovering wingbeat (data/hover.csv):\n"
    "per step the phase s, time, and per wing lift, drag and added-mass force in body\n"
    "axes at the instantaneous attitude, the mid-span angle of attack, the total, and\n"
    "the vertical (lab Z) components, in mN. A summary follows on standard error: the\n"
    "stroke-averaged vertical force against the weight, the shares of lift, drag and\n"
    "added mass in it, and how much quasi-steady force arises below and above 45 deg.\n"
    "With --wingbeat FILE, or DATA and --row N, the same for row N of that table.\n"
    "With --moments each step adds each wing's aerodynamic moment, C_Pa mu_Pa + C_D0\n"
    "mu_D0 + mu_A (MODEL.md section 9), and their sum: M_R_xb, M_R_yb, M_R_zb, M_L_...,\n"
    "M_xb, ... in uN m, body axes at the instantaneous attitude (x_b roll, y_b pitch,\n"
    "z_b yaw), about the centre of mass or each wing's hinge (--moment-about); the\n"
    "summary adds their stroke averages.\n"
    "\n"
    "With DATA: predicted forces per wingbeat for the given coefficients, without\n"
    "fitting: ids, measured, model and residual force in lab and body axes (mN).\n";

typedef struct {
    int hover, summary, lab;
} predict_own;

static const cli_option predict_table[] = {
    {"--hover", 0, NULL, "the built-in standard hovering wingbeat", CLI_FLAG,
     .off = offsetof(predict_own, hover)},
    {"--summary", 0, NULL, "print only the summary, on standard output", CLI_FLAG,
     .off = offsetof(predict_own, summary)},
    {"--lab", 0, NULL, "time history in lab axes instead of body axes", CLI_FLAG,
     .off = offsetof(predict_own, lab)},
};
static const cli_group predict_group = CLI_OWN_GROUP(predict_table, predict_own, NULL);
static const cli_use uses[] = {{&predict_group, NULL},
                               {&cli_coef_group, "--sd"},
                               {&cli_wingbeat_group, NULL},
                               {&cli_moments_group, NULL},
                               {&cli_output_group, "--json --svg"},
                               {&cli_model_flags_group, "--no-drag-offset --term"},
                               {&cli_model_group, NULL}};
const cli_command cmd_predict_command = {
    "predict", cmd_predict, "force time histories of the hover wingbeat, or per-wingbeat forces",
    usage, CLI_USES(uses), 1, NULL, NULL};

typedef struct {
    double c_pa, c_d0;
    int summary, lab;
    cli_moments mom;
} predict_opts;

static const char *const mom_axis[3] = {"xb", "yb", "zb"};

static void history_header(FILE *fp, int lab, int moments)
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
    fputs(",lift_vertical,drag_vertical,am_vertical,total_vertical", fp);
    for (int w = 0; moments && w < 3; w++)
        for (int i = 0; i < 3; i++) fprintf(fp, ",M%s_%s", w == 0 ? "_R" : w == 1 ? "_L" : "", mom_axis[i]);
    fputc('\n', fp);
}

/* The model moment of each wing at every step (MODEL.md §9): C_Pa mu_Pa +
 * C_D0 mu_D0 + mu_A about `about`, body axes, uN m, into m[t][side][axis]. */
static bem_status step_moments(bem_engine *eng, const bem_wingbeat *wb, const predict_opts *po,
                               int n_t, double (*m)[2][3], bem_error *err)
{
    double *s = malloc((size_t)n_t * sizeof *s);
    bem_sums *sums = malloc((size_t)n_t * sizeof *sums);
    bem_moments *mu = malloc((size_t)n_t * sizeof *mu);
    bem_status st = s && sums && mu ? BEM_OK : bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    for (int t = 0; st == BEM_OK && t < n_t; t++) s[t] = (double)t / n_t; /* the grid, §9 */
    if (st == BEM_OK)
        st = bem_engine_instants(eng, wb, (size_t)n_t, s, po->mom.about, sums, mu, err);
    for (int t = 0; st == BEM_OK && t < n_t; t++)
        for (int w = 0; w < 2; w++)
            for (int a = 0; a < 3; a++)
                m[t][w][a] = po->c_pa * mu[t].pa[w][a] + po->c_d0 * mu[t].d0[w][a] + mu[t].am[w][a];
    free(s);
    free(sums);
    free(mu);
    return st;
}

/* where: "FILE:LINE" of the row, for the messages, or NULL (--hover). */
static int run_history(const char *cmd, bem_engine *eng, const bem_wingbeat *wb,
                       const predict_opts *po, FILE *fp, const char *where)
{
    const int n_t = bem_engine_options(eng)->n_t;
    bem_history_step *st = malloc((size_t)n_t * sizeof *st);
    bem_history_step *lab = malloc((size_t)n_t * sizeof *lab);
    double(*mom)[2][3] = po->mom.moments ? malloc((size_t)n_t * sizeof *mom) : NULL;
    bem_alpha_hist hist;
    bem_error err = {0};
    int rc = CLI_DATA;
    if (!st || !lab || (po->mom.moments && !mom)) {
        cli_msg(cmd, "out of memory for %d time steps", n_t);
        goto done;
    }
    if (bem_engine_history(eng, wb, po->c_pa, po->c_d0, !po->lab, st, NULL, &err) != BEM_OK ||
        bem_engine_history(eng, wb, po->c_pa, po->c_d0, 0, lab, &hist, &err) != BEM_OK ||
        (mom && step_moments(eng, wb, po, n_t, mom, &err) != BEM_OK)) {
        if (where) cli_msg(cmd, "%s: %s", where, err.msg);
        else cli_fail(cmd, &err);
        goto done;
    }
    if (mom && po->mom.about == BEM_MOMENT_COM && !wb->has_com)
        cli_msg(cmd, "warning: the wingbeat has no com_x_mm, com_y_mm, com_z_mm columns: moments "
                     "about the body origin");
    double vert[4] = {0}, mag = 0.0, mean_mom[3][3] = {{0}}; /* lift, drag, am, total */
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
        for (int w = 0; mom && w < 2; w++)
            for (int a = 0; a < 3; a++) {
                mean_mom[w][a] += mom[t][w][a] / n_t;
                mean_mom[2][a] += mom[t][w][a] / n_t;
            }
        if (po->summary) continue;
        if (t == 0) history_header(fp, po->lab, mom != NULL);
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
        for (int w = 0; mom && w < 3; w++)
            for (int a = 0; a < 3; a++) {
                fputc(',', fp);
                cli_csv_num(fp, w < 2 ? mom[t][w][a] : mom[t][0][a] + mom[t][1][a]);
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
    for (int w = 0; mom && w < 3; w++)
        fprintf(sf, "# mean moment about the %s, %s (roll, pitch, yaw; uN m): %.6g, %.6g, %.6g\n",
                po->mom.about == BEM_MOMENT_HINGE ? "hinge" : wb->has_com ? "centre of mass"
                                                                          : "body origin",
                w == 0 ? "right wing" : w == 1 ? "left wing" : "both wings", mean_mom[w][0],
                mean_mom[w][1], mean_mom[w][2]);
    rc = CLI_OK;
done:
    free(st);
    free(lab);
    free(mom);
    return rc;
}

/* Time history of the selected row (1-based) of an input. */
static int history_of(const char *cmd, bem_input *in, const cli_wingbeat_sel *sel,
                      bem_engine *eng, const predict_opts *po, FILE *fp)
{
    bem_error err = {0};
    if (bem_input_kind_of(in) != BEM_INPUT_WINGBEATS) {
        cli_msg(cmd, "%s:%ld: a time history needs a wingbeat table, not a sums table (its "
                     "header names the sums columns)",
                bem_input_name(in), bem_input_line(in));
        return CLI_DATA;
    }
    bem_row row;
    int got = 0;
    for (long k = 0; k < sel->row; k++) {
        if (bem_input_next(in, &row, &got, &err) != BEM_OK) return cli_fail(cmd, &err);
        if (!got) {
            if (k == 0)
                cli_msg(cmd, "%s:%ld: %s %ld: no data rows after the header", bem_input_name(in),
                        bem_input_line(in), sel->row_opt, sel->row);
            else
                cli_msg(cmd, "%s:%ld: %s %ld: the table ends after %ld row%s", bem_input_name(in),
                        bem_input_line(in), sel->row_opt, sel->row, k, k == 1 ? "" : "s");
            return CLI_DATA;
        }
    }
    char where[4096 + 32];
    snprintf(where, sizeof where, "%s:%ld", bem_input_name(in), row.line);
    return run_history(cmd, eng, &row.wb, po, fp, where);
}

int cmd_predict(char *cmd, cli_opts *o, void *arg)
{
    predict_own *own = arg;
    const char *data = o->p.data, *output = o->out.output;
    const predict_opts po = {o->coef.c_pa, o->coef.c_d0, own->summary, own->lab, o->mom};
    if (!cli_moments_check(cmd, &o->mom)) return CLI_USAGE;
    if (o->mom.moments && data && !o->wb.have_row)
        return cli_usage_error(cmd, "--moments gives a time history: with --hover, --wingbeat "
                                    "FILE or --row N");
    if (own->hover && o->wb.file)
        return cli_usage_error(cmd, "give either --hover or --wingbeat FILE");
    if ((own->hover || o->wb.file) == !!data)
        return cli_usage_error(cmd, "give either --hover or a DATA file");
    if (o->wb.have_row && !data && !o->wb.file)
        return cli_usage_error(cmd, "%s needs a DATA file or --wingbeat FILE", o->wb.row_opt);
    /* A time history: of the built-in wingbeat, of --wingbeat FILE, or of
     * row --row of DATA; else the forces of every wingbeat of DATA. */
    const char *history = own->hover ? NULL : o->wb.file ? o->wb.file : o->wb.have_row ? data : NULL;

    bem_wing_shape shape;
    bem_engine *eng = cli_engine(cmd, &o->mo, &shape);
    if (!eng) return CLI_DATA;
    bem_error err = {0};
    int rc = CLI_DATA;
    cli_out out = {0};
    bem_input *in = NULL;
    bem_dataset ds = {0};
    if (own->hover || history) {
        const char *text = bem_hover_csv();
        in = own->hover ? bem_input_open_mem("hover.csv (built in)", text, strlen(text), cli_warn,
                                             (void *)cmd, &err)
                        : bem_input_open(history, cli_warn, (void *)cmd, &err);
        if (!in) {
            cli_fail(cmd, &err);
            goto done;
        }
        if (!cli_out_open(cmd, output, &out)) goto done;
        rc = history_of(cmd, in, &o->wb, eng, &po, out.fp);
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
        bem_model m;
        if (!cli_model_of_flags(cmd, &o->model, 0, &m)) goto done;
        bem_fit given = {.c_pa = po.c_pa, .c_d0 = po.c_d0};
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
