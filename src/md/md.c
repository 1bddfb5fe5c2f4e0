#include "md/md.h"
#include "core/constants.h"
#include "core/error.h"
#include "core/util.h"
#include "core/rng.h"
#include "parallel/domain.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stddef.h>

tn_md_params tn_md_default_params(void)
{
    tn_md_params p = {.dt = 0.005, .thermostat = 0, .target_temperature = 300.0, .tau = 1.0,
                      .barostat_axes = 0, .target_pressure = 0.0, .tau_p = 10.0, .compressibility = TN_EVA3_GPA,
                      .vdw_every = 1};
    return p;
}

double tn_md_recommended_dt(const tn_system *sys)
{
    double shortest = INFINITY;
    for (int i = 0; i < sys->n_nodes; i++)
        if (sys->next[i] >= 0 && sys->length0[i] < shortest) shortest = sys->length0[i];
    if (!isfinite(shortest)) return 0.005;
    /* Round down to two significant digits so logs show e.g. 2.4 fs, not 2.4999 fs. */
    double dt = 0.005 * shortest / 20.0 * (1.0 + 1e-6), scale = pow(10.0, floor(log10(dt)) - 1.0);
    return floor(dt / scale) * scale;
}

tn_status tn_md_init(tn_md *md, const tn_md_params *params, tn_forcefield *ff, tn_neigh *neigh)
{
    if (!(params->dt > 0.0) || !isfinite(params->dt))
        return tn_error(TN_ERR_INPUT, "time step %g ps must be positive", params->dt);
    if (params->thermostat && !(params->tau > 0.0 && params->target_temperature >= 0.0))
        return tn_error(TN_ERR_INPUT, "thermostat: tau %g ps must be > 0 and temperature %g K >= 0", params->tau,
                        params->target_temperature);
    if (params->barostat_axes && !(params->tau_p > 0.0 && params->compressibility > 0.0))
        return tn_error(TN_ERR_INPUT, "barostat: tau_p %g ps and compressibility %g A^3/eV must be > 0", params->tau_p,
                        params->compressibility);
    if (params->vdw_every < 0 || params->vdw_every > TN_MD_MAX_VDW_EVERY)
        return tn_error(TN_ERR_INPUT, "vdw every %d steps: it must be 1 to %d", params->vdw_every, TN_MD_MAX_VDW_EVERY);
    if (tn_forcefield_needs_neighbors(ff) && neigh == NULL)
        return tn_error(TN_ERR_STATE, "the force field needs a neighbour list");
    md->params = *params;
    md->ff = ff;
    md->neigh = neigh;
    md->request = (tn_ff_request){.energy = 1, .virial = 1, .node_energy = 0};
    md->drive = NULL;
    md->domain = NULL;
    md->local_mask = NULL;
    md->cap_local_mask = 0;
    md->drive_local = NULL;
    md->n_drive_local = 0;
    md->cap_drive_local = 0;
    md->drive_localized = NULL;
    md->drive_exchange = -1;
    md->exchange_pending = 0;
    md->forces_valid = 0;
    md->neigh_seconds = md->step_seconds = 0.0;
    return TN_OK;
}

/* Every process returns an error when any process had one (the others would wait for it in the next
 * exchange); the one that failed keeps its message. */
static tn_status agree(const tn_md *md, tn_status st)
{
    if (!md->domain) return st;
    if (tn_comm_any(tn_domain_comm(md->domain), st != TN_OK) && st == TN_OK)
        st = tn_error(TN_ERR_STATE, "stopped: another process failed (its message is on its standard error)");
    return st;
}

static tn_status localize_drive(tn_md *md, const tn_system *sys);

/* md->request with the multiple time stepping of params.vdw_every: a slow step where the step is a multiple. */
static tn_ff_request slow_request(const tn_md *md, const tn_system *sys)
{
    tn_ff_request request = md->request;
    request.slow_every = md->params.vdw_every > 1 ? md->params.vdw_every : 1;
    request.slow_step = request.slow_every > 1 && sys->step % request.slow_every == 0;
    return request;
}

/* Forces of a distributed run: ghosts (anew with migration when the list must be rebuilt anywhere, else
 * their positions), the terms, forces on ghosts back to their owners, the terms' sums over processes. */
