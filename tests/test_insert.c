/* Cross-link insertion (Sections 3.2.1-3.2.2): a seven-tube (26,0) bundle reaches the target
 * density; deterministic by seed; every inserted CL starts within the tolerance of the gap; an
 * unreachable target stops and says how close it got. */
#include "sample/crosslink_insert.h"
#include "core/error.h"
#include "ff/crosslink.h"
#include "test_systems.h"
#include <string.h>

static void make_bundle(tn_system *sys)
{
    tn_box box = make_box(400.0, 0, 0, 0);
    tn_system_init(sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(sys, 26, 0, &type));
    double R = sys->types[type].radius, d = 2 * R + 3.15, pos[11][3];
    for (int t = 0; t < 7; t++) {
        double cx = 200, cy = 200;
        if (t) {
            cx += d * cos((t - 1) * TN_PI / 3);
            cy += d * sin((t - 1) * TN_PI / 3);
        }
        for (int j = 0; j < 11; j++) {
            pos[j][0] = cx;
            pos[j][1] = cy;
            pos[j][2] = 100 + 20.0 * j;
        }
        REQUIRE_OK(tn_system_add_tube(sys, type, 11, (const double(*)[3])pos, NULL, NULL, NULL));
    }
    tn_cl_params p;
    REQUIRE_OK(tn_cl_preset("PL_2", &p));
    int idx;
    REQUIRE_OK(tn_crosslinks_add_params(&sys->crosslinks, "PL_2", &p, &idx));
}

static void run(tn_system *sys, uint64_t seed, double gap, double tolerance, long max_attempts, tn_cl_insert_report *rep)
{
    make_bundle(sys);
    tn_neigh nl;
    REQUIRE_OK(tn_neigh_init(&nl, 45.0, 0.0, 5));
    REQUIRE_OK(tn_neigh_build(&nl, sys));
    tn_cl_insert_options o = {.param = 0, .linear_density = 0.05, .gap = gap, .tolerance = tolerance, .seed = seed,
                              .max_attempts = max_attempts};
    REQUIRE_OK(tn_crosslinks_insert(sys, &nl, &o, rep));
    tn_neigh_destroy(&nl);
}

int main(void)
{
    tn_system a, b, c;
    tn_cl_insert_report ra, rb, rc;
    run(&a, 11, 3.15, 0.3, 0, &ra);
    printf("  bundle: target %ld CLs, inserted %ld in %ld attempts; n_CL = %.4f 1/A, n_V = %.3e 1/A^3, f_CL = %.3e\n",
           ra.target, ra.inserted, ra.attempts, ra.linear_density, ra.volume_density, ra.degree);
    CHECK(ra.target == 35, "N_CL = N_T L_T n_CL / 2 = 35 (got %ld)", ra.target);
    CHECK(ra.reached && ra.inserted == 35, "target must be reached");
    CHECK_CLOSE(ra.linear_density, 0.05, 1e-12, 0);
    CHECK_CLOSE(ra.degree, 0.05 / (2 * TN_PI * a.types[0].radius * tn_surface_density()), 1e-12, 0);
    CHECK_CLOSE(ra.degree, 2.05e-3, 5e-3, 0); /* Section 3.2.2: f_CL = 2.05e-4 at 0.05 1/nm, linear in n_CL */
    double worst = 0;
    for (int m = 0; m < a.crosslinks.n; m++) worst = fmax(worst, fabs(tn_crosslink_length(&a, m) - 3.15));
    CHECK(worst <= 0.3 + 1e-12, "initial CL length off the gap by %g A", worst);
    run(&b, 11, 3.15, 0.3, 0, &rb);
    CHECK(a.crosslinks.n == b.crosslinks.n &&
              memcmp(a.crosslinks.items, b.crosslinks.items, (size_t)a.crosslinks.n * sizeof *a.crosslinks.items) == 0,
          "the same seed must give the same CLs");
    run(&c, 12, 3.15, 0.3, 0, &rc);
    CHECK(memcmp(a.crosslinks.items, c.crosslinks.items, (size_t)a.crosslinks.n * sizeof *a.crosslinks.items) != 0,
          "another seed must give other CLs");
    tn_system_destroy(&b);
    tn_system_destroy(&c);
    /* Unreachable: no pair of the bundle has a 5 A gap; stops after the attempt budget and reports. */
    run(&b, 11, 5.0, 0.3, 5000, &rb);
    printf("  unreachable target: %ld of %ld after %ld attempts (reached = %d)\n", rb.inserted, rb.target, rb.attempts,
           rb.reached);
    CHECK(!rb.reached && rb.attempts == 5000, "an unreachable target must stop at the attempt budget");
    tn_system_destroy(&a);
    tn_system_destroy(&b);
    return tn_test_report("test_insert");
}
