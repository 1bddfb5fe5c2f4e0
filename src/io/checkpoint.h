/* Binary checkpoint: the full dynamic state (positions, velocities, forces, images, masses,
 * topology, step, time, RNG seed), with a 64-bit FNV-1a checksum, written atomically.
 * A run resumed from a checkpoint continues bit-identically (same build, same thread count). */
#ifndef TN_IO_CHECKPOINT_H
#define TN_IO_CHECKPOINT_H
#include "model/system.h"
#include <stdint.h>

typedef struct {
    uint64_t seed;          /* RNG seed of the run (counter-based streams: the seed and the step are the state) */
    int forces_valid;       /* 1: the stored forces belong to the stored positions */
    const void *extra;      /* write: an experiment's own state stored with the system (checksummed), or NULL */
    size_t extra_size;      /* its size in bytes (read: the size of extra_out) */
    void *extra_out;        /* read: malloc'ed copy of the stored extra state (NULL when none); caller frees */
} tn_checkpoint_meta;

tn_status tn_checkpoint_write(const char *path, const tn_system *sys, const tn_checkpoint_meta *meta);
/* Reads into an uninitialised *sys; rejects a wrong magic, version, size or checksum. */
tn_status tn_checkpoint_read(const char *path, tn_system *sys, tn_checkpoint_meta *meta);
#endif
