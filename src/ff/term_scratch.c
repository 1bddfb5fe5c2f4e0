#include "ff/term_scratch.h"
#include "core/error.h"
#include <stdlib.h>

tn_status tn_scratch_reserve(void **buf, size_t *cap, size_t count, size_t elem_size, const char *what)
{
    if (count <= *cap && *buf != NULL) return TN_OK;
    size_t grown_cap = count + count / 4 + 16;
    void *grown = realloc(*buf, grown_cap * elem_size);
    if (grown == NULL) return tn_error(TN_ERR_NOMEM, "cannot allocate scratch for %s (%zu elements)", what, count);
    *buf = grown;
    *cap = grown_cap;
    return TN_OK;
}

void tn_block_sums_reduce(const tn_block_sum *blocks, int n_blocks, tn_term_result *result)
{
    for (int b = 0; b < n_blocks; b++) {
        result->energy += blocks[b].energy;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) result->virial[i][j] += blocks[b].virial[i][j];
    }
}
