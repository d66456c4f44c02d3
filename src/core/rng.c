/* xoshiro256** and splitmix64 (rng.h): random streams in the caller's state. */
#include "bemfit/core/rng.h"

uint64_t bem_splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

void bem_rng_seed(bem_rng *r, uint64_t seed)
{
    for (int i = 0; i < 4; i++) r->s[i] = bem_splitmix64(&seed);
}

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

uint64_t bem_rng_next(bem_rng *r)
{
    uint64_t *s = r->s;
    const uint64_t out = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return out;
}

double bem_rng_uniform(bem_rng *r) { return (double)(bem_rng_next(r) >> 11) * 0x1.0p-53; }

uint32_t bem_rng_below(bem_rng *r, uint32_t n)
{
    uint64_t m = (bem_rng_next(r) >> 32) * (uint64_t)n;
    uint32_t low = (uint32_t)m;
    if (low < n) {
        const uint32_t t = (uint32_t)(-n) % n;
        while (low < t) {
            m = (bem_rng_next(r) >> 32) * (uint64_t)n;
            low = (uint32_t)m;
        }
    }
    return (uint32_t)(m >> 32);
}
