#include "api/bindings.h"
#include "analysis/cl_network.h"
#include "analysis/pullout_curve.h"
#include "analysis/structure.h"
#include "core/error.h"
#include "core/util.h"
#include "experiments/deform.h"
#include "experiments/pullout.h"
#include "io/lammps.h"
#include "io/sample.h"
#include "io/tpm_cache.h"
#include "md/thermo.h"
#include "sample/bundle.h"
#include "sample/crosslink_insert.h"
#include "sample/dispersed.h"
#include "sample/tube.h"
#include "sim/run.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- samples ---- */

tn_system *tn_api_system_new(void)
{
    tn_system *sys = calloc(1, sizeof *sys);
    if (!sys) {
        tn_error(TN_ERR_NOMEM, "system");
        return NULL;
    }
    tn_box box;
    const double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    const int periodic[3] = {0, 0, 0};
    tn_box_set(&box, lo, hi, periodic);
    tn_system_init(sys, &box);
    return sys;
}

void tn_api_system_free(tn_system *sys)
{
    if (!sys) return;
    tn_system_destroy(sys);
    free(sys);
}

/* The readers and builders fill an uninitialised system: the empty one of tn_api_system_new goes first. */
static void clear(tn_system *sys) { tn_system_destroy(sys); }

tn_status tn_api_read(const char *path, int n1, int n2, double segment_length0, const int periodic[3], tn_system *sys)
{
    clear(sys);
    tn_status st;
    if (tn_sample_detect(path) || n1 <= 0) {
        st = tn_sample_read(path, sys);
    } else {
        tn_lammps_read_options o = {.n1 = n1, .n2 = n2, .segment_length0 = segment_length0, .use_file_masses = 0};
        for (int a = 0; a < 3; a++) o.periodic[a] = periodic ? periodic[a] : 0;
        st = tn_lammps_data_read(path, &o, sys);
    }
    if (st != TN_OK) {
        tn_system_destroy(sys); /* the readers leave nothing on failure; keep the handle usable */
        tn_system *fresh = tn_api_system_new();
        if (fresh) *sys = *fresh, free(fresh);
    }
    return st;
}

tn_status tn_api_write(const tn_system *sys, const char *path, int lammps, const char *lammps_input)
{
    if (!lammps) return tn_sample_write(path, sys);
    TN_TRY(tn_lammps_data_write(path, sys));
    return lammps_input ? tn_lammps_input_write(lammps_input, sys, path, NULL, 1) : TN_OK;
}

tn_status tn_api_copy(const tn_system *in, tn_system *out)
{
    clear(out);
    return tn_sample_copy(in, out);
}

void tn_api_counts(const tn_system *sys, long counts[6])
{
    long buckled = 0;
    for (int i = 0; i < sys->n_nodes; i++) buckled += sys->buckled[i] != 0;
    counts[0] = sys->n_nodes, counts[1] = sys->n_tubes, counts[2] = sys->crosslinks.n;
    counts[3] = sys->crosslinks.n_broken, counts[4] = buckled, counts[5] = sys->n_types;
}

void tn_api_box(const tn_system *sys, double lo[3], double hi[3], int periodic[3], long *step, double *time)
{
    for (int a = 0; a < 3; a++) lo[a] = sys->box.lo[a], hi[a] = sys->box.hi[a], periodic[a] = sys->box.periodic[a];
    *step = sys->step, *time = sys->time;
}

void tn_api_tube_type(const tn_system *sys, int *n1, int *n2, double *radius)
{
    *n1 = sys->n_types ? sys->types[0].n1 : 0, *n2 = sys->n_types ? sys->types[0].n2 : 0;
    *radius = sys->n_types ? sys->types[0].radius : 0.0;
}

tn_status tn_api_get_vectors(const tn_system *sys, int which, double *out)
{
    for (int i = 0; i < sys->n_nodes; i++) {
        double *o = out + 3 * (size_t)i;
        switch (which) {
        case TN_API_POSITIONS: memcpy(o, sys->pos[i], sizeof sys->pos[i]); break;
        case TN_API_UNWRAPPED: tn_system_unwrapped(sys, i, o); break;
        case TN_API_VELOCITIES: memcpy(o, sys->vel[i], sizeof sys->vel[i]); break;
        case TN_API_FORCES: memcpy(o, sys->force[i], sizeof sys->force[i]); break;
        default: return tn_error(TN_ERR_STATE, "node vectors: kind %d", which);
        }
    }
    return TN_OK;
}

