/* tubenet convert IN OUT: tubenet sample <-> LAMMPS data file (MESOCNT layout). */
#include "cli.h"
#include "options.h"
#include "core/error.h"
#include "io/lammps.h"
#include "io/sample.h"
#include <string.h>

static const char *convert_usage =
    "usage: tubenet convert IN OUT [--to sample|lammps-data] [--json] [data-file options]\n\n"
    "Reads IN (a tubenet sample or a LAMMPS data file) and writes OUT. The output format is\n"
    "--to, or else guessed from OUT: *.data, *.lmp, *.lammps -> LAMMPS data file, anything else -> sample.\n\n";

typedef struct {
    int to, json; /* to: 0 guessed from OUT, 1 sample, 2 lammps-data */
} convert_args;

static const cli_option convert_table[] = {
    {.name = "to", .kind = CLI_CHOICE, .choices = "guess|sample|lammps-data", .offset = offsetof(convert_args, to),
     .arg = "FORMAT", .help = "sample or lammps-data (default: from the name of OUT)"},
    {.name = "json", .kind = CLI_FLAG, .offset = offsetof(convert_args, json), .help = "a JSON summary on stdout"},
    {0}};

/* The option tables of the command (recipe keys are checked against them). */
const cli_option *const cmd_convert_options[] = {convert_table, cli_sample_group, NULL};

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcmp(s + n - m, suffix) == 0;
}

int cmd_convert(int argc, char **argv)
{
    convert_args ca = {0};
    cli_sample_options sample_opts;
    cli_sample_options_default(&sample_opts);
    const cli_group groups[] = {{convert_table, &ca}, {cli_sample_group, &sample_opts}, {0}};
    cli_parsed p;
    int rc = cli_parse("convert", convert_usage, groups, argc, argv, &p);
    if (rc) return rc;
    if (p.n_positional != 2) return cli_usage_error("convert", "need IN and OUT");
    const char *in = p.positional[0], *out = p.positional[1];
    const int json = ca.json;
    int to_data = ca.to ? ca.to == 2 : ends_with(out, ".data") || ends_with(out, ".lmp") || ends_with(out, ".lammps");
    tn_system sys;
    if (cli_load_system(in, &sample_opts, &sys) != TN_OK) return cli_fail("convert");
    tn_status st = to_data ? tn_lammps_data_write(out, &sys) : cli_write_sample(out, &sys);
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
