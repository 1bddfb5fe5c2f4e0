#include "core/util.h"
#include "core/error.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#ifdef _OPENMP
#include <omp.h>
#endif

double tn_wall_time(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void *tn_calloc(size_t count, size_t size, const char *what)
{
    void *p = calloc(count ? count : 1, size ? size : 1);
    if (p == NULL) tn_error(TN_ERR_NOMEM, "cannot allocate %zu x %zu bytes for %s", count, size, what);
    return p;
}

tn_status tn_reserve(void **buf, size_t *cap, size_t count, size_t elem_size, const char *what)
{
    if (count <= *cap && *buf != NULL) return TN_OK;
    size_t grown_cap = count + count / 2 + 16;
    void *grown = realloc(*buf, grown_cap * elem_size);
    if (grown == NULL) return tn_error(TN_ERR_NOMEM, "cannot allocate %s (%zu elements)", what, count);
    *buf = grown;
    *cap = grown_cap;
    return TN_OK;
}

enum { SUM_BLOCK = 2048 };

typedef struct {
    const double *values;
    size_t n;
    double *block_sums;
} block_sum_call;

static void sum_blocks(void *arg, int lo, int hi)
{
    const block_sum_call *c = arg;
    for (size_t b = (size_t)lo; b < (size_t)hi; b++) {
        double s = 0.0;
        size_t end = (b + 1) * SUM_BLOCK < c->n ? (b + 1) * SUM_BLOCK : c->n;
        for (size_t i = b * SUM_BLOCK; i < end; i++) s += c->values[i];
        c->block_sums[b] = s;
    }
}

double tn_sum_fixed(const double *values, size_t n)
{
    size_t nblocks = (n + SUM_BLOCK - 1) / SUM_BLOCK;
    if (nblocks <= 1) {
        double s = 0.0;
        for (size_t i = 0; i < n; i++) s += values[i];
        return s;
    }
    double stack_sums[256];
    double *block_sums = nblocks <= 256 ? stack_sums : malloc(nblocks * sizeof(double));
    if (block_sums == NULL) { /* fall back to a serial sum: same blocked order */
        double total = 0.0;
        for (size_t b = 0; b < nblocks; b++) {
            double s = 0.0;
            size_t hi = (b + 1) * SUM_BLOCK < n ? (b + 1) * SUM_BLOCK : n;
            for (size_t i = b * SUM_BLOCK; i < hi; i++) s += values[i];
            total += s;
        }
        return total;
    }
    block_sum_call c = {values, n, block_sums};
    tn_parallel_ranges((int)nblocks, 4 * TN_PAR_MIN_NODES / SUM_BLOCK, sum_blocks, &c);
    double total = 0.0;
    for (size_t b = 0; b < nblocks; b++) total += block_sums[b];
    if (block_sums != stack_sums) free(block_sums);
    return total;
}

void tn_fnv1a(uint64_t *hash, const void *data, size_t n)
{
    const unsigned char *p = data;
    uint64_t h = *hash;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 0x100000001b3ULL;
    }
    *hash = h;
}

int tn_num_threads(void)
{
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

void tn_parallel(int threads, void (*body)(void *arg), void *arg)
{
#ifdef _OPENMP
    /* Inside a thread of another region (the CL fit's starts) the body's loops must bind to a team of
     * their own: a nested region, inactive, of one thread. */
    if (threads > 1 || omp_in_parallel()) {
#pragma omp parallel num_threads(threads)
        body(arg);
        return;
    }
#endif
    (void)threads;
    body(arg);
}

void tn_thread_range(int n, int *lo, int *hi)
{
    const int team = tn_team_size(), t = tn_thread_index();
    int share = n / team, extra = n % team; /* the first `extra` threads take one more, as libgomp does */
    *lo = t * share + (t < extra ? t : extra);
    *hi = *lo + share + (t < extra);
}

typedef struct {
    int n;
    void (*body)(void *, int, int);
    void *arg;
} ranges_call;

static void ranges_body(void *p)
{
    const ranges_call *c = p;
    int lo, hi;
    tn_thread_range(c->n, &lo, &hi);
    c->body(c->arg, lo, hi);
}

void tn_parallel_ranges(int n, int min_parallel, void (*body)(void *arg, int lo, int hi), void *arg)
{
    if (n >= min_parallel && tn_num_threads() > 1) {
        ranges_call c = {n, body, arg};
        tn_parallel(tn_num_threads(), ranges_body, &c);
    } else if (n > 0) {
        body(arg, 0, n);
    }
}

int tn_team_size(void)
{
#ifdef _OPENMP
    return omp_get_num_threads();
#else
    return 1;
#endif
}

int tn_thread_index(void)
{
#ifdef _OPENMP
    return omp_get_thread_num();
#else
    return 0;
#endif
}

void tn_format_duration(double seconds, char *out, size_t size)
{
    if (!isfinite(seconds) || seconds < 0) seconds = 0;
    if (seconds > 1e9) seconds = 1e9;
    long s = (long)(seconds + 0.5);
    snprintf(out, size, "%02ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
}

int tn_cell_neighbours(int c, int n_cells, int periodic, int reach, int *out)
{
    int count = 0;
    for (int off = -reach; off <= reach; off++) {
        int x = c + off;
        if (periodic) x = ((x % n_cells) + n_cells) % n_cells;
        else if (x < 0 || x >= n_cells) continue;
        int seen = 0;
        for (int k = 0; k < count; k++) seen |= out[k] == x;
        if (!seen) out[count++] = x;
    }
    return count;
}