tn_status tn_api_set_vectors(tn_system *sys, int which, const double *in)
{
    if (which != TN_API_POSITIONS && which != TN_API_VELOCITIES)
        return tn_error(TN_ERR_STATE, "node vectors: only positions and velocities can be set (kind %d)", which);
    for (int i = 0; i < sys->n_nodes; i++)
        for (int a = 0; a < 3; a++)
            if (!isfinite(in[3 * (size_t)i + a]))
                return tn_error(TN_ERR_INPUT, "node %d: component %d is not finite", i, a);
    for (int i = 0; i < sys->n_nodes; i++) {
        const double *v = in + 3 * (size_t)i;
        if (which == TN_API_VELOCITIES) {
            memcpy(sys->vel[i], v, sizeof sys->vel[i]);
            continue;
        }
        memcpy(sys->pos[i], v, sizeof sys->pos[i]);
        tn_box_wrap(&sys->box, sys->pos[i], sys->image[i]);
    }
    return TN_OK;
}

void tn_api_nodes(const tn_system *sys, long *tube, long *k, double *mass, double *length0, int *buckled)
{
    for (int i = 0; i < sys->n_nodes; i++) {
        if (tube) tube[i] = sys->tube[i];
        if (k) k[i] = sys->k[i];
        if (mass) mass[i] = sys->mass[i];
        if (length0) length0[i] = sys->next[i] >= 0 ? sys->length0[i] : 0.0;
        if (buckled) buckled[i] = sys->buckled[i] != 0;
    }
}

void tn_api_crosslinks(const tn_system *sys, long *seg1, long *seg2, double *t1, double *t2, int *broken)
{
    for (int m = 0; m < sys->crosslinks.n; m++) {
        const tn_crosslink *cl = &sys->crosslinks.items[m];
        seg1[m] = tn_system_local_index(sys, cl->seg1_gid), seg2[m] = tn_system_local_index(sys, cl->seg2_gid);
        t1[m] = cl->t1, t2[m] = cl->t2, broken[m] = cl->broken != 0;
    }
}

/* ---- builders ---- */

tn_status tn_api_build_tube(int n1, int n2, double length, double segment_length, double bend_angle, tn_system *sys)
{
    clear(sys);
    tn_tube_options o = {.n1 = n1, .n2 = n2, .length = length, .segment_length = segment_length, .bend_angle = bend_angle,
                         .box_edge = 0.0};
    tn_tube_report r;
    tn_status st = tn_tube_build(&o, sys, &r);
    if (st != TN_OK) {
        tn_system *fresh = tn_api_system_new();
        if (fresh) *sys = *fresh, free(fresh);
    }
    return st;
}

tn_status tn_api_build_dispersed(int film, int n1, int n2, const double box[3], double density, long n_tubes,
                                 double length, double segment_length, double theta_max, double min_gap, uint64_t seed,
                                 tn_system *sys, double report[4])
{
    tn_dispersed_options o;
    tn_dispersed_default_options(&o);
    o.kind = film ? TN_SAMPLE_FILM : TN_SAMPLE_FIBER;
    o.n1 = n1, o.n2 = n2;
    memcpy(o.box, box, sizeof o.box);
    o.density = density, o.n_tubes = n_tubes, o.length = length;
    if (segment_length > 0) o.segment_length = segment_length;
    if (!film) o.theta_max = theta_max, o.axis = 2;
    if (min_gap > 0) o.min_gap = min_gap;
    o.seed = seed;
    clear(sys);
    tn_system_init(sys, &(tn_box){0});
    tn_dispersed_report r;
    memset(&r, 0, sizeof r);
    tn_status st = tn_build_dispersed(sys, &o, &r);
    report[0] = (double)r.tubes, report[1] = r.density, report[2] = r.mean_length, report[3] = r.reached;
    return st;
}

/* The vdW equilibrium gap delta_h0 of tubes of this radius, from the cached tables (one radius kept). */
static tn_status tables_gap(double radius, double *gap)
{
    static double cached_radius = -1.0, cached_gap = 0.0;
    if (fabs(radius - cached_radius) < 1e-12) {
        *gap = cached_gap;
        return TN_OK;
    }
    char dir[1024];
    tn_tpm_table table;
    TN_TRY(tn_sim_tables(radius, tn_tpm_cache_default_dir(dir, sizeof dir), &table, NULL));
    cached_gap = table.h_eq - 2.0 * radius, cached_radius = radius;
    tn_tpm_table_free(&table);
    *gap = cached_gap;
    return TN_OK;
}

