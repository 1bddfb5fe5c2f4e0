/* The flat C interface for language bindings (python/tubenet reaches the shared library libtubenet.so
 * through ctypes with it): handles made and freed here, plain numbers and arrays in and out, a status
 * code from every call that can fail and tn_last_error() for its message. Everything here is a thin
 * layer over the module APIs (model, io, sample, analysis, sim, experiments); units are the library's
 * (A, eV, ps, amu, K). */
#ifndef TN_API_BINDINGS_H
#define TN_API_BINDINGS_H
#include "model/system.h"
#include "sim/context.h"
#include <stdint.h>

/* ---- samples ---- */

/* An empty system (free with tn_api_system_free; NULL when out of memory). */
tn_system *tn_api_system_new(void);
void tn_api_system_free(tn_system *sys);
/* A tubenet sample (recognised by content) or, with the chirality n1, n2 > 0, a LAMMPS data file
 * (segment_length0 <= 0: rest lengths from the geometry; periodic: 3 flags). sys: from tn_api_system_new. */
tn_status tn_api_read(const char *path, int n1, int n2, double segment_length0, const int periodic[3], tn_system *sys);
/* A tubenet sample, or with lammps = 1 a LAMMPS data file (with its input script beside it when
 * lammps_input is not NULL: see tn_lammps_input_write). */
tn_status tn_api_write(const tn_system *sys, const char *path, int lammps, const char *lammps_input);
tn_status tn_api_copy(const tn_system *in, tn_system *out);

/* counts: nodes, tubes, CLs, broken CLs, buckled nodes, tube types */
void tn_api_counts(const tn_system *sys, long counts[6]);
/* The box (lower and upper corner [A], periodic flags); step and time [ps] */
void tn_api_box(const tn_system *sys, double lo[3], double hi[3], int periodic[3], long *step, double *time);
/* The first tube type's chirality and radius [A] (0 when there is none) */
void tn_api_tube_type(const tn_system *sys, int *n1, int *n2, double *radius);

enum { TN_API_POSITIONS = 0, TN_API_UNWRAPPED = 1, TN_API_VELOCITIES = 2, TN_API_FORCES = 3 };
/* Node vectors (n_nodes x 3, row by row): positions in the box, unwrapped positions, velocities
 * [A/ps], forces of the last evaluation [eV/A]. */
tn_status tn_api_get_vectors(const tn_system *sys, int which, double *out);
/* Sets positions (wrapped into the box, image counters kept) or velocities. */
tn_status tn_api_set_vectors(tn_system *sys, int which, const double *in);
/* Per node: tube index, index along the tube, mass [amu], rest length of the segment starting there [A]
 * (0 at an open tube's end), buckled flag. Any pointer may be NULL. */
void tn_api_nodes(const tn_system *sys, long *tube, long *k, double *mass, double *length0, int *buckled);
/* Per CL: the first nodes of its two segments (node indices), their contact parameters t1, t2, broken. */
void tn_api_crosslinks(const tn_system *sys, long *seg1, long *seg2, double *t1, double *t2, int *broken);

/* ---- builders ---- */

/* One tube (straight, or bent by bend_angle [rad] along an arc) into sys (from tn_api_system_new). */
tn_status tn_api_build_tube(int n1, int n2, double length, double segment_length, double bend_angle, tn_system *sys);
/* Dispersed straight tubes (Section 3.1.1): film = 1 (in-plane, periodic x-y, box[2] the thickness) or
 * a fibre along z (cone half-angle theta_max [rad], periodic). density [g/cm^3] > 0, else n_tubes.
 * report: tubes, achieved density, mean length, reached (1/0). */
tn_status tn_api_build_dispersed(int film, int n1, int n2, const double box[3], double density, long n_tubes,
                                 double length, double segment_length, double theta_max, double min_gap, uint64_t seed,
                                 tn_system *sys, double report[4]);
/* CLs of the named parameter set (model/crosslinks.h presets) at the vdW gap of the tubes within
 * tolerance [A], at linear_density CL ends per tube length [1/A]. report: target, inserted, achieved
 * linear density [1/A], reached. Loads (and caches) the tubular tables for the gap. */
tn_status tn_api_crosslink(tn_system *sys, const char *preset, double linear_density, double tolerance, uint64_t seed,
                           double report[4]);

/* ---- analyses ---- */

/* The structure of Chapter 3 and the CL network: out[0..TN_API_ANALYSIS_COUNT) in the order of
 * tn_api_analysis_names (a comma-separated list). gap <= 0: the vdW gap of the tubes' tables. */
#define TN_API_ANALYSIS_COUNT 14
const char *tn_api_analysis_names(void);
tn_status tn_api_analyze(const tn_system *sys, double gap, const double axis[3], double *out);
/* Per segment (n_segments of the last tn_api_analyze-sized call): N_B, tilt [deg], strain. The count
 * first: call with NULL arrays to get *n. */
