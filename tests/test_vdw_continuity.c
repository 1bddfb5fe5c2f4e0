/* Continuity of the default (segment-chain) tubular potential (issue 12): no hard switch between the
 * chain form and the segment-segment form anywhere.
 *  - the traced jump: two tubes cut from a film whose node positions differ by 2e-13 A gave a 0.197 eV
 *    jump (the T-junction rule fired on a side-by-side contact); now the same energy and forces;
 *  - path scans across every former switch (a node bending through the buckling curvature, a tube
 *    end approaching the side of another head-on through the former 2.5 A T-junction gap, an end
 *    sliding along the side through the former end-against-side distance): along each path the
 *    energy change must equal the work of the forces (trapezoid rule), so a jump or a force that is
 *    not the gradient shows up as a residual;
 *  - central differences on kinked chains inside the kink blend and on random kinked tubes;
 *  - a short NVE run of a bundled, cross-linked (10,10) film: per step, the vdW energy change equals
 *    the work of the vdW forces (a jump of the old switches was 0.05-0.35 eV).
 * Usage: test_vdw_continuity DATA_DIR [full] */
#include "core/error.h"
#include "ff/standard.h"
#include "ff/vdw_tpm.h"
#include "io/sample.h"
#include "md/md.h"
#include "neigh/neigh.h"
#include "test_systems.h"
#include <string.h>

static tn_tpm_table table;
static const char *data_dir = "tests/data";

typedef struct {
    tn_term *term, *bend;
    tn_neigh nl;
} vdw_setup;

static void setup(vdw_setup *v, tn_system *sys, tn_vdw_mode mode)
{
    REQUIRE_OK(tn_vdw_tpm_create(&table, mode, &v->term));
    tn_bend_params bp = tn_bend_default_params();
    REQUIRE_OK(tn_bend_create(&bp, &v->bend));
    REQUIRE_OK(tn_neigh_init(&v->nl, tn_vdw_tpm_list_cutoff(&table, sys), 2.0, TN_TPM_OWN_TUBE_EXCLUSION));
    REQUIRE_OK(tn_neigh_build(&v->nl, sys));
}

static void teardown(vdw_setup *v)
{
    tn_neigh_destroy(&v->nl);
    v->term->destroy(v->term);
    v->bend->destroy(v->bend);
}

/* vdW energy with the forces in sys->force (the list is rebuilt: positions may have moved far). The
 * bending term runs first, as in the force field, so that the nodes carry their buckling flags (the
 * switch of the former chain form). */
static double energy_forces(vdw_setup *v, tn_system *sys)
{
    REQUIRE_OK(tn_neigh_build(&v->nl, sys));
    tn_ff_request req = {.energy = 1};
    tn_term_result r = {0};
    REQUIRE_OK(v->bend->compute(v->bend, sys, &v->nl, &req, &r));
    r.energy = 0;
    memset(sys->force, 0, (size_t)sys->n_nodes * sizeof *sys->force);
    REQUIRE_OK(v->term->compute(v->term, sys, &v->nl, &req, &r));
    return r.energy;
}

static void read_sample(const char *name, tn_system *sys)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", data_dir, name);
    REQUIRE_OK(tn_sample_read(path, sys));
}

/* (1) The repro pair of issue 12. */
static void test_repro_pair(void)
{
    tn_system lo, hi;
    read_sample("vdw_pair_lo.sample", &lo);
    read_sample("vdw_pair_hi.sample", &hi);
    double dx = 0;
    for (int i = 0; i < lo.n_nodes; i++)
        for (int a = 0; a < 3; a++) dx = fmax(dx, fabs(lo.pos[i][a] - hi.pos[i][a]));
    vdw_setup v;
    setup(&v, &lo, TN_VDW_SEGMENT_CHAIN);
    double u_lo = energy_forces(&v, &lo), u_hi = energy_forces(&v, &hi), df = 0, fmax_ = 0;
    double (*f_lo)[3] = malloc((size_t)lo.n_nodes * sizeof *f_lo);
    energy_forces(&v, &lo);
    memcpy(f_lo, lo.force, (size_t)lo.n_nodes * sizeof *f_lo);
    energy_forces(&v, &hi);
    for (int i = 0; i < lo.n_nodes; i++)
        for (int a = 0; a < 3; a++) {
            df = fmax(df, fabs(f_lo[i][a] - hi.force[i][a]));
            fmax_ = fmax(fmax_, fabs(f_lo[i][a]));
        }
    printf("  repro pair (positions %.1e A apart): U %.8f vs %.8f eV (|dU| %.1e), max |dF| %.1e of max |F| %.3f eV/A\n", dx,
           u_lo, u_hi, fabs(u_lo - u_hi), df, fmax_);
    CHECK(fabs(u_lo - u_hi) < 1e-8, "repro pair: energies differ by %.3e eV", fabs(u_lo - u_hi));
    CHECK(df < 1e-7, "repro pair: forces differ by %.3e eV/A", df);
    CHECK(u_lo < -10.0, "the pair must bind (%g eV)", u_lo);
    free(f_lo);
    teardown(&v);
    tn_system_destroy(&lo);
    tn_system_destroy(&hi);
}

