/* tubenet bundle-pullout: the 1-D bundle model of the pullout test (Section 2.2.2). */
#include "io/tpm_cache.h"
#include "bundle/bundle_model.h"
#include "cli.h"
#include "options.h"
#include "core/error.h"
#include "ff/tpm_table.h"
#include "io/plot.h"
#include "model/tube_type.h"
#include <math.h>
#include <string.h>

static const char *bundle_usage =
    "usage: tubenet bundle-pullout [options]\n\n"
    "Solves the bundle model of the pullout test (Eqs. 2.23-2.33): axial displacements of the central\n"
    "and a surrounding tube on a grid, CLs distributed continuously (b = 0: Eqs. 2.42-2.44), the gap\n"
    "from the radial balance Eq. 2.24 at every step, vdW of Eq. 2.25. Writes S_p(dz) as CSV and PNG\n"
    "and reports E_p, S_p,max and dz_max as tubenet pullout does.\n\n";

typedef struct {
    int n1, n2, json, no_plot, constant_gap, vdw; /* vdw: 0 default, 1 paper, 2 tpm */
    double length, dZ, n0, n1d, tilt, velocity, distance, dt, sample_dz, fit_range, secant;
    const char *csv, *plot;
} bundle_args;

#define BP(member) offsetof(bundle_args, member)
static const cli_option bundle_table[] = {
    {.name = "chirality", .kind = CLI_CHIRALITY, .offset = BP(n1), .offset2 = BP(n2), .arg = "N,M", .help = "tube type (default 26,0)"},
    {.name = "length", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = BP(length), .arg = "L",
     .help = "bundle length L_T (default 59.6A)"},
    {.name = "dZ", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = BP(dZ), .arg = "L",
     .help = "grid spacing (default 1A)"},
    {.name = "n0", .kind = CLI_QUANTITY, .dim = TN_DIM_INV_LENGTH, .range = CLI_NONNEGATIVE, .offset = BP(n0), .arg = "N",
     .help = "total CL density centre-surround (default 0.49/A)"},
    {.name = "n1", .kind = CLI_QUANTITY, .dim = TN_DIM_INV_LENGTH, .range = CLI_NONNEGATIVE, .offset = BP(n1d), .arg = "N",
     .help = "total CL density surround-surround (default 0.8/A)"},
    {.name = "tilt", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_NONNEGATIVE, .offset = BP(tilt), .arg = "L",
     .help = "tilted CLs, Eqs. 2.40-2.41: half at Z2 = Z1 + b, half at Z1 - b (default 0)"},
    {.name = "velocity", .kind = CLI_QUANTITY, .dim = TN_DIM_VELOCITY, .range = CLI_POSITIVE, .offset = BP(velocity),
     .arg = "V", .help = "V_p (default 1m/s = 0.01 A/ps)"},
    {.name = "distance", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = BP(distance),
     .arg = "L", .help = "pull up to dz (default 8A; stops earlier once every CL of the central tube broke)"},
    {.name = "dt", .kind = CLI_QUANTITY, .dim = TN_DIM_TIME, .range = CLI_POSITIVE, .offset = BP(dt), .arg = "T",
     .help = "time step (default 0.8 dZ / c, c = sqrt(K_str / rho))"},
    {.name = "constant-gap", .kind = CLI_FLAG, .offset = BP(constant_gap),
     .help = "delta_h = delta_h0 throughout (thin curves of Figure 2.7)"},
    {.name = "vdw", .kind = CLI_CHOICE, .choices = "default|paper|tpm", .offset = BP(vdw), .arg = "MODE",
     .help = "paper: eps 0.123 eV/A, delta_h0 3.15 A, m 3.94, n 9.4 as printed for (26,0) (default\n"
             "for (26,0)); tpm: eps, delta_h0, delta_h* and K_vdW of this project's tubular\n"
             "potential with m, n fitted to them (default for other tubes)"},
    {.name = "sample-dz", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = BP(sample_dz),
     .arg = "L", .help = "curve spacing (default 0.01A)"},
    {.name = "fit-range", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = BP(fit_range),
     .arg = "L", .help = "slope at 0 of a quadratic fit over [0, L] (default 0.2A)"},
    {.name = "secant", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = BP(secant), .arg = "L",
     .help = "E_p as the secant over [0, L] (default 0.1A)"},
    {.name = "csv", .kind = CLI_TEXT, .offset = BP(csv), .arg = "FILE",
     .help = "the curve (default bundle_pullout.csv, columns as tubenet pullout)"},
    {.name = "plot", .kind = CLI_TEXT, .offset = BP(plot), .arg = "FILE", .help = "PNG (default: CSV name with .png)"},
    {.name = "no-plot", .kind = CLI_FLAG, .offset = BP(no_plot), .help = "no PNG"},
    {.name = "json", .kind = CLI_FLAG, .offset = BP(json),
     .help = "E_p_GPa, E_p_at_zero_GPa, S_p_max_GPa, dz_max_A, initial_gap_A, vdw_m, vdw_n,\n"
             "nodes, tilt_A, dt_fs, steps, wall_s, csv"},
    {0}};
#undef BP

/* The option tables of the command (recipe keys are checked against them). */
const cli_option *const cmd_bundle_pullout_options[] = {bundle_table, cli_cl_group, NULL};

