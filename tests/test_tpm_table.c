/* Parallel densities of the tubular potential (spec Section 2; checkpoints B and C of Section 6).
 * Usage: test_tpm_table [full]. Without "full": coarse tables (fast, also under sanitizers) for the
 * identities, interpolation derivatives and the disk cache, plus the direct-quadrature numbers.
 * With "full": the production 1001 x 1001 tables of (10,10) and (26,0) against the spec and the
 * dissertation (Section 2.2.2). */
#include "io/tpm_cache.h"
#include "core/error.h"
#include "ff/tpm_table.h"
#include "model/tube_type.h"
#include "tn_test.h"
#include <string.h>
#include <unistd.h>

static double radius_of(int n1, int n2)
{
    tn_tube_type t;
    REQUIRE_OK(tn_tube_type_init(&t, n1, n2));
    return t.radius;
}

/* Spec 2.4 u_inf at selected gaps, direct quadrature, within 0.02 % (the spec's 5 digits) or 1e-8. */
static void test_direct_values(void)
{
    const double gaps[] = {2.5, 2.7, 3.0, 3.5, 4.0, 5.0, 6.0, 8.0};
    const double u1010[] = {0.19611, -0.011193, -0.093795, -0.085273, -0.057407, -0.023567, -0.0093500, -0.00076632};
    const double u260[] = {0.24935, -0.011422, -0.11624, -0.10670, -0.072189, -0.029894, -0.011965, -0.00099772};
    tn_tpm_params a = tn_tpm_default_params(radius_of(10, 10)), b = tn_tpm_default_params(radius_of(26, 0));
    for (int k = 0; k < 8; k++) {
        CHECK_CLOSE(tn_tpm_direct_u_inf(&a, 2 * a.radius + gaps[k]), u1010[k], 2e-4, 1e-8);
        CHECK_CLOSE(tn_tpm_direct_u_inf(&b, 2 * b.radius + gaps[k]), u260[k], 2e-4, 1e-8);
    }
    CHECK(tn_tpm_direct_u_inf(&a, 2 * a.radius + 10.2) == 0.0, "u_inf must vanish for h >= 2R + r_c");
    /* Semi-infinite identities (2.1) of the direct quadrature. */
    double h = 2 * a.radius + 3.14, u = tn_tpm_direct_u_inf(&a, h);
    CHECK_CLOSE(tn_tpm_direct_u_semi(&a, h, 0.0), 0.5 * u, 1e-10, 1e-13);
    CHECK_CLOSE(tn_tpm_direct_u_semi(&a, h, 2.7) + tn_tpm_direct_u_semi(&a, h, -2.7), u, 1e-10, 1e-13);
    CHECK_CLOSE(tn_tpm_direct_u_semi(&a, h, 10.3), u, 1e-12, 1e-14);
    CHECK(tn_tpm_direct_u_semi(&a, h, -10.3) == 0.0, "u_s must vanish behind the cutoff");
}

/* Finite-difference check of the interpolated derivatives. */
static void check_derivatives(const tn_tpm_table *t, const char *label)
{
    double worst = 0.0, R = t->params.radius;
    for (int k = 0; k < 40; k++) {
        double h = 2 * R + 2.4 + 0.19 * k, x = -9.5 + 0.47 * k, dh, dx, dinf;
        tn_tpm_u_semi(t, h, x, &dh, &dx);
        tn_tpm_u_inf(t, h, &dinf);
        double e = 1e-6;
        double fd_h = (tn_tpm_u_semi(t, h + e, x, NULL, NULL) - tn_tpm_u_semi(t, h - e, x, NULL, NULL)) / (2 * e);
        double fd_x = (tn_tpm_u_semi(t, h, x + e, NULL, NULL) - tn_tpm_u_semi(t, h, x - e, NULL, NULL)) / (2 * e);
        double fd_inf = (tn_tpm_u_inf(t, h + e, NULL) - tn_tpm_u_inf(t, h - e, NULL)) / (2 * e);
        worst = fmax(worst, fabs(fd_h - dh) / (fabs(dh) + 1e-3));
        worst = fmax(worst, fabs(fd_x - dx) / (fabs(dx) + 1e-3));
        worst = fmax(worst, fabs(fd_inf - dinf) / (fabs(dinf) + 1e-3));
    }
    CHECK(worst < 1e-6, "%s: interpolated derivatives vs finite differences: %.2e", label, worst);
}