/* (2) Conditioning: the film shifted by +L_x and back (node positions change by ~1e-13 A) keeps its
 * forces to round-off. G(X2) - G(X1) as a difference of cumulative integrals lost 1e-7 eV/A where a
 * nearly parallel equivalent line passes s's axis line far away at an overlapping gap. */
static void test_conditioning(void)
{
    tn_system sys;
    read_sample("vdw_film_cl.sample", &sys);
    const int n = sys.n_nodes;
    double (*f0)[3] = malloc((size_t)n * sizeof *f0), worst = 0, fmax_ = 0;
    for (int mode = 0; mode < 2; mode++) {
        tn_system copy;
        read_sample("vdw_film_cl.sample", &copy);
        vdw_setup v;
        setup(&v, &copy, mode ? TN_VDW_SEGMENT_SEGMENT : TN_VDW_SEGMENT_CHAIN);
        double u0 = energy_forces(&v, &copy);
        memcpy(f0, copy.force, (size_t)n * sizeof *f0);
        const double lx = copy.box.length[0];
        for (int i = 0; i < n; i++) {
            volatile double x = copy.pos[i][0] + lx;
            copy.pos[i][0] = x - lx;
        }
        double u1 = energy_forces(&v, &copy);
        worst = fmax_ = 0;
        for (int i = 0; i < n; i++)
            for (int a = 0; a < 3; a++) {
                worst = fmax(worst, fabs(copy.force[i][a] - f0[i][a]));
                fmax_ = fmax(fmax_, fabs(f0[i][a]));
            }
        printf("  film shifted by +L_x and back, %s: |dU| %.1e eV, max |dF| %.1e eV/A (max |F| %.2f)\n",
               mode ? "segment-segment" : "segment-chain", fabs(u1 - u0), worst, fmax_);
        CHECK(worst < 1e-9, "%s forces change by %.2e eV/A under a round-off shift", mode ? "segment" : "chain", worst);
        CHECK(fabs(u1 - u0) < 1e-10, "energy changes by %.2e eV under a round-off shift", fabs(u1 - u0));
        teardown(&v);
        tn_system_destroy(&copy);
    }
    free(f0);
    tn_system_destroy(&sys);
}

/* Positions of a path p(s), s in [0, 1]: fills sys->pos. */
typedef void (*path_fn)(tn_system *sys, double s);

/* Energy and forces along the path in n steps; returns the largest |dU + (F_k + F_k+1)/2 . dx| (the
 * trapezoid residual: O(step^3) for a C1 energy whose forces are its gradient, the jump at a switch)
 * and the largest |dU| in *step_max. */
static double path_residual(tn_system *sys, path_fn path, int n, double *step_max, double *u_min, double *u_max,
                            tn_vdw_chain_stats *stats)
{
    vdw_setup v;
    path(sys, 0.0);
    setup(&v, sys, TN_VDW_SEGMENT_CHAIN);
    const int nn = sys->n_nodes;
    double (*x0)[3] = malloc((size_t)nn * sizeof *x0), (*f0)[3] = malloc((size_t)nn * sizeof *f0);
    double u0 = energy_forces(&v, sys), worst = 0;
    memcpy(x0, sys->pos, (size_t)nn * sizeof *x0);
    memcpy(f0, sys->force, (size_t)nn * sizeof *f0);
    *step_max = 0;
    *u_min = *u_max = u0;
    memset(stats, 0, sizeof *stats);
    for (int k = 1; k <= n; k++) {
        path(sys, (double)k / n);
        double u1 = energy_forces(&v, sys), work = 0;
        tn_vdw_chain_stats st = tn_vdw_tpm_chain_stats(v.term);
        stats->chain_visits += st.chain_visits;
        stats->chain_blended += st.chain_blended;
        stats->chain_fallback += st.chain_fallback;
        stats->chain_folded += st.chain_folded;
        for (int i = 0; i < nn; i++)
            for (int a = 0; a < 3; a++) work += 0.5 * (f0[i][a] + sys->force[i][a]) * (sys->pos[i][a] - x0[i][a]);
        worst = fmax(worst, fabs(u1 - u0 + work));
        *step_max = fmax(*step_max, fabs(u1 - u0));
        *u_min = fmin(*u_min, u1);
        *u_max = fmax(*u_max, u1);
        u0 = u1;
        memcpy(x0, sys->pos, (size_t)nn * sizeof *x0);
        memcpy(f0, sys->force, (size_t)nn * sizeof *f0);
    }
    free(x0);
    free(f0);
    teardown(&v);
    return worst;
}

