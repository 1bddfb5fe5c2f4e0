/* Test configurations shared by the test programs. */
#ifndef TN_TEST_SYSTEMS_H
#define TN_TEST_SYSTEMS_H
#include "core/constants.h"
#include "core/rng.h"
#include "ff/standard.h"
#include "ff/vdw_tpm.h"
#include "md/md.h"
#include "model/system.h"
#include "model/tube_type.h"
#include "neigh/neigh.h"
#include "tn_test.h"
#include <math.h>
#include <stdlib.h>

/* n_tubes random-walk chains of n_nodes nodes (rest length l0, chirality (n1,n2)) with turning angles
 * up to max_turn [rad] and length errors up to +-strain_max, starting at random points of the box.
 * Deterministic for a seed. */
static inline void make_random_chains(tn_system *sys, const tn_box *box, int n_tubes, int n_nodes, double l0,
                                      int n1, int n2, double max_turn, double strain_max, unsigned long seed)
{
    tn_system_init(sys, box);
    int type;
    REQUIRE_OK(tn_system_add_type(sys, n1, n2, &type));
    double (*pos)[3] = malloc((size_t)n_nodes * sizeof *pos);
    double *rest = malloc((size_t)n_nodes * sizeof *rest);
    for (int t = 0; t < n_tubes; t++) {
        double u[4];
        tn_rng_uniform4(seed, TN_RNG_BUILD, (uint64_t)t, 0, u);
        for (int a = 0; a < 3; a++) pos[0][a] = box->lo[a] + u[a] * box->length[a];
        double dir[3] = {1, 0, 0};
        tn_rng_uniform4(seed, TN_RNG_BUILD, (uint64_t)t, 1, u);
        double ct = 2 * u[0] - 1, st = sqrt(1 - ct * ct), ph = 2 * TN_PI * u[1];
        dir[0] = st * cos(ph);
        dir[1] = st * sin(ph);
        dir[2] = ct;
        for (int j = 1; j < n_nodes; j++) {
            tn_rng_uniform4(seed, TN_RNG_BUILD, (uint64_t)t, (uint64_t)j + 2, u);
            /* rotate dir by a random angle <= max_turn about a random perpendicular axis */
            double turn = max_turn * u[0], phi = 2 * TN_PI * u[1];
            double e1[3], e2[3], ref[3] = {fabs(dir[0]) < 0.9 ? 1.0 : 0.0, fabs(dir[0]) < 0.9 ? 0.0 : 1.0, 0};
            e1[0] = dir[1] * ref[2] - dir[2] * ref[1];
            e1[1] = dir[2] * ref[0] - dir[0] * ref[2];
            e1[2] = dir[0] * ref[1] - dir[1] * ref[0];
            double n = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
            for (int a = 0; a < 3; a++) e1[a] /= n;
            e2[0] = dir[1] * e1[2] - dir[2] * e1[1];
            e2[1] = dir[2] * e1[0] - dir[0] * e1[2];
            e2[2] = dir[0] * e1[1] - dir[1] * e1[0];
            for (int a = 0; a < 3; a++)
                dir[a] = cos(turn) * dir[a] + sin(turn) * (cos(phi) * e1[a] + sin(phi) * e2[a]);
            double len = l0 * (1.0 + strain_max * (2 * u[2] - 1));
            for (int a = 0; a < 3; a++) pos[j][a] = pos[j - 1][a] + len * dir[a];
            rest[j - 1] = l0;
        }
        REQUIRE_OK(tn_system_add_tube(sys, type, n_nodes, (const double(*)[3])pos, NULL, NULL, rest));
    }
    free(pos);
    free(rest);
}

/* (10,10) tubular-potential tables: the production grid, or a coarse 300 x 300 one (fast) for tests
 * of bookkeeping, continuity and forces. */
static inline void load_table_10_10(tn_tpm_table *table, int production)
{
    tn_tube_type tt;
    REQUIRE_OK(tn_tube_type_init(&tt, 10, 10));
    tn_tpm_params p = tn_tpm_default_params(tt.radius);
    if (!production) p.n_h = p.n_x = 300;
    REQUIRE_OK(tn_tpm_table_build(&p, table));
}

/* The standard force field with the tubular term of `table` (segment-chain or segment-segment), its
 * neighbour list and a velocity-Verlet integrator (NVE) with time step dt [ps]. */
typedef struct {
    tn_forcefield ff;
    tn_neigh nl;
    tn_md md;
} test_md;

static inline void test_md_init(test_md *r, const tn_system *sys, const tn_tpm_table *table, int segment_segment,
                                double dt)
{
    tn_ff_options opt = tn_ff_default_options();
    opt.tpm_table = table;
    opt.vdw_segment_segment = segment_segment;
    REQUIRE_OK(tn_forcefield_standard(&r->ff, &opt));
    REQUIRE_OK(tn_neigh_init(&r->nl, tn_vdw_tpm_list_cutoff(table, sys), 2.0, TN_TPM_OWN_TUBE_EXCLUSION));
    tn_md_params mp = tn_md_default_params();
    mp.dt = dt;
    REQUIRE_OK(tn_md_init(&r->md, &mp, &r->ff, &r->nl));
}

static inline void test_md_destroy(test_md *r)
{
    tn_md_destroy(&r->md);
    tn_neigh_destroy(&r->nl);
    tn_forcefield_destroy(&r->ff);
}

static inline tn_box make_box(double edge, int px, int py, int pz)
{
    double lo[3] = {0, 0, 0}, hi[3] = {edge, edge, edge};
    int periodic[3] = {px, py, pz};
    tn_box box;
    tn_box_set(&box, lo, hi, periodic);
    return box;
}
#endif
