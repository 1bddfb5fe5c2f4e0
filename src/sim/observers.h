/* The observers of a run (sim/run.h) that every command needs: the thermo log (CSV), the LAMMPS dump,
 * checkpoints and progress with an ETA. Each is a struct whose first member is its tn_observer: set it up
 * with its _open/_init function, pass &x.base to tn_run_steps, close it after the run. Log writes are
 * checked at every call: a full disk stops the run at once, naming the file. */
#ifndef TN_SIM_OBSERVERS_H
#define TN_SIM_OBSERVERS_H
#include "io/checkpoint.h"
#include "sim/run.h"
#include <stdio.h>

/* An output file written during a run. */
typedef struct {
    FILE *file;
    const char *path;
} tn_log_file;

/* append: continue a resumed run's file (cut back to its checkpoint by io/resume.h). */
tn_status tn_log_file_open(tn_log_file *log, const char *path, int append, const char *what);
/* A failed write (disk full, I/O error) as an error naming the file; flush: push buffered rows out first. */
tn_status tn_log_file_check(tn_log_file *log, int flush);
/* Flushes and closes (nothing when not open); returns `status` if it is an error, else the close's status. */
tn_status tn_log_file_close(tn_log_file *log, tn_status status);

/* Thermo CSV (io/thermo.h): a row every `every` steps; with write_start (a new run) also the starting
 * state's row and the header. */
typedef struct {
    tn_observer base;
    tn_log_file log;
    int write_start;
} tn_thermo_log;
tn_status tn_thermo_log_open(tn_thermo_log *t, const char *path, long every, int resumed);

/* LAMMPS text dump (io/lammps.h) with per-node energies: a frame every `every` steps (and the starting
 * state's in a new run). */
typedef struct {
    tn_observer base;
    tn_log_file log;
    int write_start;
} tn_dump_log;
tn_status tn_dump_log_open(tn_dump_log *d, const char *path, long every, int resumed);

/* Checkpoint (io/checkpoint.h) every `every` steps and at the end, written atomically after the logs
 * in `flush` are pushed to disk (so logs and checkpoint agree on a resume). meta: seed and the
 * experiment's extra state (borrowed). */
enum { TN_CHECKPOINT_MAX_LOGS = 4 };
typedef struct {
    tn_observer base;
    const char *path;
    tn_checkpoint_meta *meta;
    tn_log_file *flush[TN_CHECKPOINT_MAX_LOGS];
    int n_flush;
} tn_checkpointer;
void tn_checkpointer_init(tn_checkpointer *c, const char *path, long every, tn_checkpoint_meta *meta);
/* A log to push out before each checkpoint (at most TN_CHECKPOINT_MAX_LOGS). */
tn_status tn_checkpointer_add_log(tn_checkpointer *c, tn_log_file *log);

/* Progress of a run, for a line on a terminal. */
typedef struct {
    long step, first_step, last_step;
    double time;              /* simulated time [ps] */
    double steps_per_s, node_steps_per_s, ns_per_day;
    double eta_s;             /* estimated wall time to the last step [s] */
    double total_energy;      /* [eV] */
    int final;                /* 1: the run's last step */
} tn_progress_info;
typedef void (*tn_progress_fn)(void *ctx, const tn_progress_info *info);

/* Calls report every `seconds` of wall time and at the last step. */
typedef struct {
    tn_observer base;
    tn_progress_fn report;
    void *ctx;
} tn_progress;
void tn_progress_init(tn_progress *p, double seconds, tn_progress_fn report, void *ctx);
#endif
