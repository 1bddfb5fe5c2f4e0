/* tubenet bundle-pullout: the 1-D bundle model of the pullout test (Section 2.2.2). */
#include "io/tpm_cache.h"
#include "bundle/bundle_model.h"
#include "cli.h"
#include "core/error.h"
#include "ff/tpm_table.h"
#include "io/plot.h"
#include "model/tube_type.h"
#include <math.h>
#include <string.h>

static const char *bundle_help =
    "usage: tubenet bundle-pullout [options]\n\n"
    "Solves the bundle model of the pullout test (Eqs. 2.23-2.33): axial displacements of the central\n"
    "and a surrounding tube on a grid, CLs distributed continuously (b = 0: Eqs. 2.42-2.44), the gap\n"
    "from the radial balance Eq. 2.24 at every step, vdW of Eq. 2.25. Writes S_p(dz) as CSV and PNG\n"
    "and reports E_p, S_p,max and dz_max as tubenet pullout does.\n\n"
    "  --chirality N,M   tube type (default 26,0)\n"
    "  --length L        bundle length L_T (default 59.6A)\n"
    "  --dZ L            grid spacing (default 1A)\n"
    "  --n0 N --n1 N     total CL densities centre-surround and surround-surround (default 0.49/A, 0.8/A)\n"
    "  --tilt L          tilted CLs, Eqs. 2.40-2.41: half at Z2 = Z1 + b, half at Z1 - b (default 0)\n"
    "  --velocity V      V_p (default 1m/s = 0.01 A/ps)\n"
    "  --distance L      pull up to dz (default 8A; stops earlier once every CL of the central tube broke)\n"
    "  --dt T            time step (default 0.8 dZ / c, c = sqrt(K_str / rho))\n"
    "  --constant-gap    delta_h = delta_h0 throughout (thin curves of Figure 2.7)\n"
    "  --vdw MODE        paper: eps 0.123 eV/A, delta_h0 3.15 A, m 3.94, n 9.4 as printed for (26,0) (default\n"
    "                    for (26,0)); tpm: eps, delta_h0, delta_h* and K_vdW of this project's tubular\n"
    "                    potential with m, n fitted to them (default for other tubes)\n"
    "  --sample-dz L     curve spacing (default 0.01A)   --fit-range L (0.2A)   --secant L (0.1A)\n"
    "  --csv FILE        the curve (default bundle_pullout.csv, columns as tubenet pullout)\n"
    "  --plot FILE       PNG (default: CSV name with .png); --no-plot: none\n"
    "  --json            E_p_GPa, E_p_at_zero_GPa, S_p_max_GPa, dz_max_A, initial_gap_A, vdw_m, vdw_n,\n"
    "                    nodes, dt_fs, steps, wall_s, csv\n";

/* The vdW density of Eq. 2.25 for a tube type: printed constants for (26,0) or fitted to the TPM. */
tn_status cli_bundle_vdw(int n1, int n2, const char *mode, tn_vdw_density *v)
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
    tn_tpm_params tp = tn_tpm_default_params(t.radius);
    tn_tpm_table table;
    TN_TRY(tn_tpm_cache_load_or_build(&tp, cli_cache_dir(), &table, NULL, NULL, 0));
    tn_status st = tn_vdw_density_fit(table.well_depth, table.h_eq - 2 * t.radius, table.zero_gap, table.stiffness, v);
    tn_tpm_table_free(&table);
    return st;
}

