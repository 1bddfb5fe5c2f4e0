#include "io/text_reader.h"
#include "core/error.h"
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

tn_status tn_text_open(tn_text_reader *r, const char *path)
{
    memset(r, 0, sizeof *r);
    r->path = path;
    r->strip_comments = 1;
    r->file = fopen(path, "r");
    if (!r->file) return tn_error(TN_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    struct stat sb;
    r->file_size = fstat(fileno(r->file), &sb) == 0 && S_ISREG(sb.st_mode) ? (long)sb.st_size : -1;
    return TN_OK;
}

tn_status tn_text_check_count(const tn_text_reader *r, long count, long min_bytes, const char *what)
{
    if (r->file_size >= 0 && count > 0 && count > r->file_size / min_bytes)
        return tn_text_error(r, "declares %ld %s, but the file has only %ld bytes", count, what, r->file_size);
    return TN_OK;
}

void tn_text_close(tn_text_reader *r)
{
    if (r->file) fclose(r->file);
    free(r->line);
    r->file = NULL;
    r->line = NULL;
}

int tn_text_next_raw(tn_text_reader *r)
{
    ssize_t got = getline(&r->line, &r->line_cap, r->file);
    if (got < 0) return 0;
    r->line_number++;
    /* a NUL byte would end the line silently: make it a visible character that no number or key parses */
    for (ssize_t k = 0; k < got; k++)
        if (r->line[k] == '\0') r->line[k] = '?';
    if (r->strip_comments) {
        char *hash = strchr(r->line, '#');
        if (hash) *hash = '\0';
    }
    r->n_tokens = 0;
    char *save = NULL;
    for (char *tok = strtok_r(r->line, " \t\r\n", &save); tok && r->n_tokens < TN_MAX_TOKENS;
         tok = strtok_r(NULL, " \t\r\n", &save))
        r->tokens[r->n_tokens++] = tok;
    return 1;
}

int tn_text_next(tn_text_reader *r)
{
    while (tn_text_next_raw(r))
        if (r->n_tokens > 0) return 1;
    return 0;
}

tn_status tn_text_error(const tn_text_reader *r, const char *fmt, ...)
{
    char message[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(message, sizeof message, fmt, ap);
    va_end(ap);
    return tn_error(TN_ERR_INPUT, "%s:%d: %s", r->path, r->line_number, message);
}

tn_status tn_text_double(const tn_text_reader *r, int i, const char *what, double *value)
{
    if (i >= r->n_tokens) return tn_text_error(r, "missing %s (field %d)", what, i + 1);
    char *end;
    double v = strtod(r->tokens[i], &end);
    if (end == r->tokens[i] || *end != '\0') return tn_text_error(r, "%s '%s' is not a number", what, r->tokens[i]);
    if (!isfinite(v)) return tn_text_error(r, "%s '%s' is not finite", what, r->tokens[i]);
    *value = v;
    return TN_OK;
}

tn_status tn_text_long(const tn_text_reader *r, int i, const char *what, long *value)
{
    if (i >= r->n_tokens) return tn_text_error(r, "missing %s (field %d)", what, i + 1);
    char *end;
    errno = 0;
    long v = strtol(r->tokens[i], &end, 10);
    if (end == r->tokens[i] || *end != '\0' || errno)
        return tn_text_error(r, "%s '%s' is not an integer", what, r->tokens[i]);
    *value = v;
    return TN_OK;
}

tn_status tn_text_int(const tn_text_reader *r, int i, const char *what, int *value)
{
    long v = 0;
    TN_TRY(tn_text_long(r, i, what, &v));
    if (v < INT_MIN || v > INT_MAX) return tn_text_error(r, "%s %ld is out of range", what, v);
    *value = (int)v;
    return TN_OK;
}
