/* bemfit report: every analysis of a data set on one self-contained HTML page. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"
#include "fig_profile.h"
#include "report.h"
#include "bemfit/core/constants.h"

static const char usage[] =
    "Usage: bemfit report [OPTIONS] DATA -o DIR\n"
    "\n"
    "Run the fit, subsampling, ablations, chord scan and the analyses of the standard\n"
    "hovering wingbeat on DATA, and write DIR/index.html: a summary (data set size,\n"
    "coefficients with their uncertainty, MSE, R^2 per body axis), then every table and\n"
    "figure with a caption saying what to look for. Figures are inlined as SVG and the\n"
    "page needs nothing else, so DIR can be zipped and mailed; each figure is also\n"
    "written as DIR/ID.svg with its numbers in DIR/ID.csv. Progress goes to standard\n"
    "error. For a sums table the analyses that need kinematics (chord scan, kinematic\n"
    "ablations, acceleration, frequency and amplitude) are marked as unavailable.\n"
    "The wingbeat options choose the wingbeat of the hover, span, polar and convergence\n"
    "analyses. With --time-resolved STEPS the fit, its subsampling (by wingbeat), the\n"
    "model ablations and the screen are those of the step table's per-step rows\n"
    "(docs/time-resolved.md, plain least squares, errors clustered by wingbeat); the\n"
    "chord scan and the kinematic ablations, which recompute stroke averages, are not run.\n"
;

typedef struct {
    const char *dir, *sequence;
    double chord_step;
} report_own;

static void own_init(void *grp) { ((report_own *)grp)->chord_step = BEM_CHORDSCAN_STEP; }

static const cli_option report_table[] = {
    {"--output", 'o', "DIR", "the report directory (created if missing)", CLI_TEXT,
     .off = offsetof(report_own, dir), .file = CLI_DIR_OUT},
    {"--sequence", 0, "ID", "the flight sequence of the time-series figure", CLI_TEXT,
     .off = offsetof(report_own, sequence), .def = "the longest"},
    {"--chord-step", 0, "S", "step of the chord scan", CLI_REAL, .off = offsetof(report_own, chord_step),
     .lo = BEM_CHORDSCAN_TOL, .hi = 0.5, .expect = "0.001..0.5"},
};
static const cli_group report_group = CLI_OWN_GROUP(report_table, report_own, own_init);
static const cli_use uses[] = {{&report_group, NULL},
                               {&cli_wingbeat_group, NULL},
                               {&cli_subsample_group, NULL},
                               {&cli_tr_group, NULL},
                               CLI_FIT_USES};
const cli_command cmd_report_command = {"report", cmd_report,
                                        "every analysis on one self-contained HTML page", usage,
                                        CLI_USES(uses), 1, NULL, "a wingbeat or sums table, '-' for stdin"};

static void write_summary(report_page *pg, const report_results *r)
{
    FILE *fp = pg->fp;
    const bem_dataset *ds = &r->s.ds;
    char v[256], ref[256], b[2][64];
    fprintf(fp, "<div class=\"cards\" id=\"summary\">\n");
    if (r->steps) {
        snprintf(v, sizeof v, "%zu <small>steps</small>", r->tr.n_steps);
        snprintf(ref, sizeof ref, "time-resolved \xc2\xb7 %zu wingbeats \xc2\xb7 %zu flight "
                 "sequences \xc2\xb7 %zu insects", r->tr.n_wingbeats, r->tr.n_sequences,
                 r->trs.ds.n_insect);
    } else {
        snprintf(v, sizeof v, "%zu <small>wingbeats</small>", ds->n);
        snprintf(ref, sizeof ref, "%zu flight sequences \xc2\xb7 %zu insects \xc2\xb7 %s",
                 ds->n_seq, ds->n_insect,
                 cli_study_has_kinematics(&r->s) ? "wingbeat table" : "sums table");
    }
    card(fp, "Data set", v, ref, 0);
    const double sd_pa = r->sub.sd[0], sd_d0 = r->sub.p == 2 ? r->sub.sd[1] : (double)NAN;
    snprintf(v, sizeof v, "%s", cli_pm(b[0], r->fit.c_pa, sd_pa, 3));
    snprintf(ref, sizeof ref, "\xc2\xb1 s.d. over subsamples \xc2\xb7 paper %.2f \xc2\xb1 %.2f",
             BEM_PAPER_C_PA, BEM_PAPER_SD_PA);
    card(fp, "C<sub>Pa</sub> pressure coefficient", v, ref, 0);
    snprintf(v, sizeof v, "%s", cli_pm(b[1], r->fit.c_d0, r->fit.c_d0_constrained ? (double)NAN : sd_d0, 3));
    snprintf(ref, sizeof ref, "%s \xc2\xb7 paper %.2f \xc2\xb1 %.2f",
             r->fit.c_d0_constrained ? "held at its bound C<sub>D0</sub> \xe2\x89\xa5 0" : "\xc2\xb1 s.d. over subsamples",
             BEM_PAPER_C_D0, BEM_PAPER_SD_D0);
    card(fp, "C<sub>D0</sub> drag offset", v, ref, 0);
    snprintf(v, sizeof v, "%.4f <small>mN\xc2\xb2</small>", r->fit.mse);
    snprintf(ref, sizeof ref, "RMS error %.3f mN \xc2\xb7 paper 0.0265 mN\xc2\xb2", sqrt(r->fit.mse));
    card(fp, "Mean squared error", v, ref, 0);

    fprintf(fp, "<div class=\"card wide\"><div class=\"k\">Goodness of fit per body axis "
                "(R\xc2\xb2, slope of fitted on measured)</div><div class=\"axes\">\n");
    static const char *const ax[3] = {"x", "y", "z"};
    static const double paper_r2[3] = {82.5, 18.0, 79.0};
    for (int k = 0; k < 3; k++) {
        const bem_line_fit *l = &r->fit.axis[k];
        const double pct = isfinite(l->r2) ? 100.0 * l->r2 : 0.0;
        char nb[2][48];
        fprintf(fp, "<div><div class=\"v\">%s<small> %%</small></div><div class=\"r\">%s<sub>b</sub> "
                    "\xc2\xb7 slope %s \xc2\xb7 paper %.1f %%</div><div class=\"bar\"><i style=\"width:%.1f%%\">"
                    "</i></div></div>\n",
                fx(nb[0], 100.0 * l->r2, 1, ""), ax[k], fx(nb[1], l->slope, 2, ""), paper_r2[k], pct);
    }
    fprintf(fp, "</div></div>\n");
    if (r->have_scan) {
        const bem_chord_point *o = &r->scan.opt;
        snprintf(v, sizeof v, "%.1f <small>%% chord</small>", 100.0 * o->f);
        snprintf(ref, sizeof ref, "C<sub>Pa</sub> %.3f, C<sub>D0</sub> %.3f, MSE %.4f \xc2\xb7 paper 87 %%",
                 o->c_pa_c, o->c_d0_c, o->mse_c);
        card(fp, "Best reference point (C<sub>D0</sub> \xe2\x89\xa5 0)", v, ref, 0);
    } else {
        card(fp, "Best reference point", "\xe2\x80\x93",
             r->steps ? "not scanned on time-resolved rows" : "needs kinematics (a sums table has none)", 0);
    }
    if (r->dg) {
        char line[512];
        cli_diagnosis_verdict_line(r->dg, line, sizeof line);
        if (r->dg->sw.n_steps) cli_diagnosis_selected(r->dg, v, sizeof v);
        else snprintf(v, sizeof v, "none");
        card(fp, "Selected model (missing effects)", v, line, 0);
    } else {
        card(fp, "Most likely missing effect", "<small>not screened here</small>",
             report_fit_rows(r)->n_seq < 2 ? "the screen's cross-validation needs at least 2 clusters"
                                    : "the screen needs the kinematics of a wingbeat table",
             0);
    }
    fprintf(fp, "</div>\n");
}

static void write_fit_section(report_page *pg, report_results *r, const char *seq)
{
    FILE *fp = pg->fp;
    const bem_fit *f = &r->fit;
    section(pg, "sec-fit", 1, "The fit",
            r->steps
                ? "F<sub>meas</sub>(t) \xe2\x88\x92 \xcf\x83<sub>A</sub>(t) = C<sub>Pa</sub> "
                  "\xcf\x83<sub>Pa</sub>(t) + C<sub>D0</sub> \xcf\x83<sub>D0</sub>(t) + \xce\xb5 over the "
                  "three lab axes of every measured step (MODEL.md \xc2\xa7""9), plain least squares "
                  "with C<sub>D0</sub> \xe2\x89\xa5 0, errors clustered by wingbeat."
                : "F<sub>meas</sub> \xe2\x88\x92 \xce\xa3<sub>A</sub> = C<sub>Pa</sub> \xce\xa3<sub>Pa</sub> + "
                  "C<sub>D0</sub> \xce\xa3<sub>D0</sub> + \xce\xb5 over the three lab axes of every wingbeat, "
                  "least squares with C<sub>D0</sub> \xe2\x89\xa5 0 (MODEL.md \xc2\xa7""7).");
    fprintf(fp, "<div class=\"tw\"><table><thead><tr><th>coefficient</th><th>estimate</th><th>s.e. (clustered by "
                "%s)</th><th>s.e. (naive)</th><th>subsample mean</th><th>subsample s.d.</th>"
                "<th>2.5 %%</th><th>97.5 %%</th></tr></thead><tbody>\n",
            r->steps ? "wingbeat" : "sequence");
    static const char *const name[2] = {"C<sub>Pa</sub>", "C<sub>D0</sub>"};
    const double est[2] = {r->fit.c_pa, r->fit.c_d0};
    char b[3][48];
    for (int k = 0; k < r->sub.p; k++)
        fprintf(fp, "<tr><td>%s</td><td>%.4f</td><td>%s</td><td>%s</td><td>%.4f</td>"
                    "<td>%.4f</td><td>%.4f</td><td>%.4f</td></tr>\n",
                name[k], est[k], fx(b[0], f->se_cluster[k], 4, ""), fx(b[1], f->se[k], 4, ""),
                r->sub.mean[k], r->sub.sd[k], r->sub.pct[k][0],
                r->sub.pct[k][BEM_SUBSAMPLE_NPCT - 1]);
    fprintf(fp, "</tbody></table></div>\n");
    fprintf(fp, "<div class=\"tw\"><table><thead><tr><th>body axis</th><th>R\xc2\xb2</th><th>slope</th><th>intercept "
                "(mN)</th><th>measured mean \xc2\xb1 s.d. (mN)</th><th>fitted mean \xc2\xb1 s.d. "
                "(mN)</th></tr></thead><tbody>\n");
    static const char *const ax[3] = {"x<sub>b</sub>", "y<sub>b</sub>", "z<sub>b</sub>"};
    for (int k = 0; k < 3; k++) {
        const bem_line_fit *l = &r->fit.axis[k];
        fprintf(fp, "<tr><td>%s</td><td>%s</td><td>%s</td><td>%s</td><td>%.3f \xc2\xb1 %.3f</td>"
                    "<td>%.3f \xc2\xb1 %.3f</td></tr>\n",
                ax[k], fx(b[0], 100.0 * l->r2, 1, " %"), fx(b[1], l->slope, 3, ""),
                fx(b[2], l->intercept, 3, ""), l->x_mean, l->x_sd, l->y_mean, l->y_sd);
    }
    fprintf(fp, "</tbody></table></div>\n");
    if (r->steps) { /* the steps, in body axes at their instantaneous attitude */
        figure(pg, fig_fit(&r->trs.ds, &r->fit),
               "Fitted against measured force of every step per body axis, counts of steps per "
               "cell: the cloud should lie along the dashed 1:1 line. The time series of a flight "
               "sequence is of stroke averages and is left out here; <code>bemfit fit "
               "--time-resolved --residuals</code> gives every step's residual.");
        fprintf(fp, "</section>\n");
        return;
    }
    figure(pg, fig_fit(&r->s.ds, &r->fit),
           "Fitted against measured stroke-averaged force per body axis, counts of wingbeats per "
           "cell: the cloud should lie along the dashed 1:1 line; a least-squares line (red) "
           "flatter than 1:1 means the model under-predicts the extremes, as the paper finds for "
           "the largest z<sub>b</sub> forces (its fig. 8).");
    size_t g = 0;
    bem_plot *sq = fig_sequence(&r->s, &r->fit, seq, &g);
    figure(pg, sq,
           "Measured (grey) and fitted (blue) force wingbeat by wingbeat through one flight "
           "sequence: the fit should follow the measurements; a stretch where it stays off to "
           "one side points at an effect the model lacks (paper fig. 9).");
    fprintf(fp, "</section>\n");
}

