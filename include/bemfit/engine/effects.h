/*
 * Hidden physical effects as regressors (docs/effects.md).
 *
 * The two-coefficient model of MODEL.md §7 leaves out effects that real
 * wings show. Each effect of this catalogue is written as a *regressor*: a
 * force per unit strength, evaluated per blade element and time step (or
 * once per wingbeat for body-level effects) and stroke-averaged exactly like
 * Sigma_Pa (mean over the N_t steps, sum over the elements and both wings):
 *
 *   Sigma_e = (1/N_t) sum_tau sum_i sigma_e(element i, step tau)      (mN)
 *
 * so that a truth force with hidden effects is
 *
 *   F = C_Pa Sigma_Pa + C_D0 Sigma_D0 + Sigma_A + sum_e strength_e Sigma_e
 *
 * and a fit with Sigma_e as an extra column estimates strength_e. The engine
 * (blade.h, bem_engine_set_effects) evaluates the regressors inside its
 * element loop; the simulator (simulate.h) uses them for its truth and the
 * diagnostics use the same code to look for them.
 *
 * The per-element functions read one bem_element_state, which holds the
 * kinematic state of one element at one step. It is filled in four layers,
 * each by its own function so that a caller does each piece of work once:
 * per wingbeat, per time step, per wing, per element. Everything is in SI
 * units and radians, lab axes, and every function returns forces in N.
 * Nothing here allocates; all functions are thread safe.
 */
#ifndef BEMFIT_EFFECTS_H
#define BEMFIT_EFFECTS_H

#include "bemfit/core/constants.h"
#include "bemfit/kin/kinematics.h"
#include "bemfit/kin/wingbeat.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    BEM_EFFECT_CLAPFLING = 0, /* clap-and-fling lift gain early in the downstroke */
    BEM_EFFECT_ROTATIONAL,    /* rotational circulation, Sane & Dickinson (2002) */
    BEM_EFFECT_LEV,           /* leading-edge-vortex lift, Polhamus analogy */
    BEM_EFFECT_WAGNER,        /* delayed circulation after stroke reversal */
    BEM_EFFECT_BODYDRAG,      /* drag of the body, -k |V| V */
    BEM_EFFECT_AMSCALE,       /* added mass scaled by (1 + strength) */
    BEM_EFFECT_COUNT
} bem_effect_id;

/* Effects one engine evaluates at most (each catalogue entry once). */
#define BEM_MAX_EFFECTS BEM_EFFECT_COUNT

typedef enum {
    BEM_EFFECT_ELEMENT,  /* a force per element and step, summed like sigma_Pa */
    BEM_EFFECT_WINGBEAT  /* one force per wingbeat from body-level variables */
} bem_effect_level;

typedef struct {
    const char *name;         /* as on the command line: "clapfling" */
    bem_effect_level level;
    const char *strength_unit;/* "1" for dimensionless */
    double realistic;         /* a realistic strength (docs/effects.md says why) */
    int sign;                 /* the sign of the strength its physics predicts: +1, -1, or
                               * 0 when either sign is physical (docs/effects.md) */
    const char *summary;      /* one line, with the equation */
} bem_effect_info;

/* Catalogue entry of id (NULL when out of range). */
const bem_effect_info *bem_effect_info_of(bem_effect_id id);
/* The id named name, or -1. */
int bem_effect_lookup(const char *name);

/* ---- constants of the effect models (docs/effects.md) ---- */

/* Pressure coefficient that effects acting on the pressure force are scaled
 * by, so that their strength is a fraction of that force (the paper's C_Pa). */
#define BEM_EFFECT_CPA_REF BEM_PAPER_C_PA
/* Clap-and-fling: decay length of the gain in wing-tip separation, mean
 * chords; decay time of the fling transient as a fraction of the downstroke;
 * and the normalisation that makes the strength the stroke-averaged gain of
 * the vertical pressure force of the standard hovering wingbeat (data/hover.csv,
 * 100 steps, 20 elements) at zero separation. */
