#define _DEFAULT_SOURCE /* madvise(MADV_HUGEPAGE) on Linux */
#include "core/spline.h"
#include "core/error.h"
#include <gsl/gsl_errno.h>
#include <gsl/gsl_spline.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

/* Derivatives at the nodes of a natural cubic spline through (i * h, y_i), i < n, stride `stride`. */
static tn_status spline_node_derivatives(int n, double h, const double *y, int stride, double *dy, int dstride)
{
    if (n < 3) {
        for (int i = 0; i < n; i++) dy[i * dstride] = n == 2 ? (y[stride] - y[0]) / h : 0.0;
        return TN_OK;
    }
    double *xs = malloc((size_t)n * sizeof *xs), *ys = malloc((size_t)n * sizeof *ys);
    gsl_spline *spline = gsl_spline_alloc(gsl_interp_cspline, (size_t)n);
    tn_status st = TN_OK;
    if (!xs || !ys || !spline) st = tn_error(TN_ERR_NOMEM, "spline of %d nodes", n);
    if (st == TN_OK) {
        for (int i = 0; i < n; i++) {
            xs[i] = i * h;
            ys[i] = y[i * stride];
        }
        if (gsl_spline_init(spline, xs, ys, (size_t)n) != GSL_SUCCESS)
            st = tn_error(TN_ERR_NUMERIC, "natural cubic spline construction failed");
        for (int i = 0; st == TN_OK && i < n; i++) dy[i * dstride] = gsl_spline_eval_deriv(spline, xs[i], NULL);
    }
    if (spline) gsl_spline_free(spline);
    free(xs);
    free(ys);
    return st;
}

tn_status tn_cubic1d_build(tn_cubic1d *s, int n, double x0, double dx, const double *values)
{
    memset(s, 0, sizeof *s);
    if (n < 2 || !(dx > 0)) return tn_error(TN_ERR_STATE, "cubic1d: need >= 2 nodes and dx > 0");
    s->f = malloc((size_t)n * sizeof *s->f);
    s->fx = malloc((size_t)n * sizeof *s->fx);
    if (!s->f || !s->fx) {
        tn_cubic1d_free(s);
        return tn_error(TN_ERR_NOMEM, "cubic1d of %d nodes", n);
    }
    s->n = n;
    s->x0 = x0;
    s->dx = dx;
    s->inv_dx = 1.0 / dx;
    memcpy(s->f, values, (size_t)n * sizeof *s->f);
    tn_status st = spline_node_derivatives(n, dx, values, 1, s->fx, 1);
    if (st != TN_OK) tn_cubic1d_free(s);
    return st;
}

void tn_cubic1d_free(tn_cubic1d *s)
{
    free(s->f);
    free(s->fx);
    memset(s, 0, sizeof *s);
}


/* Node storage of a bicubic table: 64-byte aligned (a node's four numbers never straddle a cache line);
 * a table of megabytes on 2 MiB pages where the kernel offers them (Linux transparent huge pages): the
 * evaluations land at random in tens of MB, and with 4 KiB pages nearly each one also missed the TLB. */
static void *table_alloc(size_t bytes)
{
    const size_t huge = (size_t)2 << 20;
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (bytes >= huge) {
        const size_t rounded = (bytes + huge - 1) / huge * huge;
        void *p = aligned_alloc(huge, rounded);
        if (p) madvise(p, rounded, MADV_HUGEPAGE); /* a hint: on failure the pages stay small */
        return p;
    }
#endif
    return aligned_alloc(64, (bytes + 63) / 64 * 64);
}

tn_status tn_bicubic_build(tn_bicubic *s, int nx, int ny, double x0, double dx, double y0, double dy,
                           const double *values)
{
    memset(s, 0, sizeof *s);
    if (nx < 2 || ny < 2 || !(dx > 0) || !(dy > 0)) return tn_error(TN_ERR_STATE, "bicubic: bad grid");
    size_t n = (size_t)nx * (size_t)ny;
    s->node = table_alloc(n * sizeof *s->node);
    if (!s->node) {
        tn_bicubic_free(s);
        return tn_error(TN_ERR_NOMEM, "bicubic table of %d x %d nodes", nx, ny);
    }
    s->nx = nx;
    s->ny = ny;
    s->x0 = x0;
    s->dx = dx;
    s->y0 = y0;
    s->dy = dy;
    s->inv_dx = 1.0 / dx;
    s->inv_dy = 1.0 / dy;
    tn_status st = TN_OK;
    /* d/dy along rows, d/dx along columns, d2/dxdy as d/dx of d/dy (tensor-product spline derivatives). */
#pragma omp parallel for schedule(static)
    for (int i = 0; i < nx; i++) {
        tn_status row = spline_node_derivatives(ny, dy, values + (size_t)i * ny, 1, &s->node[(size_t)i * ny][2], 4);
        if (row != TN_OK) {
#pragma omp atomic write
            st = row;
        }
    }
#pragma omp parallel for schedule(static)
    for (int j = 0; j < ny; j++) {
        tn_status col = spline_node_derivatives(nx, dx, values + j, ny, &s->node[j][1], 4 * ny);
        if (col == TN_OK) col = spline_node_derivatives(nx, dx, &s->node[j][2], 4 * ny, &s->node[j][3], 4 * ny);
        if (col != TN_OK) {
#pragma omp atomic write
            st = col;
        }
    }
    for (size_t k = 0; st == TN_OK && k < n; k++) {
        s->node[k][0] = values[k];
        s->node[k][1] *= dx;
        s->node[k][2] *= dy;
        s->node[k][3] *= dx * dy;
    }
    if (st != TN_OK) tn_bicubic_free(s);
    return st;
}

void tn_bicubic_free(tn_bicubic *s)
{
    free(s->node);
    memset(s, 0, sizeof *s);
}

void tn_bicubic_values(const tn_bicubic *s, double *out)
{
    const size_t n = (size_t)s->nx * (size_t)s->ny;
    for (size_t k = 0; k < n; k++) out[k] = s->node[k][0];
}
