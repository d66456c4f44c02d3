/*
 * The simulator (simulate.h, docs/simulate.md): the truth it writes is the
 * truth the fit sees, it is reproducible on any thread count, the default
 * data look like the paper's, and every hidden effect moves the
 * two-coefficient fit the way its physics says.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/engine/effects.h"
#include "bemfit/io/shipped.h"
#include "bemfit/io/table.h"
#include "bemfit/kin/harmonic.h"
#include "bemfit/kin/wing.h"
#include "bemfit/kin/wingbeat.h"
#include "bemfit/sim/simulate.h"
#include "check.h"
#include "sim_size.h"

static bem_wing_shape shape;

static void small(bem_sim_params *p, uint64_t seed, long n, int noisy)
{
    const int n_seq = (int)(n / 30);
    sim_params_sized(p, seed, n_seq / 8 > 0 ? n_seq / 8 : 1, n_seq, n);
    if (!noisy) p->noise_sd[0] = p->noise_sd[1] = p->noise_sd[2] = 0.0;
}

static int simulate(const bem_sim_params *p, bem_sim_data *d)
{
    bem_error err = {0};
    const bem_status st = bem_simulate(p, &shape, NULL, NULL, d, &err);
    CHECK(st == BEM_OK, "simulate: %s", err.msg);
    return st == BEM_OK;
}

static int fit(const bem_sim_data *d, bem_sim_stats *s)
{
    bem_error err = {0};
    const bem_status st = bem_sim_stats_compute(d, &shape, s, &err);
    CHECK(st == BEM_OK, "stats: %s", err.msg);
    return st == BEM_OK;
}

/* The generator's hovering wingbeat is data/hover.csv, at the default orders. */
static void test_hover_template(void)
{
    double coef[BEM_SIM_NCOEF];
    bem_wingbeat mine;
    bem_sim_hover_wingbeat(&mine, coef);
    bem_error err = {0};
    const char *text = bem_hover_csv();
    bem_input *in = bem_input_open_mem("hover.csv", text, strlen(text), NULL, NULL, &err);
    bem_row row;
    int got = 0;
    CHECK(in && bem_input_next(in, &row, &got, &err) == BEM_OK && got, "hover.csv: %s", err.msg);
    if (!got) return;
    const bem_wingbeat *h = &row.wb;
    CHECK(mine.period == h->period, "period %.17g vs %.17g", mine.period, h->period);
    CHECK_CLOSE(mine.mass, h->mass, 1e-15, 0, "mass");
    CHECK(mine.length == h->length && mine.rho == h->rho, "length, rho");
    for (int i = 0; i < 3; i++) CHECK_CLOSE(mine.hinge[i], h->hinge[i], 1e-15, 0, "hinge");
    int off = 0;
    for (int v = 0; v < BEM_NVAR; v++) {
        const int K = bem_var_default_order((bem_var)v);
        CHECK(mine.q[v].order == K && mine.q[v].coef == coef + off, "layout of %s",
              bem_var_name((bem_var)v));
        off += bem_series_ncoef(K);
        for (int j = 0; j < bem_series_ncoef(K); j++) {
            const double want = j < bem_series_ncoef(h->q[v].order) ? h->q[v].coef[j] : 0.0;
            CHECK_CLOSE(mine.q[v].coef[j], want, 0, 1e-12, bem_var_name((bem_var)v));
        }
    }
    CHECK(off == BEM_SIM_NCOEF, "%d coefficients", off);
    bem_input_close(in);
}

/* Noise-free: the truth reproduces F_meas to round-off, the fit recovers
 * the coefficients, and the body moves continuously. Also with an effect. */
