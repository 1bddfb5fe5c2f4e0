/* Scaling laws of the tensile modulus and strength of cross-linked films (Section 4.3): least-squares
 * fits of
 *   Eq. 4.1  E     = A (N - N*)^alpha           (E = 0 for N <= N*),
 *   Eq. 4.2  S_max = B N^beta,
 *   Eq. 4.3  E     = C + A (N / n_CL^gamma)^alpha,
 *   Eq. 4.4  S_max = D + B (N / n_CL^delta)^beta,
 * with N = L_T n_CL the mean number of CLs per tube, in the dissertation's units: L_T [nm],
 * n_CL [1/nm], E [GPa], S_max [MPa]; and the RMS deviations of Table 4.1. */
#ifndef TN_ANALYSIS_SCALING_H
#define TN_ANALYSIS_SCALING_H
#include "tubenet/tubenet.h"

typedef struct {
    double length;      /* L_T [nm] */
    double density;     /* n_CL [1/nm] */
    double modulus;     /* E [GPa] */
    double strength;    /* S_max [MPa] */
} tn_scaling_point;

typedef enum { TN_LAW_41 = 0, TN_LAW_42, TN_LAW_43, TN_LAW_44, TN_LAW_COUNT } tn_scaling_law;

typedef struct {
    int fitted;         /* 0: not enough data (or gamma/delta not identifiable: one n_CL only) */
    double p[4];        /* 4.1: A, N*, alpha; 4.2: B, beta; 4.3: C, A, gamma, alpha; 4.4: D, B, delta, beta */
    double rms;         /* RMS deviation of the data from the law (GPa or MPa) */
    int n_params;
    int determined;     /* 1: a fit inside the law's domain; 0: fitted but not determined by the data (why) */
    char why[160];      /* e.g. "alpha 72.8 outside (0, 5); N* -8979 < 0" */
} tn_scaling_result;

/* Value of law at (L_T, n_CL) with parameters p. */
double tn_scaling_eval(tn_scaling_law law, const double *p, double length, double density);

/* Fits all four laws (each from several starts; Eqs. 4.3/4.4: a scan over gamma/delta with the other
 * parameters fitted at each value, then all refined together). Points need N > 0. Each fit is then
 * checked against the law's domain and marked not determined (with the reason) when it has no more
 * points than parameters, a parameter is not finite, a prefactor is not positive, a power lies outside
 * (0, 5), N* < 0 or N* at or above every N (Eq. 4.1), or gamma/delta ends at the scan bound. */
tn_status tn_scaling_fit(const tn_scaling_point *pts, int n, tn_scaling_result out[TN_LAW_COUNT]);

/* Reads a CSV with a header naming the columns L_T_nm, n_CL_per_nm, E_GPa, S_max_MPa (any order, other
 * columns ignored); rows with n_CL = 0 (pristine samples, N = 0) are skipped and counted in *skipped.
 * Errors name the file, line and value. *pts is malloc'ed. */
tn_status tn_scaling_read_csv(const char *path, tn_scaling_point **pts, int *n, int *skipped);
#endif
