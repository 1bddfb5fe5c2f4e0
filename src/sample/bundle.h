/* The seven-tube hexagonal bundle of the pullout test (Sections 2.2.1, 2.2.5): a central tube and six
 * surrounding tubes, straight, parallel to z and closed through the periodic box (infinitely long),
 * with cross-links between neighbouring tubes at linear densities n0 (centre-surround, n0/6 per pair)
 * and n1 (surround-surround, n1/6 per pair). */
#ifndef TN_SAMPLE_BUNDLE_H
#define TN_SAMPLE_BUNDLE_H
#include "model/system.h"
#include <stdint.h>

typedef enum {
    TN_CL_REGULAR = 0, /* one CL per pair of neighbouring segments of different tubes, at mid-segment */
    TN_CL_RANDOM = 1   /* as many CLs, each at one z drawn uniformly in [0, L_T) for both ends */
} tn_cl_distribution;

typedef struct {
    int n1, n2;                /* chirality */
    double length;             /* L_T = box length along z [A] */
    double segment_length;     /* target Delta l_S [A]; the used one is L_T / round(L_T / Delta l_S) */
    double gap;                /* initial surface gap delta_h [A] (the vdW equilibrium gap delta_h0) */
    tn_cl_params cl;           /* CL parameters as fitted for the continuous density (eps0) */
    const char *cl_name;       /* name of the parameter set, e.g. "PH_2" */
    double n0, n1_density;     /* total linear CL densities n0, n1 [1/A] */
    tn_cl_distribution distribution;
    uint64_t seed;             /* random distribution */
} tn_bundle_options;

typedef struct {
    int segments_per_tube;
    double segment_length;     /* used Delta l_S [A] */
    double n_s;                /* CL density of the discrete model n_S = 6 / Delta l_S [1/A] */
    double eps_centre, eps_surround; /* eps_S = eps0 n / n_S (Section 2.2.5) [eV] */
    long crosslinks_centre, crosslinks_surround;
    int central_tube;          /* tube index of the central tube (0) */
} tn_bundle_report;

/* sys must be freshly initialised (tn_system_init); the box is set here: periodic along z only, with
 * room around the bundle in x and y. */
tn_status tn_bundle_build(tn_system *sys, const tn_bundle_options *o, tn_bundle_report *report);
#endif
