#include "neigh/neigh.h"
#include "core/constants.h"
#include "core/error.h"
#include "core/util.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The rows one thread found during a build: rows first .. last - 1, their partners in order. */
typedef struct tn_neigh_rows {
    int *items;
    size_t n, cap;
    int first, last;
    int ok;
} row_buffer;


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
    free(nl->segment_gid);
    for (int t = 0; t < nl->n_rows; t++) free(nl->rows[t].items);
    free(nl->rows);
    memset(nl, 0, sizeof *nl);
}

/* Insertion sort: rows hold tens of partners, mostly in cell order (nearly sorted in runs). */
static void sort_row(int *row, int n)
{
    for (int i = 1; i < n; i++) {
        const int v = row[i];
        int j = i - 1;
        while (j >= 0 && row[j] > v) {
            row[j + 1] = row[j];
            j--;
        }
        row[j + 1] = v;
    }
}

/* The same by key[] of the partners (a sub-domain of a distributed run: by the gid of their first node). */
static void sort_row_by(int *row, int n, const long *key)
{
    for (int i = 1; i < n; i++) {
        const int v = row[i];
        const long kv = key[v];
        int j = i - 1;
        while (j >= 0 && key[row[j]] > kv) {
            row[j + 1] = row[j];
            j--;
        }
        row[j + 1] = v;
    }
}

/* Appends t to a thread's rows; 0 when memory ran out (buf->ok cleared). */
static int row_push(row_buffer *buf, int t)
{
    if (buf->n == buf->cap) {
        size_t cap = buf->cap ? 2 * buf->cap : 4096;
        int *grown = realloc(buf->items, cap * sizeof *grown);
        if (!grown) {
            buf->ok = 0;
            return 0;
        }
        buf->items = grown;
        buf->cap = cap;
    }
    buf->items[buf->n++] = t;
    return 1;
}

static tn_status reserve_row_buffers(tn_neigh *nl, int threads)
{
    if (nl->n_rows < threads) {
        row_buffer *grown = realloc(nl->rows, (size_t)threads * sizeof *grown);
        if (!grown) return tn_error(TN_ERR_NOMEM, "neighbour list: thread buffers");
        memset(grown + nl->n_rows, 0, (size_t)(threads - nl->n_rows) * sizeof *grown);
        nl->rows = grown;
        nl->n_rows = threads;
    }
    for (int t = 0; t < threads; t++) { /* threads the runtime does not start leave no rows */
        nl->rows[t].ok = 1;
        nl->rows[t].n = 0;
        nl->rows[t].first = nl->rows[t].last = 0;
    }
    return TN_OK;
}

/* Cells are at least half the list range wide: a segment's partners lie within CELL_REACH cells along each
 * axis (a 5 x 5 x 5 stencil of half-width cells holds 1.7 times fewer candidates than 3 x 3 x 3 full ones). */
enum { CELL_REACH = 2 };

/* The cells within CELL_REACH of `cell` as ranges [range[2r], range[2r + 1]) of cell_items: one range per run
 * of consecutive x cells in each (y, z) row of the stencil (two where a periodic x wraps). Returns the count. */
static int stencil_ranges(const tn_neigh *nl, const int n_cells[3], const int periodic[3], int cell, int *range)
{
    const int cx = cell % n_cells[0], cy = (cell / n_cells[0]) % n_cells[1], cz = cell / (n_cells[0] * n_cells[1]);
    int xs[2 * CELL_REACH + 1], ys[2 * CELL_REACH + 1], zs[2 * CELL_REACH + 1];
    const int nx = tn_cell_neighbours(cx, n_cells[0], periodic[0], CELL_REACH, xs);
    const int ny = tn_cell_neighbours(cy, n_cells[1], periodic[1], CELL_REACH, ys);
    const int nz = tn_cell_neighbours(cz, n_cells[2], periodic[2], CELL_REACH, zs);
    int n = 0;
    for (int iz = 0; iz < nz; iz++)
        for (int iy = 0; iy < ny; iy++) {
            const int base = (zs[iz] * n_cells[1] + ys[iy]) * n_cells[0];
            for (int k = 0; k < nx;) {
                int end = k;
                while (end + 1 < nx && xs[end + 1] == xs[end] + 1) end++;
                const int lo = nl->cell_start[base + xs[k]], hi = nl->cell_start[base + xs[end] + 1];
                if (hi > lo) {
                    range[2 * n] = lo;
                    range[2 * n + 1] = hi;
                    n++;
                }
                k = end + 1;
            }
        }
    return n;
}

