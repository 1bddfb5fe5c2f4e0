#include "sample/replicate.h"
#include "core/error.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static tn_status fill(const tn_system *in, const int reps[3], tn_system *out)
{
    const int n = in->n_nodes;
    double(*pos)[3] = NULL, (*vel)[3] = NULL, *l0 = NULL;
    int max_nodes = 0;
    for (int t = 0; t < in->n_tubes; t++)
        if (in->tubes[t].n_nodes > max_nodes) max_nodes = in->tubes[t].n_nodes;
    pos = malloc(((size_t)max_nodes + 1) * sizeof *pos);
    vel = malloc(((size_t)max_nodes + 1) * sizeof *vel);
    l0 = malloc(((size_t)max_nodes + 1) * sizeof *l0);
    tn_status st = pos && vel && l0 ? TN_OK : tn_error(TN_ERR_NOMEM, "replicate: tubes of %d nodes", max_nodes);
    const long copies = (long)reps[0] * reps[1] * reps[2];
    if (st == TN_OK) st = tn_system_reserve_nodes(out, (int)(copies * n));
    for (int iz = 0; st == TN_OK && iz < reps[2]; iz++)
        for (int iy = 0; st == TN_OK && iy < reps[1]; iy++)
            for (int ix = 0; st == TN_OK && ix < reps[0]; ix++) {
                const double shift[3] = {ix * in->box.length[0], iy * in->box.length[1], iz * in->box.length[2]};
                for (int t = 0; st == TN_OK && t < in->n_tubes; t++) {
                    const tn_tube *tube = &in->tubes[t];
                    for (int k = 0; k < tube->n_nodes; k++) {
                        const int i = tube->first_node + k;
                        tn_system_unwrapped(in, i, pos[k]);
                        for (int a = 0; a < 3; a++) {
                            pos[k][a] += shift[a];
                            vel[k][a] = in->vel[i][a];
                        }
                        l0[k] = in->length0[i];
                    }
                    const int first = out->n_nodes;
                    st = tn_system_add_tube(out, in->type[tube->first_node], tube->n_nodes, (const double(*)[3])pos, NULL,
                                            (const double(*)[3])vel, l0);
                    for (int k = 0; st == TN_OK && k < tube->n_nodes; k++) {
                        out->buckled[first + k] = in->buckled[tube->first_node + k];
                        out->mass[first + k] = in->mass[tube->first_node + k];
                    }
                }
            }
    free(pos);
    free(vel);
    free(l0);
    if (st != TN_OK) return st;
    /* the CL parameter table, then each CL once per copy with its segments moved to that copy */
    const tn_crosslink_set *cls = &in->crosslinks;
    for (int p = 0; p < cls->n_params; p++) {
        int index;
        TN_TRY(tn_crosslinks_add_params(&out->crosslinks, cls->names[p], &cls->params[p], &index));
        if (index != p) return tn_error(TN_ERR_STATE, "replicate: CL parameter set %s at %d, not %d", cls->names[p], index, p);
    }
    /* per CL, once: the copy offset of its second segment, where that lies at the minimum image of the first
     * one (a CL across a periodic face of the original joins two neighbouring copies) */
    int(*offset)[3] = malloc(((size_t)cls->n + 1) * sizeof *offset);
    if (!offset) return tn_error(TN_ERR_NOMEM, "replicate: %d CLs", cls->n);
    for (int m = 0; m < cls->n; m++) {
        const tn_crosslink *cl = &cls->items[m];
        const int i1 = tn_system_local_index(in, cl->seg1_gid), i2 = tn_system_local_index(in, cl->seg2_gid);
        if (i1 < 0 || i2 < 0) {
            free(offset);
            return tn_error(TN_ERR_STATE, "replicate: CL %d joins nodes %ld, %ld that the sample lacks", m, cl->seg1_gid,
                            cl->seg2_gid);
        }
        double u1[3], u2[3], d[3];
        tn_system_unwrapped(in, i1, u1);
        tn_system_unwrapped(in, i2, u2);
        for (int a = 0; a < 3; a++) d[a] = u2[a] - u1[a];
        tn_box_min_image(&in->box, d);
        for (int a = 0; a < 3; a++) offset[m][a] = (int)lround((u1[a] + d[a] - u2[a]) * in->box.inv_length[a]);
    }
    for (long c = 0; c < copies && st == TN_OK; c++) { /* copy after copy: the CLs stay in node order */
        const int cell[3] = {(int)(c % reps[0]), (int)(c / reps[0] % reps[1]), (int)(c / ((long)reps[0] * reps[1]))};
        const double shift[3] = {cell[0] * in->box.length[0], cell[1] * in->box.length[1], cell[2] * in->box.length[2]};
        for (int m = 0; m < cls->n && st == TN_OK; m++) {
            tn_crosslink cl = cls->items[m];
            long c2 = 0, stride = 1;
            for (int a = 0; a < 3; a++) {
                c2 += stride * (((cell[a] + offset[m][a]) % reps[a] + reps[a]) % reps[a]);
                stride *= reps[a];
            }
            cl.seg1_gid += c * n; /* gid == index (checked) */
            cl.seg2_gid += c2 * n;
            if (cl.broken)
                for (int a = 0; a < 3; a++) cl.break_pos[a] += shift[a];
            st = tn_crosslinks_add(&out->crosslinks, &cl);
        }
    }
    free(offset);
    TN_TRY(st);
    out->crosslinks.n_broken = cls->n_broken * copies;
    out->step = in->step;
    out->time = in->time;
    return TN_OK;
}

