/* The options of the simulated data set and its truth (sim_opts.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/core/numbers.h"
#include "bemfit/engine/effects.h"
#include "bemfit/sim/simulate.h"
#include "groups.h"
#include "sim_opts.h"

static void sim_opts_init(void *grp)
{
    sim_opts *so = grp;
    memset(so, 0, sizeof *so);
    bem_sim_params_default(&so->p);
}

/* "A,B[,C]": exactly n comma-separated numbers. */
static int parse_list(const char *cmd, const char *opt, const char *s, int n, double *out)
{
    const char *p = s;
    for (int i = 0; i < n; i++) {
        size_t len = strcspn(p, ",");
        if (bem_parse_double(p, len, &out[i]) != BEM_OK || (i < n - 1 && p[len] != ',') ||
            (i == n - 1 && p[len] != '\0')) {
            cli_usage_error(cmd, "%s: expected %d comma-separated numbers, got '%s'", opt, n, s);
            return 0;
        }
        p += len + 1;
    }
    return 1;
}

static int parse_effect(const char *cmd, const char *s, bem_sim_params *p)
{
    const char *eq = strchr(s, '=');
    const size_t len = eq ? (size_t)(eq - s) : strlen(s);
    char name[64];
    if (len == 0 || len >= sizeof name) {
        cli_usage_error(cmd, "--effect: expected NAME=STRENGTH, got '%s'", s);
        return 0;
    }
    memcpy(name, s, len);
    name[len] = '\0';
    const int id = bem_effect_lookup(name);
    if (id < 0) {
        char known[256];
        size_t used = 0;
        known[0] = '\0';
        for (int k = 0; k < BEM_EFFECT_COUNT && used < sizeof known; k++)
            used += (size_t)snprintf(known + used, sizeof known - used, "%s%s", k ? ", " : "",
                                     bem_effect_info_of((bem_effect_id)k)->name);
        cli_usage_error(cmd, "--effect: unknown effect '%s' (%s)", name, known);
        return 0;
    }
    double strength = bem_effect_info_of((bem_effect_id)id)->realistic;
    if (eq && bem_parse_double(eq + 1, strlen(eq + 1), &strength) != BEM_OK) {
        cli_usage_error(cmd, "--effect %s: expected a number after '=', got '%s'", name, eq + 1);
        return 0;
    }
    for (int q = 0; q < p->n_effects; q++)
        if (p->effect[q] == (bem_effect_id)id) {
            cli_usage_error(cmd, "--effect %s given twice", name);
            return 0;
        }
    if (p->n_effects >= BEM_MAX_EFFECTS) {
        cli_usage_error(cmd, "--effect: at most %d effects", BEM_MAX_EFFECTS);
        return 0;
    }
    p->effect[p->n_effects] = (bem_effect_id)id;
    p->strength[p->n_effects++] = strength;
    return 1;
}

static int set_effect(const char *cmd, const char *opt, const char *v, void *grp)
{
    (void)opt;
    return parse_effect(cmd, v, &((sim_opts *)grp)->p);
}

static int set_noise(const char *cmd, const char *opt, const char *v, void *grp)
{
    double *sd = ((sim_opts *)grp)->p.noise_sd;
    if (!parse_list(cmd, opt, v, 3, sd)) return 0;
    for (int i = 0; i < 3; i++)
        if (!(sd[i] >= 0.0 && sd[i] < BEM_SIM_SD_MAX)) {
            cli_usage_error(cmd, "%s: expected standard deviations in [0, 1000) mN, got '%s'",
                            opt, v);
            return 0;
        }
    return 1;
}

static void show_noise(const void *grp, char *buf, size_t size)
{
    const double *sd = ((const sim_opts *)grp)->p.noise_sd;
    snprintf(buf, size, "%g,%g,%g", sd[0], sd[1], sd[2]);
}

static int set_preset(const char *cmd, const char *opt, const char *v, void *grp)
{
    if (strcmp(v, "paper") != 0) {
        cli_usage_error(cmd, "%s: expected 'paper', got '%s'", opt, v);
        return 0;
    }
    ((sim_opts *)grp)->paper = 1;
    return 1;
}

