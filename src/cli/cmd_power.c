/* bemfit power: how likely an effect of a given size is detected (simulate.h). */
#include <stdio.h>
#include <string.h>

#include "bemfit/analysis/calibrate.h"
#include "bemfit/core/error.h"
#include "bemfit/engine/effects.h"
#include "bemfit/kin/wing.h"
#include "bemfit/sim/power.h"
#include "bemfit/sim/simulate.h"
#include "commands.h"
#include "groups.h"
#include "progress.h"
#include "shard.h"
#include "sim_opts.h"

static const char usage[] =
    "Usage: bemfit power --effect NAME=STRENGTH [OPTIONS]\n"
    "\n"
    "Power analysis for an experiment: simulate R data sets ('bemfit simulate', seeds\n"
    "SEED, SEED+1, ...) with the effect hidden at the given strength, fit each with\n"
    "C_Pa, C_D0 and the effect's regressor as a third column (C_D0 >= 0; "
    CLI_STR(BEM_DEFAULT_STEPS) " steps,\n" CLI_STR(BEM_DEFAULT_ELEMENTS) " elements, chord "
    CLI_STR(BEM_DEFAULT_CHORD) ", the ivqd estimator with its instruments, as 'bemfit\n"
    "fit'), and count the data sets in which the effect's coefficient is significant:\n"
    "|estimate / s.e.| above the two-sided normal threshold of --alpha, with the s.e.\n"
    "clustered by flight sequence. Also prints the strength detectable with 80 % power,\n"
    "(z + 0.84) times the mean s.e., and what the two-coefficient fit makes of the\n"
    "effect (how much of it C_Pa and C_D0 absorb).\n"
    "Strength 0 measures the false-positive rate.\n"
    "\n"
    "Exactly one --effect. The blade-element options set the truth engine (the fit\n"
    "always uses the defaults).\n";

static void own_init(void *grp) { bem_power_spec_default(grp); }

static const cli_option power_table[] = {
    {"--reps", 0, "R", "simulated data sets", CLI_INT, .off = offsetof(bem_power_spec, reps),
     .lo = 1, .hi = 100000},
    {"--alpha", 0, "A", "two-sided significance level", CLI_REAL,
     .off = offsetof(bem_power_spec, alpha), .lo = 0.0, .hi = 1.0,
     .open = CLI_OPEN_LO | CLI_OPEN_HI, .expect = "0 < A < 1"},
};
static const cli_group power_group = CLI_OWN_GROUP(power_table, bem_power_spec, own_init);
static const cli_use uses[] = {{&power_group, NULL},
                               {&cli_output_group, "--output --svg"},
                               {&cli_shard_group, NULL},
                               SIM_USES};
const cli_command cmd_power_command = {
    "power", cmd_power, "power analysis: chance of detecting an effect of a given size", usage,
    CLI_USES(uses), 0, NULL, NULL};

/* The replicates of this run (all, a shard's, or none when merged). */
static int replicates(const char *cmd, const bem_sim_params *p, const bem_power_spec *spec,
                      const cli_model_opts *mo, int quiet, cli_items *it)
{
    if (it->lo == it->hi) return CLI_OK;
    bem_wing_shape shape;
    if (!cli_wing_shape(cmd, mo, &shape)) return CLI_DATA;
    bem_error err = {0};
    bem_status st = BEM_OK;
    cli_progress pr;
    cli_progress_init(&pr, cmd, quiet);
    cli_progress_stage(&pr, "simulating and fitting the data sets", it->hi - it->lo);
    pr.unit = "data sets";
    for (size_t rep = it->lo; rep < it->hi && st == BEM_OK; rep++) {
        st = bem_sim_power_rep(p, &shape, spec, rep, cli_item(it, rep), &err);
        cli_progress_cb(&pr, rep + 1 - it->lo);
    }
    cli_progress_done(&pr);
    bem_wing_shape_free(&shape);
    return st == BEM_OK ? CLI_OK : cli_fail(cmd, &err);
}