tn_status tn_api_segment_analysis(const tn_system *sys, double gap, int *n, long *node, int *bundle_size, double *tilt,
                                  double *strain);

/* ---- simulations ---- */

/* The parameters of a context (sim/context.h), as plain numbers. */
typedef struct {
    int vdw;                 /* 1: tubular vdW term */
    int segment_segment;     /* 1: the segment-segment vdW assembly instead of the segment-chain one */
    int buckling;            /* 1: bending with buckling */
    double dt;               /* [ps]; <= 0: recommended for the sample */
    int thermostat;          /* 1: Berendsen */
    double temperature, tau; /* [K], [ps] */
    int pistons;             /* 1: walls at z = piston_lo, piston_hi [A] (a film's self-assembly) */
    double piston_lo, piston_hi;
    unsigned barostat_axes;  /* bit a: Berendsen pressure coupling along axis a to zero pressure */
    double tau_p;            /* [ps] */
    int vdw_every;           /* the tubular term every vdw_every steps (multiple time stepping, md/md.h); 1: every step */
} tn_api_sim_params;
tn_api_sim_params tn_api_sim_default_params(void);

/* A context over a copy of sys (NULL on failure; *status says why). */
tn_sim *tn_api_sim_new(const tn_system *sys, const tn_api_sim_params *p, tn_status *status);
void tn_api_sim_free(tn_sim *sim);
/* The context's system (borrowed: valid until the next call on sim). */
tn_system *tn_api_sim_system(tn_sim *sim);
/* Maxwell-Boltzmann velocities at T [K] (zero momentum). */
void tn_api_sim_velocities(tn_sim *sim, double temperature, uint64_t seed);

/* The thermo values of a state: step, time [ps], temperature [K], kinetic [eV], the energies by term
 * (stretch, bend, vdw, crosslink, wall) [eV], potential, total [eV], pressure xx yy zz [GPa], buckled
 * nodes, broken CLs, CLs. */
#define TN_API_THERMO_COUNT 17
const char *tn_api_thermo_names(void);
/* Forces and energies of the current state; thermo: the values above. */
tn_status tn_api_sim_evaluate(tn_sim *sim, double *thermo);

/* Called every `every` steps (and after the last) with the values of its kind; a nonzero return stops
 * the run (a clean stop: the status stays TN_OK). */
typedef int (*tn_api_callback)(void *ctx, const double *values, int n_values);

/* steps of md with the callback (may be NULL) every `every` steps; thermo (may be NULL): the last values. */
tn_status tn_api_sim_run(tn_sim *sim, long steps, long every, tn_api_callback callback, void *ctx, double *thermo);

/* ---- experiments ---- */

/* Tension (compression = 0) or compression of sample along axis (periodicity released first), with the
 * modified approach when affine = 1: strain_rate [1/ps], max_strain, clip [A], sample_strain (point
 * spacing). The callback gets each curve point (TN_API_DEFORM_COUNT values, tn_api_deform_names).
 * curve: malloc'ed n_points x TN_API_DEFORM_COUNT (free with tn_api_free); summary: modulus [GPa],
 * strength [GPa], strain at strength, elastic limit, broken fraction, percolating fraction, cut segments,
 * area [A^2], L_D0 [A]. */
#define TN_API_DEFORM_COUNT 15
#define TN_API_DEFORM_SUMMARY_COUNT 9
const char *tn_api_deform_names(void);
tn_status tn_api_deform(const tn_system *sample, const tn_api_sim_params *p, int axis, int compression, int affine,
                        double strain_rate, double max_strain, double clip, double sample_strain, double fit_lo,
                        double fit_hi, tn_api_callback callback, void *ctx, double **curve, int *n_points,
                        double *summary);

/* The pullout test of a seven-tube bundle (Sections 2.2.1, 2.2.5): chirality, tube length [A], segment
 * length [A], CL preset, densities n0, n1 [1/A], random distribution (1) or regular (0), seed, pull
 * velocity [A/ps], distance [A], relaxation [ps], point spacing [A]; p: temperature and time step. The
 * callback gets each point (TN_API_PULLOUT_COUNT values, tn_api_pullout_names). curve: malloc'ed; summary:
 * E_p [GPa], E_p at zero [GPa], S_p,max [GPa], dz at max [A], broken fraction, relaxed gap [A], delta_h0
 * [A], A_p [A^2]. */
#define TN_API_PULLOUT_COUNT 8
#define TN_API_PULLOUT_SUMMARY_COUNT 8
const char *tn_api_pullout_names(void);
tn_status tn_api_pullout(int n1, int n2, double length, double segment_length, const char *preset, double n0,
                         double n1_density, int random, uint64_t seed, double velocity, double distance, double relax,
                         double sample_dz, const tn_api_sim_params *p, tn_api_callback callback, void *ctx,
                         double **curve, int *n_points, double *summary);

void tn_api_free(void *p);
/* Threads the library's OpenMP loops use. */
int tn_api_threads(void);
#endif
