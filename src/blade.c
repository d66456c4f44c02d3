#include <math.h>
#include <stdlib.h>

#include "bemfit/blade.h"
#include "bemfit/kinematics.h"

#define PI 3.14159265358979323846264338327950288
#define DEG (PI / 180.0)
#define MN 1e3 /* N to mN */

struct bem_engine {
    bem_options opt;
    bem_sampler *sampler;
    double *r_hat;   /* element centres (i + 1/2) / n_e */
    double *c_hat;   /* chord / R at the centres */
    double *xle_hat; /* leading-edge offset / R at the centres */
};

void bem_options_default(bem_options *o)
{
    o->n_t = BEM_DEFAULT_STEPS;
    o->n_e = BEM_DEFAULT_ELEMENTS;
    o->f_q = BEM_DEFAULT_CHORD;
    o->flat_plate = 0;
    o->no_body_motion = 0;
}

bem_status bem_options_check(const bem_options *o, bem_error *err)
{
    if (o->n_t < 1 || o->n_t > 1000000)
        return bem_error_set(err, BEM_ERR_RANGE, "steps: expected an integer in 1..1000000, got %d",
                             o->n_t);
    if (o->n_e < 1 || o->n_e > 1000000)
        return bem_error_set(err, BEM_ERR_RANGE,
                             "elements: expected an integer in 1..1000000, got %d", o->n_e);
    if (!(o->f_q >= 0.0 && o->f_q <= 1.0))
        return bem_error_set(err, BEM_ERR_RANGE,
                             "chord: expected a chord fraction in [0, 1], got %g", o->f_q);
    return BEM_OK;
}

void bem_engine_free(bem_engine *e)
{
    if (!e) return;
    bem_sampler_free(e->sampler);
    free(e->r_hat);
    free(e->c_hat);
    free(e->xle_hat);
    free(e);
}

bem_engine *bem_engine_new(const bem_options *o, const bem_wing_shape *shape, bem_error *err)
{
    if (bem_options_check(o, err) != BEM_OK) return NULL;
    if (bem_wing_shape_check(shape, "wing shape", err) != BEM_OK) return NULL;
    bem_engine *e = calloc(1, sizeof *e);
    if (!e) goto nomem;
    e->opt = *o;
    size_t n = (size_t)o->n_e;
    e->sampler = bem_sampler_new(o->n_t);
    e->r_hat = malloc(n * sizeof *e->r_hat);
    e->c_hat = malloc(n * sizeof *e->c_hat);
    e->xle_hat = malloc(n * sizeof *e->xle_hat);
    if (!e->sampler || !e->r_hat || !e->c_hat || !e->xle_hat) goto nomem;
    for (size_t i = 0; i < n; i++) {
        e->r_hat[i] = ((double)i + 0.5) / (double)n;
        bem_wing_shape_at(shape, e->r_hat[i], &e->c_hat[i], &e->xle_hat[i]);
    }
    return e;
nomem:
    bem_engine_free(e);
    bem_error_set(err, BEM_ERR_NOMEM, "out of memory allocating %d blade elements", o->n_e);
    return NULL;
}

const bem_options *bem_engine_options(const bem_engine *e) { return &e->opt; }

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* One blade element of one wing at one instant: the relative flow and the
 * three force terms of MODEL.md §6, in N. */
typedef struct {
    double e_c[3], n[3];   /* chord axis and normal, lab */
    double u[3], U, w_n;   /* relative flow without its span component */
    double alpha;          /* angle of attack, rad, 0..π/2 */
    double pa[3], d0[3], am[3];
} element_force;

