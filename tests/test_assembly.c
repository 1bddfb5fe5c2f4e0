/* Self-assembly with the tubular potential (issue 3): seven dispersed parallel (10,10) tubes end as a
 * hexagonal bundle with every outer tube at the equilibrium gap from the central one; two crossing
 * tubes rotate toward alignment. Berendsen thermostat at 10 K damps the motion. */
#include "core/error.h"
#include "ff/standard.h"
#include "ff/vdw_tpm.h"
#include "md/md.h"
#include "test_systems.h"
#include <string.h>

static tn_tpm_table table;

typedef struct {
    tn_forcefield ff;
    tn_neigh nl;
    tn_md md;
} runner;

static void runner_init(runner *r, tn_system *sys, double temperature)
{
    tn_ff_options opt = tn_ff_default_options();
    opt.tpm_table = &table;
    REQUIRE_OK(tn_forcefield_standard(&r->ff, &opt));
    REQUIRE_OK(tn_neigh_init(&r->nl, tn_vdw_tpm_list_cutoff(&table, sys), 2.0, TN_TPM_OWN_TUBE_EXCLUSION));
    tn_md_params mp = tn_md_default_params();
    mp.thermostat = 1;
    mp.target_temperature = temperature;
    mp.tau = 0.5;
    REQUIRE_OK(tn_md_init(&r->md, &mp, &r->ff, &r->nl));
}

static void runner_destroy(runner *r)
{
    tn_neigh_destroy(&r->nl);
    tn_forcefield_destroy(&r->ff);
}

/* Mean axis position (x, y) of a tube lying along z. */
static void tube_axis(const tn_system *sys, int t, double c[2])
{
    const tn_tube *tube = &sys->tubes[t];
    c[0] = c[1] = 0;
    for (int j = 0; j < tube->n_nodes; j++) {
        double u[3];
        tn_system_unwrapped(sys, tube->first_node + j, u);
        c[0] += u[0] / tube->n_nodes;
        c[1] += u[1] / tube->n_nodes;
    }
}

static void test_seven_tube_bundle(void)
{
    tn_box box = make_box(2000.0, 0, 0, 0);
    tn_system sys;
    tn_system_init(&sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(&sys, 10, 10, &type));
    const double R = table.params.radius, spread = 2 * R + 6.0; /* start at 6 A gaps */
    double pos[16][3];
    for (int t = 0; t < 7; t++) {
        double cx = 1000, cy = 1000, u[4];
        if (t > 0) {
            double phi = (t - 1) * TN_PI / 3.0;
            tn_rng_uniform4(3, TN_RNG_BUILD, (uint64_t)t, 0, u);
            cx += (spread + 1.5 * (u[0] - 0.5)) * cos(phi + 0.1 * (u[1] - 0.5));
            cy += (spread + 1.5 * (u[0] - 0.5)) * sin(phi + 0.1 * (u[1] - 0.5));
        }
        for (int j = 0; j < 16; j++) {
            pos[j][0] = cx;
            pos[j][1] = cy;
            pos[j][2] = 850 + 20.0 * j + (t % 2 ? 7.0 : 0.0);
        }
        REQUIRE_OK(tn_system_add_tube(&sys, type, 16, (const double(*)[3])pos, NULL, NULL, NULL));
    }
    runner r;
    runner_init(&r, &sys, 10.0);
    for (int s = 0; s < 30000; s++) REQUIRE_OK(tn_md_step(&r.md, &sys));
    double centre[2], worst_centre = 0, worst_ring = 0, mean_gap = 0;
    tube_axis(&sys, 0, centre);
    double ring[7][2];
    for (int t = 1; t < 7; t++) {
        tube_axis(&sys, t, ring[t]);
        double gap = hypot(ring[t][0] - centre[0], ring[t][1] - centre[1]) - 2 * R;
        mean_gap += gap / 6;
        worst_centre = fmax(worst_centre, fabs(gap - 3.144));
    }
    /* each outer tube touches its two ring neighbours: sort by angle and check adjacent gaps */
    double angle[7];
    int order[6];
    for (int t = 1; t < 7; t++) angle[t] = atan2(ring[t][1] - centre[1], ring[t][0] - centre[0]);
    for (int i = 0; i < 6; i++) order[i] = i + 1;
    for (int i = 0; i < 6; i++)
        for (int j = i + 1; j < 6; j++)
            if (angle[order[j]] < angle[order[i]]) {
                int tmp = order[i];
                order[i] = order[j];
                order[j] = tmp;
            }
    for (int i = 0; i < 6; i++) {
        int a = order[i], b = order[(i + 1) % 6];
        double gap = hypot(ring[a][0] - ring[b][0], ring[a][1] - ring[b][1]) - 2 * R;
        worst_ring = fmax(worst_ring, fabs(gap - 3.144));
    }
    printf("  seven tubes after 150 ps at 10 K: mean centre-outer gap %.3f A (max deviation from 3.144 A: %.3f), "
           "outer-outer max deviation %.3f A, E_vdW = %.3f eV\n",
           mean_gap, worst_centre, worst_ring, r.ff.energy[TN_TERM_VDW]);
    CHECK(worst_centre < 0.15, "outer tubes must sit at the equilibrium gap from the centre (%.3f A off)", worst_centre);
    CHECK(worst_ring < 0.25, "outer tubes must touch their ring neighbours (%.3f A off)", worst_ring);
    runner_destroy(&r);
    tn_system_destroy(&sys);
}

