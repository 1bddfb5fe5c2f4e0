#include "analysis/cl_network.h"
#include "core/error.h"
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static int compare_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

/* Union-find whose links carry the periodic image shift between the tubes' unwrapped frames: a point u
 * in the frame of tube t is u + shift[t] L in the frame of parent[t]. */
typedef struct {
    int *parent, *path;
    int (*shift)[3];
    unsigned char *wraps; /* at roots: bit a set when the cluster reaches its own image along axis a */
} shifted_sets;

static int find_root(shifted_sets *u, int t, int to_root[3])
{
    int n = 0, r = t;
    while (u->parent[r] != r) {
        u->path[n++] = r;
        r = u->parent[r];
    }
    /* from the node below the root down to t: accumulate the shift to the root, then point at it */
    for (int p = n - 1; p >= 0; p--) {
        int v = u->path[p], up = u->parent[v];
        if (up != r)
            for (int a = 0; a < 3; a++) u->shift[v][a] += u->shift[up][a];
        u->parent[v] = r;
    }
    for (int a = 0; a < 3; a++) to_root[a] = (t == r) ? 0 : u->shift[t][a];
    return r;
}

/* A link: the frame of tube b is the frame of tube a shifted by s (u_b + s L lies in a's frame). */
static void link_tubes(shifted_sets *u, int a, int b, const int s[3])
{
    int da[3], db[3], ra = find_root(u, a, da), rb = find_root(u, b, db), d[3];
    for (int k = 0; k < 3; k++) d[k] = s[k] + da[k] - db[k]; /* rb frame -> ra frame */
    if (ra == rb) {
        for (int k = 0; k < 3; k++)
            if (d[k]) u->wraps[ra] |= (unsigned char)(1u << k);
        return;
    }
    u->parent[rb] = ra;
    for (int k = 0; k < 3; k++) u->shift[rb][k] = d[k];
    u->wraps[ra] |= u->wraps[rb];
}

tn_status tn_cl_network_analyze(const tn_system *sys, tn_cl_network *net)
{
    memset(net, 0, sizeof *net);
    const int nt = sys->n_tubes, n = sys->n_nodes;
    const tn_crosslink_set *cs = &sys->crosslinks;
    const tn_box *box = &sys->box;
    size_t nt1 = (size_t)(nt ? nt : 1);
    shifted_sets u = {malloc(nt1 * sizeof *u.parent), malloc(nt1 * sizeof *u.path), calloc(nt1, sizeof *u.shift),
                      calloc(nt1, 1)};
    int *tube_of = malloc((size_t)(n ? n : 1) * sizeof *tube_of);
    double(*unwrapped)[3] = malloc((size_t)(n ? n : 1) * sizeof *unwrapped), *mass = calloc(nt1, sizeof *mass),
    *cluster = calloc(nt1, sizeof *cluster);
    long *count = calloc(nt1, sizeof *count);
    unsigned char *linked = calloc(nt1, 1);
    uint64_t *pairs = malloc((size_t)(cs->n ? cs->n : 1) * sizeof *pairs);
    tn_status st = TN_OK;
    if (!u.parent || !u.path || !u.shift || !u.wraps || !tube_of || !unwrapped || !mass || !cluster || !count || !linked ||
        !pairs) {
        st = tn_error(TN_ERR_NOMEM, "CL network");
        goto done;
    }
    double total = 0.0;
    for (int t = 0; t < nt; t++) {
        u.parent[t] = t;
        const tn_tube *tb = &sys->tubes[t];
        /* the tube unwrapped node by node from its first node */
        for (int m = 0; m < tb->n_nodes; m++) {
            int i = tb->first_node + m;
            tube_of[i] = t;
            mass[t] += sys->mass[i];
            if (m == 0) {
                memcpy(unwrapped[i], sys->pos[i], sizeof unwrapped[i]);
                continue;
            }
            double d[3];
            for (int a = 0; a < 3; a++) d[a] = sys->pos[i][a] - sys->pos[i - 1][a];
            tn_box_min_image(box, d);
            for (int a = 0; a < 3; a++) unwrapped[i][a] = unwrapped[i - 1][a] + d[a];
        }
        if (tb->closed) { /* a ring: the bond last -> first closes through an image */
            int last = tb->first_node + tb->n_nodes - 1, first = tb->first_node;
            for (int a = 0; a < 3; a++) {
                if (!box->periodic[a]) continue;
                double d = sys->pos[first][a] - sys->pos[last][a];
                d -= box->length[a] * rint(d * box->inv_length[a]);
                if (lrint((unwrapped[last][a] + d - unwrapped[first][a]) * box->inv_length[a]) != 0)
                    u.wraps[t] |= (unsigned char)(1u << a);
            }
        }
        total += mass[t];
    }
    long np = 0;
    for (int m = 0; m < cs->n; m++) {
        if (cs->items[m].broken) continue;
        int i = tn_system_local_index(sys, cs->items[m].seg1_gid), j = tn_system_local_index(sys, cs->items[m].seg2_gid);
        if (i < 0 || j < 0 || i >= n || j >= n) continue;
        int ta = tube_of[i], tb = tube_of[j];
        if (ta == tb) continue;
        int s[3] = {0, 0, 0}; /* image of tube b's frame that puts node j next to node i */
        for (int a = 0; a < 3; a++)
            if (box->periodic[a]) s[a] = (int)lrint((unwrapped[i][a] - unwrapped[j][a]) * box->inv_length[a]);
        link_tubes(&u, ta, tb, s);
        pairs[np++] = ((uint64_t)(ta < tb ? ta : tb) << 32) | (uint64_t)(ta < tb ? tb : ta);
        linked[ta] = linked[tb] = 1;
    }
    qsort(pairs, (size_t)np, sizeof *pairs, compare_u64);
    for (long p = 0, run = 0; p < np; p++) {
        run = (p > 0 && pairs[p] == pairs[p - 1]) ? run + 1 : 1;
        if (run == 1) net->tube_pairs++;
        if (run > net->max_per_pair) net->max_per_pair = run;
    }
    long n_linked = 0;
    for (int t = 0; t < nt; t++) {
        int d[3], r = find_root(&u, t, d);
        n_linked += linked[t];
        count[r]++;
        cluster[r] += mass[t];
    }
    int best = -1;
    for (int t = 0; t < nt; t++) {
        if (!count[t]) continue;
        if (best < 0 || cluster[t] > cluster[best]) best = t;
        for (int a = 0; a < 3; a++)
            if (u.wraps[t] & (1u << a)) net->spanning_fraction[a] += total > 0 ? cluster[t] / total : 0.0;
    }
    net->tubes = nt;
    net->crosslinks = np;
    net->partners_per_tube = nt ? 2.0 * (double)net->tube_pairs / nt : 0.0;
    net->linked_fraction = nt ? (double)n_linked / nt : 0.0;
    if (best >= 0) {
        net->largest_cluster_tubes = count[best];
        net->largest_cluster_fraction = total > 0 ? cluster[best] / total : 0.0;
    }
done:
    free(u.parent), free(u.path), free(u.shift), free(u.wraps), free(tube_of), free(unwrapped), free(mass), free(cluster);
    free(count), free(linked), free(pairs);
    return st;
}
