#include "core/rng.h"
#include "core/constants.h"
#include <Random123/philox.h>
#include <math.h>

/* Maps a 64-bit integer to (0, 1): 53 random bits, offset by half a step so 0 is never returned. */
static double to_open_unit(uint64_t x) { return ((double)(x >> 11) + 0.5) * (1.0 / 9007199254740992.0); }

void tn_rng_uniform4(uint64_t seed, tn_rng_purpose purpose, uint64_t entity, uint64_t step, double u[4])
{
    philox4x64_ctr_t ctr = {{entity, step, 0, 0}};
    philox4x64_key_t key = {{seed, (uint64_t)purpose}};
    philox4x64_ctr_t r = philox4x64(ctr, key);
    for (int i = 0; i < 4; i++) u[i] = to_open_unit(r.v[i]);
}

void tn_rng_normal4(uint64_t seed, tn_rng_purpose purpose, uint64_t entity, uint64_t step, double g[4])
{
    double u[4];
    tn_rng_uniform4(seed, purpose, entity, step, u);
    for (int i = 0; i < 4; i += 2) {
        double radius = sqrt(-2.0 * log(u[i]));
        g[i] = radius * cos(2.0 * TN_PI * u[i + 1]);
        g[i + 1] = radius * sin(2.0 * TN_PI * u[i + 1]);
    }
}
