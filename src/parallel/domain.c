#include "parallel/domain.h"
#include "core/error.h"
#include "core/util.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef TUBENET_HAVE_MPI
#include <mpi.h>
#endif

/* A node as it travels (migration, ghosts, scatter and gather). */
typedef struct {
    long gid, prev_gid, next_gid; /* -1: none */
    double pos[3], vel[3], force[3], mass, length0, node_energy;
    int image[3], tube, k, type, buckled;
} node_rec;

/* A CL as it travels, with its index in the sample's CL list. */
typedef struct {
    tn_crosslink cl;
    long index;
} cl_rec;

/* What a ghost gets every step, and what it sends back. */
typedef struct {
    double pos[3];
    int image[3];
} forward_rec;

struct tn_domain {
    tn_comm comm;
    double ghost_width, list_range;
    int dims[3], coord[3];
    double *cut[3];         /* (dims[a] + 1) the slab boundaries along each axis, box fractions */
    int balance;            /* move the cuts at each exchange to even out the estimated work */
    long *tube_first;       /* (n_tubes) gid of the first node of each tube */
    long *prev_gid, *next_gid; /* (local nodes) of the last exchange */
    size_t cap_links;
    long *cl_index;         /* (local CLs) index in the sample's CL list */
    size_t cap_cl_index;
    /* the ghost exchange: to rank r go owned nodes send_node[send_off[r] .. send_off[r + 1]); from rank r
     * come the ghosts recv_node[recv_off[r] .. recv_off[r + 1]) (local indices) */
    int *send_off, *recv_off;   /* (size + 1) */
    int *send_node, *recv_node;
    size_t cap_send, cap_recv;
    void *buf_send, *buf_recv;
    size_t cap_buf_send, cap_buf_recv;
    tn_domain_stats stats;
    long generation;        /* counts the exchanges, forwards and reverses */
    tn_system whole;        /* of tn_domain_whole */
    long whole_generation;  /* generation of `whole`, -1: none */
};

double tn_domain_ghost_width(double list_range, double longest_rest_length)
{
    return list_range + 3.0 * 1.25 * longest_rest_length;
}

/* Ghost volume per process of a grid (axes cut into one piece add none). */
static double ghost_volume(const tn_box *box, const int dims[3], double w)
{
    double with = 1.0, without = 1.0;
    for (int a = 0; a < 3; a++) {
        double side = box->length[a] / dims[a];
        with *= side + (dims[a] > 1 ? 2.0 * w : 0.0);
        without *= side;
    }
    return with - without;
}

void tn_domain_choose_grid(const tn_box *box, int n, double ghost_width, int dims[3])
{
    dims[0] = n, dims[1] = dims[2] = 1;
    double best = INFINITY;
    for (int px = 1; px <= n; px++) {
        if (n % px) continue;
        for (int py = 1; py <= n / px; py++) {
            if ((n / px) % py) continue;
            int d[3] = {px, py, n / px / py};
            double v = ghost_volume(box, d, ghost_width);
            if (v < best * (1.0 - 1e-12)) { /* ties: the first found (more pieces along x) */
                best = v;
                memcpy(dims, d, sizeof d);
            }
        }
    }
}

tn_status tn_domain_create(const tn_comm *comm, double list_range, double longest_rest_length, tn_domain **out)
{
    const double ghost_width = tn_domain_ghost_width(list_range, longest_rest_length);
    if (!(list_range > 0.0) || !(longest_rest_length >= 0.0) || !isfinite(ghost_width))
        return tn_error(TN_ERR_INPUT, "domain: list range %g A must be positive and the longest rest length %g A >= 0",
                        list_range, longest_rest_length);
    tn_domain *d = calloc(1, sizeof *d);
    if (!d) return tn_error(TN_ERR_NOMEM, "domain");
    d->comm = *comm;
    d->ghost_width = ghost_width;
    d->list_range = list_range;
    d->stats.ghost_width = ghost_width;
    d->send_off = calloc((size_t)comm->size + 1, sizeof *d->send_off);
    d->recv_off = calloc((size_t)comm->size + 1, sizeof *d->recv_off);
    if (!d->send_off || !d->recv_off) {
        tn_domain_destroy(d);
        return tn_error(TN_ERR_NOMEM, "domain");
    }
    d->dims[0] = d->dims[1] = d->dims[2] = 1;
    d->whole_generation = -1;
    d->balance = 1;
    *out = d;
    return TN_OK;
}

void tn_domain_destroy(tn_domain *d)
{
    if (!d) return;
    free(d->tube_first);
    free(d->prev_gid);
    free(d->next_gid);
    free(d->cl_index);
    free(d->send_off);
    free(d->recv_off);
    free(d->send_node);
    free(d->recv_node);
    free(d->buf_send);
    free(d->buf_recv);
    tn_system_destroy(&d->whole);
    for (int a = 0; a < 3; a++) free(d->cut[a]);
    free(d);
}

const tn_comm *tn_domain_comm(const tn_domain *d) { return &d->comm; }

void tn_domain_set_balance(tn_domain *d, int on) { d->balance = on != 0; }

tn_domain_stats tn_domain_get_stats(const tn_domain *d) { return d->stats; }

/* Out of memory inside a collective step: the other processes wait in it, so the run ends here. */
_Noreturn static void fatal(const tn_domain *d, const char *what)
{
    fprintf(stderr, "tubenet (rank %d of %d): out of memory in the domain exchange (%s)\n", d->comm.rank, d->comm.size,
            what);
    tn_comm_abort(&d->comm, 3);
}

static void *grow(const tn_domain *d, void **buf, size_t *cap, size_t bytes, const char *what)
{
    if (bytes > *cap) {
        size_t c = *cap ? *cap : 4096;
        while (c < bytes) c *= 2;
        void *g = realloc(*buf, c);
        if (!g) fatal(d, what);
        *buf = g;
        *cap = c;
    }
    return *buf;
}

/* ---- the grid ---- */

/* The slabs along axis a: slab c spans the box fractions cut[a][c] .. cut[a][c + 1] (0 and 1 at the ends). */

/* The slab holding the box fraction f (clamped to the first and last). */
static int slab_of(const tn_domain *d, int a, double f)
{
    const double *cut = d->cut[a];
    int lo = 0, hi = d->dims[a] - 1;
    while (lo < hi) { /* the last slab c with cut[c] <= f */
        int mid = (lo + hi + 1) / 2;
        if (cut[mid] <= f) lo = mid;
        else hi = mid - 1;
    }
    return lo;
}

static double fraction(const tn_box *box, int a, double x) { return (x - box->lo[a]) * box->inv_length[a]; }

