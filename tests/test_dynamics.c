/* Velocity Verlet: NVE energy conservation of a vibrating bent tube (harmonic and buckled), zero
 * momentum, time-reversibility; Berendsen thermostat reaches its target; bitwise independence of
 * the thread count. */
#include "core/error.h"
#include "core/util.h"
#include "ff/standard.h"
#include "md/md.h"
#include "test_systems.h"
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

/* One (10,10) tube of n_nodes 2 nm segments, bent uniformly by `turn` per node in the x-y plane. */
static void make_bent_tube(tn_system *sys, int n_nodes, double turn)
{
    tn_box box = make_box(1.0e4, 0, 0, 0);
    for (int a = 0; a < 3; a++) box.lo[a] = -5000.0, box.hi[a] = 5000.0;
    tn_system_init(sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(sys, 10, 10, &type));
    double (*pos)[3] = calloc((size_t)n_nodes, sizeof *pos);
    double phi = -0.5 * turn * (n_nodes - 1);
    for (int j = 1; j < n_nodes; j++) {
        pos[j][0] = pos[j - 1][0] + 20.0 * cos(phi + (j - 0.5) * turn);
        pos[j][1] = pos[j - 1][1] + 20.0 * sin(phi + (j - 0.5) * turn);
    }
    double *rest = malloc((size_t)n_nodes * sizeof *rest);
    for (int j = 0; j < n_nodes; j++) rest[j] = 20.0;
    REQUIRE_OK(tn_system_add_tube(sys, type, n_nodes, (const double(*)[3])pos, NULL, NULL, rest));
    free(pos);
    free(rest);
}

typedef struct {
    double max_rel_drift, max_momentum, final_buckled, initial_buckled, max_buckled;
} nve_result;

static nve_result run_nve(tn_system *sys, double dt, long steps, int buckling)
{
    tn_forcefield ff;
    tn_ff_options opt = tn_ff_default_options();
    opt.bend_params.buckling = buckling;
    REQUIRE_OK(tn_forcefield_standard(&ff, &opt));
    tn_md md;
    tn_md_params p = tn_md_default_params();
    p.dt = dt;
    REQUIRE_OK(tn_md_init(&md, &p, &ff, NULL));
    REQUIRE_OK(tn_md_compute_forces(&md, sys));
    nve_result res = {0};
    for (int i = 0; i < sys->n_nodes; i++) res.initial_buckled += sys->buckled[i];
    double e0 = ff.potential_energy + tn_system_kinetic_energy(sys);
    double momentum_scale = 0.0;
    for (long s = 1; s <= steps; s++) {
        md.request.energy = (s % 100 == 0);
        REQUIRE_OK(tn_md_step(&md, sys));
        if (s % 100) continue;
        double ke = tn_system_kinetic_energy(sys);
        double e = ff.potential_energy + ke;
        double drift = fabs(e - e0) / fabs(e0);
        if (drift > res.max_rel_drift) res.max_rel_drift = drift;
        double p3[3];
        tn_system_momentum(sys, p3);
        double pm = sqrt(p3[0] * p3[0] + p3[1] * p3[1] + p3[2] * p3[2]);
        double scale = 0.0;
        for (int i = 0; i < sys->n_nodes; i++)
            scale += sys->mass[i] * sqrt(sys->vel[i][0] * sys->vel[i][0] + sys->vel[i][1] * sys->vel[i][1] +
                                         sys->vel[i][2] * sys->vel[i][2]);
        if (scale > momentum_scale) momentum_scale = scale;
        if (pm > res.max_momentum) res.max_momentum = pm;
        double buckled = 0;
        for (int i = 0; i < sys->n_nodes; i++) buckled += sys->buckled[i];
        if (buckled > res.max_buckled) res.max_buckled = buckled;
    }
    res.max_momentum /= momentum_scale > 0 ? momentum_scale : 1.0;
    for (int i = 0; i < sys->n_nodes; i++) res.final_buckled += sys->buckled[i];
    tn_forcefield_destroy(&ff);
    return res;
}

