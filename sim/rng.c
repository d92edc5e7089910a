/* rng.c — the world's deterministic random numbers: xoshiro256** (Blackman & Vigna) seeded
 * through splitmix64, uniform doubles from the top 53 bits, normal deviates by Box–Muller.
 * Same seed and the same sequence of calls give the same numbers, bit for bit. */
#include "sim_int.h"

#include <math.h>

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

void gn_simi_rng_seed(gn_simi_rng *r, uint64_t seed)
{
    uint64_t x = seed;
    for (int k = 0; k < 4; k++)
        r->s[k] = splitmix64(&x);
}

uint64_t gn_simi_rng_next(gn_simi_rng *r)
{
    uint64_t *s = r->s;
    uint64_t out = rotl(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return out;
}

double gn_simi_rng_uniform(gn_simi_rng *r)
{
    return (double)(gn_simi_rng_next(r) >> 11) * 0x1.0p-53;
}

double gn_simi_rng_gauss(gn_simi_rng *r)
{
    double u1 = 1.0 - gn_simi_rng_uniform(r); /* (0, 1]: log is finite */
    double u2 = gn_simi_rng_uniform(r);
    return sqrt(-2.0 * log(u1)) * cos(2.0 * M_PI * u2);
}