static void write_robustness(report_page *pg, const report_results *r)
{
    char lead[512];
    snprintf(lead, sizeof lead,
             "%ld refits, each on %zu of the %zu %s drawn without replacement "
             "(seed %llu), from per-%s normal equations.%s",
             r->sub.draws, r->sub.k, r->sub.n_groups,
             r->steps ? "wingbeats (the clusters of the time-resolved rows)" : "flight sequences",
             (unsigned long long)r->so.seed, r->steps ? "wingbeat" : "sequence",
             r->sub.p == 2 && r->sub.clamped_share[1] > 0
                 ? " Draws whose C<sub>D0</sub> came out negative were refitted without it."
                 : "");
    section(pg, "sec-robustness", 2, "Robustness over flight sequences", lead);
    char cap[640];
    snprintf(cap, sizeof cap,
             "The coefficients over the subsamples: narrow, single-peaked distributions around the "
             "all-data estimate (dashed) mean the result does not hinge on a few sequences%s.",
             r->sub.p == 2 ? "; a spike at C<sub>D0</sub> = 0 counts the draws where the "
                             "constraint binds"
                           : "");
    figure(pg, fig_subsample(&r->sub, &r->fit), cap);
    fprintf(pg->fp, "</section>\n");
}

static void write_ablations(report_page *pg, const report_results *r)
{
    FILE *fp = pg->fp;
    section(pg, "sec-ablation", 3, "Ablations (the paper's table 1)",
            "Each row removes one ingredient and refits; the s.d. are over subsamples of the "
            "flight sequences, as for the full model.");
    fprintf(fp, "<div class=\"tw\"><table><thead><tr><th>model</th><th>reference point</th><th>parameters</th>"
                "<th>C<sub>Pa</sub></th><th>C<sub>D0</sub></th><th>MSE (mN\xc2\xb2)</th>"
                "<th>change</th><th>R\xc2\xb2 x<sub>b</sub></th><th>y<sub>b</sub></th>"
                "<th>z<sub>b</sub></th></tr></thead><tbody>\n");
    static const char *const paper[BEM_ABL_COUNT] = {"", "+0.8 %", "+5.7 %", "+30 %", "+34 %", "\xe2\x88\x92""1.1 %"};
    for (int k = 0; k < BEM_ABL_COUNT; k++) {
        const bem_ablation_row *a = &r->abl[k];
        char b[2][64];
        fprintf(fp, "<tr%s><td>%s</td>", k == BEM_ABL_FULL ? " class=\"best\"" : "",
                bem_ablation_name(a->kind));
        if (!a->available) {
            fprintf(fp, "<td class=\"na\" colspan=\"9\">%s</td></tr>\n",
                    r->steps ? "not run on time-resolved rows (it recomputes the sums)"
                             : "needs the kinematics of a wingbeat table");
            continue;
        }
        const int d0 = k != BEM_ABL_NO_D0 && k != BEM_ABL_NO_D0_AM;
        /* A C_D0 held at zero is a bound, not an estimate: say so, as the
         * ablate command does. */
        char d0s[128];
        if (!d0) snprintf(d0s, sizeof d0s, "\xe2\x80\x93");
        else if (a->c_d0_constrained)
            snprintf(d0s, sizeof d0s, "%s <small style=\"color:#8a93a3\">(at its bound)</small>",
                     cli_pm(b[1], a->c_d0, (double)NAN, 3));
        else snprintf(d0s, sizeof d0s, "%s", cli_pm(b[1], a->c_d0, a->sd_d0, 3));
        fprintf(fp, "<td>%.1f %%</td><td>%d</td><td>%s</td><td>%s</td><td>%.5f</td>", 100.0 * a->f_q,
                a->n_param, cli_pm(b[0], a->c_pa, a->sd_pa, 3), d0s, a->mse);
        if (k == BEM_ABL_FULL) fprintf(fp, "<td>\xe2\x80\x93</td>");
        else fprintf(fp, "<td>%+.1f %% <small style=\"color:#8a93a3\">(paper %s)</small></td>",
                     fabs(a->mse_change_pct) < 0.05 ? 0.0 : a->mse_change_pct, paper[k]);
        char c[3][48];
        fprintf(fp, "<td>%s</td><td>%s</td><td>%s</td></tr>\n", fx(c[0], 100.0 * a->r2[0], 1, ""),
                fx(c[1], 100.0 * a->r2[1], 1, ""), fx(c[2], 100.0 * a->r2[2], 1, ""));
    }
    fprintf(fp, "</tbody></table></div>\n");
    figure(pg, fig_ablation(r->abl),
           "MSE of each model: every ablation should be worse than the full model (dashed), and "
           "by how much tells how much that ingredient matters; the paper finds the wing's twist "
           "and the body's motion worth about a third of the error each.");
    char cap[1024];
    int m = snprintf(cap, sizeof cap,
                     "The subsample distributions of the coefficients of each model, on one scale "
                     "per column (dashed: the fit to all data), as the paper's fig. S3 shows them "
                     "for its ablations. Here C<sub>Pa</sub> (all data \xc2\xb1 subsample s.d.):");
    for (int k = 0; k < BEM_ABL_COUNT && m > 0 && (size_t)m < sizeof cap; k++)
        if (r->abl[k].available && r->abl[k].n_draw > 1)
            m += snprintf(cap + m, sizeof cap - (size_t)m, "%s %s %.3f \xc2\xb1 %.3f",
                          k ? ";" : "", bem_ablation_name((bem_ablation)k), r->abl[k].c_pa,
                          r->abl[k].sd_pa);
    if (m > 0 && (size_t)m < sizeof cap)
        snprintf(cap + m, sizeof cap - (size_t)m,
                 " (paper, full model: %.2f \xc2\xb1 %.2f). A distribution that shifts by many of "
                 "its widths means the ablated ingredient is not absorbed by the coefficients.",
                 BEM_PAPER_C_PA, BEM_PAPER_SD_PA);
    bem_plot *dr = fig_ablation_draws(r->abl);
    if (dr) figure(pg, dr, cap);
    fprintf(fp, "</section>\n");
}

