#include "neigh/neigh.h"
#include "core/constants.h"
#include "core/error.h"
#include "core/util.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

tn_status tn_neigh_init(tn_neigh *nl, double cutoff, double skin, int n_exclude)
{
    memset(nl, 0, sizeof *nl);
    if (!(cutoff > 0.0) || !(skin >= 0.0) || n_exclude < 0)
        return tn_error(TN_ERR_INPUT, "neighbour list: cutoff %g A must be > 0, skin %g A >= 0, exclusion %d >= 0",
                        cutoff, skin, n_exclude);
    nl->cutoff = cutoff;
    nl->skin = skin;
    nl->n_exclude = n_exclude;
    nl->step_built = -1;
    return TN_OK;
}

void tn_neigh_destroy(tn_neigh *nl)
{
    free(nl->segment_node);
    free(nl->segment_of_node);
    free(nl->offset);
    free(nl->partner);
    free(nl->reference);
    free(nl->center);
    free(nl->cell_of);
    free(nl->cell_start);
    free(nl->cell_items);
    free(nl->row_count);
    memset(nl, 0, sizeof *nl);
}

static int compare_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

/* Distinct cell indices visited along one axis from cell c (periodic wrap or clipped). */
static int axis_neighbours(int c, int n_cells, int periodic, int out[3])
{
    int count = 0;
    for (int off = -1; off <= 1; off++) {
        int x = c + off;
        if (periodic) x = ((x % n_cells) + n_cells) % n_cells;
        else if (x < 0 || x >= n_cells) continue;
        int seen = 0;
        for (int k = 0; k < count; k++) seen |= out[k] == x;
        if (!seen) out[count++] = x;
    }
    return count;
}

