/*
 * Rotations and frames (MODEL.md §1-§2) with exact time derivatives.
 *
 * Matrices are 3x3, row-major, double m[9]. A "rotation with derivatives" is
 * the triple (R, dR/dt, d2R/dt2), which is all the chain rule of MODEL.md §5
 * needs: products of such triples are differentiated with the product rule.
 */
#ifndef BEMFIT_ROTATION_H
#define BEMFIT_ROTATION_H

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    double r[9];   /* R(t) */
    double d1[9];  /* dR/dt */
    double d2[9];  /* d2R/dt2 */
} bem_rot;

typedef enum { BEM_AXIS_X = 0, BEM_AXIS_Y = 1, BEM_AXIS_Z = 2 } bem_axis;

/* Active rotation about an axis by angle a (rad) whose rate and acceleration
 * are da, dda (rad/s, rad/s^2): Rx, Ry, Rz of MODEL.md §1. */
void bem_rot_axis(bem_axis axis, double a, double da, double dda, bem_rot *out);

/* out = A * B with derivatives by the product rule. out may not alias. */
void bem_rot_mul(const bem_rot *a, const bem_rot *b, bem_rot *out);

/* out = A * R_axis(a) with derivatives, R_axis as in bem_rot_axis: the same
 * as bem_rot_mul with that rotation, in a third of the operations, because
 * an axis rotation mixes only two columns. out may alias A. */
void bem_rot_mul_axis(const bem_rot *a, bem_axis axis, double angle, double rate, double accel,
                      bem_rot *out);
/* The same with the angle given by its cosine c and sine s. */
void bem_rot_mul_axis_cs(const bem_rot *a, bem_axis axis, double c, double s, double rate,
                         double accel, bem_rot *out);

/* Body to lab, R_b = F Rz(psi) Ry(chi) Rx(eta), F = diag(1,-1,-1) (MODEL.md §1).
 * Angles in rad, each with its first and second time derivative. */
void bem_rot_body(const double psi[3], const double chi[3], const double eta[3], bem_rot *out);
/* The same with the cosines c and sines s of psi, chi and eta given. */
void bem_rot_body_cs(const double psi[3], const double chi[3], const double eta[3],
                     const double c[3], const double s[3], bem_rot *out);
/* R_b alone from the angles (rad), bitwise bem_rot_body's r: for the many
 * callers that rotate a wingbeat's forces and need no rates. */
void bem_rot_body_matrix(double psi, double chi, double eta, double r[9]);

/* The part of the wing rotation W = Rz(-phi) Rx(-theta) Ry(omega) that does
 * not depend on the span position: Rz(-phi) Rx(-theta) (MODEL.md §2). */
void bem_rot_stroke(const double phi[3], const double theta[3], bem_rot *out);

/* y = M x and y = M^T x for 3x3 M and 3-vectors. y may not alias x. */
void bem_mat3_vec(const double m[9], const double x[3], double y[3]);
void bem_mat3t_vec(const double m[9], const double x[3], double y[3]);

#ifdef __cplusplus
}
#endif
#endif
