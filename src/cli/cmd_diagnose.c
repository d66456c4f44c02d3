/* bemfit diagnose: where the model fails, against what, and which missing
 * effect would explain it (docs/diagnose.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/alternatives.h"
#include "cli.h"
#include "commands.h"
#include "groups.h"
#include "diagnosis.h"

static const char usage[] =
    "Usage: bemfit diagnose [OPTIONS] DATA\n"
    "\n"
    "Fit the base model, then report where it fails (residuals binned by measured force\n"
    "and by phase of flight), against what (residuals regressed on per-wingbeat\n"
    "covariates, ranked), and which missing effect would explain it: every catalogue\n"
    "term and every --term is added in turn and judged by the drop in MSE, the\n"
    "cross-validated drop with whole flight sequences held out, its fitted strength,\n"
    "AIC/BIC, and whether the data can tell it apart from the base terms at all (the\n"
    "share of its signal orthogonal to them, the bias its absence puts into C_Pa and\n"
    "C_D0, and the smallest strength detectable at 5 sigma). DATA must be a wingbeat\n"
    "table; it is read twice, so '-' (standard input) is copied to a temporary file.\n"
    "--term adds a user term to the screen.\n"
    "Forward selection then adds the best term while it has strong evidence and screens\n"
    "again on the augmented model; the verdict gives the selected model and its path.\n"
;

typedef struct {
    const char *csv;
    int max_steps;
} diagnose_own;

static void diagnose_init(void *grp)
{
    ((diagnose_own *)grp)->max_steps = BEM_STEPWISE_MAX;
}

static const cli_option diagnose_table[] = {
    {"--csv", 0, "DIR", "also write screen.csv, covariates.csv, bins.csv, profile.csv, phases.csv\nto DIR",
     CLI_TEXT, .off = offsetof(diagnose_own, csv), .file = CLI_DIR_OUT},
    {"--max-terms", 0, "N", "at most N terms added by the forward selection (0: screen only)",
     CLI_INT, .off = offsetof(diagnose_own, max_steps), .lo = 0, .hi = BEM_STEPWISE_MAX},
};
static const cli_group diagnose_group =
    CLI_OWN_GROUP(diagnose_table, diagnose_own, diagnose_init);
static const cli_use uses[] = {{&diagnose_group, NULL},
                               {&cli_tr_group, NULL},
                               {&cli_output_group, "--output --svg"},
                               {&cli_model_flags_group, NULL},
                               {&cli_cv_group, NULL},
                               CLI_FIT_USES};
const cli_command cmd_diagnose_command = {
    "diagnose", cmd_diagnose, "where the model fails, against what, and which missing effect",
    usage, CLI_USES(uses), 1, NULL, "a wingbeat table"};

#define evidence_names cli_evidence_names

/* The strength's sign against the catalogue's prediction. */
static const char *sign_word(const bem_screen_row *s)
{
    return !s->sign_expected ? "-" : s->sign_opposite ? "opp" : "ok";
}

static const char *fmt_fixed(char buf[32], double v, int plus)
{
    if (!isfinite(v)) return "-";
    snprintf(buf, 32, plus ? "%+.3f" : "%.3f", v);
    return buf;
}

static const char *fmt_g(char buf[32], double v)
{
    if (!isfinite(v)) return "-";
    snprintf(buf, 32, "%+.3g", v);
    return buf;
}

/* A family member's parameters as text: "envelope=window, x=0.2, d=1". */
static void member_params(const bem_family *fa, int g, char *buf, size_t size)
{
    size_t len = 0;
    buf[0] = '\0';
    for (int k = 0; k < fa->n_params && len < size; k++) {
        const double v = fa->param[g][k];
        if (!strcmp(fa->param_name[k], "envelope"))
            len += (size_t)snprintf(buf + len, size - len, "%senvelope=%s", k ? ", " : "",
                                    v == 0.0 ? "exp" : "window");
        else
            len += (size_t)snprintf(buf + len, size - len, "%s%s=%g", k ? ", " : "", fa->param_name[k], v);
    }
}

/* The families' profiles on the base model: the best shape of each, and the
 * curve of the one-parameter families. */
