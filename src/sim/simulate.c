/* Synthetic free-flight data with a known truth (simulate.h, docs/simulate.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/parallel.h"
#include "bemfit/core/rng.h"
#include "bemfit/sim/simulate.h"
#include "sim_internal.h"
#include "bemfit/core/constants.h"

#define MN 1e3 /* N to mN */

/* ---- random numbers: xoshiro256** (Blackman & Vigna 2018) ---- */

typedef struct {
    bem_rng g;
    int has_spare; /* the second normal of a Box-Muller pair */
    double spare;
} rng;

/* Purposes of the streams: each (seed, purpose, index) is its own stream. */
enum { RNG_STRUCTURE = 1, RNG_INSECT, RNG_PROGRAMME, RNG_KINEMATICS, RNG_NOISE, RNG_KIN_NOISE };

/* The state is hashed out of the three numbers by splitmix64, as its
 * authors recommend for seeding xoshiro. */
static void rng_seed(rng *r, uint64_t seed, uint64_t purpose, uint64_t index)
{
    uint64_t x = seed;
    x = bem_splitmix64(&x) ^ purpose;
    x = bem_splitmix64(&x) ^ index;
    for (int i = 0; i < 4; i++) r->g.s[i] = bem_splitmix64(&x);
    r->has_spare = 0;
    r->spare = 0.0;
}

static double rng_uniform(rng *r) { return bem_rng_uniform(&r->g); }

static double rng_range(rng *r, double lo, double hi) { return lo + (hi - lo) * rng_uniform(r); }

/* Standard normal by Box-Muller, both deviates used. */
static double rng_normal(rng *r)
{
    if (r->has_spare) {
        r->has_spare = 0;
        return r->spare;
    }
    const double u1 = 1.0 - rng_uniform(r), u2 = rng_uniform(r);
    const double rad = sqrt(-2.0 * log(u1)), th = 2.0 * BEM_PI * u2;
    r->spare = rad * sin(th);
    r->has_spare = 1;
    return rad * cos(th);
}

/* Normal(mean, sd) truncated to [lo, hi] by rejection (the bounds used here
 * keep the acceptance above 90 %, so the cap on tries is never reached in
 * practice; it only keeps a pathological call finite). */
static double rng_trunc_normal(rng *r, double mean, double sd, double lo, double hi)
{
    for (int i = 0; i < 1000; i++) {
        const double x = mean + sd * rng_normal(r);
        if (x >= lo && x <= hi) return x;
    }
    return fmin(hi, fmax(lo, mean));
}

/* ---- parameters ---- */

void bem_sim_params_default(bem_sim_params *p)
{
    memset(p, 0, sizeof *p);
    p->seed = BEM_SIM_SEED;
    p->n_insects = BEM_SIM_INSECTS;
    p->n_sequences = BEM_SIM_SEQUENCES;
    p->n_wingbeats = BEM_SIM_WINGBEATS;
    p->c_pa = BEM_SIM_CPA;
    p->c_d0 = BEM_SIM_CD0;
    bem_options_default(&p->opt);
    p->noise_sd[0] = BEM_SIM_NOISE_X;
    p->noise_sd[1] = BEM_SIM_NOISE_Y;
    p->noise_sd[2] = BEM_SIM_NOISE_Z;
    p->noise_ar = 0.0;
    p->kin_noise = 0.0;
    p->rho = BEM_SIM_RHO;
    p->threads = 1;
}

/* Wingbeats one data set may hold: its coefficients alone take 1.2 kB each. */
#define MAX_WINGBEATS 100000000L

bem_status bem_sim_params_check(const bem_sim_params *p, bem_error *err)
{
    if (p->n_insects < 1 || p->n_insects > 1000000)
        return bem_error_set(err, BEM_ERR_RANGE, "insects: expected 1..1000000, got %d",
                             p->n_insects);
    if (p->n_sequences < p->n_insects || p->n_sequences > 10000000)
        return bem_error_set(err, BEM_ERR_RANGE,
                             "sequences: expected at least one per insect (%d) and at most "
                             "10000000, got %d",
                             p->n_insects, p->n_sequences);
    if (p->n_wingbeats < 2L * p->n_sequences || p->n_wingbeats > MAX_WINGBEATS)
        return bem_error_set(err, BEM_ERR_RANGE,
                             "wingbeats: expected at least 2 per sequence (%ld) and at most "
                             "%ld, got %ld",
                             2L * p->n_sequences, MAX_WINGBEATS, p->n_wingbeats);
    if (!isfinite(p->c_pa) || !isfinite(p->c_d0))
        return bem_error_set(err, BEM_ERR_RANGE, "coef: C_Pa and C_D0 must be finite");
    bem_status st = bem_options_check(&p->opt, err);
    if (st != BEM_OK) return st;
    if (p->n_effects < 0 || p->n_effects > BEM_MAX_EFFECTS)
        return bem_error_set(err, BEM_ERR_RANGE, "effects: expected 0..%d, got %d",
                             BEM_MAX_EFFECTS, p->n_effects);
    for (int q = 0; q < p->n_effects; q++) {
        if (!bem_effect_info_of(p->effect[q]))
            return bem_error_set(err, BEM_ERR_RANGE, "effect: unknown effect id %d",
                                 (int)p->effect[q]);
        if (!isfinite(p->strength[q]))
            return bem_error_set(err, BEM_ERR_RANGE, "effect %s: the strength must be finite",
                                 bem_effect_info_of(p->effect[q])->name);
        for (int r = 0; r < q; r++)
            if (p->effect[r] == p->effect[q])
                return bem_error_set(err, BEM_ERR_RANGE, "effect %s given twice",
                                     bem_effect_info_of(p->effect[q])->name);
    }
    for (int i = 0; i < 3; i++)
        if (!(p->noise_sd[i] >= 0.0 && p->noise_sd[i] < 1e3))
            return bem_error_set(err, BEM_ERR_RANGE,
                                 "noise: expected standard deviations in [0, 1000) mN, got %g",
                                 p->noise_sd[i]);
    if (!(p->noise_ar >= 0.0 && p->noise_ar < 1.0))
        return bem_error_set(err, BEM_ERR_RANGE, "noise-ar: expected a value in [0, 1), got %g",
                             p->noise_ar);
    if (!(p->kin_noise >= 0.0 && p->kin_noise <= 90.0))
        return bem_error_set(err, BEM_ERR_RANGE, "kin-noise: expected 0..90 deg, got %g",
                             p->kin_noise);
    if (!(p->rho > 0.0 && isfinite(p->rho)))
        return bem_error_set(err, BEM_ERR_RANGE, "rho: expected a positive density, got %g",
                             p->rho);
    if (p->threads < 1 || p->threads > BEM_MAX_THREADS)
        return bem_error_set(err, BEM_ERR_RANGE, "threads: expected 1..%d, got %d",
                             BEM_MAX_THREADS, p->threads);
    return BEM_OK;
}

const char *bem_sim_mode_name(bem_sim_mode m)
{
    static const char *const names[BEM_SIM_NMODES] = {"hover", "forward", "climb", "descent",
                                                      "saccade"};
    return (int)m >= 0 && m < BEM_SIM_NMODES ? names[m] : "?";
}

/* ---- the standard hovering wingbeat, as scripts/make_hover.py builds it ---- */

