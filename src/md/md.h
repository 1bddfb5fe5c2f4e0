/* Dynamics: velocity Verlet with an optional Berendsen thermostat; temperature and velocities. */
#ifndef TN_MD_MD_H
#define TN_MD_MD_H
#include "ff/forcefield.h"
#include "neigh/neigh.h"
#include <stdint.h>

enum { TN_MD_MAX_VDW_EVERY = 16 };

typedef struct {
    double dt;                  /* time step [ps] */
    int thermostat;             /* 0: NVE, 1: Berendsen velocity rescaling */
    double target_temperature;  /* T_0 [K] */
    double tau;                 /* Berendsen coupling time [ps] */
    unsigned barostat_axes;     /* bit a: Berendsen pressure coupling along axis a (0: none) */
    double target_pressure;     /* P_0 [eV/A^3] (0 for free-standing films) */
    double tau_p;               /* pressure coupling time [ps] */
    double compressibility;     /* beta [A^3/eV] */
    int vdw_every;              /* multiple time stepping: the tubular vdW term every vdw_every steps, its impulse
                                 * vdw_every times (impulse r-RESPA; docs/model.md); 0 or 1: every step */
} tn_md_params;

/* Default: dt = 5 fs (for 2 nm segments, docs/model.md), NVE, tau = 1 ps; no barostat (when on:
 * P_0 = 0, tau_p = 10 ps, beta = 1/GPa). */
tn_md_params tn_md_default_params(void);

/* Recommended time step for the system: 5 fs x (shortest rest length / 20 A), since the stiffest
 * (axial) mode has omega_max = 2 sqrt(K_str / (rho L0^2)) ~ 1 / L0 (docs/model.md). */
double tn_md_recommended_dt(const tn_system *sys);

/* Prescribed-velocity constraints (pulled or clamped nodes, clip layers): along each flagged axis a
 * driven node moves at its given velocity whatever the force on it; the other axes stay free. */
typedef struct {
    int n;
    size_t cap;
    int *node;              /* local node index */
    unsigned char *axes;    /* bit a set: axis a is prescribed */
    double (*velocity)[3];  /* prescribed velocity [A/ps] (used on flagged axes) */
    long *gid;              /* (n) global ids of the nodes (tn_md_drive_bind), NULL until bound */
} tn_md_drive;

void tn_md_drive_init(tn_md_drive *drive);
void tn_md_drive_destroy(tn_md_drive *drive);
/* Adds node i with the axes mask (bit a: axis a) and velocity v. */
tn_status tn_md_drive_add(tn_md_drive *drive, int node, unsigned axes, const double v[3]);
/* Sets the driven velocity components of sys to their prescribed values. */
void tn_md_drive_apply(const tn_md_drive *drive, tn_system *sys);
/* Records the global ids of the driven nodes (their indices are those of sys). A distributed run drives
 * by global id: every process holds the same bound drive (the whole sample's driven nodes) and applies it
 * to the nodes it owns, found anew after each exchange. */
tn_status tn_md_drive_bind(tn_md_drive *drive, const tn_system *sys);

typedef struct tn_md {
    tn_md_params params;
    tn_forcefield *ff;
    tn_neigh *neigh;        /* NULL when no term needs neighbours */
    tn_ff_request request;  /* what the next force call computes (energies on logging steps); with a domain its
                             * energy_mask is indexed by gid (the whole sample's nodes, the same on every process) */
    int forces_valid;       /* sys->force belongs to the current positions */
    const tn_md_drive *drive; /* prescribed-velocity nodes (NULL: none); set after tn_md_init */
    struct tn_domain *domain; /* the spatial decomposition of a distributed run (parallel/domain.h; borrowed),
                             * NULL: one process. Set after tn_md_init, on a system made by tn_domain_scatter:
                             * every force call then exchanges ghosts (migration at list rebuilds), and the
                             * energies, virial, temperature and pressure are those of the whole sample */
    unsigned char *local_mask; /* with a domain: request.energy_mask (indexed by gid there) on the local nodes */
    size_t cap_local_mask;
    int *drive_local;       /* with a domain: pairs (entry of the drive, local index) of the owned driven nodes */
    int n_drive_local;
    size_t cap_drive_local;
    const tn_md_drive *drive_localized; /* the drive drive_local was made for, at exchange drive_exchange */
    long drive_exchange;
    int exchange_pending;   /* with a domain: the next force call exchanges ghosts anew and rebuilds the list
                             * (set after a checkpoint, so a run resumed from it goes on bit for bit) */
    double neigh_seconds;   /* wall time in neighbour-list updates since init [s] (with a domain: and exchanges) */
    double step_seconds;    /* wall time in tn_md_step since init, forces and neighbours included [s] */
} tn_md;

