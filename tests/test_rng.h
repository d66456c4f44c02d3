/* The tests' pseudo-random numbers: deterministic, so a failure reproduces. */
#ifndef BEMFIT_TEST_RNG_H
#define BEMFIT_TEST_RNG_H

#include <stdint.h>

static inline uint64_t test_rng_next(uint64_t *s)
{
    /* splitmix64: small, fast, and good enough for test inputs */
    uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

#endif
