/* Structural characterization of CNT samples (Chapter 3): local bundle size N_B of every segment and
 * the equivalent bundle diameter, Herman orientation factor and segment tilt, tortuosity of the tubes,
 * material density, local segment strain. */
#ifndef TN_ANALYSIS_STRUCTURE_H
#define TN_ANALYSIS_STRUCTURE_H
#include "model/system.h"

typedef struct {
    double axis[3];          /* orientation axis (HOF, tilt); normalised here */
    double gap;              /* equilibrium gap delta_h0 of the tubes [A] (equivalent diameter) */
    double gap_threshold;    /* bundle neighbours: surface gap below this [A] (default delta_h0 + 1 A) */
    double parallel_deg;     /* bundle neighbours: axes within this angle [deg] (default 20) */
} tn_structure_options;

typedef struct {
    int n_segments;
    int *segment_node;       /* (n_segments) first node of each segment */
    int *bundle_size;        /* (n_segments) N_B */
    double *tilt_deg;        /* (n_segments) angle to the axis in [0, 90] */
    double *strain;          /* (n_segments) L / L0 - 1 */
    double *length;          /* (n_segments) current length [A] */
    int n_tubes;
    double *tortuosity;      /* (n_tubes) C / L_T: end-to-end distance over contour length (rings: NAN) */
    double mean_bundle_size;     /* <N_B> over segments */
    double mean_bundle_diameter; /* <D> = D(<N_B>) [A] (the reading under which Table 3.2 is consistent) */
    double hof, mean_tilt_deg;   /* HOF = (3 <cos^2> - 1)/2 over segments weighted by length; <tilt> [deg] */
    double mean_tortuosity, std_tortuosity;
    double density_g_cm3;
    double diameter_per_sqrt_nb; /* D = this * sqrt(N_B): (2 R_T + delta_h0) sqrt(6 / (pi sqrt 3)) [A] */
} tn_structure;

void tn_structure_default_options(tn_structure_options *o, double gap);

/* Fills s (free with tn_structure_free). One tube radius per sample. */
tn_status tn_structure_analyze(const tn_system *sys, const tn_structure_options *o, tn_structure *s);
void tn_structure_free(tn_structure *s);

/* Equivalent bundle diameter of N_B tubes in a hexagonal cross-section (Section 3.1.2) [A]. */
double tn_bundle_diameter(const tn_structure *s, double n_b);

/* The distribution of N_B by integer value: count[k] segments of bundle size k, k = 1 .. *max_size
 * (malloc'ed, the caller frees), and its mode (the most probable size: D_0 = tn_bundle_diameter(s, mode)). */
tn_status tn_structure_bundle_histogram(const tn_structure *s, double **count, int *max_size, int *mode);
#endif
