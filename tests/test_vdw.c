/* The tubular vdW term in a system: finite-difference forces of the total energy, zero total force
 * and torque, virial, NVE of two parallel (10,10) tubes released at a 4 A gap, periodic images.
 * Usage: test_vdw [full] (full: production tables and the long NVE run). */
#include "core/error.h"
#include "ff/bend.h"
#include "ff/standard.h"
#include "ff/stretch.h"
#include "ff/vdw_tpm.h"
#include "md/md.h"
#include "neigh/neigh.h"
#include "test_systems.h"
#include "core/util.h"
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

static tn_tpm_table table;

static void load_table(int coarse)
{
    tn_tube_type tt;
    REQUIRE_OK(tn_tube_type_init(&tt, 10, 10));
    tn_tpm_params p = tn_tpm_default_params(tt.radius);
    if (coarse) p.n_h = p.n_x = 300;
    REQUIRE_OK(tn_tpm_table_build(&p, &table));
}

static double vdw_energy(tn_term *term, tn_system *sys, tn_neigh *nl)
{
    tn_ff_request req = {.energy = 1};
    tn_term_result r = {0};
    memset(sys->force, 0, (size_t)sys->n_nodes * sizeof *sys->force);
    REQUIRE_OK(term->compute(term, sys, nl, &req, &r));
    return r.energy;
}

/* Tubes crossing and lying side by side at contact distance, with bends and a periodic boundary. */
static void make_contact_system(tn_system *sys, int periodic)
{
    tn_box box = make_box(240.0, periodic, periodic, 0);
    tn_system_init(sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(sys, 10, 10, &type));
    const double h = 2 * 6.78478 + 3.3;
    double pos[8][3], l0[8];
    for (int t = 0; t < 4; t++) {
        for (int j = 0; j < 7; j++) {
            double s = -60 + 20 * j, wiggle = 0.3 * sin(0.7 * j + t);
            switch (t) {
            case 0: pos[j][0] = 120 + s; pos[j][1] = 110 + wiggle; pos[j][2] = 50; break;               /* along x */
            case 1: pos[j][0] = 120 + s * 0.96; pos[j][1] = 110 + h + 0.01 * s + wiggle; pos[j][2] = 50.5; break;
            case 2: pos[j][0] = 115 + wiggle; pos[j][1] = 120 + s; pos[j][2] = 50 + h + 0.4; break;    /* crossing */
            default: pos[j][0] = 5 + 0.5 * s; pos[j][1] = 200 + 0.8 * s; pos[j][2] = 50 + 0.05 * s; break; /* across the boundary */
            }
            l0[j] = 20.0;
        }
        REQUIRE_OK(tn_system_add_tube(sys, type, 7, (const double(*)[3])pos, NULL, NULL, l0));
    }
}

static tn_vdw_mode mode = TN_VDW_SEGMENT_CHAIN;
static const char *mode_name(void) { return mode == TN_VDW_SEGMENT_CHAIN ? "segment-chain" : "segment-segment"; }

/* Layers of six wavy tubes of 10 segments, crossing from layer to layer, in contact (periodic box). */
static void make_layered_system(tn_system *sys, int layers)
{
    tn_box box = make_box(240.0, 1, 1, 0);
    tn_system_init(sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(sys, 10, 10, &type));
    double pos[11][3], l0[11];
    for (int t = 0; t < 6 * layers; t++) {
        const int layer = t / 6, row = t % 6;
        for (int j = 0; j < 11; j++) {
            const double along = 20.0 + 20.0 * j, across = 20.0 + 17.5 * row + 0.6 * sin(0.9 * j + t);
            pos[j][0] = layer % 2 ? across : along;
            pos[j][1] = layer % 2 ? along : across;
            pos[j][2] = 20.0 + 17.2 * layer + 0.4 * cos(1.3 * j + 0.5 * t);
            l0[j] = 20.0;
        }
        REQUIRE_OK(tn_system_add_tube(sys, type, 11, (const double(*)[3])pos, NULL, NULL, l0));
    }
}

/* The vdW energy and forces (into sys->force) of sys with a term and list of their own. */
static double vdw_energy_of_new_term(tn_system *sys)
{
    tn_term *term;
    REQUIRE_OK(tn_vdw_tpm_create(&table, mode, &term));
    tn_neigh nl;
    REQUIRE_OK(tn_neigh_init(&nl, tn_vdw_tpm_list_cutoff(&table, sys), 2.0, TN_TPM_OWN_TUBE_EXCLUSION));
    REQUIRE_OK(tn_neigh_build(&nl, sys));
    const double e = vdw_energy(term, sys, &nl);
    tn_neigh_destroy(&nl);
    term->destroy(term);
    return e;
}

