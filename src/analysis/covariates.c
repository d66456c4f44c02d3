/* The per-wingbeat covariates of diagnose (covariates.h): their names, the
 * flight phase, and their evaluation from a wingbeat history. */
#include <math.h>
#include <stdlib.h>

#include "bemfit/analysis/covariates.h"
#include "bemfit/engine/effects.h"
#include "bemfit/kin/harmonic.h"
#include "bemfit/kin/kinematics.h"
#include "bemfit/core/constants.h"


/* Column names of the covariates, each with its definition, and the axis
 * label (words and unit) of figures. */
static const struct {
    const char *name, *label;
} cov_info[BEM_NCOV] = {
    /* peak-to-peak stroke angle phi (bem_stroke_amplitude), mean of both wings */
    [BEM_COV_STROKE_AMP] = {"stroke_amplitude_deg", "Stroke amplitude (deg)"},
    /* stroke amplitude of the right wing minus the left */
    [BEM_COV_STROKE_ASYM] = {"stroke_asymmetry_deg", "Stroke amplitude, right \xe2\x88\x92 left (deg)"},
    /* distance between the wing tips at s = 0 (start of the downstroke), in mean chords */
    [BEM_COV_TIP_SEP_DOWN] = {"tip_separation_down", "Tip separation, downstroke start (mean chords)"},
    /* distance between the wing tips at the start of the upstroke (maximum mean stroke
     * angle, refined between samples), in mean chords */
    [BEM_COV_TIP_SEP_UP] = {"tip_separation_up", "Tip separation, upstroke start (mean chords)"},
    /* wingbeat frequency 1/T */
    [BEM_COV_FREQ] = {"frequency_hz", "Wingbeat frequency (Hz)"},
    /* magnitude of the mean body velocity over the wingbeat, m/s */
    [BEM_COV_SPEED] = {"speed_ms", "Flight speed (m/s)"},
    /* J = |V| / (2 Phi f R), Phi the stroke amplitude in rad */
    [BEM_COV_ADVANCE] = {"advance_ratio", "Advance ratio J (dimensionless)"},
    /* vertical (lab Z) component of the mean body velocity, m/s */
    [BEM_COV_CLIMB] = {"climb_ms", "Climb rate (m/s)"},
    /* mean magnitude of the body angular velocity, deg/s */
    [BEM_COV_BODY_RATE] = {"body_rate_degs", "Body angular rate (deg/s)"},
    /* mean d(yaw)/dt, deg/s (positive: nose turning right) */
    [BEM_COV_YAW_RATE] = {"yaw_rate_degs", "Yaw rate (deg/s)"},
    /* |d omega/dt| at mid-span at both stroke reversals, mean of both wings, deg/s */
    [BEM_COV_PITCH_RATE_REV] = {"pitch_rate_reversal_degs", "Wing pitch rate at the reversals (deg/s)"},
    /* mean angle of attack of element-steps weighted by |L+D| */
    [BEM_COV_ALPHA_MEAN] = {"alpha_mean_deg", "Force-weighted mean \xce\xb1 (deg)"},
    /* 90th percentile of the |L+D|-weighted angle of attack */
    [BEM_COV_ALPHA_PEAK] = {"alpha_p90_deg", "Force-weighted 90th percentile of \xce\xb1 (deg)"},
    /* share of |L+D| produced at alpha > 45 deg */
    [BEM_COV_SHARE_ABOVE_45] = {"share_above_45", "Share of the force at \xce\xb1 > 45\xc2\xb0 (fraction)"},
    /* mean body pitch over the N_t samples */
    [BEM_COV_PITCH] = {"body_pitch_deg", "Body pitch (deg)"},
    /* mean body roll over the N_t samples */
    [BEM_COV_ROLL] = {"body_roll_deg", "Body roll (deg)"},
};

const char *bem_covariate_name(bem_covariate c) { return cov_info[c].name; }

const char *bem_covariate_label(bem_covariate c) { return cov_info[c].label; }

static const char *const phase_names[BEM_NPHASE] = {"hover", "forward", "climb", "descent", "turn"};
const char *bem_phase_name(bem_phase p) { return phase_names[p]; }

bem_phase bem_flight_phase(const double cov[BEM_NCOV])
{
    if (fabs(cov[BEM_COV_YAW_RATE]) > 200.0) return BEM_PHASE_TURN;
    if (cov[BEM_COV_CLIMB] > 0.2) return BEM_PHASE_CLIMB;
    if (cov[BEM_COV_CLIMB] < -0.2) return BEM_PHASE_DESCENT;
    if (cov[BEM_COV_SPEED] > 0.3) return BEM_PHASE_FORWARD;
    return BEM_PHASE_HOVER;
}

struct bem_covariates {
    bem_engine *engine;
    double mean_chord_hat;
    int n_t;
    bem_sampler *sampler; /* the engine's steps, whose harmonics are table look-ups */
    bem_history_step *steps;
};