static void print_profiles(const cli_diagnosis *r)
{
    const bem_profile_spec *ps = &r->prof;
    if (!ps->n_families) return;
    printf("\nShapes: each family over its grid on the base model (MSE -%% in-sample per grid point;\n"
           "  the family's CV gain above is nested: the shape chosen inside each training fold)\n");
    for (int f = 0; f < ps->n_families; f++) {
        const bem_family *fa = &ps->fam[f];
        const bem_profile_curve *pc = &r->sw.profile[0][f];
        if (!pc->n) continue;
        char par[128];
        member_params(fa, pc->best, par, sizeof par);
        printf("  %-11s best %s: MSE -%.3f %%", fa->name, par, pc->mse_drop_pct[pc->best]);
        if (!fa->chord) printf(", strength %.4g +/- %.2g", pc->coef[pc->best], pc->se[pc->best]);
        printf("\n");
        if (fa->n_params != 1) continue;
        printf("    %-9s", fa->param_name[0]);
        for (int g = 0; g < fa->n; g++) printf(" %6.3g", fa->param[g][0]);
        printf("\n    %-9s", "MSE -%");
        for (int g = 0; g < fa->n; g++) printf(" %6.3f", pc->mse_drop_pct[g]);
        printf("\n");
    }
}

/* The paragraph of one selected term: (a) how strong the evidence is, with
 * its sign against the physics, (b) what share of it the data can tell apart
 * from C_Pa and C_D0, (c) how far C_Pa and C_D0 move when it is added. */
static void print_selected(const cli_diagnosis *r, int step, const bem_screen_row *s)
{
    const char *name = cli_row_name(r, s);
    const double t = s->t;
    printf("\n  %d. '%s': strong evidence. Added to the model of the step before, it lowers the\n"
           "     cross-validated MSE by %.2f %% (fold z = %.1f) with strength %.4g +/- %.2g (%.1f s.e.;\n"
           "     strong takes %.2f s.e. at the %.0f effective clusters behind it).\n",
           step + 1, name, s->cv_gain_pct, s->cv_z, s->coef, s->se, t, s->t_strong, s->clusters_eff);
    if (s->family >= 0) {
        const bem_family *fa = &r->prof.fam[s->family];
        char par[128];
        member_params(fa, s->member, par, sizeof par);
        if (fa->chord)
            printf("     Shape: the quasi-steady reference point moves to f_q = %.3f +/- %.2g of the chord\n"
                   "     (the profile's vertex; grid point %s), from the data's %.2f.\n",
                   s->coef, s->se, par, r->prof.f_q);
        else
            printf("     Shape: %s, the best of %d grid points; the CV gain is nested, so the choice\n"
                   "     of shape is paid for.\n", par, fa->n);
    }
    if (s->sign_opposite)
        printf("     It fits with the sign opposite to %s's physics (predicted %s): the residual is\n"
               "     more likely another shape of this effect, or another effect at the same place in\n"
               "     the wingbeat, than %s itself.\n",
               name, s->sign_expected > 0 ? "positive" : "negative", name);
    else if (s->sign_expected)
        printf("     The sign is the one its physics predicts.\n");
    if (s->orthogonal < 0.05)
        printf("     Only %.1f %% of its signal can be told apart from C_Pa and C_D0: the evidence rests\n"
               "     on that small share, and the data cannot separate the rest of it from a change of\n"
               "     the two coefficients;\n     ",
               100 * s->orthogonal);
    else
        printf("     %.0f %% of its signal can be told apart from C_Pa and C_D0;\n     ",
               100 * s->orthogonal);
    printf("adding it moves C_Pa by %+.3g and C_D0 by %+.3g (undoing the bias of leaving it\n"
           "     out, per unit strength times the strength: %+.3g and %+.3g).\n",
           s->d_c_pa, s->d_c_d0, -s->bias_pa * s->coef,
           isfinite(s->bias_d0) ? -s->bias_d0 * s->coef : (double)NAN);
}

/* The terms that explain the same residual as step k's (alternatives.h):
 * each is named with its own strength, so that the verdict does not claim
 * one reading where the data support two. */