/* Identities that the tables satisfy by construction (checkpoint C), continuity, range. */
static void check_identities(const tn_tpm_table *t, const char *label)
{
    double R = t->params.radius, worst_half = 0, worst_comp = 0, worst_sat = 0;
    for (int k = 0; k < 30; k++) {
        double h = 2 * R + 2.5 + 0.25 * k, u = tn_tpm_u_inf(t, h, NULL), x = 0.37 * k - 5.0;
        worst_half = fmax(worst_half, fabs(tn_tpm_u_semi(t, h, 0.0, NULL, NULL) - 0.5 * u));
        worst_comp = fmax(worst_comp, fabs(tn_tpm_u_semi(t, h, x, NULL, NULL) + tn_tpm_u_semi(t, h, -x, NULL, NULL) - u));
        worst_sat = fmax(worst_sat, fabs(tn_tpm_u_semi(t, h, 10.3 + 0.01 * k, NULL, NULL) - u));
        worst_sat = fmax(worst_sat, fabs(tn_tpm_u_semi(t, h, -10.3 - 0.01 * k, NULL, NULL)));
    }
    printf("  %s: |u_s(h,0) - u_inf/2| <= %.1e, |u_s(x) + u_s(-x) - u_inf| <= %.1e, saturation <= %.1e eV/A\n", label,
           worst_half, worst_comp, worst_sat);
    CHECK(worst_half < 1e-9, "%s: u_s(h, 0) = u_inf / 2 violated by %g", label, worst_half);
    CHECK(worst_comp < 1e-9, "%s: complementarity violated by %g", label, worst_comp);
    CHECK(worst_sat < 1e-9, "%s: saturation violated by %g", label, worst_sat);
    CHECK(tn_tpm_u_inf(t, 2 * R + 10.2, NULL) == 0.0 && tn_tpm_u_semi(t, 2 * R + 10.3, 1.0, NULL, NULL) == 0.0,
          "%s: densities must vanish for h >= 2R + r_c", label);
}