static void write_chord(report_page *pg, const report_results *r)
{
    section(pg, "sec-chord", 4, "Where on the chord do the quasi-steady forces act?",
            "The reference point of \xce\xa3<sub>Pa</sub> and \xce\xa3<sub>D0</sub> scanned from the "
            "leading edge (0 %) to the trailing edge (100 %), each optimum located to 0.1 % of the "
            "chord.");
    if (!r->have_scan) {
        unavailable(pg, r->steps ? "The chord scan refits the stroke averages of every wingbeat; "
                                   "it is not run on time-resolved rows."
                                 : "The chord scan recomputes the blade-element sums of every "
                                   "wingbeat and needs their kinematics: the input is a sums "
                                   "table, which has none.");
        fprintf(pg->fp, "</section>\n");
        return;
    }
    const bem_chordscan_result *c = &r->scan;
    fprintf(pg->fp,
            "<div class=\"tw\"><table><thead><tr><th>optimum</th><th>reference point</th><th>C<sub>Pa</sub></th>"
            "<th>C<sub>D0</sub></th><th>MSE (mN\xc2\xb2)</th></tr></thead><tbody>\n"
            "<tr class=\"best\"><td>C<sub>D0</sub> \xe2\x89\xa5 0</td><td>%.1f %%</td><td>%.4f</td><td>%.4f%s</td><td>%.5f</td></tr>\n"
            "<tr><td>C<sub>D0</sub> free</td><td>%.1f %%</td><td>%.4f</td><td>%.4f</td><td>%.5f</td></tr>\n"
            "<tr><td>no drag offset</td><td>%.1f %%</td><td>%.4f</td><td>\xe2\x80\x93</td><td>%.5f</td></tr>\n"
            "</tbody></table></div>\n",
            100.0 * c->opt.f, c->opt.c_pa_c, c->opt.c_d0_c, c->opt.constrained ? " (bound)" : "",
            c->opt.mse_c, 100.0 * c->opt_free.f, c->opt_free.c_pa, c->opt_free.c_d0,
            c->opt_free.mse, 100.0 * c->opt_1.f, c->opt_1.c_pa_1, c->opt_1.mse_1);
    figure(pg, fig_chordscan(c),
           "Coefficients and error against the reference point: look for a clear minimum of the "
           "MSE; where the dashed curve leaves the solid one C<sub>D0</sub> has reached its bound "
           "of zero, and the vertical line marks the constrained optimum (the paper: 87 % chord, "
           "C<sub>D0</sub> = 0, its fig. 7).");
    fprintf(pg->fp, "</section>\n");
}