tn_status tn_sample_replicate(const tn_system *in, const int reps[3], tn_system *out)
{
    long copies = 1;
    for (int a = 0; a < 3; a++) {
        if (reps[a] < 1) return tn_error(TN_ERR_INPUT, "replicate: %d copies along %c; at least 1", reps[a], 'x' + a);
        if (reps[a] > 1 && !in->box.periodic[a])
            return tn_error(TN_ERR_INPUT, "replicate: the sample is not periodic along %c; copies go only along periodic axes",
                            'x' + a);
        copies *= reps[a];
    }
    if (in->n_ghost) return tn_error(TN_ERR_STATE, "replicate: a whole sample (this one holds ghosts)");
    if ((double)in->n_nodes * (double)copies > 2e9)
        return tn_error(TN_ERR_RANGE, "replicate: %ld copies of %d nodes exceed 2e9 nodes", copies, in->n_nodes);
    int next = 0;
    for (int t = 0; t < in->n_tubes; t++) {
        if (in->tubes[t].closed)
            return tn_error(TN_ERR_INPUT, "replicate: tube %d is a ring closed through the box; rings are not replicated", t);
        if (in->tubes[t].first_node != next) /* node i of copy c becomes c n + i */
            return tn_error(TN_ERR_STATE, "replicate: the tubes must hold consecutive node ranges (tube %d starts at %d)", t,
                            in->tubes[t].first_node);
        next += in->tubes[t].n_nodes;
    }
    for (int i = 0; i < in->n_nodes; i++)
        if (in->gid[i] != i) return tn_error(TN_ERR_STATE, "replicate: node %d has global id %ld (a serial sample numbers them)", i, in->gid[i]);
    double lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        lo[a] = in->box.lo[a];
        hi[a] = in->box.lo[a] + reps[a] * in->box.length[a];
    }
    tn_box box;
    tn_box_set(&box, lo, hi, in->box.periodic);
    tn_system_init(out, &box);
    for (int t = 0; t < in->n_types; t++) {
        int index;
        tn_status st = tn_system_add_type(out, in->types[t].n1, in->types[t].n2, &index);
        if (st == TN_OK && index != t) st = tn_error(TN_ERR_STATE, "replicate: tube type %d at %d", t, index);
        if (st != TN_OK) {
            tn_system_destroy(out);
            return st;
        }
    }
    tn_status st = fill(in, reps, out);
    if (st != TN_OK) tn_system_destroy(out);
    return st;
}
