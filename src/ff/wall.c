#include "ff/wall.h"
#include "core/error.h"
#include "core/util.h"
#include <math.h>
#include <stdlib.h>

tn_wall_params tn_wall_default_params(int axis, double lo, double hi)
{
    return (tn_wall_params){.axis = axis, .lo = lo, .hi = hi, .stiffness = 1.0, .range = 1.0};
}

typedef struct {
    const tn_wall_params *p;
    tn_system *sys;
    int node_energy;
    double (*sums)[2]; /* per thread: energy and W_aa */
} wall_pass;

static void wall_nodes(void *arg, int lo, int hi)
{
    const wall_pass *w = arg;
    const tn_wall_params *p = w->p;
    tn_system *sys = w->sys;
    const int a = p->axis;
    double energy = 0.0, load = 0.0;
    for (int i = lo; i < hi; i++) {
        double reach = sys->types[sys->type[i]].radius + p->range;
        double share = 0.5 * (sys->length0[i] + (sys->prev[i] >= 0 ? sys->length0[sys->prev[i]] : 0.0));
        double x = sys->pos[i][a], f = 0.0, u = 0.0, arm = 0.0;
        double dl = x - p->lo, dh = p->hi - x;
        if (dl < reach) { /* lower wall pushes up */
            double pen = reach - dl;
            u += 0.5 * p->stiffness * share * pen * pen;
            f += p->stiffness * share * pen;
            arm += dl * p->stiffness * share * pen;
        }
        if (dh < reach) { /* upper wall pushes down */
            double pen = reach - dh;
            u += 0.5 * p->stiffness * share * pen * pen;
            f -= p->stiffness * share * pen;
            arm += dh * p->stiffness * share * pen;
        }
        if (u == 0.0) continue;
        sys->force[i][a] += f;
        if (w->node_energy) sys->node_energy[i] += u;
        energy += u;
        load += arm; /* W_aa = sum (distance from the wall) x (its force): the pistons' load */
    }
    w->sums[tn_thread_index()][0] = energy;
    w->sums[tn_thread_index()][1] = load;
}

static tn_status wall_compute(tn_term *self, tn_system *sys, const struct tn_neigh *neigh, const tn_ff_request *request,
                              tn_term_result *result)
{
    (void)neigh;
    const tn_wall_params *p = self->data;
    const int threads = tn_num_threads();
    double one[1][2] = {{0.0, 0.0}}, (*sums)[2] = threads > 1 ? tn_calloc((size_t)threads, sizeof *sums, "walls") : one;
    if (!sums) return TN_ERR_NOMEM;
    wall_pass w = {p, sys, request->node_energy, sums};
    tn_parallel_ranges(sys->n_nodes, TN_PAR_MIN_STREAM, wall_nodes, &w);
    double energy = 0.0, load = 0.0; /* the threads' sums in thread order */
    for (int t = 0; t < threads; t++) energy += sums[t][0], load += sums[t][1];
    if (sums != one) free(sums);
    result->energy = energy;
    for (int b = 0; b < 3; b++)
        for (int c = 0; c < 3; c++) result->virial[b][c] = 0.0;
    result->virial[p->axis][p->axis] = load;
    return TN_OK;
}

static void wall_destroy(tn_term *self)
{
    free(self->data);
    free(self);
}

tn_status tn_wall_create(const tn_wall_params *p, tn_term **term)
{
    if (p->axis < 0 || p->axis > 2 || !(p->hi > p->lo) || !(p->stiffness > 0) || !(p->range >= 0))
        return tn_error(TN_ERR_INPUT, "pistons: axis %d, walls %g..%g A, stiffness %g eV/A^3, range %g A", p->axis, p->lo,
                        p->hi, p->stiffness, p->range);
    tn_term *t = calloc(1, sizeof *t);
    tn_wall_params *d = malloc(sizeof *d);
    if (!t || !d) {
        free(t);
        free(d);
        return tn_error(TN_ERR_NOMEM, "wall term");
    }
    *d = *p;
    t->name = "wall";
    t->kind = TN_TERM_WALL;
    t->needs_neighbors = 0;
    t->compute = wall_compute;
    t->destroy = wall_destroy;
    t->data = d;
    *term = t;
    return TN_OK;
}
