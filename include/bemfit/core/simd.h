/*
 * Loops compiled for wider vector instruction sets too: the loader picks the
 * version the machine has (GNU ifunc). A cloned loop's vectors run across
 * independent items (elements, steps, reference points), each lane doing
 * one item's operations of the plain loop in its order; the library is
 * built with -ffp-contract=off and sqrt is correctly rounded, so every
 * version computes bitwise the same. Without ifunc support a clone is the
 * plain function.
 */
#ifndef BEMFIT_CORE_SIMD_H
#define BEMFIT_CORE_SIMD_H

#if defined(__x86_64__) && defined(__GLIBC__) && defined(__has_attribute)
#if __has_attribute(target_clones)
#define BEM_CLONES_AVX2 __attribute__((target_clones("avx2", "default")))
#define BEM_CLONES_AVX512 __attribute__((target_clones("avx512f", "avx2", "default")))
#endif
#endif
#ifndef BEM_CLONES_AVX2
#define BEM_CLONES_AVX2
#define BEM_CLONES_AVX512
#endif

#include <stdint.h>
#include <string.h>

/* m ? a : b by the bits, for a cloned loop: GCC keeps an ordered comparison
 * that selects (it may raise a flag) and a chain of more than a few
 * conditional expressions as branches, and the loop then stays scalar. */
static inline double bem_select(int m, double a, double b)
{
    const uint64_t k = -(uint64_t)m;
    uint64_t ua, ub;
    memcpy(&ua, &a, sizeof ua);
    memcpy(&ub, &b, sizeof ub);
    const uint64_t r = (ua & k) | (ub & ~k);
    double out;
    memcpy(&out, &r, sizeof out);
    return out;
}

#endif