static int rank_of(const tn_domain *d, const tn_box *box, const double x[3])
{
    int c[3];
    for (int a = 0; a < 3; a++) c[a] = slab_of(d, a, fraction(box, a, x[a]));
    return (c[2] * d->dims[1] + c[1]) * d->dims[0] + c[0];
}

/* The slabs along axis a that lie within w of x (periodic: wrapped, each once). */
static int axis_recipients(const tn_domain *d, const tn_box *box, int a, double w, double x, int *out)
{
    const int dims = d->dims[a];
    const double f_lo = fraction(box, a, x - w), f_hi = fraction(box, a, x + w);
    int n = 0;
    if (!box->periodic[a]) {
        for (int c = slab_of(d, a, f_lo), c_hi = slab_of(d, a, f_hi); c <= c_hi; c++) out[n++] = c;
        return n;
    }
    /* walk the slabs of the unwrapped axis from the one holding f_lo until one starts beyond f_hi */
    double turn = floor(f_lo);
    int c = slab_of(d, a, f_lo - turn);
    while (n < dims) {
        out[n++] = c;
        if (++c == dims) c = 0, turn += 1.0;
        if (turn + d->cut[a][c] > f_hi) break;
    }
    return n;
}

/* Distance from x to this process's sub-domain [A] (periodic axes: the nearest image). */
static double distance_to_domain(const tn_domain *d, const tn_box *box, const double x[3])
{
    double d2 = 0.0;
    for (int a = 0; a < 3; a++) {
        const int c = d->coord[a];
        const double L = box->length[a], side = (d->cut[a][c + 1] - d->cut[a][c]) * L;
        double lo = box->lo[a] + d->cut[a][c] * L, hi = lo + side, g;
        if (!box->periodic[a]) {
            if (c == 0) lo = -INFINITY;
            if (c == d->dims[a] - 1) hi = INFINITY;
            g = x[a] < lo ? lo - x[a] : (x[a] > hi ? x[a] - hi : 0.0);
        } else if (d->dims[a] == 1) {
            g = 0.0;
        } else {
            double u = x[a] - lo; /* to [0, L) from the sub-domain's lower face */
            u -= L * floor(u * box->inv_length[a]);
            g = u <= side ? 0.0 : fmin(u - side, L - u);
        }
        d2 += g * g;
    }
    return sqrt(d2);
}

/* Equal slabs along every axis. */
static void uniform_cuts(tn_domain *d)
{
    for (int a = 0; a < 3; a++) {
        free(d->cut[a]);
        d->cut[a] = malloc(((size_t)d->dims[a] + 1) * sizeof *d->cut[a]);
        if (!d->cut[a]) fatal(d, "the grid");
        for (int c = 0; c <= d->dims[a]; c++) d->cut[a][c] = (double)c / d->dims[a];
        d->cut[a][d->dims[a]] = 1.0;
    }
}

/* ---- records ---- */

/* Node i of sys with the gids of its tube neighbours. */
static node_rec make_record(const tn_system *sys, int i, long prev_gid, long next_gid)
{
    node_rec r;
    memset(&r, 0, sizeof r);
    r.gid = sys->gid[i];
    r.prev_gid = prev_gid;
    r.next_gid = next_gid;
    for (int a = 0; a < 3; a++) {
        r.pos[a] = sys->pos[i][a];
        r.vel[a] = sys->vel[i][a];
        r.force[a] = sys->force[i][a];
        r.image[a] = sys->image[i][a];
    }
    r.mass = sys->mass[i];
    r.length0 = sys->length0[i];
    r.node_energy = sys->node_energy[i];
    r.tube = sys->tube[i];
    r.k = sys->k[i];
    r.type = sys->type[i];
    r.buckled = sys->buckled[i];
    return r;
}

static node_rec pack_node(const tn_domain *d, const tn_system *sys, int i)
{
    return make_record(sys, i, d->prev_gid[i], d->next_gid[i]);
}

/* Record r into node i of sys (its links are the caller's). */
static void store_record(tn_system *sys, int i, const node_rec *r)
{
    sys->gid[i] = r->gid;
    for (int a = 0; a < 3; a++) {
        sys->pos[i][a] = r->pos[a];
        sys->vel[i][a] = r->vel[a];
        sys->image[i][a] = r->image[a];
        sys->force[i][a] = r->force[a];
    }
    sys->mass[i] = r->mass;
    sys->length0[i] = r->length0;
    sys->tube[i] = r->tube;
    sys->k[i] = r->k;
    sys->type[i] = r->type;
    sys->buckled[i] = (unsigned char)r->buckled;
    sys->node_energy[i] = r->node_energy;
}

static void unpack_node(tn_domain *d, tn_system *sys, int i, const node_rec *r)
{
    store_record(sys, i, r);
    d->prev_gid[i] = r->prev_gid;
    d->next_gid[i] = r->next_gid;
}

static int compare_node_gid(const void *a, const void *b)
{
    const node_rec *x = a, *y = b;
    return (x->gid > y->gid) - (x->gid < y->gid);
}

static int compare_cl_index(const void *a, const void *b)
{
    const cl_rec *x = a, *y = b;
    return (x->index > y->index) - (x->index < y->index);
}

static void reserve_links(tn_domain *d, int n)
{
    if ((size_t)n > d->cap_links) {
        size_t c = (size_t)n + (size_t)n / 2 + 64;
        long *p = realloc(d->prev_gid, c * sizeof *p), *q = p ? realloc(d->next_gid, c * sizeof *q) : NULL;
        if (!p || !q) fatal(d, "node links");
        d->prev_gid = p;
        d->next_gid = q;
        d->cap_links = c;
    }
}

/* prev/next of every local node from the gids of its tube neighbours (-1 where that node is not here). */
typedef struct {
    const tn_domain *d;
    tn_system *sys;
} link_pass;

static void link_range(void *arg, int lo, int hi)
{
    const link_pass *l = arg;
    for (int i = lo; i < hi; i++) {
        l->sys->prev[i] = l->d->prev_gid[i] >= 0 ? tn_system_local_index(l->sys, l->d->prev_gid[i]) : -1;
        l->sys->next[i] = l->d->next_gid[i] >= 0 ? tn_system_local_index(l->sys, l->d->next_gid[i]) : -1;
    }
}

static void link_nodes(tn_domain *d, tn_system *sys)
{
    link_pass l = {d, sys};
    tn_parallel_ranges(sys->n_nodes + sys->n_ghost, TN_PAR_MIN_NODES, link_range, &l);
}

