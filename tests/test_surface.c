/* Film-plane maps (Sections 4.2, 4.9): thickness of a flat slab, the local Poisson coefficient of a
 * slab stretched along x and thinned by a known factor (cells follow the material), and the relief of
 * synthetic 1-D and 2-D wavy surfaces (height, dominant wavelength, 1-D fraction). */
#include "analysis/surface.h"
#include "core/constants.h"
#include "tn_test.h"
#include <string.h>

typedef double (*height_fn)(double x, double y, int layer);

/* Tubes along y every dx along x (two layers: bottom z_fn(.., 0), top z_fn(.., 1)), nodes every 20 A. */
static void wavy_film(tn_system *sys, double lx, double ly, double dx, height_fn z_fn, int periodic_y)
{
    tn_box box;
    tn_box_set(&box, (double[3]){0, 0, -2000}, (double[3]){lx, ly, 2000}, (int[3]){0, periodic_y, 0});
    tn_system_init(sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(sys, 10, 10, &type));
    const int n = (int)(ly / 20.0);
    double(*pos)[3] = malloc((size_t)n * sizeof *pos);
    for (int layer = 0; layer < 2; layer++)
        for (double x = 0.5 * dx; x < lx; x += dx) {
            for (int k = 0; k < n; k++) pos[k][0] = x, pos[k][1] = 20.0 * k + 10.0, pos[k][2] = z_fn(x, pos[k][1], layer);
            REQUIRE_OK(tn_system_add_tube(sys, type, n, (const double(*)[3])pos, NULL, NULL, NULL));
        }
    free(pos);
}

static double flat(double x, double y, int layer) { return (void)x, (void)y, layer ? 300.0 : 0.0; }
static const double amp = 200.0, lambda = 5000.0;
static double wave_1d(double x, double y, int layer) { return (void)y, amp * sin(2 * TN_PI * x / lambda) + 150.0 * layer; }
static double wave_2d(double x, double y, int layer)
{
    return amp * sin(2 * TN_PI * x / lambda) * sin(2 * TN_PI * y / lambda) + 150.0 * layer;
}

static void test_thickness_and_poisson(void)
{
    tn_system sys;
    wavy_film(&sys, 4000, 4000, 40, flat, 1);
    const double R = sys.types[0].radius;
    tn_surface_map ref, cur;
    REQUIRE_OK(tn_surface_map_assign(&sys, 2, (double[2]){0, 0}, (double[2]){4000, 4000}, 500, &ref));
    CHECK(ref.n[0] == 8 && ref.n[1] == 8 && ref.axis[0] == 0 && ref.axis[1] == 1, "8 x 8 cells in x-y");
    int all = 1;
    for (int c = 0; c < 64; c++) all &= fabs(tn_surface_thickness(&ref, c, 1) - (300 + 2 * R)) < 1e-9;
    CHECK(all, "flat slab: every cell %g A thick", 300 + 2 * R);
    /* stretch along x by eps and thin the slab about its mid-plane by s: nodes keep their cells */
    const double eps = 0.02, s = 1 - 0.3 * eps;
    for (int i = 0; i < sys.n_nodes; i++) sys.pos[i][0] *= 1 + eps, sys.pos[i][2] = 150 + s * (sys.pos[i][2] - 150);
    cur = ref;
    cur.top = malloc(64 * sizeof(double)), cur.bottom = malloc(64 * sizeof(double)), cur.count = malloc(64 * sizeof(int));
    REQUIRE_OK(tn_surface_map_fill(&sys, &cur));
    double nu[64], mean;
    int used;
    REQUIRE_OK(tn_poisson_map(&ref, &cur, eps, 2, nu, &mean, &used));
    const double h0 = 300 + 2 * R, expect = -(300 * s + 2 * R - h0) / (h0 * eps);
    CHECK(used == 64, "%d cells with a Poisson coefficient", used);
    CHECK_CLOSE(mean, expect, 1e-9, 0);
    CHECK_CLOSE(nu[17], expect, 1e-9, 0);
    free(cur.top), free(cur.bottom), free(cur.count);
    /* a flat surface has no relief */
    tn_relief r;
    REQUIRE_OK(tn_surface_relief(&ref, 1, &r));
    CHECK(fabs(r.height) < 1e-9 && r.rms < 1e-9, "flat: relief %g, rms %g", r.height, r.rms);
    tn_surface_map_free(&ref);
    tn_system_destroy(&sys);
}

static void test_relief(void)
{
    tn_system sys;
    tn_surface_map m;
    tn_relief r;
    /* 1-D wave along x (crests along y), non-periodic x: two wavelengths over 10,000 A */
    wavy_film(&sys, 10000, 3000, 40, wave_1d, 1);
    REQUIRE_OK(tn_surface_map_assign(&sys, 2, (double[2]){0, 0}, (double[2]){10000, 3000}, 250, &m));
    REQUIRE_OK(tn_surface_relief(&m, 1, &r));
    CHECK_CLOSE(r.height, 2 * amp, 0.03, 0);
    CHECK_CLOSE(r.rms, amp / sqrt(2.0), 0.03, 0);
    CHECK_CLOSE(r.wavelength[0], lambda, 0.03, 0);
    CHECK(r.one_d_fraction > 0.99, "1-D pattern: fraction %g", r.one_d_fraction);
    tn_surface_map_free(&m);
    tn_system_destroy(&sys);
    /* 2-D egg-crate landscape: no 1-D part, the same wavelength along both axes */
    wavy_film(&sys, 10000, 10000, 40, wave_2d, 1);
    REQUIRE_OK(tn_surface_map_assign(&sys, 2, (double[2]){0, 0}, (double[2]){10000, 10000}, 250, &m));
    REQUIRE_OK(tn_surface_relief(&m, 1, &r));
    CHECK(r.one_d_fraction < 0.02, "2-D landscape: 1-D fraction %g", r.one_d_fraction);
    CHECK_CLOSE(r.wavelength[0], lambda, 0.03, 0);
    CHECK_CLOSE(r.wavelength[1], lambda, 0.03, 0);
    CHECK_CLOSE(r.height, 2 * amp, 0.05, 0);
    tn_surface_map_free(&m);
    tn_system_destroy(&sys);
}

static void test_errors(void)
{
    tn_system sys;
    wavy_film(&sys, 1000, 1000, 40, flat, 0);
    tn_surface_map m;
    CHECK(tn_surface_map_assign(&sys, 2, (double[2]){0, 0}, (double[2]){1000, 1000}, 0, &m) == TN_ERR_INPUT,
          "zero cell size refused");
    CHECK(tn_surface_map_assign(&sys, 2, (double[2]){0, 0}, (double[2]){0, 1000}, 100, &m) == TN_ERR_INPUT,
          "empty region refused");
    /* nodes outside the region have no cell */
    REQUIRE_OK(tn_surface_map_assign(&sys, 2, (double[2]){0, 0}, (double[2]){500, 1000}, 100, &m));
    int outside = 0;
    for (int i = 0; i < sys.n_nodes; i++) outside += m.cell_of_node[i] < 0;
    CHECK(outside > 0 && outside < sys.n_nodes, "%d of %d nodes outside", outside, sys.n_nodes);
    tn_surface_map_free(&m);
    tn_system_destroy(&sys);
}

int main(void)
{
    test_thickness_and_poisson();
    test_relief();
    test_errors();
    return tn_test_report("test_surface");
}