int cmd_power(char *cmd, cli_opts *o, void *arg)
{
    bem_power_spec *spec = arg; /* the effect and strength from --effect, below */
    const size_t reps = (size_t)spec->reps;
    const int json = o->out.json, quiet = o->p.quiet;
    if (o->sim.p.n_effects != 1)
        return cli_usage_error(cmd, "expected exactly one --effect NAME=STRENGTH, got %d",
                               o->sim.p.n_effects);
    bem_sim_params p;
    if (!sim_opts_params(cmd, &o->sim, &o->mo, &p)) return CLI_USAGE;
    spec->effect = p.effect[0];
    spec->strength = p.strength[0];
    const bem_effect_info *info = bem_effect_info_of(spec->effect);
    cli_items it;
    int rc = cli_items_begin(cmd, &o->shard, o->merged, o->p.argc, o->p.argv, reps,
                             BEM_POWER_NREC, BEM_POWER_COLUMNS, &it);
    if (rc == CLI_OK) rc = replicates(cmd, &p, spec, &o->mo, quiet, &it);
    if (rc == CLI_OK && it.partial) rc = cli_items_write_part(&it);
    if (rc != CLI_OK || it.partial) {
        cli_items_free(&it);
        return rc;
    }
    bem_power_result r;
    bem_sim_power_summarise(spec, it.rec, reps, &r);
    cli_items_free(&it);
    double lo, hi;
    bem_wilson95(r.detected, r.reps, &lo, &hi);
    if (json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_str(&j, "effect", info->name);
        cli_json_str(&j, "unit", info->strength_unit);
        cli_json_int(&j, "N_wingbeats", p.n_wingbeats);
        cli_json_int(&j, "N_sequences", p.n_sequences);
        cli_json_int(&j, "N_insects", p.n_insects);
        cli_json_int(&j, "replicas", r.reps);
        cli_json_int(&j, "seed", (long)p.seed);
        cli_json_num(&j, "alpha", spec->alpha);
        cli_json_num(&j, "z_crit", r.z_crit);
        cli_json_int(&j, "detected", r.detected);
        cli_json_num(&j, "power", r.power);
        cli_json_num(&j, "power_ci_low", lo);
        cli_json_num(&j, "power_ci_high", hi);
        cli_json_num(&j, "z_mean", r.z_mean);
        cli_json_num(&j, "detectable_80", r.detectable);
        cli_estimate e = {0};
        cli_est_set(&e, CLI_E_TRUTH, spec->strength);
        cli_est_set(&e, CLI_E_MEAN, r.est_mean);
        cli_est_set(&e, CLI_E_SD, r.est_sd);
        cli_est_set(&e, CLI_E_MEAN_SE, r.se_mean);
        cli_json_object(&j, "coefficients");
        cli_json_estimate(&j, info->name, &e);
        cli_json_close(&j);
        const double fits[2][3] = {{r.c_pa_base_mean, r.c_d0_base_mean, r.mse_base_mean},
                                   {r.c_pa_full_mean, r.c_d0_full_mean, r.mse_full_mean}};
        for (int k = 0; k < 2; k++) { /* the means over the replicas */
            cli_json_object(&j, k ? "with_effect" : "base");
            cli_json_object(&j, "coefficients");
            for (int c = 0; c < 2; c++) {
                cli_estimate m = {0};
                cli_est_set(&m, CLI_E_MEAN, fits[k][c]);
                cli_json_estimate(&j, cli_coef_name[c], &m);
            }
            cli_json_close(&j);
            cli_json_num(&j, "mean_MSE_mN2", fits[k][2]);
            cli_json_close(&j);
        }
        cli_json_end(&j);
        return CLI_OK;
    }
    printf("bemfit power: %s = %g %s hidden in %d data sets of %ld wingbeats (%d sequences, %d "
           "insects; seeds %llu..%llu)\n",
           info->name, spec->strength, strcmp(info->strength_unit, "1") ? info->strength_unit : "",
           r.reps, p.n_wingbeats, p.n_sequences, p.n_insects, (unsigned long long)p.seed,
           (unsigned long long)(p.seed + (uint64_t)r.reps - 1));
    printf("  detected when |estimate / clustered s.e.| > %.3f (two-sided alpha %g)\n",
           r.z_crit, spec->alpha);
    printf("  %-26s %.3f  (%d of %d; 95 %% interval %.2f..%.2f)\n", "power", r.power, r.detected,
           r.reps, lo, hi);
    printf("  %-26s %.4g +/- %.3g (sd over data sets); mean s.e. %.3g; mean z %.2f\n",
           "fitted strength", r.est_mean, r.est_sd, r.se_mean, r.z_mean);
    printf("  %-26s %.4g  (= (%.3f + 0.842) x mean s.e.)\n", "detectable at 80 % power",
           r.detectable, r.z_crit);
    printf("  %-26s C_Pa %.4f, C_D0 %.4f, MSE %.6f mN^2   (truth %.4g, %.4g)\n",
           "two-coefficient fit", r.c_pa_base_mean, r.c_d0_base_mean, r.mse_base_mean, p.c_pa,
           p.c_d0);
    printf("  %-26s C_Pa %.4f, C_D0 %.4f, MSE %.6f mN^2   (%.3f %% lower)\n",
           "with the effect's column", r.c_pa_full_mean, r.c_d0_full_mean, r.mse_full_mean,
           100.0 * (r.mse_base_mean - r.mse_full_mean) / r.mse_base_mean);
    return CLI_OK;
}