static void test_noise_free(void)
{
    for (int with_effect = 0; with_effect < 2; with_effect++) {
        bem_sim_params p;
        small(&p, 3, 900, 0);
        if (with_effect) {
            p.n_effects = 1;
            p.effect[0] = BEM_EFFECT_LEV;
            p.strength[0] = 1.0;
        }
        bem_sim_data d;
        if (!simulate(&p, &d)) return;
        double worst = 0.0, jump = 0.0;
        for (size_t i = 0; i < d.n; i++) {
            const bem_sim_wingbeat *w = &d.wb[i];
            for (int k = 0; k < 3; k++) worst = fmax(worst, fabs(w->f_meas[k] - w->f_true[k]));
            if (i + 1 < d.n && d.wb[i + 1].sequence == w->sequence) {
                const bem_wingbeat *a = &w->wb, *b = &d.wb[i + 1].wb;
                for (int v = BEM_VAR_X; v <= BEM_VAR_ROLL; v++) {
                    const double *c = a->q[v].coef, *e = b->q[v].coef;
                    const double scale = v <= BEM_VAR_Z ? 1.0 : 180.0;
                    jump = fmax(jump, fabs(c[0] + c[3] + c[4] - e[0]) / scale);
                    jump = fmax(jump, fabs((c[3] + 2 * c[4]) / a->period - e[3] / b->period) /
                                          (scale * 1e3));
                }
            }
        }
        CHECK(worst < 1e-12, "truth differs from F_meas by %.3g mN", worst);
        CHECK(d.max_mismatch < 1e-12, "mismatch %.3g", d.max_mismatch);
        CHECK(jump < 1e-12, "position, velocity or attitude jumps by %.3g between wingbeats", jump);
        if (!with_effect) {
            bem_sim_stats s;
            if (fit(&d, &s)) {
                CHECK_CLOSE(s.fit.c_pa, 2.70, 0, 1e-8, "C_Pa recovered");
                CHECK_CLOSE(s.fit.c_d0, 0.15, 0, 1e-8, "C_D0 recovered");
                CHECK(s.fit.mse < 1e-20, "MSE %.3g", s.fit.mse);
            }
        }
        bem_sim_data_free(&d);
    }
}

/* Same parameters, same data, on one thread or two; another seed differs. */
static void test_determinism(void)
{
    bem_sim_params p;
    small(&p, 5, 900, 1);
    p.noise_ar = 0.3;
    p.kin_noise = 0.2;
    bem_sim_data a, b, c;
    p.threads = 1;
    if (!simulate(&p, &a)) return;
    p.threads = 2;
    if (!simulate(&p, &b)) return;
    p.seed = 6;
    if (!simulate(&p, &c)) return;
    const size_t bytes = a.n * BEM_SIM_NCOEF * sizeof *a.coef;
    CHECK(!memcmp(a.coef, b.coef, bytes), "one thread and two give different tables");
    int same_truth = 1;
    for (size_t i = 0; i < a.n; i++)
        same_truth &= !memcmp(a.wb[i].f_true, b.wb[i].f_true, sizeof a.wb[i].f_true) &&
                      !memcmp(a.wb[i].noise, b.wb[i].noise, sizeof a.wb[i].noise);
    CHECK(same_truth, "one thread and two give different truths");
    CHECK(memcmp(a.coef, c.coef, bytes) != 0, "seeds 5 and 6 give the same table");
    bem_sim_data_free(&a);
    bem_sim_data_free(&b);
    bem_sim_data_free(&c);
}

/* Default noise: C_Pa (and C_D0) within 3 clustered s.e. of the truth. */
static void test_recovery(void)
{
    for (uint64_t seed = 11; seed < 14; seed++) {
        bem_sim_params p;
        small(&p, seed, 3000, 1);
        bem_sim_data d;
        bem_sim_stats s;
        if (!simulate(&p, &d)) return;
        if (fit(&d, &s)) {
            const double z = (s.fit.c_pa - 2.70) / s.fit.se_cluster[0];
            CHECK(fabs(z) < 3.0, "seed %llu: C_Pa %.4f is %.2f s.e. from 2.70",
                  (unsigned long long)seed, s.fit.c_pa, z);
            if (!s.fit.c_d0_constrained) {
                const double z0 = (s.fit.c_d0 - 0.15) / s.fit.se_cluster[1];
                CHECK(fabs(z0) < 3.0, "seed %llu: C_D0 %.4f is %.2f s.e. from 0.15",
                      (unsigned long long)seed, s.fit.c_d0, z0);
            }
        }
        bem_sim_data_free(&d);
    }
}

#define IN(x, lo, hi, what)                                                              \
    CHECK((x) >= (lo) && (x) <= (hi), "%s = %.4g outside [%g, %g]", what, (double)(x), \
          (double)(lo), (double)(hi))

/* The realism statistics of a default set (the paper's proportions, a
 * little under half its size) fall in the documented ranges. */