static void test_fd_and_balance(void)
{
    for (int periodic = 0; periodic < 2; periodic++) {
        tn_system sys;
        make_contact_system(&sys, periodic);
        tn_term *term;
        REQUIRE_OK(tn_vdw_tpm_create(&table, mode, &term));
        tn_neigh nl;
        REQUIRE_OK(tn_neigh_init(&nl, tn_vdw_tpm_list_cutoff(&table, &sys), 2.0, TN_TPM_OWN_TUBE_EXCLUSION));
        REQUIRE_OK(tn_neigh_build(&nl, &sys));
        tn_ff_request req = {.energy = 1, .virial = 1, .node_energy = 1};
        tn_term_result r = {0};
        memset(sys.force, 0, (size_t)sys.n_nodes * sizeof *sys.force);
        memset(sys.node_energy, 0, (size_t)sys.n_nodes * sizeof *sys.node_energy);
        REQUIRE_OK(term->compute(term, &sys, &nl, &req, &r));
        int n = sys.n_nodes;
        double (*force)[3] = malloc((size_t)n * sizeof *force);
        memcpy(force, sys.force, (size_t)n * sizeof *force);
        double fscale = 0, sum[3] = {0, 0, 0}, torque[3] = {0, 0, 0}, esum = 0, virial[3][3] = {{0}};
        for (int i = 0; i < n; i++) {
            double x[3];
            tn_system_unwrapped(&sys, i, x);
            esum += sys.node_energy[i];
            for (int a = 0; a < 3; a++) {
                fscale = fscale > fabs(force[i][a]) ? fscale : fabs(force[i][a]);
                sum[a] += force[i][a];
                for (int b = 0; b < 3; b++) virial[a][b] += x[a] * force[i][b];
            }
            torque[0] += x[1] * force[i][2] - x[2] * force[i][1];
            torque[1] += x[2] * force[i][0] - x[0] * force[i][2];
            torque[2] += x[0] * force[i][1] - x[1] * force[i][0];
        }
        CHECK(r.energy < -5.0, "contact system must bind (E = %g eV)", r.energy);
        CHECK_CLOSE(esum, r.energy, 1e-10, 1e-12);
        for (int a = 0; a < 3; a++) {
            CHECK(fabs(sum[a]) < 1e-10 * fscale * n, "total force %g", sum[a]);
            if (!periodic) {
                CHECK(fabs(torque[a]) < 1e-9 * fscale * n * 100, "total torque %g", torque[a]);
                for (int b = 0; b < 3; b++)
                    CHECK(fabs(virial[a][b] - r.virial[a][b]) < 1e-8 * (fabs(virial[a][b]) + fscale * 100),
                          "virial[%d][%d] %g vs %g", a, b, r.virial[a][b], virial[a][b]);
            }
        }
        /* Best of three steps (1e-4 .. 1e-6 A): near-parallel pairs (tubes 0 and 1) carry ~1e-11 eV of round-off in the
         * energy, which limits small steps (see test_tpm_segment). */
        double worst = 0;
        for (int i = 0; i < n; i++)
            for (int a = 0; a < 3; a++) {
                double best = INFINITY;
                for (double e = 1e-4; e > 5e-7; e /= 10) {
                    double x0 = sys.pos[i][a];
                    sys.pos[i][a] = x0 + e;
                    double up = vdw_energy(term, &sys, &nl);
                    sys.pos[i][a] = x0 - e;
                    double dn = vdw_energy(term, &sys, &nl);
                    sys.pos[i][a] = x0;
                    best = fmin(best, fabs(-(up - dn) / (2 * e) - force[i][a]) / fscale);
                }
                worst = fmax(worst, best);
            }
        printf("  %s, %s box: E_vdW = %.6f eV, max |F| = %.4f eV/A, FD error %.1e of max |F|, |sum F| = %.1e\n",
               mode_name(), periodic ? "periodic" : "open", r.energy, fscale, worst, fabs(sum[0]) + fabs(sum[1]) + fabs(sum[2]));
        CHECK(worst < 1e-6, "vdW forces vs finite differences: %.2e", worst);
        free(force);
        tn_neigh_destroy(&nl);
        term->destroy(term);
        tn_system_destroy(&sys);
    }
}

/* The same configuration translated by a box vector (and wrapped) gives the same energy and forces. */
static void test_periodic_images(void)
{
    tn_system a, b;
    make_contact_system(&a, 1);
    make_contact_system(&b, 1);
    for (int i = 0; i < b.n_nodes; i++) {
        b.pos[i][0] += 240.0 * 0.37; /* not a box vector: a shift; then images must not matter */
        b.pos[i][1] -= 240.0 * 0.81;
        tn_box_wrap(&b.box, b.pos[i], b.image[i]);
    }
    tn_term *term;
    REQUIRE_OK(tn_vdw_tpm_create(&table, mode, &term));
    tn_neigh na, nb;
    REQUIRE_OK(tn_neigh_init(&na, tn_vdw_tpm_list_cutoff(&table, &a), 2.0, TN_TPM_OWN_TUBE_EXCLUSION));
    REQUIRE_OK(tn_neigh_init(&nb, tn_vdw_tpm_list_cutoff(&table, &b), 2.0, TN_TPM_OWN_TUBE_EXCLUSION));
    REQUIRE_OK(tn_neigh_build(&na, &a));
    REQUIRE_OK(tn_neigh_build(&nb, &b));
    double ea = vdw_energy(term, &a, &na), eb = vdw_energy(term, &b, &nb), worst = 0;
    for (int i = 0; i < a.n_nodes; i++)
        for (int k = 0; k < 3; k++) worst = fmax(worst, fabs(a.force[i][k] - b.force[i][k]));
    printf("  translated periodic system: energy difference %.1e eV, force difference %.1e eV/A\n", fabs(ea - eb), worst);
    CHECK(fabs(ea - eb) < 1e-9 * fabs(ea), "translation changes the energy: %.12g vs %.12g", ea, eb);
    CHECK(worst < 1e-7, "translation changes forces by %g", worst); /* round-off of near-parallel pairs */
    tn_neigh_destroy(&na);
    tn_neigh_destroy(&nb);
    term->destroy(term);
    tn_system_destroy(&a);
    tn_system_destroy(&b);
}

