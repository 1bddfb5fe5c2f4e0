/* Structural analysis on hand-made configurations: N_B of a single tube, a hexagonal 7-tube bundle,
 * crossing tubes and two separate bundles; HOF of aligned, perpendicular and isotropic samples;
 * tortuosity of straight and bent tubes; material density. */
#include "analysis/structure.h"
#include "core/constants.h"
#include "core/rng.h"
#include "tn_test.h"
#include <string.h>

static void init(tn_system *sys, double L, int periodic_z)
{
    tn_box box;
    tn_box_set(&box, (double[3]){-L, -L, -L}, (double[3]){L, L, L}, (int[3]){0, 0, periodic_z});
    tn_system_init(sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(sys, 10, 10, &type));
}

/* straight tube from p along unit d, n nodes, spacing 20 A */
static void tube(tn_system *sys, const double p[3], const double d[3], int n)
{
    double pos[64][3];
    for (int k = 0; k < n; k++)
        for (int a = 0; a < 3; a++) pos[k][a] = p[a] + 20.0 * k * d[a];
    REQUIRE_OK(tn_system_add_tube(sys, 0, n, (const double(*)[3])pos, NULL, NULL, NULL));
}

static void analyze(tn_system *sys, double ax, double ay, double az, tn_structure *s)
{
    tn_structure_options o;
    tn_structure_default_options(&o, 3.14);
    o.axis[0] = ax, o.axis[1] = ay, o.axis[2] = az;
    REQUIRE_OK(tn_structure_analyze(sys, &o, s));
}

static void test_bundles(void)
{
    tn_system sys;
    tn_structure s;
    const double z[3] = {0, 0, 1};
    init(&sys, 1000, 0);
    tube(&sys, (double[3]){0, 0, -100}, z, 11);
    analyze(&sys, 0, 0, 1, &s);
    int all1 = 1;
    for (int q = 0; q < s.n_segments; q++) all1 &= s.bundle_size[q] == 1;
    CHECK(all1 && s.n_segments == 10, "single tube: N_B = 1 on all %d segments", s.n_segments);
    CHECK_CLOSE(s.hof, 1.0, 1e-12, 0);
    CHECK_CLOSE(s.tortuosity[0], 1.0, 1e-12, 0);
    CHECK(s.mean_tilt_deg < 1e-6, "tilt %g", s.mean_tilt_deg);
    tn_structure_free(&s);
    tn_system_destroy(&sys);

    /* hexagonal bundle of 7 at the equilibrium gap, staggered along z, plus a far single tube */
    init(&sys, 1000, 0);
    const double R = 6.785, d = 2 * R + 3.14;
    for (int t = 0; t < 7; t++) {
        double x = t ? d * cos((t - 1) * TN_PI / 3) : 0, y = t ? d * sin((t - 1) * TN_PI / 3) : 0;
        tube(&sys, (double[3]){x, y, -100 + 3.0 * t}, z, 11);
    }
    tube(&sys, (double[3]){300, 0, -100}, z, 11);
    analyze(&sys, 0, 0, 1, &s);
    int n7 = 0, n1 = 0, other = 0;
    for (int q = 0; q < s.n_segments; q++) {
        int t = sys.tube[s.segment_node[q]], k = sys.k[s.segment_node[q]];
        if (t < 7 && k > 0 && k < 9) n7 += s.bundle_size[q] == 7, other += s.bundle_size[q] != 7;
        if (t == 7) n1 += s.bundle_size[q] == 1, other += s.bundle_size[q] != 1;
    }
    CHECK(n7 == 7 * 8 && n1 == 10 && other == 0, "7-tube bundle: %d segments with N_B = 7 (of 56), single tube %d/10, "
          "%d others", n7, n1, other);
    /* D = (2 R_T + dh0) sqrt(6 N_B / (pi sqrt 3)) = 1.755 sqrt(N_B) nm for (10,10); the "1.67 sqrt(N_B) nm" of
     * Section 3.1.2 drops the hexagon factor (docs/model.md), Table 3.2 keeps it */
    CHECK_CLOSE(tn_bundle_diameter(&s, 1.0), (2 * sys.types[0].radius + 3.14) * sqrt(6 / (TN_PI * sqrt(3.0))), 1e-12, 0);
    CHECK_CLOSE(tn_bundle_diameter(&s, 1.0), 17.55, 1e-3, 0);
    tn_structure_free(&s);
    /* a wider gap than the threshold breaks the bundle up */
    for (int t = 1; t < 7; t++)
        for (int k = 0; k < 11; k++) {
            int i = sys.tubes[t].first_node + k;
            sys.pos[i][0] *= (d + 2.0) / d, sys.pos[i][1] *= (d + 2.0) / d;
        }
    analyze(&sys, 0, 0, 1, &s);
    int ones = 1;
    for (int q = 0; q < s.n_segments; q++) ones &= s.bundle_size[q] == 1;
    CHECK(ones, "gaps of 5.14 A > threshold 4.14 A: N_B = 1");
    tn_structure_free(&s);
    tn_system_destroy(&sys);

    /* two crossing tubes at contact: not parallel, N_B = 1 each; HOF about z of in-plane tubes = -1/2 */
    init(&sys, 1000, 0);
    tube(&sys, (double[3]){-100, 0, 0}, (double[3]){1, 0, 0}, 11);
    tube(&sys, (double[3]){0, -100, 2 * R + 3.14}, (double[3]){0, 1, 0}, 11);
    analyze(&sys, 0, 0, 1, &s);
    ones = 1;
    for (int q = 0; q < s.n_segments; q++) ones &= s.bundle_size[q] == 1;
    CHECK(ones, "crossing tubes: N_B = 1");
    CHECK_CLOSE(s.hof, -0.5, 1e-12, 0);
    tn_structure_free(&s);
    tn_system_destroy(&sys);
}