#define HOVER_FREQ 188.0
#define HOVER_LENGTH 10.5e-3                  /* m */
#define HOVER_MASS 141.4e-6                   /* kg */
static const double hover_hinge[3] = {1.0e-3, 1.9e-3, -1.2e-3}; /* m, right wing, body axes */
#define HOVER_PITCH 43.6
#define HOVER_PHI_MEAN 8.0
#define HOVER_AMP 41.0
#define HOVER_THETA_MEAN -4.0
#define HOVER_DEV 39.0
#define HOVER_DEV2 -6.0
#define HOVER_PITCH_MEAN 47.0                 /* mid-span pitch m + W q(s) */
#define HOVER_FLIP -41.0
#define HOVER_TWIST 16.0
#define POP_PITCH 4.0                         /* population trim of the pitch offset, deg */

/* The smoothed square wave q(s) = sum_k b_k sin(2 pi k s), k = 1, 3, 5,
 * Lanczos sigma factors, scaled to q(1/4) = 1 (make_hover.py). */
static void square_wave(double b[6])
{
    memset(b, 0, 6 * sizeof *b);
    double peak = 0.0;
    for (int k = 1; k <= 5; k += 2) {
        const double x = BEM_PI * k / 7.0;
        b[k] = 4.0 / BEM_PI / k * (sin(x) / x);
        peak += b[k] * sin(2.0 * BEM_PI * k * 0.25);
    }
    for (int k = 1; k <= 5; k += 2) b[k] /= peak;
}

/* The wing kinematics of one wingbeat in the parameters of make_hover.py. */
typedef struct {
    double amp[2];      /* stroke amplitude (half peak-to-peak), right and left wing, deg */
    double phi_mean[2]; /* mean stroke angle, deg */
    double theta_mean;  /* mean deviation, deg */
    double dev_ratio;   /* deviation amplitude / stroke amplitude */
    double dev2_ratio;  /* second deviation harmonic / stroke amplitude */
    double pitch[2];    /* mean mid-span pitch, deg */
    double flip;        /* pitch swing W between half-strokes, deg */
    double twist;       /* root-to-tip twist T, deg */
} wing_knobs;

static void hover_knobs(wing_knobs *k)
{
    for (int s = 0; s < 2; s++) {
        k->amp[s] = HOVER_AMP;
        k->phi_mean[s] = HOVER_PHI_MEAN;
        k->pitch[s] = HOVER_PITCH_MEAN;
    }
    k->theta_mean = HOVER_THETA_MEAN;
    k->dev_ratio = HOVER_DEV / HOVER_AMP;
    k->dev2_ratio = HOVER_DEV2 / HOVER_AMP;
    k->flip = HOVER_FLIP;
    k->twist = HOVER_TWIST;
}

/* Coefficient layout of a wingbeat at the default orders of FORMAT.md
 * (K = 1 body, 4 stroke and deviation, 6 pitch and twist: 2K + 4 each);
 * test_simulate checks it against bem_var_default_order. */
static const int var_offset[BEM_NVAR + 1] = {0,  6,  12, 18, 24, 30,  36, 48,
                                             60, 72, 84, 100, 116, 132, BEM_SIM_NCOEF};

static void wingbeat_views(bem_wingbeat *wb, double *coef)
{
    for (int v = 0; v < BEM_NVAR; v++) {
        wb->q[v].order = bem_var_default_order((bem_var)v);
        wb->q[v].coef = coef + var_offset[v];
    }
}

/* Body position, velocity and mean acceleration; attitude and its rate and
 * acceleration; all constant-acceleration parabolas in s (p3 = 0). */
typedef struct {
    double x[3], v[3], a[3];       /* m, m/s, m/s^2, lab */
    double ang[3], rate[3], acc[3];/* yaw, pitch, roll: deg, deg/s, deg/s^2 */
} body_motion;

static void write_body(double *coef, const body_motion *bm, double T)
{
    for (int i = 0; i < 3; i++) {
        double *c = coef + var_offset[BEM_VAR_X + i];
        memset(c, 0, 6 * sizeof *c);
        c[0] = bm->x[i];
        c[3] = bm->v[i] * T;
        c[4] = 0.5 * bm->a[i] * T * T;
        double *g = coef + var_offset[BEM_VAR_YAW + i];
        memset(g, 0, 6 * sizeof *g);
        g[0] = bm->ang[i];
        g[3] = bm->rate[i] * T;
        g[4] = 0.5 * bm->acc[i] * T * T;
    }
}

static void write_wings(double *coef, const wing_knobs *k)
{
    double sq[6];
    square_wave(sq);
    for (int s = 0; s < 2; s++) {
        const bem_var vp = s ? BEM_VAR_PHI_L : BEM_VAR_PHI_R, vt = s ? BEM_VAR_THETA_L : BEM_VAR_THETA_R;
        const bem_var v0 = s ? BEM_VAR_OMEGA0_L : BEM_VAR_OMEGA0_R;
        const bem_var vr = s ? BEM_VAR_OMEGAR_L : BEM_VAR_OMEGAR_R;
        double *phi = coef + var_offset[vp], *theta = coef + var_offset[vt];
        double *om0 = coef + var_offset[v0], *omr = coef + var_offset[vr];
        memset(phi, 0, (size_t)(var_offset[vp + 1] - var_offset[vp]) * sizeof *phi);
        memset(theta, 0, (size_t)(var_offset[vt + 1] - var_offset[vt]) * sizeof *theta);
        memset(om0, 0, (size_t)(var_offset[v0 + 1] - var_offset[v0]) * sizeof *om0);
        memset(omr, 0, (size_t)(var_offset[vr + 1] - var_offset[vr]) * sizeof *omr);
        /* phi = mean - A cos 2 pi s: the tip is posterior at s = 0, the start
         * of the downstroke; theta rises with it so that the tip path is
         * inclined to the body's x-y plane. */
        phi[0] = k->phi_mean[s];
        phi[1] = -k->amp[s];
        theta[0] = k->theta_mean;
        theta[1] = k->dev_ratio * k->amp[s];
        theta[4] = k->dev2_ratio * k->amp[s];
        /* Mid-span pitch m + W q(s), twist -T q(s): omega0 = m + (W + T/2) q. */
        om0[0] = k->pitch[s];
        for (int j = 1; j <= 5; j += 2) {
            om0[2 * j] = (k->flip + 0.5 * k->twist) * sq[j];
            omr[2 * j] = -k->twist * sq[j];
        }
    }
}

/* The table reader's conversions from file units (table.c). */
static double from_ms(double v) { return v * 1e-3; }
static double from_mm(double v) { return v * 1e-3; }
static double from_mg(double v) { return v * 1e-6; }

/* ---- the truth ---- */

/* F_true of MODEL.md §7 plus the hidden effects, lab, mN. */
static void truth_force(const bem_sim_params *p, const bem_sums *s, double f[3])
{
    for (int i = 0; i < 3; i++) {
        f[i] = p->c_pa * (s->pa[0][i] + s->pa[1][i]) + p->c_d0 * (s->d0[0][i] + s->d0[1][i]) +
               (s->am[0][i] + s->am[1][i]);
        for (int q = 0; q < p->n_effects; q++)
            f[i] += p->strength[q] * (s->extra[q][0][i] + s->extra[q][1][i]);
    }
}

static void body_to_lab(const double att_deg[3], const double fb[3], double fl[3])
{
    const double psi[3] = {att_deg[0] * BEM_DEG, 0, 0}, chi[3] = {att_deg[1] * BEM_DEG, 0, 0},
                 eta[3] = {att_deg[2] * BEM_DEG, 0, 0};
    bem_rot rb;
    bem_rot_body(psi, chi, eta, &rb);
    bem_mat3_vec(rb.r, fb, fl);
}

