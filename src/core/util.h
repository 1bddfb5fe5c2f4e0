/* Small shared helpers: wall clock, checked allocation, reproducible parallel sums. */
#ifndef TN_CORE_UTIL_H
#define TN_CORE_UTIL_H
#include <stddef.h>

double tn_wall_time(void);   /* seconds, monotonic */

/* Grows *buf (capacity *cap elements) to hold at least count elements of elem_size bytes, with
 * headroom; records an error naming `what` on failure. */
#include "tubenet/tubenet.h"
tn_status tn_reserve(void **buf, size_t *cap, size_t count, size_t elem_size, const char *what);

/* calloc that records an error message naming `what` on failure. */
void *tn_calloc(size_t count, size_t size, const char *what);

/* Sum of values[0..n) in a fixed blocked order (blocks summed in parallel, block sums in order),
 * so the result is bitwise independent of the number of threads. */
double tn_sum_fixed(const double *values, size_t n);

/* 64-bit FNV-1a hash: continue from *hash (start with TN_FNV1A_INIT). */
#include <stdint.h>
#define TN_FNV1A_INIT 0xcbf29ce484222325ULL
void tn_fnv1a(uint64_t *hash, const void *data, size_t n);

/* Loops over fewer items than these run on one thread: a parallel region costs a few microseconds
 * (tens when idle threads sleep, OMP_WAIT_POLICY=passive, or cores are shared), more than the work of a
 * small system. Segments: the vdW term and the list build (about 1 us of work per segment and several
 * regions per call): the seven-tube pullout bundle (84 segments) ran 1.8 times slower on 2 threads than
 * on 1 with passive waiting, 1.1 times faster with spinning at twice the CPU time. */
enum { TN_PAR_MIN_NODES = 1024, TN_PAR_MIN_SEGMENTS = 256 };
/* Streaming loops of a few nanoseconds per node (kicks, drift, wrap, the kinetic energy, the displacement
 * check of the list): on this 2-core kind of machine a region costs about 3.5 us (an empty one with two
 * threads took 3.6 us, the same loop on one thread 1.7 us), so they pay from a few thousand nodes on. */
enum { TN_PAR_MIN_STREAM = 4096 };

/* The distinct cells within `reach` of cell c along an axis of n_cells cells, wrapped on a periodic axis and
 * clipped otherwise, into out (2 reach + 1 entries); returns their count. */
int tn_cell_neighbours(int c, int n_cells, int periodic, int reach, int *out);

/* Runs body(arg) on every thread of one parallel region of `threads` threads (the body's loops are orphaned
 * `omp for`s, split among them), or calls it once, with no region at all, when threads <= 1. libgomp ends
 * every region and every barrier, a team of one's too, with a futex wake: a system call, 1.1 us on this
 * kind of machine (a VM whose kernel isolates page tables), so a region with an `if` clause that is false
 * costs as much as a real one. On one thread the 1,302-node (26,0) film made 23 such calls per step.
 * Called from a thread of an active region, it opens a nested region of one thread (the body's loops bind
 * to that team, not to the enclosing one). */
void tn_parallel(int threads, void (*body)(void *arg), void *arg);
/* The share [*lo, *hi) of n items that `omp for schedule(static)` gives this thread of the team (all of
 * them outside a region): the nodes of every loop of a step stay with the same thread. */
void tn_thread_range(int n, int *lo, int *hi);
/* Calls body(arg, lo, hi) on this thread's range of [0, n) in one region when n >= min_parallel and more
 * than one thread is in use, else once on [0, n) with no region. */
void tn_parallel_ranges(int n, int min_parallel, void (*body)(void *arg, int lo, int hi), void *arg);

/* Number of OpenMP threads in use (1 without OpenMP). */
int tn_num_threads(void);
/* Inside a parallel region: the threads of the team and this thread's index (1 and 0 outside or without OpenMP). */
int tn_team_size(void);
int tn_thread_index(void);
/* A wall-clock duration as HH:MM:SS (negative or non-finite: 00:00:00). */
void tn_format_duration(double seconds, char *out, size_t size);
#endif