#define SIM_STR_(x) #x
#define SIM_STR(x) SIM_STR_(x)
#define SEQ SIM_STR(BEM_SIM_SEQUENCES)
#define P(field) offsetof(sim_opts, p.field)
#define GIVEN(field) CLI_GIVEN(sim_opts, field)
static const cli_option table[] = {
    {"--preset", 0, "NAME", "'paper': the truth and noise whose subsample spread, R^2, MSE and\n"
     "ablations match the paper's table 1 (docs/simulate.md); the options given\n"
     "override it, --chord when it is not the default", CLI_CALL, .call = set_preset,
     .def = "none"},
    {"--seed", 0, "N", "random seed; the data are a function of the options alone", CLI_U64,
     .off = P(seed), .lo = 0, .hi = 0x1p63},
    {"--wingbeats", 0, "N", "wingbeats in all, at least 2 per sequence", CLI_LONG, .off = P(n_wingbeats),
     .lo = 2, .hi = 100000000, .given = CLI_GIVEN(sim_opts, have_wingbeats)},
    {"--sequences", 0, "N", "flight sequences", CLI_INT, .off = P(n_sequences), .lo = 1, .hi = 10000000,
     .given = CLI_GIVEN(sim_opts, have_sequences),
     .def = SEQ ", or " SEQ "/" SIM_STR(BEM_SIM_WINGBEATS) " of --wingbeats"},
    {"--insects", 0, "N", "individuals", CLI_INT, .off = P(n_insects), .lo = 1, .hi = 1000000,
     .given = CLI_GIVEN(sim_opts, have_insects),
     .def = SIM_STR(BEM_SIM_INSECTS) ", or " SIM_STR(BEM_SIM_INSECTS) "/" SEQ " of the sequences"},
    {"--coef", 0, "CPA,CD0", "true coefficients", CLI_PAIR, .off = P(c_pa), P(c_d0),
     .expect = "CPA,CD0 (e.g. 2.7,0.15)"},
    {"--insect-coef-sd", 0, "SPA,SD0", "s.d. of each insect's own true C_Pa, C_D0 about --coef\n"
     "(one normal draw per insect; the truth JSON lists them)", CLI_PAIR,
     .off = P(insect_sd[0]), P(insect_sd[1]), .lo = 0.0, .hi = BEM_SIM_SD_MAX,
     .open = CLI_OPEN_HI, .expect = "SPA,SD0, each in [0, 1000) (e.g. 0.1,0)"},
    {"--effect", 0, "NAME[=S]", "hide a catalogue effect at strength S (repeatable; S defaults\n"
     "to its realistic strength, 'bemfit terms'): {effects}\n(docs/effects.md)", CLI_CALL,
     .call = set_effect},
    {"--noise", 0, "X,Y,Z", "force noise sd in body axes, mN", CLI_CALL, .call = set_noise,
     .show = show_noise, .given = GIVEN(have_noise)},
    {"--noise-ar", 0, "PHI", "AR(1) correlation of the noise between successive wingbeats of a\n"
     "sequence", CLI_REAL, .off = P(noise_ar), .lo = 0.0, .hi = 1.0, .open = CLI_OPEN_HI,
     .expect = "0 <= PHI < 1", .given = GIVEN(have_noise_ar)},
    {"--coef-seq", 0, "SD", "relative sd of each sequence's own factor on the true C_Pa and\n"
     "C_D0 (mean 1)", CLI_REAL, .off = P(coef_seq_sd), .lo = 0.0, .hi = 0.3, .expect = "0..0.3",
     .given = GIVEN(have_coef_seq)},
    {"--noise-seq", 0, "SD", "sd of the log of each sequence's own noise level (the noise sd\n"
     "averaged over sequences stays --noise)", CLI_REAL, .off = P(noise_seq_sd), .lo = 0.0,
     .hi = 2.0, .expect = "0..2"},
    {"--twist-sd", 0, "SD", "sd of the slow random walk of the wing twist within a sequence,\n"
     "deg", CLI_REAL, .off = P(twist_sd), .lo = 0.0, .hi = 30.0, .expect = "0..30 deg",
     .given = GIVEN(have_twist_sd)},
    {"--twist-add", 0, "DEG", "added to every individual's root-to-tip twist (the hover\n"
     "wingbeat's is 16 deg)", CLI_REAL, .off = P(twist_add), .lo = -60.0, .hi = 60.0,
     .expect = "-60..60 deg", .given = GIVEN(have_twist_add)},
    {"--twist-jitter", 0, "SD", "sd of an independent change of the twist from one wingbeat\n"
     "to the next, deg", CLI_REAL, .off = P(twist_jitter), .lo = 0.0, .hi = 30.0,
     .expect = "0..30 deg", .given = GIVEN(have_twist_jitter)},
    {"--kin-noise", 0, "SD", "measurement noise added to the written wing-angle coefficients,\n"
     "deg (the truth is computed without it)", CLI_REAL, .off = P(kin_noise), .lo = 0.0, .hi = 90.0,
     .expect = "0..90 deg"},
};
#undef GIVEN
#undef P
#undef SEQ

