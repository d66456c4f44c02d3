#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/core/numbers.h"
#include "bemfit/engine/effects.h"
#include "bemfit/sim/simulate.h"
#include "sim_opts.h"

void sim_opts_init(sim_opts *so)
{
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
        cli_usage_error(cmd, "--effect: unknown effect '%s' (clapfling, rotational, lev, wagner, "
                             "bodydrag, amscale)",
                        name);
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

int sim_opts_parse(cli_args *a, sim_opts *so)
{
    const char *v;
    long n;
    bem_sim_params *p = &so->p;
    const char *cmd = a->cmd;
    if (cli_value(a, "--seed", &v)) {
        if (a->bad || !cli_parse_int(cmd, "--seed", v, 0, 0x7fffffffffffffffL, &n)) return -1;
        p->seed = (uint64_t)n;
    } else if (cli_value(a, "--wingbeats", &v)) {
        if (a->bad || !cli_parse_int(cmd, "--wingbeats", v, 2, 100000000L, &n)) return -1;
        p->n_wingbeats = n;
        so->have_wingbeats = 1;
    } else if (cli_value(a, "--sequences", &v)) {
        if (a->bad || !cli_parse_int(cmd, "--sequences", v, 1, 10000000L, &n)) return -1;
        p->n_sequences = (int)n;
        so->have_sequences = 1;
    } else if (cli_value(a, "--insects", &v)) {
        if (a->bad || !cli_parse_int(cmd, "--insects", v, 1, 1000000L, &n)) return -1;
        p->n_insects = (int)n;
        so->have_insects = 1;
    } else if (cli_value(a, "--coef", &v)) {
        double c[2];
        if (a->bad || !parse_list(cmd, "--coef", v, 2, c)) return -1;
        p->c_pa = c[0];
        p->c_d0 = c[1];
    } else if (cli_value(a, "--effect", &v)) {
        if (a->bad || !parse_effect(cmd, v, p)) return -1;
    } else if (cli_value(a, "--noise", &v)) {
        if (a->bad || !parse_list(cmd, "--noise", v, 3, p->noise_sd)) return -1;
        for (int i = 0; i < 3; i++)
            if (!(p->noise_sd[i] >= 0.0)) {
                cli_usage_error(cmd, "--noise: standard deviations must be >= 0, got '%s'", v);
                return -1;
            }
    } else if (cli_value(a, "--noise-ar", &v)) {
        if (a->bad || !cli_parse_double(cmd, "--noise-ar", v, &p->noise_ar)) return -1;
        if (!(p->noise_ar >= 0.0 && p->noise_ar < 1.0)) {
            cli_usage_error(cmd, "--noise-ar: expected 0 <= PHI < 1, got '%s'", v);
            return -1;
        }
    } else if (cli_value(a, "--kin-noise", &v)) {
        if (a->bad || !cli_parse_double(cmd, "--kin-noise", v, &p->kin_noise)) return -1;
        if (!(p->kin_noise >= 0.0 && p->kin_noise <= 90.0)) {
            cli_usage_error(cmd, "--kin-noise: expected 0..90 deg, got '%s'", v);
            return -1;
        }
    } else {
        return 0;
    }
    return 1;
}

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
        cli_msg(cmd, "%s", err.msg);
        return 0;
    }
    return 1;
}
