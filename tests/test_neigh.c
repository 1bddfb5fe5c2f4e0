/* Segment neighbour list vs brute force on random configurations (periodic, mixed, open boxes),
 * exclusion rule, Verlet-skin rebuild trigger, canonical row order. */
#include "core/error.h"
#include "neigh/neigh.h"
#include "test_systems.h"
#include <string.h>

/* Brute-force pair test with the same definition as the list. */
static int brute_neighbours(const tn_system *sys, const tn_neigh *nl, int s, int t)
{
    if (s == t) return 0;
    int i = nl->segment_node[s], j = nl->segment_node[t];
    if (sys->tube[i] == sys->tube[j] && abs(sys->k[i] - sys->k[j]) <= nl->n_exclude) return 0;
    double ci[3], cj[3];
    for (int a = 0; a < 3; a++) {
        double di = sys->pos[sys->next[i]][a] - sys->pos[i][a], dj = sys->pos[sys->next[j]][a] - sys->pos[j][a];
        if (sys->box.periodic[a]) {
            di -= sys->box.length[a] * rint(di / sys->box.length[a]);
            dj -= sys->box.length[a] * rint(dj / sys->box.length[a]);
        }
        ci[a] = sys->pos[i][a] + 0.5 * di;
        cj[a] = sys->pos[j][a] + 0.5 * dj;
    }
    double d[3] = {cj[0] - ci[0], cj[1] - ci[1], cj[2] - ci[2]};
    tn_box_min_image(&sys->box, d);
    double r = nl->cutoff + nl->skin;
    return d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < r * r;
}

static void compare_with_brute_force(tn_system *sys, tn_neigh *nl, const char *label)
{
    int ns = nl->n_segments;
    long mismatches = 0, pairs = 0;
    unsigned char *row = calloc((size_t)ns, 1);
    for (int s = 0; s < ns; s++) {
        memset(row, 0, (size_t)ns);
        for (int m = nl->offset[s]; m < nl->offset[s + 1]; m++) {
            int t = nl->partner[m];
            if (m > nl->offset[s] && nl->partner[m - 1] >= t) mismatches++; /* sorted, no duplicates */
            row[t] = 1;
        }
        for (int t = 0; t < ns; t++) {
            int expected = brute_neighbours(sys, nl, s, t);
            pairs += expected;
            if (expected != row[t]) mismatches++;
        }
    }
    free(row);
    printf("  %-36s %6d segments, %8ld listed pairs (brute force %ld), %ld mismatches\n", label, ns,
           tn_neigh_pair_count(nl), pairs, mismatches);
    CHECK(mismatches == 0, "%s: %ld mismatches against brute force", label, mismatches);
    CHECK(pairs == tn_neigh_pair_count(nl), "%s: pair count %ld vs %ld", label, tn_neigh_pair_count(nl), pairs);
    CHECK(pairs > 0, "%s: the configuration must have pairs", label);
}

static void test_against_brute_force(void)
{
    struct {
        const char *label;
        int px, py, pz, n_tubes, n_nodes, exclude;
        double edge, cutoff, skin;
    } cases[] = {
        {"periodic xyz, dense", 1, 1, 1, 60, 15, 3, 300.0, 45.0, 5.0},
        {"periodic xy, open z (film)", 1, 1, 0, 80, 12, 5, 400.0, 50.0, 2.0},
        {"open box", 0, 0, 0, 40, 20, 0, 250.0, 30.0, 3.0},
        {"periodic x only, small box", 1, 0, 0, 30, 10, 2, 130.0, 60.0, 4.0},
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        tn_box box = make_box(cases[c].edge, cases[c].px, cases[c].py, cases[c].pz);
        tn_system sys;
        make_random_chains(&sys, &box, cases[c].n_tubes, cases[c].n_nodes, 20.0, 10, 10, 0.3, 0.02, 40 + c);
        tn_neigh nl;
        REQUIRE_OK(tn_neigh_init(&nl, cases[c].cutoff, cases[c].skin, cases[c].exclude));
        REQUIRE_OK(tn_neigh_build(&nl, &sys));
        compare_with_brute_force(&sys, &nl, cases[c].label);
        tn_neigh_destroy(&nl);
        tn_system_destroy(&sys);
    }
}

static void test_rebuild_and_errors(void)
{
    tn_box box = make_box(300.0, 1, 1, 1);
    tn_system sys;
    make_random_chains(&sys, &box, 40, 10, 20.0, 26, 0, 0.2, 0.0, 9);
    tn_neigh nl;
    REQUIRE_OK(tn_neigh_init(&nl, 40.0, 4.0, 2));
    int rebuilt;
    REQUIRE_OK(tn_neigh_update(&nl, &sys, &rebuilt));
    CHECK(rebuilt && nl.n_builds == 1, "first update builds");
    /* A move below skin/2 keeps the list; above rebuilds it. Moves across the periodic boundary
     * count through the image flags. */
    sys.pos[5][0] += 1.9;
    tn_box_wrap(&sys.box, sys.pos[5], sys.image[5]);
    REQUIRE_OK(tn_neigh_update(&nl, &sys, &rebuilt));
    CHECK(!rebuilt, "a 1.9 A move (skin 4 A) must not rebuild");
    sys.pos[5][0] += 0.2;
    REQUIRE_OK(tn_neigh_update(&nl, &sys, &rebuilt));
    CHECK(rebuilt && nl.n_builds == 2, "a 2.1 A move must rebuild");
    /* Every node moved by exactly one box length (wrapped): no rebuild. */
    for (int i = 0; i < sys.n_nodes; i++) {
        sys.pos[i][1] += 300.0 - 1.0;
        tn_box_wrap(&sys.box, sys.pos[i], sys.image[i]);
    }
    REQUIRE_OK(tn_neigh_update(&nl, &sys, &rebuilt));
    CHECK(rebuilt, "a shift of L - 1 A is a 299 A move of the unwrapped nodes: rebuild");
    compare_with_brute_force(&sys, &nl, "after rigid shift");
    tn_neigh_destroy(&nl);

    /* A periodic box shorter than twice the list range is rejected with a clear message. */
    REQUIRE_OK(tn_neigh_init(&nl, 140.0, 20.0, 2));
    CHECK(tn_neigh_build(&nl, &sys) == TN_ERR_INPUT, "box shorter than 2 r_list accepted");
    CHECK(strstr(tn_last_error(), "twice") != NULL, "message: %s", tn_last_error());
    tn_neigh_destroy(&nl);
    CHECK(tn_neigh_init(&nl, -1.0, 1.0, 0) == TN_ERR_INPUT, "negative cutoff accepted");
    tn_system_destroy(&sys);
}

int main(void)
{
    test_against_brute_force();
    test_rebuild_and_errors();
    return tn_test_report("test_neigh");
}