/* Two (10,10) tubes of 2 nm segments in an open box; tube A's nodes, then tube B's. */
static void two_tubes(tn_system *sys, int na, int nb)
{
    tn_box box = make_box(2000.0, 0, 0, 0);
    tn_system_init(sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(sys, 10, 10, &type));
    double (*pos)[3] = calloc((size_t)(na > nb ? na : nb), sizeof *pos);
    double *l0 = malloc((size_t)(na > nb ? na : nb) * sizeof *l0);
    for (int j = 0; j < (na > nb ? na : nb); j++) {
        pos[j][0] = 1000.0 + 20.0 * j;
        pos[j][1] = 1000.0 + 100.0 * (j >= na);
        pos[j][2] = 1000.0;
        l0[j] = 20.0;
    }
    REQUIRE_OK(tn_system_add_tube(sys, type, na, (const double(*)[3])pos, NULL, NULL, l0));
    for (int j = 0; j < nb; j++) pos[j][1] = 1200.0;
    REQUIRE_OK(tn_system_add_tube(sys, type, nb, (const double(*)[3])pos, NULL, NULL, l0));
    free(pos);
    free(l0);
}

static double gap0(void) { return 2 * table.params.radius + 3.3; }

/* Path A: tube B (9 nodes along z) crossing tube A (9 nodes along y) at contact; B's node 4, at the
 * crossing, bends from 0.6 to 2.6 times the buckling angle psi_c = 2 atan(L0 / (2 R_cr)) (the kink
 * blend runs from psi_c to ~2 psi_c). */
static void path_kink(tn_system *sys, double s)
{
    const double psi_c = 2 * atan(20.0 / (2 * 275.0)), psi = psi_c * (0.6 + 2.0 * s);
    for (int j = 0; j < 9; j++) {
        sys->pos[j][0] = 1000.0 + gap0();
        sys->pos[j][1] = 920.0 + 20.0 * j;
        sys->pos[j][2] = 1003.0;
    }
    for (int j = 0; j < 9; j++) { /* two straight arms meeting at node 4, folded by psi in the x-z plane */
        double arm = 20.0 * (j - 4);
        double *p = sys->pos[9 + j];
        p[0] = 1000.0 - fabs(arm) * sin(0.5 * psi); /* away from tube A */
        p[1] = 1000.0;
        p[2] = 1000.0 + arm * cos(0.5 * psi);
    }
}

/* Path B: a tube end pointing at the side of another tube at 60 degrees, from gap 4 A to 1.5 A of its
 * end node (the T-junction rule switched where the line behind the end passed within 2R + 2.5 A of
 * the axis of s, the end-against-side rule where the end node did). */
static void path_t_junction(tn_system *sys, double s)
{
    const double gap = 4.0 - 2.5 * s, R = table.params.radius, th = 60.0 * TN_PI / 180;
    for (int j = 0; j < 9; j++) { /* tube A along y */
        sys->pos[j][0] = 1000.0;
        sys->pos[j][1] = 910.0 + 20.0 * j;
        sys->pos[j][2] = 1000.0;
    }
    for (int j = 0; j < 5; j++) { /* tube B in the x-y plane, its end (node 0) at the gap from A's axis */
        sys->pos[9 + j][0] = 1000.0 + 2 * R + gap + 20.0 * j * sin(th);
        sys->pos[9 + j][1] = 1001.3 + 20.0 * j * cos(th);
        sys->pos[9 + j][2] = 1000.4;
    }
}

/* Path C: the end of tube B slides along the side of tube A past A's end, at a 25 degree tilt and a
 * 2.9 A gap (the end-against-side distance and the "behind the end" test both change along it). */
