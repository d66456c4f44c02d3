/*
 * One flight sequence (sim_internal.h): a random programme of flight modes,
 * the controller that tracks it by attitude and stroke amplitude, the slow
 * random walks of the other kinematics, and the wingbeats that result, each
 * solved to self-consistency with its true force.
 */
#include <math.h>
#include <string.h>

#include "bemfit/core/constants.h"
#include "sim_internal.h"

/* Ornstein-Uhlenbeck step of unit variance with correlation time tau
 * (wingbeats): smooth random walks that stay near their mean. */
static double ou_step(rng *r, double x, double tau)
{
    const double rho = exp(-1.0 / tau);
    return rho * x + sqrt(1.0 - rho * rho) * bem_sim_rng_normal(r);
}

/* Slow perturbations of the kinematics within a sequence, in units of their
 * standard deviations (ou_sd; the twist's is scaled by bem_sim_params.twist_sd),
 * and their correlation times in wingbeats. */
enum { OU_PHI, OU_THETA, OU_DEV, OU_PITCH, OU_FLIP, OU_TWIST, OU_DAMP, OU_DPHI, OU_DPITCH, OU_FREQ,
       OU_N };
static const double ou_sd[OU_N] = {5.0, 4.0, 0.12, 6.0, 3.0, 1.0, 2.5, 2.5, 2.5, 3.5};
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
    double u = bem_sim_rng_uniform(r), acc = 0.0;
    int m = 0;
    for (; m < BEM_SIM_NMODES - 1; m++) {
        acc += mode_weight[m];
        if (u < acc) break;
    }
    const double prev_speed = sg->speed;
    sg->mode = (bem_sim_mode)m;
    sg->left = 3 + (int)floor(-8.0 * log(1.0 - bem_sim_rng_uniform(r))); /* geometric, mean ~11 */
    sg->side = 0.05 * bem_sim_rng_normal(r);
    sg->turn_sign = 0.0;
    switch (sg->mode) {
    case BEM_SIM_HOVER:
        sg->speed = bem_sim_rng_range(r, 0.0, 0.15);
        sg->climb = 0.05 * bem_sim_rng_normal(r);
        break;
    case BEM_SIM_FORWARD:
        sg->speed = bem_sim_rng_range(r, 0.3, 1.5);
        sg->climb = 0.1 * bem_sim_rng_normal(r);
        sg->side = 0.1 * bem_sim_rng_normal(r);
        break;
    case BEM_SIM_CLIMB:
        sg->speed = bem_sim_rng_range(r, 0.0, 0.5);
        sg->climb = bem_sim_rng_range(r, 0.2, 1.2);
        break;
    case BEM_SIM_DESCENT:
        sg->speed = bem_sim_rng_range(r, 0.0, 0.5);
        sg->climb = -bem_sim_rng_range(r, 0.2, 1.2);
        break;
    default: /* saccade: a fast turn of 30-120 deg in slowed flight */
        sg->speed = 0.5 * prev_speed;
        sg->climb = 0.05 * bem_sim_rng_normal(r);
        sg->turn_sign = bem_sim_rng_uniform(r) < 0.5 ? -1.0 : 1.0;
        *yaw_cmd += sg->turn_sign * bem_sim_rng_range(r, 30.0, 120.0);
        sg->left = 8 + (int)(bem_sim_rng_uniform(r) * 5.0);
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

/* The state a sequence carries from one wingbeat to the next. */
typedef struct {
    rng rp, rk, rn, rq;    /* programme, kinematics, force noise, kinematic noise */
    rng rt;                /* the twist's wingbeat-to-wingbeat jitter */
    double twist_jitter;   /* this wingbeat's, deg */
    double noise_scale;    /* the sequence's noise level, times --noise */
    double ou[OU_N];
    double f_seq;          /* the sequence's mean frequency, Hz */
    double yaw_cmd;        /* commanded heading, deg */
    segment sg;
    body_motion bm;
    double amp;            /* stroke amplitude, deg */
    double f_body[3];      /* the last wingbeat's force, body axes, mN */
    double noise_state[3]; /* AR(1) force noise, in standard deviations */
    solver_state sv;
    double a[3];           /* mean body acceleration, lab, m/s^2 */
    double mean_s;         /* grid mean of s_tau */
    /* What the controller sees: the velocity, the last force and the
     * amplitude it was made with, j wingbeats ago at index j. */
    double seen_v[BEM_SIM_DELAY_MAX + 1][3], seen_f[BEM_SIM_DELAY_MAX + 1][3];
    double seen_amp[BEM_SIM_DELAY_MAX + 1];
} flight;

static void flight_start(flight *fl, const bem_sim_params *p, const bem_sim_insect *in,
                         const insect_model *im, size_t si)
{
    memset(fl, 0, sizeof *fl);
    bem_sim_rng_seed(&fl->rp, p->seed, RNG_PROGRAMME, si);
    bem_sim_rng_seed(&fl->rk, p->seed, RNG_KINEMATICS, si);
    bem_sim_rng_seed(&fl->rn, p->seed, RNG_NOISE, si);
    bem_sim_rng_seed(&fl->rq, p->seed, RNG_KIN_NOISE, si);
    bem_sim_rng_seed(&fl->rt, p->seed, RNG_TWIST, si);
    /* The sequence's noise level: log-normal with mean 1 of the variance, so
     * that the noise sd averaged over sequences stays --noise. */
    fl->noise_scale = 1.0;
    if (p->noise_seq_sd > 0.0) {
        rng rl;
        bem_sim_rng_seed(&rl, p->seed, RNG_NOISE_LEVEL, si);
        const double z = bem_sim_rng_normal(&rl);
        fl->noise_scale = exp(p->noise_seq_sd * z - p->noise_seq_sd * p->noise_seq_sd);
    }
    fl->twist_jitter = p->twist_jitter * bem_sim_rng_normal(&fl->rt);
    const int n_t = p->opt.n_t;
    for (int j = 0; j < OU_N; j++) fl->ou[j] = bem_sim_rng_normal(&fl->rk);
    fl->f_seq = in->freq + 4.0 * bem_sim_rng_normal(&fl->rk);
    fl->yaw_cmd = bem_sim_rng_range(&fl->rp, -180.0, 180.0);
    fl->sg = (segment){BEM_SIM_HOVER, 0, 0.0, 0.0, 0.0, 0.0};
    new_segment(&fl->rp, &fl->sg, &fl->yaw_cmd);
    if (fl->sg.mode == BEM_SIM_SACCADE) fl->sg.mode = BEM_SIM_HOVER; /* start steady */
    body_motion *bm = &fl->bm;
    bm->ang[0] = fl->yaw_cmd;
    bm->ang[1] = fmin(PITCH_MAX, fmax(PITCH_MIN, in->pitch_hover));
    for (int i = 0; i < 2; i++) bm->x[i] = bem_sim_rng_range(&fl->rp, -0.1, 0.1);
    bm->x[2] = bem_sim_rng_range(&fl->rp, -0.05, 0.05);
    target_velocity(&fl->sg, bm->ang[0] * BEM_DEG, bm->v); /* recordings start in flight */
    fl->amp = in->amp_hover;
    memcpy(fl->f_body, im->f_body, sizeof fl->f_body);
    for (int i = 0; i < 3; i++) fl->noise_state[i] = bem_sim_rng_normal(&fl->rn);
    fl->mean_s = (n_t - 1.0) / (2.0 * n_t);
}

/* The random walks and the programme move on by one wingbeat. */
static void flight_advance(flight *fl, const bem_sim_params *p)
{
    if (--fl->sg.left <= 0) new_segment(&fl->rp, &fl->sg, &fl->yaw_cmd);
    for (int j = 0; j < OU_N; j++) fl->ou[j] = ou_step(&fl->rk, fl->ou[j], ou_tau[j]);
    fl->twist_jitter = p->twist_jitter * bem_sim_rng_normal(&fl->rt);
    for (int i = 0; i < 3; i++)
        fl->noise_state[i] = p->noise_ar * fl->noise_state[i] +
                             sqrt(1.0 - p->noise_ar * p->noise_ar) * bem_sim_rng_normal(&fl->rn);
}

/* The state the controller will see, pushed once per wingbeat: delay 0 is
 * the state now, a larger delay what it was that many wingbeats ago (the
 * start of the sequence until then). */
static void observe(flight *fl, size_t n, int delay)
{
    if (n > 0) {
        memmove(fl->seen_v[1], fl->seen_v[0], (size_t)delay * sizeof fl->seen_v[0]);
        memmove(fl->seen_f[1], fl->seen_f[0], (size_t)delay * sizeof fl->seen_f[0]);
        memmove(fl->seen_amp + 1, fl->seen_amp, (size_t)delay * sizeof fl->seen_amp[0]);
    }
    for (int j = 0; j < (n == 0 ? delay + 1 : 1); j++) {
        memcpy(fl->seen_v[j], fl->bm.v, sizeof fl->bm.v);
        memcpy(fl->seen_f[j], fl->f_body, sizeof fl->f_body);
        fl->seen_amp[j] = fl->amp;
    }
}

/* The controller: attitude accelerations towards the force direction the
 * target velocity asks for, and the new stroke amplitude, from the state
 * it sees `delay` wingbeats late. */
static void steer(flight *fl, const bem_sim_insect *in, int delay)
{
    body_motion *bm = &fl->bm;
    const double *f_body = fl->seen_f[delay], *v_seen = fl->seen_v[delay];
    /* Velocity controller: accelerate towards the target at most A_MAX. */
    const double psi = bm->ang[0] * BEM_DEG;
    double v_tgt[3];
    target_velocity(&fl->sg, psi, v_tgt);
    /* The vertical part is capped on its own, symmetrically: the amplitude
     * limits let the insect gain force faster than shed it, and without
     * the cap climbs would outpace descents and the programme drift up. */
    double a_des[3], an = 0.0;
    for (int i = 0; i < 3; i++) a_des[i] = (v_tgt[i] - v_seen[i]) / TAU_V;
    a_des[2] = fmin(A_VERT, fmax(-A_VERT, a_des[2]));
    for (int i = 0; i < 3; i++) an += a_des[i] * a_des[i];
    an = sqrt(an);
    if (an > A_MAX)
        for (int i = 0; i < 3; i++) a_des[i] *= A_MAX / an;
    double f_des[3] = {in->mass * MN * a_des[0], in->mass * MN * a_des[1],
                       in->mass * MN * (a_des[2] + BEM_G0)};
    /* Attitude that points the last wingbeat's force along f_des. */
    double d_b[3], u[3], chi, eta;
    const double fb = bem_sim_norm3(f_body), fd = bem_sim_norm3(f_des);
    for (int i = 0; i < 3; i++) {
        d_b[i] = f_body[i] / fb;
        u[i] = f_des[i] / fd;
    }
    attitude_for(d_b, u, psi, &chi, &eta);
    chi = fmin(PITCH_MAX, fmax(PITCH_MIN, chi / BEM_DEG));
    eta = fmin(ROLL_MAX, fmax(-ROLL_MAX, eta / BEM_DEG));
    bm->acc[0] = track(fl->yaw_cmd, bm->ang[0], bm->rate[0], YAW_HZ, YAW_ZETA);
    bm->acc[1] = track(chi, bm->ang[1], bm->rate[1], ATT_HZ, ATT_ZETA);
    bm->acc[2] = track(eta, bm->ang[2], bm->rate[2], ATT_HZ, ATT_ZETA);
    /* Stroke amplitude regulates the vertical force (weight support and
     * climb) and attitude steers the rest: the magnitude that would give
     * the desired vertical component along the last wingbeat's lab
     * direction, reached by a damped square-root step (F ~ A^2). Aiming
     * at |f_des| instead would let a saturated attitude turn a demand for
     * horizontal force into runaway climbs. */
    double fl_prev[3];
    bem_sim_body_to_lab(bm->ang, f_body, fl_prev);
    const double fz_share = fmax(0.5, fl_prev[2] / fb);
    const double f_mag = fmax(0.2 * fb, f_des[2] / fz_share);
    /* The amplitude that gives f_mag, from the force seen at the amplitude
     * it was made with (the same as fl->amp without a delay). */
    double step = delay == 0 ? AMP_GAIN * fl->amp * (sqrt(f_mag / fb) - 1.0)
                             : AMP_GAIN * (fl->seen_amp[delay] * sqrt(f_mag / fb) - fl->amp);
    step = fmin(AMP_STEP, fmax(-AMP_STEP, step));
    fl->amp = fmin(AMP_MAX, fmax(AMP_MIN, fl->amp + step));
}

/* The individual's hover knobs at the controller's amplitude, moved by the
 * sequence's random walks (and the asymmetry of a saccade). */
static void perturbed_knobs(const flight *fl, const bem_sim_params *p, const insect_model *im,
                            wing_knobs *k)
{
    const double *ou = fl->ou;
    *k = im->base;
    const double d_amp = ou_sd[OU_DAMP] * ou[OU_DAMP] -
                         (fl->sg.mode == BEM_SIM_SACCADE ? fl->sg.turn_sign * TURN_ASYM : 0.0);
    const double d_phi = ou_sd[OU_DPHI] * ou[OU_DPHI];
    const double d_pitch = ou_sd[OU_DPITCH] * ou[OU_DPITCH];
    for (int s = 0; s < 2; s++) {
        const double half = s == 0 ? 0.5 : -0.5;
        k->amp[s] = fl->amp + half * d_amp;
        k->phi_mean[s] += ou_sd[OU_PHI] * ou[OU_PHI] + half * d_phi;
        k->pitch[s] += ou_sd[OU_PITCH] * ou[OU_PITCH] + half * d_pitch;
    }
    k->theta_mean += ou_sd[OU_THETA] * ou[OU_THETA];
    k->dev_ratio *= 1.0 + ou_sd[OU_DEV] * ou[OU_DEV];
    k->flip += ou_sd[OU_FLIP] * ou[OU_FLIP];
    k->twist += p->twist_sd * ou_sd[OU_TWIST] * ou[OU_TWIST] + fl->twist_jitter;
}

/* Predictor of the acceleration: the last wingbeat's force (body axes, at
 * this wingbeat's attitude; the insect's hover force at the start), scaled
 * as A^2 for the new amplitude, plus this wingbeat's noise. */
static void predict_acceleration(flight *fl, const bem_sim_insect *in, const insect_model *im,
                                 size_t n, double T, double amp_prev, const double noise_b[3])
{
    const body_motion *bm = &fl->bm;
    double att[3], fb_pred[3], f[3];
    for (int i = 0; i < 3; i++) {
        att[i] = bm->ang[i] + fl->mean_s * bm->rate[i] * T;
        fb_pred[i] = (n == 0 ? im->f_body[i] : fl->f_body[i]) * (fl->amp * fl->amp) /
                         (amp_prev * amp_prev) +
                     noise_b[i];
    }
    bem_sim_body_to_lab(att, fb_pred, f);
    for (int i = 0; i < 3; i++) fl->a[i] = f[i] / (in->mass * MN);
    fl->a[2] -= BEM_G0;
}

/* The solved wingbeat's record, and the start of the next: x(1), x'(1). */
static void finish_wingbeat(flight *fl, const bem_sim_params *p, bem_sim_wingbeat *w,
                            const double *coef, double T, const double f[3])
{
    for (int i = 0; i < 3; i++) {
        w->f_meas[i] = w->sums.fmeas[i];
        w->noise[i] = w->f_meas[i] - f[i];
        w->v_mean[i] = fl->bm.v[i] + fl->a[i] * T * fl->mean_s;
        for (int q = 0; q < BEM_MAX_EFFECTS; q++)
            w->effect_force[q][i] =
                q < p->n_effects
                    ? p->strength[q] * (w->sums.extra[q][0][i] + w->sums.extra[q][1][i])
                    : 0.0;
    }
    bem_lab_to_body(w->sums.att_mean, f, fl->f_body);
    for (int i = 0; i < 3; i++) {
        const double *c = coef + bem_sim_var_offset[BEM_VAR_X + i];
        fl->bm.x[i] = c[0] + c[3] + c[4];
        fl->bm.v[i] = (c[3] + 2.0 * c[4]) / T;
        const double *e = coef + bem_sim_var_offset[BEM_VAR_YAW + i];
        fl->bm.ang[i] = e[0] + e[3] + e[4];
        fl->bm.rate[i] = (e[3] + 2.0 * e[4]) / T;
    }
}

/* Measurement noise on the wing angles of the table, after the truth. */
static void add_kin_noise(flight *fl, const bem_sim_params *p, double *coef)
{
    if (p->kin_noise > 0.0)
        for (int v = BEM_VAR_PHI_R; v < BEM_NVAR; v++) {
            const int K = bem_var_default_order((bem_var)v);
            double *c = coef + bem_sim_var_offset[v];
            for (int j = 0; j <= 2 * K; j++) c[j] += p->kin_noise * bem_sim_rng_normal(&fl->rq);
        }
}

bem_status bem_sim_gen_sequence(const bem_sim_params *p_all, bem_sim_data *d,
                                const insect_model *ims, double tol, bem_engine *eng, size_t si,
                                bem_error *err)
{
    const bem_sim_sequence *sq = &d->seq[si];
    /* The truth of this sequence: its insect's own coefficients. */
    bem_sim_params own = *p_all;
    own.c_pa = d->insect[sq->insect].c_pa;
    own.c_d0 = d->insect[sq->insect].c_d0;
    const bem_sim_params *p = &own;
    const bem_sim_insect *in = &d->insect[sq->insect];
    const insect_model *im = &ims[sq->insect];
    flight fl;
    flight_start(&fl, p, in, im, si);
    /* The sequence's own quasi-steady coefficients (truncated at +/-3 sd, so
     * that they stay positive). */
    bem_sim_params ps = *p;
    if (p->coef_seq_sd > 0.0) {
        rng rc;
        bem_sim_rng_seed(&rc, p->seed, RNG_COEF, si);
        const double g = bem_sim_rng_trunc_normal(&rc, 1.0, p->coef_seq_sd, 1.0 - 3.0 * p->coef_seq_sd,
                                                  1.0 + 3.0 * p->coef_seq_sd);
        ps.c_pa *= g;
        ps.c_d0 *= g;
    }
    for (size_t n = 0; n < sq->n; n++) {
        bem_sim_wingbeat *w = &d->wb[sq->first + n];
        double *coef = d->coef + (sq->first + n) * (size_t)bem_sim_var_offset[BEM_NVAR];
        if (n > 0) flight_advance(&fl, p);
        const double period_ms = 1e3 / (fl.f_seq + ou_sd[OU_FREQ] * fl.ou[OU_FREQ]);
        const double T = from_ms(period_ms);
        const double amp_prev = fl.amp;
        observe(&fl, n, p->control_delay);
        steer(&fl, in, p->control_delay);
        wing_knobs k;
        perturbed_knobs(&fl, p, im, &k);
        bem_wingbeat *wb = &w->wb;
        memset(wb, 0, sizeof *wb);
        wb->period = T;
        wb->mass = in->mass;
        wb->rho = p->rho;
        wb->length = in->length;
        memcpy(wb->hinge, im->hinge, sizeof wb->hinge);
        bem_sim_wingbeat_views(wb, coef);
        bem_sim_write_wings(coef, &k);
        const double noise_b[3] = {fl.noise_scale * p->noise_sd[0] * fl.noise_state[0],
                                   fl.noise_scale * p->noise_sd[1] * fl.noise_state[1],
                                   fl.noise_scale * p->noise_sd[2] * fl.noise_state[2]};
        predict_acceleration(&fl, in, im, n, T, amp_prev, noise_b);
        memcpy(fl.bm.a, fl.a, sizeof fl.a);
        bem_sim_write_body(coef, &fl.bm, T);
        double f[3], noise_lab[3], mismatch = 0.0;
        int evals = 0;
        bem_status st = bem_sim_solve_acceleration(eng, &ps, wb, coef, noise_b, tol, &fl.sv, fl.a, &w->sums,
                                           f, noise_lab, &evals, &mismatch, err);
        if (st != BEM_OK) return bem_error_prefix(err, st, "sequence %zu, wingbeat %zu", si + 1, n + 1);
        w->insect = sq->insect;
        w->sequence = (int)si;
        w->wingbeat = (int)n + 1;
        w->mode = fl.sg.mode;
        w->period_ms = period_ms;
        /* as the figures and the covariates measure it: peak-to-peak phi */
        w->amplitude = 0.5 * (bem_stroke_amplitude(wb, 0) + bem_stroke_amplitude(wb, 1));
        w->evaluations = evals;
        w->mismatch = mismatch;
        memcpy(w->f_true, f, sizeof f);
        memcpy(w->noise_body, noise_b, sizeof noise_b);
        finish_wingbeat(&fl, p, w, coef, T, f);
        add_kin_noise(&fl, p, coef);
    }
    return BEM_OK;
}