tn_status tn_neigh_build(tn_neigh *nl, tn_system *sys)
{
    const tn_box *box = &sys->box;
    const double r_list = nl->cutoff + nl->skin;
    const double r_list2 = r_list * r_list;
    for (int a = 0; a < 3; a++)
        if (box->periodic[a] && box->length[a] < 2.0 * r_list)
            return tn_error(TN_ERR_INPUT,
                            "neighbour list: periodic box length %g A along axis %c is less than twice the list "
                            "range %g A (cutoff + skin); enlarge the box or shorten the segments",
                            box->length[a], "xyz"[a], r_list);
    int n = sys->n_nodes + sys->n_ghost;
    TN_TRY(tn_reserve((void **)&nl->segment_of_node, &nl->cap_segment_of_node, (size_t)n, sizeof(int), "neighbour list"));
    TN_TRY(tn_reserve((void **)&nl->reference, &nl->cap_reference, (size_t)n, sizeof *nl->reference, "neighbour list"));

    int ns = 0;
    for (int i = 0; i < n; i++) {
        nl->segment_of_node[i] = sys->next[i] >= 0 ? ns : -1;
        ns += sys->next[i] >= 0;
    }
    TN_TRY(tn_reserve((void **)&nl->segment_node, &nl->cap_segment_node, (size_t)ns, sizeof(int), "neighbour list"));
    TN_TRY(tn_reserve((void **)&nl->offset, &nl->cap_offset, (size_t)ns + 1, sizeof(int), "neighbour list"));
    TN_TRY(tn_reserve((void **)&nl->center, &nl->cap_center, (size_t)ns, sizeof *nl->center, "neighbour list"));
    TN_TRY(tn_reserve((void **)&nl->cell_of, &nl->cap_cell_of, (size_t)ns, sizeof(int), "neighbour list"));
    TN_TRY(tn_reserve((void **)&nl->cell_items, &nl->cap_cell_items, (size_t)ns, sizeof(int), "neighbour list"));
    TN_TRY(tn_reserve((void **)&nl->row_count, &nl->cap_row_count, (size_t)ns + 1, sizeof(int), "neighbour list"));
    nl->n_segments = ns;

    /* Segment centres, wrapped into the box on periodic axes; bounds of the grid. */
    double lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        lo[a] = box->lo[a];
        hi[a] = box->hi[a];
    }
    for (int i = 0, s = 0; i < n; i++) {
        tn_system_unwrapped(sys, i, nl->reference[i]);
        if (sys->next[i] < 0) continue;
        int j = sys->next[i];
        double d[3] = {sys->pos[j][0] - sys->pos[i][0], sys->pos[j][1] - sys->pos[i][1], sys->pos[j][2] - sys->pos[i][2]};
        tn_box_min_image(box, d);
        double c[3] = {sys->pos[i][0] + 0.5 * d[0], sys->pos[i][1] + 0.5 * d[1], sys->pos[i][2] + 0.5 * d[2]};
        int image_unused[3] = {0, 0, 0};
        tn_box_wrap(box, c, image_unused);
        for (int a = 0; a < 3; a++) {
            nl->center[s][a] = c[a];
            if (!box->periodic[a]) {
                if (c[a] < lo[a]) lo[a] = c[a];
                if (c[a] > hi[a]) hi[a] = c[a];
            }
        }
        if (!isfinite(c[0] + c[1] + c[2]))
            return tn_error(TN_ERR_NUMERIC, "neighbour list (step %ld): node %ld (tube %d, node %d of it) has a non-finite "
                                            "position: the dynamics blew up",
                            sys->step, sys->gid[i], sys->tube[i], sys->k[i]);
        for (int a = 0; a < 3; a++)
            if (fabs(c[a]) > TN_MAX_COORDINATE)
                return tn_error(TN_ERR_NUMERIC, "neighbour list (step %ld): node %ld (tube %d, node %d of it) is at %c = %g A, "
                                                "beyond +-%g A: the dynamics blew up (time step too long, or a force "
                                                "out of range)",
                                sys->step, sys->gid[i], sys->tube[i], sys->k[i], "xyz"[a], c[a], TN_MAX_COORDINATE);
        nl->segment_node[s++] = i;
    }
    int n_cells[3];
    double cell_size[3];
    for (int a = 0; a < 3; a++) {
        double extent = hi[a] - lo[a];
        n_cells[a] = extent > r_list ? (int)fmin(floor(extent / r_list), 1024.0) : 1;
        cell_size[a] = extent > 0.0 ? extent / n_cells[a] : 1.0;
    }
    size_t total_cells = (size_t)n_cells[0] * (size_t)n_cells[1] * (size_t)n_cells[2];
    /* Keep the grid no larger than the number of segments (sparse systems in big boxes). */
    while (total_cells > 8 * (size_t)(ns + 1)) {
        int widest = 0;
        for (int a = 1; a < 3; a++)
            if (n_cells[a] > n_cells[widest]) widest = a;
        n_cells[widest] = (n_cells[widest] + 1) / 2;
        cell_size[widest] = (hi[widest] - lo[widest]) / n_cells[widest];
        total_cells = (size_t)n_cells[0] * (size_t)n_cells[1] * (size_t)n_cells[2];
    }
    TN_TRY(tn_reserve((void **)&nl->cell_start, &nl->cap_cells, total_cells + 1, sizeof(int), "cell list"));

    /* Counting sort of segments into cells (segment order kept within a cell). */
    memset(nl->cell_start, 0, (total_cells + 1) * sizeof(int));
    for (int s = 0; s < ns; s++) {
        int idx[3];
        for (int a = 0; a < 3; a++) {
            int x = (int)floor((nl->center[s][a] - lo[a]) / cell_size[a]);
            idx[a] = x < 0 ? 0 : (x >= n_cells[a] ? n_cells[a] - 1 : x);
        }
        nl->cell_of[s] = (idx[2] * n_cells[1] + idx[1]) * n_cells[0] + idx[0];
        nl->cell_start[nl->cell_of[s] + 1]++;
    }
    for (size_t c = 0; c < total_cells; c++) nl->cell_start[c + 1] += nl->cell_start[c];
    int *cursor = malloc((total_cells + 1) * sizeof *cursor);
    if (!cursor) return tn_error(TN_ERR_NOMEM, "cannot allocate the cell list cursor");
    memcpy(cursor, nl->cell_start, (total_cells + 1) * sizeof *cursor);
    for (int s = 0; s < ns; s++) nl->cell_items[cursor[nl->cell_of[s]]++] = s;
    free(cursor);

    /* Two passes over rows: count, then fill; each row is independent (parallel, deterministic). */
    for (int pass = 0; pass < 2; pass++) {
#pragma omp parallel for schedule(dynamic, 64) if (ns >= TN_PAR_MIN_SEGMENTS)
        for (int s = 0; s < ns; s++) {
            int cell = nl->cell_of[s];
            int cx = cell % n_cells[0], cy = (cell / n_cells[0]) % n_cells[1], cz = cell / (n_cells[0] * n_cells[1]);
            int xs[3], ys[3], zs[3];
            int nx = axis_neighbours(cx, n_cells[0], box->periodic[0], xs);
            int ny = axis_neighbours(cy, n_cells[1], box->periodic[1], ys);
            int nz = axis_neighbours(cz, n_cells[2], box->periodic[2], zs);
            int node_s = nl->segment_node[s];
            int count = 0;
            int *row = pass ? nl->partner + nl->offset[s] : NULL;
            for (int iz = 0; iz < nz; iz++)
                for (int iy = 0; iy < ny; iy++)
                    for (int ix = 0; ix < nx; ix++) {
                        int c = (zs[iz] * n_cells[1] + ys[iy]) * n_cells[0] + xs[ix];
                        for (int m = nl->cell_start[c]; m < nl->cell_start[c + 1]; m++) {
                            int t = nl->cell_items[m];
                            if (t == s) continue;
                            int node_t = nl->segment_node[t];
                            if (sys->tube[node_t] == sys->tube[node_s] &&
                                tn_system_index_distance(sys, node_t, node_s) <= nl->n_exclude)
                                continue;
                            double d[3] = {nl->center[t][0] - nl->center[s][0], nl->center[t][1] - nl->center[s][1],
                                           nl->center[t][2] - nl->center[s][2]};
                            tn_box_min_image(box, d);
                            if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] >= r_list2) continue;
                            if (pass) row[count] = t;
                            count++;
                        }
                    }
            if (pass) qsort(row, (size_t)count, sizeof *row, compare_int);
            else nl->row_count[s] = count;
        }
        if (pass == 0) {
            nl->offset[0] = 0;
            for (int s = 0; s < ns; s++) nl->offset[s + 1] = nl->offset[s] + nl->row_count[s];
            TN_TRY(tn_reserve((void **)&nl->partner, &nl->cap_partners, (size_t)nl->offset[ns] + 1,
                                      sizeof(int), "neighbour pairs"));
        }
    }
    nl->n_nodes_built = n;
    nl->n_builds++;
    nl->step_built = sys->step;
    return TN_OK;
}

tn_status tn_neigh_update(tn_neigh *nl, tn_system *sys, int *rebuilt)
{
    int n = sys->n_nodes + sys->n_ghost;
    int need = nl->n_builds == 0 || n != nl->n_nodes_built;
    if (!need) {
        const double limit2 = 0.25 * nl->skin * nl->skin;
        int moved = 0;
#pragma omp parallel for schedule(static) reduction(| : moved) if (n >= TN_PAR_MIN_NODES)
        for (int i = 0; i < n; i++) {
            double u[3];
            tn_system_unwrapped(sys, i, u);
            double d2 = 0.0;
            for (int a = 0; a < 3; a++) {
                double d = u[a] - nl->reference[i][a];
                d2 += d * d;
            }
            moved |= d2 > limit2;
        }
        need = moved;
    }
    if (rebuilt) *rebuilt = need;
    return need ? tn_neigh_build(nl, sys) : TN_OK;
}