static void print_alternatives(const cli_diagnosis *r, int k)
{
    int idx[BEM_SCREEN_MAX_ROWS];
    const int n = bem_stepwise_alternatives(&r->sw, k, idx, BEM_SCREEN_MAX_ROWS);
    const bem_screen_row *s = &r->sw.step[k].row;
    for (int q = 0; q < n; q++) {
        const bem_screen_row *a = &r->sw.screen[k][idx[q]];
        const bem_family *fa = a->family >= 0 ? &r->prof.fam[a->family] : NULL;
        printf("     Alternative reading: '%s' (%s %.4g +/- %.2g). It had strong evidence on the\n"
               "     model before this step too (CV MSE -%.2f %% against -%.2f %%), and with '%s' added\n"
               "     it has none left: the two explain the same residual.\n",
               cli_row_name(r, a), fa && fa->chord ? "f_q" : "strength", a->coef, a->se,
               a->cv_gain_pct, s->cv_gain_pct, cli_row_name(r, s));
        if (bem_alternative_ties(s, a))
            printf("     Their gains differ by less than the fold-to-fold s.e. of either, so these data\n"
                   "     cannot tell the two readings apart: the choice between them is not a finding.\n");
        else
            printf("     '%s' explains it better, by more than the fold-to-fold noise.\n",
                   cli_row_name(r, s));
    }
}

/* The plain-language conclusion of the stepwise screen. */
static void print_verdict(const cli_diagnosis *r)
{
    const bem_screen_row *top = &r->screen[0];
    const bem_stepwise *sw = &r->sw;
    printf("\nVerdict\n");
    if (r->sw.n_screen[0] == 0) return;
    const char *name = cli_row_name(r, top);
    if (sw->n_steps > 0) {
        char sel[512];
        cli_diagnosis_selected(r, sel, sizeof sel);
        printf("  Selected model: %s. Forward selection added, one at a time, the term with the\n"
               "  largest cross-validated gain while it had strong evidence on the model before it\n"
               "  (at most %d steps):\n",
               sel, BEM_STEPWISE_MAX);
        for (int k = 0; k < sw->n_steps; k++) {
            print_selected(r, k, &sw->step[k].row);
            print_alternatives(r, k);
        }
        const int last = sw->n_screens - 1;
        const bem_screen_row *next = sw->n_screen[last] ? &sw->screen[last][0] : NULL;
        if (next)
            printf("\n  Then no further term passes (best: '%s', CV MSE %+.2f %%, fold z = %.1f, %s).\n",
                   cli_row_name(r, next), -next->cv_gain_pct, next->cv_z,
                   evidence_names[next->evidence]);
    } else if (top->evidence == 1) {
        printf("  Weak evidence only: '%s' lowers the cross-validated MSE by %.2f %% (fold z = %.1f),\n"
               "  strength %.4g +/- %.2g. Not enough to claim a missing effect; more flight\n"
               "  sequences would tell.\n",
               name, top->cv_gain_pct, top->cv_z, top->coef, top->se);
        if (top->sign_opposite)
            printf("  Its sign is opposite to the one its physics predicts.\n");
    } else {
        printf("  No candidate term improves the cross-validated error beyond noise (best: '%s',\n"
               "  %.2f %%, fold z = %.1f). Either the base model is adequate at this N and noise, or\n"
               "  the missing effect is one the data cannot tell apart from the base terms.\n",
               name, top->cv_gain_pct, top->cv_z);
    }
    int header = 0;
    for (int k = 0; k < r->sw.n_screen[0]; k++) {
        const bem_screen_row *s = &r->screen[k];
        if (s->orthogonal >= 0.05 || s->evidence) continue;
        if (!header) {
            printf("  Without evidence and indistinguishable from a change of C_Pa and C_D0 in %s\n"
                   "  (< 5 %% of the signal orthogonal to the base terms):\n",
                   r->steps ? "these per-step rows" : "stroke averages");
            header = 1;
        }
        printf("    %-12s %5.2f %% orthogonal; per unit strength C_Pa %+.3g, C_D0 %+.3g\n",
               cli_row_name(r, s), 100 * s->orthogonal, s->bias_pa, s->bias_d0);
    }
}

/* The chord point of the model after step k: the selected one from its step on. */
static double step_f_q(const bem_stepwise *sw, int k)
{
    for (int q = 0; q <= k; q++)
        if (sw->step[q].row.term < 0) return sw->f_q;
    return (double)NAN;
}

