/* tubenet build-tube: one straight or uniformly bent nanotube (a test and demo sample). */
#include "cli.h"
#include "core/constants.h"
#include "core/error.h"
#include "io/sample.h"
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
    if (!(length > 0.0) || !(segment_length > 0.0) || segment_length > length) {
        tn_error(TN_ERR_INPUT, "--length %g A and --segment-length %g A must be positive, segment <= length", length,
                 segment_length);
        return cli_fail("build-tube");
    }
    if (fabs(bend_angle) > 2.0 * TN_PI) {
        tn_error(TN_ERR_INPUT, "--bend-angle %g rad must not exceed a full turn", bend_angle);
        return cli_fail("build-tube");
    }
    if (length > TN_MAX_COORDINATE || length / segment_length > 1e7) {
        tn_error(TN_ERR_INPUT, "--length %g A in segments of %g A: at most %g A and 1e7 segments", length, segment_length,
                 TN_MAX_COORDINATE);
        return cli_fail("build-tube");
    }
    int n_segments = (int)lround(length / segment_length);
    if (n_segments < 1) n_segments = 1;
    int n_nodes = n_segments + 1;
    double (*pos)[3] = calloc((size_t)n_nodes, sizeof *pos);
    double *length0 = malloc((size_t)n_nodes * sizeof *length0);
    if (!pos || !length0) {
        free(pos);
        free(length0);
        tn_error(TN_ERR_NOMEM, "tube of %d nodes", n_nodes);
        return cli_fail("build-tube");
    }
    /* Segment j points at angle phi_j = -theta/2 + (j + 1/2) theta / n: a regular polygon inscribed in the arc. */
    double turn = bend_angle / n_segments, centre[3] = {0, 0, 0};
    for (int j = 0; j < n_segments; j++) {
        double phi = -0.5 * bend_angle + (j + 0.5) * turn;
        pos[j + 1][0] = pos[j][0] + segment_length * cos(phi);
        pos[j + 1][1] = pos[j][1] + segment_length * sin(phi);
        length0[j] = segment_length;
    }
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int j = 0; j < n_nodes; j++)
        for (int a = 0; a < 3; a++) centre[a] += pos[j][a] / n_nodes;
    for (int j = 0; j < n_nodes; j++)
        for (int a = 0; a < 3; a++) {
            pos[j][a] -= centre[a];
            if (pos[j][a] < lo[a]) lo[a] = pos[j][a];
            if (pos[j][a] > hi[a]) hi[a] = pos[j][a];
        }
    double extent = 0.0;
    for (int a = 0; a < 3; a++) extent = fmax(extent, 2.0 * fmax(fabs(lo[a]), fabs(hi[a])));
    if (box_edge == -1.0) box_edge = extent + 100.0;
    else if (!(box_edge > 0.0 && box_edge <= TN_MAX_COORDINATE)) {
        tn_error(TN_ERR_INPUT, "--box %g A must be positive and at most %g A", box_edge, TN_MAX_COORDINATE);
        return cli_fail("build-tube");
    }
    if (box_edge < extent) {
        free(pos);
        free(length0);
        tn_error(TN_ERR_INPUT, "--box %g A is smaller than the tube's extent %g A", box_edge, extent);
        return cli_fail("build-tube");
    }
    double box_lo[3] = {-0.5 * box_edge, -0.5 * box_edge, -0.5 * box_edge};
    double box_hi[3] = {0.5 * box_edge, 0.5 * box_edge, 0.5 * box_edge};
    int periodic[3] = {0, 0, 0};
    tn_box box;
    tn_box_set(&box, box_lo, box_hi, periodic);
    tn_system sys;
    tn_system_init(&sys, &box);
    int type;
    tn_status st = tn_system_add_type(&sys, n1, n2, &type);
    if (st == TN_OK) st = tn_system_add_tube(&sys, type, n_nodes, (const double(*)[3])pos, NULL, NULL, length0);
    if (st == TN_OK) st = tn_sample_write(out, &sys);
    free(pos);
    free(length0);
    if (st == TN_OK) {
        if (json) {
            cli_json j;
            cli_json_begin(&j);
            cli_json_integer(&j, "nodes", n_nodes);
            cli_json_integer(&j, "segments", n_segments);
            cli_json_number(&j, "segment_length_A", segment_length);
            cli_json_number(&j, "bend_per_node_rad", turn);
            cli_json_number(&j, "radius_A", sys.types[type].radius);
            cli_json_string(&j, "out", out);
            cli_json_end(&j);
        } else {
            printf("wrote %s: (%d,%d) tube, R_T = %.4f A, %d nodes, %d segments of %.4g A, %.4g rad per node\n", out, n1,
                   n2, sys.types[type].radius, n_nodes, n_segments, segment_length, turn);
        }
    }
    tn_system_destroy(&sys);
    return st == TN_OK ? 0 : cli_fail("build-tube");
}
