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

#endif