/* The path of the selection, as `bemfit compare` shows the same models. */
static void print_path(const char *data, const cli_diagnosis *r)
{
    const bem_stepwise *sw = &r->sw;
    if (!sw->n_steps) return;
    printf("\nPath of the forward selection\n  %-40s %8s %8s %11s %11s %8s\n", "model", "C_Pa",
           "C_D0", "MSE", "CV MSE", "CV -%");
    printf("  %-40s %8.4f %8.4f %11.5g %11.5g %8s\n", "base", sw->c_pa0, sw->c_d00, sw->mse0,
           sw->cv_mse0, "");
    double prev = sw->cv_mse0;
    for (int k = 0; k < sw->n_steps; k++) {
        const bem_screen_step *s = &sw->step[k];
        char m[512];
        cli_diagnosis_model_text(r, &s->model, step_f_q(sw, k), m, sizeof m);
        printf("  %-40s %8.4f %8.4f %11.5g %11.5g %8.3f\n", m, s->c_pa, s->c_d0, s->mse, s->cv_mse,
               100 * (prev - s->cv_mse) / prev);
        prev = s->cv_mse;
    }
    printf("  (the same: bemfit compare %s --model base", data);
    for (int k = 0; k < sw->n_steps; k++) {
        char m[512];
        cli_diagnosis_model_text(r, &sw->step[k].model, step_f_q(sw, k), m, sizeof m);
        printf(" --model %s", m);
    }
    printf(")\n");
}

static void print_report(const char *data, const bem_dataset *ds, const bem_design *d, const cli_diagnosis *r)
{
    char b[8][32];
    const bem_fit *f = &r->f0;
    if (r->steps)
        printf("bemfit diagnose: %s, time-resolved: %s\n  %zu steps of %zu wingbeats, %zu flight "
               "sequences, %zu insects; %d-fold cross-validation by wingbeat\n",
               cli_data_name(data), r->steps, r->tr.n_steps, r->tr.n_wingbeats, r->tr.n_sequences,
               ds->n_insect, r->folds);
    else
        printf("bemfit diagnose: %s\n  %zu wingbeats, %zu flight sequences, %zu insects; %d-fold "
               "cross-validation by sequence\n",
               cli_data_name(data), ds->n, ds->n_seq, ds->n_insect, r->folds);
    printf("  base model: C_Pa %.4f +/- %.4f, C_D0 %.4f; MSE %.5g mN^2, cross-validated %.5g mN^2\n",
           f->c_pa, f->se_cluster[0], f->c_d0, f->mse, f->cv_mse);
    printf("  R^2 x_b %.1f %%, y_b %.1f %%, z_b %.1f %%\n", 100 * f->axis[0].r2, 100 * f->axis[1].r2,
           100 * f->axis[2].r2);

    printf("\nWhere it fails: mean residual (measured - model, mN) by decile of the force\n");
    for (int key = 0; key < 2; key++) {
        const bem_residual_bins *bins = key == 0 ? r->bins : r->model_bins;
        printf("  binned by the %s force:\n", key == 0 ? "measured" : "model");
        for (int ax = 0; ax < 3; ax++) {
            printf("  %s     force:", cli_body_axis_name[ax]);
            for (int k = 0; k < BEM_RESIDUAL_BINS; k++) printf(" %7.3f", bins[ax].measured[k]);
            printf("\n       residual:");
            for (int k = 0; k < BEM_RESIDUAL_BINS; k++) printf(" %+7.3f", bins[ax].residual[k]);
            printf("\n       +/- s.e.:");
            for (int k = 0; k < BEM_RESIDUAL_BINS; k++) printf(" %7.3f", bins[ax].se[k]);
            printf("\n");
        }
    }
    printf("  (by the measured force the residual rises even for a correct model: the measured\n"
           "  force carries the noise, regression to the mean, slope about 1 - R^2; a trend by\n"
           "  the model force is the sign of a systematic error)\n");
    printf("\n  by phase of flight (mean residual +/- s.e., mN):\n  %-8s %7s %18s %18s %18s\n",
           "phase", "N", "x_b", "y_b", "z_b");
    for (int ph = 0; ph < BEM_NPHASE; ph++) {
        if (!r->phase_n[ph]) continue;
        printf("  %-8s %7zu", bem_phase_name((bem_phase)ph), r->phase_n[ph]);
        for (int ax = 0; ax < 3; ax++) {
            char cell[80];
            snprintf(cell, sizeof cell, "%s +/- %s", fmt_fixed(b[0], r->phase_res[ph][ax], 1),
                     fmt_fixed(b[1], r->phase_se[ph][ax], 0));
            printf(" %18s", cell);
        }
        printf("\n");
    }

    printf("\nAgainst what: residuals regressed on each covariate, ranked by the best R^2\n");
    printf("  %-26s %6s %8s %12s %12s %12s\n", "covariate", "axis", "R^2", "slope x_b", "slope y_b",
           "slope z_b");
    for (int k = 0; k < d->n_cov; k++) {
        const bem_covariate_row *c = &r->cov_rank[k];
        printf("  %-26s %6s %7.2f%% %12.4g %12.4g %12.4g\n", d->cov_names[c->cov],
               cli_body_axis_name[c->best_axis], 100 * c->best_r2, c->slope[0], c->slope[1],
               c->slope[2]);
    }

    printf("\nWhich effect: each term added to the base model in turn, best first\n");
    printf("  %-28s %11s %9s %6s %8s %8s %6s %9s %6s %9s %9s %6s %10s %5s %8s\n", "term",
           "strength", "s.e.", "t", "MSE -%", "CV -%", "z", "dBIC", "orth%", "dC_Pa/u", "dC_D0/u",
           "n_eff", "5sigma", "sign", "evidence");
    for (int k = 0; k < r->sw.n_screen[0]; k++) {
        const bem_screen_row *s = &r->screen[k];
        printf("  %-28s %11.4g %9.3g %6.1f %8.3f %8.3f %6.1f %9.1f %6.1f %9s %9s %6.1f %10.3g %5s "
               "%8s\n",
               cli_row_name(r, s), s->coef, s->se, s->t, s->mse_drop_pct, s->cv_gain_pct, s->cv_z,
               s->d_bic, 100 * s->orthogonal, fmt_g(b[2], s->bias_pa), fmt_g(b[3], s->bias_d0),
               s->clusters_eff, s->detectable, sign_word(s), evidence_names[s->evidence]);
    }
    printf("  (MSE -%%, CV -%%: drop of the in-sample and cross-validated MSE; z: the CV gain over\n"
           "  its fold-to-fold s.e.; orth%%: share of the term's Sigma outside span{Sigma_Pa,\n"
           "  Sigma_D0}; dC_Pa/u, dC_D0/u: bias of the base coefficients per unit strength if the\n"
           "  term is real but left out; n_eff: effective number of clusters (sequences) behind\n"
           "  the term; 5sigma: smallest strength with strong evidence, the t of 5 sigma at\n"
           "  n_eff - 1 d.f. times the s.e.; sign: 'ok' as its physics predicts, 'opp' opposite\n"
           "  to it, '-' no prediction)\n");
    print_profiles(r);
    print_verdict(r);
    print_path(data, r);
}

