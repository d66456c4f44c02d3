/*
 * Arrays the library owns: growth by doubling, freeing a struct's arrays in
 * one statement, and the order of doubles for qsort. One rule each, so that
 * every growing buffer, destructor and sort in the tree behaves alike.
 */
#ifndef BEMFIT_CORE_ARRAY_H
#define BEMFIT_CORE_ARRAY_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Room for `need` elements of `size` bytes in the array whose address is
 * `array` (the address of any object pointer) and whose capacity, in
 * elements, is *cap: the capacity doubles, from `first` when it is 0, until
 * it holds `need`. Returns 1 (nothing moves when it already holds them), or
 * 0 out of memory or on size overflow with the array and *cap unchanged. */
int bem_grow(void *array, size_t *cap, size_t need, size_t size, size_t first);

/* free() of each of the n blocks (any may be NULL). */
void bem_free_blocks(void *const *blocks, size_t n);
/* BEM_FREE(p->a, p->b, ...): a destructor's frees in one statement. */
#define BEM_FREE(...)                                                        \
    bem_free_blocks((void *const[]){__VA_ARGS__},                            \
                    sizeof((void *const[]){__VA_ARGS__}) / sizeof(void *))

/* qsort order of doubles: ascending, equal values tie. */
int bem_cmp_double(const void *a, const void *b);

/* The k-th smallest (0-based) of v[0..n), k < n: the value v[k] would have
 * after qsort with bem_cmp_double, in expected O(n) time instead of
 * O(n log n). v is reordered so that it holds that value at k, none greater
 * before it and none smaller after it (so a larger k is then selected in
 * v + k). v must hold no NaN. */
double bem_select_double(double *v, size_t n, size_t k);

#ifdef __cplusplus
}
#endif

#endif
