/* Distributed runs (parallel/domain.h), run under mpirun with 1, 2 and 4 processes: a cross-linked film
 * of bundled (10,10) tubes with buckled nodes, periodic in x-y, against the serial run of the same
 * sample on rank 0.
 *   - energies by term, virial and forces equal to the serial ones to 1e-10 relative;
 *   - a tube spanning at least three sub-domains (4 processes), CLs whose nodes lie on two processes,
 *     and a CL across the periodic face x = 0 (a sub-domain boundary for 2 and 4 processes) that
 *     breaks at the first force call, once;
 *   - NVT steps at 900 K (argument; 1,000 at 2 processes): nodes migrate, a rerun repeats bit for bit,
 *     and the run stays with the serial one to round-off growth (printed);
 *   - a tension test (the film released along x, affine, clip layers, <N_B> and maps on the gathered
 *     sample) through the simulation context: its curve and final state against the serial run's
 *     (round-off growth, printed), and a run stopped after a checkpoint and resumed on a fresh context
 *     repeating the uninterrupted one bit for bit. */
#include "core/error.h"
#include "experiments/deform.h"
#include "io/checkpoint.h"
#include "parallel/domain.h"
#include "sim/context.h"
#include "test_deform_stop.h"
#include "sample/crosslink_insert.h"
#include "test_systems.h"
#include <string.h>
#include <unistd.h>

static const double L0 = 10.0, GAP = 3.2;

/* One tube of n nodes from start along unit direction dir, wiggling by amp in direction side. */
static void add_wiggly_tube(tn_system *sys, int type, int n, const double start[3], const double dir[3],
                            const double side[3], double amp, double phase, int kink_at)
{
    double (*pos)[3] = malloc((size_t)n * sizeof *pos);
    for (int j = 0; j < n; j++) {
        double s = j * L0, off = amp * sin(2.0 * TN_PI * s / 200.0 + phase);
        if (kink_at > 0 && j > kink_at) off += 0.25 * fmin(j - kink_at, 4) * L0; /* a step of 14 degree kinks: buckled */
        for (int a = 0; a < 3; a++) pos[j][a] = start[a] + s * dir[a] + off * side[a];
    }
    REQUIRE_OK(tn_system_add_tube(sys, type, n, (const double(*)[3])pos, NULL, NULL, NULL));
    free(pos);
}

/* Three layers of two-tube bundles (stacked in z): along x, along y, along x again. */
static void make_film(tn_system *sys, int *long_tube)
{
    double lo[3] = {0, 0, 0}, hi[3] = {640, 240, 140};
    int periodic[3] = {1, 1, 0};
    tn_box box;
    tn_box_set(&box, lo, hi, periodic);
    tn_system_init(sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(sys, 10, 10, &type));
    const double R = sys->types[type].radius, stack = 2 * R + GAP;
    const double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0};
    *long_tube = 0;
    for (int b = 0; b < 6; b++) /* layer 0: 601 A long along x (spans 4 sub-domains of 160 A) */
        for (int t = 0; t < 2; t++) {
            double start[3] = {5.0 + 17.0 * b, 20.0 + 40.0 * b, 20.0 + stack * t};
            add_wiggly_tube(sys, type, 61, start, ex, ey, 3.0, 0.7 * b, b == 2 && t == 1 ? 30 : -1);
        }
    for (int b = 0; b < 16; b++) /* layer 1: along y, at x = 40 b (bundles on every sub-domain face) */
        for (int t = 0; t < 2; t++) {
            double start[3] = {40.0 * b, 8.0, 20.0 + 2 * stack + 2.4 + stack * t};
            add_wiggly_tube(sys, type, 23, start, ey, ex, 2.0, 0.3 * b, b == 5 && t == 0 ? 12 : -1);
        }
    for (int b = 0; b < 6; b++) /* layer 2: along x again, between the bundles of layer 0 */
        for (int t = 0; t < 2; t++) {
            double start[3] = {300.0 + 11.0 * b, 40.0 * b, 20.0 + 4 * stack + 4.8 + stack * t};
            add_wiggly_tube(sys, type, 55, start, ex, ey, 3.0, 1.1 * b, -1);
        }
}