static void path_end_slide(tn_system *sys, double s)
{
    const double R = table.params.radius, th = 25.0 * TN_PI / 180;
    for (int j = 0; j < 9; j++) {
        sys->pos[j][0] = 1000.0;
        sys->pos[j][1] = 1000.0 + 20.0 * j;
        sys->pos[j][2] = 1000.0;
    }
    const double y_end = 1150.0 + 40.0 * s; /* from inside A's span to beyond its end at y = 1160 */
    for (int j = 0; j < 5; j++) {
        sys->pos[9 + j][0] = 1000.0 + 2 * R + 2.9 + 20.0 * j * sin(th);
        sys->pos[9 + j][1] = y_end - 20.0 * j * cos(th);
        sys->pos[9 + j][2] = 1000.0;
    }
}

/* Path D (the traced jump of issue 12): tube ends side by side, overlapping by 6 A, the tubes 2 degrees
 * apart and converging behind the end of B; B approaches A sideways from a 3.6 A to a 2.4 A gap at its
 * end, so the line behind B's end passes A's axis at distances that cross the former T-junction gap. */
static void path_side_ends(tn_system *sys, double s)
{
    const double gap = 3.6 - 1.2 * s, R = table.params.radius, th = 2.0 * TN_PI / 180;
    for (int j = 0; j < 9; j++) { /* tube A along y, its end at y = 1160 */
        sys->pos[j][0] = 1000.0;
        sys->pos[j][1] = 1000.0 + 20.0 * j;
        sys->pos[j][2] = 1000.0;
    }
    for (int j = 0; j < 9; j++) { /* tube B from its end at y = 1154 towards +y, tilted away from A */
        sys->pos[9 + j][0] = 1000.0 + 2 * R + gap + 20.0 * j * sin(th);
        sys->pos[9 + j][1] = 1154.0 + 20.0 * j * cos(th);
        sys->pos[9 + j][2] = 1000.0;
    }
}

static void test_paths(void)
{
    struct {
        const char *name;
        path_fn fn;
        int na, nb;
        int expect_blend;
    } paths[4] = {{"kink through the buckling curvature", path_kink, 9, 9, 1},
                  {"tube ends side by side at 2 deg, gap 3.6 -> 2.4 A", path_side_ends, 9, 9, 0},
                  {"tube end against a side at 60 deg, gap 4 -> 1.5 A", path_t_junction, 9, 5, 0},
                  {"tube end sliding along a side past its end", path_end_slide, 9, 5, 0}};
    for (int p = 0; p < 4; p++) {
        tn_system sys;
        two_tubes(&sys, paths[p].na, paths[p].nb);
        double step_max, u_min, u_max;
        tn_vdw_chain_stats st;
        const int n = 800;
        double res = path_residual(&sys, paths[p].fn, n, &step_max, &u_min, &u_max, &st);
        printf("  path: %-48s U %.4f .. %.4f eV, largest step %.1e eV, trapezoid residual %.1e eV; visits %ld "
               "(blended %ld, pairwise %ld)\n",
               paths[p].name, u_min, u_max, step_max, res, st.chain_visits, st.chain_blended, st.chain_fallback);
        CHECK(u_max - u_min > 0.02, "path %s: the energy must change along the path", paths[p].name);
        CHECK(res < 1e-6, "path %s: energy change vs work of the forces: residual %.2e eV", paths[p].name, res);
        if (paths[p].expect_blend) {
            CHECK(st.chain_blended > 0, "path %s: the kink blend must be crossed", paths[p].name);
            CHECK(st.chain_fallback > 0, "path %s: the pairwise end of the blend must be reached", paths[p].name);
        }
        CHECK(st.chain_folded == 0, "path %s: the folded-chain guard fired", paths[p].name);
        tn_system_destroy(&sys);
    }
}

/* Central differences of the vdW energy against its forces for every node of sys. */
static double fd_error(vdw_setup *v, tn_system *sys, double *fscale)
{
    const int n = sys->n_nodes;
    double (*force)[3] = malloc((size_t)n * sizeof *force);
    energy_forces(v, sys);
    memcpy(force, sys->force, (size_t)n * sizeof *force);
    *fscale = 0;
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++) *fscale = fmax(*fscale, fabs(force[i][a]));
    double worst = 0;
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++) {
            double x0 = sys->pos[i][a], e = 1e-5;
            sys->pos[i][a] = x0 + e;
            double up = energy_forces(v, sys);
            sys->pos[i][a] = x0 - e;
            double dn = energy_forces(v, sys);
            sys->pos[i][a] = x0;
            worst = fmax(worst, fabs(-(up - dn) / (2 * e) - force[i][a]));
        }
    free(force);
    energy_forces(v, sys);
    return worst / *fscale;
}