/* Two parallel (10,10) tubes, 20 segments of 2 nm, released at a 4 A gap in NVE. */
static void test_nve_pair(long steps)
{
    tn_box box = make_box(2000.0, 0, 0, 0);
    tn_system sys;
    tn_system_init(&sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(&sys, 10, 10, &type));
    double pos[21][3], l0[21];
    const double gap0 = 4.0, R = table.params.radius;
    for (int t = 0; t < 2; t++) {
        for (int j = 0; j < 21; j++) {
            pos[j][0] = 1000 + (t ? 2 * R + gap0 : 0);
            pos[j][1] = 1000;
            pos[j][2] = 800 + 20.0 * j;
            l0[j] = 20.0;
        }
        REQUIRE_OK(tn_system_add_tube(&sys, type, 21, (const double(*)[3])pos, NULL, NULL, l0));
    }
    test_md run; /* the collision at gap 2.8 A is stiff: 5 fs gives 1.1e-4 eV per node, 2.5 fs 2.8e-5 */
    test_md_init(&run, &sys, &table, mode == TN_VDW_SEGMENT_SEGMENT, 0.0025);
    tn_md *md = &run.md;
    tn_forcefield *ff = &run.ff;
    REQUIRE_OK(tn_md_compute_forces(md, &sys));
    double e0 = ff->potential_energy + tn_system_kinetic_energy(&sys), max_drift = 0, gap_min = 1e9, gap_max = 0;
    double gap_sum = 0, p_max = 0;
    long count = 0;
    for (long s = 1; s <= steps; s++) {
        REQUIRE_OK(tn_md_step(md, &sys));
        if (s % 20) continue;
        double e = ff->potential_energy + tn_system_kinetic_energy(&sys);
        max_drift = fmax(max_drift, fabs(e - e0));
        double cx[2] = {0, 0};
        for (int i = 0; i < sys.n_nodes; i++) cx[sys.tube[i]] += sys.pos[i][0] / 21.0;
        double gap = cx[1] - cx[0] - 2 * R;
        gap_min = fmin(gap_min, gap);
        gap_max = fmax(gap_max, gap);
        gap_sum += gap;
        count++;
        double p[3];
        tn_system_momentum(&sys, p);
        p_max = fmax(p_max, sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]));
    }
    double gap_mean = gap_sum / count;
    printf("  %s NVE pair, %ld steps of 2.5 fs: gap %.3f .. %.3f A (mean %.3f), |dE| <= %.2e eV (%.2e per node), |P| <= %.1e\n",
           mode_name(), steps, gap_min, gap_max, gap_mean, max_drift, max_drift / sys.n_nodes, p_max);
    CHECK(gap_max < 4.05 && gap_min > 2.3 && gap_min < 3.14, "the pair must oscillate about the equilibrium gap");
    CHECK(gap_mean > 2.9 && gap_mean < 3.6, "mean gap %.3f A should be near 3.14 A", gap_mean);
    CHECK(max_drift / sys.n_nodes < 5e-5, "energy drift %.2e eV per node", max_drift / sys.n_nodes);
    CHECK(p_max < 1e-8, "momentum %.2e", p_max);
    test_md_destroy(&run);
    tn_system_destroy(&sys);
}

/* One segment s crossing a chain of tube B (spec 3.7): forces vs central differences for chains
 * without ends (weights in transition), with one end, two ends, a one-segment tube, and the end
 * blend exercised with R_skin = -6 A (spec 6 F). */
static void chain_system(tn_system *sys, int chain_case)
{
    tn_box box = make_box(1000.0, 0, 0, 0);
    for (int a = 0; a < 3; a++) box.lo[a] = -500, box.hi[a] = 500;
    tn_system_init(sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(sys, 10, 10, &type));
    double h = 2 * table.params.radius + 3.3;
    double a[2][3] = {{h, -10, 3}, {h + 0.5, 10, -2}};
    REQUIRE_OK(tn_system_add_tube(sys, type, 2, (const double(*)[3])a, NULL, NULL, NULL));
    int nb = chain_case == 0 ? 12 : (chain_case == 1 ? 4 : (chain_case == 2 ? 2 : 7));
    double b[12][3];
    for (int j = 0; j < nb; j++) {
        double z = chain_case == 0 ? -110 + 20 * j : (chain_case == 1 ? -25 + 20 * j : (chain_case == 2 ? -8 + 20 * j : -5 + 20 * j));
        b[j][0] = 0.3 * sin(0.3 * j);
        b[j][1] = 0.02 * z * z / 20;
        b[j][2] = z;
    }
    REQUIRE_OK(tn_system_add_tube(sys, type, nb, (const double(*)[3])b, NULL, NULL, NULL));
}

