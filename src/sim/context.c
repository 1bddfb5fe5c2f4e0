#include "sim/context.h"
#include "core/error.h"
#include "core/util.h"
#include "ff/vdw_tpm.h"
#include "io/tpm_cache.h"
#include <math.h>
#include <string.h>

tn_sim_config tn_sim_default_config(void)
{
    tn_sim_config c;
    memset(&c, 0, sizeof c);
    c.ff = tn_ff_default_options();
    c.vdw = 1;
    c.table_cache_dir = NULL;
    c.neigh_skin = 2.0;
    c.md = tn_md_default_params();
    c.md.dt = 0.0;
    c.comm = tn_comm_self();
    return c;
}

tn_status tn_sim_tables(double radius, const char *cache_dir, tn_tpm_table *table, int *computed)
{
    tn_tpm_params p = tn_tpm_default_params(radius);
    int from_cache = 0;
    TN_TRY(tn_tpm_cache_load_or_build(&p, cache_dir, table, &from_cache, NULL, 0));
    if (computed) *computed = !from_cache;
    return TN_OK;
}

/* The vdW term's tables and list: one radius per sample (the tables are for one tube pair). list_cutoff > 0:
 * the list's cutoff (of the whole sample in a distributed run), else from the system. */
static tn_status setup_vdw(tn_sim *s, double list_cutoff)
{
    const tn_system *sys = &s->sys;
    const tn_tube_type *type = &sys->types[0];
    for (int t = 1; t < sys->n_types; t++)
        if (fabs(sys->types[t].radius - type->radius) > 1e-9)
            return tn_error(TN_ERR_INPUT, "the tubular potential needs one tube radius; the sample has (%d,%d) and (%d,%d)",
                            type->n1, type->n2, sys->types[t].n1, sys->types[t].n2);
    if (!(s->config.neigh_skin >= 0.0))
        return tn_error(TN_ERR_INPUT, "neighbour-list skin %g A must be >= 0", s->config.neigh_skin);
    if (s->config.shared_tables) { /* borrowed */
        s->tables = s->config.shared_tables;
        if (fabs(s->tables->params.radius - type->radius) > 1e-9)
            return tn_error(TN_ERR_INPUT, "the tubular-potential tables given are for R = %g A, the sample's tubes have R = %g A",
                            s->tables->params.radius, type->radius);
    } else {
        tn_tpm_params p = tn_tpm_default_params(type->radius);
        int from_cache = 0;
        double t0 = tn_wall_time();
        TN_TRY(tn_tpm_cache_load_or_build(&p, s->config.table_cache_dir, &s->table, &from_cache, s->table_path,
                                          sizeof s->table_path));
        s->have_table = 1;
        s->table_computed = !from_cache;
        s->table_seconds = tn_wall_time() - t0;
    }
    if (s->have_table) s->tables = &s->table;
    s->config.ff.tpm_table = s->tables;
    TN_TRY(tn_neigh_init(&s->neigh, list_cutoff > 0.0 ? list_cutoff : tn_vdw_tpm_list_cutoff(s->tables, sys),
                         s->config.neigh_skin, TN_TPM_OWN_TUBE_EXCLUSION));
    s->have_neigh = 1;
    return TN_OK;
}

/* A distributed context: rank 0 sets up the force field on the whole sample and sends what the others need
 * (list cutoff, longest rest length, time step), the sample is scattered, the other ranks then load their
 * tables for its tube type. */
