/* The 1-D bundle model of the pullout test (Section 2.2.2): the central tube (k = 1) and one
 * representative surrounding tube (k = 2) of a seven-tube bundle, axial displacements u_k(Z, t) on a
 * Lagrangian grid obeying rho u_k,tt = K_str u_k,ZZ + F_kz (Eq. 2.23), CL source terms from the b = 0
 * distributions (Eqs. 2.42-2.44) or the tilted ones (Eqs. 2.40-2.41), the gap delta_h(Z, t) from the
 * radial balance Eq. 2.24 at every step, the vdW density of Eq. 2.25, both geometric bond models
 * (Eqs. 2.36-2.39, with the derivative labels of Eq. 2.37/2.39 read as in the errata) and the pull of
 * Eqs. 2.31-2.33 (periodic: node 0 is the point Z = 0 = L_T). */
#ifndef TN_BUNDLE_BUNDLE_MODEL_H
#define TN_BUNDLE_BUNDLE_MODEL_H
#include "analysis/pullout_curve.h"
#include "ff/crosslink_bond.h"

/* u_vdW(dh) = eps/(n - m) [m (h0/dh)^n - n (h0/dh)^m] (Eq. 2.25), per unit length [eV/A]. */
typedef struct {
    double eps;   /* well depth [eV/A] */
    double gap0;  /* equilibrium gap delta_h0 [A] */
    double m, n;
} tn_vdw_density;

/* Energy density and its first two derivatives in dh. */
double tn_vdw_density_eval(const tn_vdw_density *v, double dh, double *d1, double *d2);
/* (26,0) as printed in Section 2.2.2: eps 0.123 eV/A, delta_h0 3.15 A, m 3.94, n 9.4. */
tn_vdw_density tn_vdw_density_26_0(void);
/* m and n from the zero-energy gap delta_h* and the stiffness K_vdW = u''(delta_h0) (Section 2.2.2:
 * m n = K h0^2 / eps and (n - m) ln(h0/h*) = ln(n/m)), m < n. */
tn_status tn_vdw_density_fit(double eps, double gap0, double zero_gap, double stiffness, tn_vdw_density *out);

typedef struct {
    double radius;        /* R_T [A] */
    double k_str;         /* K_str [eV/A] (Eq. 2.6) */
    double rho;           /* linear mass density [amu/A] */
    double length;        /* L_T [A] */
    double dZ;            /* grid spacing [A] (1 A); the used one divides L_T */
    double n0, n1;        /* total linear CL densities centre-surround, surround-surround [1/A] */
    tn_cl_params cl;      /* CL potential and bond model */
    double tilt;          /* b [A] (Eqs. 2.40-2.41), rounded to the grid; 0: Eqs. 2.42-2.43 */
    tn_vdw_density vdw;
    int constant_gap;     /* 1: delta_h = delta_h0 throughout (thin curves of Figure 2.7) */
    double velocity;      /* V_p [A/ps] */
    double distance;      /* pull up to Delta z [A] */
    double sample_dz;     /* curve spacing [A]; forces averaged over each interval */
    double theta_deg;     /* A_p = 2 pi R_T L_T theta / 30 deg */
    double dt;            /* time step [ps]; <= 0: 0.8 dZ / c, c = sqrt(K_str / rho) */
    double stop_below;    /* > 0: stop once S_p falls below this fraction of its maximum so far
                           * (after the maximum; for fitting) */
} tn_bundle_model_params;

/* Defaults for a chirality: R_T, K_str, rho from tn_tube_type; L_T 59.6 A, dZ 1 A, PH_2 at the high
 * density of Table 2.1, vdW of (26,0) as printed for (26,0) (caller sets others), V_p 0.01 A/ps. */
tn_status tn_bundle_model_default(int n1, int n2, tn_bundle_model_params *p);

typedef struct {
    int nodes;            /* grid nodes per tube */
    double dZ, dt, tilt;  /* used grid, time step, tilt */
    long steps;
    double initial_gap;   /* delta_h at rest with the CLs [A] */
    double wall_s;
} tn_bundle_model_info;

/* Runs the pull; the curve (shared with the mesoscopic test) starts at Delta z = 0. */
tn_status tn_bundle_model_run(const tn_bundle_model_params *p, tn_pullout_curve *curve, tn_bundle_model_info *info);
#endif
