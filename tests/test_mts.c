/* Multiple time stepping (issue 14): the tubular vdW term every k steps with k times its impulse
 * (impulse r-RESPA, md/md.h vdw_every), on the bundled, cross-linked (10,10) film of test_vdw_continuity.
 *  - the impulse: on a slow step (a multiple of k) the forces are those of a plain call plus (k - 1) times
 *    the vdW forces, on an inner step the plain forces less the vdW forces; energies are a plain call's;
 *  - NVE: the total energy at the slow steps fluctuates by less than k times the plain run's at the same dt,
 *    and the fluctuation falls as dt^2 (halving dt at the same k divides it by more than 2.5), with no trend
 *    and the momentum conserved;
 *  - a run stopped between two slow steps and continued from its positions, velocities and step (a fresh
 *    integrator, as after a checkpoint) goes on as the uninterrupted run;
 *  - the list is rebuilt at slow steps only, and the run is bitwise that with a list rebuilt every step.
 * Usage: test_mts DATA_DIR */
#include "core/error.h"
#include "io/sample.h"
#include "md/md.h"
#include "test_systems.h"
#include <string.h>

static tn_tpm_table table;
static const char *data_dir = "tests/data";

static void read_film(tn_system *sys)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/vdw_film_cl.sample", data_dir);
    REQUIRE_OK(tn_sample_read(path, sys));
}

static void init_run(test_md *run, const tn_system *sys, double dt, int k)
{
    test_md_init(run, sys, &table, 0, dt);
    run->md.params.vdw_every = k;
}

/* Forces of sys at its step with vdw_every = k into f (energies requested); returns the potential energy. */
static double forces_at(tn_system *sys, int k, double (*f)[3])
{
    test_md run;
    init_run(&run, sys, 0.004, k);
    run.md.request.energy = 1;
    REQUIRE_OK(tn_md_compute_forces(&run.md, sys));
    memcpy(f, sys->force, (size_t)sys->n_nodes * sizeof *f);
    const double u = run.ff.potential_energy;
    test_md_destroy(&run);
    return u;
}

static void test_impulse(void)
{
    tn_system sys;
    read_film(&sys);
    const int n = sys.n_nodes, k = 3;
    double (*plain)[3] = malloc((size_t)n * sizeof *plain), (*f)[3] = malloc((size_t)n * sizeof *f);
    double (*vdw)[3] = calloc((size_t)n, sizeof *vdw);
    sys.step = 6;
    const double u_plain = forces_at(&sys, 1, plain);
    { /* the vdW forces alone */
        test_md run;
        init_run(&run, &sys, 0.004, 1);
        REQUIRE_OK(tn_neigh_build(&run.nl, &sys));
        tn_term *term = NULL;
        for (int t = 0; t < run.ff.n_terms; t++)
            if (run.ff.terms[t]->kind == TN_TERM_VDW) term = run.ff.terms[t];
        CHECK(term != NULL, "the film needs the vdW term");
        if (!term) exit(1);
        memset(sys.force, 0, (size_t)n * sizeof *sys.force);
        tn_ff_request rq = {.energy = 1};
        tn_term_result r = {0};
        REQUIRE_OK(term->compute(term, &sys, &run.nl, &rq, &r));
        memcpy(vdw, sys.force, (size_t)n * sizeof *vdw);
        test_md_destroy(&run);
    }
    double scale = 0, err_slow = 0, err_inner = 0;
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++) scale = fmax(scale, fabs(plain[i][a]) + fabs(vdw[i][a]));
    const double u_slow = forces_at(&sys, k, f); /* step 6: a slow step */
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++) err_slow = fmax(err_slow, fabs(f[i][a] - (plain[i][a] + (k - 1) * vdw[i][a])));
    sys.step = 7; /* an inner step */
    const double u_inner = forces_at(&sys, k, f);
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++) err_inner = fmax(err_inner, fabs(f[i][a] - (plain[i][a] - vdw[i][a])));
    printf("  impulse, k = %d: slow step %.1e, inner step %.1e of the largest force %.3g eV/A; energies %.1e, %.1e eV\n",
           k, err_slow / scale, err_inner / scale, scale, fabs(u_slow - u_plain), fabs(u_inner - u_plain));
    CHECK(err_slow < 1e-12 * scale, "slow step: forces differ from plain + (k - 1) vdW by %.2e eV/A", err_slow);
    CHECK(err_inner < 1e-12 * scale, "inner step: forces differ from plain - vdW by %.2e eV/A", err_inner);
    CHECK(fabs(u_slow - u_plain) < 1e-9 * fabs(u_plain) && fabs(u_inner - u_plain) < 1e-9 * fabs(u_plain),
          "energies of a plain call: %.9g, %.9g vs %.9g eV", u_slow, u_inner, u_plain);
    free(plain);
    free(f);
    free(vdw);
    tn_system_destroy(&sys);
}

typedef struct {
    double fluctuation; /* largest |E - E_0| at the slow steps [eV] */
    double trend;       /* slope of E at the slow steps [eV/ps] */
    double dp;          /* |P - P_0| [amu A/ps] */
} nve_result;

