/*
 * The selection of core/array.h against qsort with bem_cmp_double: the k-th
 * smallest of random arrays of every length up to 200 and of 10^5, with and
 * without runs of equal values, and of the orders that defeat simple
 * pivots (sorted, reversed, all equal, organ pipe); and the order it
 * leaves, no element before k greater and none after it smaller.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
#include "check.h"
#include "test_rng.h"

static uint64_t rng_state = 20261218;

static uint64_t rng(void) { return test_rng_next(&rng_state); }

enum { RANDOM, FEW_VALUES, SORTED, REVERSED, EQUAL, ORGAN, N_KINDS };

static void fill(double *v, size_t n, int kind)
{
    for (size_t i = 0; i < n; i++) {
        switch (kind) {
        case RANDOM: v[i] = (double)(rng() >> 11) * 0x1p-53 - 0.5; break;
        case FEW_VALUES: v[i] = (double)(rng() % 5) - 2.0; break;
        case SORTED: v[i] = (double)i; break;
        case REVERSED: v[i] = -(double)i; break;
        case EQUAL: v[i] = 1.5; break;
        default: v[i] = (double)(i < n / 2 ? i : n - i); break;
        }
    }
}

/* Every k of one array (a few of a large one) against the sorted copy. */
static void check_array(size_t n, int kind, size_t n_k)
{
    double *v = malloc(n * sizeof *v), *sorted = malloc(n * sizeof *v), *w = malloc(n * sizeof *w);
    fill(v, n, kind);
    memcpy(sorted, v, n * sizeof *v);
    qsort(sorted, n, sizeof *sorted, bem_cmp_double);
    for (size_t t = 0; t < n_k; t++) {
        const size_t k = n_k >= n ? t : (size_t)(rng() % n);
        memcpy(w, v, n * sizeof *v);
        const double got = bem_select_double(w, n, k);
        int order = w[k] == got;
        for (size_t i = 0; i < n && order; i++) order = i < k ? w[i] <= got : w[i] >= got;
        CHECK(got == sorted[k] && order, "n %zu, kind %d, k %zu: %.17g, sorted %.17g, order %d", n,
              kind, k, got, sorted[k], order);
        /* A larger k in the part after k, as the header allows. */
        if (k + 1 < n) {
            const size_t k2 = k + 1 + (size_t)(rng() % (n - k - 1));
            CHECK(bem_select_double(w + k, n - k, k2 - k) == sorted[k2], "n %zu: second k %zu", n, k2);
        }
    }
    free(v);
    free(sorted);
    free(w);
}

int main(void)
{
    for (int kind = 0; kind < N_KINDS; kind++) {
        for (size_t n = 1; n <= 200; n++) check_array(n, kind, n);
        check_array(100000, kind, 20);
    }
    return check_summary("test_array");
}