/* A screen row's coefficients: the term's strength, and the change and the
 * bias per unit strength of the base coefficients (docs/json.md). */
static void json_term_coefficients(cli_json *j, const char *term, const bem_screen_row *s)
{
    cli_json_object(j, "coefficients");
    cli_estimate e = {0};
    cli_est_set(&e, CLI_E_VALUE, s->coef);
    cli_est_set(&e, CLI_E_SE, s->se);
    cli_json_estimate(j, term, &e);
    for (int c = 0; c < 2; c++) {
        cli_estimate b = {0};
        cli_est_set(&b, CLI_E_CHANGE, c ? s->d_c_d0 : s->d_c_pa);
        cli_est_set(&b, CLI_E_BIAS_PER_UNIT, c ? s->bias_d0 : s->bias_pa);
        cli_json_estimate(j, cli_coef_name[c], &b);
    }
    cli_json_close(j);
}

/* The value of C_Pa and C_D0 of a fit, and the clustered s.e. of C_Pa when
 * se_pa is not NULL. */
static void json_base_coefficients(cli_json *j, double c_pa, double c_d0, const double *se_pa)
{
    cli_json_object(j, "coefficients");
    cli_estimate e[2] = {{0}, {0}};
    cli_est_set(&e[0], CLI_E_VALUE, c_pa);
    if (se_pa) cli_est_set(&e[0], CLI_E_SE, *se_pa);
    cli_est_set(&e[1], CLI_E_VALUE, c_d0);
    for (int c = 0; c < 2; c++) cli_json_estimate(j, cli_coef_name[c], &e[c]);
    cli_json_close(j);
}

/* One screen row as a JSON object; tie >= 0 for an alternative of a step:
 * whether it ties with the term selected (alternatives.h). */