static tn_status init_distributed(tn_sim *s, tn_system *sys)
{
    const tn_comm *comm = &s->config.comm;
    struct {
        int status, vdw;
        double cutoff, longest, dt;
        long nodes;
    } shared = {TN_OK, 0, 0.0, 0.0, 0.0, 0};
    if (comm->rank == 0) {
        s->sys = *sys;
        memset(sys, 0, sizeof *sys);
        tn_status st = TN_OK;
        if (s->config.vdw && s->sys.n_types > 0) {
            st = setup_vdw(s, 0.0);
            shared.vdw = st == TN_OK;
            if (st == TN_OK) shared.cutoff = s->neigh.cutoff;
        }
        for (int i = 0; i < s->sys.n_nodes; i++)
            if (s->sys.next[i] >= 0) shared.longest = fmax(shared.longest, s->sys.length0[i]);
        shared.dt = s->config.md.dt > 0.0 ? s->config.md.dt : tn_md_recommended_dt(&s->sys);
        shared.nodes = s->sys.n_nodes;
        shared.status = st;
        if (s->have_neigh) {
            tn_neigh_destroy(&s->neigh); /* built anew for the sub-domain below */
            s->have_neigh = 0;
        }
    } else {
        tn_system_destroy(sys);
    }
    tn_comm_broadcast(comm, &shared, sizeof shared, 0);
    if (shared.status != TN_OK)
        return comm->rank == 0 ? (tn_status)shared.status
                               : tn_error((tn_status)shared.status, "rank 0 could not set up the force field");
    s->total_nodes = shared.nodes;
    s->config.md.dt = shared.dt;
    const double range = (shared.vdw ? shared.cutoff : 0.0) + s->config.neigh_skin;
    TN_TRY(tn_domain_create(comm, range > 0.0 ? range : 1.0, shared.longest, &s->domain));
    tn_system whole = s->sys; /* rank 0's sample; the context keeps its sub-domain */
    memset(&s->sys, 0, sizeof s->sys);
    tn_status st = tn_domain_scatter(s->domain, comm->rank == 0 ? &whole : NULL, &s->sys);
    if (comm->rank == 0) tn_system_destroy(&whole);
    TN_TRY(st);
    if (shared.vdw) {
        st = setup_vdw(s, shared.cutoff);
        if (tn_comm_any(comm, st != TN_OK) && st == TN_OK) st = tn_error(TN_ERR_STATE, "another process could not load its tables");
        TN_TRY(st);
    }
    return TN_OK;
}

tn_status tn_sim_init(tn_sim *s, const tn_sim_config *config, tn_system *sys)
{
    memset(s, 0, sizeof *s);
    s->config = *config;
    s->config.ff.tpm_table = NULL;
    if (s->config.comm.size < 1) s->config.comm = tn_comm_self();
    tn_forcefield_init(&s->ff);
    tn_status st = TN_OK;
    if (s->config.comm.size > 1) {
        st = init_distributed(s, sys);
    } else {
        s->sys = *sys;
        memset(sys, 0, sizeof *sys);
        s->total_nodes = s->sys.n_nodes;
        if (s->config.vdw && s->sys.n_types > 0) st = setup_vdw(s, 0.0);
    }
    if (st == TN_OK) st = tn_forcefield_standard(&s->ff, &s->config.ff);
    if (st == TN_OK && !(s->config.md.dt > 0.0)) s->config.md.dt = tn_md_recommended_dt(&s->sys);
    if (st == TN_OK) st = tn_md_init(&s->md, &s->config.md, &s->ff, s->have_neigh ? &s->neigh : NULL);
    s->md.domain = s->domain;
    if (st != TN_OK) tn_sim_destroy(s);
    return st;
}

tn_status tn_sim_whole(tn_sim *s, const tn_system **whole)
{
    if (!s->domain) {
        *whole = &s->sys;
        return TN_OK;
    }
    return tn_domain_whole(s->domain, &s->sys, whole);
}

void tn_sim_destroy(tn_sim *s)
{
    tn_md_destroy(&s->md);
    tn_domain_destroy(s->domain);
    tn_forcefield_destroy(&s->ff);
    if (s->have_table) tn_tpm_table_free(&s->table);
    if (s->have_neigh) tn_neigh_destroy(&s->neigh);
    tn_system_destroy(&s->sys);
    memset(s, 0, sizeof *s);
}

tn_status tn_sim_bundle_vdw(int n1, int n2, const char *mode, const char *cache_dir, tn_vdw_density *v)
{
    int paper = mode ? strcmp(mode, "paper") == 0 : (n1 == 26 && n2 == 0);
    if (paper) {
        if (!(n1 == 26 && n2 == 0))
            return tn_error(TN_ERR_INPUT, "--vdw paper: the dissertation prints Eq. 2.25 constants for (26,0) only");
        *v = tn_vdw_density_26_0();
        return TN_OK;
    }
    tn_tube_type t;
    TN_TRY(tn_tube_type_init(&t, n1, n2));
    tn_tpm_table table;
    TN_TRY(tn_sim_tables(t.radius, cache_dir, &table, NULL));
    tn_status st = tn_vdw_density_fit(table.well_depth, table.h_eq - 2 * t.radius, table.zero_gap, table.stiffness, v);
    tn_tpm_table_free(&table);
    return st;
}
