/* Shared helpers of the bonded terms: fixed-order block accumulation of energy and virial
 * (results bitwise independent of the thread count). Scratch arrays grow with tn_reserve(). */
#ifndef TN_FF_TERM_SCRATCH_H
#define TN_FF_TERM_SCRATCH_H
#include "ff/forcefield.h"
#include "core/util.h"
#include <stddef.h>

/* Elements per accumulation block. The blocks go to the threads in consecutive runs (schedule(static)), as
 * the nodes of every other loop of a step do, so a thread works on the nodes whose positions and forces
 * are already in its core's cache: dealt in turn (schedule(static, 1)), the bending term of a 1,302-node
 * film took as long on two threads as on one (24 of 26 us). With 1,024 per block that film had two blocks
 * and one thread did four fifths of the work; with 64 its 21 blocks split 11 / 10. */
enum { TN_BLOCK = 64 };

typedef struct {
    double energy;
    double virial[3][3];
} tn_block_sum;

/* Adds the block sums in block order into result. */
void tn_block_sums_reduce(const tn_block_sum *blocks, int n_blocks, tn_term_result *result);

/* The end of a bonded term's call: an error naming the node of a zero-length segment (bad >= 0), else the
 * block sums into result when they were asked for. */
tn_status tn_bonded_end(const char *term, const tn_system *sys, int bad, int want_sums, const tn_block_sum *blocks,
                        int n_blocks, tn_term_result *result);

/* A flag that threads of a region set with `omp atomic write`, read after a barrier: every thread reads
 * the same value, so all or none of them take a worksharing loop that depends on it. */
static inline int tn_shared_flag(const int *flag)
{
    int value;
#pragma omp atomic read
    value = *flag;
    return value;
}

/* virial += d (outer) f */
static inline void tn_virial_add(double virial[3][3], const double d[3], const double f[3])
{
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) virial[a][b] += d[a] * f[b];
}
#endif