/* Replaces the local CL list by recs[0..n) (sorted here by their index in the sample). */
static void set_crosslinks(tn_domain *d, tn_system *sys, cl_rec *recs, int n)
{
    qsort(recs, (size_t)n, sizeof *recs, compare_cl_index);
    tn_crosslink_set *set = &sys->crosslinks;
    if (n > set->cap) {
        tn_crosslink *g = realloc(set->items, (size_t)n * sizeof *g);
        if (!g) fatal(d, "cross-links");
        set->items = g;
        set->cap = n;
    }
    grow(d, (void **)&d->cl_index, &d->cap_cl_index, (size_t)n * sizeof *d->cl_index, "cross-links");
    set->n = n;
    set->n_broken = 0;
    for (int m = 0; m < n; m++) {
        set->items[m] = recs[m].cl;
        d->cl_index[m] = recs[m].index;
        set->n_broken += recs[m].cl.broken != 0;
    }
}

/* ---- communication (with one process: copies) ---- */

/* Every process sends send_count[r] bytes from send + send_disp[r] to rank r; returns the number of bytes
 * received, from rank r recv_count[r] of them at *recv + recv_off[r] (*recv grown). */
static size_t all_to_all(tn_domain *d, const char *send, const size_t *send_count, const size_t *send_disp,
                         size_t *recv_count, size_t *recv_off, void **recv, size_t *cap_recv)
{
    const int P = d->comm.size;
#ifdef TUBENET_HAVE_MPI
    if (P > 1) {
        long *sc = malloc((size_t)P * sizeof *sc), *rc = malloc((size_t)P * sizeof *rc);
        int *si = malloc((size_t)P * sizeof *si), *ri = malloc((size_t)P * sizeof *ri);
        int *sd = malloc((size_t)P * sizeof *sd), *rd = malloc((size_t)P * sizeof *rd);
        if (!sc || !rc || !si || !ri || !sd || !rd) fatal(d, "counts");
        for (int r = 0; r < P; r++) sc[r] = (long)send_count[r];
        MPI_Alltoall(sc, 1, MPI_LONG, rc, 1, MPI_LONG, MPI_COMM_WORLD);
        size_t total = 0;
        for (int r = 0; r < P; r++) {
            recv_count[r] = (size_t)rc[r];
            recv_off[r] = total;
            total += recv_count[r];
            if (send_disp[r] + send_count[r] > 0x7fffffffu || total > 0x7fffffffu) fatal(d, "a message over 2 GiB");
            si[r] = (int)send_count[r];
            sd[r] = (int)send_disp[r];
            ri[r] = (int)recv_count[r];
            rd[r] = (int)recv_off[r];
        }
        grow(d, recv, cap_recv, total + 1, "receive buffer");
        MPI_Alltoallv(send, si, sd, MPI_BYTE, *recv, ri, rd, MPI_BYTE, MPI_COMM_WORLD);
        free(sc), free(rc), free(si), free(ri), free(sd), free(rd);
        return total;
    }
#endif
    (void)P;
    recv_count[0] = send_count[0];
    recv_off[0] = 0;
    grow(d, recv, cap_recv, send_count[0] + 1, "receive buffer");
    if (send_count[0]) memcpy(*recv, send + send_disp[0], send_count[0]);
    return send_count[0];
}

/* Sends bytes_per_item for each entry of the lists to_rank (offsets to_off) and receives into the lists
 * from_rank (offsets from_off): point to point with the processes that have entries. */
static void exchange_items(tn_domain *d, const int *to_off, const int *from_off, const void *send, void *recv,
                           size_t item, int tag)
{
#ifdef TUBENET_HAVE_MPI
    const int P = d->comm.size;
    MPI_Request *req = malloc(2 * (size_t)P * sizeof *req);
    if (!req) fatal(d, "requests");
    int nr = 0;
    for (int r = 0; r < P; r++)
        if (from_off[r + 1] > from_off[r])
            MPI_Irecv((char *)recv + (size_t)from_off[r] * item, (int)((size_t)(from_off[r + 1] - from_off[r]) * item),
                      MPI_BYTE, r, tag, MPI_COMM_WORLD, &req[nr++]);
    for (int r = 0; r < P; r++)
        if (to_off[r + 1] > to_off[r])
            MPI_Isend((const char *)send + (size_t)to_off[r] * item, (int)((size_t)(to_off[r + 1] - to_off[r]) * item),
                      MPI_BYTE, r, tag, MPI_COMM_WORLD, &req[nr++]);
    MPI_Waitall(nr, req, MPI_STATUSES_IGNORE);
    free(req);
#else
    (void)d, (void)to_off, (void)from_off, (void)send, (void)recv, (void)item, (void)tag;
#endif
}

/* Record counts and offsets of each rank's block into byte counts and displacements (in place). */
static void to_bytes(int P, size_t *count, size_t *off, size_t item)
{
    for (int r = 0; r < P; r++) {
        count[r] *= item;
        off[r] *= item;
    }
}

/* Items 0 .. n-1 grouped by destination rank dest[i]: count[r] items go to rank r, their block starts at
 * off[r], and item i takes place slot[i] of the grouped order (the items of one rank keep their order). */
static void group_by_destination(int P, int *dest, int n, size_t *count, size_t *off, int *slot) /* dest not
    const: gcc 12 takes a const pointer to malloc'ed memory filled in a loop for a read of uninitialised data */
{
    memset(count, 0, (size_t)P * sizeof *count);
    for (int i = 0; i < n; i++) count[dest[i]]++;
    size_t o = 0;
    for (int r = 0; r < P; r++) {
        off[r] = o;
        o += count[r];
    }
    for (int i = 0; i < n; i++) slot[i] = (int)off[dest[i]]++;
    for (int r = 0; r < P; r++) off[r] -= count[r];
}

/* ---- exchange ---- */

/* Migration: owned nodes outside the sub-domain, with the CLs whose first segment they start, to their
 * owners; owned nodes sorted by gid. */