static tn_status compute_forces_distributed(tn_md *md, tn_system *sys)
{
    tn_domain *dom = md->domain;
    const tn_comm *comm = tn_domain_comm(dom);
    const double t0 = tn_wall_time();
    /* without a list (no vdW) the ghosts are exchanged every step */
    const int rebuild = md->exchange_pending || tn_comm_any(comm, md->neigh ? tn_neigh_needs_build(md->neigh, sys) : 1);
    md->exchange_pending = 0;
    tn_status st = rebuild ? tn_domain_exchange(dom, sys) : tn_domain_forward(dom, sys);
    if (st == TN_OK && rebuild && md->neigh) st = tn_neigh_build(md->neigh, sys);
    md->neigh_seconds += tn_wall_time() - t0;
    TN_TRY(agree(md, st));
    tn_ff_request request = slow_request(md, sys);
    const int masked = request.energy && request.energy_mask;
    if (masked) { /* the whole sample's mask (by gid) on the owned nodes and the ghosts */
        const int n = sys->n_nodes + sys->n_ghost;
        st = tn_reserve((void **)&md->local_mask, &md->cap_local_mask, (size_t)n + 1, 1, "energy mask");
        for (int i = 0; st == TN_OK && i < n; i++) md->local_mask[i] = request.energy_mask[sys->gid[i]];
        TN_TRY(agree(md, st));
        request.energy_mask = md->local_mask;
    }
    TN_TRY(agree(md, tn_forcefield_compute(md->ff, sys, md->neigh, &request)));
    TN_TRY(tn_domain_reverse(dom, sys, request.node_energy || masked));
    if (request.energy || request.virial) { /* the sums of the forcefield, in its order, over processes */
        tn_forcefield *ff = md->ff;
        double v[10 * TN_FF_MAX_TERMS + TN_TERM_KIND_COUNT];
        for (int t = 0; t < ff->n_terms; t++) {
            v[10 * t] = ff->results[t].energy;
            memcpy(&v[10 * t + 1], ff->results[t].virial, sizeof ff->results[t].virial);
        }
        memcpy(&v[10 * ff->n_terms], ff->masked_energy, sizeof ff->masked_energy);
        tn_comm_sum(comm, v, 10 * ff->n_terms + (masked ? TN_TERM_KIND_COUNT : 0));
        if (masked) memcpy(ff->masked_energy, &v[10 * ff->n_terms], sizeof ff->masked_energy);
        memset(ff->energy, 0, sizeof ff->energy);
        memset(ff->virial, 0, sizeof ff->virial);
        ff->potential_energy = 0.0;
        for (int t = 0; t < ff->n_terms; t++) {
            tn_term_result *r = &ff->results[t];
            r->energy = v[10 * t];
            memcpy(r->virial, &v[10 * t + 1], sizeof r->virial);
            ff->energy[ff->terms[t]->kind] += r->energy;
            ff->potential_energy += r->energy;
            for (int a = 0; a < 3; a++)
                for (int b = 0; b < 3; b++) ff->virial[a][b] += r->virial[a][b];
        }
    }
    md->forces_valid = 1;
    /* the exchange may have moved driven nodes: the drive's local nodes anew for the temperature read next */
    return md->drive ? agree(md, localize_drive(md, sys)) : TN_OK;
}

tn_status tn_md_redecompose(tn_md *md, tn_system *sys)
{
    if (!md->domain) return TN_OK;
    const double t0 = tn_wall_time();
    tn_status st = tn_domain_exchange(md->domain, sys);
    if (st == TN_OK && md->neigh) st = tn_neigh_build(md->neigh, sys);
    md->neigh_seconds += tn_wall_time() - t0;
    md->exchange_pending = 0;
    return agree(md, st);
}

void tn_md_destroy(tn_md *md)
{
    free(md->local_mask);
    md->local_mask = NULL;
    md->cap_local_mask = 0;
    free(md->drive_local);
    md->drive_local = NULL;
    md->n_drive_local = 0;
    md->cap_drive_local = 0;
    md->drive_localized = NULL;
}

