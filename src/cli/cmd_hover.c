/* bemfit hover: time histories with uncertainty bands (fig. 10) and spanwise
 * distributions (fig. 11) of the standard hovering wingbeat. */
#include <stdio.h>
#include <string.h>

#include "commands.h"
#include "figures.h"
#include "single.h"
#include "study.h"
#include "bemfit/analysis/hover.h"
#include "bemfit/analysis/hoverbuild.h"

static const char usage[] =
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
    "With --build DATA, instead, build the standard hovering wingbeat from the wingbeat\n"
    "table DATA by Walker & Taylor (2021) section 2.3: the wingbeats near equilibrium\n"
    "(mean body acceleration below the thresholds vertically and horizontally), the\n"
    "slowest share of them (mean flight speed), their coefficients averaged, the cubic\n"
    "terms of the wing kinematics zeroed, the body still at their mean pitch with zero\n"
    "roll. Writes it as a one-row wingbeat table, for --wingbeat FILE of hover, polar,\n"
    "predict and report; says on standard error how many wingbeats, sequences and\n"
    "individuals went in.\n";

typedef struct {
    const char *span;
    int build;
    bem_hover_build_opts bo;
} hover_own;

static void hover_own_init(void *p)
{
    hover_own *h = p;
    h->span = NULL;
    h->build = 0;
    bem_hover_build_default(&h->bo);
}

#define H(field) offsetof(hover_own, field)
static const cli_option hover_table[] = {
    {"--span", 0, "FILE", "the spanwise distribution of the right wing at the start and\n"
     "middle of each half-stroke (fig. 11) as CSV", CLI_TEXT, .off = H(span),
     .file = CLI_FILE_OUT_EXTRA},
    {"--build", 0, NULL, "build the hovering wingbeat from DATA (section 2.3) and write it",
     CLI_FLAG, .off = H(build)},
    {"--max-accel-vertical", 0, "A", "--build: |mean vertical body acceleration| below A, m/s^2",
     CLI_REAL, .off = H(bo.max_acc_vertical), .lo = 1e-300, .hi = 1e300,
     .expect = "an acceleration > 0, m/s^2"},
    {"--max-accel-horizontal", 0, "A", "--build: |mean horizontal body acceleration| below A,\n"
     "m/s^2", CLI_REAL, .off = H(bo.max_acc_horizontal), .lo = 1e-300, .hi = 1e300,
     .expect = "an acceleration > 0, m/s^2"},
    {"--slowest", 0, "F", "--build: the share F of the near-equilibrium wingbeats of lowest\n"
     "mean flight speed that is averaged", CLI_REAL, .off = H(bo.slowest), .lo = 1e-300,
     .hi = 1.0, .expect = "a share in (0, 1]"},
};
#undef H
static const cli_group hover_group = CLI_OWN_GROUP(hover_table, hover_own, hover_own_init);
static const cli_use uses[] = {CLI_SINGLE_USES(&hover_group)};
const cli_command cmd_hover_command = {
    "hover", cmd_hover,
    "hover time histories with uncertainty bands, spanwise forces (figs 10-11)", usage,
    CLI_USES(uses), 1, NULL, NULL};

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

/* The summary on standard error. */
static void print_summary(const cli_single *h, int n_t, int n_e, double upstroke)
{
    const cli_coef co = h->co;
    const bem_hover_summary sum = h->d.sum;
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
            100.0 * sum.below45, sum.mode_alpha, sum.mode_alpha + 1, upstroke);
}

static int put_bytes(void *ctx, const char *p, size_t n) { return fwrite(p, 1, n, ctx) == n; }

/* hover --build: the hovering wingbeat of DATA, written to --output. */
static int build(const char *cmd, const cli_opts *o, const hover_own *own)
{
    if (!o->p.data) return cli_usage_error(cmd, "--build needs a DATA wingbeat table");
    cli_study s;
    if (cli_study_load(cmd, o->p.data, &o->mo, CLI_LOAD_KINEMATICS, o->p.quiet, &s) != CLI_OK) return CLI_DATA;
    bem_hover_build_result r;
    bem_error err = {0};
    int rc = CLI_DATA;
    if (bem_hover_build(&s.ds, &s.set, &own->bo, &r, &err) != BEM_OK) {
        cli_fail(cmd, &err);
        cli_study_free(&s);
        return rc;
    }
    char comment[256];
    snprintf(comment, sizeof comment,
             "bemfit hover --build: the mean of %zu wingbeats (%zu sequences, %zu individuals) "
             "of %s, section 2.3",
             r.n_used, r.n_sequences, r.n_insects, cli_data_name(o->p.data));
    cli_out out;
    if (cli_out_open(cmd, o->out.output, &out)) {
        const bem_status st = bem_hover_build_write(&r, comment, put_bytes, out.fp, &err);
        if (st != BEM_OK && st != BEM_ERR_IO) cli_fail(cmd, &err);
        if (cli_out_close(cmd, &out, st == BEM_OK) && st == BEM_OK) rc = CLI_OK;
    }
    if (rc == CLI_OK && !o->p.quiet)
        fprintf(stderr,
                "# %zu of %zu wingbeats near equilibrium (|a| < %g m/s^2 vertically, < %g "
                "horizontally); the slowest %g %%: %zu wingbeats (speed up to %.4g m/s) from %zu "
                "sequences and %zu individuals\n",
                r.n_equilibrium, r.n_total, own->bo.max_acc_vertical, own->bo.max_acc_horizontal,
                100.0 * own->bo.slowest, r.n_used, r.speed_max, r.n_sequences, r.n_insects);
    bem_hover_build_free(&r);
    cli_study_free(&s);
    return rc;
}

int cmd_hover(char *cmd, cli_opts *o, void *arg)
{
    hover_own *own = arg;
    if (own->build) return build(cmd, o, own);
    const char *svg = o->out.svg, *span = own->span;
    const int n_t = o->mo.opt.n_t, n_e = o->mo.opt.n_e;
    cli_single h;
    int rc = cli_single_run(cmd, o, BEM_HOVER_SPAN | (svg ? BEM_HOVER_ANIMATION : 0), &h);
    if (rc != CLI_OK) goto done;
    rc = CLI_DATA;
    const bem_hover_detail *d = &h.d;
    const double period = h.one.wb[0].period, *ph = d->phase;
    const bem_span_point *sp[4] = {d->span, d->span + n_e, d->span + 2 * n_e, d->span + 3 * n_e};
    if (svg && (!cli_mkdir(cmd, svg) ||
                !cli_write_figure(cmd, svg, fig_hover(d->steps, n_t, period, ph[2])) ||
                !cli_write_figure(cmd, svg, fig_span(sp, n_e, ph)) ||
                !cli_write_figure(cmd, svg, fig_span_arrows(sp, n_e, ph)) ||
                !cli_write_figure(cmd, svg, fig_span_animation(d->anim, BEM_HOVER_FRAMES, n_e,
                                                               d->anim_phase, d->steps, n_t,
                                                               period))))
        goto done;
    if (span) {
        cli_out so;
        if (!cli_out_open(cmd, span, &so)) goto done;
        write_span(so.fp, sp, n_e, ph);
        if (!cli_out_close(cmd, &so, 1)) goto done;
    }
    cli_out out;
    if (!cli_out_open(cmd, o->out.output, &out)) goto done;
    write_history(out.fp, d->steps, n_t);
    if (!cli_out_close(cmd, &out, 1)) goto done;
    if (!o->p.quiet) print_summary(&h, n_t, n_e, ph[2]);
    rc = CLI_OK;
done:
    cli_single_free(&h);
    return rc;
}
