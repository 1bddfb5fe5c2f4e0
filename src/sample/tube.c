#include "sample/tube.h"
#include "core/constants.h"
#include "core/error.h"
#include <math.h>
#include <stdlib.h>

tn_status tn_tube_build(const tn_tube_options *o, tn_system *sys, tn_tube_report *report)
{
    const double length = o->length, segment_length = o->segment_length;
    if (!(length > 0.0) || !(segment_length > 0.0) || segment_length > length)
        return tn_error(TN_ERR_INPUT, "tube length %g A and segment length %g A must be positive, segment <= length",
                        length, segment_length);
    if (!(fabs(o->bend_angle) <= 2.0 * TN_PI))
        return tn_error(TN_ERR_INPUT, "bend angle %g rad must not exceed a full turn", o->bend_angle);
    if (length > TN_MAX_COORDINATE || length / segment_length > 1e7)
        return tn_error(TN_ERR_INPUT, "tube length %g A in segments of %g A: at most %g A and 1e7 segments", length,
                        segment_length, TN_MAX_COORDINATE);
    int n_segments = (int)lround(length / segment_length);
    if (n_segments < 1) n_segments = 1;
    const int n_nodes = n_segments + 1;
    double(*pos)[3] = calloc((size_t)n_nodes, sizeof *pos);
    double *length0 = malloc((size_t)n_nodes * sizeof *length0);
    if (!pos || !length0) {
        free(pos), free(length0);
        return tn_error(TN_ERR_NOMEM, "tube of %d nodes", n_nodes);
    }
    /* Segment j points at angle phi_j = -theta/2 + (j + 1/2) theta / n: a regular polygon inscribed in the arc. */
    const double turn = o->bend_angle / n_segments;
    for (int j = 0; j < n_segments; j++) {
        double phi = -0.5 * o->bend_angle + (j + 0.5) * turn;
        pos[j + 1][0] = pos[j][0] + segment_length * cos(phi);
        pos[j + 1][1] = pos[j][1] + segment_length * sin(phi);
        length0[j] = segment_length;
    }
    double centre[3] = {0, 0, 0}, extent = 0.0;
    for (int j = 0; j < n_nodes; j++)
        for (int a = 0; a < 3; a++) centre[a] += pos[j][a] / n_nodes;
    for (int j = 0; j < n_nodes; j++)
        for (int a = 0; a < 3; a++) {
            pos[j][a] -= centre[a];
            extent = fmax(extent, 2.0 * fabs(pos[j][a]));
        }
    double edge = o->box_edge > 0 ? o->box_edge : extent + 100.0;
    tn_status st = TN_OK;
    if (!(edge <= TN_MAX_COORDINATE)) st = tn_error(TN_ERR_INPUT, "box edge %g A: at most %g A", edge, TN_MAX_COORDINATE);
    else if (edge < extent) st = tn_error(TN_ERR_INPUT, "box edge %g A is smaller than the tube's extent %g A", edge, extent);
    if (st == TN_OK) {
        double lo[3] = {-0.5 * edge, -0.5 * edge, -0.5 * edge}, hi[3] = {0.5 * edge, 0.5 * edge, 0.5 * edge};
        int periodic[3] = {0, 0, 0};
        tn_box box;
        tn_box_set(&box, lo, hi, periodic);
        tn_system_init(sys, &box);
        int type = 0;
        st = tn_system_add_type(sys, o->n1, o->n2, &type);
        if (st == TN_OK) st = tn_system_add_tube(sys, type, n_nodes, (const double(*)[3])pos, NULL, NULL, length0);
        if (st == TN_OK && report)
            *report = (tn_tube_report){.nodes = n_nodes, .segments = n_segments, .bend_per_node = turn,
                                       .radius = sys->types[type].radius};
        if (st != TN_OK) tn_system_destroy(sys);
    }
    free(pos), free(length0);
    return st;
}
