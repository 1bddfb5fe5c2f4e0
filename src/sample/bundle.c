#include "sample/bundle.h"
#include "core/constants.h"
#include "core/error.h"
#include "core/rng.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* CLs between tubes a and b: regular (mid-segment, every segment) or random (one z per CL). */
static tn_status link_pair(tn_system *sys, int a, int b, int param, long pair_id, const tn_bundle_options *o,
                           int n_seg, long *count)
{
    const tn_tube *ta = &sys->tubes[a], *tb = &sys->tubes[b];
    for (int m = 0; m < n_seg; m++) {
        int k;
        double t;
        if (o->distribution == TN_CL_REGULAR) {
            k = m;
            t = 0.5;
        } else {
            double u[4];
            tn_rng_uniform4(o->seed, TN_RNG_CROSSLINK, (uint64_t)pair_id, (uint64_t)m, u);
            double s = u[0] * n_seg; /* z / Delta l_S */
            k = (int)floor(s);
            if (k >= n_seg) k = n_seg - 1;
            t = s - k;
        }
        tn_crosslink cl = {.seg1_gid = sys->gid[ta->first_node + k],
                           .seg2_gid = sys->gid[tb->first_node + k],
                           .t1 = t,
                           .t2 = t,
                           .param = param,
                           .broken = 0,
                           .break_step = -1};
        TN_TRY(tn_crosslinks_add(&sys->crosslinks, &cl));
        (*count)++;
    }
    return TN_OK;
}

static tn_status add_scaled_params(tn_system *sys, const tn_bundle_options *o, const char *suffix, double density,
                                   double n_s, double *eps, int *index)
{
    tn_cl_params p = o->cl;
    p.eps0 = o->cl.eps0 * density / n_s; /* eps_S = eps0 n0 / n_S keeps n eps constant */
    *eps = p.eps0;
    char name[64];
    snprintf(name, sizeof name, "%s_%s", o->cl_name ? o->cl_name : "cl", suffix);
    if (density <= 0.0) {
        *index = -1;
        return TN_OK;
    }
    return tn_crosslinks_add_params(&sys->crosslinks, name, &p, index);
}

tn_status tn_bundle_build(tn_system *sys, const tn_bundle_options *o, tn_bundle_report *report)
{
    if (!(o->length > 0.0 && o->segment_length > 0.0 && o->gap > 0.0))
        return tn_error(TN_ERR_INPUT, "bundle: length %g A, segment length %g A and gap %g A must be positive",
                        o->length, o->segment_length, o->gap);
    if (!(o->n0 >= 0.0 && o->n1_density >= 0.0))
        return tn_error(TN_ERR_INPUT, "bundle: CL densities n0 %g, n1 %g 1/A must be >= 0", o->n0, o->n1_density);
    int n_seg = (int)lround(o->length / o->segment_length);
    if (n_seg < 3)
        return tn_error(TN_ERR_INPUT, "bundle: length %g A holds fewer than 3 segments of %g A (rings need 3)",
                        o->length, o->segment_length);
    const double dl = o->length / n_seg;
    int type;
    TN_TRY(tn_system_add_type(sys, o->n1, o->n2, &type));
    const double radius = sys->types[type].radius, d = 2.0 * radius + o->gap;
    const double half = d + radius + 60.0; /* room in x, y (non-periodic) */
    tn_box box;
    tn_box_set(&box, (double[3]){-half, -half, 0.0}, (double[3]){half, half, o->length}, (int[3]){0, 0, 1});
    sys->box = box;

    double(*pos)[3] = malloc((size_t)n_seg * sizeof *pos);
    double *len0 = malloc((size_t)n_seg * sizeof *len0);
    if (!pos || !len0) {
        free(pos);
        free(len0);
        return tn_error(TN_ERR_NOMEM, "bundle nodes");
    }
    tn_status st = TN_OK;
    for (int tube = 0; tube < 7 && st == TN_OK; tube++) {
        double cx = 0.0, cy = 0.0;
        if (tube > 0) {
            double phi = (tube - 1) * TN_PI / 3.0;
            cx = d * cos(phi), cy = d * sin(phi);
        }
        for (int k = 0; k < n_seg; k++) {
            pos[k][0] = cx, pos[k][1] = cy, pos[k][2] = k * dl;
            len0[k] = dl;
        }
        st = tn_system_add_tube_ex(sys, type, n_seg, (const double(*)[3])pos, NULL, NULL, len0, 1);
    }
    free(pos);
    free(len0);
    TN_TRY(st);

    tn_bundle_report r = {.segments_per_tube = n_seg, .segment_length = dl, .n_s = 6.0 / dl, .central_tube = 0};
    int p_centre, p_surround;
    TN_TRY(add_scaled_params(sys, o, "centre", o->n0, r.n_s, &r.eps_centre, &p_centre));
    TN_TRY(add_scaled_params(sys, o, "surround", o->n1_density, r.n_s, &r.eps_surround, &p_surround));
    for (int j = 1; j <= 6; j++) {
        if (p_centre >= 0) TN_TRY(link_pair(sys, 0, j, p_centre, j, o, n_seg, &r.crosslinks_centre));
        if (p_surround >= 0)
            TN_TRY(link_pair(sys, j, j % 6 + 1, p_surround, 6 + j, o, n_seg, &r.crosslinks_surround));
    }
    if (report) *report = r;
    return TN_OK;
}