/* With a domain: the owned nodes of the bound drive (anew after each exchange or for another drive). */
static tn_status localize_drive(tn_md *md, const tn_system *sys)
{
    const tn_md_drive *drive = md->drive;
    const long exchanges = tn_domain_get_stats(md->domain).exchanges;
    if (drive == md->drive_localized && exchanges == md->drive_exchange) return TN_OK;
    if (drive->n > 0 && !drive->gid)
        return tn_error(TN_ERR_STATE, "a distributed run drives nodes by global id: bind the drive (tn_md_drive_bind)");
    TN_TRY(tn_reserve((void **)&md->drive_local, &md->cap_drive_local, 2 * ((size_t)drive->n + 1), sizeof(int),
                      "driven nodes"));
    int k = 0;
    for (int m = 0; m < drive->n; m++) {
        const int i = tn_system_local_index(sys, drive->gid[m]);
        if (i >= 0 && i < sys->n_nodes) md->drive_local[2 * k] = m, md->drive_local[2 * k + 1] = i, k++;
    }
    md->n_drive_local = k;
    md->drive_localized = drive;
    md->drive_exchange = exchanges;
    return TN_OK;
}

/* The drive's velocities on this process's nodes (with a domain: its owned driven nodes). */
static void apply_drive(const tn_md *md, tn_system *sys)
{
    if (!md->domain) {
        tn_md_drive_apply(md->drive, sys);
        return;
    }
    const tn_md_drive *drive = md->drive;
    for (int k = 0; k < md->n_drive_local; k++) {
        const int m = md->drive_local[2 * k], i = md->drive_local[2 * k + 1];
        for (int a = 0; a < 3; a++)
            if (drive->axes[m] >> a & 1u) sys->vel[i][a] = drive->velocity[m][a];
    }
}

/* The list updated where the call reads it, then the forces, then `work` (may be NULL) on the nodes in the
 * force call's last region (tn_forcefield_compute_then). One process. */
static tn_status compute_forces_then(tn_md *md, tn_system *sys, tn_ff_node_work *work)
{
    const tn_ff_request request = slow_request(md, sys);
    /* The list is checked (and rebuilt) only where a term reads it: with multiple time stepping at the slow
     * steps. The check compares with the positions of the last build, so the steps between need none. */
    if (md->neigh && tn_forcefield_reads_neighbors(md->ff, &request)) {
        const double t0 = tn_wall_time();
        tn_status st = tn_neigh_update(md->neigh, sys, NULL);
        md->neigh_seconds += tn_wall_time() - t0;
        TN_TRY(st);
    }
    TN_TRY(tn_forcefield_compute_then(md->ff, sys, md->neigh, &request, work));
    md->forces_valid = 1;
    return TN_OK;
}

tn_status tn_md_compute_forces(tn_md *md, tn_system *sys)
{
    if (md->domain) return compute_forces_distributed(md, sys);
    return compute_forces_then(md, sys, NULL);
}

/* The streaming loops of a step over the nodes [lo, hi) of a thread (tn_parallel_ranges: one region, or
 * none on a small sample or one thread). */
typedef struct {
    tn_system *sys;
    double c;       /* kicks: dt / 2 in force-to-velocity units; drift: dt */
    double dt;      /* kick_drift's drift: dt */
    double v_cm[3]; /* thermostat: the centre-of-mass velocity and the scaling factor */
    double lambda;
    int bad; /* a node with a non-finite force, or -1 */
} node_loop;

static void kick(void *arg, int lo, int hi)
{
    node_loop *l = arg;
    tn_system *sys = l->sys;
    for (int i = lo; i < hi; i++) {
        const double c = l->c / sys->mass[i];
        for (int a = 0; a < 3; a++) sys->vel[i][a] += c * sys->force[i][a];
    }
}

static void drift(void *arg, int lo, int hi)
{
    node_loop *l = arg;
    tn_system *sys = l->sys;
    for (int i = lo; i < hi; i++) {
        for (int a = 0; a < 3; a++) sys->pos[i][a] += l->c * sys->vel[i][a];
        tn_box_wrap(&sys->box, sys->pos[i], sys->image[i]);
    }
}

/* The half kick and then the drift (by l->dt) of a thread's nodes. */
static void kick_drift(void *arg, int lo, int hi)
{
    node_loop *l = arg;
    kick(l, lo, hi);
    node_loop d = *l;
    d.c = l->dt;
    drift(&d, lo, hi);
}