/* The segment (first node) of tube t whose centre is nearest to p. */
static int nearest_segment(const tn_system *sys, int t, const double p[3])
{
    const tn_tube *tb = &sys->tubes[t];
    int best = -1;
    double best_d = INFINITY;
    for (int k = 0; k + 1 < tb->n_nodes; k++) {
        int i = tb->first_node + k;
        double d[3];
        for (int a = 0; a < 3; a++) d[a] = 0.5 * (sys->pos[i][a] + sys->pos[i + 1][a]) - p[a];
        tn_box_min_image(&sys->box, d);
        double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        if (dd < best_d) best_d = dd, best = i;
    }
    return best;
}

/* CLs at the vdW gap (SS_10_10), and one too long for its r_c between layer 0 and layer 1 at x = 0. */
static void add_crosslinks(tn_system *sys)
{
    tn_cl_params p;
    REQUIRE_OK(tn_cl_preset("SS_10_10", &p));
    int param;
    REQUIRE_OK(tn_crosslinks_add_params(&sys->crosslinks, "SS_10_10", &p, &param));
    tn_cl_insert_options o = {.param = param, .linear_density = 0.02, .gap = GAP, .tolerance = 0.5, .seed = 7,
                              .max_attempts = 200000};
    tn_cl_insert_report rep;
    REQUIRE_OK(tn_crosslinks_insert_all(sys, &o, &rep));
    CHECK(rep.inserted >= 20, "%ld CLs inserted", rep.inserted);
    /* the top tube of layer-0 bundle 0 (tube 1) under the bottom tube of layer-1 bundle 0 (tube 12, x = 0) */
    const double at[3] = {0.0, 20.0, 20.0};
    int s1 = nearest_segment(sys, 1, at), s2 = nearest_segment(sys, 12, at);
    tn_crosslink cl = {.seg1_gid = sys->gid[s1], .seg2_gid = sys->gid[s2], .t1 = 0.5, .t2 = 0.5, .param = param,
                       .broken = 0, .break_step = -1};
    REQUIRE_OK(tn_crosslinks_add(&sys->crosslinks, &cl));
}

static void copy_system(const tn_system *src, tn_system *dst)
{
    tn_system_init(dst, &src->box);
    for (int t = 0; t < src->n_types; t++) {
        int type;
        REQUIRE_OK(tn_system_add_type(dst, src->types[t].n1, src->types[t].n2, &type));
    }
    for (int t = 0; t < src->n_tubes; t++) {
        const tn_tube *tb = &src->tubes[t];
        REQUIRE_OK(tn_system_add_tube_ex(dst, tb->type, tb->n_nodes, (const double(*)[3])(src->pos + tb->first_node),
                                         (const int(*)[3])(src->image + tb->first_node),
                                         (const double(*)[3])(src->vel + tb->first_node), src->length0 + tb->first_node,
                                         tb->closed));
    }
    dst->crosslinks.n_params = src->crosslinks.n_params;
    memcpy(dst->crosslinks.params, src->crosslinks.params, sizeof dst->crosslinks.params);
    memcpy(dst->crosslinks.names, src->crosslinks.names, sizeof dst->crosslinks.names);
    for (int m = 0; m < src->crosslinks.n; m++) REQUIRE_OK(tn_crosslinks_add(&dst->crosslinks, &src->crosslinks.items[m]));
    dst->step = src->step;
    dst->time = src->time;
}

typedef struct {
    double energy[TN_TERM_KIND_COUNT], potential, virial[3][3];
} sums;

static sums sums_of(const tn_forcefield *ff)
{
    sums s;
    memcpy(s.energy, ff->energy, sizeof s.energy);
    s.potential = ff->potential_energy;
    memcpy(s.virial, ff->virial, sizeof s.virial);
    return s;
}

static double list_cutoff;

static void setup(test_md *r, const tn_system *sys, const tn_tpm_table *table, double dt, int thermostat)
{
    tn_ff_options opt = tn_ff_default_options();
    opt.tpm_table = table;
    REQUIRE_OK(tn_forcefield_standard(&r->ff, &opt));
    REQUIRE_OK(tn_neigh_init(&r->nl, list_cutoff, 2.0, TN_TPM_OWN_TUBE_EXCLUSION));
    tn_md_params mp = tn_md_default_params();
    mp.dt = dt;
    mp.thermostat = thermostat;
    mp.target_temperature = 900.0;
    mp.tau = 0.2;
    REQUIRE_OK(tn_md_init(&r->md, &mp, &r->ff, &r->nl));
    (void)sys;
}

