#include "ff/wall.h"
#include "core/error.h"
#include "core/util.h"
#include <math.h>
#include <stdlib.h>

tn_wall_params tn_wall_default_params(int axis, double lo, double hi)
{
    return (tn_wall_params){.axis = axis, .lo = lo, .hi = hi, .stiffness = 1.0, .range = 1.0};
}

static tn_status wall_compute(tn_term *self, tn_system *sys, const struct tn_neigh *neigh, const tn_ff_request *request,
                              tn_term_result *result)
{
    (void)neigh;
    const tn_wall_params *p = self->data;
    const int a = p->axis, n = sys->n_nodes;
    double energy = 0.0, w = 0.0;
#pragma omp parallel for schedule(static) reduction(+ : energy, w) if (n >= TN_PAR_MIN_STREAM)
    for (int i = 0; i < n; i++) {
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
        if (request->node_energy) sys->node_energy[i] += u;
        energy += u;
        w += arm; /* W_aa = sum (distance from the wall) x (its force): the pistons' load */
    }
    result->energy = energy;
    for (int b = 0; b < 3; b++)
        for (int c = 0; c < 3; c++) result->virial[b][c] = 0.0;
    result->virial[a][a] = w;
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
