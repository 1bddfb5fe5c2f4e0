#include "io/resume.h"
#include "parallel/comm.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

tn_status tn_log_truncate_after(const char *path, tn_log_format format, long last_step)
{
    if (tn_comm_world_rank() != 0) return TN_OK; /* a distributed run's files are rank 0's */
    FILE *in = fopen(path, "r");
    if (!in) return errno == ENOENT ? TN_OK : tn_error(TN_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    tn_atomic_file out;
    tn_status st = tn_atomic_open(&out, path);
    if (st != TN_OK) {
        fclose(in);
        return st;
    }
    char *line = NULL, *pending = NULL;
    size_t cap = 0;
    long line_number = 0;
    int stop = 0;
    while (!stop && getline(&line, &cap, in) >= 0) {
        line_number++;
        if (format == TN_LOG_CSV) {
            if (line_number > 1) {
                char *end;
                long step = strtol(line, &end, 10);
                if (end != line && *end == ',' && step > last_step) break;
                if (end == line || *end != ',') break; /* a torn last row */
            }
            fputs(line, out.file);
        } else {
            if (pending) { /* the line after "ITEM: TIMESTEP" */
                long step = strtol(line, NULL, 10);
                if (step > last_step) stop = 1;
                else {
                    fputs(pending, out.file);
                    fputs(line, out.file);
                }
                free(pending);
                pending = NULL;
                continue;
            }
            if (strcmp(line, "ITEM: TIMESTEP\n") == 0) {
                pending = strdup(line);
                continue;
            }
            fputs(line, out.file);
        }
    }
    free(pending);
    free(line);
    fclose(in);
    return tn_atomic_commit(&out);
}
