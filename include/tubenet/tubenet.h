/* tubenet public API: status codes, version. Small on purpose; module headers under src/ hold the rest. */
#ifndef TUBENET_TUBENET_H
#define TUBENET_TUBENET_H

#define TUBENET_VERSION "0.1.0"

/* Every library function that can fail returns one of these and records a message
 * (tn_last_error()). Only the CLI prints and exits. */
typedef enum {
    TN_OK = 0,
    TN_ERR_INPUT,    /* bad user input: file, line and value are in the message */
    TN_ERR_IO,       /* cannot open/read/write a file */
    TN_ERR_NOMEM,    /* allocation failed */
    TN_ERR_RANGE,    /* a value outside the model's validity (e.g. collapsed segment) */
    TN_ERR_NUMERIC,  /* NaN/Inf or a numerical method failed */
    TN_ERR_CORRUPT,  /* checksum or format mismatch of a binary file */
    TN_ERR_STATE     /* API misuse */
} tn_status;

/* printf-style argument checking where the compiler offers it (GCC, Clang). */
#if defined(__GNUC__)
#define TN_PRINTF_FORMAT(fmt, args) __attribute__((format(printf, fmt, args)))
#else
#define TN_PRINTF_FORMAT(fmt, args)
#endif

const char *tn_status_name(tn_status s);
const char *tn_last_error(void);

#endif