bem_covariates *bem_covariates_new(bem_engine *engine, double mean_chord_hat, bem_error *err)
{
    bem_covariates *cv = calloc(1, sizeof *cv);
    if (cv) {
        cv->engine = engine;
        cv->mean_chord_hat = mean_chord_hat;
        cv->n_t = bem_engine_options(engine)->n_t;
        cv->sampler = bem_sampler_new(cv->n_t);
        cv->steps = malloc((size_t)cv->n_t * sizeof *cv->steps);
    }
    if (!cv || !cv->sampler || !cv->steps) {
        bem_covariates_free(cv);
        bem_error_set(err, BEM_ERR_NOMEM, "out of memory for the covariates");
        return NULL;
    }
    return cv;
}

void bem_covariates_free(bem_covariates *cv)
{
    if (!cv) return;
    bem_sampler_free(cv->sampler);
    free(cv->steps);
    free(cv);
}

/* |vee(dR/dt R^T)|: the magnitude of the body angular velocity. */
static double angular_speed(const bem_rot *r)
{
    double w[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            w[3 * i + j] = r->d1[3 * i] * r->r[3 * j] + r->d1[3 * i + 1] * r->r[3 * j + 1] +
                           r->d1[3 * i + 2] * r->r[3 * j + 2];
    return sqrt(w[7] * w[7] + w[2] * w[2] + w[3] * w[3]);
}

bem_status bem_covariates_eval(bem_covariates *cv, const bem_wingbeat *wb, double c_pa,
                               double c_d0, double out[BEM_NCOV], bem_error *err)
{
    const int n_t = cv->n_t;
    bem_element_state est;
    bem_element_state_wingbeat(&est, wb, cv->mean_chord_hat, n_t);
    double body_rate = 0, yaw_rate = 0, att[3] = {0};
    bem_kin blk[BEM_SAMPLER_BLOCK];
    for (int tau = 0; tau < n_t; tau++) {
        const bem_kin *k = bem_kin_step(wb, cv->sampler, tau, 0, BEM_NVAR, blk);
        bem_body_state b;
        bem_body_state_from(k, 0, &b);
        body_rate += angular_speed(&b.rb) / n_t;
        yaw_rate += k->q[BEM_VAR_YAW][1] / n_t;
        for (int i = 0; i < 3; i++) att[i] += k->q[BEM_VAR_YAW + i][0] / n_t;
    }
    /* deg, as every other covariate angle; J below wants radians */
    const double amp_r = bem_stroke_amplitude(wb, 0), amp_l = bem_stroke_amplitude(wb, 1);
    const double amp = 0.5 * (amp_r + amp_l) * BEM_DEG, f = 1.0 / wb->period;
    const double *v = est.v_body, speed = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    out[BEM_COV_STROKE_AMP] = amp / BEM_DEG;
    out[BEM_COV_STROKE_ASYM] = amp_r - amp_l;
    out[BEM_COV_TIP_SEP_DOWN] = est.tip_sep[0];
    out[BEM_COV_TIP_SEP_UP] = est.tip_sep[1];
    out[BEM_COV_FREQ] = f;
    out[BEM_COV_SPEED] = speed;
    out[BEM_COV_ADVANCE] = amp > 0 ? speed / (2.0 * amp * f * wb->length) : (double)NAN;
    out[BEM_COV_CLIMB] = v[2];
    out[BEM_COV_BODY_RATE] = body_rate / BEM_DEG;
    out[BEM_COV_YAW_RATE] = yaw_rate / BEM_DEG;
    out[BEM_COV_PITCH] = att[1] / BEM_DEG;
    out[BEM_COV_ROLL] = att[2] / BEM_DEG;
    /* Mid-span pitch rate at the two reversals, s = 0 and s_up. */
    double prate = 0.0;
    const double rev[2] = {0.0, est.s_up};
    for (int r = 0; r < 2; r++) {
        bem_kin k;
        bem_kin_eval(wb, rev[r], &k);
        for (int side = 0; side < 2; side++) {
            const int o0 = side ? BEM_VAR_OMEGA0_L : BEM_VAR_OMEGA0_R;
            const int orr = side ? BEM_VAR_OMEGAR_L : BEM_VAR_OMEGAR_R;
            prate += fabs(k.q[o0][1] + 0.5 * k.q[orr][1]) / 4.0;
        }
    }
    out[BEM_COV_PITCH_RATE_REV] = prate / BEM_DEG;
    bem_alpha_hist h;
    bem_status st = bem_engine_history(cv->engine, wb, c_pa, c_d0, 0, cv->steps, &h, err);
    if (st != BEM_OK) return st;
    double mean = 0.0, above = 0.0, cum = 0.0, p90 = (double)NAN;
    for (int bin = 0; bin < BEM_ALPHA_BINS; bin++) {
        mean += (bin + 0.5) * h.weight[bin];
        if (bin >= 45) above += h.weight[bin];
        if (isnan(p90) && (cum += h.weight[bin]) >= 0.9 * h.total) p90 = bin + 1.0;
    }
    out[BEM_COV_ALPHA_MEAN] = h.total > 0 ? mean / h.total : (double)NAN;
    out[BEM_COV_ALPHA_PEAK] = p90;
    out[BEM_COV_SHARE_ABOVE_45] = h.total > 0 ? above / h.total : (double)NAN;
    return BEM_OK;
}
