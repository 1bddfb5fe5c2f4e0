/* Files written atomically: data go to "<path>.tmp", which is flushed, synced and renamed over
 * <path> on commit, so a reader never sees a half-written file and a crash never loses the old one. */
#ifndef TN_IO_ATOMIC_FILE_H
#define TN_IO_ATOMIC_FILE_H
#include "tubenet/tubenet.h"
#include <stdio.h>

typedef struct {
    FILE *file;
    char path[4096];
    char temp_path[4200];
} tn_atomic_file;

tn_status tn_atomic_open(tn_atomic_file *f, const char *path);
/* Closes and renames; on any write error removes the temp file and reports it. */
tn_status tn_atomic_commit(tn_atomic_file *f);
void tn_atomic_abort(tn_atomic_file *f);
#endif