static double norm3(const double a[3]) { return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

/* x = A^-1 b for a 3x3 row-major A, by Cramer's rule (A is here the
 * diagonally dominant m I - J, so this is well conditioned). */
static void solve3(const double a[9], const double b[3], double x[3])
{
    const double det = a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
                       a[2] * (a[3] * a[7] - a[4] * a[6]);
    for (int c = 0; c < 3; c++) {
        double m[9];
        memcpy(m, a, sizeof m);
        for (int r = 0; r < 3; r++) m[3 * r + c] = b[r];
        x[c] = (m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
                m[2] * (m[3] * m[7] - m[4] * m[6])) /
               det;
    }
}

#define MAX_EVALUATIONS 60

/* Self-consistent body acceleration: the mean acceleration a of the
 * wingbeat (its p2 coefficients) such that m (a - g) = F_true(a) + noise,
 * where the noise is drawn in body axes at the mean attitude. F_true depends
 * on a only weakly (through the added mass of the wings and the velocity
 * change within the wingbeat), so Newton's method with a Jacobian J = dF/da
 * kept up to date by Broyden's rank-one updates converges in a few
 * evaluations; J is carried from one wingbeat to the next. On return the
 * wingbeat holds the solution and s, f its sums and truth force. */
typedef struct {
    double J[9];   /* dF_true/da, mN per m/s^2 */
    int have_J;
} solver_state;

static bem_status solve_acceleration(bem_engine *eng, const bem_sim_params *p, bem_wingbeat *wb,
                                     double *coef, const double noise_b[3], double tol,
                                     solver_state *sv, double a[3], bem_sums *s, double f[3],
                                     double noise_lab[3], int *evals, double *mismatch,
                                     bem_error *err)
{
    const double T = wb->period, mm = wb->mass * MN; /* mN per m/s^2 */
    double a_prev[3] = {0}, f_prev[3] = {0};
    if (!sv->have_J) memset(sv->J, 0, sizeof sv->J);
    for (int it = 0; it < MAX_EVALUATIONS; it++) {
        for (int i = 0; i < 3; i++) coef[var_offset[BEM_VAR_X + i] + 4] = 0.5 * a[i] * T * T;
        bem_status st = bem_engine_sums(eng, wb, s, err);
        if (st != BEM_OK) return st;
        truth_force(p, s, f);
        if (it == 0) body_to_lab(s->att_mean, noise_b, noise_lab);
        double r[3], rmax = 0.0;
        for (int i = 0; i < 3; i++) {
            r[i] = s->fmeas[i] - f[i] - noise_lab[i];
            rmax = fmax(rmax, fabs(r[i]));
        }
        *evals = it + 1;
        *mismatch = rmax;
        if (rmax <= tol) return BEM_OK;
        if (it > 0) {
            /* Broyden: J += (y - J d) d^T / (d^T d), d = step, y = change of F. */
            double d[3], y[3], dd = 0.0;
            for (int i = 0; i < 3; i++) {
                d[i] = a[i] - a_prev[i];
                y[i] = f[i] - f_prev[i];
                dd += d[i] * d[i];
            }
            if (dd > 0.0)
                for (int i = 0; i < 3; i++) {
                    const double jd = sv->J[3 * i] * d[0] + sv->J[3 * i + 1] * d[1] +
                                      sv->J[3 * i + 2] * d[2];
                    for (int j = 0; j < 3; j++) sv->J[3 * i + j] += (y[i] - jd) * d[j] / dd;
                }
            sv->have_J = 1;
        }
        /* Newton: (m I - J) step = -r, because m (a - g) - F(a) - noise = r. */
        double m[9], step[3], rhs[3] = {-r[0], -r[1], -r[2]};
        for (int k = 0; k < 9; k++) m[k] = (k % 4 == 0 ? mm : 0.0) - sv->J[k];
        solve3(m, rhs, step);
        for (int i = 0; i < 3; i++) {
            a_prev[i] = a[i];
            f_prev[i] = f[i];
            a[i] += step[i];
        }
    }
    return bem_error_set(err, BEM_ERR_NUMERIC,
                         "the body acceleration did not become self-consistent in %d "
                         "evaluations (mismatch %.3g mN)",
                         MAX_EVALUATIONS, *mismatch);
}

void bem_sim_hover_wingbeat(bem_wingbeat *wb, double *coef)
{
    memset(wb, 0, sizeof *wb);
    memset(coef, 0, BEM_SIM_NCOEF * sizeof *coef);
    wb->period = from_ms(1e3 / HOVER_FREQ);
    wb->mass = from_mg(HOVER_MASS * 1e6);
    wb->rho = BEM_SIM_RHO;
    wb->length = from_mm(HOVER_LENGTH * 1e3);
    memcpy(wb->hinge, hover_hinge, sizeof wb->hinge);
    wingbeat_views(wb, coef);
    body_motion bm;
    memset(&bm, 0, sizeof bm);
    bm.ang[1] = HOVER_PITCH;
    write_body(coef, &bm, wb->period);
    wing_knobs k;
    hover_knobs(&k);
    write_wings(coef, &k);
}

/* ---- individuals ---- */

typedef struct {
    wing_knobs base;      /* the individual's hovering kinematics */
    double hinge[3];      /* m */
    double f_body[3];     /* its hover force, body axes, mN */
} insect_model;

/* Wingbeat at the individual's hover knobs, body still. */
static void still_wingbeat(const bem_sim_params *p, const bem_sim_insect *in,
                           const insect_model *im, const wing_knobs *k, double *coef,
                           bem_wingbeat *wb)
{
    memset(wb, 0, sizeof *wb);
    wb->period = from_ms(1e3 / in->freq);
    wb->mass = in->mass;
    wb->rho = p->rho;
    wb->length = in->length;
    memcpy(wb->hinge, im->hinge, sizeof wb->hinge);
    wingbeat_views(wb, coef);
    body_motion bm;
    memset(&bm, 0, sizeof bm);
    bm.ang[1] = HOVER_PITCH;
    write_body(coef, &bm, wb->period);
    write_wings(coef, k);
}

/* The stroke amplitude at which the still insect's force equals its weight:
 * F grows about as A^2, so two steps of A <- A sqrt(W / |F|) and then the
 * secant method. Also the force direction there (the hover pitch). */
static bem_status calibrate(bem_engine *eng, const bem_sim_params *p, bem_sim_insect *in,
                            insect_model *im, bem_error *err)
{
    double coef[256];
    bem_wingbeat wb;
    bem_sums s;
    const double weight = in->mass * BEM_G0 * MN;
    double a0 = 0.0, g0 = 0.0, a1 = im->base.amp[0], f[3] = {0};
    for (int it = 0; it < 40; it++) {
        wing_knobs k = im->base;
        k.amp[0] = k.amp[1] = a1;
        still_wingbeat(p, in, im, &k, coef, &wb);
        bem_status st = bem_engine_sums(eng, &wb, &s, err);
        if (st != BEM_OK) return st;
        truth_force(p, &s, f);
        const double g1 = norm3(f) - weight;
        if (fabs(g1) <= 1e-12 * weight) break;
        double next = it < 2 || g1 == g0 ? a1 * sqrt(weight / norm3(f)) : a1 - g1 * (a1 - a0) / (g1 - g0);
        if (!(next > 5.0 && next < 89.0))
            return bem_error_set(err, BEM_ERR_NUMERIC,
                                 "no stroke amplitude in 5..89 deg lets an insect of %.4g mg "
                                 "hover under this truth model",
                                 in->mass * 1e6);
        a0 = a1;
        g0 = g1;
        a1 = next;
    }
    in->amp_hover = a1;
    im->base.amp[0] = im->base.amp[1] = a1;
    bem_lab_to_body(s.att_mean, f, im->f_body);
    in->pitch_hover = atan2(im->f_body[0], -im->f_body[2]) / BEM_DEG;
    return BEM_OK;
}

/* ---- structure: insects, sequences, lengths ---- */

/* Split total into n parts of at least lo each, the rest in proportion to
 * log-normal weights of spread sigma, rounded by largest remainder. */
static void split_counts(rng *r, size_t n, long total, long lo, double sigma, long *out,
                         double *scratch)
{
    double wsum = 0.0;
    for (size_t i = 0; i < n; i++) wsum += scratch[i] = exp(sigma * rng_normal(r));
    const long extra = total - (long)n * lo;
    long given = 0;
    for (size_t i = 0; i < n; i++) {
        const double q = (double)extra * scratch[i] / wsum;
        out[i] = lo + (long)floor(q);
        given += out[i] - lo;
        scratch[i] = q - floor(q);
    }
    for (long k = given; k < extra; k++) {
        size_t best = 0;
        for (size_t i = 1; i < n; i++)
            if (scratch[i] > scratch[best]) best = i;
        out[best]++;
        scratch[best] = -1.0;
    }
}

/* ---- one sequence ---- */

/* Ornstein-Uhlenbeck step of unit variance with correlation time tau
 * (wingbeats): smooth random walks that stay near their mean. */
static double ou_step(rng *r, double x, double tau)
{
    const double rho = exp(-1.0 / tau);
    return rho * x + sqrt(1.0 - rho * rho) * rng_normal(r);
}

/* Slow perturbations of the kinematics within a sequence, in units of their
 * standard deviations (ou_sd), and their correlation times in wingbeats. */
enum { OU_PHI, OU_THETA, OU_DEV, OU_PITCH, OU_FLIP, OU_TWIST, OU_DAMP, OU_DPHI, OU_DPITCH, OU_FREQ,
       OU_N };
static const double ou_sd[OU_N] = {5.0, 4.0, 0.12, 6.0, 3.0, 3.0, 2.5, 2.5, 2.5, 3.5};
static const double ou_tau[OU_N] = {40, 40, 40, 40, 40, 40, 15, 15, 15, 20};

/* Flight programme: segments of one mode with targets for the controller. */
typedef struct {
    bem_sim_mode mode;
    int left;              /* wingbeats left */
    double speed;          /* horizontal speed along the heading, m/s */
    double side;           /* to the right of the heading, m/s */
    double climb;          /* vertical, m/s */
    double turn_sign;      /* saccade: +1 to the right */
} segment;

static const double mode_weight[BEM_SIM_NMODES] = {0.28, 0.30, 0.12, 0.12, 0.18};

static void new_segment(rng *r, segment *sg, double *yaw_cmd)
{
    double u = rng_uniform(r), acc = 0.0;
    int m = 0;
    for (; m < BEM_SIM_NMODES - 1; m++) {
        acc += mode_weight[m];
        if (u < acc) break;
    }
    const double prev_speed = sg->speed;
    sg->mode = (bem_sim_mode)m;
    sg->left = 3 + (int)floor(-8.0 * log(1.0 - rng_uniform(r))); /* geometric, mean ~11 */
    sg->side = 0.05 * rng_normal(r);
    sg->turn_sign = 0.0;
    switch (sg->mode) {
    case BEM_SIM_HOVER:
        sg->speed = rng_range(r, 0.0, 0.15);
        sg->climb = 0.05 * rng_normal(r);
        break;
    case BEM_SIM_FORWARD:
        sg->speed = rng_range(r, 0.3, 1.5);
        sg->climb = 0.1 * rng_normal(r);
        sg->side = 0.1 * rng_normal(r);
        break;
    case BEM_SIM_CLIMB:
        sg->speed = rng_range(r, 0.0, 0.5);
        sg->climb = rng_range(r, 0.2, 1.2);
        break;
    case BEM_SIM_DESCENT:
        sg->speed = rng_range(r, 0.0, 0.5);
        sg->climb = -rng_range(r, 0.2, 1.2);
        break;
    default: /* saccade: a fast turn of 30-120 deg in slowed flight */
        sg->speed = 0.5 * prev_speed;
        sg->climb = 0.05 * rng_normal(r);
        sg->turn_sign = rng_uniform(r) < 0.5 ? -1.0 : 1.0;
        *yaw_cmd += sg->turn_sign * rng_range(r, 30.0, 120.0);
        sg->left = 8 + (int)(rng_uniform(r) * 5.0);
        break;
    }
}

/* The segment's target velocity at heading psi (rad): forward along the
 * heading (cos psi, -sin psi, 0) in the lab, since positive yaw turns the
 * nose right, towards -Y (MODEL.md §1); sideways to the right of it. */
static void target_velocity(const segment *sg, double psi, double v[3])
{
    v[0] = sg->speed * cos(psi) - sg->side * sin(psi);
    v[1] = -sg->speed * sin(psi) - sg->side * cos(psi);
    v[2] = sg->climb;
}

/* Controller constants. */
#define TAU_V 0.03          /* s: velocity error time constant */
#define A_MAX 12.0          /* m/s^2: largest commanded acceleration */
#define A_VERT 11.0         /* m/s^2: largest commanded vertical acceleration */
#define ATT_HZ 5.0          /* natural frequency of the pitch and roll response */
#define ATT_ZETA 1.0
#define YAW_HZ 7.0
#define YAW_ZETA 0.8
#define PITCH_MIN 31.0
#define PITCH_MAX 59.0
#define ROLL_MAX 24.0
#define AMP_MIN 25.0
#define AMP_MAX 75.0
#define AMP_STEP 3.0        /* deg per wingbeat at most */
#define AMP_GAIN 0.8        /* of the square-root correction per wingbeat */
#define TURN_ASYM 3.0       /* deg of stroke-amplitude asymmetry during a saccade */

/* Pitch and roll that turn the body-axis force direction d_b into the lab
 * direction u at yaw psi: R_b = F Rz(psi) Ry(chi) Rx(eta) (MODEL.md §1), so
 * Ry(chi) Rx(eta) d_b = Rz(-psi) F u. The y component fixes eta (the root
 * nearest zero), then chi is the remaining rotation in the x-z plane. */
static void attitude_for(const double d_b[3], const double u_lab[3], double psi, double *chi,
                         double *eta)
{
    const double fu[3] = {u_lab[0], -u_lab[1], -u_lab[2]};
    const double c = cos(psi), s = sin(psi);
    const double u[3] = {c * fu[0] + s * fu[1], -s * fu[0] + c * fu[1], fu[2]};
    const double A = d_b[1], B = -d_b[2], R0 = hypot(A, B), delta = atan2(B, A);
    const double ratio = fmax(-1.0, fmin(1.0, u[1] / R0));
    double e1 = delta + acos(ratio), e2 = delta - acos(ratio);
    e1 = remainder(e1, 2.0 * BEM_PI);
    e2 = remainder(e2, 2.0 * BEM_PI);
    *eta = fabs(e1) < fabs(e2) ? e1 : e2;
    const double ce = cos(*eta), se = sin(*eta);
    const double dx = d_b[0], dz = se * d_b[1] + ce * d_b[2];
    *chi = remainder(atan2(dz, dx) - atan2(u[2], u[0]), 2.0 * BEM_PI);
}

/* Second-order tracking of a target angle: the attitude acceleration for
 * one wingbeat (deg/s^2). */
static double track(double target, double ang, double rate, double hz, double zeta)
{
    const double w = 2.0 * BEM_PI * hz;
    return w * w * (target - ang) - 2.0 * zeta * w * rate;
}

typedef struct {
    const bem_sim_params *p;
    bem_sim_data *d;
    const insect_model *im;
    bem_engine **eng;      /* one per worker */
    size_t seq0;           /* first sequence of the current batch */
    double tol;            /* self-consistency tolerance, mN */
    struct gen_slot {
        size_t failed;     /* lowest failing sequence of this worker, or SIZE_MAX */
        bem_error err;
        bem_error tmp;
    } *slots;
} gen_ctx;

static bem_status gen_sequence(const gen_ctx *g, bem_engine *eng, size_t si, bem_error *err)
{
    const bem_sim_params *p = g->p;
    bem_sim_data *d = g->d;
    const bem_sim_sequence *sq = &d->seq[si];
    const bem_sim_insect *in = &d->insect[sq->insect];
    const insect_model *im = &g->im[sq->insect];
    rng rp, rk, rn, rq;
    rng_seed(&rp, p->seed, RNG_PROGRAMME, si);
    rng_seed(&rk, p->seed, RNG_KINEMATICS, si);
    rng_seed(&rn, p->seed, RNG_NOISE, si);
    rng_seed(&rq, p->seed, RNG_KIN_NOISE, si);
    const int n_t = p->opt.n_t;

    double ou[OU_N];
    for (int j = 0; j < OU_N; j++) ou[j] = rng_normal(&rk);
    const double f_seq = in->freq + 4.0 * rng_normal(&rk);
    double yaw_cmd = rng_range(&rp, -180.0, 180.0);
    segment sg = {BEM_SIM_HOVER, 0, 0.0, 0.0, 0.0, 0.0};
    new_segment(&rp, &sg, &yaw_cmd);
    if (sg.mode == BEM_SIM_SACCADE) sg.mode = BEM_SIM_HOVER; /* start steady */

    body_motion bm;
    memset(&bm, 0, sizeof bm);
    bm.ang[0] = yaw_cmd;
    bm.ang[1] = fmin(PITCH_MAX, fmax(PITCH_MIN, in->pitch_hover));
    for (int i = 0; i < 2; i++) bm.x[i] = rng_range(&rp, -0.1, 0.1);
    bm.x[2] = rng_range(&rp, -0.05, 0.05);
    target_velocity(&sg, bm.ang[0] * BEM_DEG, bm.v); /* recordings start in flight */
    double amp = in->amp_hover, f_body[3];
    memcpy(f_body, im->f_body, sizeof f_body);
    double noise_state[3];
    for (int i = 0; i < 3; i++) noise_state[i] = rng_normal(&rn);
    solver_state sv;
    memset(&sv, 0, sizeof sv);
    double a[3];
    const double mean_s = (n_t - 1.0) / (2.0 * n_t); /* grid mean of s_tau */

    for (size_t n = 0; n < sq->n; n++) {
        bem_sim_wingbeat *w = &d->wb[sq->first + n];
        double *coef = d->coef + (sq->first + n) * (size_t)var_offset[BEM_NVAR];
        if (n > 0) {
            if (--sg.left <= 0) new_segment(&rp, &sg, &yaw_cmd);
            for (int j = 0; j < OU_N; j++) ou[j] = ou_step(&rk, ou[j], ou_tau[j]);
            for (int i = 0; i < 3; i++)
                noise_state[i] = p->noise_ar * noise_state[i] +
                                 sqrt(1.0 - p->noise_ar * p->noise_ar) * rng_normal(&rn);
        }
        const double period_ms = 1e3 / (f_seq + ou_sd[OU_FREQ] * ou[OU_FREQ]);
        const double T = from_ms(period_ms);

        /* Velocity controller: accelerate towards the target at most A_MAX. */
        const double psi = bm.ang[0] * BEM_DEG;
        double v_tgt[3];
        target_velocity(&sg, psi, v_tgt);
        /* The vertical part is capped on its own, symmetrically: the amplitude
         * limits let the insect gain force faster than shed it, and without
         * the cap climbs would outpace descents and the programme drift up. */
        double a_des[3], an = 0.0;
        for (int i = 0; i < 3; i++) a_des[i] = (v_tgt[i] - bm.v[i]) / TAU_V;
        a_des[2] = fmin(A_VERT, fmax(-A_VERT, a_des[2]));
        for (int i = 0; i < 3; i++) an += a_des[i] * a_des[i];
        an = sqrt(an);
        if (an > A_MAX)
            for (int i = 0; i < 3; i++) a_des[i] *= A_MAX / an;
        double f_des[3] = {in->mass * MN * a_des[0], in->mass * MN * a_des[1],
                           in->mass * MN * (a_des[2] + BEM_G0)};
        /* Attitude that points the last wingbeat's force along f_des. */
        double d_b[3], u[3], chi, eta;
        const double fb = norm3(f_body), fd = norm3(f_des);
        for (int i = 0; i < 3; i++) {
            d_b[i] = f_body[i] / fb;
            u[i] = f_des[i] / fd;
        }
        attitude_for(d_b, u, psi, &chi, &eta);
        chi = fmin(PITCH_MAX, fmax(PITCH_MIN, chi / BEM_DEG));
        eta = fmin(ROLL_MAX, fmax(-ROLL_MAX, eta / BEM_DEG));
        bm.acc[0] = track(yaw_cmd, bm.ang[0], bm.rate[0], YAW_HZ, YAW_ZETA);
        bm.acc[1] = track(chi, bm.ang[1], bm.rate[1], ATT_HZ, ATT_ZETA);
        bm.acc[2] = track(eta, bm.ang[2], bm.rate[2], ATT_HZ, ATT_ZETA);
        /* Stroke amplitude regulates the vertical force (weight support and
         * climb) and attitude steers the rest: the magnitude that would give
         * the desired vertical component along the last wingbeat's lab
         * direction, reached by a damped square-root step (F ~ A^2). Aiming
         * at |f_des| instead would let a saturated attitude turn a demand for
         * horizontal force into runaway climbs. */
        double fl_prev[3];
        body_to_lab(bm.ang, f_body, fl_prev);
        const double fz_share = fmax(0.5, fl_prev[2] / fb);
        const double f_mag = fmax(0.2 * fb, f_des[2] / fz_share);
        double step = AMP_GAIN * amp * (sqrt(f_mag / fb) - 1.0);
        step = fmin(AMP_STEP, fmax(-AMP_STEP, step));
        const double amp_prev = amp;
        amp = fmin(AMP_MAX, fmax(AMP_MIN, amp + step));

        wing_knobs k = im->base;
        const double d_amp = ou_sd[OU_DAMP] * ou[OU_DAMP] -
                             (sg.mode == BEM_SIM_SACCADE ? sg.turn_sign * TURN_ASYM : 0.0);
        const double d_phi = ou_sd[OU_DPHI] * ou[OU_DPHI];
        const double d_pitch = ou_sd[OU_DPITCH] * ou[OU_DPITCH];
        for (int s = 0; s < 2; s++) {
            const double half = s == 0 ? 0.5 : -0.5;
            k.amp[s] = amp + half * d_amp;
            k.phi_mean[s] += ou_sd[OU_PHI] * ou[OU_PHI] + half * d_phi;
            k.pitch[s] += ou_sd[OU_PITCH] * ou[OU_PITCH] + half * d_pitch;
        }
        k.theta_mean += ou_sd[OU_THETA] * ou[OU_THETA];
        k.dev_ratio *= 1.0 + ou_sd[OU_DEV] * ou[OU_DEV];
        k.flip += ou_sd[OU_FLIP] * ou[OU_FLIP];
        k.twist += ou_sd[OU_TWIST] * ou[OU_TWIST];

        bem_wingbeat *wb = &w->wb;
        memset(wb, 0, sizeof *wb);
        wb->period = T;
        wb->mass = in->mass;
        wb->rho = p->rho;
        wb->length = in->length;
        memcpy(wb->hinge, im->hinge, sizeof wb->hinge);
        wingbeat_views(wb, coef);
        write_wings(coef, &k);
        /* Predictor of the acceleration: the last wingbeat's force (body axes,
         * at this wingbeat's attitude; the insect's hover force at the start),
         * scaled as A^2 for the new amplitude, plus this wingbeat's noise. */
        const double noise_b[3] = {p->noise_sd[0] * noise_state[0], p->noise_sd[1] * noise_state[1],
                                   p->noise_sd[2] * noise_state[2]};
        {
            double att[3], fb_pred[3], fl[3];
            for (int i = 0; i < 3; i++) {
                att[i] = bm.ang[i] + mean_s * bm.rate[i] * T;
                fb_pred[i] = (n == 0 ? im->f_body[i] : f_body[i]) * (amp * amp) / (amp_prev * amp_prev) +
                             noise_b[i];
            }
            body_to_lab(att, fb_pred, fl);
            for (int i = 0; i < 3; i++) a[i] = fl[i] / (in->mass * MN);
            a[2] -= BEM_G0;
        }
        memcpy(bm.a, a, sizeof a);
        write_body(coef, &bm, T);
        double f[3], noise_lab[3], mismatch = 0.0;
        int evals = 0;
        bem_status st = solve_acceleration(eng, p, wb, coef, noise_b, g->tol, &sv, a, &w->sums, f,
                                           noise_lab, &evals, &mismatch, err);
        if (st != BEM_OK) {
            if (err) {
                char why[BEM_ERROR_MSG_MAX];
                memcpy(why, err->msg, sizeof why);
                bem_error_set(err, st, "sequence %zu, wingbeat %zu: %s", si + 1, n + 1, why);
            }
            return st;
        }
        w->insect = sq->insect;
        w->sequence = (int)si;
        w->wingbeat = (int)n + 1;
        w->mode = sg.mode;
        w->period_ms = period_ms;
        w->amplitude = 0.5 * (k.amp[0] + k.amp[1]);
        w->evaluations = evals;
        memcpy(w->f_true, f, sizeof f);
        memcpy(w->noise_body, noise_b, sizeof noise_b);
        for (int i = 0; i < 3; i++) {
            w->f_meas[i] = w->sums.fmeas[i];
            w->noise[i] = w->f_meas[i] - f[i];
            w->v_mean[i] = bm.v[i] + a[i] * T * mean_s;
            for (int q = 0; q < BEM_MAX_EFFECTS; q++)
                w->effect_force[q][i] =
                    q < p->n_effects
                        ? p->strength[q] * (w->sums.extra[q][0][i] + w->sums.extra[q][1][i])
                        : 0.0;
        }
        w->mismatch = mismatch;
        bem_lab_to_body(w->sums.att_mean, f, f_body);
        /* The next wingbeat starts where this one ends: x(1), x'(1). */
        for (int i = 0; i < 3; i++) {
            const double *c = coef + var_offset[BEM_VAR_X + i];
            bm.x[i] = c[0] + c[3] + c[4];
            bm.v[i] = (c[3] + 2.0 * c[4]) / T;
            const double *e = coef + var_offset[BEM_VAR_YAW + i];
            bm.ang[i] = e[0] + e[3] + e[4];
            bm.rate[i] = (e[3] + 2.0 * e[4]) / T;
        }
        /* Measurement noise on the wing angles of the table, after the truth. */
        if (p->kin_noise > 0.0)
            for (int v = BEM_VAR_PHI_R; v < BEM_NVAR; v++) {
                const int K = bem_var_default_order((bem_var)v);
                double *c = coef + var_offset[v];
                for (int j = 0; j <= 2 * K; j++) c[j] += p->kin_noise * rng_normal(&rq);
            }
    }
    return BEM_OK;
}

static void gen_one(void *ctx, int worker, size_t i)
{
    gen_ctx *g = ctx;
    struct gen_slot *s = &g->slots[worker];
    const size_t si = g->seq0 + i;
    if (gen_sequence(g, g->eng[worker], si, &s->tmp) != BEM_OK && si < s->failed) {
        s->failed = si;
        s->err = s->tmp;
    }
}

/* ---- the data set ---- */

void bem_sim_data_free(bem_sim_data *d)
{
    if (!d) return;
    free(d->wb);
    free(d->coef);
    free(d->insect);
    free(d->seq);
    memset(d, 0, sizeof *d);
}

void bem_sim_insect_id(const bem_sim_data *d, int insect, char *buf, size_t size)
{
    const int width = d->n_insects >= 100 ? (d->n_insects >= 1000 ? 6 : 3) : 2;
    snprintf(buf, size, "I%0*d", width, insect + 1);
}

void bem_sim_sequence_id(const bem_sim_data *d, int sequence, char *buf, size_t size)
{
    char ins[32];
    bem_sim_insect_id(d, d->seq[sequence].insect, ins, sizeof ins);
    const int width = d->n_sequences >= 1000 ? (d->n_sequences >= 100000 ? 7 : 5) : 3;
    snprintf(buf, size, "%s-S%0*d", ins, width, sequence + 1);
}

/* Individuals: mass, wing length (isometric with mass, with scatter),
 * frequency (most of its variance is between individuals), their own
 * trim of the hover kinematics, and the amplitude that makes them hover. */
static bem_status make_insects(const bem_sim_params *p, bem_engine *eng, bem_sim_data *d,
                               insect_model *im, bem_error *err)
{
    for (int i = 0; i < d->n_insects; i++) {
        rng r;
        rng_seed(&r, p->seed, RNG_INSECT, (uint64_t)i);
        bem_sim_insect *in = &d->insect[i];
        in->mass_mg = rng_trunc_normal(&r, 145.0, 18.0, 100.0, 175.0);
        in->mass = from_mg(in->mass_mg);
        const double len = 1e3 * HOVER_LENGTH * cbrt(in->mass / HOVER_MASS) * exp(0.03 * rng_normal(&r));
        in->length_mm = fmin(12.5, fmax(9.5, len));
        in->length = from_mm(in->length_mm);
        in->freq = rng_trunc_normal(&r, HOVER_FREQ, 12.5, 150.0, 230.0);
        hover_knobs(&im[i].base);
        /* Individual trims. The pitch offsets centre POP_PITCH above hover.csv's:
         * its force is tilted 6 deg forward at its body pitch of 43.6 deg, and
         * the offset makes the average individual's force vertical at about
         * that pitch, the paper's hovering pitch. */
        const double dphi = 3.0 * rng_normal(&r), dpitch = POP_PITCH + 4.0 * rng_normal(&r);
        for (int s = 0; s < 2; s++) {
            im[i].base.phi_mean[s] += dphi;
            im[i].base.pitch[s] += dpitch;
        }
        im[i].base.dev_ratio *= 1.0 + 0.05 * rng_normal(&r);
        im[i].base.twist += 2.0 * rng_normal(&r);
        /* A first guess that scales the hover amplitude by F ~ m, F ~ f^2 A^2 R^4. */
        const double A = HOVER_AMP * sqrt(in->mass / HOVER_MASS) * (HOVER_FREQ / in->freq) *
                         pow(HOVER_LENGTH / in->length, 2.0);
        im[i].base.amp[0] = im[i].base.amp[1] = A;
        for (int k = 0; k < 3; k++) {
            in->hinge_mm[k] = 1e3 * hover_hinge[k] * in->length / HOVER_LENGTH;
            im[i].hinge[k] = from_mm(in->hinge_mm[k]);
        }
        bem_status st = calibrate(eng, p, in, &im[i], err);
        if (st != BEM_OK) return st;
    }
    return BEM_OK;
}

/* Batches of sequences between progress reports. */
#define SEQ_BATCH 32

bem_status bem_simulate(const bem_sim_params *p, const bem_wing_shape *shape,
                        bem_progress_fn progress, void *progress_ctx, bem_sim_data *d,
                        bem_error *err)
{
    memset(d, 0, sizeof *d);
    bem_status st = bem_sim_params_check(p, err);
    if (st != BEM_OK) return st;
    d->params = *p;
    d->n_insects = p->n_insects;
    d->n_sequences = p->n_sequences;
    d->n = (size_t)p->n_wingbeats;
    const size_t ncoef = (size_t)var_offset[BEM_NVAR];
    const int nw = p->threads;
    d->insect = calloc((size_t)p->n_insects, sizeof *d->insect);
    d->seq = calloc((size_t)p->n_sequences, sizeof *d->seq);
    d->wb = calloc(d->n, sizeof *d->wb);
    d->coef = calloc(d->n * ncoef, sizeof *d->coef);
    insect_model *im = calloc((size_t)p->n_insects, sizeof *im);
    long *count = malloc((size_t)p->n_sequences * sizeof *count);
    double *scratch = malloc((size_t)p->n_sequences * sizeof *scratch);
    bem_engine **eng = calloc((size_t)nw, sizeof *eng);
    struct gen_slot *slots = calloc((size_t)nw, sizeof *slots);
    bem_workers *workers = NULL;
    if (!d->insect || !d->seq || !d->wb || !d->coef || !im || !count || !scratch || !eng ||
        !slots) {
        st = bem_error_set(err, BEM_ERR_NOMEM, "simulate: out of memory for %ld wingbeats",
                           p->n_wingbeats);
        goto done;
    }
    bem_options o = p->opt;
    o.threads = 1;
    for (int w = 0; w < nw; w++) {
        if (!(eng[w] = bem_engine_new(&o, shape, err))) {
            st = err ? err->code : BEM_ERR_NOMEM;
            goto done;
        }
        st = bem_engine_set_effects(eng[w], p->effect, p->n_effects, err);
        if (st != BEM_OK) goto done;
    }
    if ((st = make_insects(p, eng[0], d, im, err)) != BEM_OK) goto done;

    /* Sequences per insect, then wingbeats per sequence. */
    rng rs;
    rng_seed(&rs, p->seed, RNG_STRUCTURE, 0);
    split_counts(&rs, (size_t)p->n_insects, p->n_sequences, 1, 0.5, count, scratch);
    for (int i = 0, s = 0; i < p->n_insects; i++) {
        d->insect[i].n_sequences = (int)count[i];
        for (long k = 0; k < count[i]; k++) d->seq[s++].insect = i;
    }
    split_counts(&rs, (size_t)p->n_sequences, p->n_wingbeats, 2, 0.9, count, scratch);
    for (size_t s = 0, first = 0; s < (size_t)p->n_sequences; s++) {
        d->seq[s].first = first;
        d->seq[s].n = (size_t)count[s];
        first += (size_t)count[s];
    }

    int noisy = 0;
    double sd_min = INFINITY;
    for (int i = 0; i < 3; i++)
        if (p->noise_sd[i] > 0.0) {
            noisy = 1;
            sd_min = fmin(sd_min, p->noise_sd[i]);
        }
    /* Noise-free: to round-off. Noisy: the realised noise (which the truth
     * file reports exactly) differs from the draw by < 1e-5 of its sd. */
    gen_ctx g = {p, d, im, eng, 0, noisy ? 1e-5 * sd_min : 1e-13, slots};
    if (!(workers = bem_workers_new(nw, err))) {
        st = err ? err->code : BEM_ERR_NOMEM;
        goto done;
    }
    for (int w = 0; w < nw; w++) slots[w].failed = SIZE_MAX;
    for (size_t s0 = 0; s0 < (size_t)p->n_sequences; s0 += SEQ_BATCH * (size_t)nw) {
        size_t m = (size_t)p->n_sequences - s0;
        if (m > SEQ_BATCH * (size_t)nw) m = SEQ_BATCH * (size_t)nw;
        g.seq0 = s0;
        bem_workers_run(workers, m, gen_one, &g);
        const struct gen_slot *first = NULL;
        for (int w = 0; w < nw; w++)
            if (slots[w].failed != SIZE_MAX && (!first || slots[w].failed < first->failed))
                first = &slots[w];
        if (first) {
            if (err) *err = first->err;
            st = first->err.code;
            goto done;
        }
        if (progress) {
            const bem_sim_sequence *last = &d->seq[s0 + m - 1];
            progress(progress_ctx, last->first + last->n);
        }
    }
    for (size_t i = 0; i < d->n; i++) d->max_mismatch = fmax(d->max_mismatch, d->wb[i].mismatch);
done:
    bem_workers_free(workers);
    for (int w = 0; w < nw && eng; w++) bem_engine_free(eng[w]);
    free(eng);
    free(slots);
    free(im);
    free(count);
    free(scratch);
    if (st != BEM_OK) bem_sim_data_free(d);
    return st;
}

/* ---- sums of the written data ---- */

static int same_options(const bem_options *a, const bem_options *b)
{
    return a->n_t == b->n_t && a->n_e == b->n_e && a->f_q == b->f_q &&
           a->flat_plate == b->flat_plate && a->no_body_motion == b->no_body_motion &&
           a->kernel == b->kernel;
}

/* sim_internal.h */
bem_status bem_sim_sums_with(const bem_sim_data *d, const bem_options *o,
                             const bem_effect_id *ids, int n_ids, const bem_wing_shape *shape,
                             bem_sums *sums, bem_error *err)
{
    const bem_sim_params *p = &d->params;
    int reuse = p->kin_noise == 0.0 && same_options(o, &p->opt) && n_ids <= p->n_effects;
    for (int q = 0; reuse && q < n_ids; q++) reuse = ids[q] == p->effect[q];
    if (reuse) {
        for (size_t i = 0; i < d->n; i++) {
            sums[i] = d->wb[i].sums;
            sums[i].n_extra = n_ids;
            for (int q = n_ids; q < BEM_MAX_EFFECTS; q++) {
                sums[i].extra_id[q] = (bem_effect_id)0;
                memset(sums[i].extra[q], 0, sizeof sums[i].extra[q]);
            }
        }
        return BEM_OK;
    }
    bem_options eo = *o;
    eo.threads = p->threads;
    bem_engine *e = bem_engine_new(&eo, shape, err);
    if (!e) return err ? err->code : BEM_ERR_NOMEM;
    bem_wingbeat *wb = malloc(d->n * sizeof *wb);
    bem_status st = wb ? bem_engine_set_effects(e, ids, n_ids, err)
                       : bem_error_set(err, BEM_ERR_NOMEM, "simulate: out of memory");
    if (st == BEM_OK) {
        for (size_t i = 0; i < d->n; i++) wb[i] = d->wb[i].wb;
        st = bem_engine_sums_batch(e, d->n, wb, sums, NULL, err);
    }
    free(wb);
    bem_engine_free(e);
    return st;
}

bem_status bem_sim_sums(const bem_sim_data *d, const bem_options *o, const bem_wing_shape *shape,
                        bem_sums *sums, bem_error *err)
{
    return bem_sim_sums_with(d, o, NULL, 0, shape, sums, err);
}

/* A bem_dataset over the sums for bem_model_fit_run, which needs the sums
 * and the flight sequence of each wingbeat. It owns copies, so
 * bem_dataset_free releases it; the text ids are not needed and left NULL. */
static bem_status dataset_view(const bem_sim_data *d, const bem_sums *sums, bem_dataset *ds,
                               bem_error *err)
{
    memset(ds, 0, sizeof *ds);
    ds->n = d->n;
    ds->sums = malloc(d->n * sizeof *ds->sums);
    ds->wingbeat = malloc(d->n * sizeof *ds->wingbeat);
    ds->seq_id = malloc(d->n * sizeof *ds->seq_id);
    ds->insect_id = malloc(d->n * sizeof *ds->insect_id);
    if (!ds->sums || !ds->wingbeat || !ds->seq_id || !ds->insect_id) {
        bem_dataset_free(ds);
        return bem_error_set(err, BEM_ERR_NOMEM, "simulate: out of memory");
    }
    memcpy(ds->sums, sums, d->n * sizeof *sums);
    for (size_t i = 0; i < d->n; i++) {
        ds->wingbeat[i] = d->wb[i].wingbeat;
        ds->seq_id[i] = d->wb[i].sequence;
        ds->insect_id[i] = d->wb[i].insect;
    }
    ds->n_seq = (size_t)d->n_sequences;
    ds->n_insect = (size_t)d->n_insects;
    ds->kind = BEM_INPUT_WINGBEATS;
    return BEM_OK;
}

/* ---- realism statistics ---- */

typedef struct {
    double n, mean, m2, min, max; /* Welford */
} running;

static void run_init(running *r) { *r = (running){0, 0, 0, INFINITY, -INFINITY}; }

static void run_add(running *r, double x)
{
    r->n += 1.0;
    const double dlt = x - r->mean;
    r->mean += dlt / r->n;
    r->m2 += dlt * (x - r->mean);
    r->min = fmin(r->min, x);
    r->max = fmax(r->max, x);
}

static bem_sim_summary run_summary(const running *r)
{
    bem_sim_summary s = {r->mean, r->n > 1.0 ? sqrt(r->m2 / (r->n - 1.0)) : 0.0, r->min, r->max};
    return s;
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Share of the variance of x (per wingbeat) that lies between insects:
 * between-group sum of squares over the total. */
static double between_share(const bem_sim_data *d, const double *x)
{
    double *sum = calloc((size_t)d->n_insects, sizeof *sum), *cnt = calloc((size_t)d->n_insects, sizeof *cnt);
    if (!sum || !cnt) {
        free(sum);
        free(cnt);
        return (double)NAN;
    }
    double mean = 0.0;
    for (size_t i = 0; i < d->n; i++) {
        sum[d->wb[i].insect] += x[i];
        cnt[d->wb[i].insect] += 1.0;
        mean += x[i];
    }
    mean /= (double)d->n;
    double ss_b = 0.0, ss_t = 0.0;
    for (int k = 0; k < d->n_insects; k++)
        if (cnt[k] > 0.0) ss_b += cnt[k] * (sum[k] / cnt[k] - mean) * (sum[k] / cnt[k] - mean);
    for (size_t i = 0; i < d->n; i++) ss_t += (x[i] - mean) * (x[i] - mean);
    free(sum);
    free(cnt);
    return ss_t > 0.0 ? ss_b / ss_t : (double)NAN;
}

bem_status bem_sim_stats_compute(const bem_sim_data *d, const bem_wing_shape *shape,
                                 bem_sim_stats *s, bem_error *err)
{
    memset(s, 0, sizeof *s);
    s->n_wingbeats = d->n;
    s->n_insects = d->n_insects;
    s->n_sequences = d->n_sequences;
    double *x = malloc(d->n * sizeof *x);
    double *y = malloc(d->n * sizeof *y);
    bem_sums *sums = malloc(d->n * sizeof *sums);
    bem_status st = BEM_OK;
    if (!x || !y || !sums) {
        st = bem_error_set(err, BEM_ERR_NOMEM, "simulate: out of memory");
        goto done;
    }
    running r;
    run_init(&r);
    for (int k = 0; k < d->n_sequences; k++) {
        run_add(&r, (double)d->seq[k].n);
        x[k] = (double)d->seq[k].n;
    }
    s->seq_length = run_summary(&r);
    qsort(x, (size_t)d->n_sequences, sizeof *x, cmp_double);
    s->seq_length_median = d->n_sequences % 2 ? x[d->n_sequences / 2]
                                              : 0.5 * (x[d->n_sequences / 2 - 1] + x[d->n_sequences / 2]);
    running rm, rl;
    run_init(&rm);
    run_init(&rl);
    for (int k = 0; k < d->n_insects; k++) {
        run_add(&rm, d->insect[k].mass * 1e6);
        run_add(&rl, d->insect[k].length * 1e3);
    }
    s->mass_mg = run_summary(&rm);
    s->length_mm = run_summary(&rl);

    running rf, ra, rp, rr, rv, rc, rfb[3], rt[2], rnz[3];
    run_init(&rf), run_init(&ra), run_init(&rp), run_init(&rr), run_init(&rv), run_init(&rc);
    for (int k = 0; k < 3; k++) run_init(&rfb[k]), run_init(&rnz[k]);
    run_init(&rt[0]), run_init(&rt[1]);
    const double mc = bem_wing_shape_mean_chord(shape);
    double evals = 0.0;
    for (size_t i = 0; i < d->n; i++) {
        const bem_sim_wingbeat *w = &d->wb[i];
        x[i] = 1.0 / w->wb.period;
        y[i] = w->amplitude;
        run_add(&rf, x[i]);
        run_add(&ra, y[i]);
        run_add(&rp, w->sums.att_mean[1]);
        run_add(&rr, w->sums.att_mean[2]);
        run_add(&rv, norm3(w->v_mean));
        run_add(&rc, w->v_mean[2]);
        double fb[3], nb[3];
        bem_lab_to_body(w->sums.att_mean, w->f_meas, fb);
        bem_lab_to_body(w->sums.att_mean, w->noise, nb);
        for (int k = 0; k < 3; k++) run_add(&rfb[k], fb[k]), run_add(&rnz[k], nb[k]);
        bem_element_state es;
        bem_element_state_wingbeat(&es, &w->wb, mc, d->params.opt.n_t);
        run_add(&rt[0], es.tip_sep[0]);
        run_add(&rt[1], es.tip_sep[1]);
        s->mode_share[w->mode] += 1.0 / (double)d->n;
        s->max_evaluations = w->evaluations > s->max_evaluations ? w->evaluations : s->max_evaluations;
        evals += w->evaluations;
    }
    s->mean_evaluations = evals / (double)d->n;
    s->freq_hz = run_summary(&rf);
    s->amplitude_deg = run_summary(&ra);
    s->freq_between_share = between_share(d, x);
    s->amplitude_between_share = between_share(d, y);
    s->pitch_deg = run_summary(&rp);
    s->roll_deg = run_summary(&rr);
    s->speed_ms = run_summary(&rv);
    s->climb_ms = run_summary(&rc);
    for (int k = 0; k < 3; k++) {
        s->force_body[k] = run_summary(&rfb[k]);
        s->noise_realised[k] = run_summary(&rnz[k]).sd;
    }
    s->tip_sep[0] = run_summary(&rt[0]);
    s->tip_sep[1] = run_summary(&rt[1]);
    for (size_t i = 0; i < d->n; i++) x[i] = fabs(d->wb[i].sums.att_mean[2]);
    qsort(x, d->n, sizeof *x, cmp_double);
    s->roll_abs_p95 = x[(size_t)floor(0.95 * (double)(d->n - 1))];

    bem_options o;
    bem_options_default(&o);
    st = bem_sim_sums(d, &o, shape, sums, err);
    if (st != BEM_OK) goto done;
    bem_dataset ds;
    st = dataset_view(d, sums, &ds, err);
    if (st != BEM_OK) goto done;
    const bem_model_spec spec = {0};
    st = bem_model_fit_run(&ds, &spec, &s->fit, err);
    bem_dataset_free(&ds);
done:
    free(x);
    free(y);
    free(sums);
    return st;
}