/* Berendsen: velocities relative to the centre of mass scaled by lambda. */
static void scale_velocities(void *arg, int lo, int hi)
{
    node_loop *l = arg;
    tn_system *sys = l->sys;
    for (int i = lo; i < hi; i++)
        for (int a = 0; a < 3; a++) sys->vel[i][a] = l->v_cm[a] + l->lambda * (sys->vel[i][a] - l->v_cm[a]);
}

static void find_non_finite_force(void *arg, int lo, int hi)
{
    node_loop *l = arg;
    const tn_system *sys = l->sys;
    for (int i = lo; i < hi; i++)
        if (!isfinite(sys->force[i][0] + sys->force[i][1] + sys->force[i][2])) {
#pragma omp atomic write
            l->bad = i;
        }
}

/* The second half kick of a thread's nodes, in the force call's region as soon as their forces are final
 * (their cache lines stay with the thread that wrote them), and the check for non-finite forces. */
static void check_and_kick(void *arg, int lo, int hi)
{
    node_loop *l = arg;
    tn_system *sys = l->sys;
    if (hi > sys->n_nodes) hi = sys->n_nodes; /* (one process: no ghosts) */
    find_non_finite_force(arg, lo, hi);
    kick(arg, lo, hi);
}

static tn_status report_non_finite_force(const tn_md *md, tn_system *sys, int bad);

/* Non-finite forces stop the run. */
static tn_status check_forces(const tn_md *md, tn_system *sys)
{
    node_loop loop = {.sys = sys, .bad = -1};
    tn_parallel_ranges(sys->n_nodes, TN_PAR_MIN_STREAM, find_non_finite_force, &loop);
    return loop.bad < 0 ? TN_OK : report_non_finite_force(md, sys, loop.bad);
}

/* The terms are evaluated one by one (the run is over, the forces no longer matter) to name the term that
 * produced the non-finite force on node bad. */
static tn_status report_non_finite_force(const tn_md *md, tn_system *sys, int bad)
{
    const char *culprit = "an unknown term";
    for (int t = 0; t < md->ff->n_terms; t++) {
        memset(sys->force, 0, (size_t)sys->n_nodes * sizeof *sys->force);
        tn_ff_request req = {.energy = 1};
        tn_term_result r = {0};
        tn_term *term = md->ff->terms[t];
        if (term->compute(term, sys, term->needs_neighbors ? md->neigh : NULL, &req, &r) != TN_OK ||
            !isfinite(sys->force[bad][0] + sys->force[bad][1] + sys->force[bad][2]) || !isfinite(r.energy)) {
            culprit = term->name;
            break;
        }
    }
    return tn_error(TN_ERR_NUMERIC,
                    "non-finite force on node %ld (tube %d, node %d of it, at %g %g %g A) at step %ld, from the %s term: the "
                    "dynamics blew up (time step too long, or a force out of range)",
                    sys->gid[bad], sys->tube[bad], sys->k[bad], sys->pos[bad][0], sys->pos[bad][1], sys->pos[bad][2],
                    sys->step, culprit);
}

/* Temperature and centre-of-mass velocity in one pass over the masses and momenta: without a drive
 * (or md NULL) from the kinetic energy relative to the centre of mass over 3N - 3 degrees of freedom;
 * with a drive the prescribed components are left out of the kinetic energy and the degrees of freedom
 * (a moving clip layer is not heat). */
