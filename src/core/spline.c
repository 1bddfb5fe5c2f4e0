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

/* Cell index and local coordinate t in [0, 1]; clamped reports whether x was outside. */
static inline int locate(double x, double x0, double inv_dx, int n, double *t, int *clamped)
{
    double u = (x - x0) * inv_dx;
    *clamped = 0;
    if (!(u > 0.0)) { /* also NaN */
        *clamped = u < 0.0 || u != u;
        *t = 0.0;
        return 0;
    }
    if (u >= n - 1) {
        *clamped = u > n - 1;
        *t = 1.0;
        return n - 2;
    }
    int i = (int)u;
    *t = u - i;
    return i;
}

double tn_cubic1d_eval(const tn_cubic1d *s, double x, double *dfdx)
{
    double t;
    int clamped;
    int i = locate(x, s->x0, s->inv_dx, s->n, &t, &clamped);
    double t2 = t * t, t3 = t2 * t;
    double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
    double f0 = s->f[i], f1 = s->f[i + 1], d0 = s->fx[i] * s->dx, d1 = s->fx[i + 1] * s->dx;
    if (dfdx) {
        double g00 = 6 * t2 - 6 * t, g10 = 3 * t2 - 4 * t + 1, g01 = -6 * t2 + 6 * t, g11 = 3 * t2 - 2 * t;
        *dfdx = clamped ? 0.0 : (g00 * f0 + g10 * d0 + g01 * f1 + g11 * d1) * s->inv_dx;
    }
    return h00 * f0 + h10 * d0 + h01 * f1 + h11 * d1;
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

double tn_bicubic_eval(const tn_bicubic *s, double x, double y, double *dfdx, double *dfdy)
{
    double t, u;
    int cx, cy;
    const int i = locate(x, s->x0, s->inv_dx, s->nx, &t, &cx);
    const int j = locate(y, s->y0, s->inv_dy, s->ny, &u, &cy);
    /* Hermite basis in t (x) and u (y) and its derivatives in cell units (node derivatives are stored so). */
    const double t2 = t * t, t3 = t2 * t, u2 = u * u, u3 = u2 * u;
    const double a[4] = {2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + t, -2 * t3 + 3 * t2, t3 - t2};
    const double b[4] = {2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u, -2 * u3 + 3 * u2, u3 - u2};
    const double da[4] = {6 * t2 - 6 * t, 3 * t2 - 4 * t + 1, -6 * t2 + 6 * t, 3 * t2 - 2 * t};
    const double db[4] = {6 * u2 - 6 * u, 3 * u2 - 4 * u + 1, -6 * u2 + 6 * u, 3 * u2 - 2 * u};
    const size_t k00 = (size_t)i * s->ny + j, k10 = k00 + s->ny;
    const double *n00 = s->node[k00], *n01 = s->node[k00 + 1], *n10 = s->node[k10], *n11 = s->node[k10 + 1];
    /* The value/derivative matrix m[p][q] has rows p = x basis (f@i, fx@i, f@i+1, fx@i+1) and columns q = y
     * basis (f@j, fy@j, f@j+1, fy@j+1); row[p] = sum_q m[p][q] b[q]. With the node layout {f, fx, fy, fxy}
     * the row pairs (0, 1) and (2, 3) are contiguous pairs of a node: two lanes, summed in the same order. */
    double row[4], row_dy[4];
#if defined(__GNUC__)
    typedef double lanes __attribute__((vector_size(16)));
    const lanes *p00 = (const lanes *)n00, *p01 = (const lanes *)n01, *p10 = (const lanes *)n10, *p11 = (const lanes *)n11;
    const lanes b0 = {b[0], b[0]}, b1 = {b[1], b[1]}, b2 = {b[2], b[2]}, b3 = {b[3], b[3]};
    const lanes e0 = {db[0], db[0]}, e1 = {db[1], db[1]}, e2 = {db[2], db[2]}, e3 = {db[3], db[3]};
    const lanes lo = p00[0] * b0 + p00[1] * b1 + p01[0] * b2 + p01[1] * b3;
    const lanes hi = p10[0] * b0 + p10[1] * b1 + p11[0] * b2 + p11[1] * b3;
    const lanes lo_dy = p00[0] * e0 + p00[1] * e1 + p01[0] * e2 + p01[1] * e3;
    const lanes hi_dy = p10[0] * e0 + p10[1] * e1 + p11[0] * e2 + p11[1] * e3;
    row[0] = lo[0], row[1] = lo[1], row[2] = hi[0], row[3] = hi[1];
    row_dy[0] = lo_dy[0], row_dy[1] = lo_dy[1], row_dy[2] = hi_dy[0], row_dy[3] = hi_dy[1];
#else
    const double *rows[4][2] = {{n00, n01}, {n00 + 1, n01 + 1}, {n10, n11}, {n10 + 1, n11 + 1}};
    for (int p = 0; p < 4; p++) {
        const double *x = rows[p][0], *y = rows[p][1];
        row[p] = x[0] * b[0] + x[2] * b[1] + y[0] * b[2] + y[2] * b[3];
        row_dy[p] = x[0] * db[0] + x[2] * db[1] + y[0] * db[2] + y[2] * db[3];
    }
#endif
    double value = 0.0, gx = 0.0, gy = 0.0;
    for (int p = 0; p < 4; p++) {
        value += a[p] * row[p];
        gx += da[p] * row[p];
        gy += a[p] * row_dy[p];
    }
    if (dfdx) *dfdx = cx ? 0.0 : gx * s->inv_dx;
    if (dfdy) *dfdy = cy ? 0.0 : gy * s->inv_dy;
    return value;
}
