#include "ff/forcefield.h"
#include "core/util.h"
#include "core/error.h"
#include <stdlib.h>
#include <string.h>

/* Whether this call skips the slow term (an inner step without energies, once it was evaluated). */
static int skips_slow(const tn_forcefield *ff, const tn_ff_request *req)
{
    return !req->slow_step && !req->energy && !req->node_energy && ff->have_slow_result;
}

/* The slow term of multiple time stepping: the tubular vdW term where vdw_every > 1. */
static int is_slow(const tn_term *term, const tn_ff_request *req)
{
    return req->slow_every > 1 && term->kind == TN_TERM_VDW;
}

typedef struct {
    double (*force)[3];
    double (*slow_force)[3];
    double k;
} slow_add;

static void add_slow_forces(void *arg, int lo, int hi)
{
    const slow_add *s = arg;
    for (int i = lo; i < hi; i++)
        for (int a = 0; a < 3; a++) s->force[i][a] += s->k * s->slow_force[i][a];
}

/* The slow term of multiple time stepping (impulse r-RESPA, Tuckerman et al. 1992): on a slow step its
 * forces go to sys->force times k (the velocity kicks of the step's two half kicks then carry the impulse
 * k dt F_slow of the k steps it stands for); on an inner step none. Evaluated into a buffer of its own
 * (sys->force points there meanwhile), so the other terms' sums are those of a plain call. */
static tn_status compute_slow(tn_forcefield *ff, tn_term *term, tn_system *sys, const struct tn_neigh *neigh,
                              const tn_ff_request *req, tn_term_result *r)
{
    const int n = sys->n_nodes + sys->n_ghost;
    if (skips_slow(ff, req)) {
        *r = ff->slow_result; /* an inner step: no forces; the energy and virial of the last evaluation */
        return TN_OK;
    }
    TN_TRY(tn_reserve((void **)&ff->slow_force, &ff->cap_slow_force, (size_t)n + 1, sizeof *ff->slow_force,
                      "slow forces"));
    if (n > 0) memset(ff->slow_force, 0, (size_t)n * sizeof *ff->slow_force);
    double(*force)[3] = sys->force;
    sys->force = ff->slow_force;
    tn_status st = term->compute(term, sys, neigh, req, r);
    sys->force = force;
    TN_TRY(st);
    ff->slow_result = *r;
    ff->have_slow_result = 1;
    if (req->slow_step) {
        slow_add add = {force, ff->slow_force, req->slow_every};
        tn_parallel_ranges(n, TN_PAR_MIN_STREAM, add_slow_forces, &add);
    }
    return TN_OK;
}

typedef struct {
    tn_system *sys;
    int node_energy;
} zero_call;

static void zero_forces(void *arg, int lo, int hi)
{
    const zero_call *z = arg;
    memset(z->sys->force + lo, 0, (size_t)(hi - lo) * sizeof *z->sys->force);
    if (z->node_energy) memset(z->sys->node_energy + lo, 0, (size_t)(hi - lo) * sizeof *z->sys->node_energy);
}

static void term_body(void *arg)
{
    tn_term *term = arg;
    term->body(term);
}

tn_status tn_term_compute_split(tn_term *self, tn_system *sys, const struct tn_neigh *neigh,
                                const tn_ff_request *request, tn_term_result *result)
{
    int threads = 1;
    TN_TRY(self->begin(self, sys, neigh, request, &threads));
    tn_parallel(threads, term_body, self);
    return self->end(self, sys, result);
}

/* Terms whose parallel parts share one region: their indices, the time each begin took, and (the master
 * thread's clock) when each body was done; the clearing of the forces before the bodies (each thread its
 * share) where no term ran before, and the caller's node work after them in the call's last region. */
typedef struct {
    tn_forcefield *ff;
    int count;
    int index[TN_FF_MAX_TERMS];
    double begin_seconds[TN_FF_MAX_TERMS], done[TN_FF_MAX_TERMS];
    int n;               /* nodes, ghosts included */
    const zero_call *zero; /* NULL: the forces are already cleared */
    tn_ff_node_work *work; /* NULL: none in this region */
} term_group;

