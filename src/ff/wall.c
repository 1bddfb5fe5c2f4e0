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
    tn_wall_params p;
    tn_system *sys;
    int node_energy, threads;
    double (*sums)[2]; /* (threads) energy and W_aa of each thread's nodes */
    size_t cap_sums;
} wall_data;

/* On every thread of a region (or alone): this thread's share of the nodes. */
static void wall_body(tn_term *self)
{
    const wall_data *w = self->data;
    const tn_wall_params *p = &w->p;
    tn_system *sys = w->sys;
    const int a = p->axis;
    int lo, hi; /* the share of the owned nodes and ghosts every body has (ghosts feel no wall) */
    tn_thread_range(sys->n_nodes + sys->n_ghost, &lo, &hi);
    if (hi > sys->n_nodes) hi = sys->n_nodes;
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

static tn_status wall_begin(tn_term *self, tn_system *sys, const struct tn_neigh *neigh, const tn_ff_request *request,
                            int *threads)
{
    (void)neigh;
    wall_data *w = self->data;
    w->threads = tn_num_threads(); /* the most a region shared with other terms may have */
    *threads = sys->n_nodes >= TN_PAR_MIN_STREAM ? w->threads : 1;
    TN_TRY(tn_reserve((void **)&w->sums, &w->cap_sums, (size_t)w->threads, sizeof *w->sums, "walls"));
    for (int t = 0; t < w->threads; t++) w->sums[t][0] = w->sums[t][1] = 0.0;
    w->sys = sys;
    w->node_energy = request->node_energy;
    return TN_OK;
}

static tn_status wall_end(tn_term *self, tn_system *sys, tn_term_result *result)
{
    (void)sys;
    const wall_data *w = self->data;
    double energy = 0.0, load = 0.0; /* the threads' sums in thread order */
    for (int t = 0; t < w->threads; t++) energy += w->sums[t][0], load += w->sums[t][1];
    result->energy = energy;
    for (int b = 0; b < 3; b++)
        for (int c = 0; c < 3; c++) result->virial[b][c] = 0.0;
    result->virial[w->p.axis][w->p.axis] = load;
    return TN_OK;
}

static void wall_destroy(tn_term *self)
{
    wall_data *w = self->data;
    if (w) free(w->sums);
    free(w);
    free(self);
}

tn_status tn_wall_create(const tn_wall_params *p, tn_term **term)
{
    if (p->axis < 0 || p->axis > 2 || !(p->hi > p->lo) || !(p->stiffness > 0) || !(p->range >= 0))
        return tn_error(TN_ERR_INPUT, "pistons: axis %d, walls %g..%g A, stiffness %g eV/A^3, range %g A", p->axis, p->lo,
                        p->hi, p->stiffness, p->range);
    tn_term *t = calloc(1, sizeof *t);
    wall_data *d = calloc(1, sizeof *d);
    if (!t || !d) {
        free(t);
        free(d);
        return tn_error(TN_ERR_NOMEM, "wall term");
    }
    d->p = *p;
    t->name = "wall";
    t->kind = TN_TERM_WALL;
    t->needs_neighbors = 0;
    t->compute = tn_term_compute_split;
    t->begin = wall_begin;
    t->body = wall_body;
    t->end = wall_end;
    t->body_splits = 1;
    t->destroy = wall_destroy;
    t->data = d;
    *term = t;
    return TN_OK;
}
