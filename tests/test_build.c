/* Builders of initial samples (Sections 3.1.1, 3.2): the minimum gap holds for every pair of segments,
 * the density target is met, fibre orientations follow the cone, film tubes lie in-plane inside the
 * thickness, Weibull lengths follow the truncated Eq. 3.1, an unreachable target is reported, and the
 * build is reproducible for a seed. */
#include "analysis/structure.h"
#include "sample/dispersed.h"
#include "core/error.h"
#include "core/constants.h"
#include "tn_test.h"
#include <string.h>

static void build(tn_dispersed_options *o, tn_system *sys, tn_dispersed_report *r)
{
    tn_box empty = {0};
    tn_system_init(sys, &empty);
    REQUIRE_OK(tn_build_dispersed(sys, o, r));
}

static inline double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* brute-force minimum distance between two segments (dense sampling + refinement is overkill: the
 * closest-point formula of the builder is checked against sampling here) */
static double seg_dist(const double p[3], const double u[3], const double q[3], const double v[3])
{
    double best = 1e300;
    for (int i = 0; i <= 25; i++)
        for (int j = 0; j <= 25; j++) {
            double d[3];
            for (int k = 0; k < 3; k++) d[k] = p[k] + u[k] * i / 25.0 - q[k] - v[k] * j / 25.0;
            best = fmin(best, sqrt(dot3(d, d)));
        }
    return best;
}

static void test_min_gap_and_density(void)
{
    tn_dispersed_options o;
    tn_dispersed_default_options(&o);
    o.kind = TN_SAMPLE_FIBER;
    o.box[0] = o.box[1] = o.box[2] = 600.0;
    o.length = 300.0;
    o.segment_length = 50.0;
    o.theta_max = TN_PI / 2; /* any direction: the hardest case for the overlap test */
    o.density = 0.12;
    tn_system sys;
    tn_dispersed_report r;
    build(&o, &sys, &r);
    const double R = sys.types[0].radius;
    /* every pair of segments of different tubes (minimum image of the centres) */
    double worst = 1e300;
    for (int i = 0; i < sys.n_nodes; i++) {
        if (sys.next[i] < 0) continue;
        double u[3];
        for (int k = 0; k < 3; k++) u[k] = sys.pos[sys.next[i]][k] - sys.pos[i][k];
        tn_box_min_image(&sys.box, u);
        for (int j = i + 1; j < sys.n_nodes; j++) {
            if (sys.next[j] < 0 || sys.tube[j] == sys.tube[i]) continue;
            double v[3], d[3];
            for (int k = 0; k < 3; k++) v[k] = sys.pos[sys.next[j]][k] - sys.pos[j][k];
            tn_box_min_image(&sys.box, v);
            for (int k = 0; k < 3; k++) d[k] = sys.pos[j][k] + 0.5 * v[k] - sys.pos[i][k] - 0.5 * u[k];
            tn_box_min_image(&sys.box, d);
            if (dot3(d, d) > 70.0 * 70.0) continue; /* centres farther than 2R + gap + a segment (66.6 A): clear */
            double q[3];
            for (int k = 0; k < 3; k++) q[k] = sys.pos[i][k] + 0.5 * u[k] + d[k] - 0.5 * v[k];
            worst = fmin(worst, seg_dist(sys.pos[i], u, q, v) - 2 * R);
        }
    }
    printf("  fiber 60 nm box, 30 nm tubes, any direction: %ld tubes, %.4f g/cm^3 (target 0.12), min surface gap %.3f A\n",
           r.tubes, r.density, worst);
    CHECK(r.reached && r.density >= 0.12 && r.density < 0.12 + sys.types[0].linear_density * 300.0 / (600.0 * 600 * 600) * 1.66054 + 1e-12,
          "density %g", r.density);
    CHECK(worst >= 3.0, "minimum gap %g A (sampled distances are >= the exact ones)", worst);
    tn_system_destroy(&sys);
}