static double temperature_and_drift(const tn_md *md, const tn_system *sys, int use_drive, double v_cm[3])
{
    double p[3], mass, ke;
    if (tn_system_kinetic_sums(sys, &mass, &ke, p) != TN_OK) return NAN; /* (out of memory) */
    if (md && md->domain) { /* of the whole sample */
        double driven = 0.0, n_driven = 0.0;
        const int with_drive = use_drive && md->drive && md->drive->n > 0;
        for (int k = 0; with_drive && k < md->n_drive_local; k++) {
            const int m = md->drive_local[2 * k], i = md->drive_local[2 * k + 1];
            for (int a = 0; a < 3; a++)
                if (md->drive->axes[m] >> a & 1u) {
                    driven += 0.5 * sys->mass[i] * sys->vel[i][a] * sys->vel[i][a] * TN_MVV2E;
                    n_driven += 1.0;
                }
        }
        double v[8] = {mass, ke, p[0], p[1], p[2], (double)sys->n_nodes, driven, n_driven};
        tn_comm_sum(tn_domain_comm(md->domain), v, 8);
        mass = v[0], ke = v[1], p[0] = v[2], p[1] = v[3], p[2] = v[4];
        for (int a = 0; a < 3; a++) v_cm[a] = mass > 0.0 ? p[a] / mass : 0.0;
        if (!with_drive) {
            if (mass > 0.0) ke -= 0.5 * (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) / mass * TN_MVV2E;
            const double dof = fmax(3.0 * v[5] - 3.0, 1.0);
            return 2.0 * fmax(ke, 0.0) / (dof * TN_BOLTZMANN);
        }
        const double dof = 3.0 * v[5] - 3.0 - v[7]; /* as below: the driven components left out */
        return dof > 0 ? 2.0 * fmax(ke - v[6], 0.0) / (dof * TN_BOLTZMANN) : 0.0;
    }
    for (int a = 0; a < 3; a++) v_cm[a] = mass > 0.0 ? p[a] / mass : 0.0;
    if (!md || !use_drive || !md->drive || md->drive->n == 0) {
        if (mass > 0.0) ke -= 0.5 * (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) / mass * TN_MVV2E;
        return 2.0 * fmax(ke, 0.0) / (tn_degrees_of_freedom(sys) * TN_BOLTZMANN);
    }
    double driven = 0.0;
    long n_driven = 0;
    for (int m = 0; m < md->drive->n; m++) {
        int i = md->drive->node[m];
        for (int a = 0; a < 3; a++)
            if (md->drive->axes[m] >> a & 1u) {
                driven += 0.5 * sys->mass[i] * sys->vel[i][a] * sys->vel[i][a] * TN_MVV2E;
                n_driven++;
            }
    }
    double dof = 3.0 * sys->n_nodes - 3.0 - (double)n_driven;
    return dof > 0 ? 2.0 * fmax(ke - driven, 0.0) / (dof * TN_BOLTZMANN) : 0.0;
}

static tn_status md_step(tn_md *md, tn_system *sys);

tn_status tn_md_step(tn_md *md, tn_system *sys)
{
    const double t0 = tn_wall_time();
    tn_status st = md_step(md, sys);
    md->step_seconds += tn_wall_time() - t0;
    return st;
}

void tn_md_pressure_diagonal(const tn_md *md, const tn_system *sys, double p[3])
{
    double kinetic[3] = {0.0, 0.0, 0.0};
    for (int a = 0; a < 3; a++)
        for (int i = 0; i < sys->n_nodes; i++) kinetic[a] += sys->mass[i] * sys->vel[i][a] * sys->vel[i][a];
    if (md->domain) tn_comm_sum(tn_domain_comm(md->domain), kinetic, 3);
    const double volume = tn_box_volume(&sys->box);
    for (int a = 0; a < 3; a++) p[a] = (kinetic[a] * TN_MVV2E + md->ff->virial[a][a]) / volume;
}

