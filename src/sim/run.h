/* The run driver: the one loop that advances a system step by step (velocity Verlet, tn_md_step) and
 * hands each step to its observers: the thermo log, dumps, checkpoints, progress with ETA, the drive of
 * an experiment (sim/observers.h, experiments/). An observer says on which steps it wants to be called
 * and what it reads there (energies, virial, per-node energies); the driver computes just that (nothing
 * more: md->request keeps only its energy mask during the run and is restored after it), checks
 * that the energy is finite (a blow-up stops the run naming the term), and calls the observers in order. */
#ifndef TN_SIM_RUN_H
#define TN_SIM_RUN_H
#include "md/md.h"
#include "md/thermo.h"

typedef struct tn_run tn_run;
typedef struct tn_observer tn_observer;

struct tn_observer {
    long every;               /* called after steps that are multiples of `every` (0: never by count) */
    long offset;              /* ... counted from this step: (step - offset) % every == 0 */
    int at_end;               /* also after the run's last step */
    double every_seconds;     /* > 0: also after a step when this much wall time passed since its last call */
    tn_ff_request needs;      /* what it reads on its steps: energy (and the thermo row), virial, node energies */
    /* begin: before the first step (the starting state, its thermo row when needs.energy); observe: after a
     * step; end: after the last step (also when a run of zero steps). Any may be NULL. An observer may
     * change the state (a drive, an affine deformation): the driver's next step takes it as it is. */
    tn_status (*begin)(tn_observer *self, const tn_run *run);
    tn_status (*observe)(tn_observer *self, const tn_run *run);
    tn_status (*end)(tn_observer *self, const tn_run *run);
    void *data;               /* the observer's own state */
    double last_call;         /* wall time of its last call (the driver's) */
};

struct tn_run {
    tn_md *md;
    tn_system *sys;
    long first_step, last_step;
    double wall_start;        /* [s] */
    tn_thermo_row row;        /* of the current step, valid when row_step == sys->step */
    long row_step;
    double initial_total;     /* total energy of the starting state [eV] (NAN unless evaluated) */
    long total_nodes;         /* nodes of the whole sample (sys holds a sub-domain of a distributed run) */
    /* the cost counters when the steps began (ff->seconds, md->neigh_seconds, md->step_seconds): their
     * growth is the run's time split (tn_run_time_split) */
    double term_seconds0[TN_TERM_KIND_COUNT], neigh_seconds0, step_seconds0;
};

/* Where the wall time of a run's steps went [s]: each force-term kind, the neighbour list, and the rest
 * of the step (integration, thermostat, barostat, drive, the observers' energy requests excluded). */
typedef struct {
    double term[TN_TERM_KIND_COUNT], neighbour, integrator, total;
    double imbalance;         /* distributed run: the largest time in the force terms over its mean over the
                               * processes (1: even; a process with little work, such as a film's empty space,
                               * waits for the others); 1 in a serial run */
} tn_run_time_split;
/* This process's split (collective in a distributed run, for the imbalance). */
tn_run_time_split tn_run_times(const tn_run *run);

typedef struct {
    long last_step;           /* run until sys->step == last_step (none when the system is there already) */
    int start_energies;       /* evaluate the starting state's energies (its thermo row) for begin() and
                               * initial_total; valid forces are kept as they are (a resumed run continues
                               * bit-identically) */
} tn_run_options;

/* Distributed runs (md->domain): observers see this process's sub-domain in run->sys and the whole
 * sample's thermo row; for output they take the whole sample (collective: every process calls it at the
 * same point) and write on the one process of tn_run_writes, then agree on the outcome. */
tn_status tn_run_whole(const tn_run *run, const tn_system **whole);
/* 1 on the process that writes the run's files (rank 0; always in a serial run). */
int tn_run_writes(const tn_run *run);
/* An error on every process when any process had one (collective in a distributed run). */
tn_status tn_run_agree(const tn_run *run, tn_status status);

/* Runs md on sys to o->last_step with the observers (n may be 0); *report (may be NULL) gets the run's
 * state at its end (the thermo row of the last step when an observer asked for energies there). */
tn_status tn_run_steps(tn_md *md, tn_system *sys, const tn_run_options *o, tn_observer *const *observers, int n,
                       tn_run *report);
#endif
