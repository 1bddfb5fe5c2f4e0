/* A deform checkpoint hook for the tests: writes the checkpoint (system + loop state) to `path` and stops
 * the run (an input error) once the point reaches stop_at, as a killed run would after that checkpoint. */
#ifndef TN_TEST_DEFORM_STOP_H
#define TN_TEST_DEFORM_STOP_H
#include "core/error.h"
#include "experiments/deform.h"
#include "io/checkpoint.h"
#include <stdlib.h>

typedef struct {
    const char *path;
    long stop_at;
} stop_ctx;

static inline tn_status save_and_maybe_stop(void *v, const tn_system *sys, const tn_deform_state *state)
{
    stop_ctx *c = v;
    void *buf;
    size_t size;
    TN_TRY(tn_deform_state_pack(state, &buf, &size));
    tn_checkpoint_meta meta = {.extra = buf, .extra_size = size};
    tn_status st = tn_checkpoint_write(c->path, sys, &meta);
    free(buf);
    if (st == TN_OK && state->point >= c->stop_at) return tn_error(TN_ERR_INPUT, "stopped for the test");
    return st;
}
#endif