#define BEM_CLAPFLING_DECAY_CHORDS 1.0
#define BEM_CLAPFLING_DECAY_DOWNSTROKE 0.2
#define BEM_CLAPFLING_NORM 0.045407735670363027
/* Jones' approximation of the Wagner function. */
#define BEM_WAGNER_A1 0.165
#define BEM_WAGNER_B1 0.0455
#define BEM_WAGNER_A2 0.335
#define BEM_WAGNER_B2 0.3

/*
 * The kinematic state of one blade element at one time step.
 *
 * Stroke reversals: the downstroke starts at s = 0 (MODEL.md §3) and the
 * upstroke at s_up, the phase of the maximum of the mean stroke angle
 * (phi_R + phi_L)/2 over the wingbeat. The wing tip is the outer end of the
 * hinge-to-tip axis, r = R on the span axis (MODEL.md §4), whatever the pitch.
 */
typedef struct {
    /* -- wingbeat: bem_element_state_wingbeat -- */
    double period;         /* T, s */
    double rho;            /* air density, kg m^-3 */
    double length;         /* wing length R, m */
    double mean_chord;     /* mean chord c_bar of the wing shape, m */
    double s_up;           /* phase of the upstroke start, in (0, 1) */
    double tip_sep[2];     /* distance between the two wing tips at the start of the
                            * downstroke [0] and of the upstroke [1], in mean chords */
    double phi_rev[2][2];  /* stroke angle of wing [side] at the start of the
                            * downstroke [.][0] and of the upstroke [.][1], rad */
    double v_body[3];      /* mean body velocity over the N_t samples, lab, m/s */
    int wagner;            /* 1: the element layer forms wagner_e, for a caller whose terms
                            * include Wagner ones (bem_term_is_wagner); the wingbeat layer
                            * sets 0, so that other callers pay nothing */
    /* -- time step: bem_element_state_step -- */
    double s, t;           /* phase s_tau and time since the wingbeat start, s */
    int downstroke;        /* 1 when s < s_up */
    double t_rev;          /* time since the last stroke reversal, s */
    double omega_body[3];  /* body angular velocity, lab, rad/s */
    double fling;          /* clap-and-fling envelope of the step: exp(-tip_sep[0] / d_cf)
                            * exp(-(s / s_up) / x_cf) in the downstroke, 0 in the upstroke */
    /* -- wing: bem_element_state_wing -- */
    bem_side side;
    double phi[3], theta[3]; /* stroke and deviation angle, rad, with d/dt and d2/dt2 */
    double e_s[3];         /* span axis, lab */
    double spin;           /* the part of pitch_rate shared by the wing's elements:
                            * phi' sin theta + S omega_body . e_s, rad/s */
    /* -- element: bem_element_state_element -- */
    double r, r_hat, dr, c;/* span position, r/R, element width, chord; m */
    double omega[3];       /* local pitch omega(r_hat) (MODEL.md §2), rad, with derivatives */
    double e_c[3], n[3];   /* chord axis and ventral normal at the local pitch, lab */
    double w_c, w_n;       /* relative air velocity w = -v(f_q) along e_c and n, m/s */
    double a_n;            /* acceleration of the added-mass point (f_a), along n, m/s^2 */
    double u[3], U;        /* w without its span component, and its magnitude; the
                            * angle of attack is bem_element_state_alpha */
    double pitch_rate;     /* Omega: angular velocity of the wing, lab, about the
                            * pitch-up axis n x e_c (= e_s on the right wing, -e_s
                            * on the left, so both wings share one sign), rad/s */
    double sigma_pa[3];    /* 1/2 rho c dr U w_n n (MODEL.md §6), N */
    double wagner_e[2];    /* with wagner: exp(-B1 tau), exp(-B2 tau) at the element's tau,
                            * which every Wagner term of the element shares */
} bem_element_state;