static void test_chain_forces(void)
{
    const char *names[4] = {"no end, weights in transition", "two ends (4 nodes)", "one-segment tube", "one end"};
    for (int skin_case = 0; skin_case < 2; skin_case++)
        for (int c = 0; c < 4; c++) {
            tn_system sys;
            chain_system(&sys, c);
            tn_term *term;
            REQUIRE_OK(tn_vdw_tpm_create(&table, TN_VDW_SEGMENT_CHAIN, &term));
            double r_skin = skin_case ? -6.0 : 1.0;
            tn_vdw_tpm_set_weight_skin(term, r_skin);
            tn_neigh nl;
            REQUIRE_OK(tn_neigh_init(&nl, tn_vdw_tpm_list_cutoff(&table, &sys), 2.0, TN_TPM_OWN_TUBE_EXCLUSION));
            REQUIRE_OK(tn_neigh_build(&nl, &sys));
            double e0 = vdw_energy(term, &sys, &nl);
            int n = sys.n_nodes;
            double (*force)[3] = malloc((size_t)n * sizeof *force);
            memcpy(force, sys.force, (size_t)n * sizeof *force);
            double fscale = 0, sum[3] = {0, 0, 0}, torque[3] = {0, 0, 0};
            for (int i = 0; i < n; i++) {
                for (int a = 0; a < 3; a++) {
                    fscale = fmax(fscale, fabs(force[i][a]));
                    sum[a] += force[i][a];
                }
                torque[0] += sys.pos[i][1] * force[i][2] - sys.pos[i][2] * force[i][1];
                torque[1] += sys.pos[i][2] * force[i][0] - sys.pos[i][0] * force[i][2];
                torque[2] += sys.pos[i][0] * force[i][1] - sys.pos[i][1] * force[i][0];
            }
            double worst = 0;
            for (int i = 0; i < n; i++)
                for (int a = 0; a < 3; a++) {
                    double x0 = sys.pos[i][a], e = 1e-5;
                    sys.pos[i][a] = x0 + e;
                    double up = vdw_energy(term, &sys, &nl);
                    sys.pos[i][a] = x0 - e;
                    double dn = vdw_energy(term, &sys, &nl);
                    sys.pos[i][a] = x0;
                    worst = fmax(worst, fabs(-(up - dn) / (2 * e) - force[i][a]) / fscale);
                }
            double bal = 0;
            for (int a = 0; a < 3; a++) bal = fmax(bal, fmax(fabs(sum[a]), fabs(torque[a]) / 100.0) / fscale);
            printf("  chain, %-32s R_skin %+.0f A: E = %.6f eV, FD error %.1e, |sum F|, |sum r x F|/100 A <= %.1e\n",
                   names[c], r_skin, e0, worst, bal);
            CHECK(e0 < -0.5, "the crossing must bind (%g eV)", e0);
            CHECK(worst < 1e-6, "chain forces (%s, R_skin %g): %.2e", names[c], r_skin, worst);
            CHECK(bal < 1e-11, "chain force/torque balance: %.2e", bal);
            free(force);
            tn_neigh_destroy(&nl);
            term->destroy(term);
            tn_system_destroy(&sys);
        }
}

/* Tubes a (na nodes) and b (nb nodes) alone in an open box of side `side`: the vdW energy in mode m, the
 * forces into forces[na + nb] (may be NULL) and the term's chain visits, of the call and in total, into
 * stats[2] (may be NULL). */
static double two_tube_energy(double side, const double (*a)[3], int na, const double (*b)[3], int nb, tn_vdw_mode m,
                              double (*forces)[3], tn_vdw_chain_stats *stats)
{
    tn_box box = make_box(side, 0, 0, 0);
    tn_system sys;
    tn_system_init(&sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(&sys, 10, 10, &type));
    REQUIRE_OK(tn_system_add_tube(&sys, type, na, a, NULL, NULL, NULL));
    REQUIRE_OK(tn_system_add_tube(&sys, type, nb, b, NULL, NULL, NULL));
    tn_term *term;
    REQUIRE_OK(tn_vdw_tpm_create(&table, m, &term));
    tn_neigh nl;
    REQUIRE_OK(tn_neigh_init(&nl, tn_vdw_tpm_list_cutoff(&table, &sys), 2.0, TN_TPM_OWN_TUBE_EXCLUSION));
    REQUIRE_OK(tn_neigh_build(&nl, &sys));
    const double u = vdw_energy(term, &sys, &nl);
    if (forces) memcpy(forces, sys.force, (size_t)(na + nb) * sizeof *forces);
    if (stats) {
        stats[0] = tn_vdw_tpm_chain_stats(term);
        stats[1] = tn_vdw_tpm_chain_stats_total(term);
    }
    tn_neigh_destroy(&nl);
    term->destroy(term);
    tn_system_destroy(&sys);
    return u;
}

/* Spec 6 E3: (i) a straight chain slid along its axis past a crossing segment leaves U constant;
 * (ii) a one-segment tube in range: U(s, c) = U_SS up to the G integral vs its quadrature;
 * (iv) a segment entering the member set changes nothing (no jump). */
static void test_chain_invariants(void)
{
    double h = 2 * table.params.radius + 3.14, worst_slide = 0, u_first = 0;
    for (int k = 0; k <= 20; k++) {
        double a[21][3], b[31][3]; /* both tubes long: no end within reach, both visits are chains */
        for (int j = 0; j < 21; j++) {
            a[j][0] = 1000 + h;
            a[j][1] = 790 + 20.0 * j;
            a[j][2] = 1000;
        }
        for (int j = 0; j < 31; j++) {
            b[j][0] = 1000;
            b[j][1] = 1000;
            b[j][2] = 700 + 20.0 * j + k; /* slide by 0 .. 20 A */
        }
        const double u = two_tube_energy(2000.0, (const double(*)[3])a, 21, (const double(*)[3])b, 31, TN_VDW_SEGMENT_CHAIN,
                                         NULL, NULL);
        if (k == 0) u_first = u;
        worst_slide = fmax(worst_slide, fabs(u - u_first));
    }
    printf("  straight chain slid along itself past a crossing tube by 0..20 A: U = %.8f eV, variation %.1e eV\n", u_first,
           worst_slide);
    CHECK(worst_slide < 1e-9, "corrugation of a straight chain: %.2e eV", worst_slide);
    /* (ii) centred 90-degree pair of E2 (gap 3.1443 A): one-segment tube, both visits. */
    for (int m = 0; m < 2; m++) {
        tn_box box = make_box(1000.0, 0, 0, 0);
        tn_system sys;
        tn_system_init(&sys, &box);
        int type;
        REQUIRE_OK(tn_system_add_type(&sys, 10, 10, &type));
        double g = 2 * table.params.radius + 3.1443;
        double a[2][3] = {{500 + g, 490, 500}, {500 + g, 510, 500}}, b[2][3] = {{500, 500, 490}, {500, 500, 510}};
        REQUIRE_OK(tn_system_add_tube(&sys, type, 2, (const double(*)[3])a, NULL, NULL, NULL));
        REQUIRE_OK(tn_system_add_tube(&sys, type, 2, (const double(*)[3])b, NULL, NULL, NULL));
        tn_term *term;
        REQUIRE_OK(tn_vdw_tpm_create(&table, m ? TN_VDW_SEGMENT_SEGMENT : TN_VDW_SEGMENT_CHAIN, &term));
        tn_neigh nl;
        REQUIRE_OK(tn_neigh_init(&nl, tn_vdw_tpm_list_cutoff(&table, &sys), 2.0, TN_TPM_OWN_TUBE_EXCLUSION));
        REQUIRE_OK(tn_neigh_build(&nl, &sys));
        double u = vdw_energy(term, &sys, &nl);
        printf("  crossed one-segment tubes at 90 deg, gap 3.1443 A, %s: U = %.6f eV (spec -1.201173)\n",
               m ? "segment-segment" : "segment-chain", u);
        CHECK_CLOSE(u, -1.201173, 1e-4, 0);
        tn_neigh_destroy(&nl);
        term->destroy(term);
        tn_system_destroy(&sys);
    }
}