static void json_row(cli_json *j, const char *key, const cli_diagnosis *r, const bem_screen_row *s,
                     int tie)
{
    cli_json_object(j, key);
    cli_json_str(j, "term", cli_row_name(r, s));
    json_term_coefficients(j, cli_row_name(r, s), s);
    cli_json_num(j, "mse_drop_pct", s->mse_drop_pct);
    cli_json_num(j, "cv_gain_pct", s->cv_gain_pct);
    cli_json_num(j, "cv_z", s->cv_z);
    cli_json_num(j, "d_AIC", s->d_aic);
    cli_json_num(j, "d_BIC", s->d_bic);
    cli_json_num(j, "orthogonal_share", s->orthogonal);
    cli_json_num(j, "clusters_effective", s->clusters_eff);
    cli_json_num(j, "t_strong", s->t_strong);
    cli_json_num(j, "detectable_5sigma", s->detectable);
    cli_json_int(j, "sign_expected", s->sign_expected);
    cli_json_bool(j, "sign_opposite", s->sign_opposite);
    cli_json_str(j, "evidence", evidence_names[s->evidence]);
    if (tie >= 0) cli_json_bool(j, "ties_selected", tie);
    cli_json_close(j);
}

static void print_json(const bem_dataset *ds, const bem_design *d, const cli_diagnosis *r)
{
    cli_json j;
    const bem_fit *f = &r->f0;
    cli_json_begin(&j, stdout);
    cli_json_int(&j, "N_wingbeats", (long)ds->n);
    cli_json_int(&j, "N_sequences", (long)ds->n_seq);
    cli_json_int(&j, "folds", r->folds);
    cli_json_object(&j, "base");
    json_base_coefficients(&j, f->c_pa, f->c_d0, &f->se_cluster[0]);
    cli_json_num(&j, "MSE_mN2", f->mse);
    cli_json_num(&j, "CV_MSE_mN2", f->cv_mse);
    cli_json_close(&j);
    cli_json_array(&j, "screen");
    for (int k = 0; k < r->sw.n_screen[0]; k++) json_row(&j, NULL, r, &r->screen[k], -1);
    cli_json_close(&j);
    cli_json_array(&j, "covariates");
    for (int k = 0; k < d->n_cov; k++) {
        const bem_covariate_row *c = &r->cov_rank[k];
        cli_json_object(&j, NULL);
        cli_json_str(&j, "covariate", d->cov_names[c->cov]);
        cli_json_str(&j, "best_axis", cli_body_axis_name[c->best_axis]);
        cli_json_num(&j, "best_R2", c->best_r2);
        cli_axes ax = {0};
        for (int q = 0; q < 3; q++) {
            cli_axes_set(&ax, q, CLI_A_SLOPE, c->slope[q]);
            cli_axes_set(&ax, q, CLI_A_R2, c->r2[q]);
        }
        cli_json_body_axes(&j, &ax);
        cli_json_close(&j);
    }
    cli_json_close(&j);
    cli_json_object(&j, "verdict");
    const bem_screen_row *top = &r->screen[0];
    const int any = r->sw.n_screen[0] > 0;
    cli_json_str(&j, "term", any ? cli_row_name(r, top) : "");
    cli_json_str(&j, "evidence", any ? evidence_names[top->evidence] : "none");
    cli_json_num(&j, "cv_gain_pct", any ? top->cv_gain_pct : (double)NAN);
    cli_json_close(&j);
    char sel[512];
    cli_diagnosis_selected(r, sel, sizeof sel);
    cli_json_str(&j, "selected", sel);
    cli_json_array(&j, "profile");
    for (int q = 0; q < r->prof.n_families; q++) {
        const bem_family *fa = &r->prof.fam[q];
        const bem_profile_curve *pc = &r->sw.profile[0][q];
        if (!pc->n) continue;
        char par[128];
        member_params(fa, pc->best, par, sizeof par);
        cli_json_object(&j, NULL);
        cli_json_str(&j, "family", fa->name);
        cli_json_str(&j, "best", par);
        cli_json_int(&j, "best_index", pc->best);
        cli_json_array(&j, "points");
        for (int g = 0; g < pc->n; g++) {
            cli_json_object(&j, NULL);
            for (int k = 0; k < fa->n_params; k++) cli_json_num(&j, fa->param_name[k], fa->param[g][k]);
            cli_json_num(&j, "mse_drop_pct", pc->mse_drop_pct[g]);
            cli_json_num(&j, "cv_gain_pct", pc->cv_gain_pct[g]);
            if (!fa->chord) {
                cli_estimate e = {0};
                cli_est_set(&e, CLI_E_VALUE, pc->coef[g]);
                cli_est_set(&e, CLI_E_SE, pc->se[g]);
                cli_json_object(&j, "coefficients");
                cli_json_estimate(&j, fa->name, &e);
                cli_json_close(&j);
            }
            cli_json_close(&j);
        }
        cli_json_close(&j);
        cli_json_close(&j);
    }
    cli_json_close(&j);
    cli_json_array(&j, "steps");
    for (int k = 0; k < r->sw.n_steps; k++) {
        const bem_screen_step *st = &r->sw.step[k];
        char m[512];
        cli_diagnosis_model_text(r, &st->model, step_f_q(&r->sw, k), m, sizeof m);
        cli_json_object(&j, NULL);
        cli_json_str(&j, "model", m);
        json_base_coefficients(&j, st->c_pa, st->c_d0, NULL);
        cli_json_num(&j, "MSE_mN2", st->mse);
        cli_json_num(&j, "CV_MSE_mN2", st->cv_mse);
        json_row(&j, "added", r, &st->row, -1);
        int idx[BEM_SCREEN_MAX_ROWS];
        const int n_alt = bem_stepwise_alternatives(&r->sw, k, idx, BEM_SCREEN_MAX_ROWS);
        cli_json_array(&j, "alternatives");
        for (int q = 0; q < n_alt; q++) {
            const bem_screen_row *a = &r->sw.screen[k][idx[q]];
            json_row(&j, NULL, r, a, bem_alternative_ties(&st->row, a));
        }
        cli_json_close(&j);
        cli_json_close(&j);
    }
    cli_json_close(&j);
    cli_json_end(&j);
}