static void test_coarse_tables_and_cache(void)
{
    tn_tpm_params p = tn_tpm_default_params(radius_of(10, 10));
    p.n_h = 240;
    p.n_x = 240;
    char dir[128];
    snprintf(dir, sizeof dir, "/tmp/tubenet_tpm_cache_%d", (int)getpid());
    tn_tpm_table built, cached;
    int from_cache = -1;
    char path[1024];
    REQUIRE_OK(tn_tpm_cache_load_or_build(&p, dir, &built, &from_cache, path, sizeof path));
    CHECK(from_cache == 0 && path[0] != '\0', "first call must build and write the cache (%s)", path);
    check_identities(&built, "(10,10) 241 x 241");
    check_derivatives(&built, "(10,10) 241 x 241");
    CHECK_CLOSE(built.h_eq - 2 * p.radius, 3.144, 0, 0.005);
    REQUIRE_OK(tn_tpm_cache_load_or_build(&p, dir, &cached, &from_cache, path, sizeof path));
    CHECK(from_cache == 1, "second call must read the cache");
    CHECK(memcmp(built.u_semi.node, cached.u_semi.node, (size_t)built.u_semi.nx * built.u_semi.ny * sizeof *built.u_semi.node) == 0,
          "cached table differs");
    CHECK(memcmp(built.u_semi.node, cached.u_semi.node, (size_t)built.u_semi.nx * built.u_semi.ny * sizeof *built.u_semi.node) == 0,
          "cached table derivatives differ");
    CHECK(built.stiffness == cached.stiffness && built.h_eq == cached.h_eq, "cached characteristic numbers differ");
    CHECK(built.n_a_knots == cached.n_a_knots &&
              memcmp(built.a_knot_value, cached.a_knot_value, (size_t)built.n_a_knots * sizeof(double)) == 0 &&
              memcmp(built.a_knot_slope, cached.a_knot_slope, (size_t)built.n_a_knots * sizeof(double)) == 0,
          "cached correction A(h) knots differ");
    CHECK(memcmp(built.g_table.node, cached.g_table.node, (size_t)built.g_table.nx * built.g_table.ny * sizeof *built.g_table.node) == 0,
          "cached G table differs");
    tn_tpm_table_free(&cached);
    /* G lookups report the table cells they read (the vdW term asks for them again at a segment's next
     * visit): the same values as without, -1 where a tail reads nothing, else the row of h. */
    {
        const tn_bicubic *g = &built.g_table;
        const long n_nodes = (long)g->nx * g->ny;
        int same = 1, in_range = 1, rows = 1, none = 1, found = 0;
        for (int k = 0; k < 2000; k++) {
            const double h = 1.02 * built.h_max * (k % 97) / 96.0, x1 = -30.0 + 0.037 * k, x2 = x1 + 5.0 + (k % 13);
            double a[3], b[3];
            int cells[2];
            const double u = tn_tpm_g_difference(&built, h, x1, x2, &a[0], &a[1], &a[2]);
            const double v = tn_tpm_g_difference_cells(&built, h, x1, x2, &b[0], &b[1], &b[2], cells);
            same &= u == v && memcmp(a, b, sizeof a) == 0;
            for (int q = 0; q < 2; q++) {
                if (h >= built.h_max) {
                    none &= cells[q] == -1;
                } else if (cells[q] >= 0) {
                    const long row = (long)(h * g->inv_dx) < g->nx - 2 ? (long)(h * g->inv_dx) : g->nx - 2;
                    in_range &= cells[q] + g->ny + 1 < n_nodes;
                    rows &= cells[q] / g->ny == row;
                    found++;
                }
            }
        }
        int far[2];
        double d[3];
        tn_tpm_g_difference_cells(&built, 5.0, 1e3, 2e3, &d[0], &d[1], &d[2], far);
        CHECK(same, "G differences with cells differ from those without");
        CHECK(none && far[0] == -1 && far[1] == -1, "a lookup that reads no table reported a cell");
        CHECK(found > 1000 && in_range && rows, "G cells: %d found, in range %d, in the row of h %d", found, in_range, rows);
    }
    /* Corrupt the file: detected and rebuilt, never trusted. */
    FILE *f = fopen(path, "r+b");
    fseek(f, 4096, SEEK_SET);
    int c = fgetc(f);
    fseek(f, 4096, SEEK_SET);
    fputc(c ^ 0x01, f);
    fclose(f);
    REQUIRE_OK(tn_tpm_cache_load_or_build(&p, dir, &cached, &from_cache, path, sizeof path));
    CHECK(from_cache == 0, "a corrupt cache must be rebuilt");
    CHECK(memcmp(built.u_semi.node, cached.u_semi.node, (size_t)built.u_semi.nx * built.u_semi.ny * sizeof *built.u_semi.node) == 0,
          "rebuilt table differs");
    tn_tpm_table_free(&cached);
    /* Other parameters: another file (never the wrong table). */
    tn_tpm_params q = p;
    q.eps_lj *= 1.01;
    char path2[1024];
    REQUIRE_OK(tn_tpm_cache_load_or_build(&q, dir, &cached, &from_cache, path2, sizeof path2));
    CHECK(from_cache == 0 && strcmp(path, path2) != 0, "changed parameters must not reuse the cache");
    CHECK_CLOSE(cached.well_depth, 1.01 * built.well_depth, 1e-9, 0);
    tn_tpm_table_free(&cached);
    tn_tpm_table_free(&built);
    char cmd[200];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    if (system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
    p.n_x = 241;
    CHECK(tn_tpm_table_build(&p, &built) == TN_ERR_INPUT, "odd n_x accepted");
}

/* Production tables vs spec 2.4 (B: 0.1 % / 0.005 A) and the dissertation ((26,0): 0.123 eV/A,
 * 3.15 A, 2.686 A, 0.4585 eV/A^3). */
static void test_full_tables(void)
{
    struct {
        int n1, n2;
        double gap, depth, zero_gap, stiffness;       /* spec 2.4 */
    } cases[] = {{10, 10, 3.144, 0.09883, 2.682, 0.374}, {26, 0, 3.150, 0.12301, 2.685, 0.460}};
    for (int c = 0; c < 2; c++) {
        tn_tpm_params p = tn_tpm_default_params(radius_of(cases[c].n1, cases[c].n2));
        tn_tpm_table t;
        REQUIRE_OK(tn_tpm_table_build(&p, &t));
        double gap = t.h_eq - 2 * p.radius;
        printf("  (%d,%d): equilibrium gap %.4f A, depth %.6f eV/A, zero-energy gap %.4f A, K_vdW %.4f eV/A^3\n",
               cases[c].n1, cases[c].n2, gap, t.well_depth, t.zero_gap, t.stiffness);
        CHECK_CLOSE(gap, cases[c].gap, 0, 0.005);
        CHECK_CLOSE(t.well_depth, cases[c].depth, 1e-3, 0);
        CHECK_CLOSE(t.zero_gap, cases[c].zero_gap, 0, 0.005);
        CHECK_CLOSE(t.stiffness, cases[c].stiffness, 3e-3, 0);
        if (cases[c].n1 == 26) { /* dissertation Section 2.2.2 */
            CHECK_CLOSE(t.well_depth, 0.123, 1e-3, 0);
            CHECK_CLOSE(gap, 3.15, 0, 0.005);
            CHECK_CLOSE(t.zero_gap, 2.686, 0, 0.005);
            CHECK_CLOSE(t.stiffness, 0.4585, 5e-3, 0);
        }
        /* Tabulated + splined u_inf near the minimum within 1e-4 relative of the direct quadrature. */
        double worst = 0;
        for (int k = -10; k <= 10; k++) {
            double h = t.h_eq + 0.05 * k, direct = tn_tpm_direct_u_inf(&p, h);
            worst = fmax(worst, fabs(tn_tpm_u_inf(&t, h, NULL) - direct) / fabs(direct));
            double x = 0.9 * k, ds = tn_tpm_direct_u_semi(&p, h, x);
            worst = fmax(worst, fabs(tn_tpm_u_semi(&t, h, x, NULL, NULL) - ds) / fabs(direct));
        }
        printf("    table vs direct quadrature near the minimum: %.2e relative\n", worst);
        CHECK(worst < 1e-4, "table interpolation error %.2e", worst);
        /* A(h): knots of spec 3.2 (independent codes agree to 0.002) and the table-E values. */
        static const double knots1010[21] = {1.3871, 1.3543, 1.3235, 1.2945, 1.2672, 1.2493, 1.2496, 1.2445, 1.2371, 1.2300, 1.2236,
                                             1.2181, 1.2132, 1.2090, 1.2053, 1.2017, 1.1982, 1.1949, 1.1917, 1.1887, 1.1861};
        static const double knots260[21] = {1.3951, 1.3709, 1.3477, 1.3256, 1.3045, 1.2902, 1.2903, 1.2856, 1.2789, 1.2723, 1.2664,
                                            1.2611, 1.2564, 1.2521, 1.2483, 1.2446, 1.2410, 1.2374, 1.2340, 1.2309, 1.2277};
        const double *knots = cases[c].n1 == 10 ? knots1010 : knots260;
        CHECK(t.n_a_knots == 21, "A(h) has %d knots", t.n_a_knots);
        double worst_a = 0;
        for (int k = 0; k < t.n_a_knots && k < 21; k++) worst_a = fmax(worst_a, fabs(t.a_knot_value[k] - knots[k]));
        printf("    A(h) knots: max deviation from spec 3.2 %.1e; A at table-E gap %.5f\n", worst_a,
               tn_tpm_correction_a(&t, 2 * p.radius + (cases[c].n1 == 10 ? 3.14 : 3.15), NULL));
        CHECK(worst_a < 0.002, "A(h) knots deviate by %g", worst_a);
        CHECK_CLOSE(tn_tpm_correction_a(&t, 2 * p.radius + (cases[c].n1 == 10 ? 3.14 : 3.15), NULL),
                    cases[c].n1 == 10 ? 1.24931 : 1.29023, 1e-4, 0);
        CHECK_CLOSE(tn_tpm_correction_a(&t, 2 * p.radius + 0.5, NULL), knots[0], 0, 0.002); /* constant below H_A0 */
        /* G(h, X) against Simpson integration of the u_inf spline, and its derivatives. */
        double worst_g = 0, worst_dg = 0, hg = t.h_eq + 0.3;
        for (double X = -14.0; X <= 14.0; X += 1.75) {
            int n = 4000;
            double simpson = 0;
            for (int q = 0; q <= n; q++) {
                double s = X * q / n, w = (q == 0 || q == n) ? 1 : (q % 2 ? 4 : 2);
                simpson += w * tn_tpm_u_inf(&t, sqrt(hg * hg + s * s), NULL);
            }
            simpson *= X / n / 3.0;
            double dgh, dgx, e = 1e-5;
            worst_g = fmax(worst_g, fabs(tn_tpm_g(&t, hg, X, &dgh, &dgx) - simpson));
            double fdh = (tn_tpm_g(&t, hg + e, X, NULL, NULL) - tn_tpm_g(&t, hg - e, X, NULL, NULL)) / (2 * e);
            double fdx = (tn_tpm_g(&t, hg, X + e, NULL, NULL) - tn_tpm_g(&t, hg, X - e, NULL, NULL)) / (2 * e);
            worst_dg = fmax(worst_dg, fmax(fabs(fdh - dgh), fabs(fdx - dgx)));
        }
        printf("    G(h, X): |G - Simpson| <= %.1e eV, derivatives vs FD <= %.1e\n", worst_g, worst_dg);
        CHECK(worst_g < 1e-7, "G deviates from its integral by %g eV", worst_g);
        CHECK(worst_dg < 1e-6, "G derivatives deviate by %g", worst_dg);
        check_identities(&t, cases[c].n1 == 10 ? "(10,10) production" : "(26,0) production");
        check_derivatives(&t, "production");
        tn_tpm_table_free(&t);
    }
}

/* A grid beyond TN_TPM_MAX_GRID is refused (the cells of its tables would not fit an int). */
static void test_grid_limit(void)
{
    tn_tpm_params p = tn_tpm_default_params(radius_of(10, 10));
    tn_tpm_table t;
    p.n_h = TN_TPM_MAX_GRID + 1;
    CHECK(tn_tpm_table_build(&p, &t) == TN_ERR_INPUT, "a %d-interval grid along h was accepted", p.n_h);
    p.n_h = 1000, p.n_x = TN_TPM_MAX_GRID + 2;
    CHECK(tn_tpm_table_build(&p, &t) == TN_ERR_INPUT, "a %d-interval grid along x was accepted", p.n_x);
}

int main(int argc, char **argv)
{
    int full = argc > 1 && strcmp(argv[1], "full") == 0;
    test_direct_values();
    test_grid_limit();
    test_coarse_tables_and_cache();
    if (full) test_full_tables();
    return tn_test_report(full ? "test_tpm_table full" : "test_tpm_table");
}
