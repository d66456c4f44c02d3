/* The simulator's random streams (sim_internal.h): xoshiro256** seeded per
 * (seed, purpose, index), with normal and truncated-normal deviates. */
#include <math.h>

#include "bemfit/core/constants.h"
#include "sim_internal.h"

/* The state is hashed out of the three numbers by splitmix64, as its
 * authors recommend for seeding xoshiro. */
void bem_sim_rng_seed(rng *r, uint64_t seed, uint64_t purpose, uint64_t index)
{
    uint64_t x = seed;
    x = bem_splitmix64(&x) ^ purpose;
    x = bem_splitmix64(&x) ^ index;
    for (int i = 0; i < 4; i++) r->g.s[i] = bem_splitmix64(&x);
    r->has_spare = 0;
    r->spare = 0.0;
}

double bem_sim_rng_uniform(rng *r) { return bem_rng_uniform(&r->g); }

double bem_sim_rng_range(rng *r, double lo, double hi) { return lo + (hi - lo) * bem_sim_rng_uniform(r); }

/* Standard normal by Box-Muller, both deviates used. */
double bem_sim_rng_normal(rng *r)
{
    if (r->has_spare) {
        r->has_spare = 0;
        return r->spare;
    }
    const double u1 = 1.0 - bem_sim_rng_uniform(r), u2 = bem_sim_rng_uniform(r);
    const double rad = sqrt(-2.0 * log(u1)), th = 2.0 * BEM_PI * u2;
    r->spare = rad * sin(th);
    r->has_spare = 1;
    return rad * cos(th);
}

/* Normal(mean, sd) truncated to [lo, hi] by rejection (the bounds used here
 * keep the acceptance above 90 %, so the cap on tries is never reached in
 * practice; it only keeps a pathological call finite). */
double bem_sim_rng_trunc_normal(rng *r, double mean, double sd, double lo, double hi)
{
    for (int i = 0; i < 1000; i++) {
        const double x = mean + sd * bem_sim_rng_normal(r);
        if (x >= lo && x <= hi) return x;
    }
    return fmin(hi, fmax(lo, mean));
}