tn_status tn_api_crosslink(tn_system *sys, const char *preset, double linear_density, double tolerance, uint64_t seed,
                           double report[4])
{
    if (sys->n_types < 1) return tn_error(TN_ERR_INPUT, "crosslink: the sample has no tubes");
    tn_cl_params params;
    TN_TRY(tn_cl_preset(preset, &params));
    int index;
    TN_TRY(tn_crosslinks_add_params(&sys->crosslinks, preset, &params, &index));
    tn_cl_insert_options o = {.param = index, .linear_density = linear_density, .tolerance = tolerance, .seed = seed,
                              .max_attempts = 0};
    TN_TRY(tables_gap(sys->types[0].radius, &o.gap));
    tn_cl_insert_report r;
    memset(&r, 0, sizeof r);
    tn_status st = tn_crosslinks_insert_all(sys, &o, &r);
    report[0] = (double)r.target, report[1] = (double)r.inserted, report[2] = r.linear_density, report[3] = r.reached;
    return st;
}

/* ---- analyses ---- */

const char *tn_api_analysis_names(void)
{
    return "mean_bundle_size,mean_bundle_diameter_A,hof,mean_tilt_deg,mean_tortuosity,std_tortuosity,density_g_cm3,"
           "crosslinks_between_tubes,partners_per_tube,linked_fraction,largest_cluster_fraction,spanning_x,"
           "spanning_y,spanning_z";
}

static tn_status structure_of(const tn_system *sys, double gap, const double axis[3], tn_structure *s)
{
    if (sys->n_types < 1) return tn_error(TN_ERR_INPUT, "analysis: the sample has no tubes");
    if (!(gap > 0)) TN_TRY(tables_gap(sys->types[0].radius, &gap));
    tn_structure_options o;
    tn_structure_default_options(&o, gap);
    if (axis) memcpy(o.axis, axis, sizeof o.axis);
    memset(s, 0, sizeof *s);
    return tn_structure_analyze(sys, &o, s);
}

tn_status tn_api_analyze(const tn_system *sys, double gap, const double axis[3], double *out)
{
    tn_structure s;
    TN_TRY(structure_of(sys, gap, axis, &s));
    tn_cl_network net;
    tn_status st = tn_cl_network_analyze(sys, &net);
    if (st == TN_OK) {
        const double v[TN_API_ANALYSIS_COUNT] = {s.mean_bundle_size, s.mean_bundle_diameter, s.hof, s.mean_tilt_deg,
                                                 s.mean_tortuosity, s.std_tortuosity, s.density_g_cm3,
                                                 (double)net.crosslinks, net.partners_per_tube, net.linked_fraction,
                                                 net.largest_cluster_fraction, net.spanning_fraction[0],
                                                 net.spanning_fraction[1], net.spanning_fraction[2]};
        memcpy(out, v, sizeof v);
    }
    tn_structure_free(&s);
    return st;
}

tn_status tn_api_segment_analysis(const tn_system *sys, double gap, int *n, long *node, int *bundle_size, double *tilt,
                                  double *strain)
{
    tn_structure s;
    TN_TRY(structure_of(sys, gap, NULL, &s));
    if (node || bundle_size || tilt || strain) {
        if (*n != s.n_segments) {
            tn_structure_free(&s);
            return tn_error(TN_ERR_STATE, "segment analysis: %d segments, room for %d", s.n_segments, *n);
        }
        for (int q = 0; q < s.n_segments; q++) {
            if (node) node[q] = s.segment_node[q];
            if (bundle_size) bundle_size[q] = s.bundle_size[q];
            if (tilt) tilt[q] = s.tilt_deg[q];
            if (strain) strain[q] = s.strain[q];
        }
    }
    *n = s.n_segments;
    tn_structure_free(&s);
    return TN_OK;
}

/* ---- simulations ---- */

tn_api_sim_params tn_api_sim_default_params(void)
{
    return (tn_api_sim_params){.vdw = 1, .segment_segment = 0, .buckling = 1, .dt = 0.0, .thermostat = 0,
                               .temperature = 300.0, .tau = 1.0, .pistons = 0, .barostat_axes = 0, .tau_p = 10.0,
                               .vdw_every = 1};
}

