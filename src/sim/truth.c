/* The truth of a generated wingbeat: the true force (MODEL.md §7 plus the
 * hidden effects) and the body acceleration that is self-consistent with it
 * (sim_internal.h). */
#include <math.h>
#include <string.h>

#include "bemfit/core/constants.h"
#include "bemfit/kin/rotation.h"
#include "sim_internal.h"

/* MODEL.md §7 (sim_internal.h). */
void bem_sim_truth_force(const bem_sim_params *p, const bem_sums *s, double f[3])
{
    for (int i = 0; i < 3; i++) {
        f[i] = p->c_pa * (s->pa[0][i] + s->pa[1][i]) + p->c_d0 * (s->d0[0][i] + s->d0[1][i]) +
               (s->am[0][i] + s->am[1][i]);
        for (int q = 0; q < p->n_effects; q++)
            f[i] += p->strength[q] * (s->extra[q][0][i] + s->extra[q][1][i]);
    }
}

void bem_sim_body_to_lab(const double att_deg[3], const double fb[3], double fl[3])
{
    const double psi[3] = {att_deg[0] * BEM_DEG, 0, 0}, chi[3] = {att_deg[1] * BEM_DEG, 0, 0},
                 eta[3] = {att_deg[2] * BEM_DEG, 0, 0};
    bem_rot rb;
    bem_rot_body(psi, chi, eta, &rb);
    bem_mat3_vec(rb.r, fb, fl);
}

double bem_sim_norm3(const double a[3]) { return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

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
bem_status bem_sim_solve_acceleration(bem_engine *eng, const bem_sim_params *p, bem_wingbeat *wb,
                                     double *coef, const double noise_b[3], double tol,
                                     solver_state *sv, double a[3], bem_sums *s, double f[3],
                                     double noise_lab[3], int *evals, double *mismatch,
                                     bem_error *err)
{
    const double T = wb->period, mm = wb->mass * MN; /* mN per m/s^2 */
    double a_prev[3] = {0}, f_prev[3] = {0};
    if (!sv->have_J) memset(sv->J, 0, sizeof sv->J);
    for (int it = 0; it < MAX_EVALUATIONS; it++) {
        for (int i = 0; i < 3; i++) coef[bem_sim_var_offset[BEM_VAR_X + i] + 4] = 0.5 * a[i] * T * T;
        /* Only the body translation moves between the evaluations. */
        bem_status st =
            it ? bem_engine_sums_moved(eng, wb, s, err) : bem_engine_sums_keep(eng, wb, s, err);
        if (st != BEM_OK) return st;
        bem_sim_truth_force(p, s, f);
        if (it == 0) bem_sim_body_to_lab(s->att_mean, noise_b, noise_lab);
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
