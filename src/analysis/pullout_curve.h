/* The pullout curve S_p(Delta z) and its analysis (Sections 2.2.1-2.2.3): E_p, S_p,max and Delta z_max,
 * shared by the mesoscopic pullout test (experiments/pullout.h) and the bundle model (bundle/). */
#ifndef TN_ANALYSIS_PULLOUT_CURVE_H
#define TN_ANALYSIS_PULLOUT_CURVE_H
#include "tubenet/tubenet.h"
#include <stddef.h>
#include <stdio.h>

typedef struct {
    double dz;              /* pullout displacement [A] */
    double stress;          /* S_p [GPa], averaged over the interval */
    double force;           /* F_p: axial force of the other tubes on the pulled tube [eV/A] */
    double broken_fraction; /* broken fraction of the CLs of the pulled tube */
    double gap;             /* mean surface gap between the pulled tube and its neighbours [A] */
    double time;            /* [ps] */
    double temperature;     /* [K] */
    double potential;       /* potential energy [eV] */
} tn_pullout_point;

typedef struct {
    int n;
    size_t cap;
    tn_pullout_point *points;
    double area;           /* A_p [A^2] */
    double relaxed_gap;    /* mean gap after the relaxation [A] */
    long crosslinks;       /* CLs of the pulled tube at the start */
} tn_pullout_curve;

void tn_pullout_curve_destroy(tn_pullout_curve *c);

typedef struct {
    double stiffness;          /* E_p = delta_h0 (S_p(secant_dz) - S_p(0)) / secant_dz [GPa]: the secant over the
                                * first 0.1 A, the reading under which the bundle model reproduces Table 2.1 */
    double stiffness_at_zero;  /* delta_h0 dS_p/d(Delta z) at 0, from a quadratic fit over [0, fit_dz] [GPa] */
    double max_stress;         /* S_p,max [GPa] (vertex of the parabola through the highest sample and its neighbours) */
    double dz_at_max;          /* Delta z_max [A] (same) */
    double final_broken_fraction;
} tn_pullout_summary;

/* gap0 = delta_h0, the equilibrium gap without CLs [A]. fit_dz, secant_dz: ranges [A] (0.2, 0.1). */
tn_status tn_pullout_analyze(const tn_pullout_curve *c, double gap0, double fit_dz, double secant_dz,
                             tn_pullout_summary *s);

/* CSV: dz_A,stress_GPa,force_eV_per_A,broken_fraction,gap_A,time_ps,temperature_K,potential_eV */
void tn_pullout_csv(FILE *out, const tn_pullout_curve *c);
#endif