tn_status tn_neigh_build(tn_neigh *nl, const tn_system *sys)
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
        n_cells[a] = extent > r_list ? (int)fmin(floor(CELL_REACH * extent / r_list), 1024.0) : 1;
        cell_size[a] = extent > 0.0 ? extent / n_cells[a] : 1.0;
    }
    size_t total_cells = (size_t)n_cells[0] * (size_t)n_cells[1] * (size_t)n_cells[2];
    /* Keep the grid no larger than the number of segments (sparse systems in big boxes). */
    while (total_cells > 1000 * (size_t)(ns + 1)) {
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

    /* With ghosts, rows are sorted by the gid of the partners' first nodes (owned nodes and ghosts each
     * come in gid order, so index order is not gid order): the order of the whole sample's list. */
    const long *seg_gid = NULL;
    nl->rows_by_gid = sys->n_ghost > 0;
    if (nl->rows_by_gid) {
        TN_TRY(tn_reserve((void **)&nl->segment_gid, &nl->cap_segment_gid, (size_t)ns + 1, sizeof(long), "neighbour list"));
        for (int t = 0; t < ns; t++) nl->segment_gid[t] = sys->gid[nl->segment_node[t]];
        seg_gid = nl->segment_gid;
    }
    /* One pass over rows, each thread through its own block of consecutive rows into its own buffer, then
     * the buffers in thread order into the CSR arrays (deterministic; rows sorted). */
    const int threads = ns >= TN_PAR_MIN_SEGMENTS ? tn_num_threads() : 1;
    TN_TRY(reserve_row_buffers(nl, threads));
    tn_status failed = TN_OK;
#pragma omp parallel num_threads(threads)
    {
        const int team = tn_team_size(), tid = tn_thread_index();
        row_buffer *buf = &nl->rows[tid];
        buf->n = 0;
        const int row_lo = (int)((long long)ns * tid / team), row_hi = (int)((long long)ns * (tid + 1) / team);
        buf->first = row_lo;
        buf->last = row_hi;
        /* the stencil of a cell as ranges of cell_items (cells consecutive along x are consecutive there),
         * kept while consecutive segments (neighbours along a tube) stay in one cell */
        int last_cell = -1, n_ranges = 0, range[2 * (2 * CELL_REACH + 1) * (2 * CELL_REACH + 1) * 2];
        for (int s = row_lo; s < row_hi && buf->ok; s++) {
            const int cell = nl->cell_of[s];
            if (cell != last_cell) {
                last_cell = cell;
                n_ranges = stencil_ranges(nl, n_cells, box->periodic, cell, range);
            }
            const int node_s = nl->segment_node[s];
            if (node_s >= sys->n_nodes) { /* a ghost's segment: its visits are its owner's (rows of owned ones only) */
                nl->row_count[s] = 0;
                continue;
            }
            const double *cs = nl->center[s];
            const size_t row_start = buf->n;
            for (int r = 0; r < n_ranges; r++) {
                        for (int m = range[2 * r]; m < range[2 * r + 1]; m++) {
                            int t = nl->cell_items[m];
                            double d[3] = {nl->center[t][0] - cs[0], nl->center[t][1] - cs[1], nl->center[t][2] - cs[2]};
                            tn_box_min_image(box, d);
                            if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] >= r_list2 || t == s) continue;
                            int node_t = nl->segment_node[t];
                            if (sys->tube[node_t] == sys->tube[node_s] &&
                                tn_system_index_distance(sys, node_t, node_s) <= nl->n_exclude)
                                continue;
                            if (!row_push(buf, t)) break;
                        }
            }
            if (seg_gid) sort_row_by(buf->items + row_start, (int)(buf->n - row_start), seg_gid);
            else sort_row(buf->items + row_start, (int)(buf->n - row_start));
            nl->row_count[s] = (int)(buf->n - row_start);
        }
        if (!buf->ok) {
#pragma omp atomic write
            failed = TN_ERR_NOMEM;
        }
    }
    if (failed != TN_OK) return tn_error(failed, "neighbour list: out of memory for the pairs of %d segments", ns);
    nl->offset[0] = 0;
    for (int s = 0; s < ns; s++) nl->offset[s + 1] = nl->offset[s] + nl->row_count[s];
    TN_TRY(tn_reserve((void **)&nl->partner, &nl->cap_partners, (size_t)nl->offset[ns] + 1, sizeof(int),
                      "neighbour pairs"));
    for (int t = 0; t < threads; t++) {
        const row_buffer *buf = &nl->rows[t];
        if (buf->n > 0) /* (an empty buffer may have no storage) */
            memcpy(nl->partner + nl->offset[buf->first], buf->items, buf->n * sizeof *buf->items);
    }
    nl->n_nodes_built = n;
    nl->n_builds++;
    nl->step_built = sys->step;
    return TN_OK;
}

typedef struct {
    const tn_neigh *nl;
    const tn_system *sys;
    int moved;
} displacement_check;

static void check_displacements(void *arg, int lo, int hi)
{
    displacement_check *c = arg;
    const double limit2 = 0.25 * c->nl->skin * c->nl->skin;
    int moved = 0;
    for (int i = lo; i < hi; i++) {
        double u[3];
        tn_system_unwrapped(c->sys, i, u);
        double d2 = 0.0;
        for (int a = 0; a < 3; a++) {
            double d = u[a] - c->nl->reference[i][a];
            d2 += d * d;
        }
        moved |= d2 > limit2;
    }
    if (moved) {
#pragma omp atomic write
        c->moved = 1;
    }
}

int tn_neigh_needs_build(const tn_neigh *nl, const tn_system *sys)
{
    int n = sys->n_nodes + sys->n_ghost;
    if (nl->n_builds == 0 || n != nl->n_nodes_built) return 1;
    displacement_check c = {nl, sys, 0};
    tn_parallel_ranges(n, TN_PAR_MIN_STREAM, check_displacements, &c);
    return c.moved;
}

tn_status tn_neigh_update(tn_neigh *nl, tn_system *sys, int *rebuilt)
{
    const int need = tn_neigh_needs_build(nl, sys);
    if (rebuilt) *rebuilt = need;
    return need ? tn_neigh_build(nl, sys) : TN_OK;
}