static void group_bodies(void *arg)
{
    term_group *g = arg;
    int lo, hi;
    tn_thread_range(g->n, &lo, &hi);
    if (g->zero && hi > lo) zero_forces((void *)g->zero, lo, hi);
    for (int k = 0; k < g->count; k++) {
        tn_term *term = g->ff->terms[g->index[k]];
        term->body(term);
        if (tn_thread_index() == 0) g->done[k] = tn_wall_time();
    }
    if (g->work) {
        const double t0 = tn_wall_time();
        g->work->after(g->work->arg, lo, hi);
        if (tn_thread_index() == 0) g->work->after_seconds = tn_wall_time() - t0;
    }
}

/* A term's result into the sums (and, with a mask, the masked energy of its per-node split). */
static void add_result(tn_forcefield *ff, const tn_system *sys, const unsigned char *mask, int t, double *masked_so_far)
{
    const tn_term_result *r = &ff->results[t];
    const int n = sys->n_nodes + sys->n_ghost;
    if (mask) { /* ghosts too: their shares of node energy are their owners' (summed over processes) */
        double sum = 0.0;
        for (int i = 0; i < n; i++)
            if (mask[i]) sum += sys->node_energy[i];
        ff->masked_energy[ff->terms[t]->kind] += sum - *masked_so_far;
        *masked_so_far = sum;
    }
    ff->energy[ff->terms[t]->kind] += r->energy;
    ff->potential_energy += r->energy;
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) ff->virial[a][b] += r->virial[a][b];
}

/* The bodies of the group's terms in one region, then their ends in term order. The time split: a term
 * is charged its begin, end and the master thread's time in its body (the last one the join too). */
static tn_status run_group(term_group *g, tn_system *sys)
{
    if (g->count == 0) return TN_OK;
    tn_forcefield *ff = g->ff;
    const double t0 = tn_wall_time();
    tn_parallel(tn_num_threads(), group_bodies, g);
    /* the last term is charged the join too, not the master's node work */
    g->done[g->count - 1] = tn_wall_time() - (g->work ? g->work->after_seconds : 0.0);
    g->zero = NULL;
    tn_status status = TN_OK;
    for (int k = 0; k < g->count; k++) {
        const int t = g->index[k];
        tn_term *term = ff->terms[t];
        const double te = tn_wall_time();
        tn_status st = term->end(term, sys, &ff->results[t]);
        ff->seconds[term->kind] += g->begin_seconds[k] + (g->done[k] - (k ? g->done[k - 1] : t0)) + tn_wall_time() - te;
        if (st == TN_OK && status == TN_OK) add_result(ff, sys, NULL, t, NULL);
        if (status == TN_OK) status = st;
    }
    g->count = 0;
    return status;
}

const char *tn_term_kind_name(tn_term_kind kind)
{
    static const char *names[TN_TERM_KIND_COUNT] = {"stretch", "bend", "vdw", "crosslink", "wall"};
    return kind < TN_TERM_KIND_COUNT ? names[kind] : "unknown";
}

void tn_forcefield_init(tn_forcefield *ff) { memset(ff, 0, sizeof *ff); }

tn_status tn_forcefield_add(tn_forcefield *ff, tn_term *term)
{
    if (ff->n_terms == TN_FF_MAX_TERMS) {
        term->destroy(term);
        return tn_error(TN_ERR_STATE, "too many force terms (at most %d)", TN_FF_MAX_TERMS);
    }
    ff->terms[ff->n_terms++] = term;
    return TN_OK;
}

void tn_forcefield_destroy(tn_forcefield *ff)
{
    for (int t = 0; t < ff->n_terms; t++) ff->terms[t]->destroy(ff->terms[t]);
    free(ff->slow_force);
    memset(ff, 0, sizeof *ff);
}

int tn_forcefield_needs_neighbors(const tn_forcefield *ff)
{
    for (int t = 0; t < ff->n_terms; t++)
        if (ff->terms[t]->needs_neighbors) return 1;
    return 0;
}

