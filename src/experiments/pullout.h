/* The mesoscopic pullout test (Sections 2.2.1, 2.2.5): the central tube of a bundle of closed
 * (periodic) tubes is pulled along z at V_p while the surrounding tubes are held, and the pullout
 * stress S_p = -F_p / A_p (Eq. 2.22, S_p > 0 resisting the pull, errata) is recorded against the pullout
 * displacement Delta z. Held and pulled: node k = 0 of each tube along z only (the periodic analogue of
 * the boundary conditions 2.32-2.33 of the bundle model); every other degree of freedom is free. */
#ifndef TN_EXPERIMENTS_PULLOUT_H
#define TN_EXPERIMENTS_PULLOUT_H
#include "md/md.h"
#include <stdint.h>
#include <stdio.h>

typedef struct {
    int central_tube;     /* tube index of the pulled tube */
    double velocity;      /* V_p [A/ps] (0.01 A/ps = 1 m/s, Section 2.2.2) */
    double distance;      /* pull up to Delta z [A] */
    double relax_time;    /* thermostatted relaxation before the pull, all pins at rest [ps] */
    double relax_tau;     /* Berendsen coupling during the relaxation [ps] (strong: damps the CL-vdW transient) */
    double sample_dz;     /* spacing of the curve points in Delta z [A]; forces averaged over each interval */
    double theta_deg;     /* A_p = 2 pi R_T L_T theta / 30 deg, theta = 20.3 deg */
    uint64_t seed;        /* Maxwell-Boltzmann start at the thermostat temperature when the sample is at rest */
    int rigid;            /* 1: every node of every tube is driven along z (tubes rigid axially: no
                           * shear lag; the CL layer alone sets the stiffness) */
} tn_pullout_options;

tn_pullout_options tn_pullout_default_options(void);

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

/* Called after each curve point; `fraction` of the pull done. */
typedef void (*tn_pullout_progress)(void *ctx, const tn_system *sys, const tn_pullout_point *point, double fraction);

/* md must be initialised for sys with the thermostat the pull runs at (md->drive is set and cleared
 * here). Relaxes, then pulls; the curve starts with the relaxed state at Delta z = 0. */
tn_status tn_pullout_run(tn_system *sys, tn_md *md, const tn_pullout_options *o, tn_pullout_curve *curve,
                         tn_pullout_progress progress, void *ctx);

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