static tn_status md_step(tn_md *md, tn_system *sys)
{
    if (md->params.barostat_axes) md->request.virial = 1; /* the barostat reads the pressure every step */
    if (!md->forces_valid) {
        tn_ff_request saved = md->request;
        TN_TRY(tn_md_compute_forces(md, sys));
        md->request = saved;
    }
    if (md->drive && md->domain) TN_TRY(agree(md, localize_drive(md, sys)));
    const double dt = md->params.dt;
    const double half_dt_ftm2v = 0.5 * dt * TN_FTM2V;
    int n = sys->n_nodes;

    /* Half kick + drift (driven components move at their prescribed velocity). */
    node_loop loop = {.sys = sys, .c = half_dt_ftm2v};
    if (md->drive) {
        tn_parallel_ranges(n, TN_PAR_MIN_STREAM, kick, &loop);
        apply_drive(md, sys);
        loop.c = dt;
        tn_parallel_ranges(n, TN_PAR_MIN_STREAM, drift, &loop);
    } else {
        /* Threaded from TN_PAR_MIN_NODES, where the force call's terms are, not TN_PAR_MIN_STREAM: each thread
         * then moves the nodes whose forces and velocities it wrote (read by the one thread instead, the other
         * thread's half of them crossed between the cores: 13.8 us a step for the 1,302-node (26,0) film on
         * two threads, 3.9 us on one). */
        loop.dt = dt;
        tn_parallel_ranges(n, TN_PAR_MIN_NODES, kick_drift, &loop);
    }
    sys->step++;
    sys->time += dt;
    loop.c = half_dt_ftm2v;
    if (md->domain) {
        TN_TRY(tn_md_compute_forces(md, sys));
        TN_TRY(agree(md, check_forces(md, sys)));
        n = sys->n_nodes; /* a distributed run may have migrated nodes */
        /* Second half kick. */
        tn_parallel_ranges(n, TN_PAR_MIN_STREAM, kick, &loop);
    } else { /* the second half kick in the force call's last region */
        tn_ff_node_work work = {.after = check_and_kick, .arg = &loop, .min_parallel = TN_PAR_MIN_STREAM};
        loop.bad = -1;
        TN_TRY(compute_forces_then(md, sys, &work));
        if (loop.bad >= 0) return report_non_finite_force(md, sys, loop.bad);
    }
    if (md->drive) apply_drive(md, sys); /* before the thermostat reads the temperature (the force call found the
                                          * drive's nodes anew after an exchange) */

    if (md->params.thermostat) {
        /* Berendsen: lambda^2 = 1 + (dt / tau) (T_0 / T - 1), limited to [0.25, 4] per step so a cold
         * start or a hot spike cannot blow up the scaling. Only the velocities relative to the centre of
         * mass are scaled (the drift of the whole sample is not heat: scaling it would amplify round-off
         * momentum of a sample at rest exponentially). */
        const double t = temperature_and_drift(md, sys, 1, loop.v_cm);
        if (t > 0.0) {
            double lambda2 = 1.0 + (dt / md->params.tau) * (md->params.target_temperature / t - 1.0);
            if (lambda2 < 0.25) lambda2 = 0.25;
            if (lambda2 > 4.0) lambda2 = 4.0;
            loop.lambda = sqrt(lambda2);
            tn_parallel_ranges(n, TN_PAR_MIN_STREAM, scale_velocities, &loop);
        }
    }
    if (md->drive) apply_drive(md, sys);
    if (md->params.barostat_axes) {
        /* Berendsen barostat per axis: mu_a = 1 - beta dt / (3 tau_p) (P_0 - P_aa), limited to 0.5 % per
         * step; positions scale about the box's lower corner (image flags stay valid), the box with them. */
        double p[3], lo[3], hi[3];
        tn_md_pressure_diagonal(md, sys, p);
        for (int a = 0; a < 3; a++) {
            lo[a] = sys->box.lo[a], hi[a] = sys->box.hi[a];
            if (!(md->params.barostat_axes >> a & 1u)) continue;
            double mu = 1.0 - md->params.compressibility * dt / (3.0 * md->params.tau_p) * (md->params.target_pressure - p[a]);
            mu = fmin(1.005, fmax(0.995, mu));
            for (int i = 0; i < n; i++) sys->pos[i][a] = lo[a] + mu * (sys->pos[i][a] - lo[a]);
            hi[a] = lo[a] + mu * sys->box.length[a];
        }
        tn_box_set(&sys->box, lo, hi, sys->box.periodic);
    }
    return TN_OK;
}

double tn_md_temperature(const tn_md *md, const tn_system *sys)
{
    double v_cm[3];
    return temperature_and_drift(md, sys, 1, v_cm);
}

double tn_md_sample_temperature(const tn_md *md, const tn_system *sys)
{
    double v_cm[3];
    return temperature_and_drift(md, sys, 0, v_cm);
}