/* Checks parameters; neigh may be NULL only if ff needs none. */
tn_status tn_md_init(tn_md *md, const tn_md_params *params, tn_forcefield *ff, tn_neigh *neigh);
/* Frees what the integrator allocated (the local drive list of a distributed run). */
void tn_md_destroy(tn_md *md);

/* Computes forces (and energies per md->request) at the current positions. With params.vdw_every = k > 1
 * the tubular term's forces enter times k at steps that are multiples of k and not at the others (the
 * forces of a state are a function of its positions and step: a run resumed at any step goes on as the
 * run that wrote the checkpoint). */
tn_status tn_md_compute_forces(tn_md *md, tn_system *sys);

/* One velocity-Verlet step (+ thermostat). Energies of the new state are in md->ff when
 * md->request asked for them. Fails on non-finite forces. */
tn_status tn_md_step(tn_md *md, tn_system *sys);

/* Degrees of freedom 3N - 3 (total momentum removed), at least 1. */
double tn_degrees_of_freedom(const tn_system *sys);
/* Kinetic temperature 2 E_kin / (dof k_B) [K], E_kin relative to the centre of mass. */
double tn_temperature(const tn_system *sys);

/* Maxwell-Boltzmann velocities at temperature T from counter-based streams keyed by node gid
 * (independent of thread count and node order); zero total momentum; rescaled to exactly T. */
void tn_velocities_init(tn_system *sys, double temperature, uint64_t seed);

/* The thermostat's temperature: with a drive, the prescribed velocity components are left out of the
 * kinetic energy and the degrees of freedom (a moving clip layer is not heat). */
double tn_md_temperature(const tn_md *md, const tn_system *sys);

/* tn_pressure_diagonal of the whole sample (md->domain: summed over the processes; collective). */
void tn_md_pressure_diagonal(const tn_md *md, const tn_system *sys, double p[3]);

/* With a domain (collective): migration, ghosts and the list anew now (forces move with their nodes). */
tn_status tn_md_redecompose(tn_md *md, tn_system *sys);

/* The kinetic temperature of every node (the drive's components included), of the whole sample with a
 * domain (collective); tn_temperature of a serial run. */
double tn_md_sample_temperature(const tn_md *md, const tn_system *sys);

/* Maxwell-Boltzmann velocities as tn_velocities_init, over the whole sample with a domain (collective: the
 * momentum removed and the rescaling to exactly T are the whole sample's); tn_velocities_init serially. */
void tn_md_velocities_init(const tn_md *md, tn_system *sys, double temperature, uint64_t seed);

/* The whole sample's total kinetic energy [eV] (collective with a domain). */
double tn_md_kinetic_energy(const tn_md *md, const tn_system *sys);

/* ---- Distributed runs: what an experiment needs of the processes (every call is collective with a
 * domain; without one each is the serial identity) ---- */

/* 1 on the process that writes the run's files and computes the analyses of gathered data (rank 0). */
int tn_md_writes(const tn_md *md);
/* An error on every process when any process had one (the one that failed keeps its message). */
tn_status tn_md_agree(const tn_md *md, tn_status status);
/* v[0..n) summed over the processes in rank order (at most 256 values), on every process. */
void tn_md_sum(const tn_md *md, double *v, int n);
/* Counts summed over the processes (exact), on every process. */
void tn_md_sum_longs(const tn_md *md, long *v, int n);
/* rank 0's bytes to every process. */
void tn_md_broadcast(const tn_md *md, void *data, size_t bytes);
/* The whole sample in its current state: sys itself without a domain; else gathered, complete on the
 * writing process and empty on the others (tn_domain_whole). */
tn_status tn_md_whole(const tn_md *md, const tn_system *sys, const tn_system **whole);
/* The whole sample's CLs: the number and the broken ones. */
void tn_md_crosslink_counts(const tn_md *md, const tn_system *sys, long *total, long *broken);
/* The index of local node i in the whole sample: i without a domain, its gid with one (a scattered sample
 * has gid == index). */
static inline long tn_md_whole_index(const tn_md *md, const tn_system *sys, int i) { return md->domain ? sys->gid[i] : i; }

/* A drive made on the writing process with node indices of the whole sample (tn_md_whole) becomes every
 * process's drive (copied to the others and bound by gid); without a domain nothing changes. */
tn_status tn_md_drive_share(tn_md *md, tn_md_drive *drive);
/* md->drive's prescribed velocity components on the nodes this process owns (tn_md_drive_apply of a
 * serial run). */
tn_status tn_md_drive_set_velocities(tn_md *md, tn_system *sys);

/* Diagonal of the pressure tensor P_aa = (sum m v_a^2 + W_aa) / V [eV/A^3], W from the last force call
 * (which must have computed the virial), V the box volume. */
void tn_pressure_diagonal(const tn_system *sys, const tn_forcefield *ff, double p[3]);

/* Removes the centre-of-mass velocity. */
void tn_remove_momentum(tn_system *sys);
#endif