static tn_sim_config config_of(const tn_api_sim_params *p, char *cache_dir, size_t size)
{
    tn_sim_config c = tn_sim_default_config();
    c.vdw = p->vdw != 0;
    c.ff.vdw_segment_segment = p->segment_segment != 0;
    c.ff.bend_params.buckling = p->buckling != 0;
    c.table_cache_dir = tn_tpm_cache_default_dir(cache_dir, size);
    c.md.dt = p->dt;
    c.md.thermostat = p->thermostat != 0;
    c.md.target_temperature = p->temperature;
    c.md.tau = p->tau;
    if (p->pistons) {
        c.ff.pistons = 1;
        c.ff.walls = tn_wall_default_params(2, 0, 0);
        c.ff.walls.lo = p->piston_lo, c.ff.walls.hi = p->piston_hi;
    }
    c.md.barostat_axes = p->barostat_axes & 7u;
    if (p->tau_p > 0) c.md.tau_p = p->tau_p;
    c.md.vdw_every = p->vdw_every; /* checked by the integrator's init */
    return c;
}

/* A context taking over *sys (left empty). */
static tn_status sim_over(tn_sim *sim, tn_system *sys, const tn_api_sim_params *p)
{
    char dir[1024];
    tn_sim_config c = config_of(p, dir, sizeof dir);
    return tn_sim_init(sim, &c, sys);
}

tn_sim *tn_api_sim_new(const tn_system *sys, const tn_api_sim_params *p, tn_status *status)
{
    tn_sim *sim = calloc(1, sizeof *sim);
    tn_system copy;
    tn_status st = sim ? tn_sample_copy(sys, &copy) : tn_error(TN_ERR_NOMEM, "simulation");
    if (st == TN_OK) st = sim_over(sim, &copy, p);
    if (status) *status = st;
    if (st == TN_OK) return sim;
    free(sim);
    return NULL;
}

void tn_api_sim_free(tn_sim *sim)
{
    if (!sim) return;
    tn_sim_destroy(sim);
    free(sim);
}

tn_system *tn_api_sim_system(tn_sim *sim) { return &sim->sys; }

void tn_api_sim_velocities(tn_sim *sim, double temperature, uint64_t seed)
{
    tn_md_velocities_init(&sim->md, &sim->sys, temperature, seed);
}

const char *tn_api_thermo_names(void)
{
    return "step,time_ps,temperature_K,kinetic_eV,stretch_eV,bend_eV,vdw_eV,crosslink_eV,wall_eV,potential_eV,total_eV,"
           "pxx_GPa,pyy_GPa,pzz_GPa,buckled_nodes,broken_crosslinks,crosslinks";
}

static void thermo_values(const tn_thermo_row *r, double *v)
{
    int k = 0;
    v[k++] = (double)r->step, v[k++] = r->time, v[k++] = r->temperature, v[k++] = r->kinetic;
    for (int t = 0; t < TN_TERM_KIND_COUNT; t++) v[k++] = r->energy[t];
    v[k++] = r->potential, v[k++] = r->total;
    for (int a = 0; a < 3; a++) v[k++] = r->pressure[a];
    v[k++] = r->buckled_nodes, v[k++] = (double)r->broken_crosslinks, v[k++] = r->crosslinks;
}

tn_status tn_api_sim_evaluate(tn_sim *sim, double *thermo)
{
    const tn_ff_request saved = sim->md.request;
    sim->md.request = (tn_ff_request){.energy = 1, .virial = 1};
    tn_status st = tn_md_compute_forces(&sim->md, &sim->sys);
    sim->md.request = saved;
    TN_TRY(st);
    tn_thermo_row row;
    tn_thermo_collect(&sim->md, &sim->sys, &row);
    if (thermo) thermo_values(&row, thermo);
    return TN_OK;
}

typedef struct {
    tn_observer base;
    tn_api_callback callback;
    void *ctx;
    int stopped;
} callback_observer;

static tn_status callback_step(tn_observer *self, const tn_run *run)
{
    callback_observer *c = (callback_observer *)self;
    double v[TN_API_THERMO_COUNT];
    thermo_values(&run->row, v);
    if (c->callback(c->ctx, v, TN_API_THERMO_COUNT) == 0) return TN_OK;
    c->stopped = 1;
    return tn_error(TN_ERR_STATE, "stopped by the callback");
}