static void migrate(tn_domain *d, tn_system *sys)
{
    const int P = d->comm.size, me = d->comm.rank, n = sys->n_nodes;
    tn_crosslink_set *set = &sys->crosslinks;
    size_t *count = calloc((size_t)P * 4, sizeof *count);
    int *dest = malloc(((size_t)n + 1) * sizeof *dest);
    int *slot = malloc(((size_t)(n > set->n ? n : set->n) + 1) * sizeof *slot);
    if (!count || !dest || !slot) fatal(d, "migration");
    size_t *recv_count = count + P, *recv_off = count + 2 * P, *off = count + 3 * P;
    long moved = 0;
    for (int i = 0; i < n; i++) {
        dest[i] = rank_of(d, &sys->box, sys->pos[i]);
        moved += dest[i] != me;
    }
    /* nodes, grouped by destination (own ones included: they are kept in place of a copy) */
    node_rec *send = malloc(((size_t)n + 1) * sizeof *send);
    if (!send) fatal(d, "migration");
    group_by_destination(P, dest, n, count, off, slot);
    for (int i = 0; i < n; i++) send[slot[i]] = pack_node(d, sys, i);
    node_rec *kept = NULL, *recv = NULL;
    size_t cap_recv = 0, n_kept = count[me];
    kept = malloc((n_kept + 1) * sizeof *kept);
    if (!kept) fatal(d, "migration");
    memcpy(kept, send + off[me], n_kept * sizeof *kept);
    count[me] = 0;
    to_bytes(P, count, off, sizeof(node_rec));
    size_t got = all_to_all(d, (const char *)send, count, off, recv_count, recv_off, (void **)&recv, &cap_recv) /
                 sizeof(node_rec);
    free(send);
    /* the CLs go where the first node of their first segment goes */
    int *cl_dest = malloc(((size_t)set->n + 1) * sizeof *cl_dest);
    cl_rec *cl_send = malloc(((size_t)set->n + 1) * sizeof *cl_send);
    if (!cl_dest || !cl_send) fatal(d, "migration");
    for (int m = 0; m < set->n; m++) {
        int i = tn_system_local_index(sys, set->items[m].seg1_gid);
        cl_dest[m] = i >= 0 && i < n ? dest[i] : me;
    }
    group_by_destination(P, cl_dest, set->n, count, off, slot);
    for (int m = 0; m < set->n; m++) cl_send[slot[m]] = (cl_rec){set->items[m], d->cl_index[m]};
    free(slot);
    size_t n_cl_kept = count[me];
    cl_rec *cl_recv = NULL;
    size_t cap_cl_recv = 0;
    cl_rec *cl_kept = malloc((n_cl_kept + 1) * sizeof *cl_kept);
    if (!cl_kept) fatal(d, "migration");
    memcpy(cl_kept, cl_send + off[me], n_cl_kept * sizeof *cl_kept);
    count[me] = 0;
    to_bytes(P, count, off, sizeof(cl_rec));
    size_t cl_got = all_to_all(d, (const char *)cl_send, count, off, recv_count, recv_off, (void **)&cl_recv,
                               &cap_cl_recv) / sizeof(cl_rec);
    free(cl_send);
    free(cl_dest);
    free(dest);
    /* the owned nodes anew, sorted by gid */
    size_t total = n_kept + got;
    node_rec *all = realloc(kept, (total + 1) * sizeof *all);
    if (!all) fatal(d, "migration");
    if (got) memcpy(all + n_kept, recv, got * sizeof *all);
    free(recv);
    qsort(all, total, sizeof *all, compare_node_gid);
    if (tn_system_reserve_nodes(sys, (int)total) != TN_OK) fatal(d, "nodes");
    reserve_links(d, (int)total);
    sys->n_nodes = (int)total;
    sys->n_ghost = 0;
    for (size_t j = 0; j < total; j++) unpack_node(d, sys, (int)j, &all[j]);
    free(all);
    cl_rec *cls = realloc(cl_kept, (n_cl_kept + cl_got + 1) * sizeof *cls);
    if (!cls) fatal(d, "migration");
    if (cl_got) memcpy(cls + n_cl_kept, cl_recv, cl_got * sizeof *cls);
    free(cl_recv);
    set_crosslinks(d, sys, cls, (int)(n_cl_kept + cl_got));
    free(cls);
    free(count);
    d->stats.migrated += moved;
}

typedef struct {
    long gid;
    int slot; /* position in the receive order */
} gid_slot;

static int compare_gid_slot(const void *a, const void *b)
{
    const gid_slot *x = a, *y = b;
    return (x->gid > y->gid) - (x->gid < y->gid);
}

/* Ghosts: every owned node to each other process whose sub-domain lies within w of it. */
static void build_ghosts(tn_domain *d, tn_system *sys)
{
    const int P = d->comm.size, me = d->comm.rank, n = sys->n_nodes;
    const double w = d->ghost_width;
    size_t *count = calloc((size_t)P * 3, sizeof *count);
    if (!count) fatal(d, "ghosts");
    size_t *recv_count = count + P, *recv_off = count + 2 * P;
    int *cx = malloc(((size_t)d->dims[0] + d->dims[1] + d->dims[2]) * sizeof *cx), *cy = cx + d->dims[0], *cz = cy + d->dims[1];
    if (!cx) fatal(d, "ghosts");
    /* pass 1: counts; pass 2: the lists */
    for (int pass = 0; pass < 2; pass++) {
        if (pass == 1) {
            d->send_off[0] = 0;
            for (int r = 0; r < P; r++) d->send_off[r + 1] = d->send_off[r] + (int)count[r];
            grow(d, (void **)&d->send_node, &d->cap_send, ((size_t)d->send_off[P] + 1) * sizeof(int), "ghost lists");
            memset(count, 0, (size_t)P * sizeof *count);
        }
        for (int i = 0; i < n; i++) {
            const int nx = axis_recipients(d, &sys->box, 0, w, sys->pos[i][0], cx);
            const int ny = axis_recipients(d, &sys->box, 1, w, sys->pos[i][1], cy);
            const int nz = axis_recipients(d, &sys->box, 2, w, sys->pos[i][2], cz);
            for (int z = 0; z < nz; z++)
                for (int y = 0; y < ny; y++)
                    for (int x = 0; x < nx; x++) {
                        const int r = (cz[z] * d->dims[1] + cy[y]) * d->dims[0] + cx[x];
                        if (r == me) continue;
                        if (pass == 1) d->send_node[d->send_off[r] + (int)count[r]] = i;
                        count[r]++;
                    }
        }
    }
    free(cx);
    /* the records, in the order of the lists */
    const size_t n_send = (size_t)d->send_off[P];
    node_rec *send = malloc((n_send + 1) * sizeof *send);
    if (!send) fatal(d, "ghosts");
    for (size_t j = 0; j < n_send; j++) send[j] = pack_node(d, sys, d->send_node[j]);
    size_t *disp = calloc((size_t)P + 1, sizeof *disp);
    if (!disp) fatal(d, "ghosts");
    for (int r = 0; r < P; r++) disp[r] = (size_t)d->send_off[r];
    to_bytes(P, count, disp, sizeof(node_rec));
    node_rec *recv = NULL;
    size_t cap_recv = 0;
    const size_t got = all_to_all(d, (const char *)send, count, disp, recv_count, recv_off, (void **)&recv, &cap_recv) /
                       sizeof(node_rec);
    free(disp);
    free(send);
    d->recv_off[0] = 0;
    for (int r = 0; r < P; r++) d->recv_off[r + 1] = d->recv_off[r] + (int)(recv_count[r] / sizeof(node_rec));
    /* ghosts sorted by gid after the owned nodes; recv_node maps the receive order to them */
    gid_slot *order = malloc((got + 1) * sizeof *order);
    grow(d, (void **)&d->recv_node, &d->cap_recv, (got + 1) * sizeof(int), "ghost lists");
    if (!order) fatal(d, "ghosts");
    for (size_t j = 0; j < got; j++) order[j] = (gid_slot){recv[j].gid, (int)j};
    qsort(order, got, sizeof *order, compare_gid_slot);
    if (tn_system_reserve_nodes(sys, n + (int)got) != TN_OK) fatal(d, "ghost nodes");
    reserve_links(d, n + (int)got);
    for (size_t g = 0; g < got; g++) {
        const int local = n + (int)g;
        d->recv_node[order[g].slot] = local;
        unpack_node(d, sys, local, &recv[order[g].slot]);
    }
    sys->n_ghost = (int)got;
    free(order);
    free(recv);
    free(count);
    int peers = 0;
    for (int r = 0; r < P; r++)
        peers += d->send_off[r + 1] > d->send_off[r] || d->recv_off[r + 1] > d->recv_off[r];
    d->stats.peers = peers;
    d->stats.forward_bytes = (long)n_send * (long)sizeof(forward_rec);
    d->stats.reverse_bytes = (long)got * 3L * (long)sizeof(double);
}