/* Wingbeat layer: T, rho, R, c_bar = mean_chord_hat R, the reversal phases,
 * the tip separations and stroke angles at the reversals, and the mean body
 * velocity over the n_t samples s = tau/n_t (its discrete mean, as F_meas). */
void bem_element_state_wingbeat(bem_element_state *st, const bem_wingbeat *wb,
                                double mean_chord_hat, int n_t);
/* The same for wb, a wingbeat that differs from the one of the wingbeat
 * layer of `of` in its body translation alone (such as its frozen copy,
 * bem_wingbeat_frozen): of's layer with wb's own mean body velocity, which
 * is all the translation enters; bitwise bem_element_state_wingbeat's. */
void bem_element_state_wingbeat_moved(bem_element_state *st, const bem_element_state *of,
                                      const bem_wingbeat *wb, int n_t);
/* Time-step layer at phase s from the body state b of that step. The body
 * angular velocity is the vector of dR_b/dt R_b^T; under the no-body-motion
 * ablation b carries dR_b/dt = 0, and so does it. */
void bem_element_state_step(bem_element_state *st, const bem_body_state *b, double s);
/* Wing layer: the wing's stroke and deviation angles and its span axis. */
void bem_element_state_wing(bem_element_state *st, const bem_kin *k, const bem_body_state *b,
                            bem_side side);
/* The Wagner exponentials of elements k < m at span coordinates r_hat[k]
 * and chords / R c_hat[k], of the wing and step that st holds, all in one
 * call (bem_exp_n): exp(-B1 tau) and exp(-B2 tau) of element k at e[2 k]
 * and e[2 k + 1], x being 2 m of scratch. Nothing without st->wagner. */
void bem_element_state_wagner(const bem_element_state *st, const double *r_hat,
                              const double *c_hat, size_t m, double *restrict x,
                              double *restrict e);
/* Element layer from what a blade-element kernel computes: span coordinate,
 * chord / R, width, local pitch with derivatives, axes (lab), w_c, w_n and
 * the normal acceleration a(f_a).n, and with wagner set the element's two
 * exponentials from bem_element_state_wagner. Forms u, U, sigma_Pa and the
 * pitch rate
 *
 *   Omega = d omega/dt + (d phi/dt) sin theta + S omega_body . e_s,
 *
 * S = +1 right, -1 left: the wing's angular velocity relative to the body is
 * -phi' e_Z' + Rz(-phi)(-theta' e_X) + W (omega' e_Y) (MODEL.md §2), whose
 * e_s component is omega' + phi' sin theta (the deviation axis is normal to
 * e_s), and the left wing, a mirror image, turns the other way about its
 * own e_s. */
void bem_element_state_element(bem_element_state *st, double r_hat, double c_hat, double dr,
                               const double omega[3], const double e_c[3], const double n[3],
                               double w_c, double w_n, double a_n, const double wagner_e[2]);
/* Angle of attack atan2(|w_n|, |w_c|) of the element, rad, 0..pi/2 (MODEL.md
 * §6). Not stored in the state: no regressor of the catalogue needs it, and
 * the arctangent would be a third of the cost of filling the element layer. */
double bem_element_state_alpha(const bem_element_state *st);

/* ---- the regressors: force per unit strength, N, lab axes ----
 * docs/effects.md gives each equation with its source and units. */

/* Clap-and-fling (Lehmann et al. 2005): a gain on the pressure force early
 * in the downstroke that decays with the tip separation d = tip_sep[0]:
 *   sigma = (C_ref / N_cf) exp(-d / d_cf) exp(-(s / s_up) / x_cf) sigma_Pa,
 * downstroke only; strength = fractional gain at zero separation. */
void bem_effect_clapfling(const bem_element_state *st, double f[3]);
/* Rotational circulation (Sane & Dickinson 2002), normal to the wing:
 *   sigma = -rho U Omega c^2 dr n;  strength C_rot (dimensionless). */
