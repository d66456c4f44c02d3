/* The blade-element sums: stroke averages of the force terms (MODEL.md
 * §6-§7) over both wings and every step, with the hidden-effect regressors
 * (blade.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bemfit/core/array.h"
#include "engine_internal.h"

/* Where a term first gave a force that is not finite: a --term that divides
 * by zero or takes sqrt or log of a negative number is then named with its
 * step and element, rather than the data row blamed for it. */
typedef struct {
    int q;        /* the term, or -1 while all are finite */
    int tau, side;
    long j;       /* element, or -1: the wingbeat-level part */
} term_fault;

/* The terms a sweep evaluates: the engine's own (into a bem_sums) or any
 * number of them (bem_engine_columns), with their accumulators: per term and
 * side the stroke sum, per term the current step-side's sum and the factor
 * common to the step's elements. */
typedef struct {
    const bem_term *t;
    int n, element;
    double (*extra)[2][3];
    double (*xe)[3];
    double *k_step;
    /* The terms whose force is not zero at every element of the step: from
     * the front, n_live evaluated per element, the first n_alone one by one
     * and then n_stall stall shapes and the Wagner shapes, each kind in one
     * bem_effect_shaped_add; from the back, n_pa whose force is the step
     * factor times sigma_Pa (bem_term_scales_pa), summed as the factor
     * times the step's sum of sigma_Pa. */
    int *live, n_live, n_pa, n_alone, n_stall;
    /* The shapes live[n_alone..n_live-1]: their step factors, and their
     * step-side sums by axis (shaped_f[a * n + i]), which become their xe. */
    double *shaped_k, *shaped_f;
    /* Per term its term_class, or TERM_VARIES when its step factor depends
     * on the step (classify_terms), and the factor of the others; its class
     * at the current step, -1 when it is skipped there (live_terms). */
    int *cls;
    double *k_fixed;
    int *cls_step;
} term_set;

/* How a step evaluates a term: by itself, as its factor times sigma_Pa, or
 * with the other shapes of its kind. */
enum { TERM_ALONE, TERM_PA, TERM_STALL, TERM_WAGNER, TERM_VARIES };

static int term_class(const bem_term *t, double k_step)
{
    if (bem_term_scales_pa(t)) return TERM_PA;
    switch (bem_term_batch_kind(t, k_step)) {
    case BEM_SHAPE_STALL: return TERM_STALL;
    case BEM_SHAPE_WAGNER: return TERM_WAGNER;
    default: return TERM_ALONE;
    }
}

/* The element layer of st at element k of the chunk (index j = j0 + k),
 * we the chunk's Wagner exponentials (bem_element_state_wagner). */
static void element_at(const bem_engine *e, const wing_step *ws, const wing_flow *fl, size_t k,
                       size_t j, double dr, const double *we, bem_element_state *st)
{
    double ec_f[3], n_f[3], ec[3], n[3], omega[3];
    flow_axes(fl, k, ec_f, n_f);
    bem_mat3_vec(ws->frame, ec_f, ec);
    bem_mat3_vec(ws->frame, n_f, n);
    for (int i = 0; i < 3; i++) omega[i] = ws->w.omega0[i] + ws->w.omegar[i] * e->rh[j];
    bem_element_state_element(st, e->r_hat[j], e->c_hat[j], dr, omega, ec, n, fl->wc[k], fl->wn[k],
                              fl->an[k], we + 2 * k);
}

/* 1 when term q is among those evaluated per element at this step. */
static int evaluated(const term_set *ts, int q)
{
    for (int l = 0; l < ts->n_live; l++)
        if (ts->live[l] == q) return 1;
    return 0;
}

/* The first element and live term of the chunk whose force is not finite,
 * into bad: the elements again, in effect_elements' order, only once a
 * term's sum has stopped being finite, so that the loop that sums them
 * carries no test per element and term. */
static void locate_fault(const bem_engine *e, const term_set *ts, const wing_step *ws,
                         const wing_flow *fl, size_t j0, size_t m, double dr, const double *we,
                         bem_element_state *st, term_fault *bad, int tau, int side)
{
    for (size_t k = 0; k < m; k++) {
        element_at(e, ws, fl, k, j0 + k, dr, we, st);
        /* In the order of the terms, whatever the order of ts->live. */
        for (int q = 0; q < ts->n; q++) {
            if (!evaluated(ts, q)) continue;
            double f[3];
            bem_term_element_at(&ts->t[q], st, ts->k_step[q], f);
            if (!all_finite(f, 3)) {
                *bad = (term_fault){q, tau, side, (long)(j0 + k)};
                return;
            }
        }
    }
}

/* 1 when block_elements can evaluate the step's live terms a chunk at a
 * time: those evaluated one by one all from the catalogue (a wingbeat-level
 * one, body drag, has no force per element: its sum stays the +0 it starts
 * at), and the shapes' Wagner ones with the shared exponentials. */
static int by_block(const term_set *ts, const bem_element_state *st)
{
    if (ts->n_live - ts->n_alone > ts->n_stall && !st->wagner) return 0;
    for (int l = 0; l < ts->n_alone; l++)
        if (!ts->t[ts->live[l]].catalogue) return 0;
    return 1;
}