static void write_hover(report_page *pg, const report_results *r)
{
    FILE *fp = pg->fp;
    const bem_hover_summary *h = &r->hd.sum;
    section(pg, "sec-hover", 5, "The standard hovering wingbeat",
            "Time-resolved forces predicted with the fitted coefficients; the bands are \xc2\xb1 1 "
            "s.d. from the covariance of the coefficients over the subsamples (forces are linear "
            "in them).");
    fprintf(fp, "<div class=\"tw\"><table><thead><tr><th></th><th>lift</th><th>drag</th><th>added mass</th>"
                "<th>total</th><th>weight</th></tr></thead><tbody>\n"
                "<tr><td>mean vertical force (mN)</td><td>%.3f</td><td>%.3f</td><td>%.3f</td><td>%.3f</td><td>%.3f</td></tr>\n"
                "<tr><td>share of the vertical force</td><td>%.1f %%</td><td>%.1f %%</td><td>%.1f %%</td><td>100 %%</td><td>%.1f %%</td></tr>\n"
                "<tr><td>paper (fig. 10)</td><td>77.2 %%</td><td>8.5 %%</td><td>14.3 %%</td><td></td><td></td></tr>\n"
                "</tbody></table></div>\n",
            h->vert[0], h->vert[1], h->vert[2], h->vert[3], h->weight, 100.0 * h->share[0],
            100.0 * h->share[1], 100.0 * h->share[2], 100.0 * h->weight / h->vert[3]);
    const bem_wingbeat *wb = &r->hover.wb[0];
    /* The numbers the caption quotes: the widest band and the largest
     * sideways force of one wing, which cancels in the sum of both. */
    double band = 0.0, side = 0.0, both = 0.0;
    for (int t = 0; t < r->s.mo.opt.n_t; t++) {
        const bem_hover_step *st = &r->hd.steps[t];
        for (int ax = 0; ax < 3; ax++) band = fmax(band, st->wing_sd[0][BEM_PART_TOTAL][ax]);
        side = fmax(side, fabs(st->wing[0][BEM_PART_TOTAL][1]));
        both = fmax(both, fabs(st->f[BEM_PART_TOTAL][BEM_COMP_YB]));
    }
    char cap[1024];
    snprintf(cap, sizeof cap,
             "Each wing alone, per body axis, as in the paper's fig. 10 (which shows the right "
             "wing): lift (blue) should carry most of the weight, peaking mid-stroke; added mass "
             "(green) spikes around the stroke reversals. The sideways force y<sub>b</sub> of one "
             "wing reaches %.2f mN but cancels between the wings (%.3f mN for both), which is why "
             "a sum of both wings hides it. Bands: \xc2\xb1 1 s.d. from the subsample covariance of "
             "C<sub>Pa</sub> and C<sub>D0</sub>, at most %.3f mN wide on either side here: the "
             "coefficient uncertainty barely moves the prediction. Paper: lift 77.2 %%, drag "
             "8.5 %%, added mass 14.3 %% of the vertical force.",
             side, both, band);
    figure(pg, fig_hover(r->hd.steps, r->s.mo.opt.n_t, wb->period, r->hd.phase[2]), cap);
    const int n_e = r->s.mo.opt.n_e;
    const bem_span_point *span = r->hd.span;
    const bem_span_point *sp[4] = {span, span + n_e, span + 2 * n_e, span + 3 * n_e};
    figure(pg, fig_span(sp, n_e, r->hd.phase),
           "Force per unit span along the right wing at the start and middle of each half-stroke, "
           "as components along the direction of the wing's resultant at that instant: unlike "
           "magnitudes these add up (lift + drag + added mass = total at every element), and a "
           "part below zero opposes the resultant. Mid-stroke the quasi-steady force grows "
           "towards the tip with the local speed, while at the reversals added mass and the "
           "slow wing make the picture very different (paper fig. 11, which draws the force "
           "vectors as arrows along the span).");
    figure(pg, fig_span_arrows(sp, n_e, r->hd.phase),
           "The same forces as arrows at every other element, seen from behind the insect: the "
           "horizontal component is the sideways force y<sub>b</sub>, the vertical one the "
           "upward force \xe2\x88\x92z<sub>b</sub>, both at the scale of the y axis, so that "
           "directions and lengths are true (the paper's fig. 11 draws them on the wing in 3-D; "
           "the fore-aft component x<sub>b</sub>, the largest mid-stroke, is not drawn here: it is in "
           "the figure above and in the CSV of "
           "<code>bemfit hover --span</code>).");
    char acap[768];
    snprintf(acap, sizeof acap,
             "The arrows above at %d instants, every %.0f %% of the wingbeat, played as an SVG "
             "animation (%.1f s per wingbeat, looping), as the paper's videos S2\xe2\x80\x93S3 "
             "show the spanwise forces through the wingbeat; right, the right wing's total force "
             "with the instant shown marked. A viewer without SVG animation, and print, show "
             "s = 0. The numbers of every frame are in the CSV (column frame).",
             BEM_HOVER_FRAMES, 100.0 / BEM_HOVER_FRAMES, 0.1 * BEM_HOVER_FRAMES);
    figure(pg, fig_span_animation(r->hd.anim, BEM_HOVER_FRAMES, n_e, r->hd.anim_phase, r->hd.steps,
                                  r->s.mo.opt.n_t, wb->period),
           acap);
    fprintf(fp, "</section>\n");
}

