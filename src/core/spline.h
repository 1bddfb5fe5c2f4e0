/* Cubic interpolation on uniform grids with O(1) evaluation: node values plus node derivatives
 * taken from natural cubic splines (GSL), evaluated as cubic Hermite (1-D) and bicubic Hermite
 * (2-D) patches. The interpolant is C1; its derivatives are exact derivatives of the interpolated
 * function, so forces computed from them are the exact gradient of the interpolated energy. */
#ifndef TN_CORE_SPLINE_H
#define TN_CORE_SPLINE_H
#include "tubenet/tubenet.h"
#include <stddef.h>

typedef struct {
    int n;          /* nodes */
    double x0, dx;  /* x_i = x0 + i dx */
    double inv_dx;  /* 1 / dx */
    double *f, *fx; /* (n) values and derivatives */
} tn_cubic1d;

typedef struct {
    int nx, ny;                 /* nodes along x (slow index) and y (fast index) */
    double x0, dx, y0, dy;
    double inv_dx, inv_dy;      /* 1 / dx, 1 / dy */
    double (*node)[4];          /* (nx * ny), index i * ny + j: {f, dx df/dx, dy df/dy, dx dy d2f/dxdy} of each node (the
                                 * derivatives in cell units, as the Hermite basis takes them), interleaved so that an
                                 * evaluation reads two neighbouring nodes of a row from one or two cache
                                 * lines (the tables are tens of MB: the evaluation is memory-bound) */
} tn_bicubic;

/* Builds from node values (copied). Natural end conditions. */
tn_status tn_cubic1d_build(tn_cubic1d *s, int n, double x0, double dx, const double *values);
void tn_cubic1d_free(tn_cubic1d *s);

/* values: (nx * ny), row-major with y fastest. */
tn_status tn_bicubic_build(tn_bicubic *s, int nx, int ny, double x0, double dx, double y0, double dy,
                           const double *values);
void tn_bicubic_free(tn_bicubic *s);
/* The node values f (nx * ny, row-major with y fastest) into out. */
void tn_bicubic_values(const tn_bicubic *s, double *out);

/* The evaluations, inline: they run in the innermost loops of the tubular term (20 quadrature points a
 * semi-infinite evaluation, two G lookups an infinite one), where a call and its stack arrays cost a
 * fifth of an evaluation. */
/* Cell index and local coordinate t in [0, 1]; clamped reports whether x was outside. */
static inline int tn_spline_locate(double x, double x0, double inv_dx, int n, double *t, int *clamped)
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

/* Value at x clamped to the grid range; *dfdx (may be NULL) gets the derivative (0 outside). */
static inline double tn_cubic1d_eval(const tn_cubic1d *s, double x, double *dfdx)
{
    double t;
    int clamped;
    int i = tn_spline_locate(x, s->x0, s->inv_dx, s->n, &t, &clamped);
    double t2 = t * t, t3 = t2 * t;
    double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
    double f0 = s->f[i], f1 = s->f[i + 1], d0 = s->fx[i] * s->dx, d1 = s->fx[i + 1] * s->dx;
    if (dfdx) {
        double g00 = 6 * t2 - 6 * t, g10 = 3 * t2 - 4 * t + 1, g01 = -6 * t2 + 6 * t, g11 = 3 * t2 - 2 * t;
        *dfdx = clamped ? 0.0 : (g00 * f0 + g10 * d0 + g01 * f1 + g11 * d1) * s->inv_dx;
    }
    return h00 * f0 + h10 * d0 + h01 * f1 + h11 * d1;
}

/* Value at (x, y) clamped to the grid; derivatives (may be NULL) are 0 along a clamped axis. */
static inline double tn_bicubic_eval(const tn_bicubic *s, double x, double y, double *dfdx, double *dfdy)
{
    double t, u;
    int cx, cy;
    const int i = tn_spline_locate(x, s->x0, s->inv_dx, s->nx, &t, &cx);
    const int j = tn_spline_locate(y, s->y0, s->inv_dy, s->ny, &u, &cy);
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

/* The first of the four nodes tn_bicubic_eval(s, x, y) reads (i ny + j, clamped to the grid as the
 * evaluation clamps). */
static inline size_t tn_bicubic_cell(const tn_bicubic *s, double x, double y)
{
    double u = (x - s->x0) * s->inv_dx, v = (y - s->y0) * s->inv_dy;
    u = u > 0.0 ? (u < s->nx - 2 ? u : s->nx - 2) : 0.0; /* also NaN -> 0 */
    v = v > 0.0 ? (v < s->ny - 2 ? v : s->ny - 2) : 0.0;
    return (size_t)u * (size_t)s->ny + (size_t)v;
}

/* Asks the memory system for the four nodes from cell k of tn_bicubic_cell (a hint, no effect on results):
 * the tables are tens of MB, and issuing the loads of several evaluations before computing any lets
 * their cache misses overlap. */
static inline void tn_bicubic_prefetch_cell(const tn_bicubic *s, size_t k)
{
#if defined(__GNUC__)
    __builtin_prefetch(s->node[k]);
    __builtin_prefetch(s->node[k + 1]);
    __builtin_prefetch(s->node[k + s->ny]);
    __builtin_prefetch(s->node[k + s->ny + 1]);
#else
    (void)s, (void)k;
#endif
}

#endif