static void test_orientations(void)
{
    tn_dispersed_options o;
    tn_dispersed_default_options(&o);
    o.kind = TN_SAMPLE_FIBER;
    o.box[0] = o.box[1] = o.box[2] = 3000.0;
    o.length = 400.0;
    o.density = 0.0;
    o.n_tubes = 3000;
    double hof[2];
    const double theta[2] = {3.0, 45.0};
    for (int c = 0; c < 2; c++) {
        o.theta_max = theta[c] * TN_PI / 180;
        tn_system sys;
        tn_dispersed_report r;
        build(&o, &sys, &r);
        tn_structure_options so;
        tn_structure_default_options(&so, 3.14);
        tn_structure s;
        REQUIRE_OK(tn_structure_analyze(&sys, &so, &s));
        /* uniform in solid angle within the cone: <cos^2> = (1 - c^3) / (3 (1 - c)) */
        double cm = cos(o.theta_max), expected = 0.5 * (3 * (1 - cm * cm * cm) / (3 * (1 - cm)) - 1);
        printf("  fiber cone %g deg: HOF %.4f (expected %.4f)\n", theta[c], s.hof, expected);
        CHECK_CLOSE(s.hof, expected, 0.01, 0.003);
        hof[c] = s.hof;
        tn_structure_free(&s);
        tn_system_destroy(&sys);
    }
    CHECK(hof[0] > hof[1], "HOF at 3 deg %g > at 45 deg %g", hof[0], hof[1]);

    o.kind = TN_SAMPLE_FILM;
    o.box[0] = o.box[1] = 3000.0, o.box[2] = 200.0;
    o.n_tubes = 500;
    tn_system sys;
    tn_dispersed_report r;
    build(&o, &sys, &r);
    double zmin = 1e9, zmax = -1e9;
    for (int i = 0; i < sys.n_nodes; i++) zmin = fmin(zmin, sys.pos[i][2]), zmax = fmax(zmax, sys.pos[i][2]);
    const double R = sys.types[0].radius;
    CHECK(zmin >= R + o.wall_gap - 1e-9 && zmax <= 200.0 - R - o.wall_gap + 1e-9, "film tubes within the thickness: z %g..%g",
          zmin, zmax);
    CHECK(!sys.box.periodic[2] && sys.box.periodic[0] && sys.box.periodic[1], "film box periodic in x, y only");
    tn_structure_options so;
    tn_structure_default_options(&so, 3.14);
    tn_structure s;
    REQUIRE_OK(tn_structure_analyze(&sys, &so, &s));
    CHECK_CLOSE(s.hof, -0.5, 1e-9, 0);
    CHECK_CLOSE(s.mean_tortuosity, 1.0, 1e-9, 0);
    tn_structure_free(&s);
    /* reproducible for a seed */
    tn_system again;
    build(&o, &again, &r);
    CHECK(again.n_nodes == sys.n_nodes && memcmp(again.pos, sys.pos, (size_t)sys.n_nodes * sizeof *sys.pos) == 0,
          "same seed, same sample");
    tn_system_destroy(&again);
    tn_system_destroy(&sys);
}

static void test_weibull_and_limits(void)
{
    /* Eq. 3.1, b = 2.08, a = 430 nm, truncated to 100..2000 nm: the mean is 396.3 nm (the "620 nm" of
     * Section 3.2.3 does not follow from these parameters, docs/model.md) */
    double mean = tn_weibull_truncated_mean(2.08, 4300.0, 1000.0, 20000.0);
    printf("  truncated Weibull mean %.2f nm\n", mean / 10);
    CHECK_CLOSE(mean, 3963.41, 1e-4, 0);
    tn_dispersed_options o;
    tn_dispersed_default_options(&o);
    o.kind = TN_SAMPLE_FILM;
    o.weibull = 1;
    o.box[0] = o.box[1] = 30000.0, o.box[2] = 400.0;
    o.segment_length = 500.0;
    o.density = 0.0;
    o.n_tubes = 3000;
    tn_system sys;
    tn_dispersed_report r;
    build(&o, &sys, &r);
    double s1 = 0, s2 = 0, lmin = 1e300, lmax = 0;
    for (int t = 0; t < sys.n_tubes; t++) {
        double L = 0;
        for (int k = 0; k + 1 < sys.tubes[t].n_nodes; k++) L += sys.length0[sys.tubes[t].first_node + k];
        s1 += L, s2 += L * L, lmin = fmin(lmin, L), lmax = fmax(lmax, L);
    }
    double m = s1 / sys.n_tubes, sd = sqrt(s2 / sys.n_tubes - m * m);
    printf("  3000 Weibull tubes: mean %.2f nm (+- %.2f), range %.1f..%.1f nm\n", m / 10, sd / sqrt(3000.0) / 10, lmin / 10,
           lmax / 10);
    CHECK(fabs(m - mean) < 4 * sd / sqrt(3000.0), "sample mean %g vs %g A", m, mean);
    CHECK(lmin >= 1000.0 && lmax <= 20000.0, "lengths within the truncation");
    tn_system_destroy(&sys);

    /* an unreachable density stops and says so */
    tn_dispersed_default_options(&o);
    o.box[0] = o.box[1] = 2000.0, o.box[2] = 50.0;
    o.length = 1000.0;
    o.density = 1.5;
    o.max_attempts = 500;
    build(&o, &sys, &r);
    CHECK(!r.reached && r.density < 1.5 && r.tubes > 0, "unreachable target: %ld tubes at %g g/cm^3", r.tubes, r.density);
    tn_system_destroy(&sys);
    /* tubes longer than the box are refused */
    o.length = 2500.0;
    tn_box empty = {0};
    tn_system_init(&sys, &empty);
    CHECK(tn_build_dispersed(&sys, &o, &r) == TN_ERR_INPUT, "tube longer than the box refused");
    tn_system_destroy(&sys);
}

int main(void)
{
    test_min_gap_and_density();
    test_orientations();
    test_weibull_and_limits();
    return tn_test_report("test_build");
}