void tn_md_velocities_init(const tn_md *md, tn_system *sys, double temperature, uint64_t seed)
{
    if (!md->domain) {
        tn_velocities_init(sys, temperature, seed);
        return;
    }
    double v[5] = {tn_system_total_mass(sys), 0.0, 0.0, 0.0, sys->n_nodes}; /* mass, momentum, nodes: the whole sample's */
    for (int i = 0; i < sys->n_nodes; i++) {
        double g[4];
        tn_rng_normal4(seed, TN_RNG_VELOCITY_INIT, (uint64_t)sys->gid[i], 0, g);
        double sigma = sqrt(TN_BOLTZMANN * temperature / (sys->mass[i] * TN_MVV2E)); /* [A/ps] */
        for (int a = 0; a < 3; a++) sys->vel[i][a] = sigma * g[a], v[1 + a] += sys->mass[i] * sys->vel[i][a];
    }
    tn_md_sum(md, v, 5);
    if (v[0] > 0.0 && v[4] > 1.0)
        for (int i = 0; i < sys->n_nodes; i++)
            for (int a = 0; a < 3; a++) sys->vel[i][a] -= v[1 + a] / v[0];
    const double t = tn_md_sample_temperature(md, sys);
    if (t > 0.0 && temperature > 0.0) {
        const double scale = sqrt(temperature / t);
        for (int i = 0; i < sys->n_nodes; i++)
            for (int a = 0; a < 3; a++) sys->vel[i][a] *= scale;
    }
}

double tn_md_kinetic_energy(const tn_md *md, const tn_system *sys)
{
    double ke = tn_system_kinetic_energy(sys);
    tn_md_sum(md, &ke, 1);
    return ke;
}

int tn_md_writes(const tn_md *md) { return !md->domain || tn_domain_comm(md->domain)->rank == 0; }

tn_status tn_md_agree(const tn_md *md, tn_status status) { return agree(md, status); }

void tn_md_sum(const tn_md *md, double *v, int n)
{
    if (md->domain) tn_comm_sum(tn_domain_comm(md->domain), v, n);
}

void tn_md_sum_longs(const tn_md *md, long *v, int n)
{
    if (md->domain) tn_comm_sum_longs(tn_domain_comm(md->domain), v, n);
}

void tn_md_broadcast(const tn_md *md, void *data, size_t bytes)
{
    if (md->domain) tn_comm_broadcast(tn_domain_comm(md->domain), data, bytes, 0);
}

tn_status tn_md_whole(const tn_md *md, const tn_system *sys, const tn_system **whole)
{
    if (!md->domain) {
        *whole = sys;
        return TN_OK;
    }
    return tn_domain_whole(md->domain, sys, whole);
}

void tn_md_crosslink_counts(const tn_md *md, const tn_system *sys, long *total, long *broken)
{
    long v[2] = {sys->crosslinks.n, sys->crosslinks.n_broken}; /* a process holds the CLs it owns */
    tn_md_sum_longs(md, v, 2);
    *total = v[0], *broken = v[1];
}

tn_status tn_md_drive_share(tn_md *md, tn_md_drive *drive)
{
    if (!md->domain) return TN_OK;
    md->drive_localized = NULL; /* its entries may have changed: found anew at the next step */
    const int root = tn_md_writes(md);
    int n = root ? drive->n : 0;
    tn_md_broadcast(md, &n, sizeof n);
    tn_status st = TN_OK;
    if (!root) { /* the writing process's entries, in its order */
        tn_md_drive_destroy(drive);
        const double zero[3] = {0.0, 0.0, 0.0};
        for (int m = 0; m < n && st == TN_OK; m++) st = tn_md_drive_add(drive, 0, 0u, zero);
    }
    TN_TRY(agree(md, st));
    tn_md_broadcast(md, drive->node, (size_t)n * sizeof *drive->node);
    tn_md_broadcast(md, drive->axes, (size_t)n * sizeof *drive->axes);
    tn_md_broadcast(md, drive->velocity, (size_t)n * sizeof *drive->velocity);
    free(drive->gid);
    drive->gid = malloc(((size_t)n + 1) * sizeof *drive->gid);
    st = drive->gid ? TN_OK : tn_error(TN_ERR_NOMEM, "driven nodes");
    for (int m = 0; st == TN_OK && m < n; m++) drive->gid[m] = drive->node[m]; /* whole index == gid */
    return agree(md, st);
}

tn_status tn_md_drive_set_velocities(tn_md *md, tn_system *sys)
{
    if (!md->drive) return TN_OK;
    if (md->domain) TN_TRY(agree(md, localize_drive(md, sys)));
    apply_drive(md, sys);
    return TN_OK;
}