static void test_realism(void)
{
    bem_sim_params p;
    sim_params_sized(&p, BEM_SIM_SEED, BEM_SIM_INSECTS, 386, 12000);

    bem_sim_data d;
    bem_sim_stats s;
    if (!simulate(&p, &d)) return;
    if (!fit(&d, &s)) return;
    IN(s.seq_length.min, 2, 10, "shortest sequence");
    IN(s.seq_length.max, 80, 400, "longest sequence");
    IN(s.mass_mg.mean, 135, 155, "mean mass");
    IN(s.mass_mg.min, 100, 175, "lightest");
    IN(s.mass_mg.max, 100, 175, "heaviest");
    IN(s.length_mm.min, 9.5, 12.5, "shortest wing");
    IN(s.length_mm.max, 9.5, 12.5, "longest wing");
    IN(s.freq_hz.mean, 180, 196, "mean frequency");
    IN(s.freq_hz.sd, 10, 18, "frequency sd");
    IN(s.freq_between_share, 0.6, 1.0, "between-insect share of the frequency variance");
    IN(s.amplitude_deg.mean, 72, 100, "mean stroke amplitude (peak to peak)");
    IN(s.pitch_deg.mean, 38, 50, "mean pitch");
    IN(s.pitch_deg.min, 28, 45, "lowest pitch");
    IN(s.pitch_deg.max, 45, 62, "highest pitch");
    IN(s.roll_abs_p95, 5, 25, "95th percentile of |roll|");
    IN(fmax(-s.roll_deg.min, s.roll_deg.max), 10, 26, "largest |roll|");
    IN(s.speed_ms.mean, 0.2, 0.7, "mean speed");
    IN(s.speed_ms.max, 1.2, 1.6, "top speed");
    IN(s.climb_ms.mean, -0.1, 0.1, "mean climb rate");
    IN(s.force_body[0].mean, 0.80, 1.10, "x_b force mean");
    IN(s.force_body[0].sd, 0.33, 0.52, "x_b force sd");
    IN(s.force_body[1].mean, -0.03, 0.03, "y_b force mean");
    IN(s.force_body[1].sd, 0.09, 0.14, "y_b force sd");
    IN(s.force_body[2].mean, -1.25, -0.95, "z_b force mean");
    IN(s.force_body[2].sd, 0.30, 0.50, "z_b force sd");
    IN(s.fit.mse, 0.023, 0.030, "MSE");
    IN(s.fit.axis[0].r2, 0.70, 0.90, "R^2 x_b");
    IN(s.fit.axis[1].r2, 0.03, 0.35, "R^2 y_b");
    IN(s.fit.axis[2].r2, 0.68, 0.88, "R^2 z_b");
    for (int k = 0; k < 3; k++)
        CHECK_CLOSE(s.noise_realised[k], p.noise_sd[k], 0.05, 0, "realised noise sd");
    IN(s.mean_evaluations, 1, 6, "evaluations per wingbeat");
    bem_sim_data_free(&d);
}

/* Each hidden effect, noise-free, moves the two-coefficient fit as its
 * physics says, starting from an exact fit (MSE ~ 0). */