/* Load balance: the cuts along each split axis at the quantiles of the estimated work of the nodes. A node's
 * work is a fixed part (about 8 partner reads of the vdW scan) plus its list row, estimated from the nodes
 * in the 3 x 3 x 3 cells around it: cells of half the list range (smaller where the ghost width needs) make
 * a block of about the list sphere's volume (4.19 r^3), so the row is count x 4.19 r^3 / (27 c^3). The
 * estimate reads positions only, all within the halo of the current sub-domain (the block reaches
 * 2 sqrt(3) c <= w from a node), so the cuts are a function of the state alone: a resumed run cuts as the
 * run that wrote its checkpoint. */
static void balance_cuts(tn_domain *d, const tn_system *sys)
{
    const tn_box *box = &sys->box;
    const int n = sys->n_nodes, n_all = n + sys->n_ghost;
    const double r = d->list_range, c = fmin(0.5 * r, d->ghost_width / 3.5);
    int nc[3];
    for (int a = 0; a < 3; a++) {
        double cells = ceil(box->length[a] / c);
        nc[a] = cells < 1 ? 1 : (cells > 4096 ? 4096 : (int)cells);
    }
    while ((size_t)nc[0] * nc[1] * nc[2] > ((size_t)1 << 24)) { /* at most 16 M cells (64 MiB of counts) */
        int widest = nc[0] >= nc[1] && nc[0] >= nc[2] ? 0 : (nc[1] >= nc[2] ? 1 : 2);
        nc[widest] = (nc[widest] + 1) / 2;
    }
    double cell_volume = 1.0;
    for (int a = 0; a < 3; a++) cell_volume *= box->length[a] / nc[a];
    const double per_neighbour = 4.0 * 4.19 * r * r * r / (27.0 * cell_volume); /* x 4: integer work units */
    const size_t cells = (size_t)nc[0] * nc[1] * nc[2];
    int *count = calloc(cells, sizeof *count);
    int *cell = malloc(((size_t)n_all + 1) * sizeof *cell);
    enum { BINS = 256 }; /* histogram bins per slab */
    size_t offset[4] = {0};
    for (int a = 0; a < 3; a++) offset[a + 1] = offset[a] + (d->dims[a] > 1 ? (size_t)BINS * d->dims[a] : 0);
    long *hist = calloc(offset[3] + 1, sizeof *hist);
    if (!count || !cell || !hist) fatal(d, "load balance");
    for (int i = 0; i < n_all; i++) {
        int idx[3];
        for (int a = 0; a < 3; a++) {
            int x = (int)floor(fraction(box, a, sys->pos[i][a]) * nc[a]);
            idx[a] = x < 0 ? 0 : (x >= nc[a] ? nc[a] - 1 : x);
        }
        cell[i] = (idx[2] * nc[1] + idx[1]) * nc[0] + idx[0];
        count[cell[i]]++;
    }
    for (int i = 0; i < n; i++) {
        const int cx = cell[i] % nc[0], cy = (cell[i] / nc[0]) % nc[1], cz = cell[i] / (nc[0] * nc[1]);
        int xs[3], ys[3], zs[3];
        const int kx = tn_cell_neighbours(cx, nc[0], box->periodic[0], 1, xs);
        const int ky = tn_cell_neighbours(cy, nc[1], box->periodic[1], 1, ys);
        const int kz = tn_cell_neighbours(cz, nc[2], box->periodic[2], 1, zs);
        long around = 0;
        for (int z = 0; z < kz; z++)
            for (int y = 0; y < ky; y++)
                for (int x = 0; x < kx; x++) around += count[(zs[z] * nc[1] + ys[y]) * nc[0] + xs[x]];
        const long work = (long)(32.0 + per_neighbour * (double)around + 0.5);
        for (int a = 0; a < 3; a++) {
            if (d->dims[a] == 1) continue;
            const int bins = BINS * d->dims[a];
            int b = (int)floor(fraction(box, a, sys->pos[i][a]) * bins);
            hist[offset[a] + (size_t)(b < 0 ? 0 : (b >= bins ? bins - 1 : b))] += work;
        }
    }
    free(count);
    free(cell);
    tn_comm_sum_longs(&d->comm, hist, (int)offset[3]);
    for (int a = 0; a < 3; a++) {
        if (d->dims[a] == 1) continue;
        const long *h = hist + offset[a];
        const int bins = BINS * d->dims[a];
        long total = 0;
        for (int b = 0; b < bins; b++) total += h[b];
        if (total <= 0) continue;
        long cum = 0;
        int b = 0;
        for (int j = 1; j < d->dims[a]; j++) { /* the fraction where the work so far reaches j / dims of it */
            const double target = (double)total * j / d->dims[a];
            while (b < bins - 1 && (double)(cum + h[b]) < target) cum += h[b++];
            double f = (b + (h[b] > 0 ? (target - (double)cum) / (double)h[b] : 0.0)) / bins;
            const double floor_f = d->cut[a][j - 1] + 1e-6; /* slabs stay ordered and not empty */
            d->cut[a][j] = f > floor_f ? (f < 1.0 - 1e-6 * (d->dims[a] - j) ? f : 1.0 - 1e-6 * (d->dims[a] - j)) : floor_f;
        }
    }
    free(hist);
}