void tn_pressure_diagonal(const tn_system *sys, const tn_forcefield *ff, double p[3])
{
    double volume = tn_box_volume(&sys->box);
    for (int a = 0; a < 3; a++) {
        double kinetic = 0.0;
        for (int i = 0; i < sys->n_nodes; i++) kinetic += sys->mass[i] * sys->vel[i][a] * sys->vel[i][a];
        p[a] = (kinetic * TN_MVV2E + ff->virial[a][a]) / volume;
    }
}

void tn_md_drive_init(tn_md_drive *drive)
{
    memset(drive, 0, sizeof *drive);
}

void tn_md_drive_destroy(tn_md_drive *drive)
{
    free(drive->gid);
    free(drive->node);
    free(drive->axes);
    free(drive->velocity);
    tn_md_drive_init(drive);
}

tn_status tn_md_drive_add(tn_md_drive *drive, int node, unsigned axes, const double v[3])
{
    if (node < 0) return tn_error(TN_ERR_INPUT, "driven node index %d", node);
    size_t cap = drive->cap, count = (size_t)drive->n + 1;
    TN_TRY(tn_reserve((void **)&drive->node, &cap, count, sizeof *drive->node, "driven nodes"));
    cap = drive->cap;
    TN_TRY(tn_reserve((void **)&drive->axes, &cap, count, sizeof *drive->axes, "driven nodes"));
    cap = drive->cap;
    TN_TRY(tn_reserve((void **)&drive->velocity, &cap, count, sizeof *drive->velocity, "driven nodes"));
    drive->cap = cap;
    drive->node[drive->n] = node;
    drive->axes[drive->n] = (unsigned char)(axes & 7u);
    for (int a = 0; a < 3; a++) drive->velocity[drive->n][a] = v[a];
    drive->n++;
    return TN_OK;
}

tn_status tn_md_drive_bind(tn_md_drive *drive, const tn_system *sys)
{
    free(drive->gid);
    drive->gid = malloc(((size_t)drive->n + 1) * sizeof *drive->gid);
    if (!drive->gid) return tn_error(TN_ERR_NOMEM, "driven nodes");
    for (int m = 0; m < drive->n; m++) {
        if (drive->node[m] >= sys->n_nodes + sys->n_ghost)
            return tn_error(TN_ERR_INPUT, "driven node index %d of %d nodes", drive->node[m], sys->n_nodes + sys->n_ghost);
        drive->gid[m] = sys->gid[drive->node[m]];
    }
    return TN_OK;
}

void tn_md_drive_apply(const tn_md_drive *drive, tn_system *sys)
{
    for (int m = 0; m < drive->n; m++)
        for (int a = 0; a < 3; a++)
            if (drive->axes[m] >> a & 1u) sys->vel[drive->node[m]][a] = drive->velocity[m][a];
}

double tn_degrees_of_freedom(const tn_system *sys)
{
    double dof = 3.0 * sys->n_nodes - 3.0;
    return dof > 1.0 ? dof : 1.0;
}

double tn_temperature(const tn_system *sys)
{
    double v_cm[3];
    return temperature_and_drift(NULL, sys, 0, v_cm);
}

void tn_remove_momentum(tn_system *sys)
{
    double p[3];
    tn_system_momentum(sys, p);
    double m = tn_system_total_mass(sys);
    if (!(m > 0.0)) return;
    for (int i = 0; i < sys->n_nodes; i++)
        for (int a = 0; a < 3; a++) sys->vel[i][a] -= p[a] / m;
}

void tn_velocities_init(tn_system *sys, double temperature, uint64_t seed)
{
    for (int i = 0; i < sys->n_nodes; i++) {
        double g[4];
        tn_rng_normal4(seed, TN_RNG_VELOCITY_INIT, (uint64_t)sys->gid[i], 0, g);
        double sigma = sqrt(TN_BOLTZMANN * temperature / (sys->mass[i] * TN_MVV2E)); /* [A/ps] */
        for (int a = 0; a < 3; a++) sys->vel[i][a] = sigma * g[a];
    }
    if (sys->n_nodes > 1) tn_remove_momentum(sys);
    double t = tn_temperature(sys);
    if (t > 0.0 && temperature > 0.0) {
        double scale = sqrt(temperature / t);
        for (int i = 0; i < sys->n_nodes; i++)
            for (int a = 0; a < 3; a++) sys->vel[i][a] *= scale;
    }
}