tn_status tn_api_sim_run(tn_sim *sim, long steps, long every, tn_api_callback callback, void *ctx, double *thermo)
{
    if (steps < 0 || (callback && every < 1)) return tn_error(TN_ERR_INPUT, "run: %ld steps, a callback every %ld", steps, every);
    callback_observer cb = {.base = {.every = every, .at_end = 1, .needs = {.energy = 1, .virial = 1},
                                     .observe = callback_step},
                            .callback = callback, .ctx = ctx};
    tn_observer last = {.at_end = 1, .needs = {.energy = 1, .virial = 1}};
    tn_observer *obs[2] = {callback ? &cb.base : &last, &last};
    tn_run_options ro = {.last_step = sim->sys.step + steps, .start_energies = 0};
    tn_run report;
    memset(&report, 0, sizeof report);
    tn_status st = tn_run_steps(&sim->md, &sim->sys, &ro, obs, 2, &report);
    if (cb.stopped) st = TN_OK;
    if (st == TN_OK && thermo) {
        if (report.row_step == sim->sys.step) thermo_values(&report.row, thermo);
        else st = tn_api_sim_evaluate(sim, thermo); /* no step was run */
    }
    return st;
}

/* ---- experiments ---- */

const char *tn_api_deform_names(void)
{
    return "strain,stress_GPa,stretch_eV,bend_eV,vdw_eV,crosslink_eV,broken_fraction,time_ps,temperature_K,"
           "percolating_fraction,mean_bundle_size,poisson,relief_height_A,stretch_deformable_eV,vdw_deformable_eV";
}

static void deform_values(const tn_deform_point *p, double *v)
{
    const double w[TN_API_DEFORM_COUNT] = {p->strain, p->stress, p->energy[TN_TERM_STRETCH], p->energy[TN_TERM_BEND],
                                           p->energy[TN_TERM_VDW], p->energy[TN_TERM_CROSSLINK], p->broken_fraction,
                                           p->time, p->temperature, p->percolating_fraction, p->mean_bundle_size,
                                           p->poisson, p->relief_height, p->energy_deformable[TN_TERM_STRETCH],
                                           p->energy_deformable[TN_TERM_VDW]};
    memcpy(v, w, sizeof w);
}

typedef struct {
    tn_api_callback callback;
    void *ctx;
} point_callback;

static void deform_point(void *v, const tn_system *sys, const tn_deform_point *p, double fraction)
{
    point_callback *c = v;
    double values[TN_API_DEFORM_COUNT];
    deform_values(p, values);
    c->callback(c->ctx, values, TN_API_DEFORM_COUNT); /* the loading has no clean stop: the value is ignored */
}

tn_status tn_api_deform(const tn_system *sample, const tn_api_sim_params *p, int axis, int compression, int affine,
                        double strain_rate, double max_strain, double clip, double sample_strain, double fit_lo,
                        double fit_hi, tn_api_callback callback, void *ctx, double **curve, int *n_points,
                        double *summary)
{
    *curve = NULL, *n_points = 0;
    if (axis < 0 || axis > 2) return tn_error(TN_ERR_INPUT, "deform: axis %d", axis);
    tn_system released;
    long cut = 0;
    if (sample->box.periodic[axis]) TN_TRY(tn_release_periodicity(sample, axis, &released, &cut));
    else TN_TRY(tn_sample_copy(sample, &released));
    tn_sim sim;
    TN_TRY(sim_over(&sim, &released, p));
    tn_deform_options o = tn_deform_default_options();
    o.axis = axis, o.compression = compression != 0, o.affine = affine != 0, o.strain_rate = strain_rate;
    o.max_strain = max_strain, o.clip = clip, o.sample_strain = sample_strain;
    if (sim.tables) o.structure_gap = sim.tables->h_eq - 2.0 * sim.sys.types[0].radius;
    point_callback pc = {callback, ctx};
    tn_deform_hooks hooks = {.progress = callback ? deform_point : NULL, .progress_ctx = &pc};
    tn_deform_curve c;
    tn_status st = tn_deform_run_ex(&sim.sys, &sim.md, &o, &c, &hooks);
    tn_deform_summary s;
    if (st == TN_OK) st = tn_deform_analyze(&c, fit_lo, fit_hi, &s);
    if (st == TN_OK && !(*curve = malloc((size_t)c.n * TN_API_DEFORM_COUNT * sizeof **curve + 1)))
        st = tn_error(TN_ERR_NOMEM, "deform curve");
    if (st == TN_OK) {
        for (int q = 0; q < c.n; q++) deform_values(&c.points[q], *curve + (size_t)q * TN_API_DEFORM_COUNT);
        *n_points = c.n;
        const double w[TN_API_DEFORM_SUMMARY_COUNT] = {s.modulus, s.strength, s.strain_at_strength, s.elastic_limit,
                                                       s.broken_fraction, s.percolating_fraction, (double)cut, c.area,
                                                       c.length0};
        memcpy(summary, w, sizeof w);
    }
    tn_deform_curve_destroy(&c);
    tn_sim_destroy(&sim);
    return st;
}