/* Two tubes crossing at 30 degrees at contact rotate toward alignment. */
static void test_crossing_alignment(void)
{
    tn_box box = make_box(3000.0, 0, 0, 0);
    tn_system sys;
    tn_system_init(&sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(&sys, 10, 10, &type));
    const double R = table.params.radius, h = 2 * R + 3.3, a0 = 30.0 * TN_PI / 180;
    double pos[16][3];
    for (int t = 0; t < 2; t++) {
        double ang = t ? a0 : 0.0;
        for (int j = 0; j < 16; j++) {
            double s = -150 + 20.0 * j;
            pos[j][0] = 1500 + s * sin(ang);
            pos[j][1] = 1500 + (t ? h : 0);
            pos[j][2] = 1500 + s * cos(ang);
        }
        REQUIRE_OK(tn_system_add_tube(&sys, type, 16, (const double(*)[3])pos, NULL, NULL, NULL));
    }
    runner r;
    runner_init(&r, &sys, 10.0);
    double angle = 0;
    for (int s = 0; s < 40000; s++) REQUIRE_OK(tn_md_step(&r.md, &sys));
    double d[2][3];
    for (int t = 0; t < 2; t++) {
        const tn_tube *tube = &sys.tubes[t];
        double a[3], b[3];
        tn_system_unwrapped(&sys, tube->first_node, a);
        tn_system_unwrapped(&sys, tube->first_node + tube->n_nodes - 1, b);
        double n = 0;
        for (int k = 0; k < 3; k++) {
            d[t][k] = b[k] - a[k];
            n += d[t][k] * d[t][k];
        }
        for (int k = 0; k < 3; k++) d[t][k] /= sqrt(n);
    }
    angle = acos(fmin(1.0, fabs(d[0][0] * d[1][0] + d[0][1] * d[1][1] + d[0][2] * d[1][2]))) * 180 / TN_PI;
    printf("  two (10,10) tubes crossing at 30 deg: end-to-end angle %.2f deg after 200 ps\n", angle);
    CHECK(angle < 15.0, "crossing tubes must rotate toward alignment (angle %.2f deg)", angle);
    runner_destroy(&r);
    tn_system_destroy(&sys);
}

int main(void)
{
    tn_tube_type tt;
    REQUIRE_OK(tn_tube_type_init(&tt, 10, 10));
    tn_tpm_params p = tn_tpm_default_params(tt.radius);
    REQUIRE_OK(tn_tpm_table_build(&p, &table));
    test_seven_tube_bundle();
    test_crossing_alignment();
    tn_tpm_table_free(&table);
    return tn_test_report("test_assembly");
}
