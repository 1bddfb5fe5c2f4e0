/* Units parsing, chirality-derived constants (spec 1.2-1.4, seed Section 1.1, Eqs. 2.6, 2.8), box. */
#include "core/constants.h"
#include "core/error.h"
#include "core/units.h"
#include "model/system.h"
#include "tn_test.h"
#include <string.h>

static void test_units(void)
{
    double v;
    REQUIRE_OK(tn_parse_quantity("200 nm", TN_DIM_LENGTH, "length", &v));
    CHECK_CLOSE(v, 2000.0, 1e-15, 0);
    REQUIRE_OK(tn_parse_quantity("1 ns", TN_DIM_TIME, "t", &v));
    CHECK_CLOSE(v, 1000.0, 1e-15, 0);
    REQUIRE_OK(tn_parse_quantity("10fs", TN_DIM_TIME, "t", &v));
    CHECK_CLOSE(v, 0.01, 1e-15, 0);
    REQUIRE_OK(tn_parse_quantity("0.1 g/cm3", TN_DIM_DENSITY, "rho", &v));
    CHECK_CLOSE(v, 0.1, 1e-15, 0);
    REQUIRE_OK(tn_parse_quantity("0.5 /nm", TN_DIM_INV_LENGTH, "n_CL", &v));
    CHECK_CLOSE(v, 0.05, 1e-15, 0);
    REQUIRE_OK(tn_parse_quantity("300 K", TN_DIM_TEMPERATURE, "T", &v));
    CHECK_CLOSE(v, 300.0, 0, 0);
    REQUIRE_OK(tn_parse_quantity("160.21766208 GPa", TN_DIM_PRESSURE, "p", &v));
    CHECK_CLOSE(v, 1.0, 1e-12, 0);
    REQUIRE_OK(tn_parse_quantity("180deg", TN_DIM_ANGLE, "a", &v));
    CHECK_CLOSE(v, TN_PI, 1e-15, 0);
    REQUIRE_OK(tn_parse_quantity("0.025 1/ns", TN_DIM_INV_TIME, "rate", &v));
    CHECK_CLOSE(v, 2.5e-5, 1e-12, 0);
    REQUIRE_OK(tn_parse_quantity("3.5", TN_DIM_LENGTH, "bare", &v));
    CHECK_CLOSE(v, 3.5, 0, 0);
    /* Errors name the quantity and the offending text. */
    CHECK(tn_parse_quantity("3 ps", TN_DIM_LENGTH, "--length", &v) == TN_ERR_INPUT, "time as length accepted");
    CHECK(strstr(tn_last_error(), "--length") && strstr(tn_last_error(), "3 ps"), "message: %s", tn_last_error());
    CHECK(tn_parse_quantity("5 parsec", TN_DIM_LENGTH, "len", &v) == TN_ERR_INPUT, "unknown unit accepted");
    CHECK(strstr(tn_last_error(), "parsec") != NULL, "message: %s", tn_last_error());
    CHECK(tn_parse_quantity("nan nm", TN_DIM_LENGTH, "len", &v) == TN_ERR_INPUT, "NaN accepted");
    CHECK(tn_parse_quantity("inf", TN_DIM_LENGTH, "len", &v) == TN_ERR_INPUT, "Inf accepted");
    CHECK(tn_parse_quantity("2 nm extra", TN_DIM_LENGTH, "len", &v) == TN_ERR_INPUT, "trailing text accepted");
    CHECK(tn_parse_quantity("", TN_DIM_LENGTH, "len", &v) == TN_ERR_INPUT, "empty accepted");
}

