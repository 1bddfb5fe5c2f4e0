#include "parallel/comm.h"
#include "core/error.h"
#include <string.h>
#include <time.h>
#ifdef TUBENET_HAVE_MPI
#include <mpi.h>
#endif
#include <stdlib.h>

int tn_comm_have_mpi(void)
{
#ifdef TUBENET_HAVE_MPI
    return 1;
#else
    return 0;
#endif
}

int tn_comm_launched(void)
{
    static const char *const vars[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK", "MPI_LOCALNRANKS"};
    for (size_t i = 0; i < sizeof vars / sizeof vars[0]; i++)
        if (getenv(vars[i])) return 1;
    return 0;
}

#ifdef TUBENET_HAVE_MPI
static int mpi_running(void)
{
    int started = 0, done = 0;
    MPI_Initialized(&started);
    MPI_Finalized(&done);
    return started && !done;
}
#endif

int tn_comm_world_rank(void)
{
    int r = 0;
#ifdef TUBENET_HAVE_MPI
    if (mpi_running()) MPI_Comm_rank(MPI_COMM_WORLD, &r);
#endif
    return r;
}

int tn_comm_world_size(void)
{
    int n = 1;
#ifdef TUBENET_HAVE_MPI
    if (mpi_running()) MPI_Comm_size(MPI_COMM_WORLD, &n);
#endif
    return n;
}

tn_comm tn_comm_self(void) { return (tn_comm){.rank = 0, .size = 1, .initialized_here = 0}; }

tn_status tn_comm_init(int *argc, char ***argv, tn_comm *comm)
{
    *comm = tn_comm_self();
#ifdef TUBENET_HAVE_MPI
    if (!tn_comm_launched() && !mpi_running()) return TN_OK;
    int started = 0;
    MPI_Initialized(&started);
    if (!started) {
        int provided = 0;
        if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
            return tn_error(TN_ERR_STATE, "MPI_Init_thread failed");
        comm->initialized_here = 1;
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &comm->rank);
    MPI_Comm_size(MPI_COMM_WORLD, &comm->size);
#else
    (void)argc;
    (void)argv;
#endif
    return TN_OK;
}

void tn_comm_finalize(tn_comm *comm)
{
#ifdef TUBENET_HAVE_MPI
    if (comm->initialized_here) {
        int done = 0;
        MPI_Finalized(&done);
        if (!done) MPI_Finalize();
    }
#endif
    comm->initialized_here = 0;
}

void tn_comm_sum(const tn_comm *comm, double *v, int n)
{
    if (comm->size == 1 || n <= 0) return;
#ifdef TUBENET_HAVE_MPI
    enum { MAX = 256 };
    double *all = malloc((size_t)comm->size * MAX * sizeof *all);
    if (!all || n > MAX) {
        tn_error(TN_ERR_NOMEM, "tn_comm_sum of %d values", n);
        tn_comm_abort(comm, 3);
    }
    MPI_Allgather(v, n, MPI_DOUBLE, all, n, MPI_DOUBLE, MPI_COMM_WORLD);
    for (int k = 0; k < n; k++) {
        double s = 0.0;
        for (int r = 0; r < comm->size; r++) s += all[(size_t)r * n + k];
        v[k] = s;
    }
    free(all);
#endif
}

double tn_comm_max(const tn_comm *comm, double v)
{
#ifdef TUBENET_HAVE_MPI
    if (comm->size > 1) MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
#else
    (void)comm;
#endif
    return v;
}

void tn_comm_sum_longs(const tn_comm *comm, long *v, int n)
{
#ifdef TUBENET_HAVE_MPI
    if (comm->size > 1 && n > 0) MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
#else
    (void)comm, (void)v, (void)n;
#endif
}

long tn_comm_sum_long(const tn_comm *comm, long v)
{
#ifdef TUBENET_HAVE_MPI
    if (comm->size > 1) MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
#else
    (void)comm;
#endif
    return v;
}

int tn_comm_any(const tn_comm *comm, int flag)
{
    flag = flag != 0;
#ifdef TUBENET_HAVE_MPI
    if (comm->size > 1) MPI_Allreduce(MPI_IN_PLACE, &flag, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
#else
    (void)comm;
#endif
    return flag;
}

void tn_comm_broadcast(const tn_comm *comm, void *data, size_t bytes, int root)
{
#ifdef TUBENET_HAVE_MPI
    if (comm->size == 1) return;
    char *p = data;
    while (bytes > 0) { /* counts are int */
        int chunk = bytes > (1u << 30) ? 1 << 30 : (int)bytes;
        MPI_Bcast(p, chunk, MPI_BYTE, root, MPI_COMM_WORLD);
        p += chunk;
        bytes -= (size_t)chunk;
    }
#else
    (void)comm;
    (void)data;
    (void)bytes;
    (void)root;
#endif
}

void tn_comm_broadcast_idle(const tn_comm *comm, void *data, size_t bytes, int root)
{
#ifdef TUBENET_HAVE_MPI
    if (comm->size == 1) return;
    if (bytes > (1u << 30)) { /* the same on every process: large messages the plain way */
        tn_comm_broadcast(comm, data, bytes, root);
        return;
    }
    MPI_Request request; /* non-blocking on every process (it matches no blocking broadcast) */
    MPI_Ibcast(data, (int)bytes, MPI_BYTE, root, MPI_COMM_WORLD, &request);
    if (comm->rank == root) {
        MPI_Wait(&request, MPI_STATUS_IGNORE);
        return;
    }
    int done = 0;
    const struct timespec pause = {0, 1000000}; /* 1 ms */
    while (MPI_Test(&request, &done, MPI_STATUS_IGNORE), !done) nanosleep(&pause, NULL);
#else
    tn_comm_broadcast(comm, data, bytes, root); /* one process: nothing to send */
#endif
}

void tn_comm_barrier(const tn_comm *comm)
{
#ifdef TUBENET_HAVE_MPI
    if (comm->size > 1) MPI_Barrier(MPI_COMM_WORLD);
#else
    (void)comm;
#endif
}

_Noreturn void tn_comm_abort(const tn_comm *comm, int code)
{
#ifdef TUBENET_HAVE_MPI
    if (comm->size > 1) MPI_Abort(MPI_COMM_WORLD, code);
#else
    (void)comm;
#endif
    exit(code);
}