static void test_orientation_tortuosity_density(void)
{
    /* isotropic: 4000 short tubes with uniform random directions -> HOF ~ 0 */
    tn_system sys;
    tn_structure s;
    init(&sys, 5000, 0);
    for (int t = 0; t < 4000; t++) {
        double u[4];
        tn_rng_uniform4(3, TN_RNG_BUILD, (uint64_t)t, 0, u);
        double cz = 2 * u[0] - 1, ph = 2 * TN_PI * u[1], sz = sqrt(1 - cz * cz);
        double p[3] = {-4000 + 8000 * u[2], -4000 + 8000 * u[3], -4000 + 2.0 * t};
        tube(&sys, p, (double[3]){sz * cos(ph), sz * sin(ph), cz}, 2);
    }
    analyze(&sys, 0, 0, 1, &s);
    CHECK(fabs(s.hof) < 0.03, "isotropic HOF %g", s.hof);
    CHECK_CLOSE(s.mean_tilt_deg, 57.2958, 0.02, 0); /* <theta> of a uniform sphere folded to [0, 90 deg] = 1 rad */
    tn_structure_free(&s);
    tn_system_destroy(&sys);

    /* a tube bent on a circular arc of angle phi: tau = chord / arc = sin(phi/2) / (phi/2) */
    init(&sys, 2000, 0);
    double pos[41][3], phi = 2.0, Rc = 40 * 20.0 / phi;
    for (int k = 0; k <= 40; k++) {
        double a = phi * k / 40.0;
        pos[k][0] = Rc * sin(a), pos[k][1] = Rc * (1 - cos(a)), pos[k][2] = 0;
    }
    REQUIRE_OK(tn_system_add_tube(&sys, 0, 41, (const double(*)[3])pos, NULL, NULL, NULL));
    analyze(&sys, 1, 0, 0, &s);
    double chord = 2 * Rc * sin(phi / 2), polygon = 40 * 2 * Rc * sin(phi / 80);
    CHECK_CLOSE(s.tortuosity[0], chord / polygon, 1e-12, 0);
    CHECK_CLOSE(s.tortuosity[0], sin(1.0) / 1.0, 2e-4, 0);
    tn_structure_free(&s);
    tn_system_destroy(&sys);

    /* tubes across a periodic boundary: tortuosity from unwrapped positions; density from the box */
    init(&sys, 100, 1);
    double pz[11][3];
    for (int k = 0; k < 11; k++) pz[k][0] = 0, pz[k][1] = 0, pz[k][2] = 50 + 10.0 * k; /* runs through z = 100 */
    REQUIRE_OK(tn_system_add_tube(&sys, 0, 11, (const double(*)[3])pz, NULL, NULL, NULL));
    analyze(&sys, 0, 0, 1, &s);
    CHECK_CLOSE(s.tortuosity[0], 1.0, 1e-12, 0);
    /* volume: z periodic 200 A; x, y: node extent 0 + 2 R_T */
    double expected = tn_system_total_mass(&sys) / (200.0 * (2 * 6.785) * (2 * 6.785)) * 1.66053906660;
    CHECK_CLOSE(s.density_g_cm3, expected, 1e-3, 0);
    tn_structure_free(&s);
    tn_system_destroy(&sys);
}

int main(void)
{
    test_bundles();
    test_orientation_tortuosity_density();
    return tn_test_report("test_structure");
}