/* NVE over `time` ps at dt with vdw_every = k; energies only at the slow steps (the inner steps take the
 * path without any vdW evaluation). */
static nve_result run_nve(double dt, int k, double time)
{
    tn_system sys;
    read_film(&sys);
    test_md run;
    init_run(&run, &sys, dt, k);
    tn_md *md = &run.md;
    md->request.energy = 1;
    REQUIRE_OK(tn_md_compute_forces(md, &sys));
    const double e0 = run.ff.potential_energy + tn_system_kinetic_energy(&sys);
    double p0[3], p1[3];
    tn_system_momentum(&sys, p0);
    const long steps = lround(time / dt) / k * k;
    nve_result r = {0};
    double st = 0, se = 0, stt = 0, ste = 0, m = 0;
    for (long s = 1; s <= steps; s++) {
        md->request.energy = s % k == 0;
        REQUIRE_OK(tn_md_step(md, &sys));
        if (s % k) continue;
        const double e = run.ff.potential_energy + tn_system_kinetic_energy(&sys) - e0, t = s * dt;
        r.fluctuation = fmax(r.fluctuation, fabs(e));
        st += t, se += e, stt += t * t, ste += t * e, m += 1;
    }
    r.trend = (m * ste - st * se) / (m * stt - st * st);
    tn_system_momentum(&sys, p1);
    r.dp = sqrt((p1[0] - p0[0]) * (p1[0] - p0[0]) + (p1[1] - p0[1]) * (p1[1] - p0[1]) + (p1[2] - p0[2]) * (p1[2] - p0[2]));
    test_md_destroy(&run);
    tn_system_destroy(&sys);
    return r;
}

static void test_nve(void)
{
    const double time = 1.2; /* ps */
    tn_system probe;
    read_film(&probe);
    const int n = probe.n_nodes;
    tn_system_destroy(&probe);
    const nve_result plain = run_nve(0.004, 1, time);
    printf("  NVE %.1f ps, %d nodes: k = 1, dt 4 fs: fluctuation %.2e eV/node, trend %.1e eV/node/ps\n", time, n,
           plain.fluctuation / n, plain.trend / n);
    const int ks[2] = {2, 3};
    for (int c = 0; c < 2; c++) {
        const int k = ks[c];
        const nve_result coarse = run_nve(0.004, k, time), fine = run_nve(0.002, k, time);
        printf("  k = %d: dt 4 fs: fluctuation %.2e eV/node, trend %.1e eV/node/ps; dt 2 fs: %.2e, %.1e; ratio %.2f; "
               "|dP| %.1e\n", k, coarse.fluctuation / n, coarse.trend / n, fine.fluctuation / n, fine.trend / n,
               coarse.fluctuation / fine.fluctuation, coarse.dp);
        CHECK(coarse.fluctuation / fine.fluctuation > 2.5, "k = %d: the fluctuation falls by %.2f only when dt halves", k,
              coarse.fluctuation / fine.fluctuation);
        /* within k times that of the plain run at the same dt (measured: 1.2 at k = 2, 2.1 at k = 3) */
        CHECK(coarse.fluctuation < k * plain.fluctuation, "k = %d, dt 4 fs: fluctuation %.2e eV/node, %.2f times the plain run's",
              k, coarse.fluctuation / n, coarse.fluctuation / plain.fluctuation);
        CHECK(fabs(coarse.trend / n) < 2e-5 && fabs(fine.trend / n) < 2e-5, "k = %d: energy trend %.2e, %.2e eV/node/ps",
              k, coarse.trend / n, fine.trend / n);
        CHECK(coarse.dp < 1e-8 && fine.dp < 1e-8, "k = %d: momentum changed by %.2e", k, fmax(coarse.dp, fine.dp));
    }
}

static void test_continue_between_slow_steps(void)
{
    const int k = 3, first = 10, then = 8; /* stops at step 10: an inner step of k = 3 */
    tn_system a, b;
    read_film(&a);
    read_film(&b);
    test_md ra, rb;
    init_run(&ra, &a, 0.004, k);
    for (int s = 0; s < first + then; s++) REQUIRE_OK(tn_md_step(&ra.md, &a));
    init_run(&rb, &b, 0.004, k);
    for (int s = 0; s < first; s++) REQUIRE_OK(tn_md_step(&rb.md, &b));
    test_md_destroy(&rb);
    init_run(&rb, &b, 0.004, k); /* a fresh integrator and list: the forces of step 10 anew */
    for (int s = 0; s < then; s++) REQUIRE_OK(tn_md_step(&rb.md, &b));
    double dx = 0;
    for (int i = 0; i < a.n_nodes; i++) {
        double xa[3], xb[3];
        tn_system_unwrapped(&a, i, xa);
        tn_system_unwrapped(&b, i, xb);
        for (int c = 0; c < 3; c++) dx = fmax(dx, fabs(xa[c] - xb[c]));
    }
    printf("  stopped at step %d (k = %d) and continued %d steps: positions within %.1e A of the uninterrupted run\n",
           first, k, then, dx);
    CHECK(a.step == b.step && dx < 1e-9, "the continued run is %.2e A off (steps %ld, %ld)", dx, a.step, b.step);
    test_md_destroy(&ra);
    test_md_destroy(&rb);
    tn_system_destroy(&a);
    tn_system_destroy(&b);
}

