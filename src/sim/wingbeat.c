/* Wingbeat coefficients built from a few kinematic knobs (make_hover.py's
 * parameters) and the body's motion: the standard hovering wingbeat and
 * every generated one (sim_internal.h). */
#include <math.h>
#include <string.h>

#include "bemfit/core/constants.h"
#include "sim_internal.h"

const double bem_sim_hover_hinge[3] = {1.0e-3, 1.9e-3, -1.2e-3}; /* m, right wing, body axes */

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

void bem_sim_hover_knobs(wing_knobs *k)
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

const int bem_sim_var_offset[BEM_NVAR + 1] = {0,  6,  12, 18, 24, 30,  36, 48,
                                             60, 72, 84, 100, 116, 132, BEM_SIM_NCOEF};

void bem_sim_wingbeat_views(bem_wingbeat *wb, double *coef)
{
    for (int v = 0; v < BEM_NVAR; v++) {
        wb->q[v].order = bem_var_default_order((bem_var)v);
        wb->q[v].coef = coef + bem_sim_var_offset[v];
    }
}

void bem_sim_write_body(double *coef, const body_motion *bm, double T)
{
    for (int i = 0; i < 3; i++) {
        double *c = coef + bem_sim_var_offset[BEM_VAR_X + i];
        memset(c, 0, 6 * sizeof *c);
        c[0] = bm->x[i];
        c[3] = bm->v[i] * T;
        c[4] = 0.5 * bm->a[i] * T * T;
        double *g = coef + bem_sim_var_offset[BEM_VAR_YAW + i];
        memset(g, 0, 6 * sizeof *g);
        g[0] = bm->ang[i];
        g[3] = bm->rate[i] * T;
        g[4] = 0.5 * bm->acc[i] * T * T;
    }
}

void bem_sim_write_wings(double *coef, const wing_knobs *k)
{
    double sq[6];
    square_wave(sq);
    for (int s = 0; s < 2; s++) {
        const bem_var vp = s ? BEM_VAR_PHI_L : BEM_VAR_PHI_R, vt = s ? BEM_VAR_THETA_L : BEM_VAR_THETA_R;
        const bem_var v0 = s ? BEM_VAR_OMEGA0_L : BEM_VAR_OMEGA0_R;
        const bem_var vr = s ? BEM_VAR_OMEGAR_L : BEM_VAR_OMEGAR_R;
        double *phi = coef + bem_sim_var_offset[vp], *theta = coef + bem_sim_var_offset[vt];
        double *om0 = coef + bem_sim_var_offset[v0], *omr = coef + bem_sim_var_offset[vr];
        memset(phi, 0, (size_t)(bem_sim_var_offset[vp + 1] - bem_sim_var_offset[vp]) * sizeof *phi);
        memset(theta, 0, (size_t)(bem_sim_var_offset[vt + 1] - bem_sim_var_offset[vt]) * sizeof *theta);
        memset(om0, 0, (size_t)(bem_sim_var_offset[v0 + 1] - bem_sim_var_offset[v0]) * sizeof *om0);
        memset(omr, 0, (size_t)(bem_sim_var_offset[vr + 1] - bem_sim_var_offset[vr]) * sizeof *omr);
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

void bem_sim_hover_wingbeat(bem_wingbeat *wb, double *coef)
{
    memset(wb, 0, sizeof *wb);
    memset(coef, 0, BEM_SIM_NCOEF * sizeof *coef);
    wb->period = from_ms(1e3 / HOVER_FREQ);
    wb->mass = from_mg(HOVER_MASS * 1e6);
    wb->rho = BEM_SIM_RHO;
    wb->length = from_mm(HOVER_LENGTH * 1e3);
    memcpy(wb->hinge, bem_sim_hover_hinge, sizeof wb->hinge);
    bem_sim_wingbeat_views(wb, coef);
    body_motion bm;
    memset(&bm, 0, sizeof bm);
    bm.ang[1] = HOVER_PITCH;
    bem_sim_write_body(coef, &bm, wb->period);
    wing_knobs k;
    bem_sim_hover_knobs(&k);
    bem_sim_write_wings(coef, &k);
}
