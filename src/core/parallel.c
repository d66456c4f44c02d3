/* The worker-thread pool on POSIX threads (parallel.h): each item of a loop
 * exactly once, the threads kept between runs. */
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
#include "bemfit/core/parallel.h"

typedef struct {
    bem_workers *pool;
    int id;
} helper_arg;

struct bem_workers {
    int n;                /* threads, the caller's included */
    int started;          /* helper threads running */
    pthread_t *threads;   /* n - 1 helpers */
    helper_arg *args;
    pthread_mutex_t mu;
    pthread_cond_t start; /* a new run (or quit) is posted */
    pthread_cond_t done;  /* the last helper finished the run */
    unsigned long gen;    /* runs posted so far */
    int quit;
    int busy;             /* helpers not yet done with the current run */
    bem_work_fn fn;
    void *ctx;
    size_t n_items;
    atomic_size_t next;   /* next iteration to hand out */
};

/* Iterations are handed out one at a time: each one (a wingbeat) is tens of
 * microseconds of work, so the atomic increment costs nothing and the load
 * stays balanced to the last iteration. */
static void work(bem_workers *w, int worker)
{
    for (;;) {
        size_t i = atomic_fetch_add_explicit(&w->next, 1, memory_order_relaxed);
        if (i >= w->n_items) break;
        w->fn(w->ctx, worker, i);
    }
}

static void *helper(void *p)
{
    const helper_arg *a = p;
    bem_workers *w = a->pool;
    unsigned long seen = 0;
    pthread_mutex_lock(&w->mu);
    for (;;) {
        while (w->gen == seen && !w->quit) pthread_cond_wait(&w->start, &w->mu);
        if (w->quit) break;
        seen = w->gen;
        pthread_mutex_unlock(&w->mu);
        work(w, a->id);
        pthread_mutex_lock(&w->mu);
        if (--w->busy == 0) pthread_cond_signal(&w->done);
    }
    pthread_mutex_unlock(&w->mu);
    return NULL;
}

int bem_workers_count(const bem_workers *w) { return w->n; }

void bem_workers_free(bem_workers *w)
{
    if (!w) return;
    pthread_mutex_lock(&w->mu);
    w->quit = 1;
    pthread_cond_broadcast(&w->start);
    pthread_mutex_unlock(&w->mu);
    for (int i = 0; i < w->started; i++) pthread_join(w->threads[i], NULL);
    pthread_cond_destroy(&w->start);
    pthread_cond_destroy(&w->done);
    pthread_mutex_destroy(&w->mu);
    BEM_FREE(w->threads, w->args, w);
}

bem_workers *bem_workers_new(int n_threads, bem_error *err)
{
    if (n_threads < 1 || n_threads > BEM_MAX_THREADS) {
        bem_error_set(err, BEM_ERR_RANGE, "threads: expected an integer in 1..%d, got %d",
                      BEM_MAX_THREADS, n_threads);
        return NULL;
    }
    bem_workers *w = calloc(1, sizeof *w);
    if (!w) goto nomem;
    w->n = n_threads;
    pthread_mutex_init(&w->mu, NULL);
    pthread_cond_init(&w->start, NULL);
    pthread_cond_init(&w->done, NULL);
    atomic_init(&w->next, 0);
    size_t nh = (size_t)n_threads - 1;
    w->threads = calloc(nh ? nh : 1, sizeof *w->threads);
    w->args = calloc(nh ? nh : 1, sizeof *w->args);
    if (!w->threads || !w->args) goto nomem;
    for (int i = 0; i < n_threads - 1; i++) {
        w->args[i] = (helper_arg){w, i + 1};
        int rc = pthread_create(&w->threads[i], NULL, helper, &w->args[i]);
        if (rc != 0) {
            bem_error_set(err, BEM_ERR_NOMEM, "cannot start thread %d of %d: %s", i + 2,
                          n_threads, strerror(rc));
            bem_workers_free(w);
            return NULL;
        }
        w->started++;
    }
    return w;
nomem:
    bem_workers_free(w);
    bem_error_set(err, BEM_ERR_NOMEM, "out of memory for %d threads", n_threads);
    return NULL;
}

void bem_workers_start(bem_workers *w, size_t n, bem_work_fn fn, void *ctx)
{
    w->fn = fn;
    w->ctx = ctx;
    w->n_items = n;
    atomic_store_explicit(&w->next, 0, memory_order_relaxed);
    if (w->n == 1 || n == 0) return;
    pthread_mutex_lock(&w->mu);
    w->busy = w->n - 1;
    w->gen++;
    pthread_cond_broadcast(&w->start);
    pthread_mutex_unlock(&w->mu);
}

void bem_workers_wait(bem_workers *w)
{
    work(w, 0);
    if (w->n == 1 || w->n_items == 0) return;
    /* The helpers' writes become visible here: each one drops busy under the
     * mutex after its last iteration. */
    pthread_mutex_lock(&w->mu);
    while (w->busy > 0) pthread_cond_wait(&w->done, &w->mu);
    pthread_mutex_unlock(&w->mu);
}

void bem_workers_run(bem_workers *w, size_t n, bem_work_fn fn, void *ctx)
{
    bem_workers_start(w, n, fn, ctx);
    bem_workers_wait(w);
}
