/* tubenet build-tube: one straight or uniformly bent nanotube (a test and demo sample). */
#include "cli.h"
#include "options.h"
#include "core/constants.h"
#include "core/error.h"
#include "io/sample.h"
#include "sample/tube.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *build_tube_usage =
    "usage: tubenet build-tube --out FILE [options]\n\n"
    "Writes a sample with one nanotube: a chain of equal segments bent uniformly in the x-y plane\n"
    "(every internal node turns by bend-angle / segments), centred at the origin, at rest.\n\n";

typedef struct {
    tn_tube_options t;
    int json;
    const char *out;
} build_tube_args;

#define BT(member) offsetof(build_tube_args, member)
static const cli_option build_tube_table[] = {
    {.name = "chirality", .kind = CLI_CHIRALITY, .offset = BT(t.n1), .offset2 = BT(t.n2), .arg = "N,M", .help = "(default 10,10)"},
    {.name = "length", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = BT(t.length),
     .arg = "L", .help = "tube length (default 100nm)"},
    {.name = "segment-length", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE,
     .offset = BT(t.segment_length), .arg = "L",
     .help = "equilibrium segment length (default 2nm; the tube length is rounded to a\nwhole number of segments)"},
    {.name = "bend-angle", .kind = CLI_QUANTITY, .dim = TN_DIM_ANGLE, .offset = BT(t.bend_angle), .arg = "A",
     .help = "total bending angle, e.g. 180deg (default 0: straight)"},
    {.name = "box", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = BT(t.box_edge), .arg = "L",
     .help = "cubic box edge (default: the tube's extent + 100 A), not periodic"},
    {.name = "out", .kind = CLI_TEXT, .offset = BT(out), .arg = "FILE", .help = "the sample to write"},
    {.name = "json", .kind = CLI_FLAG, .offset = BT(json),
     .help = "report nodes, segments, segment_length_A, bend_per_node_rad as JSON"},
    {0}};
#undef BT

/* The option tables of the command (recipe keys are checked against them). */
const cli_option *const cmd_build_tube_options[] = {build_tube_table, NULL};

int cmd_build_tube(int argc, char **argv)
{
    build_tube_args a = {.t = {.n1 = 10, .n2 = 10, .length = 1000.0, .segment_length = 20.0, .box_edge = -1.0}};
    const cli_group groups[] = {{build_tube_table, &a}, {0}};
    cli_parsed parsed;
    int rc = cli_parse("build-tube", build_tube_usage, groups, argc, argv, &parsed);
    if (rc) return rc;
    if (parsed.n_positional) return cli_usage_error("build-tube", "unexpected argument '%s'", parsed.positional[0]);
    const char *out = a.out;
    const int json = a.json, n1 = a.t.n1, n2 = a.t.n2;
    const double segment_length = a.t.segment_length;
    if (!out) return cli_usage_error("build-tube", "missing --out FILE");
    if (cli_check_output("build-tube", "--out", out, NULL)) return 1;
    tn_tube_options to = a.t;
    tn_tube_report rep;
    tn_system sys;
    if (tn_tube_build(&to, &sys, &rep) != TN_OK) return cli_fail("build-tube");
    tn_status st = cli_write_sample(out, &sys);
    if (st == TN_OK) {
        if (json) {
            cli_json j;
            cli_json_begin(&j);
            cli_json_integer(&j, "nodes", rep.nodes);
            cli_json_integer(&j, "segments", rep.segments);
            cli_json_number(&j, "segment_length_A", segment_length);
            cli_json_number(&j, "bend_per_node_rad", rep.bend_per_node);
            cli_json_number(&j, "radius_A", rep.radius);
            cli_json_string(&j, "out", out);
            cli_json_end(&j);
        } else {
            printf("wrote %s: (%d,%d) tube, R_T = %.4f A, %d nodes, %d segments of %.4g A, %.4g rad per node\n", out, n1,
                   n2, rep.radius, rep.nodes, rep.segments, segment_length, rep.bend_per_node);
        }
    }
    tn_system_destroy(&sys);
    return st == TN_OK ? 0 : cli_fail("build-tube");
}
