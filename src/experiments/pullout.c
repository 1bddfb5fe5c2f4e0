#include "experiments/pullout.h"
#include "core/constants.h"
#include "core/error.h"
#include "sim/run.h"
#include "core/util.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

tn_pullout_options tn_pullout_default_options(void)
{
    return (tn_pullout_options){.central_tube = 0,
                                .velocity = 0.01,
                                .distance = 8.0,
                                .relax_time = 20.0,
                                .relax_tau = 0.1,
                                .sample_dz = 0.01,
                                .theta_deg = 20.3,
                                .seed = 1};
}

/* Axial force of the field on the pulled tube (this process's nodes of it): the stretch and bend forces of
 * a tube sum to zero, so this is the force of the other tubes (CLs and vdW), -F_p of Eq. 2.30. */
static double tube_axial_force(const tn_md *md, const tn_system *sys, int tube)
{
    double f = 0.0;
    if (!md->domain) {
        const tn_tube *t = &sys->tubes[tube];
        for (int k = 0; k < t->n_nodes; k++) f += sys->force[t->first_node + k][2];
        return f;
    }
    for (int i = 0; i < sys->n_nodes; i++)
        if (sys->tube[i] == tube) f += sys->force[i][2];
    return f;
}

/* CLs with one end on tube `tube`: total and broken (of the whole sample; collective). */
static void tube_crosslinks(const tn_md *md, const tn_system *sys, int tube, long *total, long *broken)
{
    long v[2] = {0, 0};
    const tn_crosslink_set *set = &sys->crosslinks;
    for (int m = 0; m < set->n; m++) { /* a process holds the CLs it owns, their segments as nodes or ghosts */
        const tn_crosslink *cl = &set->items[m];
        int a = tn_system_local_index(sys, cl->seg1_gid), b = tn_system_local_index(sys, cl->seg2_gid);
        if (a < 0 || b < 0 || (sys->tube[a] != tube && sys->tube[b] != tube)) continue;
        v[0]++;
        if (cl->broken) v[1]++;
    }
    tn_md_sum_longs(md, v, 2);
    *total = v[0], *broken = v[1];
}

/* Mean surface gap between the pulled tube and the tubes whose axes lie within 1.5 diameters (in x-y,
 * node by node along the tube, as the tubes stay parallel to z), on the whole sample. */
static double mean_gap(const tn_system *sys, int tube)
{
    const tn_tube *c = &sys->tubes[tube];
    const double radius = sys->types[c->type].radius;
    double sum = 0.0;
    long count = 0;
    for (int t = 0; t < sys->n_tubes; t++) {
        const tn_tube *o = &sys->tubes[t];
        if (t == tube || o->n_nodes != c->n_nodes) continue;
        double r_other = sys->types[o->type].radius, acc = 0.0;
        int near = 1;
        for (int k = 0; k < c->n_nodes && near; k++) {
            double d[3];
            for (int a = 0; a < 3; a++) d[a] = sys->pos[o->first_node + k][a] - sys->pos[c->first_node + k][a];
            tn_box_min_image(&sys->box, d);
            double rho = hypot(d[0], d[1]);
            if (rho > 3.0 * (radius + r_other)) near = 0;
            acc += rho - radius - r_other;
        }
        if (near) {
            sum += acc;
            count += c->n_nodes;
        }
    }
    return count ? sum / count : NAN;
}

/* mean_gap of the whole sample (gathered; computed on the writing process, known to all). */
static tn_status whole_mean_gap(const tn_md *md, const tn_system *sys, int tube, double *gap)
{
    const tn_system *whole;
    TN_TRY(tn_md_whole(md, sys, &whole));
    *gap = tn_md_writes(md) ? mean_gap(whole, tube) : 0.0;
    tn_md_broadcast(md, gap, sizeof *gap);
    return TN_OK;
}

/* The pins (node 0 of each tube, or all nodes when rigid), made on the whole sample and shared. */
static tn_status set_pins(tn_md *md, tn_md_drive *drive, const tn_system *sys, int central, double velocity, int rigid)
{
    const tn_system *whole;
    TN_TRY(tn_md_whole(md, sys, &whole));
    drive->n = 0;
    tn_status st = TN_OK;
    for (int t = 0; tn_md_writes(md) && t < whole->n_tubes && st == TN_OK; t++) {
        double v[3] = {0.0, 0.0, t == central ? velocity : 0.0};
        int n = rigid ? whole->tubes[t].n_nodes : 1;
        for (int k = 0; k < n && st == TN_OK; k++) st = tn_md_drive_add(drive, whole->tubes[t].first_node + k, 1u << 2, v);
    }
    TN_TRY(tn_md_agree(md, st));
    return tn_md_drive_share(md, drive);
}

static tn_status push_point(tn_pullout_curve *c, const tn_pullout_point *p)
{
    TN_TRY(tn_reserve((void **)&c->points, &c->cap, (size_t)c->n + 1, sizeof *c->points, "pullout curve"));
    c->points[c->n++] = *p;
    return TN_OK;
}

/* The axial force on the pulled tube, summed over the steps of a point (this process's part: summed over
 * the processes at the point's end). */
typedef struct {
    tn_observer base;
    int tube;
    double sum;
} pull_force;

static tn_status pull_force_step(tn_observer *self, const tn_run *run)
{
    pull_force *p = (pull_force *)self;
    p->sum += tube_axial_force(run->md, run->sys, p->tube);
    return TN_OK;
}

