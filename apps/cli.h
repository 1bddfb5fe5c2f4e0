/* Shared pieces of the tubenet subcommands: errors, option values with units, sample loading, JSON. */
#ifndef TN_APPS_CLI_H
#define TN_APPS_CLI_H
#include "core/units.h"
#include "io/atomic_file.h"
#include "ff/standard.h"
#include "neigh/neigh.h"
#include "model/system.h"
#include <stdio.h>

/* Prints "tubenet <command>: error: <last error>" to stderr; returns the exit code 1. */
int cli_fail(const char *command);
/* Rank > 0 of a distributed run: standard output and error to /dev/null; cli_fail still reports. */
void cli_quiet_process(void);
/* The processes a command runs on: MPI_COMM_WORLD under mpirun, one while cli_run_alone(1) (a stage of a
 * distributed recipe that is not distributed runs on rank 0 alone). */
#include "parallel/comm.h"
tn_comm cli_comm(void);
void cli_run_alone(int on);
/* 1 on the process that writes a command's files and prints its report (rank 0 of cli_comm()). */
int cli_writes(void);
/* An error on every process of cli_comm() when any had one (the one that failed keeps its message). */
tn_status cli_agree(tn_status status);
/* Whether a file exists, as rank 0 sees it (the one process that writes a distributed run's files). */
int cli_file_exists(const char *path);
/* 1 when the command runs distributed under mpirun (md; run hands each stage to its processes). */
int cli_command_distributed(const char *name);
/* Usage error: message + hint to --help; returns exit code 2. */
int cli_usage_error(const char *command, const char *fmt, ...) TN_PRINTF_FORMAT(2, 3);

/* Output files (CSV curves, maps, PDFs) written atomically: to PATH.tmp, checked, synced and renamed on
 * close, so a full disk or a crash never leaves a torn file behind an exit 0. open returns NULL with the
 * error recorded; tn_atomic_commit closes it with the status of the whole write (an error names the path). */
FILE *cli_output_open(tn_atomic_file *out, const char *path); /* close with tn_atomic_commit */

/* An output path checked before a run starts, not found bad at its end: its directory must exist and be
 * writable, and it must not be the input file (`input` may be NULL; a final sample, written atomically
 * at the end, may replace its input: pass NULL). Prints an error naming the option
 * and returns 1 when it is bad, 0 otherwise (also for path == NULL). */
int cli_check_output(const char *command, const char *option, const char *path, const char *input);

/* A run's checkpoint is not replaced by accident: with `checkpoint` existing and neither --resume nor
 * --force given, prints an error and returns 1 (0 otherwise). */
int cli_guard_checkpoint(const char *command, const char *checkpoint, int resume, int force);

/* How to read SAMPLE: native sample files are recognised by content; anything else is read as a
 * LAMMPS data file, which needs the chirality. */
typedef struct {
    int have_chirality;
    int have_data_options;   /* a data-file option was given (refused for a native sample, which carries them) */
    int n1, n2;
    double segment_length0;  /* [A]; <= 0: from geometry */
    int periodic[3];
    int use_file_masses;
} cli_sample_options;

void cli_sample_options_default(cli_sample_options *o);
/* Under mpirun the file is read on rank 0 only; the other ranks get an empty system with its step and time
 * (tn_sim_init scatters the sample), or rank 0's failure. */
tn_status cli_load_system(const char *path, const cli_sample_options *o, tn_system *sys);
/* tn_checkpoint_read, on rank 0 only under mpirun (the seed and forces_valid reach every rank). */
#include "io/checkpoint.h"
tn_status cli_checkpoint_read(const char *path, tn_system *sys, tn_checkpoint_meta *meta);

/* Cross-link parameters: --preset NAME with overrides --r0 --eps0 --a --gamma --gbm cc|ss --r-star --r-cut
 * (the group cli_cl_group of apps/options.h). */
typedef struct {
    const char *preset;
    double r0, eps0, a, gamma, r_star, r_cut; /* <= 0: from the preset */
    const char *gbm;
} cli_cl_options;
void cli_cl_options_default(cli_cl_options *o, const char *preset);
/* The parameters and the set's name (the preset's, with "_custom" when overridden). */
tn_status cli_cl_params(const cli_cl_options *o, tn_cl_params *p, char *name, size_t name_size);

/* The force-field options of the commands (the group cli_ff_group of apps/options.h). */
typedef struct {
    int no_vdw, no_buckling;
    int vdw_mode;                  /* 0: chain (segment-chain assembly), 1: segment (pairwise) */
    int pistons;                   /* --pistons LO,HI given */
    double piston_lo, piston_hi;   /* [A] */
    double piston_stiffness;       /* [eV/A^3]; <= 0: the wall term's default */
} cli_ff_args;
void cli_ff_args_default(cli_ff_args *a);

/* The simulation context of a command (sim/context.h): the force field of `ff` (+ the tubular vdW term
 * unless no_vdw) with the program's table cache. */
