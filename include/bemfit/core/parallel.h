/*
 * A small pool of worker threads (POSIX threads) for loops whose iterations
 * are independent, such as the wingbeats of a data set.
 *
 * bem_workers_run calls fn(ctx, worker, i) once for every i in [0, n),
 * spread over the threads of the pool, and returns when all calls are done.
 * Iterations are handed out dynamically, so which thread runs which i varies
 * from run to run: results are reproducible for any thread count exactly
 * when each iteration writes only its own output (no reduction across
 * iterations). `worker` (0..count-1, 0 being the calling thread) indexes
 * per-thread state such as a blade-element engine, which is not thread safe.
 *
 * The library never chooses a thread count itself and never reads the
 * environment: the caller does (bemfit: --threads, OMP_NUM_THREADS, online
 * cores). Create with bem_workers_new, release with bem_workers_free
 * (accepts NULL), which joins the threads. A pool is used by one thread at a
 * time; fn must not call bem_workers_run on the same pool.
 */
#ifndef BEMFIT_PARALLEL_H
#define BEMFIT_PARALLEL_H

#include <stddef.h>
#include "bemfit/core/error.h"

#ifdef __cplusplus
extern "C" {
#endif

#define BEM_MAX_THREADS 256

typedef struct bem_workers bem_workers;

typedef void (*bem_work_fn)(void *ctx, int worker, size_t i);

/* n_threads in 1..BEM_MAX_THREADS (BEM_ERR_RANGE otherwise); a pool of one
 * runs everything on the calling thread and starts no thread at all.
 * BEM_ERR_NOMEM when a thread cannot be started. */
bem_workers *bem_workers_new(int n_threads, bem_error *err);
void bem_workers_free(bem_workers *w);

/* The pool's threads, the caller's included: the range of `worker`. */
int bem_workers_count(const bem_workers *w);

void bem_workers_run(bem_workers *w, size_t n, bem_work_fn fn, void *ctx);

/* bem_workers_run in two halves, so that the calling thread can do other
 * work (read the next batch) while the other threads start on this one:
 * bem_workers_start hands the loop to the other threads and returns at once;
 * bem_workers_wait joins the calling thread to what is left of it and
 * returns when every iteration is done. Between the two, the pool must not
 * be used otherwise. With a pool of one, all the work happens in wait. */
void bem_workers_start(bem_workers *w, size_t n, bem_work_fn fn, void *ctx);
void bem_workers_wait(bem_workers *w);

#ifdef __cplusplus
}
#endif
#endif
