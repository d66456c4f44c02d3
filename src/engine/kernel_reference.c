/* The reference kernel: every element point through the public, generic
 * path of kinematics.h (MODEL.md §5), and the choice between the kernels
 * (engine_internal.h). */
#include "engine_internal.h"

/* The reference kernel: every point through the public, generic path. */
void bem_eng_flow_reference(bem_engine *e, const bem_wingbeat *wb, const bem_body_state *b,
                           const wing_step *ws, const double *xq, size_t j0, size_t m,
                           wing_flow *fl)
{
    for (size_t k = 0; k < m; k++) {
        const size_t j = j0 + k;
        double omega[3], vq[3], aa[3], ec[3], n[3];
        bem_wing_pitch(&ws->w, e->r_hat[j], e->opt.flat_plate, omega);
        bem_point_kinematics(b, &ws->w, ws->side, wb->hinge, e->r[j], xq[j], omega, NULL, vq,
                             NULL, ec, n);
        bem_point_kinematics(b, &ws->w, ws->side, wb->hinge, e->r[j], e->xa[j], omega, NULL, NULL,
                             aa, NULL, NULL);
        e->wc[k] = -(vq[0] * ec[0] + vq[1] * ec[1] + vq[2] * ec[2]);
        e->wn[k] = -(vq[0] * n[0] + vq[1] * n[1] + vq[2] * n[2]);
        e->an[k] = aa[0] * n[0] + aa[1] * n[1] + aa[2] * n[2];
        for (int i = 0; i < 3; i++) {
            e->ec_ref[i][k] = ec[i];
            e->n_ref[i][k] = n[i];
        }
    }
    *fl = (wing_flow){.ec = {e->ec_ref[0], e->ec_ref[1], e->ec_ref[2]},
                      .n = {e->n_ref[0], e->n_ref[1], e->n_ref[2]},
                      .wc = e->wc,
                      .wn = e->wn,
                      .an = e->an};
}

/* The flow at the points of elements j0..j0+m-1 whose chordwise offsets are
 * xq[j0..j0+m) (e->xq for the reference point f_q). */
void bem_eng_flow_eval(bem_engine *e, const bem_wingbeat *wb, const bem_body_state *b,
                      const wing_step *ws, const double *xq, size_t j0, size_t m, wing_flow *fl)
{
    if (e->opt.kernel == BEM_KERNEL_REFERENCE) bem_eng_flow_reference(e, wb, b, ws, xq, j0, m, fl);
    else bem_eng_flow_fast(e, ws, xq, j0, m, fl);
}
