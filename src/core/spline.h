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
/* Value at x clamped to the grid range; *dfdx (may be NULL) gets the derivative (0 outside). */
double tn_cubic1d_eval(const tn_cubic1d *s, double x, double *dfdx);

/* values: (nx * ny), row-major with y fastest. */
tn_status tn_bicubic_build(tn_bicubic *s, int nx, int ny, double x0, double dx, double y0, double dy,
                           const double *values);
void tn_bicubic_free(tn_bicubic *s);
/* The node values f (nx * ny, row-major with y fastest) into out. */
void tn_bicubic_values(const tn_bicubic *s, double *out);
/* Value at (x, y) clamped to the grid; derivatives (may be NULL) are 0 along a clamped axis. */
double tn_bicubic_eval(const tn_bicubic *s, double x, double y, double *dfdx, double *dfdy);

/* Asks the memory system for the nodes tn_bicubic_eval(s, x, y) will read (a hint, no effect on results):
 * the tables are tens of MB, and issuing the loads of several evaluations before computing any lets
 * their cache misses overlap. */
static inline void tn_bicubic_prefetch(const tn_bicubic *s, double x, double y)
{
#if defined(__GNUC__)
    double u = (x - s->x0) * s->inv_dx, v = (y - s->y0) * s->inv_dy;
    u = u > 0.0 ? (u < s->nx - 2 ? u : s->nx - 2) : 0.0; /* also NaN -> 0 */
    v = v > 0.0 ? (v < s->ny - 2 ? v : s->ny - 2) : 0.0;
    const size_t k = (size_t)u * (size_t)s->ny + (size_t)v;
    __builtin_prefetch(s->node[k]);
    __builtin_prefetch(s->node[k + 1]);
    __builtin_prefetch(s->node[k + s->ny]);
    __builtin_prefetch(s->node[k + s->ny + 1]);
#else
    (void)s, (void)x, (void)y;
#endif
}
#endif
