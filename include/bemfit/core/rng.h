/*
 * Random numbers for the simulator, subsampling and cross-validation:
 * xoshiro256** (Blackman & Vigna 2018) seeded through splitmix64, so that any
 * 64-bit seed, 0 included, gives a good state. The state lives in the
 * caller's bem_rng: there is no global generator, and a stream is a function
 * of its seed alone, whatever the thread count.
 */
#ifndef BEMFIT_RNG_H
#define BEMFIT_RNG_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    uint64_t s[4];
} bem_rng;

/* The splitmix64 step: advances *x and returns a well-mixed 64-bit value. */
uint64_t bem_splitmix64(uint64_t *x);

/* State from four splitmix64 draws of seed. */
void bem_rng_seed(bem_rng *r, uint64_t seed);
uint64_t bem_rng_next(bem_rng *r);
/* Uniform in [0, 1), 53 random bits. */
double bem_rng_uniform(bem_rng *r);
/* Uniform in [0, n), n < 2^32, without modulo bias (Lemire 2019). */
uint32_t bem_rng_below(bem_rng *r, uint32_t n);

#ifdef __cplusplus
}
#endif
#endif
