/* Stretching (Eq. 2.5) and bending/buckling (Eqs. 2.7-2.11): the spec's checkpoints, continuity at
 * the buckling threshold, finite-difference forces, zero total force and torque, the virial. */
#include "core/error.h"
#include "ff/bend.h"
#include "ff/standard.h"
#include "ff/stretch.h"
#include "test_systems.h"
#include <string.h>

static double term_energy(tn_term *term, tn_system *sys)
{
    tn_ff_request req = {.energy = 1, .virial = 0, .node_energy = 0};
    tn_term_result r = {0};
    memset(sys->force, 0, (size_t)sys->n_nodes * sizeof *sys->force);
    REQUIRE_OK(term->compute(term, sys, NULL, &req, &r));
    return r.energy;
}

static void test_checkpoints(void)
{
    tn_tube_type t;
    REQUIRE_OK(tn_tube_type_init(&t, 10, 10));
    tn_bend_params p = tn_bend_default_params();
    const double l0 = 20.0;
    double psi_c = 2.0 * atan(l0 / (2.0 * p.critical_radius));
    CHECK_CLOSE(psi_c, 0.0726952, 1e-6, 0);
    CHECK_CLOSE(p.buckling_number * t.k_bnd / p.critical_radius, 43.0919, 5e-6, 0); /* K_bcl */
    int buckled;
    CHECK_CLOSE(tn_bend_energy(&p, t.k_bnd, l0, 0.05, &buckled), 1.08963, 5e-6, 0);
    CHECK(!buckled, "psi = 0.05 must be harmonic");
    CHECK_CLOSE(tn_bend_energy(&p, t.k_bnd, l0, 0.2, &buckled), 7.79019, 5e-6, 0);
    CHECK(buckled, "psi = 0.2 must be buckled");
    tn_bend_params harmonic = p;
    harmonic.buckling = 0;
    CHECK_CLOSE(tn_bend_energy(&harmonic, t.k_bnd, l0, 0.2, &buckled), 17.5437, 5e-6, 0);
    /* Continuity at psi_c: U(psi_c) = K_bnd L0 / (2 R_cr^2) = 2.30438 eV from both sides. */
    double below = tn_bend_energy(&p, t.k_bnd, l0, psi_c * (1 - 1e-9), &buckled);
    CHECK(!buckled, "below psi_c must be harmonic");
    double above = tn_bend_energy(&p, t.k_bnd, l0, psi_c * (1 + 1e-9), &buckled);
    CHECK(buckled, "above psi_c must be buckled");
    CHECK_CLOSE(below, 2.30438, 5e-6, 0);
    CHECK_CLOSE(above, below, 1e-7, 0);
    CHECK_CLOSE(t.k_bnd * l0 / (2 * p.critical_radius * p.critical_radius), 2.30438, 5e-6, 0);
    /* dU = (K_bnd / R_cr)(B psi_c - L0 / (2 R_cr)) */
    CHECK_CLOSE(t.k_bnd / p.critical_radius * (p.buckling_number * psi_c - l0 / (2 * p.critical_radius)), 0.828197, 5e-6, 0);

    /* Stretch checkpoint: (10,10), L0 = 20 A, eps = 0.01: U = 0.768917 eV, |F| = 7.68917 eV/A. */
    tn_box box = make_box(1000, 0, 0, 0);
    tn_system sys;
    tn_system_init(&sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(&sys, 10, 10, &type));
    double pos[2][3] = {{100, 100, 100}, {100 + 20.2 / sqrt(3), 100 + 20.2 / sqrt(3), 100 + 20.2 / sqrt(3)}};
    double rest[1] = {20.0};
    REQUIRE_OK(tn_system_add_tube(&sys, type, 2, (const double(*)[3])pos, NULL, NULL, rest));
    tn_term *stretch;
    REQUIRE_OK(tn_stretch_create(&stretch));
    CHECK_CLOSE(term_energy(stretch, &sys), 0.768917, 1e-6, 0);
    double f = sqrt(sys.force[0][0] * sys.force[0][0] + sys.force[0][1] * sys.force[0][1] + sys.force[0][2] * sys.force[0][2]);
    CHECK_CLOSE(f, 7.68917, 1e-6, 0);
    CHECK(sys.force[0][0] > 0, "a stretched segment pulls its first node towards the second");
    stretch->destroy(stretch);
    tn_system_destroy(&sys);
}

