/* The processes of a run: MPI_COMM_WORLD in a build with MPI (TUBENET_HAVE_MPI), one process otherwise.
 * Reductions here give every process the same bits: partial values are gathered and summed in rank
 * order (a run repeats bit for bit, and the thermostat, barostat and box see one value everywhere). */
#ifndef TN_PARALLEL_COMM_H
#define TN_PARALLEL_COMM_H
#include "tubenet/tubenet.h"
#include <stddef.h>

typedef struct {
    int rank, size;
    int initialized_here;  /* tn_comm_init called MPI_Init (tn_comm_finalize calls MPI_Finalize) */
} tn_comm;

/* 1 when built with MPI. */
int tn_comm_have_mpi(void);

/* Starts MPI when built with it and the program was launched by an MPI launcher (mpirun, mpiexec, srun:
 * their environment says so; a plain start stays serial and never loads MPI's runtime), threads funneled
 * through the main thread, and describes the processes. Otherwise: rank 0 of 1. */
tn_status tn_comm_init(int *argc, char ***argv, tn_comm *comm);
void tn_comm_finalize(tn_comm *comm);

/* 1 when an MPI launcher started this process. */
int tn_comm_launched(void);

/* Rank and size of this process in MPI_COMM_WORLD (0 and 1 while MPI is not running): the process that
 * writes a distributed run's files is rank 0. */
int tn_comm_world_rank(void);
int tn_comm_world_size(void);

/* The one process of a serial run (no MPI call is made through it). */
tn_comm tn_comm_self(void);

/* v[0..n) summed over the processes in rank order, on every process (at most 256 values). */
void tn_comm_sum(const tn_comm *comm, double *v, int n);
/* Largest v over the processes, on every process. */
double tn_comm_max(const tn_comm *comm, double v);
/* Counts v[0..n) summed over the processes (exact), on every process. */
void tn_comm_sum_longs(const tn_comm *comm, long *v, int n);
/* Sum of a count over the processes. */
long tn_comm_sum_long(const tn_comm *comm, long v);
/* 1 on every process when flag is nonzero on any. */
int tn_comm_any(const tn_comm *comm, int flag);
/* rank's bytes to every process. */
void tn_comm_broadcast(const tn_comm *comm, void *data, size_t bytes, int root);
/* The same for a long wait (a stage that the root runs alone): the other processes sleep between polls
 * (about 1 ms) instead of spinning in MPI, so they leave the cores to the root's threads. */
void tn_comm_broadcast_idle(const tn_comm *comm, void *data, size_t bytes, int root);
void tn_comm_barrier(const tn_comm *comm);
/* Ends every process of the run (an error on one rank that the others cannot learn of). */
_Noreturn void tn_comm_abort(const tn_comm *comm, int code);
#endif
