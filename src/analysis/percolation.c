#include "analysis/percolation.h"
#include "core/error.h"
#include "core/union_find.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

tn_status tn_percolating_network(const tn_system *sys, int axis, double x_left, double x_right, double eps_th,
                                 double *mass_fraction, unsigned char *in_network)
{
    const int n = sys->n_nodes;
    int *parent = malloc((size_t)(n ? n : 1) * sizeof *parent);
    unsigned char *loaded = calloc((size_t)(n ? n : 1), 1), *touch = calloc((size_t)(n ? n : 1), 1);
    if (!parent || !loaded || !touch) {
        free(parent), free(loaded), free(touch);
        return tn_error(TN_ERR_NOMEM, "percolation");
    }
    for (int i = 0; i < n; i++) {
        parent[i] = i;
        int j = sys->next[i];
        if (j < 0 || !(sys->length0[i] > 0)) continue;
        double d[3];
        for (int a = 0; a < 3; a++) d[a] = sys->pos[j][a] - sys->pos[i][a];
        tn_box_min_image(&sys->box, d);
        double L = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        loaded[i] = fabs(L / sys->length0[i] - 1.0) > eps_th;
    }
    /* neighbouring loaded segments of one tube, and loaded segments joined by intact CLs */
    for (int i = 0; i < n; i++) {
        int j = sys->next[i];
        if (loaded[i] && j >= 0 && sys->next[j] >= 0 && loaded[j]) tn_uf_unite(parent, i, j);
    }
    const tn_crosslink_set *cs = &sys->crosslinks;
    for (int m = 0; m < cs->n; m++) {
        if (cs->items[m].broken) continue;
        int a = tn_system_local_index(sys, cs->items[m].seg1_gid), b = tn_system_local_index(sys, cs->items[m].seg2_gid);
        if (a >= 0 && b >= 0 && loaded[a] && loaded[b]) tn_uf_unite(parent, a, b);
    }
    /* components that reach a clip-layer boundary: bit 1 left, bit 2 right */
    for (int i = 0; i < n; i++) {
        int j = sys->next[i];
        if (!loaded[i] || j < 0) continue;
        double d = sys->pos[j][axis] - sys->pos[i][axis], x0 = sys->pos[i][axis], x1 = x0 + d;
        double lo = fmin(x0, x1), hi = fmax(x0, x1);
        int r = tn_uf_find(parent, i);
        if (lo <= x_left && hi >= x_left) touch[r] |= 1;
        if (lo <= x_right && hi >= x_right) touch[r] |= 2;
    }
    double total = 0, net = 0;
    for (int i = 0; i < n; i++) {
        if (sys->next[i] < 0) continue;
        double m = sys->types[sys->type[i]].linear_density * sys->length0[i];
        int in = loaded[i] && touch[tn_uf_find(parent, i)] == 3;
        total += m;
        if (in) net += m;
        if (in_network) in_network[i] = (unsigned char)in;
    }
    if (in_network)
        for (int i = 0; i < n; i++)
            if (sys->next[i] < 0) in_network[i] = 0;
    *mass_fraction = total > 0 ? net / total : 0.0;
    free(parent), free(loaded), free(touch);
    return TN_OK;
}
