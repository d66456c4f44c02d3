/* Rotations and frames with exact time derivatives (rotation.h, MODEL.md
 * §1-§2). */
#include <math.h>
#include <string.h>

#include "bemfit/kin/rotation.h"

static void mat3_mul(const double a[9], const double b[9], double out[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

void bem_mat3_vec(const double m[9], const double x[3], double y[3])
{
    for (int i = 0; i < 3; i++) y[i] = m[3 * i] * x[0] + m[3 * i + 1] * x[1] + m[3 * i + 2] * x[2];
}

void bem_mat3t_vec(const double m[9], const double x[3], double y[3])
{
    for (int i = 0; i < 3; i++) y[i] = m[i] * x[0] + m[3 + i] * x[1] + m[6 + i] * x[2];
}

/* R(a), dR/da and d2R/da2 for the active rotations of MODEL.md §1, then the
 * chain rule: dR/dt = R_a da, d2R/dt2 = R_aa da^2 + R_a dda. */
void bem_rot_axis(bem_axis axis, double a, double da, double dda, bem_rot *out)
{
    const double c = cos(a), s = sin(a);
    double r[9] = {0}, ra[9] = {0}, raa[9] = {0};
    int i = (int)axis, j = (i + 1) % 3, k = (i + 2) % 3;
    /* Cyclic index order makes Rx, Ry and Rz one formula: in the (j, k)
     * plane the rotation is [[c, -s], [s, c]]. */
    r[3 * i + i] = 1.0;
    r[3 * j + j] = c;  r[3 * j + k] = -s;
    r[3 * k + j] = s;  r[3 * k + k] = c;
    ra[3 * j + j] = -s; ra[3 * j + k] = -c;
    ra[3 * k + j] = c;  ra[3 * k + k] = -s;
    raa[3 * j + j] = -c; raa[3 * j + k] = s;
    raa[3 * k + j] = -s; raa[3 * k + k] = -c;
    for (int m = 0; m < 9; m++) {
        out->r[m] = r[m];
        out->d1[m] = ra[m] * da;
        out->d2[m] = raa[m] * da * da + ra[m] * dda;
    }
}

void bem_rot_mul(const bem_rot *a, const bem_rot *b, bem_rot *out)
{
    double t1[9], t2[9], t3[9];
    mat3_mul(a->r, b->r, out->r);
    mat3_mul(a->d1, b->r, t1);
    mat3_mul(a->r, b->d1, t2);
    for (int m = 0; m < 9; m++) out->d1[m] = t1[m] + t2[m];
    mat3_mul(a->d2, b->r, t1);
    mat3_mul(a->d1, b->d1, t2);
    mat3_mul(a->r, b->d2, t3);
    for (int m = 0; m < 9; m++) out->d2[m] = t1[m] + 2.0 * t2[m] + t3[m];
}

/*
 * With P = A R, Q = A' R, V = A'' R and the rotation acting in the (j, k)
 * plane, A dR/da = (P_k, -P_j) in columns (j, k) and A d2R/da2 = -(P_j, P_k)
 * (0 in the axis column i), so the product rule
 *   (A R)' = Q + A R_a da,   (A R)'' = V + 2 A' R_a da + A (R_aa da^2 + R_a dda)
 * needs only these columns.
 */
void bem_rot_mul_axis(const bem_rot *a, bem_axis axis, double angle, double rate, double accel,
                      bem_rot *out)
{
    bem_rot_mul_axis_cs(a, axis, cos(angle), sin(angle), rate, accel, out);
}

void bem_rot_mul_axis_cs(const bem_rot *a, bem_axis axis, double c, double s, double rate,
                         double accel, bem_rot *out)
{
    const int i = (int)axis, j = (i + 1) % 3, k = (i + 2) % 3;
    for (int row = 0; row < 3; row++) {
        const int ri = 3 * row + i, rj = 3 * row + j, rk = 3 * row + k;
        const double pj = c * a->r[rj] + s * a->r[rk], pk = c * a->r[rk] - s * a->r[rj];
        const double qj = c * a->d1[rj] + s * a->d1[rk], qk = c * a->d1[rk] - s * a->d1[rj];
        const double vj = c * a->d2[rj] + s * a->d2[rk], vk = c * a->d2[rk] - s * a->d2[rj];
        const double ri_r = a->r[ri], ri_d1 = a->d1[ri], ri_d2 = a->d2[ri];
        out->r[ri] = ri_r;
        out->r[rj] = pj;
        out->r[rk] = pk;
        out->d1[ri] = ri_d1;
        out->d1[rj] = qj + rate * pk;
        out->d1[rk] = qk - rate * pj;
        out->d2[ri] = ri_d2;
        out->d2[rj] = vj + 2.0 * rate * qk - rate * rate * pj + accel * pk;
        out->d2[rk] = vk - 2.0 * rate * qj - rate * rate * pk - accel * pj;
    }
}

/* The rotation part of bem_rot_mul_axis, in its operations and their order. */
static void mul_axis_matrix(double r[9], bem_axis axis, double angle)
{
    const double c = cos(angle), s = sin(angle);
    const int j = ((int)axis + 1) % 3, k = ((int)axis + 2) % 3;
    for (int row = 0; row < 3; row++) {
        const int rj = 3 * row + j, rk = 3 * row + k;
        const double pj = c * r[rj] + s * r[rk], pk = c * r[rk] - s * r[rj];
        r[rj] = pj;
        r[rk] = pk;
    }
}

void bem_rot_body_matrix(double psi, double chi, double eta, double r[9])
{
    const double f[9] = {1, 0, 0, 0, -1, 0, 0, 0, -1};
    memcpy(r, f, sizeof f);
    mul_axis_matrix(r, BEM_AXIS_Z, psi);
    mul_axis_matrix(r, BEM_AXIS_Y, chi);
    mul_axis_matrix(r, BEM_AXIS_X, eta);
}

void bem_rot_body(const double psi[3], const double chi[3], const double eta[3], bem_rot *out)
{
    const double c[3] = {cos(psi[0]), cos(chi[0]), cos(eta[0])};
    const double s[3] = {sin(psi[0]), sin(chi[0]), sin(eta[0])};
    bem_rot_body_cs(psi, chi, eta, c, s, out);
}

void bem_rot_body_cs(const double psi[3], const double chi[3], const double eta[3],
                     const double c[3], const double s[3], bem_rot *out)
{
    /* F = diag(1, -1, -1): the body's z axis is ventral, the lab's Z is up. */
    bem_rot f = {{1, 0, 0, 0, -1, 0, 0, 0, -1}, {0}, {0}};
    bem_rot_mul_axis_cs(&f, BEM_AXIS_Z, c[0], s[0], psi[1], psi[2], out);
    bem_rot_mul_axis_cs(out, BEM_AXIS_Y, c[1], s[1], chi[1], chi[2], out);
    bem_rot_mul_axis_cs(out, BEM_AXIS_X, c[2], s[2], eta[1], eta[2], out);
}

void bem_rot_stroke(const double phi[3], const double theta[3], bem_rot *out)
{
    bem_rot_axis(BEM_AXIS_Z, -phi[0], -phi[1], -phi[2], out);
    bem_rot_mul_axis(out, BEM_AXIS_X, -theta[0], -theta[1], -theta[2], out);
}
