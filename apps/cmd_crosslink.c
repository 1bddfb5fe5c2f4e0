/* tubenet crosslink SAMPLE: insert cross-links by acceptance-rejection (Section 3.2.1). */
#include "sample/crosslink_insert.h"
#include "ff/crosslink.h"
#include "cli.h"
#include "core/error.h"
#include "ff/crosslink_bond.h"
#include "io/sample.h"
#include <math.h>
#include <string.h>

static const char *crosslink_help =
    "usage: tubenet crosslink SAMPLE --out FILE [options]\n\n"
    "Adds cross-links at random points of random segments, each to a segment of another tube whose CL\n"
    "length (of the preset's bond model) is within the tolerance of the equilibrium gap, until the\n"
    "linear density n_CL (CL ends per tube length) is reached (Sections 3.2.1-3.2.2).\n\n"
    "  (default preset PL_2; see the CL parameter options below)\n"
    "  --density N        n_CL, e.g. 0.5/nm (required)\n"
    "  --gap L            equilibrium gap (default: the tubular potential's, e.g. 3.15 A for (26,0))\n"
    "  --tolerance L      accepted |r - gap| (default 0.5 A)\n"
    "  --seed S           (default 1)\n"
    "  --out FILE         the cross-linked sample\n"
    "  --json             target, inserted, attempts, reached, n_CL_per_nm, n_V_per_nm3, f_CL, gap_A, and the\n"
    "                     network the CLs make of the tubes: cl_tube_pairs, cl_partners_per_tube, cl_max_per_pair,\n"
    "                     cl_linked_fraction, cl_largest_cluster_fraction, cl_spanning_fraction_x/y/z (a warning\n"
    "                     when no CL-joined cluster spans a periodic axis); cl_excess_energy_eV: the mean CL\n"
    "                     energy above the bonded state -eps0 (inserted at the vdW gap, not at r0)\n";

int cmd_crosslink(int argc, char **argv)
{
    static const char *const flags[] = {"json", "help", "file-masses", NULL};
    static const char *const valued[] = {CLI_CL_VALUED, "density", "gap", "tolerance", "seed",
                                         "out", CLI_SAMPLE_VALUED, NULL};
    cli_sample_options sample_opts;
    cli_sample_options_default(&sample_opts);
    const char *sample = NULL, *out = NULL;
    double density = -1, gap = -1, tolerance = 0.5;
    cli_cl_options cl_opts;
    cli_cl_options_default(&cl_opts, "PL_2");
    long seed = 1;
    int json = 0;
    cli_args args;
    cli_args_init(&args, argc, argv, flags, valued);
    const char *name, *value;
    int got;
    while ((got = cli_args_next(&args, &name, &value)) > 0) {
        tn_status st = TN_OK;
        if (!name) {
            if (sample) return cli_usage_error("crosslink", "more than one SAMPLE given ('%s')", value);
            sample = value;
        } else if (strcmp(name, "help") == 0) {
            printf("%s%s\n%s", crosslink_help, cli_cl_options_help, cli_sample_options_help);
            return 0;
        } else if (strcmp(name, "json") == 0) json = 1;
        else if (cli_cl_option(&cl_opts, name, value, &st)) {
        }
        else if (strcmp(name, "density") == 0) st = cli_quantity(name, value, TN_DIM_INV_LENGTH, &density);
        else if (strcmp(name, "gap") == 0) {
            st = cli_quantity(name, value, TN_DIM_LENGTH, &gap);
            if (st == TN_OK && !(gap > 0)) st = tn_error(TN_ERR_INPUT, "--gap: %s must be positive", value);
        }
        else if (strcmp(name, "tolerance") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &tolerance);
        else if (strcmp(name, "seed") == 0) st = cli_long(name, value, 0, &seed);
        else if (strcmp(name, "out") == 0) out = value;
        else if (!cli_sample_option(&sample_opts, name, value, &st)) return cli_usage_error("crosslink", "unknown option --%s", name);
        if (st != TN_OK) return cli_fail("crosslink");
    }
    if (got < 0) return cli_fail("crosslink");
    if (!sample || !out) return cli_usage_error("crosslink", "need SAMPLE and --out FILE");
    if (cli_check_output("crosslink", "--out", out, NULL)) return 1;
    if (!(density >= 0)) return cli_usage_error("crosslink", "missing --density, e.g. 0.5/nm");
    tn_cl_params p;
    char pname[32];
    if (cli_cl_params(&cl_opts, &p, pname, sizeof pname) != TN_OK) return cli_fail("crosslink");
    tn_system sys;
    if (cli_load_system(sample, &sample_opts, &sys) != TN_OK) return cli_fail("crosslink");
    tn_status st = TN_OK;
    if (gap <= 0 && sys.n_types > 0) { /* the equilibrium gap of the tubular potential */
        st = tn_sim_equilibrium_gap(sys.types[0].radius, cli_cache_dir(), &gap);
    }
    int param = -1;
    if (st == TN_OK) st = tn_crosslinks_add_params(&sys.crosslinks, pname, &p, &param);
    tn_cl_insert_report rep = {0};
    tn_cl_insert_options o = {.param = param, .linear_density = density, .gap = gap, .tolerance = tolerance,
                              .seed = (uint64_t)seed};
    if (st == TN_OK) st = tn_crosslinks_insert_all(&sys, &o, &rep);
    if (st == TN_OK) st = tn_sample_write(out, &sys);
    const double excess = rep.excess_energy;
    if (st == TN_OK) {
        if (json) {
            cli_json j;
            cli_json_begin(&j);
            cli_json_integer(&j, "target", rep.target);
            cli_json_integer(&j, "inserted", rep.inserted);
            cli_json_integer(&j, "attempts", rep.attempts);
            cli_json_integer(&j, "reached", rep.reached);
            cli_json_number(&j, "n_CL_per_nm", rep.linear_density * 10.0);
            cli_json_number(&j, "n_V_per_nm3", rep.volume_density * 1000.0);
            cli_json_number(&j, "f_CL", rep.degree);
            cli_json_number(&j, "gap_A", gap);
            cli_json_number(&j, "cl_excess_energy_eV", excess);
            st = cli_report_cl_network(&sys, &j, "crosslink");
            cli_json_end(&j);
        } else {
            printf("%s %ld of %ld cross-links (%s, gap %.3f +- %.2f A) in %ld attempts\n", rep.reached ? "inserted" : "only",
                   rep.inserted, rep.target, pname, gap, tolerance, rep.attempts);
            printf("n_CL = %.4g /nm, n_V = %.4g /nm^3, f_CL = %.4g; wrote %s\n", rep.linear_density * 10,
                   rep.volume_density * 1000, rep.degree, out);
            printf("CL energy above the bonded state phi(r0): %.3g eV per CL on average (up to this is released in the "
                   "first relaxation: give it a short time step and a strong thermostat)\n", excess);
            st = cli_report_cl_network(&sys, NULL, "crosslink");
        }
    }
    tn_system_destroy(&sys);
    if (st == TN_OK && !rep.reached) {
        fprintf(stderr, "tubenet crosslink: warning: the target density was not reached (%ld of %ld CLs)\n", rep.inserted,
                rep.target);
        return 3;
    }
    return st == TN_OK ? 0 : cli_fail("crosslink");
}
