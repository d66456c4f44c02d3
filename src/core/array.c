/* Array growth, grouped frees, and the order and selection of doubles (array.h). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"

int bem_grow(void *array, size_t *cap, size_t need, size_t size, size_t first)
{
    if (need <= *cap) return 1;
    size_t c = *cap ? *cap : first;
    if (c == 0) c = 1;
    while (c < need) {
        if (c > SIZE_MAX / 2) return 0;
        c *= 2;
    }
    if (size && c > SIZE_MAX / size) return 0;
    /* The pointer is read and stored as bytes: `array` may be the address of
     * any object pointer, which void * represents alike on every target the
     * library builds for. */
    void *old, *p;
    memcpy(&old, array, sizeof old);
    if (!(p = realloc(old, c * size))) return 0;
    memcpy(array, &p, sizeof p);
    *cap = c;
    return 1;
}

void bem_free_blocks(void *const *blocks, size_t n)
{
    for (size_t i = 0; i < n; i++) free(blocks[i]);
}

int bem_cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void swap_double(double *a, double *b)
{
    const double t = *a;
    *a = *b;
    *b = t;
}

double bem_select_double(double *v, size_t n, size_t k)
{
    size_t lo = 0, hi = n; /* v[k] is settled within [lo, hi) */
    /* Median-of-three pivots shrink the range geometrically on any input but
     * a crafted one; past twice log2 n rounds, the rest is sorted. */
    int rounds = 0;
    for (size_t m = n; m; m >>= 1) rounds += 2;
    while (hi - lo > 16) {
        if (rounds-- == 0) {
            qsort(v + lo, hi - lo, sizeof *v, bem_cmp_double);
            return v[k];
        }
        const double a = v[lo], b = v[lo + (hi - lo) / 2], c = v[hi - 1];
        const double p = a < b ? (b < c ? b : (a < c ? c : a)) : (a < c ? a : (b < c ? c : b));
        /* Three ways, [lo, lt) < p, [lt, gt) = p, [gt, hi) > p: runs of
         * equal values end a round instead of costing one each. */
        size_t lt = lo, i = lo, gt = hi;
        while (i < gt) {
            if (v[i] < p) swap_double(&v[lt++], &v[i++]);
            else if (v[i] > p) swap_double(&v[i], &v[--gt]);
            else i++;
        }
        if (k < lt) hi = lt;
        else if (k >= gt) lo = gt;
        else return v[k];
    }
    for (size_t i = lo + 1; i < hi; i++)
        for (size_t j = i; j > lo && v[j] < v[j - 1]; j--) swap_double(&v[j], &v[j - 1]);
    return v[k];
}
