/* Random insertion of cross-links by acceptance-rejection (Sections 3.2.1-3.2.2): a random point of a
 * random segment (uniform in tube length), a partner segment of another tube (or of its own tube
 * beyond 5 positions) from the neighbour list, and acceptance when the CL length of the chosen bond
 * model is within a tolerance of the equilibrium inter-tube gap. Deterministic for a seed
 * (counter-based random numbers keyed by the attempt). */
#ifndef TN_SAMPLE_CROSSLINK_INSERT_H
#define TN_SAMPLE_CROSSLINK_INSERT_H
#include "model/system.h"
#include "neigh/neigh.h"
#include <stdint.h>

/* Densest accepted n_CL [1/A] (20 /nm: four times the densest CL layer of the bundle model, 0.49 /A,
 * and eight times the densest film of the dissertation), and the attempts without an insertion after
 * which an insertion stops as stalled. */
#define TN_CL_MAX_LINEAR_DENSITY 2.0
#define TN_CL_STALL_ATTEMPTS 2000000L

typedef struct {
    int param;              /* index of the CL parameter set in sys->crosslinks */
    double linear_density;  /* target n_CL: CL ends per unit tube length [1/A] */
    double gap;             /* equilibrium inter-tube gap delta_h0 [A] */
    double tolerance;       /* accepted |r - gap| [A] */
    uint64_t seed;
    long max_attempts;      /* 0: 2000 per CL */
} tn_cl_insert_options;

typedef struct {
    long target;            /* N_CL = N_T L_T n_CL / 2 (all tube length) */
    long inserted;
    long attempts;
    double linear_density;  /* achieved n_CL [1/A] */
    double volume_density;  /* n_V = N_CL / V [1/A^3] */
    double degree;          /* f_CL = n_CL / (2 pi R_T n_sigma) */
    int reached;            /* 1 if the target was reached */
    double excess_energy;   /* mean phi(r) + eps0 of the inserted CLs [eV]: they sit at the vdW gap, above
                             * their bonded state phi(r0) = -eps0, and a first relaxation releases this
                             * (tn_crosslinks_insert_all only) */
} tn_cl_insert_report;

/* nl must be built for sys. Adds CLs to sys->crosslinks. Never loops forever: stops after
 * max_attempts and reports how close it got (reached = 0). */
tn_status tn_crosslinks_insert(tn_system *sys, const tn_neigh *nl, const tn_cl_insert_options *options,
                               tn_cl_insert_report *report);

/* tn_crosslinks_insert with a segment list of its own (cutoff: the longest segment stretched by 25 %,
 * both radii, the gap, the tolerance and 1 A; the own tube's nearest 5 segments excluded), and the
 * excess energy of the new CLs in the report. */
tn_status tn_crosslinks_insert_all(tn_system *sys, const tn_cl_insert_options *options, tn_cl_insert_report *report);
#endif
