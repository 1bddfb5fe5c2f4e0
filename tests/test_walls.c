/* Pistons and the Berendsen barostat: wall forces against differences of the wall energy, no force
 * inside the range, energy conservation of a tube bouncing between pistons, the pistons' load in the
 * virial; the barostat relaxing a stretched periodic tube to zero axial pressure. */
#include "core/constants.h"
#include "ff/standard.h"
#include "md/md.h"
#include "tn_test.h"
#include <string.h>

static void film_tube(tn_system *sys, double z0, double tilt)
{
    tn_box box;
    tn_box_set(&box, (double[3]){0, 0, -50}, (double[3]){400, 400, 50}, (int[3]){1, 1, 0});
    tn_system_init(sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(sys, 10, 10, &type));
    double pos[11][3];
    for (int k = 0; k < 11; k++) pos[k][0] = 100 + 20.0 * k, pos[k][1] = 200, pos[k][2] = z0 + tilt * (k - 5);
    REQUIRE_OK(tn_system_add_tube(sys, type, 11, (const double(*)[3])pos, NULL, NULL, NULL));
}

static void test_wall_forces(void)
{
    tn_system sys;
    film_tube(&sys, -14.0, 1.0); /* the walls at -20 and 20: nodes from -19 to -9 */
    tn_ff_options o = tn_ff_default_options();
    o.stretch = o.bend = 0;
    o.pistons = 1;
    o.walls = tn_wall_default_params(2, -20.0, 20.0);
    tn_forcefield ff;
    REQUIRE_OK(tn_forcefield_standard(&ff, &o));
    tn_ff_request rq = {.energy = 1, .virial = 1};
    REQUIRE_OK(tn_forcefield_compute(&ff, &sys, NULL, &rq));
    double e0 = ff.energy[TN_TERM_WALL], worst = 0, fmax_ = 0;
    CHECK(e0 > 0, "nodes within R_T + 1 A of the lower wall are pushed: %g eV", e0);
    double f[11][3];
    memcpy(f, sys.force, sizeof f);
    for (int i = 0; i < 11; i++)
        for (int a = 0; a < 3; a++) {
            double x = sys.pos[i][a], h = 1e-5, ep, em;
            sys.pos[i][a] = x + h;
            REQUIRE_OK(tn_forcefield_compute(&ff, &sys, NULL, &rq));
            ep = ff.potential_energy;
            sys.pos[i][a] = x - h;
            REQUIRE_OK(tn_forcefield_compute(&ff, &sys, NULL, &rq));
            em = ff.potential_energy;
            sys.pos[i][a] = x;
            worst = fmax(worst, fabs(-(ep - em) / (2 * h) - f[i][a]));
            fmax_ = fmax(fmax_, fabs(f[i][a]));
        }
    CHECK(worst < 1e-6 * fmax_ + 1e-9, "wall forces vs differences: %g (max %g eV/A)", worst, fmax_);
    int far_free = 1;
    for (int i = 0; i < 11; i++)
        if (sys.pos[i][2] - (-20.0) > sys.types[0].radius + 1.0) far_free &= f[i][2] == 0.0;
    CHECK(far_free, "no force beyond the range");
    CHECK(ff.virial[2][2] > 0 && ff.virial[0][0] == 0, "the load of the pistons is a positive W_zz: %g", ff.virial[2][2]);
    tn_forcefield_destroy(&ff);
    tn_system_destroy(&sys);
}