static void element_eval(const bem_engine *e, const bem_wingbeat *wb, const bem_body_state *b,
                         const bem_wing_state *w, bem_side side, double r_hat, double c_hat,
                         double xle_hat, double dr, element_force *out)
{
    const double R = wb->length, r = r_hat * R, c = c_hat * R, xle = xle_hat * R;
    double omega[3], vq[3], aa[3];
    bem_wing_pitch(w, r_hat, e->opt.flat_plate, omega);
    bem_point_kinematics(b, w, side, wb->hinge, r, xle - e->opt.f_q * c, omega, NULL, vq, NULL,
                         out->e_c, out->n);
    bem_point_kinematics(b, w, side, wb->hinge, r, xle - BEM_ADDED_MASS_CHORD * c, omega, NULL,
                         NULL, aa, NULL, NULL);
    double wv[3] = {-vq[0], -vq[1], -vq[2]}; /* still air: w = -v */
    double w_c = dot3(wv, out->e_c), w_n = dot3(wv, out->n);
    for (int i = 0; i < 3; i++) out->u[i] = w_c * out->e_c[i] + w_n * out->n[i];
    out->U = sqrt(w_c * w_c + w_n * w_n);
    out->w_n = w_n;
    out->alpha = atan2(fabs(w_n), fabs(w_c));
    const double q = 0.5 * wb->rho * c * dr * out->U;
    const double an = -(PI / 4.0) * wb->rho * c * c * dr * dot3(aa, out->n);
    for (int i = 0; i < 3; i++) {
        out->pa[i] = q * w_n * out->n[i];
        out->d0[i] = q * out->u[i];
        out->am[i] = an * out->n[i];
    }
}

static int all_finite(const double *x, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(x[i])) return 0;
    return 1;
}

bem_status bem_engine_sums(bem_engine *e, const bem_wingbeat *wb, bem_sums *out, bem_error *err)
{
    const int n_t = e->opt.n_t, n_e = e->opt.n_e;
    const double dr = wb->length / n_e;
    double pa[2][3] = {{0}}, d0[2][3] = {{0}}, am[2][3] = {{0}}, acc[3] = {0}, att[3] = {0};
    for (int tau = 0; tau < n_t; tau++) {
        bem_kin k;
        bem_body_state b;
        bem_kin_sample(wb, e->sampler, tau, &k);
        bem_body_state_from(&k, e->opt.no_body_motion, &b);
        for (int i = 0; i < 3; i++) {
            acc[i] += k.q[BEM_VAR_X + i][2];
            att[i] += k.q[BEM_VAR_YAW + i][0];
        }
        for (int side = 0; side < 2; side++) {
            bem_wing_state w;
            bem_wing_state_from(&k, (bem_side)side, &w);
            for (int j = 0; j < n_e; j++) {
                element_force f;
                element_eval(e, wb, &b, &w, (bem_side)side, e->r_hat[j], e->c_hat[j],
                             e->xle_hat[j], dr, &f);
                for (int i = 0; i < 3; i++) {
                    pa[side][i] += f.pa[i];
                    d0[side][i] += f.d0[i];
                    am[side][i] += f.am[i];
                }
            }
        }
    }
    const double scale = MN / n_t;
    for (int side = 0; side < 2; side++)
        for (int i = 0; i < 3; i++) {
            out->pa[side][i] = pa[side][i] * scale;
            out->d0[side][i] = d0[side][i] * scale;
            out->am[side][i] = am[side][i] * scale;
        }
    /* F_meas = m (mean d2X_b/dt2 - g), g = (0, 0, -g0): MODEL.md §7. The
     * true body acceleration is used even under the no-body-motion ablation,
     * which changes the model, not the measurement. */
    out->fmeas_from_file = wb->has_force;
    for (int i = 0; i < 3; i++) {
        double f = wb->has_force ? wb->force[i]
                                 : wb->mass * (acc[i] / n_t + (i == 2 ? BEM_G0 : 0.0));
        out->fmeas[i] = f * MN;
        out->att_mean[i] = att[i] / n_t / DEG;
    }
    if (!all_finite(&out->pa[0][0], 18) || !all_finite(out->fmeas, 3))
        return bem_error_set(err, BEM_ERR_NUMERIC, "blade-element sums are not finite");
    return BEM_OK;
}

/* Split of the pressure term into drag and lift parts along u^ (MODEL.md §6). */
static void split_pressure(const element_force *f, double d_p[3], double l_p[3])
{
    double k = 0.0;
    if (f->U > 0.0) k = dot3(f->pa, f->u) / (f->U * f->U);
    for (int i = 0; i < 3; i++) {
        d_p[i] = k * f->u[i];
        l_p[i] = f->pa[i] - d_p[i];
    }
}