/* Energy of a system of tube A (fixed) and tube B shifted by `shift` (3-vector), with forces. */
static double shifted_energy(const double (*a)[3], int na, const double (*b)[3], int nb, const double shift[3],
                             double *axial_force_b, const double axis[3])
{
    double moved[40][3], forces[80][3];
    if (nb > 40 || na + nb > 80) {
        fprintf(stderr, "shifted_energy: %d + %d nodes, more than its buffers hold\n", na, nb);
        exit(1);
    }
    for (int j = 0; j < nb; j++)
        for (int k = 0; k < 3; k++) moved[j][k] = b[j][k] + shift[k];
    const double u = two_tube_energy(4000.0, a, na, (const double(*)[3])moved, nb, mode, forces, NULL);
    if (axial_force_b) {
        *axial_force_b = 0;
        for (int j = 0; j < nb; j++)
            for (int k = 0; k < 3; k++) *axial_force_b += forces[na + j][k] * axis[k];
    }
    return u;
}

/* The visit counters of the chain form (tn_vdw_chain_stats; md --json reports them as fractions): two
 * parallel 200 A (10,10) tubes side by side. At contact every visit interacts and the visits near the
 * tube ends evaluate them; with the axes h_max + 2 A apart the tubes are still members of each other's
 * chains (the member range reaches some 20 A beyond h_max) but every equivalent line lies beyond reach:
 * all visits are counted out of reach, with no energy and no force. */
static void test_visit_counts(void)
{
    const double R = table.params.radius, gaps[2] = {2 * R + 3.144, table.h_max + 2.0};
    for (int g = 0; g < 2; g++) {
        double a[11][3], b[11][3], forces[22][3];
        for (int j = 0; j < 11; j++) {
            a[j][0] = 2000, a[j][1] = 2000, a[j][2] = 1900 + 20.0 * j;
            b[j][0] = 2000 + gaps[g], b[j][1] = 2000, b[j][2] = 1900 + 20.0 * j;
        }
        tn_vdw_chain_stats stats[2];
        const double u = two_tube_energy(4000.0, (const double(*)[3])a, 11, (const double(*)[3])b, 11, TN_VDW_SEGMENT_CHAIN,
                                         forces, stats);
        const tn_vdw_chain_stats st = stats[0];
        double f_largest = 0;
        for (int i = 0; i < 22; i++)
            for (int k = 0; k < 3; k++) f_largest = fmax(f_largest, fabs(forces[i][k]));
        printf("  visit counts, axes %.2f A apart: %ld visits, %ld out of reach, %ld with a tube end; U = %.4f eV\n", gaps[g],
               st.chain_visits, st.chain_out_of_reach, st.chain_ends, u);
        CHECK(st.chain_visits == 20 && stats[1].chain_visits == st.chain_visits && stats[1].chain_ends == st.chain_ends,
              "%ld visits (each segment sees the other tube once), %ld in total", st.chain_visits, stats[1].chain_visits);
        if (g == 0) {
            CHECK(st.chain_out_of_reach == 0 && u < -0.9 * 200.0 * table.well_depth, "contact: %ld visits out of reach, U = %g eV",
                  st.chain_out_of_reach, u); /* about -200 A x the well depth */
            CHECK(st.chain_ends > 0 && st.chain_ends < st.chain_visits, "contact: %ld of %ld visits with a tube end",
                  st.chain_ends, st.chain_visits);
        } else {
            CHECK(st.chain_out_of_reach == st.chain_visits && st.chain_ends == 0, "apart: %ld of %ld visits out of reach, %ld with ends",
                  st.chain_out_of_reach, st.chain_visits, st.chain_ends);
            CHECK(u == 0.0 && f_largest == 0.0, "apart: U = %g eV, max |F| = %g eV/A (must vanish)", u, f_largest);
        }
    }
}

/* Largest jump of a scanned energy beyond what its slope explains: each step compared with the mean
 * of its neighbours, |dE_k - (dE_k-1 + dE_k+1)/2|, relative to the largest step (O(h^2) for a C1
 * energy; a discontinuity J shows up as ~J). */
static double scan_roughness(const double *e, int n, double *max_step)
{
    double worst = 0, biggest = 1e-14;
    for (int k = 1; k < n; k++) biggest = fmax(biggest, fabs(e[k] - e[k - 1]));
    for (int k = 2; k < n - 1; k++)
        worst = fmax(worst, fabs((e[k] - e[k - 1]) - 0.5 * ((e[k - 1] - e[k - 2]) + (e[k + 1] - e[k]))));
    *max_step = biggest;
    return worst / biggest;
}