static void test_effects(void)
{
    static const struct {
        bem_effect_id id;
        double strength;
    } cases[] = {{BEM_EFFECT_LEV, 1.0},      {BEM_EFFECT_WAGNER, 0.5},
                 {BEM_EFFECT_ROTATIONAL, 1.0}, {BEM_EFFECT_CLAPFLING, 5.0},
                 {BEM_EFFECT_BODYDRAG, 1.0},   {BEM_EFFECT_AMSCALE, 0.2},
                 {BEM_EFFECT_AMSCALE, 0.0}};
    bem_sim_params p;
    small(&p, 21, 1500, 0);
    bem_sim_data base;
    if (!simulate(&p, &base)) return;
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        bem_sim_params q = p;
        q.n_effects = 1;
        q.effect[0] = cases[c].id;
        q.strength[0] = cases[c].strength;
        bem_sim_data d;
        bem_sim_stats s;
        if (!simulate(&q, &d)) return;
        if (!fit(&d, &s)) return;
        const double cpa = s.fit.c_pa, cd0 = s.fit.c_d0, mse = s.fit.mse;
        switch (cases[c].id) {
        case BEM_EFFECT_LEV: /* extra normal force ~ sin^2 cos: read as more pressure */
            CHECK(cpa > 2.9 && mse > 1e-6, "lev: C_Pa %.4f, MSE %.3g", cpa, mse);
            break;
        case BEM_EFFECT_WAGNER: /* circulation lost after each reversal */
            CHECK(cpa < 2.55 && mse > 1e-6, "wagner: C_Pa %.4f, MSE %.3g", cpa, mse);
            break;
        case BEM_EFFECT_ROTATIONAL: /* like a reference point further aft */
            CHECK(cpa > 2.75 && mse > 1e-4, "rotational: C_Pa %.4f, MSE %.3g", cpa, mse);
            break;
        case BEM_EFFECT_CLAPFLING: /* extra lift early in the downstroke */
            CHECK(cpa > 2.72 && mse > 1e-4, "clapfling: C_Pa %.4f, MSE %.3g", cpa, mse);
            break;
        case BEM_EFFECT_BODYDRAG: /* a drag on the moving body: read as C_D0 (ivqd 0.45,
                                   * least squares above 0.5; truth 0.15) */
            CHECK(cd0 > 0.35 && mse > 1e-3, "bodydrag: C_D0 %.4f, MSE %.3g", cd0, mse);
            break;
        default:
            if (cases[c].strength > 0.0) { /* more added mass, read as pressure force */
                CHECK(cpa > 2.75 && mse > 1e-5, "amscale: C_Pa %.4f, MSE %.3g", cpa, mse);
            } else { /* scale 1 changes nothing */
                CHECK(!memcmp(d.coef, base.coef, d.n * BEM_SIM_NCOEF * sizeof *d.coef),
                      "amscale 0 changes the data");
                CHECK(mse < 1e-20, "amscale 0: MSE %.3g", mse);
            }
        }
        bem_sim_data_free(&d);
    }
    bem_sim_data_free(&base);
}

/* Kinematic noise changes the written wing angles only; AR noise is
 * correlated within sequences as asked. */
static void test_noise_options(void)
{
    bem_sim_params p;
    small(&p, 31, 3000, 1);
    p.noise_ar = 0.6;
    bem_sim_data a, b;
    if (!simulate(&p, &a)) return;
    p.kin_noise = 0.5;
    if (!simulate(&p, &b)) return;
    int truth_same = 1, body_same = 1, wings_differ = 0;
    for (size_t i = 0; i < a.n; i++) {
        truth_same &= !memcmp(a.wb[i].f_true, b.wb[i].f_true, sizeof a.wb[i].f_true);
        for (int v = 0; v < BEM_NVAR; v++) {
            const int eq = !memcmp(a.wb[i].wb.q[v].coef, b.wb[i].wb.q[v].coef,
                                   (size_t)bem_series_ncoef(a.wb[i].wb.q[v].order) * sizeof(double));
            if (v <= BEM_VAR_ROLL) body_same &= eq;
            else wings_differ |= !eq;
        }
    }
    CHECK(truth_same && body_same && wings_differ,
          "kin-noise: truth same %d, body same %d, wings differ %d", truth_same, body_same,
          wings_differ);
    /* Lag-1 autocorrelation of the drawn body-axis noise within sequences. */
    double sxy = 0.0, sxx = 0.0;
    for (size_t i = 0; i + 1 < a.n; i++)
        if (a.wb[i + 1].sequence == a.wb[i].sequence)
            for (int k = 0; k < 3; k += 2) {
                sxy += a.wb[i].noise_body[k] * a.wb[i + 1].noise_body[k];
                sxx += a.wb[i].noise_body[k] * a.wb[i].noise_body[k];
            }
    IN(sxy / sxx, 0.5, 0.7, "lag-1 autocorrelation of the noise at --noise-ar 0.6");
    bem_sim_data_free(&a);
    bem_sim_data_free(&b);

    bem_error err = {0};
    small(&p, 1, 100, 1);
    p.n_sequences = 60;
    CHECK(bem_sim_params_check(&p, &err) == BEM_ERR_RANGE, "fewer than 2 wingbeats a sequence");
}

int main(void)
{
    bem_error err = {0};
    if (bem_wing_shape_default(&shape, &err) != BEM_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    test_hover_template();
    test_noise_free();
    test_determinism();
    test_recovery();
    test_realism();
    test_effects();
    test_noise_options();
    bem_wing_shape_free(&shape);
    return check_summary("test_simulate");
}
