/* The mesoscopic pullout test (Sections 2.2.1, 2.2.5): the central tube of a bundle of closed
 * (periodic) tubes is pulled along z at V_p while the surrounding tubes are held, and the pullout
 * stress S_p = -F_p / A_p (Eq. 2.22, S_p > 0 resisting the pull, errata) is recorded against the pullout
 * displacement Delta z. Held and pulled: node k = 0 of each tube along z only (the periodic analogue of
 * the boundary conditions 2.32-2.33 of the bundle model); every other degree of freedom is free. */
#ifndef TN_EXPERIMENTS_PULLOUT_H
#define TN_EXPERIMENTS_PULLOUT_H
#include "analysis/pullout_curve.h"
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


/* Called after each curve point; `fraction` of the pull done. */
typedef void (*tn_pullout_progress)(void *ctx, const tn_system *sys, const tn_pullout_point *point, double fraction);

/* md must be initialised for sys with the thermostat the pull runs at (md->drive is set and cleared
 * here). Relaxes, then pulls; the curve starts with the relaxed state at Delta z = 0. Distributed
 * (md->domain; collective): sys is this process's sub-domain; the force on the pulled tube, its CL counts
 * and the temperature are the whole sample's, the gap is measured on the gathered sample, every process
 * gets the same curve, and progress is called on rank 0 with the whole sample. */
tn_status tn_pullout_run(tn_system *sys, tn_md *md, const tn_pullout_options *o, tn_pullout_curve *curve,
                         tn_pullout_progress progress, void *ctx);

#endif
