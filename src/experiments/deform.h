/* Quasi-static tension and compression of films and fibres (Section 4.1): periodicity along the loading
 * axis is released by cutting the tubes (and CLs) that cross the boundaries, clip layers of width w at
 * both ends are driven apart (tension) or together (compression) at V_D/2 each, optionally with the
 * affine rescaling of all positions by (L_D + V_D dt)/L_D every step (the modified approach), at a
 * Berendsen temperature. Engineering strain eps = (L_D - L_D0)/L_D0 and stress
 * S = (F_1 - F_2) / (2 A) from the axial forces the rest of the sample exerts on the left (1) and right (2)
 * clip layers (tension positive). */
#ifndef TN_EXPERIMENTS_DEFORM_H
#define TN_EXPERIMENTS_DEFORM_H
#include "analysis/surface.h"
#include "md/md.h"
#include <stdio.h>

/* Copies `in` into `out` (uninitialised) with periodicity along `axis` released: every segment whose
 * nodes lie in different periodic images along the axis is cut, each piece moved into the box; CLs on
 * cut segments and CLs that themselves cross the boundary (joining pieces at opposite ends through the
 * minimum image) are dropped. *cut (may be NULL) gets the number of segments cut. */
tn_status tn_release_periodicity(const tn_system *in, int axis, tn_system *out, long *cut);

typedef struct {
    int axis;               /* loading axis */
    int compression;        /* 0: tension, 1: compression */
    int affine;             /* 1: the modified approach (affine rescaling every step) */
    double strain_rate;     /* [1/ps] (0.025 /ns = 2.5e-5 /ps) */
    double max_strain;      /* stop at |eps| */
    double clip;            /* clip-layer width [A] (50 nm) */
    double sample_strain;   /* spacing of the curve points in strain; forces averaged in between */
    double eps_threshold;   /* percolating network: segments with |eps| > this (0.001, Section 4.4) */
    double map_cell;        /* film-plane maps (Poisson coefficient, relief): cell size [A] (50 nm; at most a
                             * quarter of the smaller in-plane span, so small films get 4 x 4 cells); 0: none */
    int map_min_nodes;      /* cells with fewer nodes are left out of the maps (3) */
    double structure_gap;   /* > 0: <N_B> recorded with this equilibrium gap [A] (tn_structure) */
    double structure_strain; /* spacing in strain of the <N_B> records (0.005) */
} tn_deform_options;

tn_deform_options tn_deform_default_options(void);

/* Before loading: the mass fraction of the segments joined to both clip layers (inner boundaries at the
 * node extent along o->axis +- o->clip) through their tubes and intact CLs (sys released along the axis). */
tn_status tn_deform_clip_connected(const tn_system *sys, const tn_deform_options *o, double *fraction);

typedef struct {
    double strain, stress;     /* [-], [GPa] */
    double energy[TN_TERM_KIND_COUNT];
    double energy_deformable[TN_TERM_KIND_COUNT]; /* of the nodes outside the clip layers: with the affine
                                 * approach the clip layers are stretched with the sample but held, so their
                                 * stretching energy grows as eps^2 without carrying load */
    double broken_fraction;    /* f_b: of the CLs intact at the onset of loading, the fraction broken since */
    double time, temperature;
    double percolating_fraction; /* f_p: mass fraction of the percolating load-transfer network */
    double mean_bundle_size;     /* <N_B> (NAN between the structure records) */
    double poisson;              /* mean local Poisson coefficient of the film-plane cells (NAN: no map) */
    double relief_height;        /* maximum relief height of the top surface [A] (NAN: no map) */
} tn_deform_point;

typedef struct {
    int n;
    size_t cap;
    tn_deform_point *points;
    double area;               /* A normal to the axis [A^2] */
    double length0;            /* L_D0 [A] */
    int clip_nodes[2];
    int loading_axis;
    double center;             /* middle of the deformable part along the axis [A] */
    double length;             /* L_D at the last point [A] */
    int have_map;              /* film: ref_map holds the undeformed cells (normal = the film normal) */
    tn_surface_map ref_map;    /* Lagrangian map of the undeformed deformable part */
    double map_cell;           /* the cell size used: map_cell, or a quarter of the smaller in-plane span */
} tn_deform_curve;

void tn_deform_curve_destroy(tn_deform_curve *c);

typedef void (*tn_deform_progress)(void *ctx, const tn_system *sys, const tn_deform_point *p, double fraction);

/* sys must be non-periodic along o->axis (tn_release_periodicity); md initialised with its thermostat.
 * Distributed (md->domain; collective): sys is this process's sub-domain (tn_sim_init); the setup is made
 * from the gathered undeformed sample, the clip layers are driven by global id, the clip forces, energies,
 * broken fraction and temperature are the whole sample's, and the per-point analyses (percolating network,
 * <N_B>, maps) run on the gathered sample on rank 0, their results sent to all: every process gets the
 * same curve (its reference map only on rank 0). */
