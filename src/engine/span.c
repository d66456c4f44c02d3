/* Single elements at one time step (spanwise distributions, blade.h), and
 * forces from lab to body axes. */
#include <math.h>
#include <string.h>

#include "engine_internal.h"

bem_status bem_engine_span(bem_engine *e, const bem_wingbeat *wb, const bem_kin *k,
                           bem_element *out, bem_error *err)
{
    bem_body_state b;
    body_step bs;
    const double dr = wb->length / e->opt.n_e;
    double mean_chord;
    bem_status begun = bem_eng_begin(e, wb, &mean_chord, err);
    if (begun != BEM_OK) return begun;
    bem_eng_body_prepare(e, k, e->opt.kernel == BEM_KERNEL_REFERENCE, &b, &bs);
    for (int side = 0; side < 2; side++) {
        wing_step ws;
        bem_eng_side(e, (bem_side)side);
        bem_eng_step_prepare(e, wb, k, -1, &bs, (bem_side)side, &ws);
        for (size_t j0 = 0; j0 < e->n; j0 += CHUNK) {
            const size_t m = e->n - j0 < CHUNK ? e->n - j0 : CHUNK;
            wing_flow fl;
            bem_eng_flow_eval(e, wb, &b, &ws, e->xq, j0, m, &fl);
            for (size_t i = 0; i < m; i++) {
                const size_t j = j0 + i;
                bem_element *o = &out[(size_t)side * e->n + j];
                const double wc = fl.wc[i], wn = fl.wn[i];
                const double q = e->kq[j] * sqrt(wc * wc + wn * wn) * MN;
                double ec[3], nv[3];
                flow_axes(&fl, i, ec, nv);
                bem_mat3_vec(ws.frame, ec, o->e_c);
                bem_mat3_vec(ws.frame, nv, o->n);
                o->r = e->r[j];
                o->c = e->c_hat[j] * wb->length;
                o->dr = dr;
                o->w_c = wc;
                o->w_n = wn;
                for (int a = 0; a < 3; a++) {
                    o->pa[a] = q * wn * o->n[a];
                    o->d0[a] = q * (wc * o->e_c[a] + wn * o->n[a]);
                    o->am[a] = e->ka[j] * fl.an[i] * o->n[a] * MN;
                }
                if (!all_finite(o->pa, 3) || !all_finite(o->d0, 3) || !all_finite(o->am, 3))
                    return bem_error_set(err, BEM_ERR_NUMERIC, "element %zu of the %s wing is "
                                         "not finite", j + 1, side ? "left" : "right");
            }
        }
    }
    return BEM_OK;
}

void bem_body_rotation(const double att_deg[3], double r[9])
{
    bem_rot_body_matrix(att_deg[0] * BEM_DEG, att_deg[1] * BEM_DEG, att_deg[2] * BEM_DEG, r);
}

void bem_lab_to_body(const double att_deg[3], const double f_lab[3], double f_body[3])
{
    double r[9];
    bem_body_rotation(att_deg, r);
    bem_mat3t_vec(r, f_lab, f_body);
}
