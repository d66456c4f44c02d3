/*
 * Shards of a run for a cluster (`--shard K/N`, `bemfit merge`): a run of
 * many independent items (replicates, draws, sequences) split into N
 * contiguous parts, the K-th computed on its own. Each item's random stream
 * is a function of its global index, so the union of the parts is the whole
 * run and merging them in index order reproduces it bitwise.
 */
#ifndef BEMFIT_CORE_SHARD_H
#define BEMFIT_CORE_SHARD_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Shards are 1..BEM_SHARD_MAX: more parts than this is no cluster's array. */
#define BEM_SHARD_MAX 1000000L

/* The K-th of N parts (1 <= k <= n); n = 0: the whole run, not sharded. */
typedef struct {
    long k, n;
} bem_shard;

/* The items [*lo, *hi) of shard s of a run of total items: floor(total
 * (k - 1) / n) up to floor(total k / n), so that the parts are contiguous,
 * cover 0..total once and differ in size by at most one (a part may be
 * empty when n > total). The whole run when s->n == 0. */
void bem_shard_range(size_t total, const bem_shard *s, size_t *lo, size_t *hi);

#ifdef __cplusplus
}
#endif
#endif