static void test_nve(void)
{
    /* Harmonic regime: 50 nodes bent by 0.02 rad per node (psi_c = 0.0727 rad is never reached),
     * buckling model on, 1e5 steps of 10 fs = 1 ns. Measured: 1.5e-5. */
    tn_system sys;
    make_bent_tube(&sys, 50, 0.02);
    nve_result r = run_nve(&sys, 0.010, 100000, 1);
    printf("  NVE bent tube, 0.02 rad/node, dt 10 fs, 1e5 steps: max |dE|/E = %.3e, |P|/sum m|v| = %.2e\n",
           r.max_rel_drift, r.max_momentum);
    CHECK(r.max_buckled == 0, "this run must stay below the buckling threshold");
    CHECK(r.max_rel_drift < 5e-5, "energy drift %.3e exceeds 5e-5", r.max_rel_drift);
    CHECK(r.max_momentum < 1e-12, "momentum %.3e not zero to round-off", r.max_momentum);
    tn_system_destroy(&sys);

    /* Buckled start: 0.1 rad per node, every internal node on the kink branch. dU/dpsi jumps at
     * psi_c (Eq. 2.11 joins Eq. 2.10 with C0 continuity only), so every threshold crossing costs a
     * first-order integration error: measured 1.7e-2 at 5 fs over 1e5 steps, against 5e-6 for the
     * same run with harmonic bending. */
    make_bent_tube(&sys, 50, 0.10);
    r = run_nve(&sys, 0.005, 100000, 1);
    printf("  NVE bent tube, buckled start 0.1 rad/node, dt 5 fs, 1e5 steps: max |dE|/E = %.3e, |P|/sum m|v| = %.2e, "
           "buckled %g -> %g\n",
           r.max_rel_drift, r.max_momentum, r.initial_buckled, r.final_buckled);
    CHECK(r.initial_buckled == 48, "all 48 internal nodes start buckled (%g)", r.initial_buckled);
    CHECK(r.final_buckled < r.initial_buckled, "the released tube must unbuckle somewhere (%g)", r.final_buckled);
    CHECK(r.max_rel_drift < 3e-2, "energy drift %.3e exceeds 3e-2", r.max_rel_drift);
    CHECK(r.max_momentum < 1e-12, "momentum %.3e not zero to round-off", r.max_momentum);
    tn_system_destroy(&sys);
    make_bent_tube(&sys, 50, 0.10);
    r = run_nve(&sys, 0.005, 100000, 0);
    printf("  same, harmonic bending only: max |dE|/E = %.3e\n", r.max_rel_drift);
    CHECK(r.max_rel_drift < 2e-4, "harmonic energy drift %.3e exceeds 2e-4", r.max_rel_drift);
    tn_system_destroy(&sys);

    /* Second-order accuracy (harmonic bending): halving dt reduces the energy error by ~4. */
    make_bent_tube(&sys, 30, 0.05);
    nve_result coarse = run_nve(&sys, 0.020, 10000, 0);
    tn_system_destroy(&sys);
    make_bent_tube(&sys, 30, 0.05);
    nve_result fine = run_nve(&sys, 0.010, 20000, 0);
    tn_system_destroy(&sys);
    double ratio = coarse.max_rel_drift / fine.max_rel_drift;
    printf("  energy error ratio dt 20 fs / 10 fs = %.2f (2nd order: 4)\n", ratio);
    CHECK(ratio > 3.0 && ratio < 5.5, "error ratio %.2f is not second order", ratio);
}

static void test_time_reversibility(void)
{
    tn_system sys;
    make_bent_tube(&sys, 20, 0.05);
    double (*start)[3] = malloc((size_t)sys.n_nodes * sizeof *start);
    memcpy(start, sys.pos, (size_t)sys.n_nodes * sizeof *start);
    tn_forcefield ff;
    tn_ff_options opt = tn_ff_default_options();
    REQUIRE_OK(tn_forcefield_standard(&ff, &opt));
    tn_md md;
    tn_md_params p = tn_md_default_params();
    REQUIRE_OK(tn_md_init(&md, &p, &ff, NULL));
    for (int s = 0; s < 2000; s++) REQUIRE_OK(tn_md_step(&md, &sys));
    for (int i = 0; i < sys.n_nodes; i++)
        for (int a = 0; a < 3; a++) sys.vel[i][a] = -sys.vel[i][a];
    for (int s = 0; s < 2000; s++) REQUIRE_OK(tn_md_step(&md, &sys));
    double worst = 0;
    for (int i = 0; i < sys.n_nodes; i++)
        for (int a = 0; a < 3; a++) worst = fmax(worst, fabs(sys.pos[i][a] - start[i][a]));
    printf("  time reversal after 2000 + 2000 steps: max |dx| = %.2e A\n", worst);
    CHECK(worst < 1e-8, "velocity Verlet must be time-reversible (max |dx| = %g A)", worst);
    free(start);
    tn_forcefield_destroy(&ff);
    tn_system_destroy(&sys);
}