static int write_csv(const char *cmd, const char *dir, const bem_design *d, const cli_diagnosis *r)
{
    if (!cli_outdir(cmd, dir)) return 0;
    char path[4096];
    cli_out o;
    snprintf(path, sizeof path, "%s/screen.csv", dir);
    if (!cli_out_open(cmd, path, &o)) return 0;
    fputs("term,strength,se_cluster,mse_drop_pct,cv_gain_pct,cv_z,d_aic,d_bic,orthogonal_share,"
          "bias_c_pa,bias_c_d0,clusters_effective,t_strong,detectable_5sigma,evidence\n", o.fp);
    for (int k = 0; k < r->sw.n_screen[0]; k++) {
        const bem_screen_row *s = &r->screen[k];
        const double v[] = {s->coef,     s->se,          s->mse_drop_pct, s->cv_gain_pct,
                            s->cv_z,     s->d_aic,       s->d_bic,        s->orthogonal,
                            s->bias_pa,  s->bias_d0,     s->clusters_eff, s->t_strong,
                            s->detectable};
        cli_csv_text(o.fp, cli_row_name(r, s));
        for (size_t q = 0; q < sizeof v / sizeof v[0]; q++) fputc(',', o.fp), cli_csv_num(o.fp, v[q]);
        fprintf(o.fp, ",%s\n", evidence_names[s->evidence]);
    }
    if (!cli_out_close(cmd, &o, 1)) return 0;
    snprintf(path, sizeof path, "%s/covariates.csv", dir);
    if (!cli_out_open(cmd, path, &o)) return 0;
    fputs("covariate,n,best_axis,best_r2,r2_x_b,r2_y_b,r2_z_b,slope_x_b,slope_y_b,slope_z_b\n", o.fp);
    for (int k = 0; k < d->n_cov; k++) {
        const bem_covariate_row *c = &r->cov_rank[k];
        fprintf(o.fp, "%s,%zu,%s,", d->cov_names[c->cov], c->n, cli_body_axis_name[c->best_axis]);
        cli_csv_num(o.fp, c->best_r2);
        for (int ax = 0; ax < 3; ax++) fputc(',', o.fp), cli_csv_num(o.fp, c->r2[ax]);
        for (int ax = 0; ax < 3; ax++) fputc(',', o.fp), cli_csv_num(o.fp, c->slope[ax]);
        fputc('\n', o.fp);
    }
    if (!cli_out_close(cmd, &o, 1)) return 0;
    snprintf(path, sizeof path, "%s/bins.csv", dir);
    if (!cli_out_open(cmd, path, &o)) return 0;
    fputs("binned_by,axis,bin,n,force_mN,residual_mN,se_mN\n", o.fp);
    for (int key = 0; key < 2; key++) {
        const bem_residual_bins *bins = key == 0 ? r->bins : r->model_bins;
        for (int ax = 0; ax < 3; ax++)
            for (int k = 0; k < BEM_RESIDUAL_BINS; k++) {
                fprintf(o.fp, "%s,%s,%d,%zu,", key == 0 ? "measured" : "model",
                        cli_body_axis_name[ax], k + 1, bins[ax].count[k]);
                cli_csv_num(o.fp, bins[ax].measured[k]);
                fputc(',', o.fp), cli_csv_num(o.fp, bins[ax].residual[k]);
                fputc(',', o.fp), cli_csv_num(o.fp, bins[ax].se[k]);
                fputc('\n', o.fp);
            }
    }
    if (!cli_out_close(cmd, &o, 1)) return 0;
    snprintf(path, sizeof path, "%s/profile.csv", dir);
    if (!cli_out_open(cmd, path, &o)) return 0;
    fputs("step,family,member,param1,value1,param2,value2,param3,value3,mse_drop_pct,cv_gain_pct,"
          "strength,se_cluster,best\n", o.fp);
    for (int k = 0; k < r->sw.n_screens; k++)
        for (int f = 0; f < r->prof.n_families; f++) {
            const bem_family *fa = &r->prof.fam[f];
            const bem_profile_curve *pc = &r->sw.profile[k][f];
            for (int g = 0; g < pc->n; g++) {
                fprintf(o.fp, "%d,", k);
                cli_csv_text(o.fp, fa->name);
                fputc(',', o.fp);
                cli_csv_text(o.fp, fa->chord ? fa->name : r->d.term_names[fa->first + g]);
                for (int q = 0; q < BEM_FAMILY_PARAMS; q++) {
                    fputc(',', o.fp);
                    if (q < fa->n_params) cli_csv_text(o.fp, fa->param_name[q]);
                    fputc(',', o.fp);
                    if (q < fa->n_params) cli_csv_num(o.fp, fa->param[g][q]);
                }
                const double v[4] = {pc->mse_drop_pct[g], pc->cv_gain_pct[g], pc->coef[g], pc->se[g]};
                for (int q = 0; q < 4; q++) fputc(',', o.fp), cli_csv_num(o.fp, v[q]);
                fprintf(o.fp, ",%d\n", g == pc->best);
            }
        }
    if (!cli_out_close(cmd, &o, 1)) return 0;
    snprintf(path, sizeof path, "%s/phases.csv", dir);
    if (!cli_out_open(cmd, path, &o)) return 0;
    fputs("phase,n,residual_x_b,se_x_b,residual_y_b,se_y_b,residual_z_b,se_z_b\n", o.fp);
    for (int ph = 0; ph < BEM_NPHASE; ph++) {
        fprintf(o.fp, "%s,%zu", bem_phase_name((bem_phase)ph), r->phase_n[ph]);
        for (int ax = 0; ax < 3; ax++) {
            fputc(',', o.fp), cli_csv_num(o.fp, r->phase_res[ph][ax]);
            fputc(',', o.fp), cli_csv_num(o.fp, r->phase_se[ph][ax]);
        }
        fputc('\n', o.fp);
    }
    return cli_out_close(cmd, &o, 1);
}

