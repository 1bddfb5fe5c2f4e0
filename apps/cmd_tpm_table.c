/* tubenet tpm-table: tubular-potential tables for a chirality and their characteristic numbers. */
#include "io/tpm_cache.h"
#include "cli.h"
#include "options.h"
#include "core/error.h"
#include "core/util.h"
#include "ff/tpm_table.h"
#include "io/atomic_file.h"
#include <string.h>

static const char *tpm_table_usage =
    "usage: tubenet tpm-table --chirality N,M [options]\n\n"
    "Computes (or loads from the cache) the parallel densities u_inf(h) and u_s(h, x) of the tubular\n"
    "potential for one chirality (surface quadrature of the carbon LJ potential with smooth cutoff,\n"
    "Eqs. 2.12-2.14) and prints the equilibrium gap, well depth, zero-energy gap and stiffness.\n\n";

typedef struct {
    int n1, n2, json;
    const char *cache_dir, *csv;
} tpm_args;

static const cli_option tpm_table[] = {
    {.name = "chirality", .kind = CLI_CHIRALITY, .offset = offsetof(tpm_args, n1), .offset2 = offsetof(tpm_args, n2), .arg = "N,M", .help = "(required)"},
    {.name = "cache-dir", .kind = CLI_TEXT, .offset = offsetof(tpm_args, cache_dir), .arg = "DIR",
     .help = "table cache (default $TUBENET_CACHE_DIR or ~/.cache/tubenet)"},
    {.name = "csv", .kind = CLI_TEXT, .offset = offsetof(tpm_args, csv), .arg = "FILE",
     .help = "write u_inf against the gap: gap_A,h_A,u_inf_eV_per_A,du_dh_eV_per_A2"},
    {.name = "json", .kind = CLI_FLAG, .offset = offsetof(tpm_args, json),
     .help = "well_depth_eV_per_A, equilibrium_gap_A, zero_energy_gap_A, stiffness_eV_per_A3,\n"
             "radius_A, table_file, from_cache, seconds"},
    {0}};

/* The option tables of the command (recipe keys are checked against them). */
const cli_option *const cmd_tpm_table_options[] = {tpm_table, NULL};

int cmd_tpm_table(int argc, char **argv)
{
    tpm_args ta = {0};
    const cli_group groups[] = {{tpm_table, &ta}, {0}};
    cli_parsed parsed;
    int rc = cli_parse("tpm-table", tpm_table_usage, groups, argc, argv, &parsed);
    if (rc) return rc;
    if (parsed.n_positional) return cli_usage_error("tpm-table", "unexpected argument '%s'", parsed.positional[0]);
    const int n1 = ta.n1, n2 = ta.n2, have_chirality = cli_given(&parsed, "chirality"), json = ta.json;
    const char *cache_dir = ta.cache_dir, *csv = ta.csv;
    if (!have_chirality) return cli_usage_error("tpm-table", "missing --chirality N,M");
    tn_tube_type type;
    if (tn_tube_type_init(&type, n1, n2) != TN_OK) return cli_fail("tpm-table");
    tn_tpm_params p = tn_tpm_default_params(type.radius);
    tn_tpm_table t;
    int from_cache;
    char path[1024];
    double t0 = tn_wall_time();
    if (tn_tpm_cache_load_or_build(&p, cache_dir ? cache_dir : cli_cache_dir(), &t, &from_cache, path, sizeof path) != TN_OK)
        return cli_fail("tpm-table");
    double seconds = tn_wall_time() - t0;
    tn_status st = TN_OK;
    if (csv) {
        tn_atomic_file f;
        st = tn_atomic_open(&f, csv);
        if (st == TN_OK) {
            fprintf(f.file, "gap_A,h_A,u_inf_eV_per_A,du_dh_eV_per_A2\n");
            for (double gap = 2.4; gap <= p.r_cut + 1e-9; gap += 0.01) {
                double h = 2 * p.radius + gap, du;
                double u = tn_tpm_u_inf(&t, h, &du);
                fprintf(f.file, "%.4f,%.6f,%.10g,%.10g\n", gap, h, u, du);
            }
            st = tn_atomic_commit(&f);
        }
    }
    if (st == TN_OK) {
        double gap = t.h_eq - 2 * p.radius;
        if (json) {
            cli_json j;
            cli_json_begin(&j);
            cli_json_integer(&j, "n1", n1);
            cli_json_integer(&j, "n2", n2);
            cli_json_number(&j, "radius_A", p.radius);
            cli_json_number(&j, "well_depth_eV_per_A", t.well_depth);
            cli_json_number(&j, "equilibrium_gap_A", gap);
            cli_json_number(&j, "zero_energy_gap_A", t.zero_gap);
            cli_json_number(&j, "stiffness_eV_per_A3", t.stiffness);
            cli_json_string(&j, "table_file", path);
            cli_json_integer(&j, "from_cache", from_cache);
            cli_json_number(&j, "seconds", seconds);
            cli_json_end(&j);
        } else {
            printf("(%d,%d) CNT, R_T = %.5f A, %d x %d table, %d angles per circle\n", n1, n2, p.radius, p.n_h + 1,
                   p.n_x + 1, p.n_angles);
            printf("equilibrium gap     %.4f A   (axis distance %.4f A)\n", gap, t.h_eq);
            printf("well depth          %.6f eV/A\n", t.well_depth);
            printf("zero-energy gap     %.4f A\n", t.zero_gap);
            printf("stiffness K_vdW     %.4f eV/A^3\n", t.stiffness);
            printf("tables              %s (%s, %.2f s)\n", path[0] ? path : "(not cached)",
                   from_cache ? "read from cache" : "computed", seconds);
            if (csv) printf("u_inf curve         %s\n", csv);
        }
    }
    tn_tpm_table_free(&t);
    return st == TN_OK ? 0 : cli_fail("tpm-table");
}
