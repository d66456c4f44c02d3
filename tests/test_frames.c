/*
 * Issue 14: tracked frames to harmonics. The projection recovers known
 * coefficients exactly and measures its residuals; segmentation finds the
 * stroke reversals of a wingbeat whose reversals are known in closed form;
 * unwrapping; the frame reader's located errors and warnings; and the
 * simulator's frames turned back into its own table (known boundaries) to
 * rounding.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/harmonics.h"
#include "bemfit/core/constants.h"
#include "bemfit/core/rng.h"
#include "bemfit/io/frames.h"
#include "bemfit/kin/harmonic.h"
#include "bemfit/kin/project.h"
#include "bemfit/kin/segment.h"
#include "bemfit/io/shipped.h"
#include "bemfit/kin/wing.h"
#include "bemfit/sim/simulate.h"
#include "check.h"
#include "membuf.h"
#include "sim_size.h"

static void test_project(void)
{
    bem_rng r;
    bem_rng_seed(&r, 14);
    bem_projector *p = bem_projector_new(40, 6, 6);
    CHECK(p != NULL, "projector");
    for (int K = 0; K <= 6; K++)
        for (int cubic = 0; cubic <= 1; cubic++) {
            const int m = bem_series_ncoef(K);
            double truth[2][16] = {{0}}, s[40], y[80], got[32];
            for (int q = 0; q < 2; q++)
                for (int j = 0; j < (cubic ? m : m - 3); j++)
                    truth[q][j] = 40.0 * (bem_rng_uniform(&r) - 0.5);
            const int n = 20;
            for (int j = 0; j < n; j++) s[j] = (j + bem_rng_uniform(&r)) / n;
            for (int q = 0; q < 2; q++)
                for (int j = 0; j < n; j++) {
                    const bem_series sq = {K, truth[q]};
                    bem_series_eval(&sq, s[j], &y[q * n + j], NULL, NULL);
                }
            bem_projection_fit fit[2];
            bem_error err = {0};
            CHECK(bem_project(p, K, cubic, n, s, 2, y, got, fit, &err) == BEM_OK, "project K=%d: %s",
                  K, err.msg);
            double worst = 0.0;
            for (int q = 0; q < 2; q++)
                for (int j = 0; j < m; j++) worst = fmax(worst, fabs(got[q * m + j] - truth[q][j]));
            /* The cubic's conditioning (project.h, up to 1e5) costs digits. */
            CHECK(worst < (cubic ? 1e-9 : 1e-12), "K=%d cubic=%d: coefficients off by %g", K, cubic,
                  worst);
            CHECK(fit[0].rms < 1e-10 && fit[1].ss_tot > 0.0, "K=%d: rms %g of an exact series", K,
                  fit[0].rms);
            /* Too few samples for the basis is a rank error, not a guess. */
            CHECK(bem_project(p, K, cubic, (cubic ? m : m - 3) - 1, s, 1, y, got, NULL, &err) ==
                      BEM_ERR_RANK,
                  "K=%d: underdetermined projection accepted", K);
        }
    /* Residuals: y = series + d (-1)^j with d orthogonal to nothing in
     * particular; the RMS reported is the RMS of the residual the fit leaves,
     * checked against a direct evaluation. */
    {
        double s[30], y[30], c[16];
        for (int j = 0; j < 30; j++) {
            s[j] = j / 30.0;
            y[j] = sin(2 * BEM_PI * s[j]) + ((j % 2) ? 0.01 : -0.01);
        }
        bem_projection_fit fit;
        bem_error err = {0};
        CHECK(bem_project(p, 1, 0, 30, s, 1, y, c, &fit, &err) == BEM_OK, "%s", err.msg);
        /* (-1)^j is the Nyquist harmonic, orthogonal to order 1 at 30
         * equispaced samples: the fit leaves it whole. */
        CHECK_CLOSE(fit.rms, 0.01, 1e-9, 0.0, "residual rms");
        CHECK_CLOSE(c[2], 1.0, 0.0, 1e-12, "b1 recovered");
    }
    bem_projector_free(p);
}

