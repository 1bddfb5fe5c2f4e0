/* tubenet crosslink SAMPLE: insert cross-links by acceptance-rejection (Section 3.2.1). */
#include "sample/crosslink_insert.h"
#include "ff/crosslink.h"
#include "cli.h"
#include "options.h"
#include "core/error.h"
#include "ff/crosslink_bond.h"
#include "io/sample.h"
#include <math.h>
#include <string.h>

static const char *crosslink_usage =
    "usage: tubenet crosslink SAMPLE --out FILE [options]\n\n"
    "Adds cross-links at random points of random segments, each to a segment of another tube whose CL\n"
    "length (of the preset's bond model) is within the tolerance of the equilibrium gap, until the\n"
    "linear density n_CL (CL ends per tube length) is reached (Sections 3.2.1-3.2.2). Default preset PL_2.\n\n";

typedef struct {
    double density, gap, tolerance;
    long seed;
    int json;
    const char *out;
} crosslink_args;

#define CA(member) offsetof(crosslink_args, member)
static const cli_option crosslink_table[] = {
    {.name = "density", .kind = CLI_QUANTITY, .dim = TN_DIM_INV_LENGTH, .range = CLI_NONNEGATIVE, .offset = CA(density),
     .arg = "N", .help = "n_CL, e.g. 0.5/nm (required)"},
    {.name = "gap", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = CA(gap), .arg = "L",
     .help = "equilibrium gap (default: the tubular potential's, e.g. 3.15 A for (26,0))"},
    {.name = "tolerance", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = CA(tolerance),
     .arg = "L", .help = "accepted |r - gap| (default 0.5 A)"},
    {.name = "seed", .kind = CLI_INTEGER, .offset = CA(seed), .arg = "S", .help = "(default 1)"},
    {.name = "out", .kind = CLI_TEXT, .offset = CA(out), .arg = "FILE", .help = "the cross-linked sample"},
    {.name = "json", .kind = CLI_FLAG, .offset = CA(json),
     .help = "target, inserted, attempts, reached, n_CL_per_nm, n_V_per_nm3, f_CL, gap_A, and the\n"
             "network the CLs make of the tubes: cl_tube_pairs, cl_partners_per_tube, cl_max_per_pair,\n"
             "cl_linked_fraction, cl_largest_cluster_fraction, cl_spanning_fraction_x/y/z (a warning\n"
             "when no CL-joined cluster spans a periodic axis); cl_excess_energy_eV: the mean CL\n"
             "energy above the bonded state -eps0 (inserted at the vdW gap, not at r0)"},
    {0}};
#undef CA

/* The option tables of the command (recipe keys are checked against them). */
const cli_option *const cmd_crosslink_options[] = {crosslink_table, cli_cl_group, cli_sample_group, NULL};

int cmd_crosslink(int argc, char **argv)
{
    crosslink_args ca = {.density = -1, .gap = -1, .tolerance = 0.5, .seed = 1};
    cli_cl_options cl_opts;
    cli_cl_options_default(&cl_opts, "PL_2");
    cli_sample_options sample_opts;
    cli_sample_options_default(&sample_opts);
    const cli_group groups[] = {{crosslink_table, &ca}, {cli_cl_group, &cl_opts}, {cli_sample_group, &sample_opts}, {0}};
    cli_parsed pa;
    int rc = cli_parse("crosslink", crosslink_usage, groups, argc, argv, &pa);
    if (rc) return rc;
    const char *sample = pa.n_positional == 1 ? pa.positional[0] : NULL, *out = ca.out;
    if (pa.n_positional > 1) return cli_usage_error("crosslink", "more than one SAMPLE given");
    double density = ca.density, gap = ca.gap, tolerance = ca.tolerance;
    const long seed = ca.seed;
    const int json = ca.json;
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
        st = cli_equilibrium_gap(sys.types[0].radius, &gap);
    }
    int param = -1;
    if (st == TN_OK) st = tn_crosslinks_add_params(&sys.crosslinks, pname, &p, &param);
    tn_cl_insert_report rep = {0};
    tn_cl_insert_options o = {.param = param, .linear_density = density, .gap = gap, .tolerance = tolerance,
                              .seed = (uint64_t)seed};
    if (st == TN_OK) st = tn_crosslinks_insert_all(&sys, &o, &rep);
    if (st == TN_OK) st = cli_write_sample(out, &sys);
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