static void test_thermostat(void)
{
    /* 40 chains of 16 nodes; start at 20 K, Berendsen to 300 K with tau = 1 ps. */
    tn_box box = make_box(600.0, 1, 1, 1);
    tn_system sys;
    make_random_chains(&sys, &box, 40, 16, 20.0, 10, 10, 0.03, 0.0, 11);
    tn_velocities_init(&sys, 20.0, 5);
    CHECK_CLOSE(tn_temperature(&sys), 20.0, 1e-10, 0);
    double p[3];
    tn_system_momentum(&sys, p);
    CHECK(fabs(p[0]) + fabs(p[1]) + fabs(p[2]) < 1e-8, "initial momentum %g %g %g", p[0], p[1], p[2]);
    tn_forcefield ff;
    tn_ff_options opt = tn_ff_default_options();
    REQUIRE_OK(tn_forcefield_standard(&ff, &opt));
    tn_md md;
    tn_md_params mp = tn_md_default_params();
    mp.thermostat = 1;
    mp.target_temperature = 300.0;
    mp.tau = 1.0;
    REQUIRE_OK(tn_md_init(&md, &mp, &ff, NULL));
    double sum = 0;
    int count = 0;
    for (int s = 1; s <= 6000; s++) {
        REQUIRE_OK(tn_md_step(&md, &sys));
        if (s > 3000) {
            sum += tn_temperature(&sys);
            count++;
        }
    }
    double mean = sum / count;
    printf("  Berendsen 20 K -> 300 K (tau 1 ps): <T> over 30-60 ps = %.2f K\n", mean);
    CHECK_CLOSE(mean, 300.0, 0.03, 0);
    tn_forcefield_destroy(&ff);
    tn_system_destroy(&sys);
}

static void test_thread_independence(void)
{
#ifdef _OPENMP
    /* Forces and energies bitwise equal with 1 and 2 threads (fixed-order reductions). */
    tn_box box = make_box(800.0, 1, 1, 0);
    tn_system a, b;
    make_random_chains(&a, &box, 60, 80, 20.0, 10, 10, 0.15, 0.02, 3);
    make_random_chains(&b, &box, 60, 80, 20.0, 10, 10, 0.15, 0.02, 3);
    tn_forcefield ffa, ffb;
    tn_ff_options opt = tn_ff_default_options();
    REQUIRE_OK(tn_forcefield_standard(&ffa, &opt));
    REQUIRE_OK(tn_forcefield_standard(&ffb, &opt));
    tn_ff_request req = {.energy = 1, .virial = 1, .node_energy = 1};
    int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    REQUIRE_OK(tn_forcefield_compute(&ffa, &a, NULL, &req));
    double ke1 = (tn_velocities_init(&a, 300, 1), tn_system_kinetic_energy(&a));
    omp_set_num_threads(2);
    REQUIRE_OK(tn_forcefield_compute(&ffb, &b, NULL, &req));
    double ke2 = (tn_velocities_init(&b, 300, 1), tn_system_kinetic_energy(&b));
    omp_set_num_threads(saved);
    CHECK(memcmp(a.force, b.force, (size_t)a.n_nodes * sizeof *a.force) == 0, "forces differ between 1 and 2 threads");
    CHECK(ffa.potential_energy == ffb.potential_energy, "energy %.17g vs %.17g", ffa.potential_energy, ffb.potential_energy);
    CHECK(memcmp(ffa.virial, ffb.virial, sizeof ffa.virial) == 0, "virial differs between 1 and 2 threads");
    CHECK(ke1 == ke2, "kinetic energy %.17g vs %.17g", ke1, ke2);
    /* the one-pass sums: those of the three functions, and the same on 1 and 2 threads */
    double mass[2], kinetic[2], p[2][3];
    for (int threads = 1; threads <= 2; threads++) {
        omp_set_num_threads(threads);
        REQUIRE_OK(tn_system_kinetic_sums(&b, &mass[threads - 1], &kinetic[threads - 1], p[threads - 1]));
    }
    omp_set_num_threads(saved);
    double p_alone[3];
    tn_system_momentum(&b, p_alone);
    CHECK(b.n_nodes > 4096 && mass[0] == mass[1] && kinetic[0] == kinetic[1] && memcmp(p[0], p[1], sizeof p[0]) == 0,
          "kinetic sums of %d nodes differ between 1 and 2 threads", b.n_nodes);
    CHECK(mass[1] == tn_system_total_mass(&b) && kinetic[1] == ke2 && memcmp(p[1], p_alone, sizeof p_alone) == 0,
          "the one-pass kinetic sums differ from tn_system_total_mass / kinetic_energy / momentum");
    tn_forcefield_destroy(&ffa);
    tn_forcefield_destroy(&ffb);
    tn_system_destroy(&a);
    tn_system_destroy(&b);
#else
    printf("  (built without OpenMP: thread independence not applicable)\n");
#endif
}

