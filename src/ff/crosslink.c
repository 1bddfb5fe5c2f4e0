#include "ff/crosslink.h"
#include "core/error.h"
#include "ff/crosslink_bond.h"
#include "ff/term_scratch.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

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

enum { CL_CHUNK = 64 }; /* CLs per partial sum */

/* A thread's CLs broken in this call and its lowest degenerate CL (n_cl if none). */
typedef struct {
    long broken;
    int worst;
} cl_counts;

struct crosslink_data;
/* One force call: what its part on the threads needs. */
typedef struct {
    tn_system *sys;
    struct crosslink_data *d;
    const tn_ff_request *request;
    int n, n_cl, n_blocks;
    int threads; /* asked for: 1 runs the CLs alone, straight into sys->force */
    int team;    /* that ran */
} cl_pass;

/* Scratch of the term: per-thread force buffers and counts, and the block sums of energy and virial. */
typedef struct crosslink_data {
    cl_pass pass;
    double *thread_force; /* (threads * n * 3) */
    size_t cap_force;
    cl_counts *thread_counts; /* (threads) */
    size_t cap_counts;
    tn_block_sum *blocks;
    size_t cap_blocks;
} crosslink_data;

/* CL m of length r (gradient grad, nodes at x; potential phi and dphi/dr) into force and the block sums;
 * marks it broken past r_c. */
static void crosslink_apply(tn_system *sys, int m, double r, double phi, double dphi, const int nodes[4],
                            const double x[4][3], const double grad[4][3], const tn_ff_request *request,
                            double (*force)[3], tn_block_sum *sum, long *broken)
{
    tn_crosslink *cl = &sys->crosslinks.items[m];
    const tn_cl_params *p = &sys->crosslinks.params[cl->param];
    if (r >= p->r_cut) { /* Section 2.2: a CL breaks when its length passes r_c */
        cl->broken = 1;
        cl->break_step = sys->step;
        for (int k = 0; k < 3; k++) cl->break_pos[k] = 0.25 * (x[0][k] + x[1][k] + x[2][k] + x[3][k]);
        (*broken)++;
        return;
    }
    for (int n = 0; n < 4; n++) {
        double f[3] = {-dphi * grad[n][0], -dphi * grad[n][1], -dphi * grad[n][2]};
        for (int k = 0; k < 3; k++) force[nodes[n]][k] += f[k];
        if (request->virial) {
            double d[3] = {x[n][0] - x[0][0], x[n][1] - x[0][1], x[n][2] - x[0][2]};
            tn_virial_add(sum->virial, d, f);
        }
        if (request->node_energy) sys->node_energy[nodes[n]] += 0.25 * phi; /* serial blocks only */
    }
    sum->energy += phi;
}

/* The CLs of one block into force (n x 3) and its sums; a CL whose length passed r_c is marked broken.
 * The unbroken CLs go TN_CL_LANES at a time through the bond length (its roots and divisions form one long
 * chain of dependent operations: several chains side by side keep the pipeline busy), in CL order as one
 * by one. Returns the index of a CL with degenerate geometry, or -1. */
static int crosslink_block(tn_system *sys, int lo, int hi, const tn_ff_request *request, double (*force)[3],
                           tn_block_sum *sum, long *broken)
{
    tn_crosslink_set *set = &sys->crosslinks;
    for (int m = lo; m < hi;) {
        int idx[TN_CL_LANES], nodes[TN_CL_LANES][4], found = 0, bad = -1;
        double x[TN_CL_LANES][4][3], grad[TN_CL_LANES][4][3], r[TN_CL_LANES];
        for (; m < hi && found < TN_CL_LANES; m++) {
            const tn_crosslink *cl = &set->items[m];
            if (cl->broken) continue;
            if (!cl_geometry(sys, cl, nodes[found], x[found])) {
                bad = m; /* after the ones before it */
                break;
            }
            idx[found++] = m;
        }
        const tn_cl_params *p[TN_CL_LANES];
        const double *xs[TN_CL_LANES];
        double R1[TN_CL_LANES], R2[TN_CL_LANES], t1[TN_CL_LANES], t2[TN_CL_LANES];
        for (int k = 0; k < found; k++) {
            const tn_crosslink *cl = &set->items[idx[k]];
            p[k] = &set->params[cl->param];
            R1[k] = sys->types[sys->type[nodes[k][0]]].radius;
            R2[k] = sys->types[sys->type[nodes[k][2]]].radius;
            t1[k] = cl->t1;
            t2[k] = cl->t2;
            xs[k] = &x[k][0][0];
        }
        if (found > 0) tn_cl_bond_lengths(found, p, R1, R2, xs, t1, t2, grad, r);
        double phi[TN_CL_LANES], dphi[TN_CL_LANES]; /* the batch's potentials together: their exponentials overlap */
        for (int k = 0; k < found; k++) {
            dphi[k] = 0.0;
            phi[k] = r[k] >= 0.0 ? tn_cl_potential(p[k], r[k], &dphi[k]) : 0.0;
        }
        for (int k = 0; k < found; k++) {
            if (r[k] < 0.0) return idx[k];
            crosslink_apply(sys, idx[k], r[k], phi[k], dphi[k], nodes[k], (const double(*)[3])x[k],
                            (const double(*)[3])grad[k], request, force, sum, broken);
        }
        if (bad >= 0) return bad;
    }
    return -1;
}