#include "sim/context.h"

/* What the stages of a recipe hand on in memory (tubenet run): the tubular-potential tables, loaded once
 * per process and shared by every context, and, with the sample store on (cmd_run), the samples the
 * stages wrote: a stage reading a sample a previous one wrote (the file unchanged since) takes it from
 * memory (tn_sample_copy: what reading the file gives) instead of parsing the file. The files are
 * written all the same: a recipe resumes from them. */
void cli_sample_store_enable(void);
void cli_store_clear(void);
/* The tables for tubes of this radius, shared (owned by the store); NULL on failure (error recorded).
 * A note on stderr when they were computed, unless quiet. */
const tn_tpm_table *cli_shared_tables(double radius, int quiet);
/* delta_h0 of tubes of this radius from the shared tables. */
tn_status cli_equilibrium_gap(double radius, double *gap);
/* tn_sample_write, keeping a copy in the sample store when it is on. */
tn_status cli_write_sample(const char *path, const tn_system *sys);
tn_sim_config cli_sim_config_of(const cli_ff_args *ff);
/* The tubular-potential table cache of the program (io/tpm_cache.h): $TUBENET_CACHE_DIR, else
 * ~/.cache/tubenet; NULL: none. */
const char *cli_cache_dir(void);
/* tn_sim_init (taking over *sys), with a note on stderr when the tables were computed (unless quiet). */
tn_status cli_sim_init(tn_sim *sim, const tn_sim_config *config, tn_system *sys, int quiet);

/* The PNG path of a plot: `plot` if given, else `csv` with its extension replaced by .png. */
void cli_png_path(const char *plot, const char *csv, char *out, size_t n);

/* Minimal JSON object writer on stdout. */
typedef struct { FILE *out; int n_fields; } cli_json;
void cli_json_begin(cli_json *j);
void cli_json_number(cli_json *j, const char *key, double value);
void cli_json_integer(cli_json *j, const char *key, long value);
void cli_json_string(cli_json *j, const char *key, const char *value);
void cli_json_raw(cli_json *j, const char *key, const char *raw_json);
void cli_json_end(cli_json *j);

/* The pullout summary shared by `pullout` and `bundle-pullout`: the JSON keys E_p_GPa, E_p_at_zero_GPa,
 * S_p_max_GPa, dz_max_A, and the text line of E_p. */
#include "experiments/pullout.h"
void cli_json_pullout_summary(cli_json *j, const tn_pullout_summary *s);
void cli_print_pullout_stiffness(const tn_pullout_summary *s, double secant, double fit_range);

/* The CL network of the tubes (analysis/cl_network.h): JSON keys cl_tube_pairs, cl_partners_per_tube,
 * cl_max_per_pair, cl_linked_fraction, cl_largest_cluster_fraction, cl_spanning_fraction_x/y/z (j may
 * be NULL: a text line instead), and a warning on stderr from `command` when no CL-joined cluster wraps
 * around the box along a periodic axis. Nothing when there are no CLs. */
#include "analysis/cl_network.h"
tn_status cli_report_cl_network(const tn_system *sys, cli_json *j, const char *command);

/* Subcommands. */
int cmd_energy(int argc, char **argv);
int cmd_md(int argc, char **argv);
int cmd_build_tube(int argc, char **argv);
int cmd_convert(int argc, char **argv);
int cmd_tpm_table(int argc, char **argv);
int cmd_crosslink(int argc, char **argv);
int cmd_pullout(int argc, char **argv);
int cmd_bundle_pullout(int argc, char **argv);
int cmd_fit_cl(int argc, char **argv);
int cmd_analyze(int argc, char **argv);
int cmd_build(int argc, char **argv);
int cmd_run(int argc, char **argv);
int cmd_deform(int argc, char **argv);
int cmd_fit_scaling(int argc, char **argv);
typedef int (*cli_command_fn)(int argc, char **argv);
/* The subcommand called name, NULL if none. */
cli_command_fn cli_find_command(const char *name);
/* The option tables of each command (apps/options.h), NULL-ended; and those of the command called name
 * (NULL if none). */
struct cli_option;
extern const struct cli_option *const cmd_analyze_options[];
extern const struct cli_option *const cmd_build_options[];
extern const struct cli_option *const cmd_build_tube_options[];
extern const struct cli_option *const cmd_bundle_pullout_options[];
extern const struct cli_option *const cmd_convert_options[];
extern const struct cli_option *const cmd_crosslink_options[];
extern const struct cli_option *const cmd_deform_options[];
extern const struct cli_option *const cmd_energy_options[];
extern const struct cli_option *const cmd_fit_cl_options[];
extern const struct cli_option *const cmd_fit_scaling_options[];
extern const struct cli_option *const cmd_md_options[];
extern const struct cli_option *const cmd_pullout_options[];
extern const struct cli_option *const cmd_tpm_table_options[];
const struct cli_option *const *cli_find_command_options(const char *name);


#endif
