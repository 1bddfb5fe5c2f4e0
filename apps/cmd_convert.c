/* tubenet convert IN OUT: tubenet sample <-> LAMMPS data file (MESOCNT layout). */
#include "cli.h"
#include "options.h"
#include "core/error.h"
#include "io/lammps.h"
#include "io/sample.h"
#include "io/vtk.h"
#include "sample/replicate.h"
#include <stdio.h>
#include <string.h>

static const char *convert_usage =
    "usage: tubenet convert IN OUT [--to sample|lammps-data|vtk] [--lammps-input FILE] [--json] [data-file options]\n\n"
    "Reads IN (a tubenet sample or a LAMMPS data file) and writes OUT. The output format is\n"
    "--to, or else guessed from OUT: *.data, *.lmp, *.lammps -> LAMMPS data file, *.vtk -> VTK PolyData\n"
    "for ParaView (tubes as polylines with radius, CLs as lines), anything else -> sample.\n"
    "With --lammps-input, beside a data file OUT, an input script that runs it with the LAMMPS MESOCNT styles\n"
    "(one chirality and one segment length); a sample's cross-links, which LAMMPS lacks, go to\n"
    "OUT.crosslinks.csv and a warning. With --replicate NX,NY,NZ, OUT holds that many copies of IN side by side\n"
    "along its periodic axes (e.g. a self-assembled film tiled to a larger lateral size).\n\n";

typedef struct {
    int to, json; /* to: 0 guessed from OUT, 1 sample, 2 lammps-data, 3 vtk */
    const char *lammps_input;
    int no_buckling;
    const char *dump;
    long frame;
    const char *replicate;
} convert_args;

static const cli_option convert_table[] = {
    {.name = "to", .kind = CLI_CHOICE, .choices = "guess|sample|lammps-data|vtk", .offset = offsetof(convert_args, to),
     .arg = "FORMAT", .help = "sample, lammps-data or vtk (default: from the name of OUT)"},
    {.name = "lammps-input", .kind = CLI_TEXT, .offset = offsetof(convert_args, lammps_input), .arg = "FILE",
     .help = "also a LAMMPS input script for the data file OUT: units, boundary, bond/angle/pair mesocnt with "
             "the chirality, segment length and table C_N_M.mesocnt, thermo by term, run 0"},
    {.name = "no-buckling", .kind = CLI_FLAG, .offset = offsetof(convert_args, no_buckling),
     .help = "with --lammps-input: angle_coeff harmonic (as tubenet --no-buckling) instead of buckling"},
    {.name = "dump", .kind = CLI_TEXT, .offset = offsetof(convert_args, dump), .arg = "FILE",
     .help = "positions (and images, velocities) from a frame of a LAMMPS text dump of IN (IN gives the tubes: the "
             "data file LAMMPS ran, or the sample), e.g. to analyze a LAMMPS trajectory"},
    {.name = "frame", .kind = CLI_INTEGER, .offset = offsetof(convert_args, frame), .min = -1, .arg = "N",
     .help = "with --dump: the frame, 0 = first (default -1: the last)"},
    {.name = "replicate", .kind = CLI_TEXT, .offset = offsetof(convert_args, replicate), .arg = "NX,NY,NZ",
     .help = "NX x NY x NZ copies of IN (after --dump) along its periodic axes, with its CLs, as LAMMPS's replicate"},
    {.name = "json", .kind = CLI_FLAG, .offset = offsetof(convert_args, json), .help = "a JSON summary on stdout"},
    {0}};

/* The option tables of the command (recipe keys are checked against them). */
const cli_option *const cmd_convert_options[] = {convert_table, cli_sample_group, NULL};

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcmp(s + n - m, suffix) == 0;
}

/* Length of the directory part of a path ("" for none). */
static size_t dir_length(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? (size_t)(slash - path + 1) : 0;
}

