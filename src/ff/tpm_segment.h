/* Approximate tubular potentials of one segment (spec Sections 3.1-3.6, 4): against an infinite
 * straight tube (ST), the deficit of a semi-infinite tube (SST = ST + deficit), and against a
 * finite segment of another tube (segment-segment, as the difference of two semi-infinite tubes).
 * All positions are unwrapped (one periodic image). Forces are the exact gradients of the
 * interpolated energies. */
#ifndef TN_FF_TPM_SEGMENT_H
#define TN_FF_TPM_SEGMENT_H
#include "ff/tpm_table.h"

/* Below this 1 - cos^2(alpha) the parallel formulas alone are used (spec 3.5, 4.4). */
#define TN_TPM_PARALLEL_SIN2 1e-6
/* Between it and alpha = 3 degrees the general and parallel formulas are blended with a cubic
 * smooth step in cos^2(alpha) (the optional angle switch of spec 3.5, always on here), so U and the
 * forces are continuous where the sources switch hard. */
#define TN_TPM_BLEND_DEGREES 3.0
#define TN_TPM_BLEND_COS2 0.99726094768413664 /* cos^2(3 degrees) */

typedef struct {
    double energy;      /* [eV] */
    double f1[3], f2[3]; /* forces on the segment nodes r1, r2 with the other tube's line held fixed [eV/A] */
    double u_e;         /* dU/d(eta_e): derivative for the tube end moved along t (0 for an infinite tube) [eV/A] */
    int g_cell[2];       /* the G-table cells an infinite evaluation read (tn_tpm_g_difference_cells), -1: none */
} tn_tpm_result;

typedef struct {
    double c_a;         /* argument correction constant, 0.275 (1 - 1/(1 + 0.59 R)) */
    double c_e;         /* end correction constant, 0.35 + 0.0226 (R - 6.785) */
} tn_tpm_constants;

tn_tpm_constants tn_tpm_constants_for(double radius);

/* Segment (r1, r2) and the infinite line through c along unit t: U_ST (spec 3.2; 3.5 when parallel). */
void tn_tpm_segment_infinite(const tn_tpm_table *t, const tn_tpm_constants *k, const double r1[3], const double r2[3],
                             const double c[3], const double dir[3], tn_tpm_result *out);

/* Deficit delta of the semi-infinite tube that starts at end point e and runs along unit dir
 * (spec 3.4 deficit form: U_SST = U_ST + delta), 20-point Gauss-Legendre. */
void tn_tpm_segment_semi_deficit(const tn_tpm_table *t, const tn_tpm_constants *k, const double r1[3],
                                 const double r2[3], const double e[3], const double dir[3], tn_tpm_result *out);

/* The raw 20-point sum C_u sum_k w_k u_s (spec 3.4 before the deficit form), same conventions. */
void tn_tpm_segment_semi_raw(const tn_tpm_table *t, const tn_tpm_constants *k, const double r1[3], const double r2[3],
                             const double e[3], const double dir[3], tn_tpm_result *out);

/* The same, also writing the u_s-table cells (tn_bicubic_cell) its quadrature read into cells, in the
 * order read, then -1 (a point beyond the table's reach reads none): a caller may ask for them again
 * (tn_bicubic_prefetch_cell) before the next evaluation at nearly the same place. In the blend zone of
 * spec 3.5 they are the general formula's. */
#define TN_TPM_SEMI_CELLS 20
void tn_tpm_segment_semi_raw_cells(const tn_tpm_table *t, const tn_tpm_constants *k, const double r1[3],
                                   const double r2[3], const double e[3], const double dir[3], tn_tpm_result *out,
                                   int cells[TN_TPM_SEMI_CELLS]);

/* Segment-segment energy U_SS(s, j) (spec 3.6) of segment s = (r1, r2) against segment j = (qa, qb)
 * of another tube, with the forces on all four nodes (added to f_r1, f_r2, f_qa, f_qb). ids of qa and
 * qb break ties of the near-node choice. Returns U_SS [eV]. */
double tn_tpm_segment_segment(const tn_tpm_table *t, const tn_tpm_constants *k, const double r1[3], const double r2[3],
                              const double qa[3], const double qb[3], long id_a, long id_b, double f_r1[3],
                              double f_r2[3], double f_qa[3], double f_qb[3]);
#endif
