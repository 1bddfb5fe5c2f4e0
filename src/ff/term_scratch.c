#include "ff/term_scratch.h"
#include "core/error.h"

void tn_block_sums_reduce(const tn_block_sum *blocks, int n_blocks, tn_term_result *result)
{
    for (int b = 0; b < n_blocks; b++) {
        result->energy += blocks[b].energy;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) result->virial[i][j] += blocks[b].virial[i][j];
    }
}

tn_status tn_bonded_end(const char *term, const tn_system *sys, int bad, int want_sums, const tn_block_sum *blocks,
                        int n_blocks, tn_term_result *result)
{
    if (bad >= 0)
        return tn_error(TN_ERR_RANGE, "%s: a segment at node %ld (tube %d, node %d of it) has zero length", term,
                        sys->gid[bad], sys->tube[bad], sys->k[bad]);
    if (want_sums) tn_block_sums_reduce(blocks, n_blocks, result);
    return TN_OK;
}