/* The processor grid from the box shape: a thin film is cut in x-y only, a cube evenly. */
static void test_grid(void)
{
    double lo[3] = {0, 0, 0}, film_hi[3] = {25000, 25000, 400}, cube_hi[3] = {1000, 1000, 1000};
    int periodic[3] = {1, 1, 0}, dims[3];
    tn_box film, cube;
    tn_box_set(&film, lo, film_hi, periodic);
    tn_box_set(&cube, lo, cube_hi, periodic);
    const double w = tn_domain_ghost_width(55.4, 20.0); /* (26,0), 2 nm segments: 130.4 A */
    CHECK(fabs(w - 130.4) < 1e-9, "ghost width %g A", w);
    const int counts[4] = {64, 256, 1024, 6};
    for (int k = 0; k < 4; k++) {
        tn_domain_choose_grid(&film, counts[k], w, dims);
        CHECK(dims[2] == 1 && dims[0] * dims[1] == counts[k] && abs(dims[0] - dims[1]) <= dims[0] / 2 + 1,
              "CN200 film on %d processes: grid %d x %d x %d", counts[k], dims[0], dims[1], dims[2]);
    }
    tn_domain_choose_grid(&cube, 27, w, dims);
    CHECK(dims[0] == 3 && dims[1] == 3 && dims[2] == 3, "cube on 27: %d x %d x %d", dims[0], dims[1], dims[2]);
    tn_domain_choose_grid(&cube, 7, w, dims);
    CHECK(dims[0] * dims[1] * dims[2] == 7, "7 processes: %d x %d x %d", dims[0], dims[1], dims[2]);
}

/* A decomposition of the whole sample `film` (rank 0's) into *local with an integrator on it. */
static tn_domain *distribute(const tn_comm *comm, const tn_system *film, tn_system *local, test_md *r,
                             const tn_tpm_table *table, double l0_max, double dt, int thermostat)
{
    tn_domain *d;
    REQUIRE_OK(tn_domain_create(comm, list_cutoff + 2.0, l0_max, &d));
    memset(local, 0, sizeof *local);
    REQUIRE_OK(tn_domain_scatter(d, comm->rank == 0 ? film : NULL, local));
    setup(r, local, table, dt, thermostat);
    r->md.domain = d;
    return d;
}

/* steps NVT steps, the energies evaluated at the last. */
static void run_nvt(test_md *r, tn_system *sys, int steps)
{
    r->md.request = (tn_ff_request){0};
    for (int k = 0; k < steps; k++) {
        if (k == steps - 1) r->md.request.energy = 1;
        REQUIRE_OK(tn_md_step(&r->md, sys));
    }
}

/* ---- the tension test through the simulation context ---- */

static tn_deform_options tension_options(void)
{
    tn_deform_options o = tn_deform_default_options();
    o.affine = 1, o.clip = 100.0, o.strain_rate = 1e-2, o.max_strain = 0.006, o.sample_strain = 1e-3;
    o.structure_gap = GAP, o.structure_strain = 0.002;
    return o;
}

/* A tension run of `released` (rank 0's; copied) on the processes of comm: the curve and the final
 * unwrapped positions (rank 0, malloc'ed). Returns the run's status. */
static tn_status tension(const tn_comm *comm, const tn_system *released, const tn_tpm_table *table, double dt,
                         const tn_deform_hooks *hooks, tn_deform_curve *curve, double (**final)[3])
{
    tn_sim_config config = tn_sim_default_config();
    config.shared_tables = table;
    config.md.dt = dt, config.md.thermostat = 1, config.md.target_temperature = 300.0, config.md.tau = 0.2;
    config.comm = *comm;
    tn_system sys;
    if (comm->rank == 0) copy_system(released, &sys);
    else memset(&sys, 0, sizeof sys);
    if (comm->rank == 0)
        for (int i = 0; i < sys.n_nodes; i++) memcpy(sys.vel[i], released->vel[i], sizeof sys.vel[i]);
    tn_sim sim;
    REQUIRE_OK(tn_sim_init(&sim, &config, &sys));
    const tn_deform_options o = tension_options();
    tn_status st = tn_deform_run_ex(&sim.sys, &sim.md, &o, curve, hooks);
    const tn_system *whole;
    REQUIRE_OK(tn_sim_whole(&sim, &whole));
    *final = NULL;
    if (comm->rank == 0) {
        *final = malloc((size_t)whole->n_nodes * sizeof **final + 1);
        for (int i = 0; i < whole->n_nodes; i++) tn_system_unwrapped(whole, i, (*final)[i]);
    }
    tn_sim_destroy(&sim);
    return st;
}

