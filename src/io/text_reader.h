/* Line reader for the text formats: tracks file name and line number for error messages,
 * strips '#' comments, splits whitespace-separated tokens. */
#ifndef TN_IO_TEXT_READER_H
#define TN_IO_TEXT_READER_H
#include "tubenet/tubenet.h"
#include <stdio.h>

enum { TN_MAX_TOKENS = 32 };

typedef struct {
    FILE *file;
    const char *path;
    int line_number;
    char *line;           /* current line (tokens point into it) */
    size_t line_cap;
    int n_tokens;
    char *tokens[TN_MAX_TOKENS];
    int strip_comments;   /* 1 by default */
    long file_size;       /* bytes (-1 if unknown): a declared count that cannot fit in it is refused */
} tn_text_reader;

tn_status tn_text_open(tn_text_reader *r, const char *path);
void tn_text_close(tn_text_reader *r);

/* TN_OK if `count` records of at least `min_bytes` bytes each can be in the file; else an error at the
 * current line ("declares N <what> but the file has B bytes"), before anything is allocated for them. */
tn_status tn_text_check_count(const tn_text_reader *r, long count, long min_bytes, const char *what);

/* Reads the next line that has tokens; returns 1 on a line, 0 at end of file. */
int tn_text_next(tn_text_reader *r);

/* Reads the next line, empty or not; returns 1 on a line, 0 at end of file. */
int tn_text_next_raw(tn_text_reader *r);

/* Token i as a finite double / integer; the error names file, line, what and the text. */
tn_status tn_text_double(const tn_text_reader *r, int i, const char *what, double *value);
tn_status tn_text_long(const tn_text_reader *r, int i, const char *what, long *value);
tn_status tn_text_int(const tn_text_reader *r, int i, const char *what, int *value);

/* Error at the current line: "<path>:<line>: <message>". */
tn_status tn_text_error(const tn_text_reader *r, const char *fmt, ...) TN_PRINTF_FORMAT(2, 3);
#endif
