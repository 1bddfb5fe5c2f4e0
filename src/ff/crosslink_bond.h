/* The effective cross-link bond of Section 2.2.4: the Morse potential with quintic cutoff (Eq. 2.34)
 * and the CL length between two cylindrical segments in the centre-to-centre (C-C, Eq. 2.48) and
 * surface-to-surface (S-S, Eqs. 2.47, 2.49) geometric bond models with the direction parameter gamma,
 * with the gradients of Eqs. 2.51-2.64 in the corrected forms of seed-errata.md.
 * (The force term, insertion and breaking of issue 4 build on this module.) */
#ifndef TN_FF_CROSSLINK_BOND_H
#define TN_FF_CROSSLINK_BOND_H

#include "model/cl_params.h"

/* Eq. 2.34: phi(r) = eps0 e^{-a(r - r0)} [e^{-a(r - r0)} - 2] S(tau), S = 1 - tau^3 (10 - 15 tau + 6 tau^2),
 * tau = (r - r_*)/(r_c - r_*). *dphi_dr (may be NULL) gets the derivative. */
double tn_cl_potential(const tn_cl_params *p, double r, double *dphi_dr);
/* Same with the second derivative (Newton solves of the bundle model's radial balance). */
double tn_cl_potential2(const tn_cl_params *p, double r, double *dphi_dr, double *d2phi_dr2);

/* CL length r (C-C: Eq. 2.48 solved for r; S-S: Eq. 2.49) between segment 1 (nodes r11, r12, radius
 * R1) and segment 2 (r21, r22, R2) with the CL ends at the fixed parameters t1, t2 (Eq. 2.45), and
 * its gradient grad[k] = dr/d(node k) for nodes (r11, r12, r21, r22). Returns -1 when the geometry
 * is degenerate (a partner's CL point on the other segment's axis, B_i -> 0, errata). */
double tn_cl_bond_length(const tn_cl_params *p, double R1, double R2, const double r11[3], const double r12[3],
                         const double r21[3], const double r22[3], double t1, double t2, double grad[4][3]);
/* CLs per call of tn_cl_bond_lengths. */
enum { TN_CL_LANES = 4 };
/* The lengths and gradients of n <= TN_CL_LANES CLs at once (x[c]: the 4 nodes of CL c, 12 values), bitwise
 * those of tn_cl_bond_length: CLs side by side in vector lanes keep the pipeline busy through each one's
 * long chain of dependent roots and divisions. */
void tn_cl_bond_lengths(int n, const tn_cl_params *const p[], const double R1[], const double R2[],
                        const double *const x[], const double t1[], const double t2[], double grad[][4][3], double r[]);
#endif