static void test_continuity(void)
{
    const double R = table.params.radius;
    /* (1) A tube end moving past a crossing segment at 60 degrees (gap 3.2 A). */
    double a[11][3], b[8][3];
    for (int j = 0; j < 11; j++) { /* through (2000 + 2R + 3.2, 2000, 2000) at 60 degrees to z */
        double t = -100 + 20.0 * j;
        a[j][0] = 2000 + 2 * R + 3.2;
        a[j][1] = 2000 + t * sin(TN_PI / 3);
        a[j][2] = 2000 + t * cos(TN_PI / 3);
    }
    for (int j = 0; j < 8; j++) { /* along z, its end at z = 2000 */
        b[j][0] = 2000;
        b[j][1] = 2000;
        b[j][2] = 1860 + 20.0 * j;
    }
    enum { N1 = 161 };
    double e1[N1], z_axis[3] = {0, 0, 1};
    for (int k = 0; k < N1; k++) {
        double shift[3] = {0, 0, -40.0 + 0.5 * k};
        e1[k] = shifted_energy((const double(*)[3])a, 11, (const double(*)[3])b, 8, shift, NULL, z_axis);
    }
    double step1, rough1 = scan_roughness(e1, N1, &step1);
    /* (2) Tube B approaching laterally from beyond the neighbour range to contact with A. */
    enum { N2 = 200 };
    double e2[N2], x_axis[3] = {1, 0, 0};
    for (int k = 0; k < N2; k++) {
        double shift[3] = {-80.0 + 0.4 * k, 0, 60};
        e2[k] = shifted_energy((const double(*)[3])a, 11, (const double(*)[3])b, 8, shift, NULL, x_axis);
    }
    double step2, rough2 = scan_roughness(e2, N2, &step2);
    printf("  %s continuity: end past a crossing: roughness %.1e of the largest step %.1e eV; lateral approach from "
           "beyond the list range: roughness %.1e of %.1e eV\n",
           mode_name(), rough1, step1, rough2, step2);
    CHECK(rough1 < 0.05, "energy jumps while a tube end passes a crossing: %.2e", rough1);
    CHECK(rough2 < 0.05, "energy jumps while a tube enters the interaction range: %.2e", rough2);
    CHECK(fabs(e2[0]) < 1e-12, "a tube beyond the range must not interact (%.2e eV)", e2[0]);

    /* (3) Two parallel tubes, one end of each inside the other (spec 3.4): slide by 0..20 A. The energy
     * is linear in the overlap; its ripple and the spurious axial force stay far below |u_inf|. */
    double p[11][3], q[11][3];
    for (int j = 0; j < 11; j++) {
        p[j][0] = 2000, p[j][1] = 2000, p[j][2] = 1800 + 20.0 * j;                  /* z 1800 .. 2000 */
        q[j][0] = 2000 + 2 * R + 3.144, q[j][1] = 2000, q[j][2] = 1900 + 20.0 * j; /* z 1900 .. 2100 */
    }
    enum { N3 = 81 };
    double e3[N3], f3[N3], sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int k = 0; k < N3; k++) {
        double shift[3] = {0, 0, 0.25 * k};
        e3[k] = shifted_energy((const double(*)[3])p, 11, (const double(*)[3])q, 11, shift, &f3[k], z_axis);
        double x = 0.25 * k;
        sx += x, sy += e3[k], sxx += x * x, sxy += x * e3[k];
    }
    double slope = (N3 * sxy - sx * sy) / (N3 * sxx - sx * sx), icpt = (sy - slope * sx) / N3, ripple = 0, fdev = 0;
    double fmean = 0;
    for (int k = 0; k < N3; k++) fmean += f3[k] / N3;
    for (int k = 0; k < N3; k++) {
        ripple = fmax(ripple, fabs(e3[k] - (icpt + slope * 0.25 * k)));
        fdev = fmax(fdev, fabs(f3[k] - fmean));
    }
    printf("  %s sliding with ends inside: slope %.5f eV/A (|u_inf| = 0.0988), energy ripple %.1e eV, axial force "
           "ripple %.1e eV/A\n",
           mode_name(), slope, ripple, fdev);
    CHECK(fabs(slope - 0.0988) < 0.002, "pull-out slope %.5f eV/A should be |u_inf|", slope);
    CHECK(ripple < 2e-4, "sliding energy ripple %.2e eV", ripple);
    CHECK(fdev < 1e-3, "spurious axial force ripple %.2e eV/A", fdev);
}

/* A tube end pressed against the side of another tube near that tube's end (found in a 10,000 K
 * self-assembly: the chain form gave -1.6e5 eV, U_ST drops the overlap zone while the end deficit
 * subtracted u_inf there). The geometry of the failing film pair, scaled to (10,10), with the end slid
 * along its axis into the overlap: the chain form of a one-segment tube is the finite equivalent tube
 * Q_a - Q'_b, the segment-segment form with the other end as the reference; both agree up to the
 * complementarity of u_s in the table's overlap corner (spec 2.3 corner rule, filled for x > -0.5 A
 * only) and stay repulsive. */
