#include "ff/crosslink.h"
#include "core/error.h"
#include "ff/crosslink_bond.h"
#include <math.h>
#include <stdlib.h>

/* Nodes of a CL's two segments in one image (relative to the first node of segment 1). */
static int cl_geometry(const tn_system *sys, const tn_crosslink *cl, int nodes[4], double x[4][3])
{
    int a = tn_system_local_index(sys, cl->seg1_gid), b = tn_system_local_index(sys, cl->seg2_gid);
    if (a < 0 || b < 0 || sys->next[a] < 0 || sys->next[b] < 0) return 0;
    nodes[0] = a, nodes[1] = sys->next[a], nodes[2] = b, nodes[3] = sys->next[b];
    for (int k = 0; k < 3; k++) x[0][k] = sys->pos[a][k];
    for (int n = 1; n < 4; n++) {
        double d[3];
        for (int k = 0; k < 3; k++) d[k] = sys->pos[nodes[n]][k] - sys->pos[a][k];
        tn_box_min_image(&sys->box, d);
        for (int k = 0; k < 3; k++) x[n][k] = x[0][k] + d[k];
    }
    return 1;
}

static double cl_length(const tn_system *sys, const tn_crosslink *cl, int nodes[4], double x[4][3], double grad[4][3])
{
    if (!cl_geometry(sys, cl, nodes, x)) return -1.0;
    const tn_cl_params *p = &sys->crosslinks.params[cl->param];
    return tn_cl_bond_length(p, sys->types[sys->type[nodes[0]]].radius, sys->types[sys->type[nodes[2]]].radius, x[0],
                             x[1], x[2], x[3], cl->t1, cl->t2, grad);
}

double tn_crosslink_length(const tn_system *sys, int m)
{
    int nodes[4];
    double x[4][3], grad[4][3];
    return cl_length(sys, &sys->crosslinks.items[m], nodes, x, grad);
}

static tn_status crosslink_compute(tn_term *self, tn_system *sys, const struct tn_neigh *neigh,
                                   const tn_ff_request *request, tn_term_result *result)
{
    (void)self;
    (void)neigh;
    tn_crosslink_set *set = &sys->crosslinks;
    /* Serial over CLs (a few per segment): deterministic, no write conflicts. */
    for (int m = 0; m < set->n; m++) {
        tn_crosslink *cl = &set->items[m];
        if (cl->broken) continue;
        int nodes[4];
        double x[4][3], grad[4][3];
        double r = cl_length(sys, cl, nodes, x, grad);
        if (r < 0.0)
            return tn_error(TN_ERR_RANGE, "cross-link %d: degenerate geometry (segments from nodes %ld and %ld)", m,
                            cl->seg1_gid, cl->seg2_gid);
        const tn_cl_params *p = &set->params[cl->param];
        if (r >= p->r_cut) { /* Section 2.2: a CL breaks when its length passes r_c */
            cl->broken = 1;
            cl->break_step = sys->step;
            for (int k = 0; k < 3; k++) cl->break_pos[k] = 0.25 * (x[0][k] + x[1][k] + x[2][k] + x[3][k]);
            set->n_broken++;
            continue;
        }
        double dphi, phi = tn_cl_potential(p, r, &dphi);
        for (int n = 0; n < 4; n++) {
            double f[3] = {-dphi * grad[n][0], -dphi * grad[n][1], -dphi * grad[n][2]};
            for (int k = 0; k < 3; k++) sys->force[nodes[n]][k] += f[k];
            if (request->virial)
                for (int a = 0; a < 3; a++)
                    for (int b = 0; b < 3; b++) result->virial[a][b] += (x[n][a] - x[0][a]) * f[b];
            if (request->node_energy) sys->node_energy[nodes[n]] += 0.25 * phi;
        }
        result->energy += phi;
    }
    return TN_OK;
}

static void crosslink_destroy(tn_term *self) { free(self); }

tn_status tn_crosslink_term_create(tn_term **term)
{
    tn_term *t = calloc(1, sizeof *t);
    if (!t) return tn_error(TN_ERR_NOMEM, "cannot allocate the cross-link term");
    t->name = "crosslink";
    t->kind = TN_TERM_CROSSLINK;
    t->compute = crosslink_compute;
    t->destroy = crosslink_destroy;
    *term = t;
    return TN_OK;
}