int tn_forcefield_reads_neighbors(const tn_forcefield *ff, const tn_ff_request *request)
{
    for (int t = 0; t < ff->n_terms; t++)
        if (ff->terms[t]->needs_neighbors && !(is_slow(ff->terms[t], request) && skips_slow(ff, request))) return 1;
    return 0;
}

int tn_forcefield_has_kind(const tn_forcefield *ff, tn_term_kind kind)
{
    for (int t = 0; t < ff->n_terms; t++)
        if (ff->terms[t]->kind == kind) return 1;
    return 0;
}

/* The forces cleared where the first region to write them did not (a term computed on its own comes first). */
static void clear_forces(term_group *g)
{
    if (!g->zero) return;
    tn_parallel_ranges(g->n, TN_PAR_MIN_STREAM, zero_forces, (void *)g->zero);
    g->zero = NULL;
}

tn_status tn_forcefield_compute(tn_forcefield *ff, tn_system *sys, const struct tn_neigh *neigh,
                                const tn_ff_request *request)
{
    return tn_forcefield_compute_then(ff, sys, neigh, request, NULL);
}

tn_status tn_forcefield_compute_then(tn_forcefield *ff, tn_system *sys, const struct tn_neigh *neigh,
                                     const tn_ff_request *request, tn_ff_node_work *work)
{
    int n = sys->n_nodes + sys->n_ghost;
    const unsigned char *mask = request->energy ? request->energy_mask : NULL;
    tn_ff_request req = *request;
    if (mask) req.node_energy = 1; /* the masked sums come from the per-node split */
    const zero_call zero = {sys, req.node_energy};
    /* Each thread clears its nodes in the first region (every loop after keeps them with it). */
    term_group group = {.ff = ff, .n = n, .zero = &zero};
    if (work) work->after_seconds = 0.0;
    memset(ff->energy, 0, sizeof ff->energy);
    memset(ff->masked_energy, 0, sizeof ff->masked_energy);
    memset(ff->virial, 0, sizeof ff->virial);
    ff->potential_energy = 0.0;
    double masked_so_far = 0.0; /* node energies accumulate over the terms */
    /* Consecutive terms with a split compute whose parallel parts want threads share one region (not with a
     * mask: it reads each term's node energies in turn; not the slow term, evaluated into a buffer of its own). */
    for (int t = 0; t < ff->n_terms; t++) {
        tn_term *term = ff->terms[t];
        tn_term_result *r = &ff->results[t];
        memset(r, 0, sizeof *r);
        double t0 = tn_wall_time(), begin_seconds = 0.0;
        if (!mask && term->begin && !is_slow(term, &req)) {
            int threads = 1;
            TN_TRY(term->begin(term, sys, neigh, &req, &threads));
            begin_seconds = tn_wall_time() - t0;
            if (threads > 1 || (term->body_splits && group.count > 0)) {
                group.index[group.count] = t;
                group.begin_seconds[group.count++] = begin_seconds;
                continue;
            }
            TN_TRY(run_group(&group, sys));
            clear_forces(&group);
            t0 = tn_wall_time();
            tn_parallel(1, term_body, term); /* on its own: one thread, no region */
            TN_TRY(term->end(term, sys, r));
        } else {
            /* an inner step's slow term adds no forces: the group goes on past it */
            if (!(is_slow(term, &req) && skips_slow(ff, &req))) {
                TN_TRY(run_group(&group, sys));
                clear_forces(&group);
            }
            t0 = tn_wall_time();
            if (is_slow(term, &req))
                TN_TRY(compute_slow(ff, term, sys, neigh, &req, r));
            else
                TN_TRY(term->compute(term, sys, neigh, &req, r));
        }
        ff->seconds[term->kind] += begin_seconds + tn_wall_time() - t0;
        add_result(ff, sys, mask, t, &masked_so_far);
    }
    if (group.count > 0) {
        group.work = work; /* the last region: the node work joins it */
        return run_group(&group, sys);
    }
    clear_forces(&group); /* no term wrote forces */
    if (work) {
        const double t0 = tn_wall_time();
        tn_parallel_ranges(n, work->min_parallel, work->after, work->arg);
        work->after_seconds = tn_wall_time() - t0;
    }
    return TN_OK;
}
