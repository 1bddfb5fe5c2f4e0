#include "io/atomic_file.h"
#include "core/error.h"
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

tn_status tn_atomic_open(tn_atomic_file *f, const char *path)
{
    memset(f, 0, sizeof *f);
    if (strlen(path) >= sizeof f->path) return tn_error(TN_ERR_INPUT, "path too long: %s", path);
    snprintf(f->path, sizeof f->path, "%s", path);
    snprintf(f->temp_path, sizeof f->temp_path, "%s.tmp", path);
    f->file = fopen(f->temp_path, "wb");
    if (!f->file) return tn_error(TN_ERR_IO, "%s: cannot create: %s", f->temp_path, strerror(errno));
    return TN_OK;
}

tn_status tn_atomic_commit(tn_atomic_file *f)
{
    int failed = ferror(f->file) || fflush(f->file) != 0 || fsync(fileno(f->file)) != 0;
    int saved = errno;
    failed |= fclose(f->file) != 0;
    f->file = NULL;
    if (failed) {
        remove(f->temp_path);
        return tn_error(TN_ERR_IO, "%s: write failed: %s", f->path, strerror(saved ? saved : errno));
    }
    if (rename(f->temp_path, f->path) != 0) {
        saved = errno;
        remove(f->temp_path);
        return tn_error(TN_ERR_IO, "%s: cannot rename from %s: %s", f->path, f->temp_path, strerror(saved));
    }
    return TN_OK;
}

void tn_atomic_abort(tn_atomic_file *f)
{
    if (f->file) fclose(f->file);
    f->file = NULL;
    remove(f->temp_path);
}
