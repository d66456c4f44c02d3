/* bemfit simulate: synthetic free-flight data with a known truth (simulate.h). */
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "bemfit/core/error.h"
#include "bemfit/engine/effects.h"
#include "bemfit/kin/wing.h"
#include "bemfit/sim/simulate.h"
#include "commands.h"
#include "groups.h"
#include "progress.h"
#include "sim_opts.h"

static const char usage[] =
    "Usage: bemfit simulate [OPTIONS]\n"
    "\n"
    "Generate a synthetic free-flight data set that looks like the Eristalis data of\n"
    "Walker & Taylor (2021) and carries a known truth: insects fly sequences of\n"
    "wingbeats around the standard hovering wingbeat under a simple flight controller,\n"
    "and the body moves under the force of the truth model\n"
    "  C_Pa Sigma_Pa + C_D0 Sigma_D0 + Sigma_A + sum of strength x hidden effect\n"
    "plus noise, so the measured force m (mean acceleration - g) is carried by the\n"
    "body-position harmonics as in real data. Writes the wingbeat table (FORMAT.md).\n"
    "docs/simulate.md describes the generator; docs/effects.md the hidden effects.\n"
    "\n"
    "The wingbeat table goes to --output, gzip when FILE ends in .gz. The blade-element\n"
    "options set the truth engine: --chord is the true quasi-steady reference point;\n"
    "--threads changes the speed, never the data.\n";

typedef struct {
    const char *truth;
    int stats;
    const char *frames;
    double fps, frame_noise;
    const char *steps;
    bem_sim_steps_opts so;
} simulate_own;

static void own_init(void *grp)
{
    simulate_own *o = grp;
    memset(o, 0, sizeof *o);
    o->fps = BEM_SIM_FPS;
    bem_sim_steps_default(&o->so);
}

static const cli_option simulate_table[] = {
    {"--truth", 0, "FILE", "JSON with every parameter and, per wingbeat, the true noise-free\n"
     "force, the noise and each hidden effect's force", CLI_TEXT,
     .off = offsetof(simulate_own, truth), .file = CLI_FILE_OUT_EXTRA},
    {"--stats", 0, NULL, "realism statistics and the base-model fit (standard output, or\n"
     "standard error when the table goes to standard output)", CLI_FLAG,
     .off = offsetof(simulate_own, stats)},
    {"--frames", 0, "FILE", "also the per-frame kinematics behind the table (the input of\n"
     "'bemfit harmonics'), sampled from each wingbeat's harmonics; gzip when FILE ends in .gz",
     CLI_TEXT, .off = offsetof(simulate_own, frames), .file = CLI_FILE_OUT_EXTRA},
    {"--fps", 0, "F", "frame rate of --frames, frames per second", CLI_REAL,
     .off = offsetof(simulate_own, fps), .lo = 0, .hi = 1e7, .open = CLI_OPEN_LO,
     .expect = "a frame rate > 0"},
    {"--frame-noise", 0, "SD", "tracking noise of --frames: normal, s.d. SD deg on every angle\n"
     "of every frame (positions exact)", CLI_REAL,
     .off = offsetof(simulate_own, frame_noise), .lo = 0, .hi = 90,
     .expect = "a noise s.d. in [0, 90] deg"},
    {"--time-resolved", 0, "FILE", "also write every wingbeat's per-step force history as a step\n"
     "table (docs/time-resolved.md): the truth with its hidden effects at each step, plus\n"
     "AR(1) noise along the steps; gzip when FILE ends in .gz", CLI_TEXT,
     .off = offsetof(simulate_own, steps), .file = CLI_FILE_OUT_EXTRA},
    {"--step-noise", 0, "SD", "sd of the per-step noise, mN per lab axis", CLI_REAL,
     .off = offsetof(simulate_own, so.noise_sd), .lo = 0, .hi = 1e3, .open = CLI_OPEN_HI,
     .expect = "an sd in [0, 1000) mN"},
    {"--step-ar", 0, "PHI", "AR(1) coefficient of that noise from one step to the next",
     CLI_REAL, .off = offsetof(simulate_own, so.ar), .lo = 0, .hi = 1, .open = CLI_OPEN_HI,
     .expect = "a number in [0, 1)"},
    {"--step-moments", 0, NULL, "add the moments about the body origin to the step table\n"
     "(Mx_uNm, My_uNm, Mz_uNm, body axes), noise-free unless --step-moment-noise", CLI_FLAG,
     .off = offsetof(simulate_own, so.moments)},
    {"--step-moment-noise", 0, "SD", "sd of their per-step AR(1) noise (the coefficient of\n"
     "--step-ar), uN m per body axis", CLI_REAL,
     .off = offsetof(simulate_own, so.moment_noise_sd), .lo = 0, .hi = 1e6, .open = CLI_OPEN_HI,
     .expect = "an sd in [0, 1e6) uN m"},
};
static const cli_group simulate_group = CLI_OWN_GROUP(simulate_table, simulate_own, own_init);
static const cli_use uses[] = {{&simulate_group, NULL},
                               {&cli_output_group, "--json --svg"},
                               SIM_USES};