int cmd_bundle_pullout(int argc, char **argv)
{
    static const char *const flags[] = {"json", "help", "no-plot", "constant-gap", NULL};
    static const char *const valued[] = {CLI_CL_VALUED, "chirality", "length", "dZ", "n0", "n1", "tilt", "velocity",
                                         "distance", "dt", "vdw", "sample-dz", "fit-range", "secant", "csv", "plot", NULL};
    cli_cl_options cl_opts;
    cli_cl_options_default(&cl_opts, "PH_2");
    int n1 = 26, n2 = 0, json = 0, no_plot = 0, constant_gap = 0;
    double length = 59.6, dZ = 1.0, n0 = 0.49, n1d = 0.8, tilt = 0, velocity = 0.01, distance = 8.0, dt = 0;
    double sample_dz = 0.01, fit_range = 0.2, secant = 0.1;
    const char *vdw_mode = NULL, *csv = "bundle_pullout.csv", *plot = NULL;
    cli_args args;
    cli_args_init(&args, argc, argv, flags, valued);
    const char *name, *value;
    int got;
    while ((got = cli_args_next(&args, &name, &value)) > 0) {
        tn_status st = TN_OK;
        if (!name) return cli_usage_error("bundle-pullout", "unexpected argument '%s'", value);
        if (strcmp(name, "help") == 0) {
            printf("%s%s", bundle_help, cli_cl_options_help);
            return 0;
        } else if (strcmp(name, "json") == 0) json = 1;
        else if (strcmp(name, "no-plot") == 0) no_plot = 1;
        else if (strcmp(name, "constant-gap") == 0) constant_gap = 1;
        else if (cli_cl_option(&cl_opts, name, value, &st)) {
        } else if (strcmp(name, "chirality") == 0) st = tn_parse_chirality(value, &n1, &n2);
        else if (strcmp(name, "length") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &length);
        else if (strcmp(name, "dZ") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &dZ);
        else if (strcmp(name, "n0") == 0) st = cli_quantity(name, value, TN_DIM_INV_LENGTH, &n0);
        else if (strcmp(name, "n1") == 0) st = cli_quantity(name, value, TN_DIM_INV_LENGTH, &n1d);
        else if (strcmp(name, "tilt") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &tilt);
        else if (strcmp(name, "velocity") == 0) st = cli_quantity(name, value, TN_DIM_VELOCITY, &velocity);
        else if (strcmp(name, "distance") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &distance);
        else if (strcmp(name, "dt") == 0) st = cli_quantity(name, value, TN_DIM_TIME, &dt);
        else if (strcmp(name, "vdw") == 0) {
            if (strcmp(value, "paper") != 0 && strcmp(value, "tpm") != 0)
                return cli_usage_error("bundle-pullout", "--vdw '%s' must be paper or tpm", value);
            vdw_mode = value;
        } else if (strcmp(name, "sample-dz") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &sample_dz);
        else if (strcmp(name, "fit-range") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &fit_range);
        else if (strcmp(name, "secant") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &secant);
        else if (strcmp(name, "csv") == 0) csv = value;
        else if (strcmp(name, "plot") == 0) plot = value;
        else return cli_usage_error("bundle-pullout", "unknown option --%s", name);
        if (st != TN_OK) return cli_fail("bundle-pullout");
    }
    if (got < 0) return cli_fail("bundle-pullout");
    tn_bundle_model_params p;
    char cl_name[32];
    if (tn_bundle_model_default(n1, n2, &p) != TN_OK || cli_cl_params(&cl_opts, &p.cl, cl_name, sizeof cl_name) != TN_OK ||
        cli_bundle_vdw(n1, n2, vdw_mode, &p.vdw) != TN_OK)
        return cli_fail("bundle-pullout");
    p.length = length, p.dZ = dZ, p.n0 = n0, p.n1 = n1d, p.tilt = tilt, p.velocity = velocity, p.distance = distance;
    p.dt = dt, p.constant_gap = constant_gap, p.sample_dz = sample_dz;
    tn_pullout_curve curve;
    tn_bundle_model_info info;
    if (tn_bundle_model_run(&p, &curve, &info) != TN_OK) return cli_fail("bundle-pullout");
    tn_pullout_summary sum;
    tn_status st = tn_pullout_analyze(&curve, p.vdw.gap0, fit_range, secant, &sum);
    tn_atomic_file out;
    FILE *f = st == TN_OK ? cli_output_open(&out, csv) : NULL;
    if (st == TN_OK && !f) st = TN_ERR_IO;
    if (f) {
        tn_pullout_csv(f, &curve);
        st = tn_atomic_commit(&out);
    }
    char png[1024] = "";
    if (st == TN_OK && !no_plot) {
        cli_png_path(plot, csv, png, sizeof png);
        char title[256];
        snprintf(title, sizeof title, "Bundle model, (%d,%d), L_T = %.4g A, n0 = %.3g/A, n1 = %.3g/A, %s", n1, n2, length,
                 n0, n1d, cl_name);
        tn_plot_series s[2] = {{1, 2, "S_p (GPa)", 0, 0, NULL}, {1, 5, "gap (A)", 1, 0, NULL}};
        if (tn_plot_csv_png(png, csv, title, "pullout displacement dz (A)", "pullout stress S_p (GPa)",
                            "mean gap delta_h (A)", s, 2) != TN_OK) {
            fprintf(stderr, "tubenet bundle-pullout: warning: no plot: %s\n", tn_last_error());
            png[0] = 0;
        }
    }
    if (st == TN_OK && json) {
        cli_json j;
        cli_json_begin(&j);
        cli_json_pullout_summary(&j, &sum);
        cli_json_number(&j, "initial_gap_A", info.initial_gap);
        cli_json_number(&j, "vdw_m", p.vdw.m);
        cli_json_number(&j, "vdw_n", p.vdw.n);
        cli_json_integer(&j, "nodes", info.nodes);
        cli_json_number(&j, "tilt_A", info.tilt); /* the tilt on the grid (Eqs. 2.40-2.41), 0 without */
        cli_json_number(&j, "dt_fs", info.dt * 1e3);
        cli_json_integer(&j, "steps", info.steps);
        cli_json_number(&j, "wall_s", info.wall_s);
        cli_json_string(&j, "csv", csv);
        if (png[0]) cli_json_string(&j, "png", png);
        cli_json_end(&j);
    } else if (st == TN_OK) {
        cli_print_pullout_stiffness(&sum, secant, fit_range);
        printf("S_p,max = %.4g GPa at dz_max = %.4f A\n", sum.max_stress, sum.dz_at_max);
        printf("gap at rest %.4f A (delta_h0 %.4f A); vdW m = %.4g, n = %.4g; %d nodes, dt %.3g fs, %ld steps, %.3f s; "
               "wrote %s%s%s\n",
               info.initial_gap, p.vdw.gap0, p.vdw.m, p.vdw.n, info.nodes, info.dt * 1e3, info.steps, info.wall_s, csv,
               png[0] ? " and " : "", png);
    }
    tn_pullout_curve_destroy(&curve);
    return st == TN_OK ? 0 : cli_fail("bundle-pullout");
}