static void set_coord(tn_domain *d)
{
    const int r = d->comm.rank;
    d->coord[0] = r % d->dims[0];
    d->coord[1] = (r / d->dims[0]) % d->dims[1];
    d->coord[2] = r / (d->dims[0] * d->dims[1]);
}

/* The ghosts of the owned nodes, the tube links of every local node, the statistics and the halo check. */
static tn_status ghosts_anew(tn_domain *d, tn_system *sys)
{
    build_ghosts(d, sys);
    link_nodes(d, sys);
    d->stats.owned = sys->n_nodes;
    d->stats.ghosts = sys->n_ghost;
    d->stats.exchanges++;
    return tn_domain_check_halo(d, sys);
}

tn_status tn_domain_exchange(tn_domain *d, tn_system *sys)
{
    d->generation++;
    if (d->comm.size == 1) { /* the serial layout, untouched */
        sys->n_ghost = 0;
        return TN_OK;
    }
    if (d->balance) { /* from the nodes and the ghosts of the last exchange, all at their current positions (the
                       * estimate is then the same whatever the layout: a resumed run cuts where the original did) */
        TN_TRY(tn_domain_forward(d, sys));
        balance_cuts(d, sys);
    }
    sys->n_ghost = 0;
    migrate(d, sys);
    return ghosts_anew(d, sys);
}