/* The element fields block_elements needs, for elements j0..j0+m-1:
 * the lab normal n (bem_mat3_vec's products of the frame normal nf, a
 * planar one's zero y component's product kept for the same bits),
 * sigma_Pa (sg), r, c, U and the pitch rate, as bem_element_state_element
 * forms them. */
BEM_CLONES_AVX2
static void block_fields(const bem_engine *e, const wing_step *ws, const wing_flow *fl,
                             const bem_element_state *st, size_t j0, size_t m, double dr,
                             double (*restrict n)[CHUNK], double (*restrict sg)[CHUNK],
                             double *restrict r, double *restrict c, double *restrict U,
                             double *restrict pr)
{
    const double *F = ws->frame, L = st->length, rho = st->rho, spin = st->spin;
    const double om0 = ws->w.omega0[1], omr = ws->w.omegar[1];
    const double *nf[3], *ecf[3];
    double ec_z_sign;
    flow_axis_arrays(fl, nf, ecf, &ec_z_sign);
    for (size_t k = 0; k < m; k++) {
        const size_t j = j0 + k;
        const double a = nf[0][k], b = nf[1][k], d = nf[2][k];
        const double wc = fl->wc[k], wn = fl->wn[k];
        r[k] = e->r_hat[j] * L;
        c[k] = e->c_hat[j] * L;
        U[k] = sqrt(wc * wc + wn * wn);
        pr[k] = (om0 + omr * e->rh[j]) + spin;
        const double qn = 0.5 * rho * c[k] * dr * U[k] * wn;
        for (int i = 0; i < 3; i++) {
            n[i][k] = F[3 * i] * a + F[3 * i + 1] * b + F[3 * i + 2] * d;
            sg[i][k] = qn * n[i][k];
        }
    }
}

/* effect_elements for terms by_block: the element fields and each catalogue
 * term's factor in arrays (bem_effect_factor_block), then each sum over the
 * elements in their order, the shapes' too (bem_effect_shaped_block), so
 * that the sums are effect_elements' own bitwise without a state filled
 * per element. */
static void block_elements(const bem_engine *e, const term_set *ts, const wing_step *ws,
                           const wing_flow *fl, size_t j0, size_t m, double dr, const double *we,
                           const bem_element_state *st, double sum_pa[3])
{
    double n[3][CHUNK], sg[3][CHUNK], r[CHUNK], c[CHUNK], U[CHUNK], pr[CHUNK];
    double fac[CHUNK];
    block_fields(e, ws, fl, st, j0, m, dr, n, sg, r, c, U, pr);
    const double *const vn[3] = {n[0], n[1], n[2]}, *const vs[3] = {sg[0], sg[1], sg[2]};
    if (ts->n_pa) {
        double a0 = sum_pa[0], a1 = sum_pa[1], a2 = sum_pa[2];
        for (size_t k = 0; k < m; k++) a0 += sg[0][k], a1 += sg[1][k], a2 += sg[2][k];
        sum_pa[0] = a0, sum_pa[1] = a1, sum_pa[2] = a2;
    }
    const bem_element_block b = {dr, r, c, U, fl->wn, fl->wc, fl->an, pr, we};
    for (int l = 0; l < ts->n_alone; l++) {
        const int q = ts->live[l];
        const bem_effect_id id = ts->t[q].effect;
        if (!bem_effect_has_block(id)) continue;
        bem_effect_factor_block(id, st, m, &b, fac);
        bem_effect_add_block(m, fac, bem_effect_on_sigma_pa(id) ? vs : vn, ts->xe[q]);
    }
    const int n_wagner = ts->n_live - ts->n_alone - ts->n_stall, nt = ts->n;
    double *f = ts->shaped_f;
    const bem_shape_block sb = {c, fl->wn, U, {vn[0], vn[1], vn[2]}, {vs[0], vs[1], vs[2]},
                                st->wagner ? we : NULL, dr};
    if (ts->n_stall)
        bem_effect_shaped_block(BEM_SHAPE_STALL, st, m, &sb, ts->n_stall, ts->shaped_k, f, f + nt, f + 2 * nt);
    if (n_wagner)
        bem_effect_shaped_block(BEM_SHAPE_WAGNER, st, m, &sb, n_wagner, ts->shaped_k + ts->n_stall,
                                f + ts->n_stall, f + nt + ts->n_stall, f + 2 * nt + ts->n_stall);
}

/* Regressors of elements j0..j0+m-1, added to ts->xe[term][axis] in lab axes
 * (N): the element layer of the state is formed from what the kernel
 * computed, so the effects cost no second pass over the kinematics. */