const char *tn_api_pullout_names(void)
{
    return "dz_A,stress_GPa,force_eV_A,broken_fraction,gap_A,time_ps,temperature_K,potential_eV";
}

static void pullout_values(const tn_pullout_point *p, double *v)
{
    const double w[TN_API_PULLOUT_COUNT] = {p->dz, p->stress, p->force, p->broken_fraction, p->gap, p->time,
                                            p->temperature, p->potential};
    memcpy(v, w, sizeof w);
}

static void pullout_point(void *v, const tn_system *sys, const tn_pullout_point *p, double fraction)
{
    point_callback *c = v;
    double values[TN_API_PULLOUT_COUNT];
    pullout_values(p, values);
    c->callback(c->ctx, values, TN_API_PULLOUT_COUNT); /* the pull has no clean stop: the value is ignored */
}

tn_status tn_api_pullout(int n1, int n2, double length, double segment_length, const char *preset, double n0,
                         double n1_density, int random, uint64_t seed, double velocity, double distance, double relax,
                         double sample_dz, const tn_api_sim_params *p, tn_api_callback callback, void *ctx,
                         double **curve, int *n_points, double *summary)
{
    *curve = NULL, *n_points = 0;
    tn_bundle_options b = {.n1 = n1, .n2 = n2, .length = length, .segment_length = segment_length, .cl_name = preset,
                           .n0 = n0, .n1_density = n1_density, .distribution = random ? TN_CL_RANDOM : TN_CL_REGULAR,
                           .seed = seed};
    TN_TRY(tn_cl_preset(preset, &b.cl));
    tn_tube_type type;
    TN_TRY(tn_tube_type_init(&type, n1, n2));
    TN_TRY(tables_gap(type.radius, &b.gap));
    tn_system sys;
    tn_system_init(&sys, &(tn_box){0});
    tn_bundle_report rep;
    tn_status st = tn_bundle_build(&sys, &b, &rep);
    if (st != TN_OK) {
        tn_system_destroy(&sys);
        return st;
    }
    tn_sim sim;
    TN_TRY(sim_over(&sim, &sys, p));
    tn_pullout_options o = tn_pullout_default_options();
    o.velocity = velocity, o.distance = distance, o.relax_time = relax, o.sample_dz = sample_dz, o.seed = seed;
    point_callback pc = {callback, ctx};
    tn_pullout_curve c;
    st = tn_pullout_run(&sim.sys, &sim.md, &o, &c, callback ? pullout_point : NULL, &pc);
    tn_pullout_summary s;
    if (st == TN_OK) st = tn_pullout_analyze(&c, b.gap, 0.2, 0.1, &s); /* the command's fit range and secant */
    if (st == TN_OK && !(*curve = malloc((size_t)c.n * TN_API_PULLOUT_COUNT * sizeof **curve + 1)))
        st = tn_error(TN_ERR_NOMEM, "pullout curve");
    if (st == TN_OK) {
        for (int q = 0; q < c.n; q++) pullout_values(&c.points[q], *curve + (size_t)q * TN_API_PULLOUT_COUNT);
        *n_points = c.n;
        const double w[TN_API_PULLOUT_SUMMARY_COUNT] = {s.stiffness, s.stiffness_at_zero, s.max_stress, s.dz_at_max,
                                                        s.final_broken_fraction, c.relaxed_gap, b.gap, c.area};
        memcpy(summary, w, sizeof w);
    }
    tn_pullout_curve_destroy(&c);
    tn_sim_destroy(&sim);
    return st;
}

void tn_api_free(void *p) { free(p); }

int tn_api_threads(void) { return tn_num_threads(); }