tn_status tn_domain_check_halo(const tn_domain *d, const tn_system *sys)
{
    if (d->comm.size == 1) return TN_OK;
    const int n = sys->n_nodes + sys->n_ghost;
    double longest = 0.0;
    for (int i = 0; i < n; i++) {
        const int j = sys->next[i];
        if (j < 0) continue;
        double v[3] = {sys->pos[j][0] - sys->pos[i][0], sys->pos[j][1] - sys->pos[i][1], sys->pos[j][2] - sys->pos[i][2]};
        tn_box_min_image(&sys->box, v);
        longest = fmax(longest, sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
    }
    const double list_range = d->list_range;
    const double reach = list_range + 2.0 * longest;
    int bad = -1;
    for (int i = sys->n_nodes; i < n && bad < 0; i++) {
        const tn_tube *t = &sys->tubes[sys->tube[i]];
        const int has_prev = sys->k[i] > 0 || t->closed, has_next = sys->k[i] < t->n_nodes - 1 || t->closed;
        if ((has_prev && sys->prev[i] < 0) || (has_next && sys->next[i] < 0))
            if (distance_to_domain(d, &sys->box, sys->pos[i]) <= reach) bad = i;
    }
    for (int i = 0; i < sys->n_nodes && bad < 0; i++) { /* an owned node lacks a neighbour: w is below a segment */
        const tn_tube *t = &sys->tubes[sys->tube[i]];
        if (((sys->k[i] > 0 || t->closed) && sys->prev[i] < 0) || ((sys->k[i] < t->n_nodes - 1 || t->closed) && sys->next[i] < 0))
            bad = i;
    }
    tn_status st = TN_OK;
    if (bad >= 0)
        st = tn_error(TN_ERR_STATE,
                      "domain (rank %d, step %ld): the halo misses a tube neighbour of node %ld (tube %d, node %d of it), "
                      "%.4g A from the sub-domain, within the %.4g A the interactions reach: the ghost width %.4g A breaks "
                      "the ghost-width rule (segments stretched beyond 1.25 L0?)",
                      d->comm.rank, sys->step, sys->gid[bad], sys->tube[bad], sys->k[bad],
                      distance_to_domain(d, &sys->box, sys->pos[bad]), reach, d->ghost_width);
    if (tn_comm_any(&d->comm, bad >= 0) && st == TN_OK)
        st = tn_error(TN_ERR_STATE, "domain: another process found its halo too thin (see its message)");
    return st;
}

tn_status tn_domain_forward(tn_domain *d, tn_system *sys)
{
    d->generation++;
    if (d->comm.size == 1) return TN_OK;
    const int P = d->comm.size;
    const size_t n_send = (size_t)d->send_off[P], n_recv = (size_t)d->recv_off[P];
    forward_rec *send = grow(d, &d->buf_send, &d->cap_buf_send, (n_send + 1) * sizeof *send, "forward");
    forward_rec *recv = grow(d, &d->buf_recv, &d->cap_buf_recv, (n_recv + 1) * sizeof *recv, "forward");
    for (size_t j = 0; j < n_send; j++) {
        const int i = d->send_node[j];
        for (int a = 0; a < 3; a++) {
            send[j].pos[a] = sys->pos[i][a];
            send[j].image[a] = sys->image[i][a];
        }
    }
    exchange_items(d, d->send_off, d->recv_off, send, recv, sizeof *send, 11);
    for (size_t j = 0; j < n_recv; j++) {
        const int i = d->recv_node[j];
        for (int a = 0; a < 3; a++) {
            sys->pos[i][a] = recv[j].pos[a];
            sys->image[i][a] = recv[j].image[a];
        }
    }
    return TN_OK;
}

tn_status tn_domain_reverse(tn_domain *d, tn_system *sys, int node_energy)
{
    d->generation++;
    if (d->comm.size == 1) return TN_OK;
    const int P = d->comm.size, width = node_energy ? 4 : 3;
    const size_t n_send = (size_t)d->recv_off[P], n_recv = (size_t)d->send_off[P]; /* the ghost lists reversed */
    double *send = grow(d, &d->buf_send, &d->cap_buf_send, (n_send + 1) * width * sizeof(double), "reverse");
    double *recv = grow(d, &d->buf_recv, &d->cap_buf_recv, (n_recv + 1) * width * sizeof(double), "reverse");
    for (size_t j = 0; j < n_send; j++) {
        const int i = d->recv_node[j];
        for (int a = 0; a < 3; a++) send[j * width + a] = sys->force[i][a];
        if (node_energy) send[j * width + 3] = sys->node_energy[i];
    }
    exchange_items(d, d->recv_off, d->send_off, send, recv, (size_t)width * sizeof(double), 12);
    for (size_t j = 0; j < n_recv; j++) { /* in rank order, then list order: the same sums every run */
        const int i = d->send_node[j];
        for (int a = 0; a < 3; a++) sys->force[i][a] += recv[j * width + a];
        if (node_energy) sys->node_energy[i] += recv[j * width + 3];
    }
    const int n = sys->n_nodes + sys->n_ghost;
    for (int i = sys->n_nodes; i < n; i++) {
        for (int a = 0; a < 3; a++) sys->force[i][a] = 0.0;
        if (node_energy) sys->node_energy[i] = 0.0;
    }
    return TN_OK;
}

/* ---- scatter and gather ---- */

/* The sample's description, the same on every process: box, types, tube table, CL parameters. */
static void broadcast_header(tn_domain *d, const tn_system *global, tn_system *local)
{
    struct {
        tn_box box;
        int n_types, n_tubes;
        long step;
        double time;
    } h;
    memset(&h, 0, sizeof h);
    if (d->comm.rank == 0) {
        h.box = global->box;
        h.n_types = global->n_types;
        h.n_tubes = global->n_tubes;
        h.step = global->step;
        h.time = global->time;
    }
    tn_comm_broadcast(&d->comm, &h, sizeof h, 0);
    tn_system_init(local, &h.box);
    local->step = h.step;
    local->time = h.time;
    local->types = calloc((size_t)h.n_types + 1, sizeof *local->types);
    local->tubes = calloc((size_t)h.n_tubes + 1, sizeof *local->tubes);
    free(d->tube_first);
    d->tube_first = calloc((size_t)h.n_tubes + 1, sizeof *d->tube_first);
    if (!local->types || !local->tubes || !d->tube_first) fatal(d, "the sample's tables");
    local->n_types = h.n_types;
    local->cap_types = (size_t)h.n_types + 1;
    local->n_tubes = h.n_tubes;
    local->cap_tubes = (size_t)h.n_tubes + 1;
    if (d->comm.rank == 0) {
        memcpy(local->types, global->types, (size_t)h.n_types * sizeof *local->types);
        memcpy(local->tubes, global->tubes, (size_t)h.n_tubes * sizeof *local->tubes);
        local->crosslinks.n_params = global->crosslinks.n_params;
        memcpy(local->crosslinks.params, global->crosslinks.params, sizeof local->crosslinks.params);
        memcpy(local->crosslinks.names, global->crosslinks.names, sizeof local->crosslinks.names);
    }
    tn_comm_broadcast(&d->comm, local->types, (size_t)h.n_types * sizeof *local->types, 0);
    tn_comm_broadcast(&d->comm, local->tubes, (size_t)h.n_tubes * sizeof *local->tubes, 0);
    tn_comm_broadcast(&d->comm, &local->crosslinks.n_params, sizeof local->crosslinks.n_params, 0);
    tn_comm_broadcast(&d->comm, local->crosslinks.params, sizeof local->crosslinks.params, 0);
    tn_comm_broadcast(&d->comm, local->crosslinks.names, sizeof local->crosslinks.names, 0);
    for (int t = 0; t < h.n_tubes; t++) {
        d->tube_first[t] = local->tubes[t].first_node;
        if (d->comm.size > 1) local->tubes[t].first_node = -1; /* a tube's nodes are spread over the domains */
    }
}

tn_status tn_domain_scatter(tn_domain *d, const tn_system *global, tn_system *local)
{
    const int P = d->comm.size;
    int layout_ok = 1;
    if (d->comm.rank == 0) { /* gid == index and tubes contiguous: prev/next gids follow from the indices */
        if (global->n_ghost) layout_ok = 0;
        for (int i = 0; i < global->n_nodes && layout_ok; i++) layout_ok = global->gid[i] == i;
        for (int t = 0; t < global->n_tubes && layout_ok; t++) {
            const tn_tube *tb = &global->tubes[t];
            layout_ok = tb->gid == t && tb->first_node >= 0 && tb->first_node + tb->n_nodes <= global->n_nodes;
            for (int k = 0; k < tb->n_nodes && layout_ok; k++)
                layout_ok = global->tube[tb->first_node + k] == t && global->k[tb->first_node + k] == k;
        }
    }
    if (tn_comm_any(&d->comm, !layout_ok))
        return tn_error(TN_ERR_INPUT, "domain: the sample's node ids must be 0 .. N-1 and each tube a contiguous node "
                                      "range in order (as tubenet's readers and builders make them)");
    d->generation++; /* a gathered copy is of the state before */
    tn_system_destroy(local);
    broadcast_header(d, global, local);
    tn_domain_choose_grid(&local->box, P, d->ghost_width, d->dims);
    tn_comm_broadcast(&d->comm, d->dims, sizeof d->dims, 0);
    set_coord(d);
    uniform_cuts(d);
    memcpy(d->stats.dims, d->dims, sizeof d->dims);
    memcpy(d->stats.coord, d->coord, sizeof d->coord);
    /* rank 0 sends every node and CL to its owner */
    size_t *count = calloc((size_t)P * 4, sizeof *count);
    if (!count) fatal(d, "scatter");
    size_t *recv_count = count + P, *recv_off = count + 2 * P, *off = count + 3 * P;
    node_rec *send = NULL;
    cl_rec *cl_send = NULL;
    size_t n_cl_send = 0;
    int *dest = NULL, *slot = NULL;
    if (d->comm.rank == 0) {
        const int n = global->n_nodes;
        const int n_cl = global->crosslinks.n;
        send = malloc(((size_t)n + 1) * sizeof *send);
        dest = malloc(((size_t)n + 1) * sizeof *dest);
        slot = malloc(((size_t)(n > n_cl ? n : n_cl) + 1) * sizeof *slot);
        if (!send || !dest || !slot) fatal(d, "scatter");
        for (int i = 0; i < n; i++) dest[i] = rank_of(d, &global->box, global->pos[i]);
        group_by_destination(P, dest, n, count, off, slot);
        for (int i = 0; i < n; i++)
            send[slot[i]] = make_record(global, i, global->prev[i] >= 0 ? global->gid[global->prev[i]] : -1,
                                        global->next[i] >= 0 ? global->gid[global->next[i]] : -1);
        to_bytes(P, count, off, sizeof(node_rec));
    }
    node_rec *recv = NULL;
    size_t cap_recv = 0;
    size_t got = all_to_all(d, (const char *)send, count, off, recv_count, recv_off, (void **)&recv, &cap_recv) /
                 sizeof(node_rec);
    free(send);
    memset(count, 0, (size_t)P * sizeof *count);
    if (d->comm.rank == 0) {
        const tn_crosslink_set *set = &global->crosslinks;
        n_cl_send = (size_t)set->n;
        cl_send = malloc((n_cl_send + 1) * sizeof *cl_send);
        int *cd = malloc((n_cl_send + 1) * sizeof *cd);
        if (!cl_send || !cd) fatal(d, "scatter");
        for (int m = 0; m < set->n; m++) {
            const long g = set->items[m].seg1_gid;
            cd[m] = g >= 0 && g < global->n_nodes ? dest[g] : 0;
        }
        group_by_destination(P, cd, set->n, count, off, slot);
        for (int m = 0; m < set->n; m++) cl_send[slot[m]] = (cl_rec){set->items[m], m};
        to_bytes(P, count, off, sizeof(cl_rec));
        free(cd);
    } else {
        memset(off, 0, (size_t)P * sizeof *off);
    }
    free(dest);
    free(slot);
    cl_rec *cl_recv = NULL;
    size_t cap_cl = 0;
    size_t cl_got = all_to_all(d, (const char *)cl_send, count, off, recv_count, recv_off, (void **)&cl_recv, &cap_cl) /
                    sizeof(cl_rec);
    free(cl_send);
    free(count);
    qsort(recv, got, sizeof *recv, compare_node_gid);
    TN_TRY(tn_system_reserve_nodes(local, (int)got + 1));
    reserve_links(d, (int)got + 1);
    for (size_t j = 0; j < got; j++) unpack_node(d, local, (int)j, &recv[j]);
    local->n_nodes = (int)got;
    free(recv);
    set_crosslinks(d, local, cl_recv, (int)cl_got);
    free(cl_recv);
    return ghosts_anew(d, local);
}

tn_status tn_domain_gather(tn_domain *d, const tn_system *local, tn_system *global)
{
    const int P = d->comm.size, n = local->n_nodes;
    size_t *count = calloc((size_t)P * 4, sizeof *count);
    if (!count) fatal(d, "gather");
    size_t *recv_count = count + P, *recv_off = count + 2 * P, *disp = count + 3 * P; /* all zero */
    node_rec *send = malloc(((size_t)n + 1) * sizeof *send);
    if (!send) fatal(d, "gather");
    for (int i = 0; i < n; i++) send[i] = pack_node(d, local, i);
    count[0] = (size_t)n * sizeof *send;
    node_rec *recv = NULL;
    size_t cap = 0;
    /* everything to rank 0: an all-to-all whose only nonzero row is rank 0's column */
    size_t got = all_to_all(d, (const char *)send, count, disp, recv_count, recv_off, (void **)&recv, &cap) / sizeof(node_rec);
    free(send);
    const tn_crosslink_set *set = &local->crosslinks;
    cl_rec *cl_send = malloc(((size_t)set->n + 1) * sizeof *cl_send);
    if (!cl_send) fatal(d, "gather");
    for (int m = 0; m < set->n; m++) cl_send[m] = (cl_rec){set->items[m], d->cl_index[m]};
    memset(count, 0, (size_t)P * sizeof *count);
    count[0] = (size_t)set->n * sizeof *cl_send;
    cl_rec *cl_recv = NULL;
    size_t cap_cl = 0;
    size_t cl_got = all_to_all(d, (const char *)cl_send, count, disp, recv_count, recv_off, (void **)&cl_recv, &cap_cl) /
                    sizeof(cl_rec);
    free(cl_send);
    free(count);
    tn_status st = TN_OK;
    if (d->comm.rank == 0) {
        tn_system_destroy(global);
        tn_system_init(global, &local->box);
        global->step = local->step;
        global->time = local->time;
        global->types = malloc(((size_t)local->n_types + 1) * sizeof *global->types);
        global->tubes = malloc(((size_t)local->n_tubes + 1) * sizeof *global->tubes);
        if (!global->types || !global->tubes) fatal(d, "gather");
        memcpy(global->types, local->types, (size_t)local->n_types * sizeof *global->types);
        memcpy(global->tubes, local->tubes, (size_t)local->n_tubes * sizeof *global->tubes);
        global->n_types = local->n_types;
        global->cap_types = (size_t)local->n_types + 1;
        global->n_tubes = local->n_tubes;
        global->cap_tubes = (size_t)local->n_tubes + 1;
        for (int t = 0; t < local->n_tubes; t++) global->tubes[t].first_node = (int)d->tube_first[t];
        st = tn_system_reserve_nodes(global, (int)got + 1);
        for (size_t j = 0; j < got && st == TN_OK; j++) {
            const node_rec *r = &recv[j];
            const long i = r->gid;
            if (i < 0 || i >= (long)got) {
                st = tn_error(TN_ERR_STATE, "domain gather: node id %ld outside 0 .. %zu", i, got - 1);
                break;
            }
            store_record(global, (int)i, r); /* the whole sample: index == gid, links from the gids */
            global->prev[i] = (int)r->prev_gid;
            global->next[i] = (int)r->next_gid;
        }
        global->n_nodes = (int)got;
        global->crosslinks.n_params = local->crosslinks.n_params;
        memcpy(global->crosslinks.params, local->crosslinks.params, sizeof global->crosslinks.params);
        memcpy(global->crosslinks.names, local->crosslinks.names, sizeof global->crosslinks.names);
        qsort(cl_recv, cl_got, sizeof *cl_recv, compare_cl_index);
        for (size_t m = 0; m < cl_got && st == TN_OK; m++) st = tn_crosslinks_add(&global->crosslinks, &cl_recv[m].cl);
    }
    free(recv);
    free(cl_recv);
    if (tn_comm_any(&d->comm, st != TN_OK) && st == TN_OK)
        st = tn_error(TN_ERR_STATE, "domain gather failed on rank 0");
    return st;
}

tn_status tn_domain_whole(tn_domain *d, const tn_system *local, const tn_system **whole)
{
    if (d->comm.size == 1) {
        *whole = local;
        return TN_OK;
    }
    if (d->whole_generation != d->generation) {
        TN_TRY(tn_domain_gather(d, local, &d->whole));
        d->whole_generation = d->generation;
    }
    *whole = &d->whole;
    return TN_OK;
}

void tn_domain_stats_reduce(const tn_domain *d, tn_domain_stats *total, tn_domain_stats *max)
{
    const tn_domain_stats s = d->stats;
    double v[7] = {s.owned, s.ghosts, s.peers, (double)s.forward_bytes, (double)s.reverse_bytes, (double)s.migrated,
                   (double)s.exchanges};
    double sum[7];
    memcpy(sum, v, sizeof v);
    tn_comm_sum(&d->comm, sum, 7);
    *total = s;
    total->owned = (int)sum[0], total->ghosts = (int)sum[1], total->peers = (int)sum[2];
    total->forward_bytes = (long)sum[3], total->reverse_bytes = (long)sum[4], total->migrated = (long)sum[5];
    *max = s;
    max->owned = (int)tn_comm_max(&d->comm, v[0]);
    max->ghosts = (int)tn_comm_max(&d->comm, v[1]);
    max->peers = (int)tn_comm_max(&d->comm, v[2]);
    max->forward_bytes = (long)tn_comm_max(&d->comm, v[3]);
    max->reverse_bytes = (long)tn_comm_max(&d->comm, v[4]);
    max->migrated = (long)tn_comm_max(&d->comm, v[5]);
}