static void test_tension(const tn_comm *comm, const tn_system *film, const tn_tpm_table *table, double dt)
{
    const int root = comm->rank == 0;
    tn_system released;
    memset(&released, 0, sizeof released);
    if (root) REQUIRE_OK(tn_release_periodicity(film, 0, &released, NULL));
    const tn_comm self = tn_comm_self();
    tn_deform_curve serial = {0}, dist, part, resumed;
    double (*x_serial)[3] = NULL, (*x_dist)[3], (*x_part)[3], (*x_resumed)[3];
    if (root) REQUIRE_OK(tension(&self, &released, table, dt, NULL, &serial, &x_serial));
    /* checkpoints every 2 points (each re-decomposes the sample, as a run resumed there does); then the same
     * run stopped after the checkpoint of point 4 and resumed on a fresh context */
    char path[] = "/tmp/tn_domain_deform_XXXXXX";
    if (root) close(mkstemp(path));
    tn_comm_broadcast(comm, path, sizeof path, 0);
    stop_ctx sc = {path, 1000};
    tn_deform_hooks stop = {.checkpoint = save_and_maybe_stop, .checkpoint_ctx = &sc, .checkpoint_every = 2};
    REQUIRE_OK(tension(comm, &released, table, dt, &stop, &dist, &x_dist));
    sc.stop_at = 4;
    const tn_status st_part = tension(comm, &released, table, dt, &stop, &part, &x_part);
    CHECK(st_part != TN_OK && part.n == 5, "the run stopped after point 4 on every process (%d points)", part.n);
    tn_system ck;
    tn_checkpoint_meta meta = {0};
    tn_deform_state ds;
    memset(&ds, 0, sizeof ds);
    if (root) {
        REQUIRE_OK(tn_checkpoint_read(path, &ck, &meta));
        REQUIRE_OK(tn_deform_state_unpack(meta.extra_out, meta.extra_size, &ds));
        ds.state = &ck;
    }
    tn_deform_hooks go_on = {.resume = root ? &ds : NULL};
    REQUIRE_OK(tension(comm, &released, table, dt, &go_on, &resumed, &x_resumed));
    CHECK(dist.n == 7 && resumed.n == dist.n, "%d points, %d resumed (7 expected)", dist.n, resumed.n);
    int same = resumed.n == dist.n && memcmp(resumed.points, dist.points, (size_t)dist.n * sizeof *dist.points) == 0;
    if (root) {
        same = same && memcmp(x_resumed, x_dist, (size_t)released.n_nodes * sizeof *x_dist) == 0;
        CHECK(same, "the resumed tension run on %d processes repeats the uninterrupted one bit for bit", comm->size);
        CHECK(serial.n == dist.n, "serial %d points, distributed %d", serial.n, dist.n);
        double smax = 0, ds_max = 0, de = 0, dx = 0, dfb = 0, dnb = 0, dT = 0;
        for (int q = 0; q < serial.n && q < dist.n; q++) {
            const tn_deform_point *a = &serial.points[q], *b = &dist.points[q];
            smax = fmax(smax, fabs(a->stress));
            ds_max = fmax(ds_max, fabs(a->stress - b->stress));
            for (int k = 0; k < TN_TERM_KIND_COUNT; k++)
                de = fmax(de, fabs(a->energy_deformable[k] - b->energy_deformable[k]) / fmax(1.0, fabs(a->energy_deformable[k])));
            dfb = fmax(dfb, fabs(a->percolating_fraction - b->percolating_fraction) + fabs(a->broken_fraction - b->broken_fraction));
            dT = fmax(dT, fabs(a->temperature - b->temperature) / a->temperature);
            if (isfinite(a->mean_bundle_size) || isfinite(b->mean_bundle_size)) dnb = fmax(dnb, fabs(a->mean_bundle_size - b->mean_bundle_size));
        }
        for (int i = 0; i < released.n_nodes; i++)
            for (int a = 0; a < 3; a++) dx = fmax(dx, fabs(x_serial[i][a] - x_dist[i][a]));
        const tn_deform_point *last = &serial.points[serial.n - 1];
        printf("  tension (affine, %d nodes, %d + %d clip nodes): strain %.4f, S = %.6g MPa (distributed %.6g MPa), <N_B> %.4g; "
               "against serial: max |dS| / max |S| = %.2g, energies %.2g and temperatures %.2g relative, max |dx| = %.2g A\n",
               released.n_nodes, dist.clip_nodes[0], dist.clip_nodes[1], last->strain, last->stress * 1e3,
               dist.points[dist.n - 1].stress * 1e3, last->mean_bundle_size, ds_max / fmax(smax, 1e-300), de, dT, dx);
        CHECK(smax > 0 && isfinite(last->mean_bundle_size), "a loaded film (max |S| %g GPa) with <N_B> recorded", smax);
        /* one process is the serial run bit for bit; more: the order of the force sums, grown over 240 steps */
        if (comm->size == 1)
            CHECK(ds_max == 0 && de == 0 && dT == 0 && dx == 0, "one process: the serial run (dS %g, dE %g, dT %g, dx %g)", ds_max,
                  de, dT, dx);
        else CHECK(ds_max <= 1e-8 * smax && de <= 1e-10 && dT <= 1e-10 && dx <= 1e-8 && dfb == 0 && dnb == 0,
                   "distributed tension parted from serial: dS %g of %g, dE %g, dT %g, dx %g A, fractions %g, <N_B> %g", ds_max,
                   smax, de, dT, dx, dfb, dnb);
        free(meta.extra_out);
        tn_system_destroy(&ck);
        remove(path);
    } else {
        CHECK(same, "rank %d: the resumed curve differs", comm->rank);
    }
    tn_deform_curve_destroy(&serial), tn_deform_curve_destroy(&dist), tn_deform_curve_destroy(&part), tn_deform_curve_destroy(&resumed);
    free(x_serial), free(x_dist), free(x_part), free(x_resumed);
    tn_system_destroy(&released);
}