static void test_bounce_nve(void)
{
    tn_system sys;
    film_tube(&sys, 0.0, 0.0);
    for (int i = 0; i < sys.n_nodes; i++) sys.vel[i][2] = -2.0 + 0.1 * i; /* thrown at the lower wall, tumbling */
    tn_ff_options o = tn_ff_default_options();
    o.pistons = 1;
    o.walls = tn_wall_default_params(2, -12.0, 12.0);
    tn_forcefield ff;
    REQUIRE_OK(tn_forcefield_standard(&ff, &o));
    tn_md md;
    tn_md_params mp = tn_md_default_params();
    mp.dt = 0.002;
    REQUIRE_OK(tn_md_init(&md, &mp, &ff, NULL));
    REQUIRE_OK(tn_md_compute_forces(&md, &sys));
    double e0 = ff.potential_energy + tn_system_kinetic_energy(&sys), worst = 0, zmin = 1e9, zmax = -1e9;
    for (int s = 0; s < 20000; s++) {
        REQUIRE_OK(tn_md_step(&md, &sys));
        double e = ff.potential_energy + tn_system_kinetic_energy(&sys);
        worst = fmax(worst, fabs(e - e0) / e0);
        for (int i = 0; i < sys.n_nodes; i++) zmin = fmin(zmin, sys.pos[i][2]), zmax = fmax(zmax, sys.pos[i][2]);
    }
    printf("  tube between pistons at +-12 A, 40 ps NVE: |dE|/E %.2e, nodes kept in z %.2f .. %.2f A\n", worst, zmin, zmax);
    CHECK(worst < 1e-4, "NVE with pistons: %g", worst);
    CHECK(zmin > -12.0 && zmax < 12.0, "the pistons hold the tube: %g .. %g", zmin, zmax);
    tn_forcefield_destroy(&ff);
    tn_system_destroy(&sys);
}

static void test_barostat(void)
{
    /* a ring along x stretched by 4 % in its periodic box: the barostat along x relaxes the box to the
     * rest length (zero axial pressure) */
    tn_system sys;
    tn_box box;
    tn_box_set(&box, (double[3]){0, 0, 0}, (double[3]){208, 100, 100}, (int[3]){1, 1, 1});
    tn_system_init(&sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(&sys, 10, 10, &type));
    double pos[10][3], l0[10];
    for (int k = 0; k < 10; k++) pos[k][0] = 20.8 * k + 1, pos[k][1] = 50, pos[k][2] = 50, l0[k] = 20.0;
    REQUIRE_OK(tn_system_add_tube_ex(&sys, type, 10, (const double(*)[3])pos, NULL, NULL, l0, 1));
    tn_ff_options o = tn_ff_default_options();
    tn_forcefield ff;
    REQUIRE_OK(tn_forcefield_standard(&ff, &o));
    tn_md md;
    tn_md_params mp = tn_md_default_params();
    mp.thermostat = 1, mp.target_temperature = 0.0, mp.tau = 0.5;
    mp.barostat_axes = 1u;
    mp.tau_p = 2.0;
    REQUIRE_OK(tn_md_init(&md, &mp, &ff, NULL));
    double p0[3];
    REQUIRE_OK(tn_md_compute_forces(&md, &sys));
    tn_pressure_diagonal(&sys, &ff, p0);
    for (int s = 0; s < 40000; s++) REQUIRE_OK(tn_md_step(&md, &sys));
    double p[3];
    tn_pressure_diagonal(&sys, &ff, p);
    printf("  barostat along x: box 208 -> %.4f A (rest 200), P_xx %.3g -> %.3g GPa\n", sys.box.length[0],
           p0[0] * TN_EVA3_GPA, p[0] * TN_EVA3_GPA);
    CHECK(p0[0] < 0, "stretched tube: tension, P_xx %g < 0", p0[0]);
    CHECK_CLOSE(sys.box.length[0], 200.0, 2e-3, 0);
    CHECK(fabs(p[0]) < 1e-3 * fabs(p0[0]), "P_xx relaxed: %g", p[0]);
    CHECK(sys.box.length[1] == 100.0 && sys.box.length[2] == 100.0, "uncoupled axes unchanged");
    tn_forcefield_destroy(&ff);
    tn_system_destroy(&sys);
}

int main(void)
{
    test_wall_forces();
    test_bounce_nve();
    test_barostat();
    return tn_test_report("test_walls");
}