static void effect_elements(const bem_engine *e, const term_set *ts, const wing_step *ws,
                            const wing_flow *fl, size_t j0, size_t m, double dr,
                            bem_element_state *st, term_fault *bad, int tau, int side,
                            double sum_pa[3])
{
    double(*acc)[3] = ts->xe;
    double wx[2 * CHUNK], we[2 * CHUNK];
    bem_element_state_wagner(st, e->r_hat + j0, e->c_hat + j0, m, wx, we);
    const int block = by_block(ts, st);
    if (block) block_elements(e, ts, ws, fl, j0, m, dr, we, st, sum_pa);
    for (size_t k = 0; k < m && !block; k++) {
        element_at(e, ws, fl, k, j0 + k, dr, we, st);
        if (ts->n_pa)
            for (int i = 0; i < 3; i++) sum_pa[i] += st->sigma_pa[i];
        for (int l = 0; l < ts->n_alone; l++) {
            const int q = ts->live[l];
            double f[3];
            bem_term_element_at(&ts->t[q], st, ts->k_step[q], f);
            for (int i = 0; i < 3; i++) acc[q][i] += f[i];
        }
        const int n_wagner = ts->n_live - ts->n_alone - ts->n_stall, n = ts->n;
        double *f = ts->shaped_f;
        if (ts->n_stall)
            bem_effect_shaped_add(BEM_SHAPE_STALL, st, ts->n_stall, ts->shaped_k, f, f + n, f + 2 * n);
        if (n_wagner)
            bem_effect_shaped_add(BEM_SHAPE_WAGNER, st, n_wagner, ts->shaped_k + ts->n_stall,
                                  f + ts->n_stall, f + n + ts->n_stall, f + 2 * n + ts->n_stall);
    }
    /* A force that is not finite leaves its term's sum so (inf and nan
     * stay); a sum that overflows from finite forces is check_sums'. */
    if (bad->q >= 0) return;
    int finite = 1;
    for (int l = 0; l < ts->n_alone; l++) finite &= all_finite(acc[ts->live[l]], 3);
    for (int a = 0; a < 3; a++)
        finite &= all_finite(ts->shaped_f + a * ts->n, (size_t)(ts->n_live - ts->n_alone));
    if (!finite) locate_fault(e, ts, ws, fl, j0, m, dr, we, st, bad, tau, side);
}

/* Stroke averages of the regressors into out (mN); wingbeat-level effects
 * add their force once, half to each wing. */
static void effect_finish(const bem_engine *e, const bem_element_state *st, const bem_wingbeat *wb,
                          double acc[][2][3], double scale, bem_sums *out, term_fault *bad)
{
    out->n_extra = e->n_effects;
    for (int q = 0; q < BEM_MAX_EXTRA; q++) {
        const int on = q < e->n_effects;
        double f[3] = {0.0, 0.0, 0.0};
        if (on) bem_term_wingbeat(&e->terms[q], st, wb, f);
        if (on && bad->q < 0 && !all_finite(f, 3))
            *bad = (term_fault){q, 0, 0, -1};
        out->extra_id[q] = on && e->terms[q].catalogue ? e->terms[q].effect : (bem_effect_id)0;
        for (int side = 0; side < 2; side++)
            for (int i = 0; i < 3; i++)
                out->extra[q][side][i] = on ? acc[q][side][i] * scale + 0.5 * f[i] * MN : 0.0;
    }
}

/* The same for bem_engine_columns: both wings summed, as the sum of the two
 * entries effect_finish would give (so that the columns are bitwise those
 * of an engine with the terms set). */
static void columns_finish(const term_set *ts, const bem_element_state *st, const bem_wingbeat *wb,
                           double scale, double *cols, term_fault *bad)
{
    for (int q = 0; q < ts->n; q++) {
        double f[3];
        bem_term_wingbeat(&ts->t[q], st, wb, f);
        if (bad->q < 0 && !all_finite(f, 3))
            *bad = (term_fault){q, 0, 0, -1};
        for (int i = 0; i < 3; i++)
            cols[3 * q + i] = (ts->extra[q][0][i] * scale + 0.5 * f[i] * MN) +
                              (ts->extra[q][1][i] * scale + 0.5 * f[i] * MN);
    }
}

/* Non-finite sums, or sums beyond BEM_SUMS_LIMIT, named by what they are
 * and what feeds them, so that the fit never sees a number it cannot square. */
static bem_status check_sums(const bem_engine *e, const bem_term *terms, const bem_sums *out,
                             const bem_wingbeat *wb, const term_fault *bad, bem_error *err)
{
    static const char axis[] = "XYZ";
    if (bad->q >= 0) {
        const bem_term *t = &terms[bad->q];
        char where[160];
        if (bad->j < 0)
            snprintf(where, sizeof where, "for the wingbeat");
        else
            snprintf(where, sizeof where,
                     "at step %d of %d (s = %.4g), element %ld of %d of the %s wing",
                     bad->tau + 1, e->opt.n_t, (double)bad->tau / e->opt.n_t, bad->j + 1,
                     e->opt.n_e, bad->side ? "left" : "right");
        if (t->text)
            return bem_error_set(err, BEM_ERR_NUMERIC,
                                 "--term %s = %.*s: not finite %s (a division by zero, or sqrt or "
                                 "log of a number <= 0?)",
                                 t->name, bem_term_text_len(t), t->text, where);
        return bem_error_set(err, BEM_ERR_NUMERIC, "effect %s: not finite %s", t->name, where);
    }
    if (!all_finite(&out->pa[0][0], 18) || !all_finite(out->fmeas, 3) ||
        !all_finite(&out->extra[0][0][0], 6 * (size_t)BEM_MAX_EXTRA))
        return bem_error_set(err, BEM_ERR_NUMERIC, "blade-element sums are not finite");
    for (int i = 0; i < 3; i++)
        if (fabs(out->fmeas[i]) > BEM_SUMS_LIMIT)
            return bem_error_set(err, BEM_ERR_NUMERIC,
                                 "F_meas %c = %g mN is beyond %g mN (%s)", axis[i],
                                 out->fmeas[i], BEM_SUMS_LIMIT,
                                 wb->has_force ? "the measured force columns"
                                               : "mass_mg times the body acceleration");
    const double *x = &out->pa[0][0];
    for (int k = 0; k < 18; k++)
        if (fabs(x[k]) > BEM_SUMS_LIMIT) {
            static const char *const what[3] = {"Sigma_Pa", "Sigma_D0", "Sigma_A"};
            return bem_error_set(err, BEM_ERR_NUMERIC,
                                 "%s %c of the %s wing = %g mN is beyond %g mN (check rho_kgm3, "
                                 "wing_length_mm, period_ms and the wing's angles)",
                                 what[k / 6], axis[k % 3], k % 6 < 3 ? "right" : "left", x[k],
                                 BEM_SUMS_LIMIT);
        }
    for (size_t k = 0; k < 6 * (size_t)BEM_MAX_EXTRA; k++)
        if (fabs((&out->extra[0][0][0])[k]) > BEM_SUMS_LIMIT)
            return bem_error_set(err, BEM_ERR_NUMERIC,
                                 "a hidden-effect or --term sum is beyond %g mN", BEM_SUMS_LIMIT);
    return BEM_OK;
}

