/* Counter-based random numbers (Random123 Philox-4x64): a draw is a pure function of
 * (seed, purpose, entity, step), so results do not depend on thread count or work split. */
#ifndef TN_CORE_RNG_H
#define TN_CORE_RNG_H
#include <stdint.h>

/* Call sites that draw random numbers; keeps streams of different purposes independent. */
typedef enum {
    TN_RNG_VELOCITY_INIT = 1,
    TN_RNG_BUILD = 2,
    TN_RNG_CROSSLINK = 3,
    TN_RNG_THERMOSTAT = 4
} tn_rng_purpose;

/* Four uniform numbers in (0, 1) for (seed, purpose, entity, step). */
void tn_rng_uniform4(uint64_t seed, tn_rng_purpose purpose, uint64_t entity, uint64_t step, double u[4]);
/* Four standard normal numbers (Box-Muller on the uniforms above). */
void tn_rng_normal4(uint64_t seed, tn_rng_purpose purpose, uint64_t entity, uint64_t step, double g[4]);
#endif
