/* The network the CLs make of the tubes (analysis/cl_network.h): distinct tube pairs, the most CLs on
 * one pair, linked tubes, the largest cluster, and the mass in clusters that wrap around the periodic
 * box - by a chain of CLs through the boundary, or a ring tube by itself. Broken CLs and CLs within one
 * tube are not edges; removing the CL that closes the loop through the boundary removes the spanning. */
#include "analysis/cl_network.h"
#include "core/error.h"
#include "test_systems.h"

enum { NA = 8 };

/* A straight tube along axis `axis` starting at p0 with nodes every 20 A. */
static void add_line(tn_system *sys, int type, int n, double x0, double y0, double z0, int axis)
{
    double pos[16][3];
    for (int j = 0; j < n; j++) {
        pos[j][0] = x0, pos[j][1] = y0, pos[j][2] = z0;
        pos[j][axis] += 20.0 * j;
    }
    REQUIRE_OK(tn_system_add_tube(sys, type, n, (const double(*)[3])pos, NULL, NULL, NULL));
}

static void add_cl(tn_system *sys, int tube_a, int k_a, int tube_b, int k_b, int broken)
{
    tn_crosslink cl = {.seg1_gid = sys->gid[sys->tubes[tube_a].first_node + k_a],
                       .seg2_gid = sys->gid[sys->tubes[tube_b].first_node + k_b],
                       .t1 = 0.5, .t2 = 0.5, .param = 0, .broken = broken, .break_step = broken ? 1 : -1};
    REQUIRE_OK(tn_crosslinks_add(&sys->crosslinks, &cl));
    if (broken) sys->crosslinks.n_broken++;
}

static double tube_mass(const tn_system *sys, int t)
{
    double m = 0;
    for (int i = 0; i < sys->tubes[t].n_nodes; i++) m += sys->mass[sys->tubes[t].first_node + i];
    return m;
}

int main(void)
{
    tn_box box = make_box(200.0, 1, 1, 0);
    tn_system sys;
    tn_system_init(&sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(&sys, 10, 10, &type));
    const double d = 2 * sys.types[type].radius + 3.0;
    add_line(&sys, type, NA, 0.0, 50.0, 50.0, 0);        /* A: x 0 .. 140 */
    add_line(&sys, type, NA, 100.0, 50.0 + d, 50.0, 0);  /* B: x 100 .. 240, wraps to 40 */
    add_line(&sys, type, 4, 20.0, 150.0, 50.0, 0);       /* C */
    add_line(&sys, type, 4, 20.0, 150.0 + d, 50.0, 0);   /* D */
    add_line(&sys, type, 4, 20.0, 120.0, 120.0, 0);      /* E: no CL */
    {                                                    /* F: a ring along y */
        double pos[10][3];
        for (int j = 0; j < 10; j++) pos[j][0] = 180.0, pos[j][1] = 20.0 * j, pos[j][2] = 150.0;
        REQUIRE_OK(tn_system_add_tube_ex(&sys, type, 10, (const double(*)[3])pos, NULL, NULL, NULL, 1));
    }
    tn_cl_params p;
    REQUIRE_OK(tn_cl_preset("PL_2", &p));
    int idx;
    REQUIRE_OK(tn_crosslinks_add_params(&sys.crosslinks, "PL_2", &p, &idx));
    add_cl(&sys, 0, 5, 1, 0, 0); /* A(x 100-120) - B(x 100-120) */
    add_cl(&sys, 0, 6, 1, 1, 0); /* A(x 120-140) - B(x 120-140): the same pair again */
    add_cl(&sys, 0, 0, 1, 5, 0); /* A(x 0-20) - B(x 200-220 = 0-20): closes the loop through x */
    add_cl(&sys, 2, 1, 3, 1, 0); /* C - D */
    add_cl(&sys, 1, 3, 2, 0, 1); /* B - C, broken: no edge */
    add_cl(&sys, 0, 0, 0, 6, 0); /* within A: no edge */

    tn_cl_network net;
    REQUIRE_OK(tn_cl_network_analyze(&sys, &net));
    double total = 0;
    for (int t = 0; t < sys.n_tubes; t++) total += tube_mass(&sys, t);
    const double m_ab = (tube_mass(&sys, 0) + tube_mass(&sys, 1)) / total, m_f = tube_mass(&sys, 5) / total;
    printf("  %ld tubes, %ld CLs on %ld pairs (max %ld), %.3f partners, linked %.3f, largest %ld tubes %.4f, "
           "spanning x %.4f y %.4f z %.4f\n", net.tubes, net.crosslinks, net.tube_pairs, net.max_per_pair,
           net.partners_per_tube, net.linked_fraction, net.largest_cluster_tubes, net.largest_cluster_fraction,
           net.spanning_fraction[0], net.spanning_fraction[1], net.spanning_fraction[2]);
    CHECK(net.tubes == 6, "6 tubes (got %ld)", net.tubes);
    CHECK(net.crosslinks == 4, "4 intact CLs between tubes (got %ld): broken and intra-tube CLs are not edges", net.crosslinks);
    CHECK(net.tube_pairs == 2 && net.max_per_pair == 3, "pairs AB (3 CLs) and CD (got %ld pairs, max %ld)", net.tube_pairs,
          net.max_per_pair);
    CHECK_CLOSE(net.partners_per_tube, 4.0 / 6.0, 1e-12, 0);
    CHECK_CLOSE(net.linked_fraction, 4.0 / 6.0, 1e-12, 0);
    CHECK(net.largest_cluster_tubes == 2, "the largest cluster is A+B (got %ld tubes)", net.largest_cluster_tubes);
    CHECK_CLOSE(net.largest_cluster_fraction, m_ab, 1e-12, 0);
    CHECK_CLOSE(net.spanning_fraction[0], m_ab, 1e-12, 0); /* A-B-A' through the x boundary */
    CHECK_CLOSE(net.spanning_fraction[1], m_f, 1e-12, 0);  /* the ring by itself */
    CHECK(net.spanning_fraction[2] == 0.0, "z is not periodic");

    sys.crosslinks.items[2].broken = 1; /* open the loop: A and B still joined, no longer spanning */
    REQUIRE_OK(tn_cl_network_analyze(&sys, &net));
    CHECK(net.tube_pairs == 2 && net.max_per_pair == 2 && net.largest_cluster_tubes == 2, "A+B still one cluster");
    CHECK(net.spanning_fraction[0] == 0.0, "without the closing CL nothing spans x (got %g)", net.spanning_fraction[0]);
    CHECK_CLOSE(net.spanning_fraction[1], m_f, 1e-12, 0);
    tn_system_destroy(&sys);
    return tn_test_report("test_cl_network");
}