static void write_polar(report_page *pg, const report_results *r)
{
    FILE *fp = pg->fp;
    const double a = r->fit.c_pa, d = r->fit.c_d0;
    section(pg, "sec-polar", 6, "Force coefficients and force direction",
            "What the fitted model implies for a wing at a fixed angle of attack \xce\xb1 "
            "(MODEL.md \xc2\xa7""6; the paper's eqs 4.1\xe2\x80\x93""4.2):");
    fprintf(fp, "<p class=\"eq\">C<sub>L</sub> = (C<sub>Pa</sub>/2) sin 2\xce\xb1 = %.3f sin 2\xce\xb1"
                " &#160;&#160; C<sub>D</sub> = (C<sub>Pa</sub>/2 + C<sub>D0</sub>) \xe2\x88\x92 "
                "(C<sub>Pa</sub>/2) cos 2\xce\xb1 = %.3f \xe2\x88\x92 %.3f cos 2\xce\xb1</p>\n",
            a / 2, a / 2 + d, a / 2);
    const bem_ablation_row *a0 = &r->abl[BEM_ABL_NO_D0];
    bem_polar_point pt0[BEM_POLAR_POINTS];
    const double cov0[4] = {isfinite(a0->sd_pa) ? a0->sd_pa * a0->sd_pa : 0.0, 0.0, 0.0, 0.0};
    bem_polar(a0->c_pa, 0.0, cov0, BEM_POLAR_POINTS, pt0);
    char pcap[768];
    snprintf(pcap, sizeof pcap,
             "C<sub>L</sub> peaks at 45\xc2\xb0 and C<sub>D</sub> rises from C<sub>D0</sub> at 0\xc2\xb0 "
             "to C<sub>Pa</sub> + C<sub>D0</sub> at 90\xc2\xb0, with bands of \xc2\xb1 1 s.d. The "
             "polar (equal scales) sets the fitted model beside the model refitted without the drag "
             "offset (dashed, C<sub>Pa</sub> = %.3f), as the paper's fig. 6a does (its coefficients: "
             "C<sub>Pa</sub> %.2f, C<sub>D0</sub> %.2f); compare with measured polars of revolving "
             "wings.",
             a0->c_pa, BEM_PAPER_C_PA, BEM_PAPER_C_D0);
    figure(pg, fig_polar(r->polar, a0->available ? pt0 : NULL, BEM_POLAR_POINTS), pcap);
    {
        double med_h, below_h, med_a = (double)NAN, below_a = (double)NAN;
        fig_alpha_steps_summary(&r->hd.sum.hist, &med_h, &below_h);
        if (r->have_alpha_all) fig_alpha_steps_summary(&r->alpha_all, &med_a, &below_a);
        char acap[768], alls[256] = "";
        if (r->have_alpha_all)
            snprintf(alls, sizeof alls, "over all %zu wingbeats (bars) the median is %.0f\xc2\xb0 "
                                        "and %.0f %% lie below 45\xc2\xb0; ",
                     r->s.ds.n, med_a, 100.0 * below_a);
        snprintf(acap, sizeof acap,
                 "Which part of the curves above the data constrain: how often the wing meets each "
                 "angle of attack, counted over the element-steps of both wings (equal span "
                 "strips at equal time steps, unweighted), %sfor the hovering wingbeat %s the "
                 "median is %.0f\xc2\xb0, %.0f %% below 45\xc2\xb0. Our reading of the paper's "
                 "fig. 6b (the distribution of \xce\xb1 under its coefficient curves); its numbers "
                 "are not quoted here.",
                 alls, r->have_alpha_all ? "(line)" : "(bars)", med_h, 100.0 * below_h);
        figure(pg, fig_alpha(r->have_alpha_all ? &r->alpha_all : NULL, &r->hd.sum.hist), acap);
    }
    char cap[768], all[256] = "";
    if (r->have_alpha_all)
        snprintf(all, sizeof all, "over all %zu wingbeats (bars) %.0f %% below 45\xc2\xb0, mode "
                                  "%d\xc2\xb0; ",
                 r->s.ds.n, 100.0 * r->below45_all, r->mode_all);
    snprintf(cap, sizeof cap,
             "Left: \xce\xb3 near 90\xc2\xb0 means the force stays nearly normal to the wing, the "
             "hallmark of a pressure-dominated wing. Right: which angles of attack carry the "
             "quasi-steady force |L + D| \xe2\x80\x94 here %sfor the hovering wingbeat %s %.0f %% "
             "below 45\xc2\xb0, mode %d\xc2\xb0 (paper fig. 12b: 47 %%, 36\xc2\xb0).",
             all, r->have_alpha_all ? "(line)" : "(bars)", 100.0 * r->hd.sum.below45,
             r->hd.sum.mode_alpha);
    figure(pg, fig_direction(r->polar, BEM_POLAR_POINTS, &r->hd.sum,
                             r->have_alpha_all ? &r->alpha_all : NULL),
           cap);
    fprintf(fp, "</section>\n");
}