static void test_end_against_side(void)
{
    const double R = table.params.radius, scale = 2 * R * 0.992 / 20.2;
    const double s_nodes[2][3] = {{0, 0, 0}, {-0.2214, 20.1154, 0.2940}};
    const double e_off[3] = {9.6907 * scale, 7.3299 * scale, -16.1367 * scale}, dir[3] = {-0.75834, 0.62972, -0.16844};
    double worst = 0, lowest = INFINITY;
    for (int k = 0; k <= 8; k++) {
        double slide = -0.25 * k, b[2][3];
        for (int a = 0; a < 3; a++) {
            b[0][a] = s_nodes[1][a] + e_off[a] + slide * dir[a];
            b[1][a] = b[0][a] + 20.0 * dir[a];
        }
        const double zero[3] = {0, 0, 0};
        mode = TN_VDW_SEGMENT_CHAIN;
        double uc = shifted_energy(s_nodes, 2, (const double(*)[3])b, 2, zero, NULL, zero);
        mode = TN_VDW_SEGMENT_SEGMENT;
        double us = shifted_energy(s_nodes, 2, (const double(*)[3])b, 2, zero, NULL, zero);
        worst = fmax(worst, fabs(uc - us) / fmax(1.0, fabs(us)));
        lowest = fmin(lowest, uc);
    }
    mode = TN_VDW_SEGMENT_CHAIN;
    printf("  end against a side, slid 0..2 A into the overlap: chain vs segment form %.1e relative, lowest %.4f eV\n",
           worst, lowest);
    CHECK(worst < 1e-4, "end against a side: chain and segment forms differ by %g (relative)", worst);
    CHECK(lowest > -0.5, "end against a side: chain energy down to %g eV (must stay repulsive or weak)", lowest);
}

/* Forces on 1 and 2 threads: the visits are split into two blocks whose force buffers are summed, so the
 * forces agree to round-off and the energy (a fixed-order sum of the visits) bitwise. And the term run from
 * each thread of an enclosing region, on a system of its own (fewer segments than a region pays for): its
 * loops must bind to a team of their own, not split across the outer team. */
static void test_threads(void)
{
#ifdef _OPENMP
    tn_system sys;
    make_layered_system(&sys, 5);
    tn_term *term;
    REQUIRE_OK(tn_vdw_tpm_create(&table, mode, &term));
    tn_neigh nl;
    REQUIRE_OK(tn_neigh_init(&nl, tn_vdw_tpm_list_cutoff(&table, &sys), 2.0, TN_TPM_OWN_TUBE_EXCLUSION));
    REQUIRE_OK(tn_neigh_build(&nl, &sys));
    CHECK(nl.n_segments >= TN_PAR_MIN_SEGMENTS, "%d segments: too few for two threads", nl.n_segments);
    const int n = sys.n_nodes, saved = omp_get_max_threads();
    double(*force1)[3] = malloc((size_t)n * sizeof *force1);
    double energy[2], fscale = 0.0, worst = 0.0;
    tn_vdw_chain_stats stats[2];
    for (int threads = 1; threads <= 2; threads++) {
        omp_set_num_threads(threads);
        energy[threads - 1] = vdw_energy(term, &sys, &nl);
        stats[threads - 1] = tn_vdw_tpm_chain_stats(term);
        if (threads == 1) memcpy(force1, sys.force, (size_t)n * sizeof *force1);
    }
    omp_set_num_threads(saved);
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++) {
            fscale = fmax(fscale, fabs(force1[i][a]));
            worst = fmax(worst, fabs(force1[i][a] - sys.force[i][a]));
        }
    printf("  %s, %d segments on 1 and 2 threads: E = %.10f / %.10f eV, force difference %.1e of max |F| %.3g eV/A\n",
           mode_name(), nl.n_segments, energy[0], energy[1], fscale > 0 ? worst / fscale : 0.0, fscale);
    CHECK(energy[0] < -1.0 && fscale > 0.0, "the chains must interact (E = %g eV)", energy[0]);
    CHECK(energy[0] == energy[1], "energy %.17g on 1 thread, %.17g on 2", energy[0], energy[1]);
    CHECK(worst <= 1e-12 * fscale, "forces differ by %.2e of max |F| between 1 and 2 threads", worst / fscale);
    CHECK(stats[0].chain_visits == stats[1].chain_visits && stats[0].chain_fallback == stats[1].chain_fallback,
          "chain visits %ld / %ld, fallbacks %ld / %ld", stats[0].chain_visits, stats[1].chain_visits,
          stats[0].chain_fallback, stats[1].chain_fallback);
    free(force1);
    tn_neigh_destroy(&nl);
    term->destroy(term);
    tn_system_destroy(&sys);

    tn_system one;
    make_contact_system(&one, 1);
    const double e_alone = vdw_energy_of_new_term(&one);
    int differ = 0;
#pragma omp parallel num_threads(2) reduction(+ : differ)
    {
        tn_system mine;
        make_contact_system(&mine, 1);
        const double e = vdw_energy_of_new_term(&mine);
        differ += e != e_alone || memcmp(mine.force, one.force, (size_t)one.n_nodes * sizeof *one.force) != 0;
        tn_system_destroy(&mine);
    }
    printf("  %s, from the threads of an enclosing region: %s\n", mode_name(),
           differ ? "DIFFERENT" : "bitwise the same");
    CHECK(differ == 0, "%d threads of an enclosing region got other forces than one call alone", differ);
    tn_system_destroy(&one);
#endif
}

/* tn_ff_node_work of test_shared_region: how often each node was seen, its force then, the team size. */
typedef struct {
    const tn_system *sys;
    int *count;
    double (*force)[3];
    int team;
} seen_call;

static void record_forces(void *arg, int lo, int hi)
{
    seen_call *s = arg;
    for (int i = lo; i < hi; i++) {
        s->count[i]++;
        memcpy(s->force[i], s->sys->force[i], sizeof s->force[i]);
    }
    if (tn_thread_index() == 0) s->team = tn_team_size();
}