/* The CLs on one thread, straight into sys->force, in chunk order; stops at a degenerate CL. */
static void crosslink_alone(cl_pass *pass)
{
    crosslink_data *d = pass->d;
    const int n_cl = pass->n_cl;
    long broken = 0;
    int bad = -1;
    for (int b = 0; b < pass->n_blocks && bad < 0; b++) {
        d->blocks[b] = (tn_block_sum){0};
        int hi = (b + 1) * CL_CHUNK < n_cl ? (b + 1) * CL_CHUNK : n_cl;
        bad = crosslink_block(pass->sys, b * CL_CHUNK, hi, pass->request, pass->sys->force, &d->blocks[b], &broken);
    }
    d->thread_counts[0] = (cl_counts){broken, bad >= 0 ? bad : n_cl};
    pass->team = 1;
}

/* On every thread of a region: the CLs in chunks, each thread into a force buffer of its own, then the
 * buffers reduced in thread order. */
static void crosslink_body(tn_term *self)
{
    cl_pass *pass = &((crosslink_data *)self->data)->pass;
    if (pass->threads == 1) {
        crosslink_alone(pass);
        return;
    }
    crosslink_data *d = pass->d;
    tn_system *sys = pass->sys;
    const int n = pass->n, n_cl = pass->n_cl, tid = tn_thread_index(), team = tn_team_size();
    double(*force)[3] = (double(*)[3])(d->thread_force + (size_t)tid * n * 3);
    memset(force, 0, (size_t)n * sizeof *force);
    long broken = 0;
    int worst = n_cl;
#pragma omp for schedule(static) nowait
    for (int b = 0; b < pass->n_blocks; b++) {
        d->blocks[b] = (tn_block_sum){0};
        int hi = (b + 1) * CL_CHUNK < n_cl ? (b + 1) * CL_CHUNK : n_cl;
        int m = crosslink_block(sys, b * CL_CHUNK, hi, pass->request, force, &d->blocks[b], &broken);
        if (m >= 0 && m < worst) worst = m;
    }
    d->thread_counts[tid] = (cl_counts){broken, worst};
    if (tid == 0) pass->team = team;
#pragma omp barrier
#pragma omp for schedule(static) nowait /* the region's end waits */
    for (int i = 0; i < n; i++)
        for (int t = 0; t < team; t++)
            for (int k = 0; k < 3; k++) sys->force[i][k] += d->thread_force[((size_t)t * n + i) * 3 + k];
}

static tn_status crosslink_begin(tn_term *self, tn_system *sys, const struct tn_neigh *neigh,
                                 const tn_ff_request *request, int *threads)
{
    (void)neigh;
    crosslink_data *d = self->data;
    const int n_cl = sys->crosslinks.n, n = sys->n_nodes + sys->n_ghost, n_blocks = (n_cl + CL_CHUNK - 1) / CL_CHUNK;
    TN_TRY(tn_reserve((void **)&d->blocks, &d->cap_blocks, (size_t)n_blocks + 1, sizeof *d->blocks, "cross-links"));
    /* Energy and virial summed per chunk of 64 CLs in chunk order: the same for any thread count.
     * Threads each add forces into a buffer of their own, reduced in thread order. */
    /* Threads where the CLs outweigh the thread buffers (about a tenth of a CL's cost per node to clear and
     * reduce): a film of 1,302 nodes and 630 CLs, not 50,000 CLs in 2.6 million nodes; and at least 8
     * chunks (512 CLs, about a hundred microseconds) in a system of TN_PAR_MIN_NODES, more than the cost of
     * waking the threads (a pullout bundle of a hundred nodes stays on one thread). */
    *threads = n_blocks >= 8 && n >= TN_PAR_MIN_NODES && 10L * n_cl >= n && !request->node_energy ? tn_num_threads() : 1;
    TN_TRY(tn_reserve((void **)&d->thread_counts, &d->cap_counts, (size_t)*threads, sizeof *d->thread_counts,
                      "cross-link thread counts"));
    if (*threads > 1)
        TN_TRY(tn_reserve((void **)&d->thread_force, &d->cap_force, (size_t)*threads * n * 3, sizeof(double),
                          "cross-link thread forces"));
    d->pass = (cl_pass){sys, d, request, n, n_cl, n_blocks, *threads, 1};
    return TN_OK;
}

static tn_status crosslink_end(tn_term *self, tn_system *sys, tn_term_result *result)
{
    crosslink_data *d = self->data;
    tn_crosslink_set *set = &sys->crosslinks;
    const cl_pass *pass = &d->pass;
    long broken = 0;
    int worst = pass->n_cl;
    for (int t = 0; t < pass->team; t++) {
        broken += d->thread_counts[t].broken;
        if (d->thread_counts[t].worst < worst) worst = d->thread_counts[t].worst;
    }
    set->n_broken += broken;
    if (worst < pass->n_cl)
        return tn_error(TN_ERR_RANGE, "cross-link %d: degenerate geometry (segments from nodes %ld and %ld)", worst,
                        set->items[worst].seg1_gid, set->items[worst].seg2_gid);
    tn_block_sums_reduce(d->blocks, pass->n_blocks, result);
    return TN_OK;
}

static void crosslink_destroy(tn_term *self)
{
    crosslink_data *d = self->data;
    if (d) {
        free(d->thread_force);
        free(d->thread_counts);
        free(d->blocks);
        free(d);
    }
    free(self);
}

tn_status tn_crosslink_term_create(tn_term **term)
{
    tn_term *t = calloc(1, sizeof *t);
    crosslink_data *d = calloc(1, sizeof *d);
    if (!t || !d) {
        free(t);
        free(d);
        return tn_error(TN_ERR_NOMEM, "cannot allocate the cross-link term");
    }
    t->data = d;
    t->name = "crosslink";
    t->kind = TN_TERM_CROSSLINK;
    t->compute = tn_term_compute_split;
    t->begin = crosslink_begin;
    t->body = crosslink_body;
    t->end = crosslink_end;
    t->destroy = crosslink_destroy;
    *term = t;
    return TN_OK;
}
