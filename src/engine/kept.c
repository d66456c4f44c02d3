/* What a sweep keeps of a wingbeat for a wingbeat that differs from it in
 * its body translation alone, and puts back for it (engine_internal.h,
 * bem_engine_sums_keep and bem_engine_sums_moved in blade.h): everything
 * of a step but what the translation enters, which the paired sweep of the
 * instruments shares in the same way. */
#include <stdlib.h>
#include <string.h>

#include "engine_internal.h"

bem_status bem_eng_keep_alloc(bem_engine *e, bem_error *err)
{
    if (e->kept) return BEM_OK;
    const size_t n_t = (size_t)e->opt.n_t;
    e->kept = malloc(n_t * sizeof *e->kept);
    e->kept_bs = malloc(n_t * sizeof *e->kept_bs);
    e->kept_b = malloc(n_t * sizeof *e->kept_b);
    e->kept_ws = malloc(n_t * sizeof *e->kept_ws);
    e->kept_pitch = malloc(n_t * 4 * e->n * sizeof *e->kept_pitch);
    if (e->kept && e->kept_bs && e->kept_b && e->kept_ws && e->kept_pitch) return BEM_OK;
    return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for the kept kinematics");
}

/* The kinematics of step tau of a sweep (BEM_KIN_SAMPLE: sampled; BEM_KIN_KEEP:
 * sampled and kept; BEM_KIN_MOVED: the kept ones with wb's own translation
 * sampled into them, as the paired sweep samples its frozen copy's). */
const bem_kin *bem_eng_sweep_kin(bem_engine *e, const bem_wingbeat *wb, int tau,
                                 bem_sweep_kin mode, bem_kin blk[BEM_SAMPLER_BLOCK])
{
    if (mode != BEM_KIN_MOVED) {
        const bem_kin *k = bem_eng_kin_step(e, wb, tau, blk);
        if (mode == BEM_KIN_KEEP) e->kept[tau] = *k;
        return k;
    }
    const bem_kin *kt = bem_kin_step(wb, e->sampler, tau, BEM_VAR_X, 3, blk);
    bem_kin *k = &e->kept[tau];
    for (int i = 0; i < 3; i++) memcpy(k->q[BEM_VAR_X + i], kt->q[BEM_VAR_X + i], sizeof k->q[0]);
    return k;
}

/* The body of step tau: prepared (and kept, BEM_KIN_KEEP), or the kept one with
 * k's translation (BEM_KIN_MOVED), which enters only the centroid's motion. */
void bem_eng_sweep_body(bem_engine *e, const bem_kin *k, int full, int tau, bem_sweep_kin mode,
                        bem_body_state *b, body_step *bs)
{
    if (mode != BEM_KIN_MOVED) {
        bem_eng_body_prepare(e, k, full, b, bs);
        if (mode == BEM_KIN_KEEP) {
            e->kept_bs[tau] = *bs;
            if (full) e->kept_b[tau] = *b;
        }
        return;
    }
    *bs = e->kept_bs[tau];
    bem_eng_body_translation(e, k, bs);
    if (full) bem_body_state_moved(k, e->opt.no_body_motion, &e->kept_b[tau], b);
}

/* A wing's step likewise: with the fast kernel the translation enters only
 * the hinge's share (the reference kernel's step holds the wing state). */
void bem_eng_sweep_wing(bem_engine *e, const bem_wingbeat *wb, const bem_kin *k, int tau,
                        int side, const body_step *bs, bem_sweep_kin mode, wing_step *ws)
{
    if (mode != BEM_KIN_MOVED) {
        bem_eng_step_prepare(e, wb, k, tau, bs, (bem_side)side, ws);
        if (mode == BEM_KIN_KEEP) e->kept_ws[tau][side] = *ws;
        return;
    }
    *ws = e->kept_ws[tau][side];
    if (e->opt.kernel != BEM_KERNEL_REFERENCE) bem_eng_step_translation(wb, bs, ws, &ws->h);
}

/* The flow of elements j0..j0+m-1 likewise: with the fast kernel the
 * pitch's cosines and sines are kept, and put back. */
void bem_eng_sweep_flow(bem_engine *e, const bem_wingbeat *wb, const bem_body_state *b,
                        const wing_step *ws, const double *xq, int tau, int side, size_t j0,
                        size_t m, bem_sweep_kin mode, wing_flow *fl)
{
    const int fast = e->opt.kernel != BEM_KERNEL_REFERENCE;
    double *kp = fast && mode != BEM_KIN_SAMPLE
                     ? e->kept_pitch + (((size_t)tau * 2 + (size_t)side) * 2) * e->n + j0
                     : NULL;
    if (mode == BEM_KIN_MOVED && fast) {
        memcpy(e->cs, kp, m * sizeof *e->cs);
        memcpy(e->sn, kp + e->n, m * sizeof *e->sn);
        bem_eng_flow_fast_pitched(e, ws, xq, j0, m, fl);
        return;
    }
    bem_eng_flow_eval(e, wb, b, ws, xq, j0, m, fl);
    if (kp) {
        memcpy(kp, e->cs, m * sizeof *e->cs);
        memcpy(kp + e->n, e->sn, m * sizeof *e->sn);
    }
}