/* (3) Finite differences inside the kink blend (the kinked node at the crossing, then at the end of
 * the chain where its bending neighbour is outside the chain), and on random kinked tubes in a
 * periodic box. */
static void test_fd(void)
{
    const double at[3] = {0.45, 0.25, 0.3}; /* psi = 1.5, 1.1, 1.2 psi_c */
    for (int c = 0; c < 3; c++) {
        tn_system sys;
        two_tubes(&sys, 9, 9);
        path_kink(&sys, at[c]);
        if (c == 2) /* move tube A along B so that the kinked node sits near the edge of B's chain */
            for (int j = 0; j < 9; j++) sys.pos[j][2] += 38.0;
        vdw_setup v;
        setup(&v, &sys, TN_VDW_SEGMENT_CHAIN);
        double fscale, err = fd_error(&v, &sys, &fscale);
        tn_vdw_chain_stats st = tn_vdw_tpm_chain_stats(v.term);
        printf("  kinked chain %d: FD error %.1e of max |F| %.3f eV/A; visits %ld, blended %ld\n", c, err, fscale,
               st.chain_visits, st.chain_blended);
        CHECK(st.chain_blended > 0, "kinked chain %d: no blended visit", c);
        CHECK(err < 1e-6, "kinked chain %d: forces vs central differences %.2e", c, err);
        teardown(&v);
        tn_system_destroy(&sys);
    }
    /* random tubes with turns up to 0.2 rad per node (psi_c = 0.073 rad): kinks everywhere */
    tn_system sys;
    tn_box box = make_box(200.0, 1, 1, 1);
    make_random_chains(&sys, &box, 6, 8, 20.0, 10, 10, 0.2, 0.02, 11);
    vdw_setup v;
    setup(&v, &sys, TN_VDW_SEGMENT_CHAIN);
    double fscale, err = fd_error(&v, &sys, &fscale), u = energy_forces(&v, &sys);
    tn_vdw_chain_stats st = tn_vdw_tpm_chain_stats(v.term);
    printf("  random kinked tubes: U %.4f eV, FD error %.1e of max |F| %.3f eV/A; visits %ld, blended %ld, pairwise %ld\n",
           u, err, fscale, st.chain_visits, st.chain_blended, st.chain_fallback);
    CHECK(st.chain_blended > 0 && st.chain_visits > st.chain_blended, "random kinked tubes: blended %ld of %ld",
          st.chain_blended, st.chain_visits);
    CHECK(err < 1e-6, "random kinked tubes: forces vs central differences %.2e", err);
    teardown(&v);
    tn_system_destroy(&sys);
}

/* (4) NVE of a bundled, cross-linked (10,10) film (56 tubes of 40 nm, 2 nm segments, 15 ps at
 * 10,000 K and 5 ps at 300 K between pistons, 1,120 CLs of SS_10_10 and PL_1, then 7 ps at 300 K):
 * per step of 2 fs the change of the vdW energy equals the trapezoid work of the vdW forces, and the
 * total energy has no trend beyond the Verlet fluctuation. */