static void write_data(report_page *pg, const report_results *r)
{
    section(pg, "sec-data", 7, "The data",
            "Forces in body axes at the mean attitude of each wingbeat; the measured force is "
            "m (mean body acceleration \xe2\x88\x92 g) unless the table supplies it.");
    figure(pg, fig_forces(&r->s),
           cli_study_has_kinematics(&r->s)
               ? "Measured force (top) and body acceleration (bottom) per body axis: forces "
                 "should centre near the weight-supporting values (paper: x<sub>b</sub> 0.97, "
                 "y<sub>b</sub> 0.00, z<sub>b</sub> \xe2\x88\x92""1.11 mN) with tails from manoeuvres "
                 "(paper fig. 3)."
               : "Measured force per body axis: it should centre near the weight-supporting values "
                 "(paper: x<sub>b</sub> 0.97, y<sub>b</sub> 0.00, z<sub>b</sub> \xe2\x88\x92""1.11 mN). "
                 "A sums table carries no kinematics, so the acceleration panels are left out.");
    if (cli_study_has_kinematics(&r->s))
        figure(pg, fig_individuals(&r->s, &r->hover.wb[0]),
               "Wingbeat frequency and stroke amplitude over all wingbeats (top) and per individual "
               "(bottom: mean and the 5\xe2\x80\x93" "95 % range of its wingbeats, as in the "
               "paper's fig. 4); the dashed line is the standard hovering wingbeat. A spread "
               "between individuals much wider than their ranges means these are traits of the "
               "individual.");
    if (r->have_density) {
        const bem_kin_density *d = &r->density;
        char cap[768];
        snprintf(cap, sizeof cap,
                 "How often each value of the right wing's stroke angle, deviation, root pitch and "
                 "mid-span angle of attack occurs at each phase of the wingbeat, over all %zu "
                 "wingbeats (logarithmic colour scale; the value axes span the 0.5\xe2\x80\x93" "99.5 %% "
                 "range: \xcf\x86 %.0f to %.0f\xc2\xb0, \xce\xb1 %.0f to %.0f\xc2\xb0), with the "
                 "standard hovering wingbeat in red, as in the paper's fig. 5: the hovering wingbeat "
                 "should run through the dense core.",
                 r->s.ds.n, d->lo[BEM_DENS_PHI], d->hi[BEM_DENS_PHI], d->lo[BEM_DENS_ALPHA],
                 d->hi[BEM_DENS_ALPHA]);
        figure(pg, fig_kinematics(d), cap);
    }
    if (r->cov) {
        const size_t n = r->s.ds.n;
        double m[2] = {0.0, 0.0}, lo[2] = {INFINITY, INFINITY};
        for (size_t i = 0; i < n; i++)
            for (int k = 0; k < 2; k++) {
                const double v = r->cov[i * BEM_NCOV + (k ? BEM_COV_TIP_SEP_UP : BEM_COV_TIP_SEP_DOWN)];
                m[k] += v / (double)n;
                lo[k] = fmin(lo[k], v);
            }
        char cap[768];
        snprintf(cap, sizeof cap,
                 "Top: the distance between the wing tips at the dorsal (start of the downstroke) "
                 "and ventral (start of the upstroke) reversals, in mean chords: mean %.2f and "
                 "%.2f, smallest %.2f and %.2f; wings that clap would reach 0. Then the force "
                 "along \xe2\x88\x92z<sub>b</sub> against stroke amplitude and the separations, "
                 "and the model's residual against the dorsal separation, each with its "
                 "least-squares line and R\xc2\xb2 in the panel: a residual that falls with the "
                 "separation would be a clap-and-fling effect the model lacks. The paper's fig. 13 "
                 "shows the same histograms and force relations for its wingbeats.",
                 m[0], m[1], lo[0], lo[1]);
        figure(pg, fig_tip_separation(&r->s.ds, &r->fit, r->cov), cap);
    }
    if (!cli_study_has_kinematics(&r->s))
        unavailable(pg, "Wingbeat frequency and stroke amplitude need the kinematics; the input "
                        "is a sums table.");
    fprintf(pg->fp, "</section>\n");
}