/* The force field runs the parallel parts of consecutive terms in one region: the forces, energies and
 * virial are bitwise those of the terms computed one after the other (each body adds at its thread's
 * nodes, in term order). */
static void test_shared_region(void)
{
#ifdef _OPENMP
    tn_system sys;
    make_layered_system(&sys, 18); /* 1,188 nodes: every term asks for the threads */
    tn_forcefield ff;
    tn_forcefield_init(&ff);
    tn_term *stretch, *bend, *vdw;
    const tn_bend_params bp = tn_bend_default_params();
    REQUIRE_OK(tn_stretch_create(&stretch));
    REQUIRE_OK(tn_bend_create(&bp, &bend));
    REQUIRE_OK(tn_vdw_tpm_create(&table, mode, &vdw));
    REQUIRE_OK(tn_forcefield_add(&ff, stretch));
    REQUIRE_OK(tn_forcefield_add(&ff, bend));
    REQUIRE_OK(tn_forcefield_add(&ff, vdw));
    tn_neigh nl;
    REQUIRE_OK(tn_neigh_init(&nl, tn_vdw_tpm_list_cutoff(&table, &sys), 2.0, TN_TPM_OWN_TUBE_EXCLUSION));
    REQUIRE_OK(tn_neigh_build(&nl, &sys));
    const int n = sys.n_nodes, saved = omp_get_max_threads();
    omp_set_num_threads(2);
    const tn_ff_request req = {.energy = 1, .virial = 1};
    REQUIRE_OK(tn_forcefield_compute(&ff, &sys, &nl, &req));
    double(*shared)[3] = malloc((size_t)n * sizeof *shared);
    memcpy(shared, sys.force, (size_t)n * sizeof *shared);
    memset(sys.force, 0, (size_t)n * sizeof *sys.force);
    double energy = 0.0, virial[3][3] = {{0}};
    for (int t = 0; t < ff.n_terms; t++) {
        tn_term_result r = {0};
        REQUIRE_OK(ff.terms[t]->compute(ff.terms[t], &sys, &nl, &req, &r));
        energy += r.energy;
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) virial[a][b] += r.virial[a][b];
    }
    omp_set_num_threads(saved);
    const int same = memcmp(shared, sys.force, (size_t)n * sizeof *shared) == 0;
    printf("  %s, %d nodes, stretching + bending + vdW in one region on 2 threads: E = %.10f eV, forces %s\n",
           mode_name(), n, ff.potential_energy, same ? "bitwise those of the terms one by one" : "DIFFERENT");
    CHECK(same, "the shared region's forces differ from the terms computed one by one");
    CHECK(ff.potential_energy == energy, "energy %.17g vs %.17g", ff.potential_energy, energy);
    CHECK(memcmp(ff.virial, virial, sizeof virial) == 0, "the virial differs");

    /* The integrator's node work in the last region (tn_forcefield_compute_then): every node once, on the
     * thread that wrote its forces, seeing them final; forces that held garbage before are cleared (in the
     * region; with an energy mask, where every term runs alone, before the first term and the work after). */
    unsigned char *all = malloc((size_t)n);
    memset(all, 1, (size_t)n);
    const tn_ff_request masked = {.energy = 1, .virial = 1, .energy_mask = all};
    for (int variant = 0; variant < 2; variant++) {
        seen_call seen = {&sys, calloc((size_t)n, sizeof *seen.count), malloc((size_t)n * sizeof *seen.force), 0};
        tn_ff_node_work work = {.after = record_forces, .arg = &seen, .min_parallel = 1};
        for (int i = 0; i < n; i++) sys.force[i][0] = sys.force[i][1] = sys.force[i][2] = 1e300;
        omp_set_num_threads(2);
        REQUIRE_OK(tn_forcefield_compute_then(&ff, &sys, &nl, variant ? &masked : &req, &work));
        omp_set_num_threads(saved);
        int once = 1;
        for (int i = 0; i < n; i++) once &= seen.count[i] == 1;
        const int final = memcmp(seen.force, shared, (size_t)n * sizeof *shared) == 0 &&
                          memcmp(sys.force, shared, (size_t)n * sizeof *shared) == 0;
        printf("  %s, node work after the forces (%s): every node once %s, on %d threads, forces %s\n", mode_name(),
               variant ? "masked energies, terms alone" : "in the shared region", once ? "yes" : "NO", seen.team,
               final ? "final" : "NOT FINAL");
        CHECK(once, "the node work did not see every node once");
        CHECK(seen.team == 2, "the node work ran on %d threads, 2 asked", seen.team);
        CHECK(final, "the node work saw other forces than the force call's");
        CHECK(ff.potential_energy == energy, "energy %.17g vs %.17g with the node work", ff.potential_energy, energy);
        free(seen.count);
        free(seen.force);
    }
    free(all);
    free(shared);
    tn_neigh_destroy(&nl);
    tn_forcefield_destroy(&ff);
    tn_system_destroy(&sys);
#endif
}

int main(int argc, char **argv)
{
    int full = argc > 1 && strcmp(argv[1], "full") == 0;
    load_table(!full);
    test_chain_forces();
    test_chain_invariants();
    test_end_against_side();
    test_visit_counts();
    for (int m = 0; m < 2; m++) {
        mode = m ? TN_VDW_SEGMENT_SEGMENT : TN_VDW_SEGMENT_CHAIN;
        test_fd_and_balance();
        test_periodic_images();
        test_nve_pair(full ? 20000 : 2000);
        test_continuity();
        test_threads();
        test_shared_region();
    }
    tn_tpm_table_free(&table);
    return tn_test_report(full ? "test_vdw full" : "test_vdw");
}