static void test_unwrap(void)
{
    double a[6] = {170, 179, -179, NAN, -170, 175};
    CHECK(bem_unwrap_deg(a, 6, 1) == 2, "unwrap count");
    CHECK(a[2] == 181 && isnan(a[3]) && a[4] == 190 && a[5] == 175,
          "unwrap: %g %g %g (NaN skipped)", a[2], a[4], a[5]);
}

/* A wingbeat with phi = 10 - 40 cos(2 pi s) and theta = 5 cos(4 pi s) +
 * 3: both rates vanish at s = 0 and s = 1/2 only, the reversals, with the
 * downstroke starting at s = 0 (phi at its minimum). */
static void test_segment(void)
{
    const double T = 5.0, dt = T / 23.0; /* frames not commensurate with the wingbeat */
    enum { N = 230 };
    static double t[N], q[N * 4], work[4 * N];
    const double offset = 0.37; /* the record starts inside a wingbeat */
    for (int j = 0; j < N; j++) {
        t[j] = j * dt;
        const double s = t[j] / T + offset;
        q[4 * j] = q[4 * j + 2] = 10.0 - 40.0 * cos(2 * BEM_PI * s);
        q[4 * j + 1] = q[4 * j + 3] = 3.0 + 5.0 * cos(4 * BEM_PI * s);
    }
    bem_reversal rev[64];
    const size_t n = bem_segment(t, q, q + 1, q + 2, q + 3, N, 4, work, rev, 64);
    int down = 0;
    double worst = 0.0;
    for (size_t i = 0; i < n; i++) {
        double phase = rev[i].t / T + offset;
        phase -= floor(phase);
        const double want = rev[i].down ? 0.0 : 0.5;
        double d = fabs(phase - want);
        if (d > 0.5) d = 1.0 - d;
        worst = fmax(worst, d);
        down += rev[i].down;
        if (i) CHECK(rev[i].down != rev[i - 1].down, "reversals alternate");
    }
    CHECK(n == 20 && down == 10, "%zu reversals, %d downstroke starts (want 20, 10)", n, down);
    /* Sub-frame location: a frame is 1/23 of the wingbeat. */
    CHECK(worst < 0.004, "reversals off by %g of a wingbeat", worst);
}

typedef struct {
    int n;
    char last[BEM_ERROR_MSG_MAX];
} warnings;

static void count_warning(void *ctx, const char *msg)
{
    warnings *w = ctx;
    w->n++;
    snprintf(w->last, sizeof w->last, "%s", msg);
}

#define HEAD "insect,sequence,t_ms,x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg,phiR_deg,thetaR_deg," \
             "phiL_deg,thetaL_deg,omega0R_deg,omegarR_deg,omega0L_deg,omegarL_deg,mass_mg," \
             "rho_kgm3,wing_length_mm\n"
#define ANG ",1,2,3,0,40,5,40,5,40,5,30,-10,30,-10,150,1.2,10\n"

static int load(const char *text, warnings *w, bem_frames *f, bem_error *err)
{
    return bem_frames_load_mem("f.csv", text, strlen(text), 0.0, count_warning, w, f, err);
}

