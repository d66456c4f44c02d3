#include <math.h>
#include <string.h>

#include "bemfit/rotation.h"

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

void bem_rot_body(const double psi[3], const double chi[3], const double eta[3], bem_rot *out)
{
    bem_rot rz, ry, rx, zy;
    bem_rot_axis(BEM_AXIS_Z, psi[0], psi[1], psi[2], &rz);
    bem_rot_axis(BEM_AXIS_Y, chi[0], chi[1], chi[2], &ry);
    bem_rot_axis(BEM_AXIS_X, eta[0], eta[1], eta[2], &rx);
    bem_rot_mul(&rz, &ry, &zy);
    bem_rot_mul(&zy, &rx, out);
    /* F = diag(1, -1, -1): the body's z axis is ventral, the lab's Z is up. */
    for (int m = 3; m < 9; m++) {
        out->r[m] = -out->r[m];
        out->d1[m] = -out->d1[m];
        out->d2[m] = -out->d2[m];
    }
}

void bem_rot_stroke(const double phi[3], const double theta[3], bem_rot *out)
{
    bem_rot rz, rx;
    bem_rot_axis(BEM_AXIS_Z, -phi[0], -phi[1], -phi[2], &rz);
    bem_rot_axis(BEM_AXIS_X, -theta[0], -theta[1], -theta[2], &rx);
    bem_rot_mul(&rz, &rx, out);
}
