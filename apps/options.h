/* The declarative option tables of the commands: one entry per option (name, kind, unit dimension,
 * destination, value check, help). One parser reads them from the command line; the recipe runner checks
 * its keys against the same tables; --help is printed from them. A command lists its own table and the
 * shared groups it takes (the force field, the LAMMPS data-file reading, the CL parameters). */
#ifndef TN_APPS_OPTIONS_H
#define TN_APPS_OPTIONS_H
#include "core/units.h"
#include <stddef.h>

typedef enum {
    CLI_FLAG,      /* no value: sets an int to 1 (or calls `parse` with value NULL) */
    CLI_QUANTITY,  /* a value with units of `dim` into a double (a bare number in internal units) */
    CLI_INTEGER,   /* a long, at least `min` */
    CLI_TEXT,      /* a string (const char *), e.g. a file name */
    CLI_CHOICE,    /* one of `choices` ("chain|segment"): its index into an int */
    CLI_CHIRALITY, /* "N,M" into the ints at `offset` (n1) and `offset2` (n2) */
    CLI_CUSTOM     /* parsed by `parse` */
} cli_kind;

typedef enum { CLI_ANY = 0, CLI_POSITIVE, CLI_NONNEGATIVE } cli_range;

typedef struct cli_option {
    const char *name;       /* without the leading -- */
    cli_kind kind;
    tn_dim dim;             /* CLI_QUANTITY */
    size_t offset;          /* offsetof the destination in the group's struct */
    size_t offset2;         /* CLI_CHIRALITY: of the second chiral index */
    cli_range range;        /* CLI_QUANTITY: the value check */
    long min;               /* CLI_INTEGER: the smallest value */
    const char *choices;    /* CLI_CHOICE */
    tn_status (*parse)(void *group, const char *value); /* CLI_CUSTOM: records "--name: ..." on failure */
    const char *arg;        /* the value in the help line ("N", "T", "FILE"); NULL for flags */
    const char *help;       /* lines after a '\n' are indented under the first */
} cli_option;

/* A table with the struct its offsets refer to (NULL while only listing or checking names). */
typedef struct {
    const cli_option *options; /* ended by an entry with name == NULL */
    void *base;
} cli_group;

/* Shared groups (apps/cli.c) */
extern const cli_option cli_ff_group[];     /* --no-vdw --vdw-mode --no-buckling --pistons --piston-stiffness */
extern const cli_option cli_sample_group[]; /* --chirality --segment-length --periodic --file-masses */
extern const cli_option cli_cl_group[];     /* --preset --r0 --eps0 --a --gamma --gbm --r-star --r-cut */

/* What a parse saw: positional arguments and which options were given. */
enum { CLI_MAX_POSITIONAL = 4, CLI_MAX_OPTIONS = 128 };
typedef struct {
    const char *positional[CLI_MAX_POSITIONAL];
    int n_positional;
    unsigned char given[CLI_MAX_OPTIONS]; /* by index over the groups in order */
    const cli_group *groups;
} cli_parsed;

/* Parses argv[1..] ("--name value", "--name=value", flags, positional arguments) into the groups (ended
 * by {NULL}). --help prints `usage` and the options, and exits 0. Returns 0, or the exit code: 2 for a
 * usage error (unknown option, a value not among the choices, too many positional arguments), 1 for a bad value (the
 * message names the option and the value), both printed for `command`. */
int cli_parse(const char *command, const char *usage, const cli_group *groups, int argc, char **argv, cli_parsed *out);
/* Exactly one positional argument (`what`, e.g. "SAMPLE") into *value; else prints a usage error and
 * returns 1. */
int cli_one_positional(const char *command, const cli_parsed *p, const char *what, const char **value);
/* 1 if the option `name` was given. */
int cli_given(const cli_parsed *p, const char *name);
void cli_print_help(const char *usage, const cli_group *groups);
/* The option `name` in a NULL-ended list of tables (a command's, cli_find_command_options), NULL if none. */
const cli_option *cli_find_option_in(const cli_option *const *tables, const char *name);
#endif
