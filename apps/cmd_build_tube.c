/* tubenet build-tube: one straight or uniformly bent nanotube (a test and demo sample). */
#include "cli.h"
#include "core/constants.h"
#include "core/error.h"
#include "io/sample.h"
#include "sample/tube.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *build_tube_help =
    "usage: tubenet build-tube --out FILE [options]\n\n"
    "Writes a sample with one nanotube: a chain of equal segments bent uniformly in the x-y plane\n"
    "(every internal node turns by bend-angle / segments), centred at the origin, at rest.\n\n"
    "  --chirality N,M        (default 10,10)\n"
    "  --length L             tube length (default 100nm)\n"
    "  --segment-length L     equilibrium segment length (default 2nm; the tube length is rounded to a\n"
    "                         whole number of segments)\n"
    "  --bend-angle A         total bending angle, e.g. 180deg (default 0: straight)\n"
    "  --box L                cubic box edge (default: the tube's extent + 100 A), not periodic\n"
    "  --out FILE             the sample to write\n"
    "  --json                 report nodes, segments, segment_length_A, bend_per_node_rad as JSON\n";

int cmd_build_tube(int argc, char **argv)
{
    static const char *const flags[] = {"json", "help", NULL};
    int n1 = 10, n2 = 10, json = 0;
    double length = 1000.0, segment_length = 20.0, bend_angle = 0.0, box_edge = -1.0; /* -1: from the extent */
    const char *out = NULL;
    cli_args args;
    static const char *const valued[] = {"chirality", "length", "segment-length", "bend-angle", "box", "out", NULL};
    cli_args_init(&args, argc, argv, flags, valued);
    const char *name, *value;
    int got;
    while ((got = cli_args_next(&args, &name, &value)) > 0) {
        tn_status st = TN_OK;
        if (!name) return cli_usage_error("build-tube", "unexpected argument '%s'", value);
        if (strcmp(name, "help") == 0) {
            fputs(build_tube_help, stdout);
            return 0;
        } else if (strcmp(name, "json") == 0) json = 1;
        else if (strcmp(name, "chirality") == 0) st = tn_parse_chirality(value, &n1, &n2);
        else if (strcmp(name, "length") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &length);
        else if (strcmp(name, "segment-length") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &segment_length);
        else if (strcmp(name, "bend-angle") == 0) st = cli_quantity(name, value, TN_DIM_ANGLE, &bend_angle);
        else if (strcmp(name, "box") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &box_edge);
        else if (strcmp(name, "out") == 0) out = value;
        else return cli_usage_error("build-tube", "unknown option --%s", name);
        if (st != TN_OK) return cli_fail("build-tube");
    }
    if (got < 0) return cli_fail("build-tube");
    if (!out) return cli_usage_error("build-tube", "missing --out FILE");
    if (cli_check_output("build-tube", "--out", out, NULL)) return 1;
    if (box_edge != -1.0 && !(box_edge > 0.0)) {
        tn_error(TN_ERR_INPUT, "--box %g A must be positive", box_edge);
        return cli_fail("build-tube");
    }
    tn_tube_options to = {.n1 = n1, .n2 = n2, .length = length, .segment_length = segment_length,
                          .bend_angle = bend_angle, .box_edge = box_edge};
    tn_tube_report rep;
    tn_system sys;
    if (tn_tube_build(&to, &sys, &rep) != TN_OK) return cli_fail("build-tube");
    tn_status st = tn_sample_write(out, &sys);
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
