/*
 * Point kinematics in the lab frame (MODEL.md §5).
 *
 * The evaluated kinematic variables of one instant are a bem_kin: every
 * variable with its first and second time derivative, in SI units and
 * radians. From them, bem_body_state and bem_wing_state hold the rotations
 * (with derivatives) shared by all blade elements of that instant, and
 * bem_point_kinematics gives position, velocity and acceleration of any
 * point of a wing exactly, through the chain rule on the rotation products.
 */
#ifndef BEMFIT_KINEMATICS_H
#define BEMFIT_KINEMATICS_H

#include "bemfit/kin/harmonic.h"
#include "bemfit/kin/rotation.h"
#include "bemfit/kin/wingbeat.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The angles whose sine and cosine an instant carries, for the rotations
 * of the fast kernel: body attitude and both wings' stroke angles. */
#define BEM_KIN_TRIG_FIRST BEM_VAR_YAW
#define BEM_KIN_NTRIG (BEM_VAR_THETA_L - BEM_VAR_YAW + 1)

/* q[v][0..2]: value, d/dt, d2/dt2 of variable v; m, m/s, m/s^2 or rad, rad/s,
 * rad/s^2. sn[i], cs[i]: bem_sincos of q[BEM_KIN_TRIG_FIRST + i][0]. */
typedef struct {
    double q[BEM_NVAR][3];
    double sn[BEM_KIN_NTRIG], cs[BEM_KIN_NTRIG];
} bem_kin;

static inline void bem_kin_sincos(const bem_kin *k, int v, double *s, double *c)
{
    *s = k->sn[v - BEM_KIN_TRIG_FIRST];
    *c = k->cs[v - BEM_KIN_TRIG_FIRST];
}

/* The kinematics of wb at normalised time s (any real s), MODEL.md §3. */
void bem_kin_eval(const bem_wingbeat *wb, double s, bem_kin *k);

/* The variables v0..v0+nv-1 of wb at the m <= BEM_SAMPLER_BLOCK grid steps
 * t0..t0+m-1 of a sampler (s = tau / n_t) into k[0..m-1] (the rest of each
 * k is left alone): bem_sampler_eval_block's values in the units of
 * bem_kin_eval, with the sines and cosines of the angles among them. */
void bem_kin_sample_block(const bem_wingbeat *wb, const bem_sampler *sm, int t0, int m, int v0,
                          int nv, bem_kin *k);
/* The same at step tau, for a loop over the steps from 0 in order: sampled
 * into blk a block of steps at a time, the block's k returned. */
const bem_kin *bem_kin_step(const bem_wingbeat *wb, const bem_sampler *sm, int tau, int v0, int nv,
                            bem_kin blk[BEM_SAMPLER_BLOCK]);

typedef struct {
    double x[3], dx[3], ddx[3]; /* body centroid X_b and derivatives, lab, m */
    bem_rot rb;                 /* body to lab R_b (MODEL.md §1) */
} bem_body_state;

/* Body state from evaluated kinematics. With no_body_motion the derivatives of
 * X_b and R_b are zero (MODEL.md §5 ablation). */
void bem_body_state_from(const bem_kin *k, int no_body_motion, bem_body_state *b);
/* The body state of an instant whose attitude is that of `of` and whose
 * translation is k's (k needs only the translation's variables): of's
 * rotation with k's centroid, bitwise bem_body_state_from of that instant. */
void bem_body_state_moved(const bem_kin *k, int no_body_motion, const bem_body_state *of,
                          bem_body_state *b);

typedef struct {
    bem_rot stroke;        /* Rz(-phi) Rx(-theta), MODEL.md §2 */
    double omega0[3];      /* omega0 and its derivatives, rad */
    double omegar[3];      /* omegar (root-to-tip twist) and its derivatives, rad */
} bem_wing_state;

void bem_wing_state_from(const bem_kin *k, bem_side side, bem_wing_state *w);

/* omega(r_hat) = omega0 + omegar r_hat and its derivatives (MODEL.md §2); with
 * flat_plate the mid-span value r_hat = 1/2 is used at every element. */
void bem_wing_pitch(const bem_wing_state *w, double r_hat, int flat_plate, double omega[3]);

/* Lab-frame kinematics of the wing point at span r and chordwise offset xc
 * (wing-frame position r e_s + xc e_c, m; xc = x_LE - f c) for local pitch
 * omega (rad, with derivatives):
 *   P = X_b + R_b (h + S W q),  v = dP/dt,  a = d2P/dt2     (MODEL.md §5)
 * and the lab-frame chord axis e_c and normal n of the element at that pitch.
 * Any output pointer may be NULL. */
void bem_point_kinematics(const bem_body_state *b, const bem_wing_state *w, bem_side side,
                          const double hinge_r[3], double r, double xc, const double omega[3],
                          double p[3], double v[3], double a[3], double e_c[3], double n[3]);

#ifdef __cplusplus
}
#endif
#endif
