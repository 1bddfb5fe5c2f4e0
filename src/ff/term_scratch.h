/* Shared helpers of the bonded terms: fixed-order block accumulation of energy and virial
 * (results bitwise independent of the thread count). Scratch arrays grow with tn_reserve(). */
#ifndef TN_FF_TERM_SCRATCH_H
#define TN_FF_TERM_SCRATCH_H
#include "ff/forcefield.h"
#include "core/util.h"
#include <stddef.h>

/* Elements per accumulation block; the blocks are dealt to the threads in turn (schedule(static, 1)):
 * with 1,024 a film of 1,302 nodes had two blocks and one thread did four fifths of the work. */
enum { TN_BLOCK = 128 };

typedef struct {
    double energy;
    double virial[3][3];
} tn_block_sum;

/* Adds the block sums in block order into result. */
void tn_block_sums_reduce(const tn_block_sum *blocks, int n_blocks, tn_term_result *result);

/* virial += d (outer) f */
static inline void tn_virial_add(double virial[3][3], const double d[3], const double f[3])
{
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) virial[a][b] += d[a] * f[b];
}
#endif