int cmd_diagnose(char *cmd, cli_opts *o, void *arg)
{
    diagnose_own *own = arg;
    int rc = CLI_USAGE;
    const char *data = o->p.data, *csv_dir = own->csv;
    const int json = o->out.json, quiet = o->p.quiet;
    const long folds = o->cv.folds;
    const uint64_t seed = o->cv.seed;
    bem_model spec; /* the base model: the screen adds the terms one by one */
    if (!cli_model_of_flags(cmd, &o->model, 0, &spec)) {
        rc = CLI_DATA;
        goto out;
    }
    spec.estimator = o->est;
    cli_terms *ts = &o->model.terms;
    cli_source src;
    rc = CLI_DATA;
    if (cli_source_open(cmd, data, 1, &src) != CLI_OK) goto out;
    cli_diagnosis *dg = calloc(1, sizeof *dg);
    if (!dg) {
        cli_msg(cmd, "out of memory");
        cli_source_close(&src);
        goto out;
    }
    rc = cli_diagnosis_run(cmd, &src, NULL, &o->mo, &spec, ts, o->tr.steps, (int)folds, seed,
                           own->max_steps, quiet, dg);
    if (rc == CLI_OK && csv_dir && !write_csv(cmd, csv_dir, &dg->d, dg)) rc = CLI_DATA;
    if (rc == CLI_OK) {
        if (json) print_json(dg->ds, &dg->d, dg);
        else print_report(data, dg->ds, &dg->d, dg);
    }
    cli_diagnosis_free(dg);
    free(dg);
    cli_source_close(&src);
out:
    return rc;
}
