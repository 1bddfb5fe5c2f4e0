#include "sample/crosslink_insert.h"
#include "core/constants.h"
#include "core/error.h"
#include "core/rng.h"
#include "ff/crosslink.h"
#include "ff/crosslink_bond.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Parameter t in [0, 1] of the point of segment (a, b) closest to p. */
static double closest_t(const double a[3], const double b[3], const double p[3])
{
    double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, q[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    double t = dd > 0 ? (q[0] * d[0] + q[1] * d[1] + q[2] * d[2]) / dd : 0.0;
    return t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
}

/* Order of CL records: first segment, second segment, then the end positions (a total order for distinct CLs). */
static int compare_crosslinks(const void *pa, const void *pb)
{
    const tn_crosslink *a = pa, *b = pb;
    if (a->seg1_gid != b->seg1_gid) return a->seg1_gid < b->seg1_gid ? -1 : 1;
    if (a->seg2_gid != b->seg2_gid) return a->seg2_gid < b->seg2_gid ? -1 : 1;
    if (a->t1 != b->t1) return a->t1 < b->t1 ? -1 : 1;
    return (a->t2 > b->t2) - (a->t2 < b->t2);
}

tn_status tn_crosslinks_insert(tn_system *sys, const tn_neigh *nl, const tn_cl_insert_options *o,
                               tn_cl_insert_report *rep)
{
    memset(rep, 0, sizeof *rep);
    tn_crosslink_set *set = &sys->crosslinks;
    if (o->param < 0 || o->param >= set->n_params) return tn_error(TN_ERR_INPUT, "insertion: no CL parameter set %d", o->param);
    if (!(o->linear_density >= 0 && o->tolerance > 0 && o->gap > 0))
        return tn_error(TN_ERR_INPUT, "insertion: density %g 1/A must be >= 0, tolerance %g A and gap %g A > 0",
                        o->linear_density, o->tolerance, o->gap);
    if (o->linear_density > TN_CL_MAX_LINEAR_DENSITY)
        return tn_error(TN_ERR_INPUT, "insertion: n_CL = %g /nm is beyond %g /nm (one CL end per %g A of tube; the "
                                      "dissertation's films use 0.1-2.5 /nm)",
                        10 * o->linear_density, 10 * TN_CL_MAX_LINEAR_DENSITY, 1 / TN_CL_MAX_LINEAR_DENSITY);
    const int ns = nl->n_segments;
    if (ns == 0) return tn_error(TN_ERR_INPUT, "insertion: the sample has no segments");
    /* cumulative segment lengths: segments drawn uniformly in tube length */
    double *cum = malloc((size_t)ns * sizeof *cum), total = 0.0;
    if (!cum) return tn_error(TN_ERR_NOMEM, "insertion");
    for (int s = 0; s < ns; s++) {
        total += sys->length0[nl->segment_node[s]];
        cum[s] = total;
    }
    rep->target = lround(total * o->linear_density / 2.0); /* N_CL = N_T L_T n_CL / 2 */
    long max_attempts = o->max_attempts > 0 ? o->max_attempts : 2000 * (rep->target + 1);
    const tn_cl_params *params = &set->params[o->param];
    const int n_before = set->n;
    long since_last = 0; /* attempts since the last insertion: a stalled insertion stops */
    for (long attempt = 0; rep->inserted < rep->target && attempt < max_attempts && since_last < TN_CL_STALL_ATTEMPTS;
         attempt++, since_last++) {
        rep->attempts++;
        double u[4];
        /* keyed also by the CLs already present: a second insertion into a cross-linked sample (another
         * preset, the same seed) does not retrace the first one's points (0 for a first insertion) */
        tn_rng_uniform4(o->seed, TN_RNG_CROSSLINK, (uint64_t)attempt, (uint64_t)n_before, u);
        double pick = u[0] * total;
        int lo = 0, hi = ns - 1;
        while (lo < hi) {
            int mid = (lo + hi) / 2;
            if (cum[mid] < pick) lo = mid + 1;
            else hi = mid;
        }
        const int s = lo, a1 = nl->segment_node[s], a2 = sys->next[a1];
        const int n_partners = nl->offset[s + 1] - nl->offset[s];
        if (n_partners == 0) continue;
        const int j = nl->partner[nl->offset[s] + (int)(u[1] * n_partners)], b1 = nl->segment_node[j], b2 = sys->next[b1];
        if (sys->tube[a1] == sys->tube[b1] && tn_system_index_distance(sys, a1, b1) <= 5) continue;
        /* unwrapped node positions around a1 */
        double x[4][3];
        const int nodes[4] = {a1, a2, b1, b2};
        for (int n = 0; n < 4; n++) {
            double d[3];
            for (int k = 0; k < 3; k++) d[k] = sys->pos[nodes[n]][k] - sys->pos[a1][k];
            tn_box_min_image(&sys->box, d);
            for (int k = 0; k < 3; k++) x[n][k] = sys->pos[a1][k] + d[k];
        }
        double t1 = u[2], p1[3];
        for (int k = 0; k < 3; k++) p1[k] = x[0][k] + t1 * (x[1][k] - x[0][k]);
        double t2 = closest_t(x[2], x[3], p1), grad[4][3];
        double r = tn_cl_bond_length(params, sys->types[sys->type[a1]].radius, sys->types[sys->type[b1]].radius, x[0], x[1],
                                     x[2], x[3], t1, t2, grad);
        if (r < 0.0 || fabs(r - o->gap) > o->tolerance || r >= params->r_cut) continue;
        tn_crosslink cl = {.seg1_gid = sys->gid[a1], .seg2_gid = sys->gid[b1], .t1 = t1, .t2 = t2, .param = o->param,
                           .broken = 0, .break_step = -1};
        tn_status st = tn_crosslinks_add(set, &cl);
        if (st != TN_OK) {
            free(cum);
            return st;
        }
        rep->inserted++;
        since_last = -1;
    }
    free(cum);
    /* the new CLs in node order: the force term then reads the nodes of consecutive CLs from nearby memory
     * (random order cost a cache miss per node: 2.6 million nodes hold 62 MB of positions) */
    if (set->n > n_before + 1) qsort(set->items + n_before, (size_t)(set->n - n_before), sizeof *set->items, compare_crosslinks);
    rep->reached = rep->inserted >= rep->target;
    rep->linear_density = total > 0 ? 2.0 * rep->inserted / total : 0.0;
    rep->volume_density = rep->inserted / tn_box_volume(&sys->box);
    double R = sys->n_types ? sys->types[0].radius : 1.0;
    rep->degree = rep->linear_density / (2.0 * TN_PI * R * tn_surface_density());
    return TN_OK;
}

tn_status tn_crosslinks_insert_all(tn_system *sys, const tn_cl_insert_options *o, tn_cl_insert_report *rep)
{
    if (sys->n_types < 1) return tn_error(TN_ERR_INPUT, "CL insertion: the sample has no tubes");
    if (o->param < 0 || o->param >= sys->crosslinks.n_params)
        return tn_error(TN_ERR_INPUT, "CL insertion: parameter set %d does not exist", o->param);
    double longest = 0, radius = 0;
    for (int i = 0; i < sys->n_nodes; i++) longest = fmax(longest, sys->length0[i]);
    for (int t = 0; t < sys->n_types; t++) radius = fmax(radius, sys->types[t].radius);
    tn_neigh nl;
    TN_TRY(tn_neigh_init(&nl, 1.25 * longest + 2 * radius + o->gap + o->tolerance + 1.0, 0.0, 5));
    const int n_before = sys->crosslinks.n;
    tn_status st = tn_neigh_build(&nl, sys);
    if (st == TN_OK) st = tn_crosslinks_insert(sys, &nl, o, rep);
    tn_neigh_destroy(&nl);
    if (st != TN_OK) return st;
    const tn_cl_params *p = &sys->crosslinks.params[o->param];
    double excess = 0.0;
    long n_new = 0;
    for (int m = n_before; m < sys->crosslinks.n; m++) {
        double r = tn_crosslink_length(sys, m);
        if (r < 0) continue;
        excess += tn_cl_potential(p, r, NULL) + p->eps0;
        n_new++;
    }
    rep->excess_energy = n_new ? excess / n_new : 0.0;
    return TN_OK;
}