/* The LAMMPS input script (and the CL list) beside the data file `data`. */
static tn_status write_lammps_input(const convert_args *ca, const char *data, const tn_system *sys)
{
    /* read_data names the data file as seen from the script's directory when both share one */
    const size_t dd = dir_length(data), ds = dir_length(ca->lammps_input);
    const char *data_name = dd == ds && strncmp(data, ca->lammps_input, dd) == 0 ? data + dd : data;
    char cl_path[4096];
    const char *cl_name = NULL;
    if (sys->crosslinks.n > 0) {
        if (snprintf(cl_path, sizeof cl_path, "%s.crosslinks.csv", data) >= (int)sizeof cl_path)
            return tn_error(TN_ERR_INPUT, "convert: the path %s is too long", data);
        TN_TRY(tn_lammps_crosslinks_write(cl_path, sys));
        cl_name = cl_path + (dd == ds ? dd : 0);
        fprintf(stderr,
                "tubenet convert: warning: LAMMPS has no cross-link term: the %d CLs of the sample are not part of "
                "the LAMMPS run (listed in %s)\n",
                sys->crosslinks.n, cl_path);
    }
    return tn_lammps_input_write(ca->lammps_input, sys, data_name, cl_name, !ca->no_buckling);
}

int cmd_convert(int argc, char **argv)
{
    convert_args ca = {.frame = -1};
    cli_sample_options sample_opts;
    cli_sample_options_default(&sample_opts);
    const cli_group groups[] = {{convert_table, &ca}, {cli_sample_group, &sample_opts}, {0}};
    cli_parsed p;
    int rc = cli_parse("convert", convert_usage, groups, argc, argv, &p);
    if (rc) return rc;
    if (p.n_positional != 2) return cli_usage_error("convert", "need IN and OUT");
    const char *in = p.positional[0], *out = p.positional[1];
    const int json = ca.json;
    const int to_vtk = ca.to ? ca.to == 3 : ends_with(out, ".vtk");
    int to_data = ca.to ? ca.to == 2 : ends_with(out, ".data") || ends_with(out, ".lmp") || ends_with(out, ".lammps");
    if (ca.lammps_input && !to_data)
        return cli_usage_error("convert", "--lammps-input needs a LAMMPS data file OUT (*.data, or --to lammps-data)");
    if (cli_check_output("convert", "OUT", out, in) || cli_check_output("convert", "--lammps-input", ca.lammps_input, in))
        return 1;
    tn_system sys;
    if (cli_load_system(in, &sample_opts, &sys) != TN_OK) return cli_fail("convert");
    if (ca.dump && tn_lammps_dump_read(ca.dump, ca.frame, &sys, NULL) != TN_OK) {
        tn_system_destroy(&sys);
        return cli_fail("convert");
    }
    if (cli_given(&p, "frame") && !ca.dump) {
        tn_system_destroy(&sys);
        return cli_usage_error("convert", "--frame needs --dump");
    }
    if (ca.replicate) {
        int reps[3], used = 0;
        if (sscanf(ca.replicate, "%d,%d,%d%n", &reps[0], &reps[1], &reps[2], &used) != 3 || ca.replicate[used]) {
            tn_system_destroy(&sys);
            return cli_usage_error("convert", "--replicate '%s': three counts NX,NY,NZ, e.g. 5,5,1", ca.replicate);
        }
        tn_system copies;
        tn_status rs = tn_sample_replicate(&sys, reps, &copies);
        tn_system_destroy(&sys);
        if (rs != TN_OK) return cli_fail("convert");
        sys = copies;
    }
    tn_status st = to_vtk ? tn_vtk_write(out, &sys, 0, NULL, NULL)
                          : to_data ? tn_lammps_data_write(out, &sys) : cli_write_sample(out, &sys);
    if (st == TN_OK && ca.lammps_input) st = write_lammps_input(&ca, out, &sys);
    if (st == TN_OK && json) {
        cli_json j;
        cli_json_begin(&j);
        cli_json_string(&j, "out", out);
        cli_json_string(&j, "format", to_vtk ? "vtk" : to_data ? "lammps-data" : "sample");
        cli_json_integer(&j, "tubes", sys.n_tubes);
        cli_json_integer(&j, "nodes", sys.n_nodes);
        cli_json_integer(&j, "crosslinks", sys.crosslinks.n);
        cli_json_number(&j, "mass_amu", tn_system_total_mass(&sys));
        if (ca.lammps_input) cli_json_string(&j, "lammps_input", ca.lammps_input);
        cli_json_end(&j);
    } else if (st == TN_OK)
        printf("wrote %s (%s): %d tubes, %d nodes\n", out, to_vtk ? "VTK" : to_data ? "LAMMPS data" : "tubenet sample", sys.n_tubes,
               sys.n_nodes);
    tn_system_destroy(&sys);
    return st == TN_OK ? 0 : cli_fail("convert");
}