static void sweep_finish(const bem_engine *e, const bem_wingbeat *wb, const double pa[2][3],
                         const double d0[2][3], const double am[2][3], const double acc[3],
                         const double att[3], bem_sums *out);

/* Each term's class and, unless it varies from step to step, its step
 * factor, once per sweep: the same at every step (a stall angle's sine, a
 * Wagner scale's exponent), so not formed and classified a hundred times. */
static void classify_terms(term_set *ts, const bem_element_state *est)
{
    for (int q = 0; q < ts->n; q++) {
        const bem_term *t = &ts->t[q];
        int zero;
        ts->cls[q] = TERM_VARIES;
        if (bem_term_step_varies(t)) continue;
        ts->k_fixed[q] = bem_term_step(t, est, &zero);
        ts->cls[q] = term_class(t, ts->k_fixed[q]);
    }
}

/* The terms live at this step into ts->live (term_set): a term that is
 * zero at every element of the step (clap-and-fling outside its envelope)
 * is skipped, since adding its zeros would leave the sums as they are,
 * bitwise; then the shapes evaluated together, stall, then Wagner (no
 * term's sum depends on where in the list it is). Only the skipped ones
 * scale sigma_Pa, which no kind takes. */
static void live_terms(term_set *ts, const bem_element_state *est)
{
    int n_kind[TERM_VARIES] = {0};
    for (int q = 0; q < ts->n; q++) {
        int zero = 0, c = ts->cls[q];
        if (c == TERM_VARIES) {
            ts->k_step[q] = bem_term_step(&ts->t[q], est, &zero);
            c = term_class(&ts->t[q], ts->k_step[q]);
        } else {
            ts->k_step[q] = ts->k_fixed[q];
        }
        if (zero && (c == TERM_PA || c == TERM_ALONE)) c = -1;
        ts->cls_step[q] = c;
        if (c >= 0) n_kind[c]++;
    }
    /* Each kind's place in live, the terms of a kind in their order; those
     * that scale sigma_Pa from the back. */
    int at[TERM_VARIES];
    at[TERM_ALONE] = 0;
    at[TERM_STALL] = n_kind[TERM_ALONE];
    at[TERM_WAGNER] = at[TERM_STALL] + n_kind[TERM_STALL];
    at[TERM_PA] = ts->n - 1;
    for (int q = 0; q < ts->n; q++) {
        const int c = ts->cls_step[q];
        if (c == TERM_PA) ts->live[at[TERM_PA]--] = q;
        else if (c >= 0) ts->live[at[c]++] = q;
    }
    ts->n_alone = n_kind[TERM_ALONE];
    ts->n_stall = n_kind[TERM_STALL];
    ts->n_live = ts->n_alone + ts->n_stall + n_kind[TERM_WAGNER];
    ts->n_pa = n_kind[TERM_PA];
    for (int l = ts->n_alone; l < ts->n_live; l++) ts->shaped_k[l - ts->n_alone] = ts->k_step[ts->live[l]];
}

/* A sweep's terms before its first step: their sums zeroed, the
 * wingbeat's layer of the element state, each term's class. */
static void terms_begin(term_set *ts, bem_element_state *est, const bem_wingbeat *wb,
                        double mean_chord, int n_t, const bem_element_state *moved_of)
{
    if (!ts->n) return;
    memset(ts->extra, 0, (size_t)ts->n * sizeof *ts->extra);
    if (moved_of) bem_element_state_wingbeat_moved(est, moved_of, wb, n_t);
    else bem_element_state_wingbeat(est, wb, mean_chord, n_t);
    /* The Wagner terms of an element share its two exponentials; a sweep
     * without them does not form them. */
    for (int q = 0; q < ts->n; q++) est->wagner |= bem_term_is_wagner(&ts->t[q]);
    classify_terms(ts, est);
}

