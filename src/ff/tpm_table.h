/* Parallel-tube potential densities of the tubular potential method (spec Section 2; seed
 * Eqs. 2.12-2.14, 2.20): u_inf(h), the energy per unit length of two parallel infinite tubes at
 * axis distance h, and u_s(h, x), the density on a cross-section of tube 1 at axial offset x from
 * the end of a parallel semi-infinite tube 2 (x > 0: inside its span). Computed by quadrature of
 * the smoothly cut carbon LJ potential over both tube surfaces, tabulated on uniform grids with
 * C1 cubic interpolation (cached on disk by io/tpm_cache.h). */
#ifndef TN_FF_TPM_TABLE_H
#define TN_FF_TPM_TABLE_H
#include "core/spline.h"
#include <stddef.h>

/* The largest grid along h or x: the table cells are numbered in int (the vdW term keeps them per segment). */
#define TN_TPM_MAX_GRID 20000

typedef struct {
    double radius;      /* R [A], one radius per table set */
    double eps_lj;      /* C-C LJ well depth [eV], 0.00284 (AIREBO) */
    double sigma;       /* C-C LJ length [A], 3.4 */
    double r_cut0;      /* start of the cubic cutoff S(tau) [A], 2.16 sigma */
    double r_cut;       /* end of the cutoff [A], 3 sigma */
    double n_sigma;     /* surface atom density [1/A^2] */
    int n_angles;       /* quadrature points per circle (periodic rule), multiple of 4 */
    int n_h, n_x;       /* table grid intervals along h and x, 10 .. TN_TPM_MAX_GRID */
} tn_tpm_params;

typedef struct {
    tn_tpm_params params;
    double h_max;          /* 2R + r_cut: u = 0 beyond [A] */
    double x_max;          /* r_cut + 0.25 A: x is clamped to [-x_max, x_max] */
    tn_cubic1d u_inf;      /* u_inf(h) [eV/A], h in [0, h_max] */
    tn_bicubic u_semi;     /* u_s(h, x) [eV/A] */
    /* Correction A(h) of the segment-infinite tube approximation (spec 3.2): PCHIP through 21 knots. */
    int n_a_knots;
    double a_knot_h[21], a_knot_value[21], a_knot_slope[21];
    double a_knot_inv_step;  /* (n - 1) / (last - first knot): a first guess of the interval [1/A] */
    /* G(h, X) = int_0^X u_inf(sqrt(h^2 + s^2)) ds (spec 3.3), held as the tail T(h, t) = int_X^X_max on
     * X = X_min(h) + t (X_max(h) - X_min(h)) and the whole integral g_total(h) = T(h, 0) [eV]. */
    tn_bicubic g_table;
    tn_cubic1d g_total;
    double g_x_star;       /* X* = h_max + 1 A */
    tn_cubic1d line_integral; /* Lambda(d) = int phi(sqrt(d^2 + s^2)) ds over the whole line [eV A^-1 ... per atom pair] */
    /* Characteristic numbers from direct quadrature (spec 2.4). */
    double h_eq;           /* axis distance of the minimum of u_inf [A] */
    double well_depth;     /* -u_inf(h_eq) [eV/A] */
    double zero_gap;       /* gap where u_inf = 0 [A] */
    double stiffness;      /* K_vdW = d2u_inf/dh2 at h_eq [eV/A^3] */
} tn_tpm_table;

/* Parameters of spec 1.1-1.2 for radius R: n_angles from a 0.5 A arc spacing, 1000 x 1000 grid. */
tn_tpm_params tn_tpm_default_params(double radius);

/* Direct quadrature (no table): u_inf(h) and u_s(h, x) [eV/A]. */
double tn_tpm_direct_u_inf(const tn_tpm_params *p, double h);
double tn_tpm_direct_u_semi(const tn_tpm_params *p, double h, double x);

/* Computes the tables (seconds; OpenMP parallel). */
tn_status tn_tpm_table_build(const tn_tpm_params *p, tn_tpm_table *table);

/* A table from its stored parts (io/tpm_cache.c): the node values u_inf[n_h + 1] and
 * u_semi[(n_h + 1) (n_x + 1)], the characteristic numbers {h_eq, well depth, zero gap, stiffness} and the
 * knot values of A(h); the derived tables are rebuilt from them. */
tn_status tn_tpm_table_assemble(const tn_tpm_params *p, const double *u_inf, const double *u_semi,
                                const double numbers[4], const double *a_values, int n_a_values, tn_tpm_table *table);

void tn_tpm_table_free(tn_tpm_table *table);

/* A(h) and dA/dh (may be NULL): constant outside the knot range (spec 3.2). */
double tn_tpm_correction_a(const tn_tpm_table *t, double h, double *da_dh);

/* The true density on a cross-section of a segment crossing an infinite tube at 90 degrees, at
 * distance xi from the crossing (direct surface quadrature) [eV/A]. */
double tn_tpm_direct_u_cross90(const tn_tpm_table *t, double h, double xi);

/* G(h, X) and its partial derivatives (may be NULL), odd in X (spec 3.3). */
double tn_tpm_g(const tn_tpm_table *t, double h, double x, double *dg_dh, double *dg_dx);

/* G(h, x2) - G(h, x1) with its partial derivatives (all required): for x1, x2 on one side of 0 the
 * difference of the two tails, without the large cumulative integral of the overlap rows. */
double tn_tpm_g_difference(const tn_tpm_table *t, double h, double x1, double x2, double *d_dh, double *d_dx1,
                           double *d_dx2);
/* The same, with the G-table cells it read (tn_bicubic_cell; -1 for a tail beyond X_max, which reads none)
 * in cells[2]: a caller may ask for them again before the next call at nearly the same place. */
double tn_tpm_g_difference_cells(const tn_tpm_table *t, double h, double x1, double x2, double *d_dh, double *d_dx1,
                                 double *d_dx2, int cells[2]);

/* Interpolated densities and their derivatives (may be NULL). Zero for h >= h_max. */
static inline double tn_tpm_u_inf(const tn_tpm_table *t, double h, double *du_dh)
{
    if (h >= t->h_max) {
        if (du_dh) *du_dh = 0.0;
        return 0.0;
    }
    return tn_cubic1d_eval(&t->u_inf, h, du_dh);
}

static inline double tn_tpm_u_semi(const tn_tpm_table *t, double h, double x, double *du_dh, double *du_dx)
{
    if (h >= t->h_max || x < -t->x_max) { /* beyond reach, or behind the end beyond reach: the first column is zero */
        if (du_dh) *du_dh = 0.0;
        if (du_dx) *du_dx = 0.0;
        return 0.0;
    }
    if (x > t->x_max) { /* inside the span beyond reach of the end: the last column holds u_inf (spec 2.3) */
        if (du_dx) *du_dx = 0.0;
        return tn_cubic1d_eval(&t->u_inf, h, du_dh);
    }
    return tn_bicubic_eval(&t->u_semi, h, x, du_dh, du_dx);
}

/* Whether tn_tpm_u_semi(t, h, x) reads the bicubic table. */
static inline int tn_tpm_u_semi_reads_table(const tn_tpm_table *t, double h, double x)
{
    return h < t->h_max && x >= -t->x_max && x <= t->x_max;
}
#endif
