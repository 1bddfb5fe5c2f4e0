/* tubenet convert IN OUT: tubenet sample <-> LAMMPS data file (MESOCNT layout). */
#include "cli.h"
#include "core/error.h"
#include "io/lammps.h"
#include "io/sample.h"
#include <string.h>

static const char *convert_help =
    "usage: tubenet convert IN OUT [--to sample|lammps-data] [--json] [data-file options]\n\n"
    "Reads IN (a tubenet sample or a LAMMPS data file) and writes OUT. The output format is\n"
    "--to, or else guessed from OUT: *.data, *.lmp, *.lammps -> LAMMPS data file, anything else -> sample.\n";

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcmp(s + n - m, suffix) == 0;
}

int cmd_convert(int argc, char **argv)
{
    static const char *const flags[] = {"help", "file-masses", "json", NULL};
    cli_sample_options sample_opts;
    cli_sample_options_default(&sample_opts);
    const char *in = NULL, *out = NULL, *to = NULL;
    int json = 0;
    cli_args args;
    static const char *const valued[] = {"to", CLI_SAMPLE_VALUED, NULL};
    cli_args_init(&args, argc, argv, flags, valued);
    const char *name, *value;
    int got;
    while ((got = cli_args_next(&args, &name, &value)) > 0) {
        tn_status st = TN_OK;
        if (!name) {
            if (!in) in = value;
            else if (!out) out = value;
            else return cli_usage_error("convert", "unexpected argument '%s'", value);
        } else if (strcmp(name, "help") == 0) {
            printf("%s\n%s", convert_help, cli_sample_options_help);
            return 0;
        } else if (strcmp(name, "json") == 0) {
            json = 1;
        } else if (strcmp(name, "to") == 0) {
            if (strcmp(value, "sample") != 0 && strcmp(value, "lammps-data") != 0)
                return cli_usage_error("convert", "--to '%s' must be sample or lammps-data", value);
            to = value;
        } else if (!cli_sample_option(&sample_opts, name, value, &st)) {
            return cli_usage_error("convert", "unknown option --%s", name);
        }
        if (st != TN_OK) return cli_fail("convert");
    }
    if (got < 0) return cli_fail("convert");
    if (!in || !out) return cli_usage_error("convert", "need IN and OUT");
    int to_data = to ? strcmp(to, "lammps-data") == 0
                     : ends_with(out, ".data") || ends_with(out, ".lmp") || ends_with(out, ".lammps");
    tn_system sys;
    if (cli_load_system(in, &sample_opts, &sys) != TN_OK) return cli_fail("convert");
    tn_status st = to_data ? tn_lammps_data_write(out, &sys) : tn_sample_write(out, &sys);
    if (st == TN_OK && json) {
        cli_json j;
        cli_json_begin(&j);
        cli_json_string(&j, "out", out);
        cli_json_string(&j, "format", to_data ? "lammps-data" : "sample");
        cli_json_integer(&j, "tubes", sys.n_tubes);
        cli_json_integer(&j, "nodes", sys.n_nodes);
        cli_json_number(&j, "mass_amu", tn_system_total_mass(&sys));
        cli_json_end(&j);
    } else if (st == TN_OK)
        printf("wrote %s (%s): %d tubes, %d nodes\n", out, to_data ? "LAMMPS data" : "tubenet sample", sys.n_tubes,
               sys.n_nodes);
    tn_system_destroy(&sys);
    return st == TN_OK ? 0 : cli_fail("convert");
}
