/* The simulation context: one system with everything that acts on it, built once from a plain config.
 * It owns the system, the force field (the tubular-potential tables with their derived constants, taken
 * from the table cache; the CL parameters travel with the system), the segment neighbour list (cutoff
 * and skin derived here, in one place) and the integrator. Commands, recipes and experiments set one
 * up, run it (sim/run.h) and read the results from it.
 *
 * Distributed runs: with config.comm of several processes the context is this process's sub-domain of
 * the sample (parallel/domain.h): sys holds its owned nodes and their ghosts, the integrator exchanges
 * ghosts at each force call and every sum (energies, virial, temperature, pressure) is the whole
 * sample's. tn_sim_whole gives the whole sample (on rank 0) for output. */
#ifndef TN_SIM_CONTEXT_H
#define TN_SIM_CONTEXT_H
#include "ff/standard.h"
#include "ff/tpm_table.h"
#include "md/md.h"
#include "neigh/neigh.h"
#include "parallel/domain.h"

typedef struct {
    tn_ff_options ff;             /* stretching, bending (buckling), vdW assembly, pistons */
    int vdw;                      /* 1: the tubular vdW term (0: bonded terms and CLs only) */
    const char *table_cache_dir;  /* tubular-potential table cache (io/tpm_cache.h); NULL: not cached */
    const tn_tpm_table *shared_tables; /* tables already loaded and shared by several contexts (recipe stages),
                                   * borrowed: they must outlive the context; NULL: loaded from the cache */
    double neigh_skin;            /* Verlet skin of the segment list [A] */
    tn_md_params md;              /* dt <= 0: tn_md_recommended_dt of the system */
    tn_comm comm;                 /* the processes of the run (tn_comm_self(): one); with several the dynamics
                                   * is distributed by spatial decomposition (parallel/domain.h) */
} tn_sim_config;

/* The standard force field with vdW, skin 2 A, NVE with the recommended time step; no table cache. */
tn_sim_config tn_sim_default_config(void);

typedef struct {
    tn_system sys;
    tn_sim_config config;
    tn_forcefield ff;
    const tn_tpm_table *tables;   /* of the vdW term: &table, or the config's shared tables; NULL without vdW */
    tn_tpm_table table;
    int have_table;               /* table is the context's own */
    tn_neigh neigh;
    int have_neigh;
    tn_md md;
    /* where the tables came from: computed (in table_seconds, written to table_path when cached) or read */
    int table_computed;
    double table_seconds;
    char table_path[1024];
    tn_domain *domain;            /* of a distributed run (NULL: one process) */
    long total_nodes;             /* nodes of the whole sample */
} tn_sim;

/* Takes over *sys (left empty: destroy it or not, either is safe) and builds the force field, the
 * neighbour list and the integrator for it. On failure nothing is held (the system is destroyed).
 * Distributed (config->comm of several processes; collective): sys is the whole sample on rank 0 and
 * ignored (destroyed) elsewhere; each process's context then holds its sub-domain. */
tn_status tn_sim_init(tn_sim *sim, const tn_sim_config *config, tn_system *sys);
void tn_sim_destroy(tn_sim *sim);

/* The whole sample in its current state: &sim->sys in a serial run; in a distributed run gathered
 * (collective, tn_domain_whole): complete on rank 0, empty elsewhere. */
tn_status tn_sim_whole(tn_sim *sim, const tn_system **whole);

/* The tubular-potential tables for tubes of this radius [A], from the cache (computed and cached on
 * first use); *computed (may be NULL): 1 when they were computed now. */
tn_status tn_sim_tables(double radius, const char *cache_dir, tn_tpm_table *table, int *computed);

/* The vdW density of the bundle model (Eq. 2.25) for (n1, n2): the constants printed for (26,0)
 * (mode "paper"), or fitted to this project's tubular potential (mode "tpm": its well depth, gap,
 * zero-energy gap and stiffness; tables from the cache). mode NULL: paper for (26,0), tpm otherwise. */
#include "bundle/bundle_model.h"
tn_status tn_sim_bundle_vdw(int n1, int n2, const char *mode, const char *cache_dir, tn_vdw_density *v);
#endif