const cli_group sim_opts_group =
    CLI_GROUP("Data set and truth", table, sim_opts, sim_opts_init, offsetof(cli_opts, sim));

static long scaled(double ref, double num, double den)
{
    const long v = lround(ref * num / den);
    return v < 1 ? 1 : v;
}

int sim_opts_params(const char *cmd, const sim_opts *so, const cli_model_opts *mo,
                    bem_sim_params *p)
{
    *p = so->p;
    p->opt = mo->opt;
    p->threads = mo->opt.threads;
    p->opt.threads = 1;
    if (so->paper) {
        /* The preset under what was given: each value from it unless its
         * option was given (--chord: unless it is not the default). */
        bem_sim_params q = *p;
        bem_sim_params_paper(&q);
        if (p->opt.f_q == BEM_DEFAULT_CHORD) p->opt.f_q = q.opt.f_q;
        if (!so->have_noise) memcpy(p->noise_sd, q.noise_sd, sizeof p->noise_sd);
        if (!so->have_noise_ar) p->noise_ar = q.noise_ar;
        if (!so->have_coef_seq) p->coef_seq_sd = q.coef_seq_sd;
        if (!so->have_twist_add) p->twist_add = q.twist_add;
        if (!so->have_twist_sd) p->twist_sd = q.twist_sd;
        if (!so->have_twist_jitter) p->twist_jitter = q.twist_jitter;
    }
    /* What was not given follows the paper's proportions: 854 sequences of
     * 26 541 wingbeats from 36 insects. */
    if (!so->have_sequences) {
        if (so->have_wingbeats)
            p->n_sequences = (int)scaled(BEM_SIM_SEQUENCES, (double)p->n_wingbeats,
                                         (double)BEM_SIM_WINGBEATS);
        if (so->have_insects && p->n_sequences < p->n_insects) p->n_sequences = p->n_insects;
        if (2L * p->n_sequences > p->n_wingbeats) p->n_sequences = (int)(p->n_wingbeats / 2);
    }
    if (!so->have_insects) {
        p->n_insects = (int)scaled(BEM_SIM_INSECTS, p->n_sequences, BEM_SIM_SEQUENCES);
        if (p->n_insects > p->n_sequences) p->n_insects = p->n_sequences;
    }
    if (!so->have_wingbeats && (so->have_sequences || so->have_insects))
        p->n_wingbeats = scaled((double)BEM_SIM_WINGBEATS, p->n_sequences, BEM_SIM_SEQUENCES);
    if (p->n_sequences < p->n_insects) {
        cli_usage_error(cmd, "--sequences %d: fewer than the %d insects", p->n_sequences,
                        p->n_insects);
        return 0;
    }
    if (p->n_wingbeats < 2L * p->n_sequences) {
        cli_usage_error(cmd, "--wingbeats %ld: fewer than 2 per sequence (%d sequences)",
                        p->n_wingbeats, p->n_sequences);
        return 0;
    }
    bem_error err = {0};
    if (bem_sim_params_check(p, &err) != BEM_OK) {
        /* Every parameter comes from an option: a usage error. */
        cli_usage_error(cmd, "%s", err.msg);
        return 0;
    }
    return 1;
}