const cli_command cmd_simulate_command = {
    "simulate", cmd_simulate, "synthetic free-flight data with a known truth and hidden effects",
    usage, CLI_USES(uses), 0, NULL, NULL};

/* ---- the table ---- */

static bem_status produce_table(const void *ctx, bem_write_fn write, void *write_ctx,
                                bem_error *err)
{
    return bem_sim_write_table(
        ctx, "bemfit simulate: synthetic data, not measured; the truth is in the --truth file",
        write, write_ctx, err);
}

typedef struct {
    const bem_sim_data *d;
    double fps, noise;
} frames_job;

static bem_status produce_frames(const void *ctx, bem_write_fn write, void *write_ctx,
                                 bem_error *err)
{
    const frames_job *j = ctx;
    return bem_sim_write_frames(j->d, j->fps, j->noise, write, write_ctx, err);
}

typedef struct {
    const bem_sim_data *d;
    const bem_wing_shape *shape;
    const bem_sim_steps_opts *so;
} steps_job;

static bem_status produce_steps(const void *ctx, bem_write_fn write, void *write_ctx,
                                bem_error *err)
{
    const steps_job *j = ctx;
    return bem_sim_write_steps(j->d, j->shape, j->so, write, write_ctx, err);
}

/* ---- the truth file ---- */

static void json_vec(cli_json *j, const char *key, const double v[3])
{
    cli_json_array(j, key);
    for (int i = 0; i < 3; i++) cli_json_num(j, NULL, v[i]);
    cli_json_close(j);
}

/* The true C_Pa and C_D0 as estimate objects (docs/json.md). */
static void json_truths(cli_json *j, double c_pa, double c_d0)
{
    cli_json_object(j, "coefficients");
    for (int c = 0; c < 2; c++) {
        cli_estimate e = {0};
        cli_est_set(&e, CLI_E_TRUTH, c ? c_d0 : c_pa);
        cli_json_estimate(j, cli_coef_name[c], &e);
    }
    cli_json_close(j);
}

static void write_truth(FILE *fp, const bem_sim_data *d, const char *wing)
{
    const bem_sim_params *p = &d->params;
    cli_json j;
    cli_json_begin(&j, fp);
    cli_json_str(&j, "generator", "bemfit simulate " BEMFIT_VERSION);
    cli_json_int(&j, "seed", (long)p->seed);
    cli_json_int(&j, "N_insects", p->n_insects);
    cli_json_int(&j, "N_sequences", p->n_sequences);
    cli_json_int(&j, "N_wingbeats", p->n_wingbeats);
    json_truths(&j, p->c_pa, p->c_d0);
    cli_json_object(&j, "truth_engine");
    cli_json_engine_options(&j, &p->opt);
    cli_json_str(&j, "wing", wing ? wing : "built-in Eristalis shape");
    cli_json_close(&j);
    cli_json_array(&j, "effects");
    for (int q = 0; q < p->n_effects; q++) {
        const bem_effect_info *info = bem_effect_info_of(p->effect[q]);
        cli_json_object(&j, NULL);
        cli_json_str(&j, "name", info->name);
        cli_json_num(&j, "strength", p->strength[q]);
        cli_json_str(&j, "unit", info->strength_unit);
        cli_json_str(&j, "regressor", info->summary);
        cli_json_close(&j);
    }
    cli_json_close(&j);
    cli_axes ax = {0};
    for (int a = 0; a < 3; a++) cli_axes_set(&ax, a, CLI_A_SD_MN, p->noise_sd[a]);
    cli_json_body_axes(&j, &ax);
    cli_json_num(&j, "noise_ar", p->noise_ar);
    cli_json_num(&j, "noise_seq_sd", p->noise_seq_sd);
    cli_json_num(&j, "coef_seq_sd", p->coef_seq_sd);
    cli_json_num(&j, "twist_add_deg", p->twist_add);
    cli_json_num(&j, "twist_sd_deg", p->twist_sd);
    cli_json_num(&j, "twist_jitter_deg", p->twist_jitter);
    cli_json_num(&j, "kin_noise_deg", p->kin_noise);
    cli_json_num(&j, "rho_kgm3", p->rho);
    cli_json_num(&j, "max_mismatch_mN", d->max_mismatch);
    cli_json_array(&j, "insect_table");
    for (int i = 0; i < d->n_insects; i++) {
        const bem_sim_insect *in = &d->insect[i];
        char id[32];
        bem_sim_insect_id(d, i, id, sizeof id);
        cli_json_object(&j, NULL);
        cli_json_str(&j, "insect", id);
        cli_json_num(&j, "mass_mg", in->mass_mg);
        cli_json_num(&j, "wing_length_mm", in->length_mm);
        cli_json_num(&j, "frequency_hz", in->freq);
        /* peak-to-peak, as amplitude_deg (phi is mean - A cos 2 pi s) */
        cli_json_num(&j, "hover_amplitude_deg", 2.0 * in->amp_hover);
        cli_json_num(&j, "hover_pitch_deg", in->pitch_hover);
        json_truths(&j, in->c_pa, in->c_d0);
        cli_json_int(&j, "N_sequences", in->n_sequences);
        cli_json_close(&j);
    }
    cli_json_close(&j);
    cli_json_array(&j, "wingbeat_table");
    for (size_t i = 0; i < d->n; i++) {
        const bem_sim_wingbeat *w = &d->wb[i];
        char id[64];
        cli_json_object(&j, NULL);
        bem_sim_sequence_id(d, w->sequence, id, sizeof id);
        cli_json_str(&j, "sequence", id);
        cli_json_int(&j, "wingbeat", w->wingbeat);
        cli_json_str(&j, "mode", bem_sim_mode_name(w->mode));
        cli_json_num(&j, "amplitude_deg", w->amplitude);
        json_vec(&j, "F_true_mN", w->f_true);
        json_vec(&j, "F_meas_mN", w->f_meas);
        json_vec(&j, "noise_mN", w->noise);
        json_vec(&j, "noise_body_mN", w->noise_body);
        if (p->n_effects) {
            cli_json_object(&j, "effect_force_mN");
            for (int q = 0; q < p->n_effects; q++)
                json_vec(&j, bem_effect_info_of(p->effect[q])->name, w->effect_force[q]);
            cli_json_close(&j);
        }
        cli_json_close(&j);
    }
    cli_json_close(&j);
    cli_json_end(&j);
}