/* The list is checked and rebuilt only at the slow steps (the inner steps do not read it), and that does
 * not change the run: with a skin of 0.05 A (rebuilds every few steps) the positions after 120 steps at
 * k = 3 are bitwise those of a run whose list is rebuilt before every step. */
static void test_list_at_slow_steps(void)
{
    const int k = 3, steps = 120;
    tn_system a, b;
    read_film(&a);
    read_film(&b);
    tn_velocities_init(&a, 600.0, 5);
    tn_velocities_init(&b, 600.0, 5);
    test_md ra, rb;
    init_run(&ra, &a, 0.004, k);
    init_run(&rb, &b, 0.004, k);
    tn_neigh_destroy(&ra.nl);
    tn_neigh_destroy(&rb.nl);
    REQUIRE_OK(tn_neigh_init(&ra.nl, tn_vdw_tpm_list_cutoff(&table, &a), 0.05, TN_TPM_OWN_TUBE_EXCLUSION));
    REQUIRE_OK(tn_neigh_init(&rb.nl, tn_vdw_tpm_list_cutoff(&table, &b), 0.05, TN_TPM_OWN_TUBE_EXCLUSION));
    ra.md.request.energy = rb.md.request.energy = 0; /* no energies: the inner steps skip the vdW term */
    ra.md.request.virial = rb.md.request.virial = 0;
    REQUIRE_OK(tn_md_compute_forces(&ra.md, &a)); /* the forces of the start (a slow or an inner step) */
    REQUIRE_OK(tn_md_compute_forces(&rb.md, &b));
    long inner_builds = 0, slow_builds = 0;
    for (int s = 1; s <= steps; s++) {
        const long before = ra.nl.n_builds;
        REQUIRE_OK(tn_md_step(&ra.md, &a));
        if (a.step % k) inner_builds += ra.nl.n_builds - before; /* the forces of step a.step were formed */
        else slow_builds += ra.nl.n_builds - before;
        REQUIRE_OK(tn_neigh_build(&rb.nl, &b)); /* the reference: a fresh list before every step */
        REQUIRE_OK(tn_md_step(&rb.md, &b));
    }
    int same = a.step == b.step;
    for (int i = 0; i < a.n_nodes && same; i++)
        same = memcmp(a.pos[i], b.pos[i], sizeof a.pos[i]) == 0 && memcmp(a.vel[i], b.vel[i], sizeof a.vel[i]) == 0;
    printf("  k = %d, skin 0.05 A, %d steps: %ld rebuilds at slow steps, %ld at inner steps; positions and velocities "
           "%s those of a list rebuilt every step\n",
           k, steps, slow_builds, inner_builds, same ? "bitwise" : "NOT");
    CHECK(inner_builds == 0, "%ld list builds at inner steps", inner_builds);
    CHECK(slow_builds >= 2, "only %ld rebuilds at slow steps: the skin does not exercise the check", slow_builds);
    CHECK(same, "the run differs from one with a list rebuilt every step");
    test_md_destroy(&ra);
    test_md_destroy(&rb);
    tn_system_destroy(&a);
    tn_system_destroy(&b);
}

static void test_refusal(void)
{
    tn_system sys;
    read_film(&sys);
    tn_forcefield ff;
    tn_ff_options opt = tn_ff_default_options();
    opt.tpm_table = &table;
    REQUIRE_OK(tn_forcefield_standard(&ff, &opt));
    tn_neigh nl;
    REQUIRE_OK(tn_neigh_init(&nl, tn_vdw_tpm_list_cutoff(&table, &sys), 2.0, TN_TPM_OWN_TUBE_EXCLUSION));
    tn_md md;
    tn_md_params p = tn_md_default_params();
    p.vdw_every = TN_MD_MAX_VDW_EVERY + 1;
    CHECK(tn_md_init(&md, &p, &ff, &nl) == TN_ERR_INPUT, "vdw_every %d accepted", p.vdw_every);
    p.vdw_every = -1;
    CHECK(tn_md_init(&md, &p, &ff, &nl) == TN_ERR_INPUT, "vdw_every -1 accepted");
    tn_neigh_destroy(&nl);
    tn_forcefield_destroy(&ff);
    tn_system_destroy(&sys);
}

int main(int argc, char **argv)
{
    if (argc > 1) data_dir = argv[1];
    load_table_10_10(&table, 0);
    test_impulse();
    test_nve();
    test_continue_between_slow_steps();
    test_list_at_slow_steps();
    test_refusal();
    tn_tpm_table_free(&table);
    return tn_test_report("test_mts");
}