tn_status tn_pullout_run(tn_system *sys, tn_md *md, const tn_pullout_options *o, tn_pullout_curve *curve,
                         tn_pullout_progress progress, void *ctx)
{
    if (o->central_tube < 0 || o->central_tube >= sys->n_tubes)
        return tn_error(TN_ERR_INPUT, "pullout: tube %d does not exist", o->central_tube);
    if (!sys->box.periodic[2] || !sys->tubes[o->central_tube].closed)
        return tn_error(TN_ERR_INPUT, "pullout: the bundle must be periodic along z with closed tubes");
    if (!(o->velocity > 0.0 && o->distance > 0.0 && o->sample_dz > 0.0 && o->relax_time >= 0.0 && o->relax_tau > 0.0))
        return tn_error(TN_ERR_INPUT, "pullout: velocity %g A/ps, distance %g A, sample spacing %g A must be positive",
                        o->velocity, o->distance, o->sample_dz);
    memset(curve, 0, sizeof *curve);
    const tn_tube *pulled = &sys->tubes[o->central_tube]; /* the tube table is the whole sample's everywhere */
    const double radius = sys->types[pulled->type].radius;
    curve->area = 2.0 * TN_PI * radius * sys->box.length[2] * o->theta_deg / 30.0;
    const int root = tn_md_writes(md);

    tn_md_drive drive;
    tn_md_drive_init(&drive);
    tn_status st = set_pins(md, &drive, sys, o->central_tube, 0.0, o->rigid);
    const tn_md_params run_params = md->params;
    md->drive = &drive;
    md->request = (tn_ff_request){.energy = 0, .virial = 0, .node_energy = 0};

    if (st == TN_OK && run_params.thermostat && run_params.target_temperature > 0.0 && tn_md_kinetic_energy(md, sys) == 0.0)
        tn_md_velocities_init(md, sys, run_params.target_temperature, o->seed);
    if (st == TN_OK) st = tn_md_drive_set_velocities(md, sys);
    /* Relaxation: the CLs pull the tubes together against the vdW repulsion (Eq. 2.24). */
    long relax_steps = (long)ceil(o->relax_time / md->params.dt);
    md->params.thermostat = 1;
    md->params.tau = o->relax_tau;
    if (!(run_params.thermostat)) md->params.target_temperature = 0.0;
    tn_run_options relax = {.last_step = sys->step + relax_steps};
    if (st == TN_OK) st = tn_run_steps(md, sys, &relax, NULL, 0, NULL);
    md->params = run_params;
    if (st == TN_OK) {
        md->request.energy = 1;
        st = tn_md_compute_forces(md, sys);
    }
    long total = 0, broken = 0;
    const double to_gpa = TN_EVA3_GPA / curve->area;
    if (st == TN_OK) {
        tube_crosslinks(md, sys, o->central_tube, &total, &broken);
        curve->crosslinks = total;
        st = whole_mean_gap(md, sys, o->central_tube, &curve->relaxed_gap);
    }
    if (st == TN_OK) {
        double f = tube_axial_force(md, sys, o->central_tube);
        tn_md_sum(md, &f, 1);
        tn_pullout_point p0 = {0.0, -f * to_gpa, f, total ? (double)broken / total : 0.0, curve->relaxed_gap, sys->time,
                               tn_md_temperature(md, sys), md->ff->potential_energy};
        st = push_point(curve, &p0);
    }

    /* The pull: Delta z = V_p t; each point averages the force over its interval. */
    if (st == TN_OK) st = set_pins(md, &drive, sys, o->central_tube, o->velocity, o->rigid);
    const double dt = md->params.dt, t0 = sys->time;
    const long steps_per_point = (long)fmax(1.0, round(o->sample_dz / (o->velocity * dt)));
    const long n_points = (long)ceil(o->distance / (o->velocity * dt * steps_per_point));
    md->request.energy = 0; /* energies at the end of each point (the driver's observers ask) */
    pull_force pf = {.base = {.every = 1, .observe = pull_force_step}, .tube = o->central_tube};
    tn_observer point_end = {.at_end = 1, .needs = {.energy = 1}};
    tn_observer *observers[2] = {&pf.base, &point_end};
    for (long q = 1; q <= n_points && st == TN_OK; q++) {
        pf.sum = 0.0;
        tn_run_options ro = {.last_step = sys->step + steps_per_point};
        st = tn_run_steps(md, sys, &ro, observers, 2, NULL);
        if (st != TN_OK) break;
        double sum = pf.sum, gap;
        tn_md_sum(md, &sum, 1);
        const double f = sum / steps_per_point;
        tube_crosslinks(md, sys, o->central_tube, &total, &broken);
        st = whole_mean_gap(md, sys, o->central_tube, &gap);
        if (st != TN_OK) break;
        /* the mean force belongs to the middle of the interval */
        double dz = o->velocity * (sys->time - t0 - 0.5 * (steps_per_point - 1) * dt);
        tn_pullout_point p = {dz, -f * to_gpa, f, total ? (double)broken / total : 0.0, gap, sys->time,
                              tn_md_temperature(md, sys), md->ff->potential_energy};
        st = push_point(curve, &p);
        const tn_system *whole; /* the gap's gather */
        if (st == TN_OK && progress) st = tn_md_whole(md, sys, &whole);
        if (st == TN_OK && progress && root) progress(ctx, whole, &p, (double)q / n_points);
    }
    md->drive = NULL;
    md->params = run_params;
    tn_md_drive_destroy(&drive);
    return st;
}