/* Central finite differences of term energy vs its forces on every node component. */
static void check_fd(tn_term *term, tn_system *sys, const char *label, double tolerance, int *n_skipped)
{
    const int n = sys->n_nodes;
    tn_ff_request req = {.energy = 1, .virial = 1, .node_energy = 1};
    tn_term_result r = {0};
    memset(sys->force, 0, (size_t)n * sizeof *sys->force);
    memset(sys->node_energy, 0, (size_t)n * sizeof *sys->node_energy);
    REQUIRE_OK(term->compute(term, sys, NULL, &req, &r));
    double (*force)[3] = malloc((size_t)n * sizeof *force);
    unsigned char *flags = malloc((size_t)n);
    memcpy(force, sys->force, (size_t)n * sizeof *force);
    memcpy(flags, sys->buckled, (size_t)n);
    double fmax = 0.0, node_energy_sum = 0.0;
    for (int i = 0; i < n; i++) {
        node_energy_sum += sys->node_energy[i];
        for (int a = 0; a < 3; a++) fmax = fmax > fabs(force[i][a]) ? fmax : fabs(force[i][a]);
    }
    CHECK_CLOSE(node_energy_sum, r.energy, 1e-12, 1e-12);
    /* Zero total force and torque (translation and rotation invariance); virial = sum r x F with
     * unwrapped positions, symmetric. */
    double total[3] = {0, 0, 0}, torque[3] = {0, 0, 0}, virial[3][3] = {{0}};
    for (int i = 0; i < n; i++) {
        double x[3];
        tn_system_unwrapped(sys, i, x);
        for (int a = 0; a < 3; a++) total[a] += force[i][a];
        torque[0] += x[1] * force[i][2] - x[2] * force[i][1];
        torque[1] += x[2] * force[i][0] - x[0] * force[i][2];
        torque[2] += x[0] * force[i][1] - x[1] * force[i][0];
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) virial[a][b] += x[a] * force[i][b];
    }
    for (int a = 0; a < 3; a++) {
        CHECK(fabs(total[a]) <= 1e-10 * fmax * n, "%s: total force %g", label, total[a]);
        CHECK(fabs(torque[a]) <= 1e-10 * fmax * n * 1000.0, "%s: total torque %g", label, torque[a]);
        for (int b = 0; b < 3; b++) {
            CHECK(fabs(virial[a][b] - r.virial[a][b]) <= 1e-9 * (fabs(virial[a][b]) + fmax * 100.0),
                  "%s: virial[%d][%d] %g vs sum r F %g", label, a, b, r.virial[a][b], virial[a][b]);
            CHECK(fabs(r.virial[a][b] - r.virial[b][a]) <= 1e-9 * (fabs(r.virial[a][b]) + fmax * 100.0),
                  "%s: virial not symmetric", label);
        }
    }
    const double h = 1e-5;
    double worst = 0.0;
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++) {
            double x0 = sys->pos[i][a];
            sys->pos[i][a] = x0 + h;
            double ep = term_energy(term, sys);
            int same = memcmp(sys->buckled, flags, (size_t)n) == 0;
            sys->pos[i][a] = x0 - h;
            double em = term_energy(term, sys);
            same = same && memcmp(sys->buckled, flags, (size_t)n) == 0;
            sys->pos[i][a] = x0;
            if (!same) { /* the difference straddles the buckling kink (U is C0 there): not a gradient test */
                (*n_skipped)++;
                continue;
            }
            double fd = -(ep - em) / (2 * h);
            double err = fabs(fd - force[i][a]) / (fmax > 0 ? fmax : 1.0);
            if (err > worst) worst = err;
        }
    CHECK(worst <= tolerance, "%s: worst finite-difference error %.3g of max |F| (tolerance %g)", label, worst, tolerance);
    printf("  %-40s E = %14.6f eV  max|F| = %10.4g eV/A  worst FD rel err = %.2e\n", label, r.energy, fmax, worst);
    free(force);
    free(flags);
}

static void test_fd_random_chains(void)
{
    struct {
        const char *label;
        int periodic;
        double max_turn, strain;
        int n1, n2;
        double l0;
    } cases[] = {
        {"(10,10) gently bent, free box", 0, 0.05, 0.02, 10, 10, 20.0},
        {"(10,10) past buckling, periodic", 1, 0.25, 0.03, 10, 10, 20.0},
        {"(26,0) mixed, periodic, 5 A segments", 1, 0.12, 0.05, 26, 0, 5.0},
        {"(10,10) strongly bent", 1, 0.6, 0.05, 10, 10, 20.0},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        tn_box box = make_box(150.0, cases[c].periodic, cases[c].periodic, 0);
        tn_system sys;
        make_random_chains(&sys, &box, 4, 12, cases[c].l0, cases[c].n1, cases[c].n2, cases[c].max_turn, cases[c].strain,
                           100 + c);
        tn_term *stretch, *bend, *harmonic;
        REQUIRE_OK(tn_stretch_create(&stretch));
        tn_bend_params bp = tn_bend_default_params();
        REQUIRE_OK(tn_bend_create(&bp, &bend));
        bp.buckling = 0;
        REQUIRE_OK(tn_bend_create(&bp, &harmonic));
        char label[96];
        int skipped = 0, buckled = 0;
        snprintf(label, sizeof label, "stretch: %s", cases[c].label);
        check_fd(stretch, &sys, label, 1e-6, &skipped);
        snprintf(label, sizeof label, "bend: %s", cases[c].label);
        check_fd(bend, &sys, label, 1e-6, &skipped);
        for (int i = 0; i < sys.n_nodes; i++) buckled += sys.buckled[i];
        snprintf(label, sizeof label, "bend harmonic: %s", cases[c].label);
        check_fd(harmonic, &sys, label, 1e-6, &skipped);
        printf("    %d of %d nodes buckled, %d FD components skipped at the kink\n", buckled, sys.n_nodes, skipped);
        if (cases[c].max_turn >= 0.2 && c == 1) CHECK(buckled > 5, "case must exercise the buckled branch (%d)", buckled);
        if (c == 0) CHECK(buckled == 0, "gentle case must stay harmonic (%d)", buckled);
        CHECK(skipped <= sys.n_nodes / 4, "too many skipped components: %d", skipped);
        stretch->destroy(stretch);
        bend->destroy(bend);
        harmonic->destroy(harmonic);
        tn_system_destroy(&sys);
    }
}