static void write_numerics(report_page *pg, const report_results *r)
{
    char lead[512];
    snprintf(lead, sizeof lead,
             "Mean |F| over the hovering wingbeat changes by %+.3f %% from %d to %d elements and "
             "by %+.4f %% from %d to %d time steps (paper: 0.30 %% and 0.14 %%).",
             r->conv_el[BEM_CONV_GRID - 1].change_pct, BEM_DEFAULT_ELEMENTS,
             bem_conv_elements[BEM_CONV_GRID - 1], r->conv_st[BEM_CONV_GRID - 1].change_pct,
             BEM_DEFAULT_STEPS, bem_conv_steps[BEM_CONV_GRID - 1]);
    section(pg, "sec-numerics", 8, "Discretisation", lead);
    figure(pg, fig_convergence(r->conv_el, BEM_CONV_GRID, r->conv_st, BEM_CONV_GRID),
           "Mean |F| against the number of blade elements and time steps (logarithmic axes): the "
           "curves should be flat by the defaults (dashed), so that the results above do not "
           "depend on the discretisation (paper fig. S2).");
    fprintf(pg->fp, "</section>\n");
}

/* Residual bins against the measured force and the strongest covariate. */
static bem_plot *fig_residuals(const cli_diagnosis *dg)
{
    static const char *const ax[3] = {"x", "y", "z"};
    const char *cov = bem_covariate_label((bem_covariate)dg->cov_rank[0].cov);
    bem_plot *p = bem_plot_new("diagnose-residuals", "Where the model fails", 2, 3);
    if (!p) return NULL;
    for (int row = 0; row < 2; row++)
        for (int k = 0; k < 3; k++) {
            const int panel = 3 * row + k;
            char title[64], xl[96];
            snprintf(title, sizeof title, "%s_{b}", ax[k]);
            if (row == 0) snprintf(xl, sizeof xl, "Measured or model force %s_{b} (mN)", ax[k]);
            else snprintf(xl, sizeof xl, "%s", cov);
            bem_plot_panel(p, panel, title, xl, "Mean residual (mN)");
            const bem_residual_bins *series[2] = {row == 0 ? &dg->bins[k] : &dg->top_bins[k],
                                                  row == 0 ? &dg->model_bins[k] : NULL};
            static const char *const names[2][2] = {{"by measured force", "by model force"},
                                                    {"by strongest covariate", ""}};
            static const int colours[2][2] = {{BEM_C_BLUE, BEM_C_GREEN}, {BEM_C_VERMILLION, 0}};
            for (int q = 0; q < 2 && series[q]; q++) {
                const bem_residual_bins *b = series[q];
                double lo[BEM_RESIDUAL_BINS], hi[BEM_RESIDUAL_BINS];
                for (int j = 0; j < BEM_RESIDUAL_BINS; j++)
                    lo[j] = b->residual[j] - b->se[j], hi[j] = b->residual[j] + b->se[j];
                bem_style st = bem_style_of(colours[row][q]);
                bem_plot_errorbars(p, panel, names[row][q], BEM_RESIDUAL_BINS, b->measured,
                                   b->residual, lo, hi, &st);
            }
            bem_style zero = bem_style_of(BEM_C_GREY);
            zero.dash = BEM_DASH_DASHED;
            zero.no_legend = 1;
            bem_plot_ref(p, panel, BEM_REF_Y, 0.0, NULL, &zero);
        }
    return p;
}

static void write_diagnosis(report_page *pg, const report_results *r)
{
    FILE *fp = pg->fp;
    section(pg, "sec-diagnose", 9, "What the model misses",
            "Each candidate term is added to the model in turn and judged by the drop of the "
            "cross-validated error (whole flight sequences held out), its fitted strength, and "
            "whether stroke-averaged forces can tell it from a change of C<sub>Pa</sub> and "
            "C<sub>D0</sub> at all (docs/diagnose.md).");
    if (!r->dg) {
        unavailable(pg, "Not screened: the screen needs the kinematics of a wingbeat table in a "
                        "file (run <code>bemfit diagnose DATA</code>).");
        fprintf(fp, "</section>\n");
        return;
    }
    const cli_diagnosis *dg = r->dg;
    fprintf(fp, "<div class=\"tw\"><table><thead><tr><th>term</th><th>strength</th><th>CV MSE drop</th>"
                "<th>z</th><th>orthogonal</th><th>C<sub>Pa</sub> bias / unit</th>"
                "<th>5\xcf\x83 detectable</th><th>evidence</th></tr></thead><tbody>\n");
    for (int k = 0; k < dg->sw.n_screen[0]; k++) {
        const bem_screen_row *s = &dg->screen[k];
        char b[64];
        fprintf(fp, "<tr%s><td>", k == 0 && s->evidence ? " class=\"best\"" : "");
        esc(fp, cli_row_name(dg, s));
        fprintf(fp, "</td><td>%s</td><td>%+.2f %%</td><td>%.1f</td><td>%.1f %%</td><td>%+.3g</td>"
                    "<td>%.3g</td><td>%s</td></tr>\n",
                cli_pm(b, s->coef, s->se, 3), s->cv_gain_pct, s->cv_z, 100.0 * s->orthogonal,
                s->bias_pa, s->detectable, cli_evidence_names[s->evidence]);
    }
    fprintf(fp, "</tbody></table></div>\n");
    char line[512];
    cli_diagnosis_verdict_line(dg, line, sizeof line);
    fprintf(fp, "<p><b>Verdict:</b> ");
    esc(fp, line);
    fprintf(fp, ".");
    int any = 0;
    for (int k = 0; k < dg->sw.n_screen[0]; k++)
        if (dg->screen[k].orthogonal < 0.05 && !dg->screen[k].evidence) {
            fprintf(fp, any ? ", " : " Indistinguishable from a change of the base coefficients "
                                     "(&lt; 5 %% orthogonal): ");
            esc(fp, cli_row_name(dg, &dg->screen[k]));
            any = 1;
        }
    fprintf(fp, "%s</p>\n", any ? "." : "");
    figure(pg, fig_residuals(dg),
           "Mean residual (measured \xe2\x88\x92 model, body axes) in ten equal-count bins. "
           "Top: by the measured force (the view of the paper's fig. 8c), and by the model "
           "force. Binned by the measured force the residual rises even for a correct model, "
           "because the measured force carries the noise (regression to the mean, slope about "
           "1 \xe2\x88\x92 R\xc2\xb2); by the model force it stays flat unless the model "
           "errs systematically. Bottom: by the covariate that explains most of the residual.");
    if (dg->prof.n_families)
        figure(pg, fig_profiles(dg),
               "The shape families of the screen over their grids on the base model "
               "(docs/diagnose.md \"Shapes\"): the in-sample MSE drop per grid point, and for "
               "one-parameter families the member's own cross-validated gain (dashed; optimistic "
               "at the optimum, which is why the screen's gain for a family is nested). The "
               "dotted line marks the best point. A chord point is the model's own parameter: "
               "its curve is the base model refitted with the reference point there.");
    fprintf(fp, "</section>\n");
}

