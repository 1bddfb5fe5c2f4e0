/* Support for resumed runs: outputs written after the checkpoint of a killed run are cut back,
 * so the resumed run appends to them without duplicated or missing records. */
#ifndef TN_IO_RESUME_H
#define TN_IO_RESUME_H
#include "tubenet/tubenet.h"

typedef enum {
    TN_LOG_CSV,         /* header line, then rows whose first column is the step */
    TN_LOG_LAMMPS_DUMP  /* frames starting with "ITEM: TIMESTEP\n<step>" */
} tn_log_format;

/* Truncates the file before the first record with step > last_step (a missing file is fine).
 * The rewrite is atomic. In a distributed run rank 0 does it (the others return at once). */
tn_status tn_log_truncate_after(const char *path, tn_log_format format, long last_step);
#endif