/* Each term's factor common to the step's elements (a shape's envelope),
 * once per step rather than per element, and the terms live at it. */
static void terms_step(term_set *ts, bem_element_state *est, const bem_body_state *b, int tau,
                       int n_t)
{
    if (!ts->element) return;
    bem_element_state_step(est, b, (double)tau / n_t);
    live_terms(ts, est);
}

/* A wing's sums at a step zeroed before its elements. */
static void terms_side_begin(term_set *ts)
{
    if (ts->n) memset(ts->xe, 0, (size_t)ts->n * sizeof *ts->xe); /* not in every step without them */
    for (int a = 0; a < 3; a++)
        memset(ts->shaped_f + a * ts->n, 0, (size_t)(ts->n_live - ts->n_alone) * sizeof *ts->shaped_f);
}

/* ... and added to the wing's stroke sums after them: the shapes' sums, and
 * those of the terms that scale sigma_Pa from the step's sum of it. */
static void terms_side_end(term_set *ts, const double sum_pa[3], term_fault *bad, int tau, int side)
{
    for (int l = ts->n_alone; ts->element && l < ts->n_live; l++)
        for (int a = 0; a < 3; a++) ts->xe[ts->live[l]][a] = ts->shaped_f[a * ts->n + l - ts->n_alone];
    for (int l = 0; ts->element && l < ts->n_pa; l++) {
        const int q = ts->live[ts->n - 1 - l];
        for (int i = 0; i < 3; i++) ts->xe[q][i] = ts->k_step[q] * sum_pa[i];
        if (bad->q < 0 && !all_finite(ts->xe[q], 3)) *bad = (term_fault){q, tau, side, 0};
    }
    for (int q = 0; q < ts->n; q++)
        for (int i = 0; i < 3; i++) ts->extra[q][side][i] += ts->xe[q][i];
}

/* The stroke averages of wb with the quasi-steady point at f_q and the
 * regressors of the terms ts (zeroed here). With visit, at every step the
 * elements of both wings go to visit instead, at their leading edges, and of
 * the blade-element sums only Sigma_A is formed. */
static bem_status sweep(bem_engine *e, const bem_wingbeat *wb, bem_chord_visit_fn visit, void *ctx,
                        bem_sweep_kin mode, term_set *ts, bem_sums *out, term_fault *fault,
                        bem_element_state *est, bem_error *err)
{
    const int n_t = e->opt.n_t;
    double pa[2][3] = {{0}}, d0[2][3] = {{0}}, am[2][3] = {{0}}, acc[3] = {0}, att[3] = {0};
    const double dr = wb->length / e->opt.n_e;
    term_fault bad = {-1, 0, 0, -1};
    double mean_chord;
    bem_status st = bem_eng_begin(e, wb, &mean_chord, err);
    if (st != BEM_OK) return st;
    terms_begin(ts, est, wb, mean_chord, n_t, mode == BEM_KIN_MOVED ? &e->kept_layer : NULL);
    if (mode == BEM_KIN_KEEP && ts->n) e->kept_layer = *est;
    bem_kin blk[BEM_SAMPLER_BLOCK];
    for (int tau = 0; tau < n_t; tau++) {
        bem_body_state b;
        body_step bs;
        double basis[2][2][3];
        const bem_kin *k = bem_eng_sweep_kin(e, wb, tau, mode, blk);
        bem_eng_sweep_body(e, k, e->opt.kernel == BEM_KERNEL_REFERENCE || ts->element, tau, mode, &b,
                           &bs);
        terms_step(ts, est, &b, tau, n_t);
        for (int i = 0; i < 3; i++) {
            acc[i] += k->q[BEM_VAR_X + i][2];
            att[i] += k->q[BEM_VAR_YAW + i][0];
        }
        for (int side = 0; side < 2; side++) {
            wing_step ws;
            double x[3][3] = {{0}}, u[2][3], sum_pa[3] = {0.0, 0.0, 0.0};
            terms_side_begin(ts);
            bem_eng_side(e, (bem_side)side);
            const double *xq = visit ? e->x0 : e->xq;
            bem_eng_sweep_wing(e, wb, k, tau, side, &bs, mode, &ws);
            if (ts->element) bem_element_state_wing(est, k, &b, (bem_side)side);
            for (size_t j0 = 0; j0 < e->n; j0 += CHUNK) {
                const size_t m = e->n - j0 < CHUNK ? e->n - j0 : CHUNK;
                wing_flow fl;
                bem_eng_sweep_flow(e, wb, &b, &ws, xq, tau, side, j0, m, mode, &fl);
                if (visit) bem_eng_sum_added_mass(e, &fl, j0, m, x);
                else bem_eng_sum_elements(e, &fl, j0, m, x);
                if (ts->element)
                    effect_elements(e, ts, &ws, &fl, j0, m, dr, est, &bad, tau, side, sum_pa);
                if (!visit) continue;
                if (j0 == 0) { /* the basis: the frame's x and z axes, or the first element's axes */
                    if (fl.planar) {
                        const double u1[3] = {1.0, 0.0, 0.0}, u2[3] = {0.0, 0.0, 1.0};
                        memcpy(u[0], u1, sizeof u1);
                        memcpy(u[1], u2, sizeof u2);
                    } else {
                        flow_axes(&fl, 0, u[0], u[1]);
                    }
                    bem_mat3_vec(ws.frame, u[0], basis[side][0]);
                    bem_mat3_vec(ws.frame, u[1], basis[side][1]);
                }
                bem_eng_chord_elements(e, wb, &b, &ws, (const double(*)[3])u, j0, m, &fl,
                               e->chord + (size_t)side * e->n + j0);
            }
            terms_side_end(ts, sum_pa, &bad, tau, side);
            frame_add(ws.frame, x, (double *[3]){pa[side], d0[side], am[side]});
        }
        if (visit)
            visit(ctx, (const double(*)[2][3])basis, e->chord);
    }
    sweep_finish(e, wb, (const double(*)[3])pa, (const double(*)[3])d0, (const double(*)[3])am,
                 acc, att, out);
    *fault = bad;
    return BEM_OK;
}