static const char *const vdw_modes[] = {NULL, "paper", "tpm"};

static void report(const bundle_args *a, const tn_bundle_model_params *p, const tn_bundle_model_info *info,
                   const tn_pullout_summary *sum, const char *png)
{
    if (a->json) {
        cli_json j;
        cli_json_begin(&j);
        cli_json_pullout_summary(&j, sum);
        cli_json_number(&j, "initial_gap_A", info->initial_gap);
        cli_json_number(&j, "vdw_m", p->vdw.m);
        cli_json_number(&j, "vdw_n", p->vdw.n);
        cli_json_integer(&j, "nodes", info->nodes);
        cli_json_number(&j, "tilt_A", info->tilt); /* the tilt on the grid (Eqs. 2.40-2.41), 0 without */
        cli_json_number(&j, "dt_fs", info->dt * 1e3);
        cli_json_integer(&j, "steps", info->steps);
        cli_json_number(&j, "wall_s", info->wall_s);
        cli_json_string(&j, "csv", a->csv);
        if (png[0]) cli_json_string(&j, "png", png);
        cli_json_end(&j);
        return;
    }
    cli_print_pullout_stiffness(sum, a->secant, a->fit_range);
    printf("S_p,max = %.4g GPa at dz_max = %.4f A\n", sum->max_stress, sum->dz_at_max);
    printf("gap at rest %.4f A (delta_h0 %.4f A); vdW m = %.4g, n = %.4g; %d nodes, dt %.3g fs, %ld steps, %.3f s; "
           "wrote %s%s%s\n",
           info->initial_gap, p->vdw.gap0, p->vdw.m, p->vdw.n, info->nodes, info->dt * 1e3, info->steps, info->wall_s,
           a->csv, png[0] ? " and " : "", png);
}

int cmd_bundle_pullout(int argc, char **argv)
{
    bundle_args a = {.n1 = 26, .length = 59.6, .dZ = 1.0, .n0 = 0.49, .n1d = 0.8, .velocity = 0.01, .distance = 8.0,
                     .sample_dz = 0.01, .fit_range = 0.2, .secant = 0.1, .csv = "bundle_pullout.csv"};
    cli_cl_options cl_opts;
    cli_cl_options_default(&cl_opts, "PH_2");
    const cli_group groups[] = {{bundle_table, &a}, {cli_cl_group, &cl_opts}, {0}};
    cli_parsed parsed;
    int rc = cli_parse("bundle-pullout", bundle_usage, groups, argc, argv, &parsed);
    if (rc) return rc;
    if (parsed.n_positional) return cli_usage_error("bundle-pullout", "unexpected argument '%s'", parsed.positional[0]);
    tn_bundle_model_params p;
    char cl_name[32];
    if (tn_bundle_model_default(a.n1, a.n2, &p) != TN_OK || cli_cl_params(&cl_opts, &p.cl, cl_name, sizeof cl_name) != TN_OK ||
        tn_sim_bundle_vdw(a.n1, a.n2, vdw_modes[a.vdw], cli_cache_dir(), &p.vdw) != TN_OK)
        return cli_fail("bundle-pullout");
    p.length = a.length, p.dZ = a.dZ, p.n0 = a.n0, p.n1 = a.n1d, p.tilt = a.tilt, p.velocity = a.velocity;
    p.distance = a.distance, p.dt = a.dt, p.constant_gap = a.constant_gap, p.sample_dz = a.sample_dz;
    tn_pullout_curve curve;
    tn_bundle_model_info info;
    if (tn_bundle_model_run(&p, &curve, &info) != TN_OK) return cli_fail("bundle-pullout");
    tn_pullout_summary sum;
    tn_status st = tn_pullout_analyze(&curve, p.vdw.gap0, a.fit_range, a.secant, &sum);
    tn_atomic_file out;
    FILE *f = st == TN_OK ? cli_output_open(&out, a.csv) : NULL;
    if (st == TN_OK && !f) st = TN_ERR_IO;
    if (f) {
        tn_pullout_csv(f, &curve);
        st = tn_atomic_commit(&out);
    }
    char png[1024] = "";
    if (st == TN_OK && !a.no_plot) {
        cli_png_path(a.plot, a.csv, png, sizeof png);
        char title[256];
        snprintf(title, sizeof title, "Bundle model, (%d,%d), L_T = %.4g A, n0 = %.3g/A, n1 = %.3g/A, %s", a.n1, a.n2,
                 a.length, a.n0, a.n1d, cl_name);
        tn_plot_series s[2] = {{1, 2, "S_p (GPa)", 0, 0, NULL}, {1, 5, "gap (A)", 1, 0, NULL}};
        if (tn_plot_csv_png(png, a.csv, title, "pullout displacement dz (A)", "pullout stress S_p (GPa)",
                            "mean gap delta_h (A)", s, 2) != TN_OK) {
            fprintf(stderr, "tubenet bundle-pullout: warning: no plot: %s\n", tn_last_error());
            png[0] = 0;
        }
    }
    if (st == TN_OK) report(&a, &p, &info, &sum, png);
    tn_pullout_curve_destroy(&curve);
    return st == TN_OK ? 0 : cli_fail("bundle-pullout");
}
