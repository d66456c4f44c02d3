/* Many wingbeats' sums, or force histories, on several threads (blade.h):
 * helper engines copied from the caller's, on core/parallel; results do not
 * depend on the count. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "engine_internal.h"

/* Failures are numbered as in the interleaved order of sums and
 * instruments (2 i, 2 i + 1) when the batch has instruments. */
static void batch_one(void *p, int worker, size_t i)
{
    bem_engine *e = p;
    batch_slot *s = &e->slots[worker];
    const history_batch *h = e->batch_history;
    int which = 0;
    const bem_status st =
        h ? bem_engine_history(s->eng, &e->batch_wb[i], h->c_pa, h->c_d0, h->body_axes,
                               h->steps + i * (size_t)e->opt.n_t, h->hist ? &h->hist[i] : NULL,
                               &s->tmp)
        : e->batch_iv ? bem_eng_sums_pair(s->eng, &e->batch_wb[i], &e->batch_out[i],
                                          &e->batch_iv[i], &which, &s->tmp)
                      : bem_engine_sums(s->eng, &e->batch_wb[i], &e->batch_out[i], &s->tmp);
    const size_t at = e->batch_iv ? 2 * i + (size_t)which : i;
    if (st != BEM_OK && at < s->failed) {
        s->failed = at;
        s->err = s->tmp;
    }
}

/* The threads and one helper engine per extra thread, copies of e. */
static bem_status batch_start(bem_engine *e, bem_error *err)
{
    const int nt = e->opt.threads;
    bem_status st = BEM_OK;
    e->slots = calloc((size_t)nt, sizeof *e->slots);
    if (!e->slots) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for %d threads", nt);
    e->slots[0].eng = e;
    bem_options one = e->opt;
    one.threads = 1;
    for (int i = 1; i < nt && st == BEM_OK; i++) {
        bem_engine *h = bem_eng_alloc(&one, e->n_shapes);
        e->slots[i].eng = h;
        if (!h) {
            st = bem_error_set(err, BEM_ERR_NOMEM,
                               "out of memory for the blade elements of thread %d", i + 1);
            break;
        }
        memcpy(h->shape_c, e->shape_c, e->n_shapes * e->n * sizeof *h->shape_c);
        memcpy(h->shape_xle, e->shape_xle, e->n_shapes * e->n * sizeof *h->shape_xle);
        memcpy(h->shape_mean, e->shape_mean, e->n_shapes * sizeof *h->shape_mean);
        memcpy(h->shape_ok, e->shape_ok, e->n_shapes);
        bem_eng_copy_effects(h, e);
    }
    if (st == BEM_OK && !(e->workers = bem_workers_new(nt, err)))
        st = err ? err->code : BEM_ERR_NOMEM;
    if (st != BEM_OK) {
        for (int i = 1; i < nt; i++) bem_engine_free(e->slots[i].eng);
        free(e->slots);
        e->slots = NULL;
    }
    return st;
}

/* The batch handed to the threads: sums (with instruments when iv) or,
 * when h, histories. */
static bem_status batch_run(bem_engine *e, size_t n, const bem_wingbeat *wb, bem_sums *out,
                            bem_sums *iv, const history_batch *h, bem_error *err)
{
    if (!e->workers) {
        bem_status st = batch_start(e, err);
        if (st != BEM_OK) return st;
    }
    for (int i = 0; i < e->opt.threads; i++) e->slots[i].failed = SIZE_MAX;
    e->batch_wb = wb;
    e->batch_out = out;
    e->batch_iv = iv;
    e->batch_history = h;
    bem_workers_start(e->workers, n, batch_one, e);
    return BEM_OK;
}

bem_status bem_engine_sums_iv_start(bem_engine *e, size_t n, const bem_wingbeat *wb,
                                    bem_sums *out, bem_sums *iv, bem_error *err)
{
    return batch_run(e, n, wb, out, iv, NULL, err);
}

bem_status bem_engine_sums_start(bem_engine *e, size_t n, const bem_wingbeat *wb, bem_sums *out,
                                 bem_error *err)
{
    return bem_engine_sums_iv_start(e, n, wb, out, NULL, err);
}

bem_status bem_engine_sums_finish(bem_engine *e, size_t *failed, bem_error *err)
{
    if (!e->workers) return BEM_OK; /* no batch was started */
    bem_workers_wait(e->workers);
    const batch_slot *first = NULL;
    for (int i = 0; i < e->opt.threads; i++)
        if (e->slots[i].failed != SIZE_MAX && (!first || e->slots[i].failed < first->failed))
            first = &e->slots[i];
    if (!first) return BEM_OK;
    if (failed) *failed = first->failed;
    if (err) *err = first->err;
    return first->err.code;
}

bem_status bem_engine_sums_batch(bem_engine *e, size_t n, const bem_wingbeat *wb, bem_sums *out,
                                 size_t *failed, bem_error *err)
{
    bem_status st = bem_engine_sums_start(e, n, wb, out, err);
    if (st != BEM_OK) {
        if (failed) *failed = 0;
        return st;
    }
    return bem_engine_sums_finish(e, failed, err);
}

bem_status bem_engine_sums_iv_batch(bem_engine *e, size_t n, const bem_wingbeat *wb,
                                    bem_sums *out, bem_sums *iv, size_t *failed, bem_error *err)
{
    bem_status st = bem_engine_sums_iv_start(e, n, wb, out, iv, err);
    if (st != BEM_OK) {
        if (failed) *failed = 0;
        return st;
    }
    return bem_engine_sums_finish(e, failed, err);
}

bem_status bem_engine_history_batch(bem_engine *e, size_t n, const bem_wingbeat *wb, double c_pa,
                                   double c_d0, int body_axes, bem_history_step *steps,
                                   bem_alpha_hist *hist, size_t *failed, bem_error *err)
{
    const history_batch h = {c_pa, c_d0, body_axes, steps, hist};
    bem_status st = batch_run(e, n, wb, NULL, NULL, &h, err);
    if (st != BEM_OK) {
        if (failed) *failed = 0;
        return st;
    }
    st = bem_engine_sums_finish(e, failed, err);
    e->batch_history = NULL; /* h is gone */
    return st;
}

bem_status bem_engine_sums_frozen_batch(bem_engine *e, size_t n, const bem_wingbeat *wb,
                                        bem_sums *out, size_t *failed, bem_error *err)
{
    const size_t chunk = 1024; /* copies alive at once */
    bem_wingbeat_batch b = {.cap = chunk};
    bem_status st = BEM_OK;
    if (failed) *failed = 0;
    for (size_t i = 0; i < n && st == BEM_OK; i += chunk) {
        const size_t m = n - i < chunk ? n - i : chunk;
        b.n = 0;
        for (size_t k = 0; k < m; k++)
            if (!bem_wingbeat_batch_push_frozen(&b, &wb[i + k])) {
                bem_wingbeat_batch_free(&b);
                return bem_error_set(err, BEM_ERR_NOMEM, "out of memory for the instruments");
            }
        size_t bad = 0;
        st = bem_engine_sums_batch(e, m, b.wb, out + i, &bad, err);
        if (st != BEM_OK && failed) *failed = i + bad;
    }
    bem_wingbeat_batch_free(&b);
    return st;
}