/* The storage of a sweep of the engine's own terms, and its term set. */
typedef struct {
    double extra[BEM_MAX_EXTRA][2][3], xe[BEM_MAX_EXTRA][3], k_step[BEM_MAX_EXTRA];
    double shaped_k[BEM_MAX_EXTRA], shaped_f[3 * BEM_MAX_EXTRA], k_fixed[BEM_MAX_EXTRA];
    int live[BEM_MAX_EXTRA], cls[BEM_MAX_EXTRA], cls_step[BEM_MAX_EXTRA];
} own_terms;

static term_set own_term_set(const bem_engine *e, own_terms *o)
{
    return (term_set){e->terms, e->n_effects, e->element_effects, o->extra, o->xe, o->k_step, o->live,
                      0, 0, 0, 0, o->shaped_k, o->shaped_f, o->cls, o->k_fixed, o->cls_step};
}

/* A sweep of the engine's own terms into out. */
static bem_status own_sweep(bem_engine *e, const bem_wingbeat *wb, bem_chord_visit_fn visit,
                            void *ctx, bem_sweep_kin mode, bem_sums *out, bem_error *err)
{
    own_terms store;
    term_set ts = own_term_set(e, &store);
    term_fault bad;
    bem_element_state est;
    bem_status st = sweep(e, wb, visit, ctx, mode, &ts, out, &bad, &est, err);
    if (st != BEM_OK) return st;
    effect_finish(e, &est, wb, store.extra, MN / e->opt.n_t, out, &bad);
    return check_sums(e, e->terms, out, wb, &bad, err);
}

bem_status bem_eng_sweep(bem_engine *e, const bem_wingbeat *wb, bem_chord_visit_fn visit,
                         void *ctx, bem_sums *out, bem_error *err)
{
    return own_sweep(e, wb, visit, ctx, BEM_KIN_SAMPLE, out, err);
}

/* The columns' term set over scratch (BEM_COLUMNS_SCRATCH(n)). */
static term_set columns_terms(const bem_term *terms, int n, double *scratch)
{
    term_set ts = {terms, n, 0, (double(*)[2][3])scratch, (double(*)[3])(scratch + 6 * (size_t)n),
                   scratch + 9 * (size_t)n, (int *)(scratch + 10 * (size_t)n), 0, 0, 0, 0,
                   scratch + 11 * (size_t)n, scratch + 12 * (size_t)n, (int *)(scratch + 15 * (size_t)n),
                   scratch + 16 * (size_t)n, (int *)(scratch + 17 * (size_t)n)};
    for (int q = 0; q < n; q++) ts.element |= !bem_term_is_wingbeat(&terms[q]);
    return ts;
}

/* A columns sweep's sums into cols, and what is not finite in them. */
static bem_status columns_done(const bem_engine *e, const bem_wingbeat *wb, term_set *ts,
                               const bem_element_state *est, bem_sums *out, term_fault *bad,
                               double *cols, bem_error *err)
{
    columns_finish(ts, est, wb, MN / e->opt.n_t, cols, bad);
    out->n_extra = 0;
    memset(out->extra, 0, sizeof out->extra);
    bem_status st = check_sums(e, ts->t, out, wb, bad, err);
    for (size_t k = 0; st == BEM_OK && k < 3 * (size_t)ts->n; k++)
        if (!isfinite(cols[k]) || fabs(cols[k]) > BEM_SUMS_LIMIT)
            st = bem_error_set(err, BEM_ERR_NUMERIC, "term %s: its sum is not finite or beyond %g mN",
                               ts->t[k / 3].name, BEM_SUMS_LIMIT);
    return st;
}

bem_status bem_engine_columns(bem_engine *e, const bem_wingbeat *wb, const bem_term *terms, int n,
                              double *scratch, double *cols, bem_error *err)
{
    term_set ts = columns_terms(terms, n, scratch);
    term_fault bad;
    bem_element_state est;
    bem_sums out;
    bem_status st = sweep(e, wb, NULL, NULL, BEM_KIN_SAMPLE, &ts, &out, &bad, &est, err);
    return st == BEM_OK ? columns_done(e, wb, &ts, &est, &out, &bad, cols, err) : st;
}

/* The stroke averages of the step sums (MODEL.md §6), F_meas and the mean
 * attitude into out, from the sums over the steps of the blade-element
 * terms pa, d0, am (frame-free, lab axes), the body acceleration acc and
 * the attitude att. */
