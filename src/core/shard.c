/* The split of a run into shards (shard.h): which items a part computes. */
#include "bemfit/core/shard.h"

/* total * j / n without overflow: total and j both fit in 32 bits in
 * practice, but the product of two size_t may not, so split total. */
static size_t share(size_t total, size_t j, size_t n)
{
    return total / n * j + total % n * j / n;
}

void bem_shard_range(size_t total, const bem_shard *s, size_t *lo, size_t *hi)
{
    if (s->n <= 0) {
        *lo = 0;
        *hi = total;
        return;
    }
    const size_t n = (size_t)s->n, k = (size_t)s->k;
    *lo = share(total, k - 1, n);
    *hi = share(total, k, n);
}