static void test_film_nve(int steps)
{
    tn_system sys;
    read_sample("vdw_film_cl.sample", &sys);
    test_md run;
    const double dt = 0.002;
    test_md_init(&run, &sys, &table, 0, dt);
    tn_md *md = &run.md;
    tn_forcefield *ff = &run.ff;
    tn_neigh *nl = &run.nl;
    md->request.energy = 1;
    REQUIRE_OK(tn_md_compute_forces(md, &sys));
    tn_term *vdw = NULL;
    for (int t = 0; t < ff->n_terms; t++)
        if (ff->terms[t]->kind == TN_TERM_VDW) vdw = ff->terms[t];
    CHECK(vdw != NULL, "the film needs the vdW term");
    const int n = sys.n_nodes;
    double (*saved)[3] = malloc((size_t)n * sizeof *saved), (*f_prev)[3] = malloc((size_t)n * sizeof *f_prev);
    double (*x_prev)[3] = malloc((size_t)n * sizeof *x_prev);
    double *e_total = malloc((size_t)(steps + 1) * sizeof *e_total);
    /* the vdW part alone at the current positions (the md's list is valid for them) */
#define VDW_ALONE(u_out, f_out)                                                         \
    do {                                                                                \
        memcpy(saved, sys.force, (size_t)n * sizeof *saved);                            \
        memset(sys.force, 0, (size_t)n * sizeof *sys.force);                            \
        tn_ff_request rq = {.energy = 1};                                               \
        tn_term_result rr = {0};                                                        \
        REQUIRE_OK(vdw->compute(vdw, &sys, nl, &rq, &rr));                             \
        memcpy(f_out, sys.force, (size_t)n * sizeof *saved);                            \
        memcpy(sys.force, saved, (size_t)n * sizeof *saved);                            \
        u_out = rr.energy;                                                              \
    } while (0)
    double u_prev;
    VDW_ALONE(u_prev, f_prev);
    for (int i = 0; i < n; i++) tn_system_unwrapped(&sys, i, x_prev[i]);
    e_total[0] = ff->potential_energy + tn_system_kinetic_energy(&sys);
    double worst = 0, du_max = 0, p0[3];
    tn_system_momentum(&sys, p0);
    long blended = 0, visits = 0;
    double (*f_now)[3] = malloc((size_t)n * sizeof *f_now);
    for (int s = 1; s <= steps; s++) {
        REQUIRE_OK(tn_md_step(md, &sys));
        e_total[s] = ff->potential_energy + tn_system_kinetic_energy(&sys);
        double u_now, work = 0;
        VDW_ALONE(u_now, f_now);
        tn_vdw_chain_stats st = tn_vdw_tpm_chain_stats(vdw);
        blended += st.chain_blended;
        visits += st.chain_visits;
        for (int i = 0; i < n; i++) {
            double x[3];
            tn_system_unwrapped(&sys, i, x);
            for (int a = 0; a < 3; a++) {
                work += 0.5 * (f_prev[i][a] + f_now[i][a]) * (x[a] - x_prev[i][a]);
                x_prev[i][a] = x[a];
            }
        }
        worst = fmax(worst, fabs(u_now - u_prev + work));
        du_max = fmax(du_max, fabs(u_now - u_prev));
        u_prev = u_now;
        memcpy(f_prev, f_now, (size_t)n * sizeof *f_now);
    }
#undef VDW_ALONE
    /* linear trend of the total energy over the run */
    double st_ = 0, se = 0, stt = 0, ste = 0;
    for (int s = 0; s <= steps; s++) {
        double t = s * dt;
        st_ += t, se += e_total[s], stt += t * t, ste += t * e_total[s];
    }
    double m = steps + 1, slope = (m * ste - st_ * se) / (m * stt - st_ * st_), p1[3];
    tn_system_momentum(&sys, p1);
    double dp = sqrt((p1[0] - p0[0]) * (p1[0] - p0[0]) + (p1[1] - p0[1]) * (p1[1] - p0[1]) + (p1[2] - p0[2]) * (p1[2] - p0[2]));
    printf("  film NVE, %d steps of 2 fs (%d nodes, %d CLs): vdW work residual per step <= %.1e eV (largest vdW step "
           "%.1e eV), total-energy trend %.1e eV/node/ps, |dP| %.1e; %.1f %% of %ld chain visits blended\n",
           steps, n, sys.crosslinks.n, worst, du_max, slope / n, dp, 100.0 * blended / (double)visits, visits);
    CHECK(worst < 1e-3, "film NVE: a vdW energy step differs from the work of its forces by %.2e eV", worst);
    CHECK(fabs(slope / n) < 2e-5, "film NVE: total-energy trend %.2e eV/node/ps", slope / n);
    CHECK(dp < 1e-8, "film NVE: momentum changed by %.2e", dp);
    free(saved);
    free(f_prev);
    free(f_now);
    free(x_prev);
    free(e_total);
    test_md_destroy(&run);
    tn_system_destroy(&sys);
}

int main(int argc, char **argv)
{
    if (argc > 1) data_dir = argv[1];
    int full = argc > 2 && strcmp(argv[2], "full") == 0;
    load_table_10_10(&table, full);
    test_repro_pair();
    test_conditioning();
    test_paths();
    test_fd();
    test_film_nve(full ? 2500 : 250);
    tn_tpm_table_free(&table);
    return tn_test_report("test_vdw_continuity");
}
