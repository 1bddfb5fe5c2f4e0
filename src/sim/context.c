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

/* The vdW term's tables and list: one radius per sample (the tables are for one tube pair). */
static tn_status setup_vdw(tn_sim *s)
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
    TN_TRY(tn_neigh_init(&s->neigh, tn_vdw_tpm_list_cutoff(s->tables, sys), s->config.neigh_skin,
                         TN_TPM_OWN_TUBE_EXCLUSION));
    s->have_neigh = 1;
    return TN_OK;
}

tn_status tn_sim_init(tn_sim *s, const tn_sim_config *config, tn_system *sys)
{
    memset(s, 0, sizeof *s);
    s->sys = *sys;
    memset(sys, 0, sizeof *sys);
    s->config = *config;
    s->config.ff.tpm_table = NULL;
    tn_forcefield_init(&s->ff);
    tn_status st = TN_OK;
    if (s->config.vdw && s->sys.n_types > 0) st = setup_vdw(s);
    if (st == TN_OK) st = tn_forcefield_standard(&s->ff, &s->config.ff);
    if (st == TN_OK && !(s->config.md.dt > 0.0)) s->config.md.dt = tn_md_recommended_dt(&s->sys);
    if (st == TN_OK) st = tn_md_init(&s->md, &s->config.md, &s->ff, s->have_neigh ? &s->neigh : NULL);
    if (st != TN_OK) tn_sim_destroy(s);
    return st;
}

void tn_sim_destroy(tn_sim *s)
{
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