static void test_tube_types(void)
{
    tn_tube_type t;
    CHECK_CLOSE(tn_surface_density(), 0.381233, 2e-6, 0);
    REQUIRE_OK(tn_tube_type_init(&t, 10, 10));
    CHECK_CLOSE(t.radius, 6.78478, 1e-6, 0);           /* spec 1.2; issue: 6.785 A */
    CHECK_CLOSE(t.k_str, 768.917, 1e-6, 0);            /* spec 1.3 */
    CHECK_CLOSE(t.k_bnd, 17426.88, 1e-6, 0);           /* spec 1.4 */
    CHECK_CLOSE(t.linear_density, 195.20, 1e-4, 0);    /* spec 1.2 */
    REQUIRE_OK(tn_tube_type_init(&t, 26, 0));
    CHECK_CLOSE(t.radius, 10.18470, 1e-6, 0);          /* seed: 10.185 A */
    CHECK_CLOSE(t.k_str, 1110.813, 1e-6, 0);           /* errata: 1110.8 eV/A */
    CHECK_CLOSE(t.k_bnd, 57293.96, 1e-6, 0);
    CHECK_CLOSE(t.linear_density, 293.01, 1e-4, 0);
    REQUIRE_OK(tn_tube_type_init(&t, 17, 0));
    CHECK_CLOSE(t.radius, 6.65923, 1e-6, 0);
    REQUIRE_OK(tn_tube_type_init(&t, 5, 5));
    CHECK_CLOSE(t.radius, 3.39239, 1e-5, 0);
    CHECK(tn_tube_type_init(&t, 0, 0) == TN_ERR_INPUT, "(0,0) accepted");
    CHECK(tn_tube_type_init(&t, -1, 3) == TN_ERR_INPUT, "negative index accepted");
    int n1, n2;
    REQUIRE_OK(tn_parse_chirality("26,0", &n1, &n2));
    CHECK(n1 == 26 && n2 == 0, "parsed %d,%d", n1, n2);
    REQUIRE_OK(tn_parse_chirality("(10,10)", &n1, &n2));
    CHECK(n1 == 10 && n2 == 10, "parsed %d,%d", n1, n2);
    CHECK(tn_parse_chirality("10;10", &n1, &n2) == TN_ERR_INPUT, "bad chirality accepted");
}

static void test_system_masses_box(void)
{
    double lo[3] = {0, 0, 0}, hi[3] = {100, 100, 100};
    int periodic[3] = {1, 1, 0};
    tn_box box;
    tn_box_set(&box, lo, hi, periodic);
    tn_system sys;
    tn_system_init(&sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(&sys, 10, 10, &type));
    /* A tube crossing the x boundary, with unequal rest lengths. */
    double pos[4][3] = {{90, 50, 50}, {105, 50, 50}, {120, 50, 50}, {130, 50, 50}};
    double l0[3] = {15, 15, 10};
    REQUIRE_OK(tn_system_add_tube(&sys, type, 4, (const double(*)[3])pos, NULL, NULL, l0));
    double rho = sys.types[type].linear_density;
    CHECK_CLOSE(sys.mass[0], rho * 7.5, 1e-14, 0);
    CHECK_CLOSE(sys.mass[1], rho * 15.0, 1e-14, 0);
    CHECK_CLOSE(sys.mass[2], rho * 12.5, 1e-14, 0);
    CHECK_CLOSE(sys.mass[3], rho * 5.0, 1e-14, 0);
    CHECK_CLOSE(tn_system_total_mass(&sys), rho * 40.0, 1e-14, 0);
    /* Wrapped into the box with image flags; unwrapping restores the input. */
    CHECK(sys.pos[1][0] >= 0 && sys.pos[1][0] < 100 && sys.image[1][0] == 1, "node 1 x %g image %d", sys.pos[1][0],
          sys.image[1][0]);
    for (int i = 0; i < 4; i++) {
        double u[3];
        tn_system_unwrapped(&sys, i, u);
        CHECK_CLOSE(u[0], pos[i][0], 1e-14, 1e-12);
    }
    double d[3] = {sys.pos[1][0] - sys.pos[0][0], 0, 0};
    tn_box_min_image(&box, d);
    CHECK_CLOSE(d[0], 15.0, 0, 1e-12);
    /* Rest lengths from the geometry through the boundary. */
    tn_system sys2;
    tn_system_init(&sys2, &box);
    REQUIRE_OK(tn_system_add_type(&sys2, 26, 0, &type));
    double wrapped[2][3] = {{95, 10, 10}, {5, 10, 10}};
    REQUIRE_OK(tn_system_add_tube(&sys2, type, 2, (const double(*)[3])wrapped, NULL, NULL, NULL));
    CHECK_CLOSE(sys2.length0[0], 10.0, 1e-14, 0);
    /* Invalid tubes are rejected. */
    double l0_bad[1] = {-1.0};
    CHECK(tn_system_add_tube(&sys2, type, 2, (const double(*)[3])wrapped, NULL, NULL, l0_bad) == TN_ERR_INPUT,
          "negative rest length accepted");
    CHECK(tn_system_add_tube(&sys2, type, 1, (const double(*)[3])wrapped, NULL, NULL, NULL) == TN_ERR_INPUT,
          "one-node tube accepted");
    double nan_pos[2][3] = {{NAN, 0, 0}, {1, 0, 0}};
    CHECK(tn_system_add_tube(&sys2, type, 2, (const double(*)[3])nan_pos, NULL, NULL, NULL) == TN_ERR_INPUT,
          "NaN position accepted");
    tn_system_destroy(&sys);
    tn_system_destroy(&sys2);
}

int main(void)
{
    test_units();
    test_tube_types();
    test_system_masses_box();
    return tn_test_report("test_units_model");
}