static void sweep_finish(const bem_engine *e, const bem_wingbeat *wb, const double pa[2][3],
                         const double d0[2][3], const double am[2][3], const double acc[3],
                         const double att[3], bem_sums *out)
{
    const int n_t = e->opt.n_t;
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
        out->att_mean[i] = att[i] / n_t / BEM_DEG;
    }
}

/* The frozen-translation copy of wb into e->frozen (bem_wingbeat_frozen),
 * its coefficients in storage that grows only when a wingbeat has more of
 * them than any before (rows of one table share their orders). */
static bem_status freeze(bem_engine *e, const bem_wingbeat *wb, bem_error *err)
{
    if (!bem_grow(&e->frozen_coef, &e->frozen_cap, bem_wingbeat_ncoef(wb), sizeof *e->frozen_coef,
                  256))
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for the instruments");
    bem_wingbeat_frozen(&e->frozen, e->frozen_coef, wb);
    return BEM_OK;
}

/* Both sweeps of the fast kernel at once: the frozen copy fz differs from
 * wb in the body translation alone, which enters only the centroid's
 * velocity and acceleration (bem_eng_body_translation), the hinge's
 * (bem_eng_step_translation), the flow formed from them and, with terms,
 * the body state, so the sampling of the other variables, the rotations and
 * the pitch are done once for both. Every number of each sum goes through
 * the operations of bem_eng_sweep, in its order: both results are bitwise
 * its own. ts, est and bad: each sweep's terms (wb's, then fz's). */
static void sweep_pair_fast(bem_engine *e, const bem_wingbeat *wb, const bem_wingbeat *fz,
                            double mean_chord, term_set ts[2], bem_element_state est[2],
                            term_fault bad[2], bem_sums *out, bem_sums *iv)
{
    const int n_t = e->opt.n_t, element = ts[0].element;
    const double dr = wb->length / e->opt.n_e;
    double pa[2][2][3] = {{{0}}}, d0[2][2][3] = {{{0}}}, am[2][2][3] = {{{0}}};
    double acc[2][3] = {{0}}, att[2][3] = {{0}};
    bem_kin blk[BEM_SAMPLER_BLOCK], blk_fz[BEM_SAMPLER_BLOCK]; /* of fz, the translation alone */
    /* The terms' wingbeat, step and wing layers see the body translation
     * only through the mean body velocity (effects.h), so fz's are wb's but
     * for it; its body state is wb's with its own translation. */
    for (int c = 0; c < 2; c++) {
        bad[c] = (term_fault){-1, 0, 0, -1};
        terms_begin(&ts[c], &est[c], c ? fz : wb, mean_chord, n_t, c ? &est[0] : NULL);
    }
    for (int tau = 0; tau < n_t; tau++) {
        body_step bs[2];
        bem_body_state b[2];
        const bem_kin *k = bem_eng_kin_step(e, wb, tau, blk);
        const bem_kin *kf = bem_kin_step(fz, e->sampler, tau, BEM_VAR_X, 3, blk_fz);
        bem_eng_body_prepare(e, k, element, &b[0], &bs[0]);
        bs[1] = bs[0];
        bem_eng_body_translation(e, kf, &bs[1]);
        if (element) bem_body_state_moved(kf, e->opt.no_body_motion, &b[0], &b[1]);
        for (int c = 0; c < 2; c++) {
            terms_step(&ts[c], &est[c], &b[c], tau, n_t);
            for (int i = 0; i < 3; i++) {
                acc[c][i] += (c ? kf : k)->q[BEM_VAR_X + i][2];
                att[c][i] += k->q[BEM_VAR_YAW + i][0]; /* fz's attitude is wb's */
            }
        }
        for (int side = 0; side < 2; side++) {
            /* fz's step is wb's with its own hinge share hf: whole, in
             * ws[1], only for the terms' elements (a copy of a few hundred
             * bytes per step and wing is a measurable share of a plain fit). */
            wing_step ws[2];
            wing_hinge hf;
            double x[2][3][3] = {{{0}}}, sum_pa[2][3] = {{0}};
            for (int c = 0; c < 2; c++) terms_side_begin(&ts[c]);
            bem_eng_side(e, (bem_side)side);
            bem_eng_step_prepare(e, wb, k, tau, &bs[0], (bem_side)side, &ws[0]);
            bem_eng_step_translation(fz, &bs[1], &ws[0], &hf);
            if (element) {
                ws[1] = ws[0];
                ws[1].h = hf;
            }
            for (int c = 0; element && c < 2; c++)
                bem_element_state_wing(&est[c], k, &b[c], (bem_side)side);
            for (size_t j0 = 0; j0 < e->n; j0 += CHUNK) {
                const size_t m = e->n - j0 < CHUNK ? e->n - j0 : CHUNK;
                wing_flow fl[2];
                bem_eng_flow_fast_pair(e, &ws[0], &hf, j0, m, &fl[0], &fl[1]);
                for (int c = 0; c < 2; c++) {
                    bem_eng_sum_elements(e, &fl[c], j0, m, x[c]);
                    if (element)
                        effect_elements(e, &ts[c], &ws[c], &fl[c], j0, m, dr, &est[c], &bad[c], tau,
                                        side, sum_pa[c]);
                }
            }
            for (int c = 0; c < 2; c++) {
                terms_side_end(&ts[c], sum_pa[c], &bad[c], tau, side);
                frame_add(ws[0].frame, x[c], (double *[3]){pa[c][side], d0[c][side], am[c][side]});
            }
        }
    }
    sweep_finish(e, wb, (const double(*)[3])pa[0], (const double(*)[3])d0[0],
                 (const double(*)[3])am[0], acc[0], att[0], out);
    sweep_finish(e, fz, (const double(*)[3])pa[1], (const double(*)[3])d0[1],
                 (const double(*)[3])am[1], acc[1], att[1], iv);
}