bem_status bem_engine_history(bem_engine *e, const bem_wingbeat *wb, double c_pa, double c_d0,
                              int body_axes, bem_history_step *steps, bem_alpha_hist *hist,
                              bem_error *err)
{
    const int n_t = e->opt.n_t, n_e = e->opt.n_e;
    /* The mid-span angle of attack is that of the element containing r = R/2
     * (for even n_e the inboard one of the two that meet there). */
    const int j_mid = (n_e + 1) / 2 - 1;
    const double dr = wb->length / n_e;
    if (hist) {
        for (int i = 0; i < BEM_ALPHA_BINS; i++) hist->weight[i] = 0.0;
        hist->total = 0.0;
    }
    for (int tau = 0; tau < n_t; tau++) {
        bem_history_step *st = &steps[tau];
        bem_kin k;
        bem_body_state b;
        bem_kin_sample(wb, e->sampler, tau, &k);
        bem_body_state_from(&k, e->opt.no_body_motion, &b);
        st->s = (double)tau / n_t;
        st->t = st->s * wb->period;
        for (int i = 0; i < 3; i++) st->total[i] = 0.0;
        for (int side = 0; side < 2; side++) {
            bem_wing_state w;
            double lift[3] = {0}, drag[3] = {0}, am[3] = {0};
            bem_wing_state_from(&k, (bem_side)side, &w);
            for (int j = 0; j < n_e; j++) {
                element_force f;
                double d_p[3], l_p[3];
                element_eval(e, wb, &b, &w, (bem_side)side, e->r_hat[j], e->c_hat[j],
                             e->xle_hat[j], dr, &f);
                split_pressure(&f, d_p, l_p);
                if (j == j_mid) st->alpha_mid[side] = f.alpha / DEG;
                double qs[3];
                for (int i = 0; i < 3; i++) {
                    lift[i] += c_pa * l_p[i];
                    drag[i] += c_pa * d_p[i] + c_d0 * f.d0[i];
                    am[i] += f.am[i];
                    qs[i] = c_pa * f.pa[i] + c_d0 * f.d0[i];
                }
                if (hist) {
                    double wgt = sqrt(dot3(qs, qs)) * MN;
                    int bin = (int)floor(f.alpha / DEG);
                    if (bin >= BEM_ALPHA_BINS) bin = BEM_ALPHA_BINS - 1;
                    hist->weight[bin] += wgt;
                    hist->total += wgt;
                }
            }
            for (int i = 0; i < 3; i++) {
                lift[i] *= MN;
                drag[i] *= MN;
                am[i] *= MN;
            }
            if (body_axes) {
                bem_mat3t_vec(b.rb.r, lift, st->lift[side]);
                bem_mat3t_vec(b.rb.r, drag, st->drag[side]);
                bem_mat3t_vec(b.rb.r, am, st->am[side]);
            } else {
                for (int i = 0; i < 3; i++) {
                    st->lift[side][i] = lift[i];
                    st->drag[side][i] = drag[i];
                    st->am[side][i] = am[i];
                }
            }
            for (int i = 0; i < 3; i++)
                st->total[i] += st->lift[side][i] + st->drag[side][i] + st->am[side][i];
        }
        if (!all_finite(st->total, 3))
            return bem_error_set(err, BEM_ERR_NUMERIC, "force history is not finite at step %d",
                                 tau + 1);
    }
    return BEM_OK;
}

void bem_lab_to_body(const double att_deg[3], const double f_lab[3], double f_body[3])
{
    double psi[3] = {att_deg[0] * DEG, 0, 0}, chi[3] = {att_deg[1] * DEG, 0, 0},
           eta[3] = {att_deg[2] * DEG, 0, 0};
    bem_rot rb;
    bem_rot_body(psi, chi, eta, &rb);
    bem_mat3t_vec(rb.r, f_lab, f_body);
}