void bem_effect_rotational(const bem_element_state *st, double f[3]);
/* Leading-edge-vortex lift, Polhamus' suction analogy, along the normal
 * component of the flow:
 *   sigma = 1/2 rho U^2 c dr sin^2(alpha) cos(alpha) sign(w_n) n
 *         = 1/2 rho c dr |w_n| w_n |w_c| / U n;  strength K_v. */
void bem_effect_lev(const bem_element_state *st, double f[3]);
/* Wagner delay of circulation after each stroke reversal, Jones'
 * approximation Phi(tau) = 1 - A1 e^{-B1 tau} - A2 e^{-B2 tau} with tau the
 * distance travelled since the reversal in semichords, 2 r |phi - phi_rev| / c:
 *   sigma = C_ref (Phi(tau) - 1) sigma_Pa;  strength 1 = the full effect. */
void bem_effect_wagner(const bem_element_state *st, double f[3]);
/* Added mass: sigma_A itself, -(pi/4) rho c^2 dr a_n n; strength = scale - 1. */
void bem_effect_amscale(const bem_element_state *st, double f[3]);
/* The element effects of the catalogue a chunk of elements at a time:
 * every one is a factor times the element's normal n (lab) or its
 * sigma_Pa (bem_effect_on_sigma_pa). b holds the fields the element layer
 * would, per element k < m (r, c in m; wagner_e at 2k, 2k + 1 with
 * st->wagner); st the wingbeat, step and wing layers. fac[k] n, or fac[k]
 * sigma_Pa, is then bem_effect_element's force at element k bitwise:
 * each factor is the scalar call's expression. */
typedef struct {
    double dr;
    const double *r, *c, *U, *w_n, *w_c, *a_n, *pitch_rate, *wagner_e;
} bem_element_block;
/* 1 for the effects bem_effect_factor_block evaluates (the element ones). */
int bem_effect_has_block(bem_effect_id id);
int bem_effect_on_sigma_pa(bem_effect_id id);
void bem_effect_factor_block(bem_effect_id id, const bem_element_state *st, size_t m,
                             const bem_element_block *b, double *restrict fac);
/* acc[a] += the sum over k < m of fac[k] v[a][k], a = 0, 1, 2: each sum in
 * the elements' order, as m forces added one at a time, the three advanced
 * together so that the loop is not bound by one add's latency. */
void bem_effect_add_block(size_t m, const double *fac, const double *const v[3], double acc[3]);
/* Body drag from the mean body velocity V of the wingbeat:
 *   F = -1e-3 |V| V  (N for V in m/s);  strength k in mN/(m/s)^2. */
void bem_effect_bodydrag(const double v_body[3], double f[3]);

/*
 * Shapes (docs/effects.md "Shapes"): variants of an effect with its
 * nonlinear shape parameters free, for the profiles of `bemfit diagnose`.
 *
 *   BEM_SHAPE_CLAPFLING  p = {envelope (0 exponential, 1 window), x, d}:
 *       C_ref exp(-d_down / d) E(s / s_up) sigma_Pa in the downstroke, with
 *       E(u) = exp(-u / x) or E(u) = [u < x]; strength = the fractional gain
 *       of the pressure force at zero separation where E = 1 (at the reversal
 *       for the exponential, throughout the window otherwise)
 *   BEM_SHAPE_WAGNER     p = {k}: C_ref (Phi(tau / k) - 1) sigma_Pa, the
 *       Wagner delay with its time (distance) constants scaled by k; k = 1 is
 *       the catalogue's wagner
 *   BEM_SHAPE_STALL      p = {alpha_s, rad}: the normal force beyond a stall
 *       angle, 1/2 rho U^2 c dr (sin alpha - sin alpha_s) sign(w_n) n where
 *       alpha > alpha_s, else 0; strength < 0 is a loss of force past stall
 */