/* ---- statistics ---- */

static void print_summary_line(FILE *out, const char *label, const bem_sim_summary *s,
                               const char *unit, const char *target)
{
    fprintf(out, "  %-18s %8.3f +/- %-7.3f (%.4g..%.4g) %-6s %s\n", label, s->mean, s->sd, s->min,
            s->max, unit, target);
}

static void print_stats(FILE *out, const bem_sim_data *d, const bem_sim_stats *s)
{
    static const char *const ax[3] = {"x_b", "y_b", "z_b"};
    static const char *const target_f[3] = {"paper 0.97 +/- 0.43", "paper 0.00 +/- 0.11",
                                            "paper -1.11 +/- 0.40"};
    static const double paper_r2[3] = {82.5, 18.0, 79.0};
    const bem_sim_params *p = &d->params;
    fprintf(out, "bemfit simulate: realism statistics (seed %llu)\n", (unsigned long long)p->seed);
    fprintf(out, "  %-18s %d insects, %d sequences, %zu wingbeats\n", "structure", s->n_insects,
            s->n_sequences, s->n_wingbeats);
    fprintf(out, "  %-18s %8.1f +/- %-7.1f (%g..%g, median %g)\n", "sequence length",
            s->seq_length.mean, s->seq_length.sd, s->seq_length.min, s->seq_length.max,
            s->seq_length_median);
    print_summary_line(out, "mass (insects)", &s->mass_mg, "mg", "target ~100-175, mean ~145");
    print_summary_line(out, "wing length", &s->length_mm, "mm", "target ~9.5-12.5");
    print_summary_line(out, "frequency", &s->freq_hz, "Hz", "paper 188 +/- 14");
    fprintf(out, "  %-18s %5.1f %% of the frequency variance between insects (target: most)\n",
            "", 100.0 * s->freq_between_share);
    print_summary_line(out, "stroke amplitude", &s->amplitude_deg, "deg", "peak-to-peak");
    fprintf(out, "  %-18s %5.1f %% of the amplitude variance between insects\n", "",
            100.0 * s->amplitude_between_share);
    print_summary_line(out, "body pitch", &s->pitch_deg, "deg", "target ~30-60");
    print_summary_line(out, "body roll", &s->roll_deg, "deg", "target within ~+/-25");
    fprintf(out, "  %-18s %8.1f deg = 95th percentile of |roll|\n", "", s->roll_abs_p95);
    print_summary_line(out, "speed", &s->speed_ms, "m/s", "target up to ~1.5");
    print_summary_line(out, "climb rate", &s->climb_ms, "m/s", "");
    print_summary_line(out, "tip sep. (down)", &s->tip_sep[0], "chords", "at the downstroke start");
    print_summary_line(out, "tip sep. (up)", &s->tip_sep[1], "chords", "at the upstroke start");
    fprintf(out, "  %-18s", "flight modes");
    for (int m = 0; m < BEM_SIM_NMODES; m++)
        fprintf(out, " %s %.0f %%", bem_sim_mode_name((bem_sim_mode)m), 100.0 * s->mode_share[m]);
    fputc('\n', out);
    for (int k = 0; k < 3; k++) {
        char label[32];
        snprintf(label, sizeof label, "force %s", ax[k]);
        print_summary_line(out, label, &s->force_body[k], "mN", target_f[k]);
    }
    fprintf(out, "  %-18s %.4f, %.4f, %.4f mN (x_b, y_b, z_b; asked %.4g, %.4g, %.4g)\n",
            "noise sd realised", s->noise_realised[0], s->noise_realised[1], s->noise_realised[2],
            p->noise_sd[0], p->noise_sd[1], p->noise_sd[2]);
    const bem_fit *f = &s->fit;
    fprintf(out, "  base-model fit (100 steps, 20 elements, chord 0.75; s.e. clustered by sequence):\n");
    fprintf(out, "  %-18s %.5f +/- %.5f   (truth %.4g)\n", "C_Pa", f->c_pa, f->se_cluster[0],
            p->c_pa);
    if (f->c_d0_constrained)
        fprintf(out, "  %-18s 0 (held at its bound)   (truth %.4g)\n", "C_D0", p->c_d0);
    else
        fprintf(out, "  %-18s %.5f +/- %.5f   (truth %.4g)\n", "C_D0", f->c_d0,
                f->se_cluster[1], p->c_d0);
    fprintf(out, "  %-18s %.5f mN^2   (paper 0.0265)\n", "MSE", f->mse);
    for (int k = 0; k < 3; k++)
        fprintf(out, "  R^2 %-14s %5.1f %%, slope %.3f   (paper %.1f %%)\n", ax[k],
                100.0 * f->axis[k].r2, f->axis[k].slope, paper_r2[k]);
    fprintf(out, "  %-18s %.2f engine evaluations per wingbeat (at most %d), largest mismatch "
                 "%.2g mN\n",
            "self-consistency", s->mean_evaluations, s->max_evaluations, d->max_mismatch);
}