tn_status tn_deform_run(tn_system *sys, tn_md *md, const tn_deform_options *o, tn_deform_curve *curve,
                        tn_deform_progress progress, void *ctx);

/* The loop state of a run: the curve so far, the last point done and the deformable length (exact). */
typedef struct {
    long point;                /* curve points done after the undeformed one */
    double length;             /* L_D [A] */
    const tn_deform_point *points;
    int n_points;
    const tn_system *state;    /* resume: the dynamic state (positions, velocities, CLs, step) at `point` */
} tn_deform_state;

/* Called every checkpoint_every points with the state to store (tn_deform_state_pack). */
typedef tn_status (*tn_deform_checkpoint)(void *ctx, const tn_system *sys, const tn_deform_state *state);

/* Distributed runs call progress and checkpoint on rank 0 only, with the whole sample (the checkpoint's
 * status is agreed by all), and take `resume` from rank 0 (the others' is ignored). */
typedef struct {
    tn_deform_progress progress;
    void *progress_ctx;
    tn_deform_checkpoint checkpoint;
    void *checkpoint_ctx;
    long checkpoint_every;     /* curve points between checkpoints (and at the end) */
    const tn_deform_state *resume; /* NULL: a new run; else continue from it (sys: the released input) */
} tn_deform_hooks;

/* tn_deform_run with checkpoints and resume: the setup (clip layers, L_D0, the reference map) always
 * comes from sys, the released undeformed sample, so a resumed run needs only the loop state. */
tn_status tn_deform_run_ex(tn_system *sys, tn_md *md, const tn_deform_options *o, tn_deform_curve *curve,
                           const tn_deform_hooks *hooks);

/* The loop state as bytes for tn_checkpoint_meta.extra (malloc'ed), and back (points point into buf). */
tn_status tn_deform_state_pack(const tn_deform_state *s, void **buf, size_t *size);
tn_status tn_deform_state_unpack(const void *buf, size_t size, tn_deform_state *s);

typedef struct {
    double modulus;            /* E: slope of a linear fit over [fit_lo, fit_hi] [GPa]; NaN below 3 points */
    int modulus_points;        /* curve points in [fit_lo, fit_hi] */
    double strength;           /* S_max: maximum of a quartic fit around the peak [GPa] */
    double strain_at_strength; /* eps_max */
    double elastic_limit;      /* largest strain with broken fraction <= 1e-4 (0.01 %) */
    double broken_fraction;    /* at the end */
    double percolating_fraction; /* f_p at the curve point nearest the strength */
} tn_deform_summary;

/* Eulerian map of the top surface of the current deformable part (cells of c->map_cell). */
tn_status tn_deform_surface_map(const tn_system *sys, const tn_deform_curve *c, tn_surface_map *m);

tn_status tn_deform_analyze(const tn_deform_curve *c, double fit_lo, double fit_hi, tn_deform_summary *s);

/* Per segment (first node seg[q], q < n) and per node (the segment starting there; a tube's last node
 * takes its previous one): the local strain L / L0 - 1 and the load-transfer network flag (Section 4.4)
 * of the current state, for dumps and renderings. Zero-initialise before the first fill. */
typedef struct {
    int n;
    int *seg;
    double *seg_strain, *node_strain, *node_network;
    unsigned char *network;    /* per node: the segment starting there is in the network */
} tn_deform_fields;
tn_status tn_deform_fields_fill(tn_deform_fields *f, const tn_system *sys, const tn_deform_curve *c, double eps_threshold);
void tn_deform_fields_free(tn_deform_fields *f);

/* The film-plane maps at the end of a run (films: c->have_map): the local Poisson coefficient of the
 * undeformed cells (Lagrangian: `current` has the reference cells with the current surfaces) and the top
 * surface of the current deformable part (Eulerian) with its relief. */
typedef struct {
    int have;                  /* 0: not a film, nothing below is set */
    tn_surface_map current;    /* shares the cell assignment of c->ref_map; owns top, bottom, count */
    double *poisson;           /* per reference cell (NAN: too few nodes) */
    double poisson_mean;       /* NAN: no cell */
    int poisson_cells;
    tn_surface_map top;
    int have_relief;
    tn_relief relief;
} tn_deform_maps;
tn_status tn_deform_maps_compute(const tn_system *sys, const tn_deform_curve *c, int min_nodes, tn_deform_maps *m);
void tn_deform_maps_free(tn_deform_maps *m);
/* The maps as CSV: x0_nm,y0_nm,h0_nm,h_nm,poisson,nodes (cells at their undeformed centres) and
 * x_nm,y_nm,top_nm,bottom_nm,thickness_nm,nodes. */
void tn_deform_poisson_csv(FILE *out, const tn_deform_curve *c, const tn_deform_maps *m, int min_nodes);
void tn_deform_height_csv(FILE *out, const tn_deform_maps *m, int min_nodes);
void tn_deform_csv(FILE *out, const tn_deform_curve *c);
#endif