static void test_reader(void)
{
    bem_frames f;
    bem_error err = {0};
    warnings w = {0};
    CHECK(load(HEAD "I,S,0" ANG "I,S,0.25,1,2,3,0,,5,40,5,40,5,30,-10,30,-10,150,1.2,10\nI,S,0.5,1,2,3,"
                    "0,nan,5,40,5,40,5,30,-10,30,-10,150,1.2,10\n",
               &w, &f, &err) == BEM_OK,
          "good frames: %s", err.msg);
    CHECK(f.n == 3 && f.n_seq == 1 && f.n_missing == 2 && isnan(f.q[BEM_NVAR + BEM_VAR_PITCH]) &&
              f.q[BEM_VAR_X] == 1e-3,
          "frames %zu, missing %zu", f.n, f.n_missing);
    bem_frames_free(&f);
    static const struct {
        const char *text, *want;
    } bad[] = {
        {HEAD "I,S,1" ANG "I,S,0.5" ANG, "f.csv:3:5: frames out of time order"},
        {HEAD "I,S,1" ANG "I,S,1" ANG, "f.csv:3:5: duplicate time"},
        {HEAD "I,S,1" ANG "I,T,2" ANG "I,S,3" ANG, "f.csv:4:3: sequence 'S' appears again"},
        {HEAD "I,S,1" ANG "J,S,2" ANG, "f.csv:3:1: sequence 'S' belongs to insect 'I'"},
        {HEAD "I,S,1" ANG "I,S,2,1,2,3,0,40,5,40,5,40,5,30,-10,30,-10,151,1.2,10\n",
         "f.csv:3:44: mass_mg changes within sequence"},
        {HEAD "I,S,x" ANG, "f.csv:2:5: expected a number, got \"x\""},
        {HEAD "I,S,1,x,2,3,0,40,5,40,5,40,5,30,-10,30,-10,150,1.2,10\n", "f.csv:2:7: expected a number (or empty or nan"},
        {"insect,sequence,t_ms,x_cm\n", "f.csv:1:22: column 'x_cm': expected x_mm or _m"},
        {"insect,sequence,t_ms,mass_mg,rho_kgm3,wing_length_mm\n", "missing required column 'x_mm'"},
        {HEAD, "f.csv: no frames after the header"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        err.msg[0] = '\0';
        CHECK(load(bad[i].text, &w, &f, &err) == BEM_ERR_FORMAT && strstr(err.msg, bad[i].want),
              "bad frames %zu: got '%s', want '%s'", i, err.msg, bad[i].want);
        CHECK(f.n == 0 && !f.t_ms, "a failed load keeps nothing");
    }
    /* Seconds where milliseconds are expected, radians where degrees are. */
    char text[4096];
    size_t len = (size_t)snprintf(text, sizeof text, HEAD);
    for (int j = 0; j < 5; j++)
        len += (size_t)snprintf(text + len, sizeof text - len,
                                "I,S,%g,1,2,3,0,0.7,0,%g,0.1,0.7,0.1,0.5,0,0.5,0,150,1.2,10\n",
                                j * 2.6e-4, 0.7 * cos(j));
    w.n = 0;
    CHECK(load(text, &w, &f, &err) == BEM_OK && w.n == 2, "unit warnings: %d, last '%s'", w.n,
          w.last);
    CHECK(strstr(w.last, "looks like radians") != NULL, "radians warning: '%s'", w.last);
    bem_frames_free(&f);
}

/* The simulator's wingbeat boundaries as a bem_bounds (the --wingbeats of
 * harmonics): each sequence's wingbeats one after another from t = 0. */
typedef struct {
    bem_bounds b;
    char ids[64][BEM_TABLE_ID_MAX];
    char *idp[64];
    size_t first[64], cnt[64];
    double *t0, *per;
} sim_bounds;

static void sim_bounds_make(const bem_sim_data *d, sim_bounds *sb)
{
    memset(sb, 0, sizeof *sb);
    CHECK(d->n_sequences <= 64, "%d sequences", d->n_sequences);
    sb->b.n_seq = (size_t)d->n_sequences;
    sb->b.n_wb = d->n;
    sb->t0 = malloc(d->n * sizeof *sb->t0);
    sb->per = malloc(d->n * sizeof *sb->per);
    for (int k = 0; k < d->n_sequences && k < 64; k++) {
        bem_sim_sequence_id(d, k, sb->ids[k], sizeof sb->ids[k]);
        sb->idp[k] = sb->ids[k];
        sb->first[k] = d->seq[k].first;
        sb->cnt[k] = d->seq[k].n;
        double t = 0.0;
        for (size_t i = d->seq[k].first; i < d->seq[k].first + d->seq[k].n; i++) {
            sb->t0[i] = t;
            sb->per[i] = d->wb[i].period_ms;
            t += sb->per[i];
        }
    }
    sb->b.sequence = sb->idp;
    sb->b.first = sb->first;
    sb->b.n = sb->cnt;
    sb->b.t_start_ms = sb->t0;
    sb->b.period_ms = sb->per;
}

static void sim_bounds_free(sim_bounds *sb)
{
    free(sb->t0);
    free(sb->per);
}

/* The frames of d at BEM_SIM_FPS with noise_deg of tracking noise. */
static void sim_frames(const bem_sim_data *d, double noise_deg, bem_frames *f)
{
    bem_error err = {0};
    membuf m = {0};
    CHECK(bem_sim_write_frames(d, BEM_SIM_FPS, noise_deg, membuf_write, &m, &err) == BEM_OK,
          "%s", err.msg);
    CHECK(bem_frames_load_mem("sim", m.p, m.len, 0.0, NULL, NULL, f, &err) == BEM_OK, "%s",
          err.msg);
    free(m.p);
}

/* Largest coefficient difference of h from d, relative to each variable's
 * scale (metres for x, y, z; degrees for the angles). */
static double coef_error(const bem_harmonics_result *h, const bem_sim_data *d)
{
    double worst = 0.0;
    for (size_t i = 0; i < h->n && h->n == d->n; i++)
        for (int v = 0; v < BEM_NVAR; v++) {
            const bem_series *a = &h->wb[i].wb.q[v], *e = &d->wb[i].wb.q[v];
            CHECK(a->order == e->order, "order");
            const double scale = v <= BEM_VAR_Z ? 1e-3 : 1.0;
            for (int j = 0; j < bem_series_ncoef(a->order); j++)
                worst = fmax(worst, fabs(a->coef[j] - e->coef[j]) / scale);
        }
    return worst;
}

/* The small simulated set of these tests: 2 insects, 4 sequences, 60
 * wingbeats, on the default wing. */
static void sim_small(bem_wing_shape *shape, bem_sim_data *d)
{
    bem_sim_params p;
    sim_params_sized(&p, BEM_SIM_SEED, 2, 4, 60);
    bem_error err = {0};
    CHECK(bem_wing_shape_default(shape, &err) == BEM_OK, "%s", err.msg);
    CHECK(bem_simulate(&p, shape, NULL, NULL, d, &err) == BEM_OK, "%s", err.msg);
}

/* simulate -> frames -> harmonics at the simulator's boundaries gives back
 * the simulator's coefficients (to the conditioning of the cubic). */
static void test_round_trip(void)
{
    bem_wing_shape shape;
    bem_error err = {0};
    bem_sim_data d;
    sim_small(&shape, &d);
    bem_frames f;
    sim_frames(&d, 0.0, &f);
    sim_bounds sb;
    sim_bounds_make(&d, &sb);
    bem_harmonics_options o;
    bem_harmonics_options_default(&o);
    double worst_all = 0.0;
    /* Every wing basis: the simulator's wing angles have no cubic, so the
     * test keeps it (almost) nowhere and the Fourier-only fit is exact. */
    for (int mode = BEM_CUBIC_OFF; mode <= BEM_CUBIC_TEST; mode++) {
        o.cubic[BEM_GROUP_TIP] = o.cubic[BEM_GROUP_TWIST] = (bem_cubic_mode)mode;
        bem_harmonics_result h;
        CHECK(bem_harmonics(&f, &sb.b, &o, NULL, NULL, &h, &err) == BEM_OK, "%s", err.msg);
        CHECK(h.n == d.n, "%zu of %zu wingbeats", h.n, d.n);
        const double worst = coef_error(&h, &d);
        worst_all = fmax(worst_all, worst);
        CHECK(worst < 1e-7, "round trip (wing cubic %d): coefficients off by %g (deg, mm)", mode,
              worst);
        double worst_pres = 1.0;
        for (size_t i = 0; i < h.n; i++) {
            worst_pres = fmin(worst_pres, h.wb[i].preserved);
            CHECK(h.wb[i].period_ms == d.wb[i].period_ms, "period");
        }
        CHECK(worst_pres > 1.0 - 1e-12, "variation preserved %.17g", worst_pres);
        CHECK(mode == BEM_CUBIC_TEST ? h.n_cubic_tested == h.n * 8 : h.n_cubic_tested == 0,
              "%zu series tested", h.n_cubic_tested);
        bem_harmonics_free(&h);
    }
    /* Segmentation on the same frames: the reversals of a simulated wingbeat
     * are where its tip speed is least, close to but not at s = 0, so the
     * periods agree to a few per cent, not to rounding. */
    bem_harmonics_options_default(&o);
    bem_harmonics_result hs;
    CHECK(bem_harmonics(&f, NULL, &o, NULL, NULL, &hs, &err) == BEM_OK, "%s", err.msg);
    CHECK(hs.n + 2 * (size_t)d.n_sequences >= d.n && hs.n_left_out == 0,
          "segmented %zu of %zu wingbeats, %zu left out", hs.n, d.n, hs.n_left_out);
    double mean = 0.0;
    for (size_t i = 0; i < hs.n; i++) mean += hs.wb[i].period_ms / (double)hs.n;
    double want = 0.0;
    for (size_t i = 0; i < d.n; i++) want += d.wb[i].period_ms / (double)d.n;
    CHECK_CLOSE(mean, want, 0.02, 0.0, "mean segmented period");
    bem_harmonics_free(&hs);
    sim_bounds_free(&sb);
    bem_frames_free(&f);
    bem_sim_data_free(&d);
    bem_wing_shape_free(&shape);
}

/* The cubic test (harmonics.h, BEM_CUBIC_TEST) finds a real drift of the
 * right stroke angle within a wingbeat, planted in every third wingbeat
 * (20, -10, 5 deg in s, s^2, s^3), and keeps the cubic of the other series
 * at about its level: without tracking noise the planted cubic comes back
 * exactly, with 0.25 deg every planted one is kept and at most 1 % of the
 * others. */
static void test_cubic_test(void)
{
    bem_wing_shape shape;
    bem_error err = {0};
    bem_sim_data d;
    sim_small(&shape, &d);
    size_t planted = 0;
    for (size_t i = 0; i < d.n; i += 3, planted++) {
        const bem_series *q = &d.wb[i].wb.q[BEM_VAR_PHI_R];
        double *c = d.coef + (q->coef - d.coef) + 2 * q->order + 1;
        c[0] = 20.0;
        c[1] = -10.0;
        c[2] = 5.0;
    }
    sim_bounds sb;
    sim_bounds_make(&d, &sb);
    bem_harmonics_options o;
    bem_harmonics_options_default(&o);
    o.cubic[BEM_GROUP_TIP] = o.cubic[BEM_GROUP_TWIST] = BEM_CUBIC_TEST;
    for (int noisy = 0; noisy <= 1; noisy++) {
        bem_frames f;
        sim_frames(&d, noisy ? 0.25 : 0.0, &f);
        bem_harmonics_result h;
        CHECK(bem_harmonics(&f, &sb.b, &o, NULL, NULL, &h, &err) == BEM_OK, "%s", err.msg);
        CHECK(h.n == d.n, "%zu of %zu wingbeats", h.n, d.n);
        size_t found = 0;
        for (size_t i = 0; i < h.n && h.n == d.n; i += 3) found += h.wb[i].n_cubic_kept >= 1;
        CHECK(found == planted, "noise %d: the drift found in %zu of %zu wingbeats", noisy, found,
              planted);
        const size_t others = h.n_cubic_tested - planted, false_kept = h.n_cubic_kept - found;
        CHECK(false_kept <= others / 100, "noise %d: cubic kept in %zu of %zu series without one",
              noisy, false_kept, others);
        if (!noisy) {
            const double worst = coef_error(&h, &d);
            CHECK(worst < 1e-7, "planted cubic: coefficients off by %g (deg, mm)", worst);
        }
        bem_harmonics_free(&h);
        bem_frames_free(&f);
    }
    sim_bounds_free(&sb);
    bem_sim_data_free(&d);
    bem_wing_shape_free(&shape);
}

int main(void)
{
    test_project();
    test_unwrap();
    test_segment();
    test_reader();
    test_round_trip();
    test_cubic_test();
    return check_summary("test_frames");
}