int main(int argc, char **argv)
{
    tn_comm comm;
    REQUIRE_OK(tn_comm_init(&argc, &argv, &comm));
    const int root = comm.rank == 0, P = comm.size;
    test_grid();
    tn_tpm_table table;
    load_table_10_10(&table, 0);
    tn_system film;
    int long_tube;
    make_film(&film, &long_tube);
    add_crosslinks(&film);
    list_cutoff = tn_vdw_tpm_list_cutoff(&table, &film);
    double l0_max = 0.0;
    for (int i = 0; i < film.n_nodes; i++)
        if (film.next[i] >= 0) l0_max = fmax(l0_max, film.length0[i]);
    const double dt = tn_md_recommended_dt(&film);

    /* ---- one force call ---- */
    tn_system serial;
    copy_system(&film, &serial);
    test_md ref;
    setup(&ref, &serial, &table, dt, 0);
    REQUIRE_OK(tn_md_compute_forces(&ref.md, &serial));
    const sums s_ref = sums_of(&ref.ff);
    int buckled = 0;
    for (int i = 0; i < serial.n_nodes; i++) buckled += serial.buckled[i];
    CHECK(buckled >= 2, "buckled nodes in the serial sample: %d", buckled);
    CHECK(serial.crosslinks.n_broken == 1, "serial: %ld CLs broke at the first call (1 expected)", serial.crosslinks.n_broken);

    tn_system local;
    test_md dist;
    tn_domain *dom = distribute(&comm, &film, &local, &dist, &table, l0_max, dt, 0);
    REQUIRE_OK(tn_md_compute_forces(&dist.md, &local));
    const sums s_dist = sums_of(&dist.ff);
    tn_domain_stats st = tn_domain_get_stats(dom), total, most;
    tn_domain_stats_reduce(dom, &total, &most);
    /* the tube of layer 0 with nodes on the most processes, and CLs reaching a ghost */
    double spread[16] = {0};
    for (int t = 0; t < 12; t++) {
        int here = 0;
        for (int i = 0; i < local.n_nodes; i++) here |= local.tube[i] == t;
        spread[t] = here;
    }
    tn_comm_sum(&comm, spread, 12);
    double widest = 0;
    for (int t = 0; t < 12; t++) widest = fmax(widest, spread[t]);
    double across = 0;
    for (int m = 0; m < local.crosslinks.n; m++) {
        int a = tn_system_local_index(&local, local.crosslinks.items[m].seg1_gid);
        int b = tn_system_local_index(&local, local.crosslinks.items[m].seg2_gid);
        across += a >= local.n_nodes || b >= local.n_nodes || local.next[a] >= local.n_nodes || local.next[b] >= local.n_nodes;
    }
    tn_comm_sum(&comm, &across, 1);
    const long broken = tn_comm_sum_long(&comm, local.crosslinks.n_broken);
    tn_system gathered;
    memset(&gathered, 0, sizeof gathered);
    REQUIRE_OK(tn_domain_gather(dom, &local, &gathered));
    if (root) {
        printf("%d processes: grid %d x %d x %d, ghost width %.1f A; nodes per process <= %d, ghosts %d in all (<= %d "
               "per process), <= %d peers; bytes per step %ld forward + %ld reverse in all\n",
               P, st.dims[0], st.dims[1], st.dims[2], st.ghost_width, most.owned, total.ghosts, most.ghosts, most.peers,
               total.forward_bytes, total.reverse_bytes);
        printf("  the widest layer-0 tube spans %.0f processes; %.0f of %d CLs reach across processes; %d buckled nodes\n",
               widest, across, serial.crosslinks.n, buckled);
        for (int k = 0; k < TN_TERM_KIND_COUNT; k++)
            CHECK_CLOSE(s_dist.energy[k], s_ref.energy[k], 1e-10, 1e-12);
        CHECK_CLOSE(s_dist.potential, s_ref.potential, 1e-10, 0.0);
        double vmax = 0, fmax_ = 0, dv = 0, df = 0;
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                vmax = fmax(vmax, fabs(s_ref.virial[a][b]));
                dv = fmax(dv, fabs(s_dist.virial[a][b] - s_ref.virial[a][b]));
            }
        CHECK(gathered.n_nodes == serial.n_nodes, "gathered %d nodes of %d", gathered.n_nodes, serial.n_nodes);
        for (int i = 0; i < serial.n_nodes && i < gathered.n_nodes; i++)
            for (int a = 0; a < 3; a++) {
                fmax_ = fmax(fmax_, fabs(serial.force[i][a]));
                df = fmax(df, fabs(gathered.force[i][a] - serial.force[i][a]));
            }
        printf("  potential %.12g eV (serial %.12g); max |dW| / max |W| = %.2g, max |dF| / max |F| = %.2g\n",
               s_dist.potential, s_ref.potential, dv / vmax, df / fmax_);
        CHECK(dv <= 1e-10 * vmax, "virial differs by %g of %g", dv, vmax);
        CHECK(df <= 1e-10 * fmax_, "forces differ by %g of %g", df, fmax_);
        CHECK(broken == 1, "%ld CLs broke (1 expected: decided once)", broken);
        CHECK(gathered.crosslinks.n == serial.crosslinks.n, "gathered %d CLs of %d", gathered.crosslinks.n, serial.crosslinks.n);
        int same_cls = gathered.crosslinks.n == serial.crosslinks.n;
        for (int m = 0; m < serial.crosslinks.n && same_cls; m++) {
            const tn_crosslink *x = &serial.crosslinks.items[m], *y = &gathered.crosslinks.items[m];
            same_cls = x->seg1_gid == y->seg1_gid && x->seg2_gid == y->seg2_gid && x->broken == y->broken &&
                       x->break_step == y->break_step;
        }
        CHECK(same_cls, "the gathered CLs are the serial ones in their order, with the same break");
        if (P >= 2) CHECK(across >= 2, "only %.0f CLs reach a ghost", across);
        if (P >= 4) CHECK(widest >= 3, "the widest tube spans %.0f processes", widest);
    }
    tn_system_destroy(&gathered);

    /* ---- the energies of a node subset (layer 0), the mask indexed by gid ---- */
    {
        unsigned char *mask = calloc((size_t)film.n_nodes, 1);
        for (int i = 0; i < film.tubes[12].first_node; i++) mask[i] = 1;
        ref.md.request = (tn_ff_request){.energy = 1, .energy_mask = mask};
        dist.md.request = ref.md.request;
        REQUIRE_OK(tn_md_compute_forces(&ref.md, &serial));
        REQUIRE_OK(tn_md_compute_forces(&dist.md, &local));
        if (root) {
            double all = 0, part = 0;
            for (int k = 0; k < TN_TERM_KIND_COUNT; k++) {
                CHECK_CLOSE(dist.ff.masked_energy[k], ref.ff.masked_energy[k], 1e-10, 1e-12);
                all += ref.ff.energy[k], part += ref.ff.masked_energy[k];
            }
            printf("  layer 0's energy %.10g eV of %.10g eV; distributed %.10g eV\n", part, all,
                   dist.ff.masked_energy[TN_TERM_STRETCH] + dist.ff.masked_energy[TN_TERM_BEND] +
                       dist.ff.masked_energy[TN_TERM_VDW] + dist.ff.masked_energy[TN_TERM_CROSSLINK] +
                       dist.ff.masked_energy[TN_TERM_WALL]);
            CHECK(part < 0.0 && fabs(part) < 0.8 * fabs(all), "layer 0 holds %g eV of %g eV", part, all);
        }
        ref.md.request = dist.md.request = (tn_ff_request){.energy = 1, .virial = 1};
        free(mask);
    }

    /* ---- NVT steps at 900 K: twice distributed, once serial ---- */
    const int steps = argc > 1 ? atoi(argv[1]) : 1000;
    tn_velocities_init(&film, 900.0, 11);
    double (*final_pos[2])[3] = {NULL, NULL};
    double final_energy[2] = {0, 0};
    long migrated = 0;
    for (int run = 0; run < 2; run++) {
        tn_system loc;
        test_md r;
        tn_domain *d2 = distribute(&comm, &film, &loc, &r, &table, l0_max, dt, 1);
        run_nvt(&r, &loc, steps);
        final_energy[run] = r.ff.potential_energy;
        tn_domain_stats t2, m2;
        tn_domain_stats_reduce(d2, &t2, &m2);
        migrated = t2.migrated;
        tn_system g;
        memset(&g, 0, sizeof g);
        REQUIRE_OK(tn_domain_gather(d2, &loc, &g));
        if (root) {
            final_pos[run] = malloc((size_t)g.n_nodes * sizeof *final_pos[run]);
            for (int i = 0; i < g.n_nodes; i++) tn_system_unwrapped(&g, i, final_pos[run][i]);
        }
        tn_system_destroy(&g);
        test_md_destroy(&r);
        tn_system_destroy(&loc);
        tn_domain_destroy(d2);
    }
    if (root) {
        CHECK(memcmp(final_pos[0], final_pos[1], (size_t)film.n_nodes * sizeof *final_pos[0]) == 0 &&
                  final_energy[0] == final_energy[1],
              "a rerun on %d processes repeats bit for bit", P);
        if (P > 1) CHECK(migrated > 0, "no node migrated in %d steps", steps);
        tn_system s2;
        copy_system(&film, &s2);
        test_md r;
        setup(&r, &s2, &table, dt, 1);
        run_nvt(&r, &s2, steps);
        double dx = 0;
        for (int i = 0; i < s2.n_nodes; i++) {
            double u[3];
            tn_system_unwrapped(&s2, i, u);
            for (int a = 0; a < 3; a++) dx = fmax(dx, fabs(u[a] - final_pos[0][i][a]));
        }
        const double de = fabs(final_energy[0] - r.ff.potential_energy) / fabs(r.ff.potential_energy);
        printf("  %d NVT steps: %ld node migrations; against the serial run max |dx| = %.2g A, potential energy "
               "relative difference %.2g (round-off growth)\n",
               steps, migrated, dx, de);
        /* a chaotic many-body run amplifies the order of the force sums (1e-16) by about e^(t / 0.3 ps) */
        CHECK(P == 1 ? dx == 0.0 && de == 0.0 : dx < 1e-3 && de < 1e-6,
              "distributed and serial runs parted: |dx| %g A, dE/E %g", dx, de);
        test_md_destroy(&r);
        tn_system_destroy(&s2);
        free(final_pos[0]);
        free(final_pos[1]);
    }
    /* ---- a drive by global id: tube 12 (across x = 0) pulled along z, three nodes of tube 0 clamped ---- */
    {
        tn_md_drive drive;
        tn_md_drive_init(&drive);
        const double up[3] = {0, 0, 0.2}, rest[3] = {0, 0, 0};
        for (int k = 0; k < film.tubes[12].n_nodes; k++) REQUIRE_OK(tn_md_drive_add(&drive, film.tubes[12].first_node + k, 4u, up));
        for (int k = 0; k < 3; k++) REQUIRE_OK(tn_md_drive_add(&drive, film.tubes[0].first_node + k, 7u, rest));
        REQUIRE_OK(tn_md_drive_bind(&drive, &film));
        const int drive_steps = steps < 300 ? steps : 300;
        tn_system loc;
        test_md r;
        tn_domain *d3 = distribute(&comm, &film, &loc, &r, &table, l0_max, dt, 1);
        r.md.drive = &drive;
        run_nvt(&r, &loc, drive_steps);
        const double t_dist = tn_md_temperature(&r.md, &loc);
        tn_system g;
        memset(&g, 0, sizeof g);
        REQUIRE_OK(tn_domain_gather(d3, &loc, &g));
        if (root) {
            tn_system s3;
            copy_system(&film, &s3);
            test_md q;
            setup(&q, &s3, &table, dt, 1);
            q.md.drive = &drive;
            run_nvt(&q, &s3, drive_steps);
            const double t_serial = tn_md_temperature(&q.md, &s3);
            double dx = 0, lift = 0;
            for (int i = 0; i < s3.n_nodes; i++) {
                double u[3], v[3];
                tn_system_unwrapped(&s3, i, u);
                tn_system_unwrapped(&g, i, v);
                for (int a = 0; a < 3; a++) dx = fmax(dx, fabs(u[a] - v[a]));
            }
            const int i12 = film.tubes[12].first_node, i0 = film.tubes[0].first_node;
            lift = g.pos[i12][2] - film.pos[i12][2];
            printf("  drive: %d steps, tube 12 lifted %.4f A (prescribed %.4f A), clamped node moved %.2g A; against serial "
                   "max |dx| = %.2g A, T %.6g K (serial %.6g K)\n",
                   drive_steps, lift, 0.2 * drive_steps * dt, fabs(g.pos[i0][0] - film.pos[i0][0]), dx, t_dist, t_serial);
            CHECK(fabs(lift - 0.2 * drive_steps * dt) < 1e-9, "driven tube lifted %g A", lift);
            CHECK(g.pos[i0][0] == film.pos[i0][0] && g.pos[i0][1] == film.pos[i0][1], "clamped node moved");
            CHECK(P == 1 ? dx == 0.0 : dx < 1e-6, "driven run parted from serial by %g A", dx);
            CHECK_CLOSE(t_dist, t_serial, 1e-9, 0.0);
            test_md_destroy(&q);
            tn_system_destroy(&s3);
        }
        tn_system_destroy(&g);
        test_md_destroy(&r);
        tn_system_destroy(&loc);
        tn_domain_destroy(d3);
        tn_md_drive_destroy(&drive);
    }
    test_tension(&comm, &film, &table, dt);
    test_md_destroy(&dist);
    test_md_destroy(&ref);
    tn_system_destroy(&local);
    tn_system_destroy(&serial);
    tn_system_destroy(&film);
    tn_domain_destroy(dom);
    tn_tpm_table_free(&table);
    int failures = (int)tn_comm_sum_long(&comm, tn_test_failures);
    int code = root ? tn_test_report("test_domain") : 0;
    if (!root && tn_test_failures) code = 1;
    tn_comm_finalize(&comm);
    return failures ? 1 : code;
}