/* ---- the command ---- */

static double seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int write_outputs(const char *cmd, const char *output, const simulate_own *own,
                         const bem_sim_data *d, const char *wing, const bem_wing_shape *shape)
{
    const char *truth = own->truth;
    if (own->steps) {
        const steps_job j = {d, shape, &own->so};
        if (!cli_write_produced(cmd, own->steps, produce_steps, &j)) return 0;
    }
    if (own->frames) {
        const frames_job j = {d, own->fps, own->frame_noise};
        if (!cli_write_produced(cmd, own->frames, produce_frames, &j)) return 0;
    }
    if (truth) {
        cli_out o;
        if (!cli_out_open(cmd, truth, &o)) return 0;
        write_truth(o.fp, d, wing);
        if (!cli_out_close(cmd, &o, 1)) return 0;
    }
    return cli_write_produced(cmd, output, produce_table, d);
}

int cmd_simulate(char *cmd, cli_opts *o, void *arg)
{
    simulate_own *own = arg;
    const char *output = o->out.output;
    const int stats = own->stats, quiet = o->p.quiet;
    bem_sim_params p;
    if (!sim_opts_params(cmd, &o->sim, &o->mo, &p)) return CLI_USAGE;
    bem_wing_shape shape;
    if (!cli_wing_shape(cmd, &o->mo, &shape)) return CLI_DATA;
    bem_error err = {0};
    bem_sim_data d;
    const double t0 = seconds();
    cli_progress pr;
    cli_progress_init(&pr, cmd, quiet);
    cli_progress_begin(&pr, "simulating", (size_t)p.n_wingbeats);
    bem_status st = bem_simulate(&p, &shape, cli_progress_cb, &pr, &d, &err);
    cli_progress_done(&pr);
    if (st != BEM_OK) {
        bem_wing_shape_free(&shape);
        return cli_fail(cmd, &err);
    }
    const double t1 = seconds();
    int rc = CLI_DATA;
    if (!write_outputs(cmd, output, own, &d, o->mo.wing, &shape)) goto done;
    if (!quiet)
        cli_msg(cmd, "%zu wingbeats, %d sequences, %d insects: generated in %.2f s, written in "
                     "%.2f s (%d threads)",
                d.n, d.n_sequences, d.n_insects, t1 - t0, seconds() - t1, p.threads);
    if (stats) {
        bem_sim_stats s;
        if (bem_sim_stats_compute(&d, &shape, &s, &err) != BEM_OK) {
            cli_fail(cmd, &err);
            goto done;
        }
        print_stats(strcmp(output, "-") == 0 ? stderr : stdout, &d, &s);
    }
    rc = CLI_OK;
done:
    bem_sim_data_free(&d);
    bem_wing_shape_free(&shape);
    return rc;
}
