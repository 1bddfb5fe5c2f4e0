#include "ff/term_scratch.h"

void tn_block_sums_reduce(const tn_block_sum *blocks, int n_blocks, tn_term_result *result)
{
    for (int b = 0; b < n_blocks; b++) {
        result->energy += blocks[b].energy;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) result->virial[i][j] += blocks[b].virial[i][j];
    }
}
