/* Per-step force histories of one wingbeat (MODEL.md §6, blade.h): lift,
 * drag and added mass per wing, the mid-span angle of attack and its
 * force-weighted histogram. */
#include <math.h>
#include <string.h>

#include "bemfit/core/vecmath.h"
#include "engine_internal.h"

typedef struct {
    double c_pa, c_d0;
    size_t j_mid;
    double alpha_mid;    /* deg */
    bem_alpha_hist *hist;
} history_ctx;

/* Each element's lift, drag and added-mass terms (frame axes, N), its
 * angle of attack and histogram weight, in arrays: the operations of the
 * element loop this replaced, in their order, so the same bits, in a loop
 * that vectorises (flow_axis_arrays). */
typedef struct {
    double lift[3][CHUNK], drag[3][CHUNK], am[3][CHUNK], wgt[CHUNK], alpha[CHUNK];
} history_terms;

BEM_CLONES_AVX2
static void history_terms_of(const bem_engine *e, const wing_flow *fl, size_t j0, size_t m,
                             double c_pa, double c_d0, history_terms *restrict o)
{
    const double *na[3], *eca[3];
    double ec_z_sign;
    flow_axis_arrays(fl, na, eca, &ec_z_sign);
    for (size_t k = 0; k < m; k++) {
        const double wc = fl->wc[k], wn = fl->wn[k];
        const double U = sqrt(wc * wc + wn * wn), q = e->kq[j0 + k] * U;
        const double ec[3] = {eca[0][k], eca[1][k], ec_z_sign * eca[2][k]};
        const double n[3] = {na[0][k], na[1][k], na[2][k]};
        double pa[3], u[3], d0[3], qs[3];
        for (int i = 0; i < 3; i++) {
            u[i] = wc * ec[i] + wn * n[i];
            pa[i] = q * wn * n[i];
            d0[i] = q * u[i];
            o->am[i][k] = e->ka[j0 + k] * fl->an[k] * n[i];
        }
        /* The pressure term splits along u^ = u / U (u^ = 0 where U = 0). */
        const double kd_u = (pa[0] * u[0] + pa[1] * u[1] + pa[2] * u[2]) / (U * U);
        const double kd = bem_select(U > 0.0, kd_u, 0.0);
        for (int i = 0; i < 3; i++) {
            const double d_p = kd * u[i], l_p = pa[i] - d_p;
            o->lift[i][k] = c_pa * l_p;
            o->drag[i][k] = c_pa * d_p + c_d0 * d0[i];
            qs[i] = c_pa * pa[i] + c_d0 * d0[i];
        }
        o->wgt[k] = sqrt(qs[0] * qs[0] + qs[1] * qs[1] + qs[2] * qs[2]) * MN;
    }
}

/* Lift, drag and added mass over elements j0..j0+m-1 added to x (frame
 * axes, N), each sum over the elements in their order, and the histogram. */
static void history_elements(const bem_engine *e, const wing_flow *fl, size_t j0, size_t m,
                             history_ctx *h, double x[3][3])
{
    history_terms t;
    bem_atan2_abs_n(fl->wn, fl->wc, m, t.alpha);
    history_terms_of(e, fl, j0, m, h->c_pa, h->c_d0, &t);
    for (int i = 0; i < 3; i++) {
        double l = x[0][i], d = x[1][i], a = x[2][i];
        for (size_t k = 0; k < m; k++) l += t.lift[i][k], d += t.drag[i][k], a += t.am[i][k];
        x[0][i] = l, x[1][i] = d, x[2][i] = a;
    }
    if (h->j_mid >= j0 && h->j_mid < j0 + m) h->alpha_mid = t.alpha[h->j_mid - j0] / BEM_DEG;
    if (!h->hist) return;
    for (size_t k = 0; k < m; k++) {
        int bin = (int)floor(t.alpha[k] / BEM_DEG);
        if (bin >= BEM_ALPHA_BINS) bin = BEM_ALPHA_BINS - 1;
        h->hist->weight[bin] += t.wgt[k];
        h->hist->total += t.wgt[k];
        h->hist->steps[bin] += 1.0;
        h->hist->n_steps += 1.0;
    }
}

bem_status bem_engine_history(bem_engine *e, const bem_wingbeat *wb, double c_pa, double c_d0,
                              int body_axes, bem_history_step *steps, bem_alpha_hist *hist,
                              bem_error *err)
{
    const int n_t = e->opt.n_t;
    /* The mid-span angle of attack is that of the element containing r = R/2
     * (for even n_e the inboard one of the two that meet there). */
    history_ctx h = {c_pa, c_d0, (e->n + 1) / 2 - 1, 0.0, hist};
    if (hist) memset(hist, 0, sizeof *hist);
    double mean_chord;
    bem_status begun = bem_eng_begin(e, wb, &mean_chord, err);
    if (begun != BEM_OK) return begun;
    bem_kin blk[BEM_SAMPLER_BLOCK];
    for (int tau = 0; tau < n_t; tau++) {
        bem_history_step *st = &steps[tau];
        bem_body_state b;
        body_step bs;
        const bem_kin *k = bem_eng_kin_step(e, wb, tau, blk);
        bem_eng_body_prepare(e, k, e->opt.kernel == BEM_KERNEL_REFERENCE, &b, &bs);
        st->s = (double)tau / n_t;
        st->t = st->s * wb->period;
        for (int i = 0; i < 3; i++) st->total[i] = 0.0;
        for (int side = 0; side < 2; side++) {
            wing_step ws;
            double x[3][3] = {{0}}, lift[3] = {0}, drag[3] = {0}, am[3] = {0};
            bem_eng_side(e, (bem_side)side);
            bem_eng_step_prepare(e, wb, k, tau, &bs, (bem_side)side, &ws);
            for (size_t j0 = 0; j0 < e->n; j0 += CHUNK) {
                const size_t m = e->n - j0 < CHUNK ? e->n - j0 : CHUNK;
                wing_flow fl;
                bem_eng_flow_eval(e, wb, &b, &ws, e->xq, j0, m, &fl);
                history_elements(e, &fl, j0, m, &h, x);
            }
            frame_add(ws.frame, x, (double *[3]){lift, drag, am});
            st->alpha_mid[side] = h.alpha_mid;
            for (int i = 0; i < 3; i++) {
                lift[i] *= MN;
                drag[i] *= MN;
                am[i] *= MN;
            }
            if (body_axes) {
                bem_mat3t_vec(bs.r, lift, st->lift[side]);
                bem_mat3t_vec(bs.r, drag, st->drag[side]);
                bem_mat3t_vec(bs.r, am, st->am[side]);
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