/* A blow-up names the node and the term (issue 15): a tube with a node pulled onto its neighbour (a
 * zero-length segment, whose direction and bending angle are undefined). */
static void test_blow_up_message(void)
{
    tn_box box = make_box(600.0, 0, 0, 0);
    tn_system sys;
    tn_system_init(&sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(&sys, 10, 10, &type));
    double pos[4][3] = {{100, 100, 100}, {120, 100, 100}, {120, 100, 100}, {160, 100, 100}}, l0[4] = {20, 20, 20, 0};
    REQUIRE_OK(tn_system_add_tube(&sys, type, 4, (const double(*)[3])pos, NULL, NULL, l0));
    tn_forcefield ff;
    tn_ff_options opt = tn_ff_default_options();
    REQUIRE_OK(tn_forcefield_standard(&ff, &opt));
    tn_md md;
    tn_md_params mp = tn_md_default_params();
    REQUIRE_OK(tn_md_init(&md, &mp, &ff, NULL));
    tn_status st = tn_md_step(&md, &sys);
    CHECK((st == TN_ERR_NUMERIC || st == TN_ERR_RANGE) && strstr(tn_last_error(), "node 1") &&
              (strstr(tn_last_error(), "stretch") || strstr(tn_last_error(), "bend")),
          "blow-up message without node or term: %s (status %d)", tn_last_error(), st);
    tn_forcefield_destroy(&ff);
    tn_system_destroy(&sys);
}

/* tn_thread_range gives each thread the share of `omp for schedule(static)` (the shared force region relies
 * on it: a body that splits its nodes by hand, the walls', must write where the others' loops do). */
static void test_thread_range(void)
{
#ifdef _OPENMP
    int mismatches = 0;
    for (int threads = 1; threads <= 3; threads++)
        for (int n = 0; n < 50; n++) {
#pragma omp parallel num_threads(threads) reduction(+ : mismatches)
            {
                int lo, hi, first = -1, last = -2;
                tn_thread_range(n, &lo, &hi);
#pragma omp for schedule(static)
                for (int i = 0; i < n; i++) {
                    if (first < 0) first = i;
                    last = i;
                }
                mismatches += hi > lo ? (first != lo || last != hi - 1) : first >= 0;
            }
        }
    printf("  tn_thread_range against schedule(static), 1-3 threads, 0-49 items: %d mismatches\n", mismatches);
    CHECK(mismatches == 0, "tn_thread_range differs from schedule(static) in %d cases", mismatches);
#endif
}

int main(void)
{
    test_blow_up_message();
    test_nve();
    test_time_reversibility();
    test_thermostat();
    test_thread_independence();
    test_thread_range();
    return tn_test_report("test_dynamics");
}