typedef enum { BEM_SHAPE_NONE = 0, BEM_SHAPE_CLAPFLING, BEM_SHAPE_WAGNER, BEM_SHAPE_STALL } bem_shape_kind;
typedef struct {
    bem_shape_kind kind;
    double p[3];
} bem_effect_shape;
/* The regressor of a shaped effect at one element and step, N, lab. */
void bem_effect_shaped(const bem_effect_shape *sh, const bem_element_state *st, double f[3]);
/* The same in two parts, so that a step's many elements share the first:
 * the factor common to the step (clap-and-fling: its gain C_ref exp(-d_down
 * / d) E(s / s_up), 0 in the upstroke; stall: sin alpha_s; Wagner: m of
 * k = 2^m, with which the element's wagner_e give exp(-B tau / k) by m
 * square roots or -m squarings, NaN for a k they cannot serve), and the
 * element's regressor given it. bem_effect_shaped is the composition,
 * bitwise. *zero = 1 when the regressor is zero at every element of the
 * step (clap-and-fling outside its envelope). */
double bem_effect_shaped_step(const bem_effect_shape *sh, const bem_element_state *st, int *zero);
void bem_effect_shaped_at(const bem_effect_shape *sh, const bem_element_state *st, double k_step,
                          double f[3]);
/* The element regressors of n shapes of one kind, stall or Wagner (each
 * with a step factor that is a number), shape i having the step factor
 * ks[i], added to (fx[i], fy[i], fz[i]): bitwise n calls of
 * bem_effect_shaped_at summed, without a dispatch per shape (the element's
 * bem_effect_shaped_block below, or Wagner's direct exponentials without
 * the shared ones). */
void bem_effect_shaped_add(bem_shape_kind kind, const bem_element_state *st, int n,
                           const double *ks, double *restrict fx, double *restrict fy,
                           double *restrict fz);
/* The fields of a chunk of elements that shapes read, for a caller with
 * them in arrays and no state per element: per element k the chord c (m),
 * the flow w_n and U, the lab normal n and sigma_Pa sg by axis, the two
 * Wagner exponentials at we[2 k], we[2 k + 1] (NULL without them); the
 * elements' width dr (m). */
typedef struct {
    const double *c, *w_n, *U, *n[3], *sg[3], *we;
    double dr;
} bem_shape_block;
/* bem_effect_shaped_add for m elements at once, st giving the wingbeat
 * layer (rho): each shape's sum over the elements in their order, bitwise
 * m calls of it on the states the fields come from, with the factors in
 * lanes across the elements. Wagner shapes need the exponentials. */
void bem_effect_shaped_block(bem_shape_kind kind, const bem_element_state *st, size_t m,
                             const bem_shape_block *b, int n, const double *ks, double *restrict fx,
                             double *restrict fy, double *restrict fz);
/* 1 when the shape's element regressor is its step factor times sigma_Pa
 * (clap-and-fling), so that a step's sum over the elements is the factor
 * times the step's sum of sigma_Pa: one product instead of one per element. */
int bem_effect_shape_scales_pa(const bem_effect_shape *sh);
/* 1 when the shape's step factor depends on the step (clap-and-fling's
 * envelope); the others' are constants of the shape. */
int bem_effect_shape_step_varies(const bem_effect_shape *sh);

/* Jones' Wagner function Phi(tau), tau >= 0 in semichords. */
double bem_wagner_phi(double tau);

/* The regressor of effect id: per element for element-level effects (zero
 * for wingbeat-level ones), and per wingbeat for wingbeat-level effects
 * (zero for element-level ones). */
void bem_effect_element(bem_effect_id id, const bem_element_state *st, double f[3]);
void bem_effect_wingbeat(bem_effect_id id, const bem_element_state *st, double f[3]);

#ifdef __cplusplus
}
#endif
#endif
