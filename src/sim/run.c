#include "sim/run.h"
#include "core/error.h"
#include "core/util.h"
#include "parallel/domain.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static int due(const tn_observer *o, long step, long last_step, double now)
{
    if (o->every > 0 && (step - o->offset) % o->every == 0) return 1;
    if (o->at_end && step == last_step) return 1;
    return o->every_seconds > 0 && now - o->last_call >= o->every_seconds;
}

/* A non-finite total energy names its term: the dynamics blew up. */
static tn_status check_finite(const tn_run *r)
{
    if (isfinite(r->row.total)) return TN_OK;
    const char *term = "kinetic";
    for (int k = 0; k < TN_TERM_KIND_COUNT; k++)
        if (!isfinite(r->row.energy[k])) term = tn_term_kind_name((tn_term_kind)k);
    return tn_error(TN_ERR_NUMERIC, "the total energy is not finite at step %ld (the %s energy): the dynamics blew up",
                    r->sys->step, term);
}

static void collect(tn_run *r)
{
    tn_thermo_collect(r->md, r->sys, &r->row);
    r->row_step = r->sys->step;
}

/* Energies of the current state without touching valid forces (they stay bit-identical). */
static tn_status start_energies(tn_run *r, tn_ff_request request)
{
    tn_md *md = r->md;
    tn_system *sys = r->sys;
    const tn_ff_request saved = md->request;
    md->request = request;
    md->request.energy = 1;
    tn_status st;
    if (md->forces_valid && md->domain) {
        /* the decomposition first (the forces travel with their nodes), so the copy below stays in place; the
         * first step then decomposes anew, as the run that wrote the checkpoint did after writing it */
        TN_TRY(tn_md_redecompose(md, sys));
    }
    if (md->forces_valid) {
        size_t bytes = (size_t)sys->n_nodes * sizeof *sys->force;
        double(*copy)[3] = malloc(bytes ? bytes : 1);
        if (!copy) return tn_error(TN_ERR_NOMEM, "run: force copy of %d nodes", sys->n_nodes);
        memcpy(copy, sys->force, bytes);
        st = tn_md_compute_forces(md, sys);
        memcpy(sys->force, copy, bytes);
        free(copy);
        if (md->domain) md->exchange_pending = 1;
    } else {
        st = tn_md_compute_forces(md, sys);
    }
    md->request = saved;
    if (st != TN_OK) return st;
    collect(r);
    r->initial_total = r->row.total;
    return check_finite(r);
}

tn_status tn_run_steps(tn_md *md, tn_system *sys, const tn_run_options *o, tn_observer *const *obs, int n,
                       tn_run *report)
{
    tn_run r;
    memset(&r, 0, sizeof r);
    r.md = md, r.sys = sys, r.first_step = sys->step, r.last_step = o->last_step, r.row_step = -1;
    r.total_nodes = md->domain ? tn_comm_sum_long(tn_domain_comm(md->domain), sys->n_nodes) : sys->n_nodes;
    r.initial_total = NAN;
    /* energies, virial and per-node energies only where an observer asks (an experiment's energy mask stays) */
    const tn_ff_request base = {.energy_mask = md->request.energy_mask};
    const tn_ff_request entry = md->request;
    tn_ff_request begin_needs = base;
    for (int k = 0; k < n; k++) begin_needs.node_energy |= obs[k]->needs.node_energy, begin_needs.virial |= obs[k]->needs.virial;
    tn_status st = TN_OK;
    if (o->start_energies) st = start_energies(&r, begin_needs);
    r.wall_start = tn_wall_time();
    memcpy(r.term_seconds0, md->ff->seconds, sizeof r.term_seconds0);
    r.neigh_seconds0 = md->neigh_seconds, r.step_seconds0 = md->step_seconds;
    for (int k = 0; k < n; k++) obs[k]->last_call = r.wall_start;
    for (int k = 0; k < n && st == TN_OK; k++)
        if (obs[k]->begin) st = obs[k]->begin(obs[k], &r);
    while (st == TN_OK && sys->step < o->last_step) {
        const long next = sys->step + 1;
        const double now = tn_wall_time();
        tn_ff_request request = base;
        unsigned char calls[64], *call = n <= 64 ? calls : malloc((size_t)n);
        if (!call) {
            st = tn_error(TN_ERR_NOMEM, "run: %d observers", n);
            break;
        }
        for (int k = 0; k < n; k++) {
            call[k] = (unsigned char)due(obs[k], next, o->last_step, now);
            if (call[k]) {
                request.energy |= obs[k]->needs.energy;
                request.virial |= obs[k]->needs.virial;
                request.node_energy |= obs[k]->needs.node_energy;
            }
        }
        md->request = request;
        st = tn_md_step(md, sys);
        md->request = base;
        if (st == TN_OK && request.energy) {
            collect(&r);
            st = check_finite(&r);
        }
        for (int k = 0; k < n && st == TN_OK; k++)
            if (call[k]) {
                obs[k]->last_call = now;
                if (obs[k]->observe) st = obs[k]->observe(obs[k], &r);
            }
        if (call != calls) free(call);
    }
    md->request = entry;
    for (int k = 0; k < n && st == TN_OK; k++)
        if (obs[k]->end) st = obs[k]->end(obs[k], &r);
    if (report) *report = r;
    return st;
}

tn_run_time_split tn_run_times(const tn_run *run)
{
    tn_run_time_split t;
    double forces = 0.0;
    for (int k = 0; k < TN_TERM_KIND_COUNT; k++) {
        t.term[k] = run->md->ff->seconds[k] - run->term_seconds0[k];
        forces += t.term[k];
    }
    t.neighbour = run->md->neigh_seconds - run->neigh_seconds0;
    t.total = run->md->step_seconds - run->step_seconds0;
    t.integrator = t.total - forces - t.neighbour;
    if (t.integrator < 0) t.integrator = 0; /* clock granularity */
    t.imbalance = 1.0;
    if (run->md->domain) {
        const tn_comm *comm = tn_domain_comm(run->md->domain);
        double mean = forces;
        tn_comm_sum(comm, &mean, 1);
        mean /= comm->size;
        const double most = tn_comm_max(comm, forces);
        t.imbalance = mean > 0 ? most / mean : 1.0;
    }
    return t;
}

tn_status tn_run_whole(const tn_run *run, const tn_system **whole) { return tn_md_whole(run->md, run->sys, whole); }

int tn_run_writes(const tn_run *run) { return tn_md_writes(run->md); }

tn_status tn_run_agree(const tn_run *run, tn_status st) { return tn_md_agree(run->md, st); }