/* What a row and its frozen copy start with: the copy in e->frozen and, for
 * the fast kernel, wb's sweep begun (its mean chord). The reference kernel
 * evaluates every point with the whole state of the body, translation
 * included, so its callers sweep twice. *which: whose an error is, 0 wb's,
 * 1 the copy's. */
static bem_status pair_begin(bem_engine *e, const bem_wingbeat *wb, double *mean_chord, int *which,
                             bem_error *err)
{
    *which = 1;
    bem_status st = freeze(e, wb, err);
    if (st != BEM_OK) return st;
    *which = 0;
    return e->opt.kernel == BEM_KERNEL_REFERENCE ? BEM_OK : bem_eng_begin(e, wb, mean_chord, err);
}

bem_status bem_eng_sums_pair(bem_engine *e, const bem_wingbeat *wb, bem_sums *out, bem_sums *iv,
                             int *which, bem_error *err)
{
    double mean_chord;
    bem_status st = pair_begin(e, wb, &mean_chord, which, err);
    if (st != BEM_OK) return st;
    if (e->opt.kernel == BEM_KERNEL_REFERENCE) {
        st = bem_eng_sweep(e, wb, NULL, NULL, out, err);
        if (st != BEM_OK) return st;
        *which = 1;
        return bem_eng_sweep(e, &e->frozen, NULL, NULL, iv, err);
    }
    own_terms store[2];
    term_set ts[2] = {own_term_set(e, &store[0]), own_term_set(e, &store[1])};
    term_fault bad[2];
    bem_element_state est[2];
    sweep_pair_fast(e, wb, &e->frozen, mean_chord, ts, est, bad, out, iv);
    for (int c = 0; c < 2; c++) {
        bem_sums *o = c ? iv : out;
        const bem_wingbeat *w = c ? &e->frozen : wb;
        effect_finish(e, &est[c], w, store[c].extra, MN / e->opt.n_t, o, &bad[c]);
        *which = c;
        st = check_sums(e, e->terms, o, w, &bad[c], err);
        if (st != BEM_OK) return st;
    }
    return BEM_OK;
}

bem_status bem_engine_columns_iv(bem_engine *e, const bem_wingbeat *wb, const bem_term *terms,
                                 int n, double *scratch, double *cols, double *cols_iv, int *which,
                                 bem_error *err)
{
    double mean_chord;
    bem_status st = pair_begin(e, wb, &mean_chord, which, err);
    if (st != BEM_OK) return st;
    if (e->opt.kernel == BEM_KERNEL_REFERENCE) {
        st = bem_engine_columns(e, wb, terms, n, scratch, cols, err);
        if (st != BEM_OK) return st;
        *which = 1;
        return bem_engine_columns(e, &e->frozen, terms, n, scratch, cols_iv, err);
    }
    term_set ts[2] = {columns_terms(terms, n, scratch),
                      columns_terms(terms, n, scratch + BEM_COLUMNS_SCRATCH(n))};
    term_fault bad[2];
    bem_element_state est[2];
    bem_sums out[2];
    sweep_pair_fast(e, wb, &e->frozen, mean_chord, ts, est, bad, &out[0], &out[1]);
    for (int c = 0; c < 2 && st == BEM_OK; c++) {
        *which = c;
        st = columns_done(e, c ? &e->frozen : wb, &ts[c], &est[c], &out[c], &bad[c],
                          c ? cols_iv : cols, err);
    }
    return st;
}

bem_status bem_engine_sums(bem_engine *e, const bem_wingbeat *wb, bem_sums *out, bem_error *err)
{
    return bem_eng_sweep(e, wb, NULL, NULL, out, err);
}

bem_status bem_engine_sums_keep(bem_engine *e, const bem_wingbeat *wb, bem_sums *out,
                                bem_error *err)
{
    e->kept_n = 0;
    bem_status st = bem_eng_keep_alloc(e, err);
    if (st == BEM_OK) st = own_sweep(e, wb, NULL, NULL, BEM_KIN_KEEP, out, err);
    if (st == BEM_OK) e->kept_n = e->opt.n_t;
    return st;
}

bem_status bem_engine_sums_moved(bem_engine *e, const bem_wingbeat *wb, bem_sums *out,
                                 bem_error *err)
{
    if (e->kept_n != e->opt.n_t)
        return bem_error_set(err, BEM_ERR_RANGE, "moved sums without a kept wingbeat");
    return own_sweep(e, wb, NULL, NULL, BEM_KIN_MOVED, out, err);
}
