/* Bending term with buckling, Eqs. 2.7-2.11, discretized at every internal node (spec 1.4).
 *
 * With c = cos of the angle between (r_{i-1} - r_i) and (r_{i+1} - r_i) and psi = pi - acos(c):
 *   harmonic:  U = (2 K_bnd / L0) (1 + c) / (1 - c) = (2 K_bnd / L0) tan^2(psi / 2)  (= K_bnd L0 kappa^2 / 2)
 *   buckled:   U = K_bcl psi - dU  for psi >= psi_c = 2 atan(L0 / (2 R_cr)),   Eq. 2.11 with n = 1,
 *              K_bcl = B K_bnd / R_cr, dU = (K_bnd / R_cr) (B psi_c - L0 / (2 R_cr))  (U continuous).
 * L0 at a node is the mean of the rest lengths of its two segments. */
#ifndef TN_FF_BEND_H
#define TN_FF_BEND_H
#include "ff/forcefield.h"

typedef struct {
    int buckling;                  /* 1: buckling model (default), 0: harmonic only */
    double critical_radius;        /* R_cr [A], 275 A default (spec 1.4, every chirality) */
    double buckling_number;        /* B [-], 0.68 default */
} tn_bend_params;

tn_bend_params tn_bend_default_params(void);
tn_status tn_bend_create(const tn_bend_params *params, tn_term **term);

/* Energy of one node of bending angle psi [rad] with node rest length l0 [A] (for tests, docs). */
double tn_bend_energy(const tn_bend_params *params, double k_bnd, double l0, double psi, int *buckled);
#endif