static int write_page(const char *cmd, const char *dir, const char *data, report_results *r,
                      const char *seq, int argc, char **argv)
{
    size_t n = strlen(dir) + 16;
    char *path = malloc(n);
    if (!path) return 0;
    snprintf(path, n, "%s/index.html", dir);
    cli_out o;
    int ok = cli_out_open(cmd, path, &o);
    free(path);
    if (!ok) return 0;
    report_page pg = {cmd, dir, o.fp, 0, 1};
    FILE *fp = o.fp;
    const char *name = cli_data_name(data);
    fprintf(fp, "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
                "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
                "<meta name=\"generator\" content=\"bemfit %s\">\n<title>bemfit report: ",
            BEMFIT_VERSION);
    esc(fp, name);
    fprintf(fp, "</title>\n<style>\n%s</style>\n</head>\n<body>\n", report_css);
    fprintf(fp, "<header><div class=\"wrap\"><h1>Blade-element model of ");
    esc(fp, name);
    fprintf(fp, "</h1><p>The semi-empirical model of Walker &amp; Taylor (2021, J. R. Soc. "
                "Interface 18:20210103) fitted by <code>bemfit %s</code> \xc2\xb7 ",
            BEMFIT_VERSION);
    if (cli_study_has_kinematics(&r->s))
        fprintf(fp, "%d time steps, %d elements per wing, reference point %.0f %% chord%s%s",
                r->s.mo.opt.n_t, r->s.mo.opt.n_e, 100.0 * r->s.mo.opt.f_q,
                r->s.mo.opt.flat_plate ? ", flat plate" : "",
                r->s.mo.opt.no_body_motion ? ", no body motion" : "");
    else
        fprintf(fp, "a sums table: the model options were fixed when its sums were written");
    fprintf(fp, "</p></div></header>\n");
    fprintf(fp, "<main class=\"wrap\">\n");
    write_summary(&pg, r);
    fprintf(fp, "<nav>Contents: <a href=\"#sec-fit\">1 Fit</a><a href=\"#sec-robustness\">2 "
                "Robustness</a><a href=\"#sec-ablation\">3 Ablations</a><a href=\"#sec-chord\">4 "
                "Chord scan</a><a href=\"#sec-hover\">5 Hovering wingbeat</a><a href=\"#sec-polar\">6 "
                "Coefficients</a><a href=\"#sec-data\">7 Data</a><a href=\"#sec-numerics\">8 "
                "Discretisation</a><a href=\"#sec-diagnose\">9 Missing effects</a></nav>\n");
    write_fit_section(&pg, r, seq);
    write_robustness(&pg, r);
    write_ablations(&pg, r);
    write_chord(&pg, r);
    write_hover(&pg, r);
    write_polar(&pg, r);
    write_data(&pg, r);
    write_numerics(&pg, r);
    write_diagnosis(&pg, r);
    fprintf(fp, "</main>\n<footer><div class=\"wrap\">Made with <code>");
    for (int i = 0; i < argc; i++) {
        fputs(i ? " " : "bemfit ", fp);
        esc(fp, argv[i]);
    }
    fprintf(fp, "</code>. Every figure is also in this folder as SVG with its numbers as CSV. "
                "The reference values quoted as \xe2\x80\x9cpaper\xe2\x80\x9d are those of the "
                "26 541 real wingbeats of Walker &amp; Taylor (2021).</div></footer>\n"
                "</body>\n</html>\n");
    return cli_out_close(cmd, &o, pg.ok) && pg.ok;
}

int cmd_report(char *cmd, cli_opts *o, void *arg)
{
    report_own *own = arg;
    report_results r;
    memset(&r, 0, sizeof r);
    r.so = o->sub;
    r.steps = o->tr.steps;
    r.sequence = own->sequence;
    const char *data = o->p.data, *dir = own->dir, *seq = own->sequence;
    const int quiet = o->p.quiet;
    if (!dir) return cli_usage_error(cmd, "missing -o DIR (where the report goes)");
    if (!cli_mkdir(cmd, dir)) return CLI_DATA;
    int rc = CLI_DATA;
    if (!report_run(cmd, data, &o->mo, &o->wb, own->chord_step, o->est, quiet, &r)) goto done;
    if (!write_page(cmd, dir, data, &r, seq, o->p.argc, o->p.argv)) goto done;
    if (!quiet) cli_msg(cmd, "wrote %s/index.html", dir);
    rc = CLI_OK;
done:
    report_results_free(&r);
    return rc;
}