/* The standard force field sums its terms: total = stretch + bend, forces add. */
static void test_forcefield_sum(void)
{
    tn_box box = make_box(150.0, 1, 1, 1);
    tn_system sys;
    make_random_chains(&sys, &box, 3, 10, 20.0, 10, 10, 0.2, 0.02, 7);
    tn_forcefield ff;
    tn_ff_options opt = tn_ff_default_options();
    REQUIRE_OK(tn_forcefield_standard(&ff, &opt));
    tn_ff_request req = {.energy = 1, .virial = 1, .node_energy = 1};
    REQUIRE_OK(tn_forcefield_compute(&ff, &sys, NULL, &req));
    CHECK(ff.n_terms == 3, "standard force field has %d terms (stretch, bend, crosslink)", ff.n_terms);
    CHECK_CLOSE(ff.potential_energy, ff.energy[TN_TERM_STRETCH] + ff.energy[TN_TERM_BEND], 1e-14, 0);
    CHECK(ff.energy[TN_TERM_STRETCH] > 0 && ff.energy[TN_TERM_BEND] > 0, "both terms positive");
    double sum = 0;
    for (int i = 0; i < sys.n_nodes; i++) sum += sys.node_energy[i];
    CHECK_CLOSE(sum, ff.potential_energy, 1e-12, 0);
    tn_forcefield_destroy(&ff);
    tn_system_destroy(&sys);
}

/* A zero-length segment stops the bonded terms with an error naming its node, on one thread and in the
 * force field's shared region alike, and leaves no non-finite force behind. */
static void test_zero_length_segment(void)
{
    tn_box box = make_box(600.0, 1, 1, 1);
    tn_system sys;
    make_random_chains(&sys, &box, 12, 100, 20.0, 10, 10, 0.2, 0.02, 9); /* 1,200 nodes: the shared region */
    const int bad = 3 * 100 + 41;                                        /* tube 3, node 41 */
    for (int a = 0; a < 3; a++) sys.pos[bad + 1][a] = sys.pos[bad][a];
    const tn_ff_request req = {.energy = 1};
    for (int with_bend = 0; with_bend < 2; with_bend++)
        for (int shared = 0; shared < 2; shared++) {
            tn_forcefield ff;
            tn_forcefield_init(&ff);
            tn_term *term;
            const tn_bend_params bp = tn_bend_default_params();
            if (with_bend) REQUIRE_OK(tn_bend_create(&bp, &term));
            else REQUIRE_OK(tn_stretch_create(&term));
            REQUIRE_OK(tn_forcefield_add(&ff, term));
            tn_status st;
            if (shared) {
                st = tn_forcefield_compute(&ff, &sys, NULL, &req);
            } else {
                tn_term_result r = {0};
                memset(sys.force, 0, (size_t)sys.n_nodes * sizeof *sys.force);
                st = term->compute(term, &sys, NULL, &req, &r);
            }
            const char *msg = tn_last_error();
            int finite = 1;
            for (int i = 0; i < sys.n_nodes; i++)
                for (int a = 0; a < 3; a++) finite &= isfinite(sys.force[i][a]);
            printf("  zero-length segment, %s %s: %s\n", term->name, shared ? "in the force field" : "alone", msg);
            CHECK(st == TN_ERR_RANGE, "%s: status %s", term->name, tn_status_name(st));
            CHECK(strstr(msg, "zero length") && strstr(msg, "tube 3"), "%s: message '%s'", term->name, msg);
            CHECK(finite, "%s left non-finite forces", term->name);
            tn_forcefield_destroy(&ff);
        }
    tn_system_destroy(&sys);
}

int main(void)
{
    test_checkpoints();
    test_fd_random_chains();
    test_forcefield_sum();
    test_zero_length_segment();
    return tn_test_report("test_bonded");
}
