#include "model/system.h"
#include "core/constants.h"
#include "core/error.h"
#include "core/util.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

void tn_system_init(tn_system *sys, const tn_box *box)
{
    memset(sys, 0, sizeof *sys);
    sys->box = *box;
}

void tn_system_destroy(tn_system *sys)
{
    free(sys->types);
    free(sys->tubes);
    free(sys->pos);
    free(sys->vel);
    free(sys->force);
    free(sys->mass);
    free(sys->image);
    free(sys->gid);
    free(sys->tube);
    free(sys->k);
    free(sys->type);
    free(sys->prev);
    free(sys->next);
    free(sys->length0);
    free(sys->buckled);
    free(sys->node_energy);
    tn_crosslinks_destroy(&sys->crosslinks);
    memset(sys, 0, sizeof *sys);
}

tn_status tn_system_add_type(tn_system *sys, int n1, int n2, int *type_index)
{
    for (int t = 0; t < sys->n_types; t++)
        if (sys->types[t].n1 == n1 && sys->types[t].n2 == n2) {
            *type_index = t;
            return TN_OK;
        }
    tn_tube_type type;
    TN_TRY(tn_tube_type_init(&type, n1, n2));
    TN_TRY(tn_reserve((void **)&sys->types, &sys->cap_types, (size_t)sys->n_types + 1, sizeof *sys->types,
                      "the tube type table"));
    sys->types[sys->n_types] = type;
    *type_index = sys->n_types++;
    return TN_OK;
}

#define GROW(field, count) do { void *g_ = realloc(sys->field, (size_t)(count) * sizeof *sys->field); \
        if (!g_) return tn_error(TN_ERR_NOMEM, "cannot grow node arrays to %d nodes", (int)(count)); \
        sys->field = g_; } while (0)

static void assign_masses(tn_system *sys, int begin, int end);

tn_status tn_system_reserve_nodes(tn_system *sys, int needed)
{
    if (needed <= sys->cap_nodes) return TN_OK;
    int cap = sys->cap_nodes ? sys->cap_nodes : 64;
    while (cap < needed) cap *= 2;
    GROW(pos, cap); GROW(vel, cap); GROW(force, cap); GROW(mass, cap); GROW(image, cap);
    GROW(gid, cap); GROW(tube, cap); GROW(k, cap); GROW(type, cap); GROW(prev, cap); GROW(next, cap);
    GROW(length0, cap); GROW(buckled, cap); GROW(node_energy, cap);
    sys->cap_nodes = cap;
    return TN_OK;
}

tn_status tn_system_add_tube(tn_system *sys, int type, int n_nodes, const double (*pos)[3],
                             const int (*image)[3], const double (*vel)[3], const double *length0)
{
    return tn_system_add_tube_ex(sys, type, n_nodes, pos, image, vel, length0, 0);
}

int tn_system_index_distance(const tn_system *sys, int i, int j)
{
    int d = abs(sys->k[i] - sys->k[j]);
    const tn_tube *t = &sys->tubes[sys->tube[i]];
    if (t->closed && t->n_nodes - d < d) d = t->n_nodes - d;
    return d;
}

tn_status tn_system_add_tube_ex(tn_system *sys, int type, int n_nodes, const double (*pos)[3], const int (*image)[3],
                                const double (*vel)[3], const double *length0, int closed)
{
    if (type < 0 || type >= sys->n_types) return tn_error(TN_ERR_STATE, "tube type %d does not exist", type);
    if (n_nodes < (closed ? 3 : 2))
        return tn_error(TN_ERR_INPUT, "a %s tube needs at least %d nodes, got %d", closed ? "closed" : "", closed ? 3 : 2,
                        n_nodes);
    if (sys->n_ghost) return tn_error(TN_ERR_STATE, "cannot add tubes while ghost nodes exist");
    TN_TRY(tn_box_check(&sys->box, "the system"));
    const long next_gid = sys->n_tubes ? sys->tubes[sys->n_tubes - 1].gid + 1 : 0;
    for (int j = 0; j < n_nodes; j++) /* values an int image counter, a cell index or the integrator cannot hold */
        for (int a = 0; a < 3; a++) {
            if (!isfinite(pos[j][a]) || (vel && !isfinite(vel[j][a])))
                return tn_error(TN_ERR_INPUT, "tube %ld node %d: non-finite coordinate", next_gid, j);
            const double unwrapped = pos[j][a] + (image ? image[j][a] * sys->box.length[a] : 0.0);
            if (fabs(pos[j][a]) > TN_MAX_COORDINATE || fabs(unwrapped) > TN_MAX_COORDINATE)
                return tn_error(TN_ERR_INPUT, "tube %ld node %d: %c = %g A (image %d) is beyond +-%g A", next_gid, j,
                                "xyz"[a], pos[j][a], image ? image[j][a] : 0, TN_MAX_COORDINATE);
            if (sys->box.periodic[a] &&
                fabs(floor((pos[j][a] - sys->box.lo[a]) * sys->box.inv_length[a])) + fabs(image ? (double)image[j][a] : 0.0) > 1e9)
                return tn_error(TN_ERR_INPUT, "tube %ld node %d: %c = %g A is %g box lengths (%g A) away: beyond the "
                                              "image counter", next_gid, j, "xyz"[a], pos[j][a],
                                (pos[j][a] - sys->box.lo[a]) * sys->box.inv_length[a], sys->box.length[a]);
            if (vel && fabs(vel[j][a]) > TN_MAX_VELOCITY)
                return tn_error(TN_ERR_INPUT, "tube %ld node %d: velocity v%c = %g A/ps is beyond %g A/ps (1e8 m/s)",
                                next_gid, j, "xyz"[a], vel[j][a], TN_MAX_VELOCITY);
        }
    TN_TRY(tn_system_reserve_nodes(sys, sys->n_nodes + n_nodes));
    TN_TRY(tn_reserve((void **)&sys->tubes, &sys->cap_tubes, (size_t)sys->n_tubes + 1, sizeof *sys->tubes,
                      "the tube table"));
    int first = sys->n_nodes;
    long first_gid = first ? sys->gid[first - 1] + 1 : 0;
    tn_tube *tube = &sys->tubes[sys->n_tubes];
    tube->gid = sys->n_tubes ? sys->tubes[sys->n_tubes - 1].gid + 1 : 0;
    tube->type = type;
    tube->first_node = first;
    tube->n_nodes = n_nodes;
    tube->closed = closed ? 1 : 0;
    for (int j = 0; j < n_nodes; j++) {
        int i = first + j;
        for (int a = 0; a < 3; a++) {
            sys->pos[i][a] = pos[j][a];
            sys->vel[i][a] = vel ? vel[j][a] : 0.0;
            sys->force[i][a] = 0.0;
            sys->image[i][a] = image ? image[j][a] : 0;
        }
        tn_box_wrap(&sys->box, sys->pos[i], sys->image[i]);
        sys->gid[i] = first_gid + j;
        sys->tube[i] = (int)tube->gid;
        sys->k[i] = j;
        sys->type[i] = type;
        sys->prev[i] = j > 0 ? i - 1 : (closed ? first + n_nodes - 1 : -1);
        sys->next[i] = j < n_nodes - 1 ? i + 1 : (closed ? first : -1);
        sys->buckled[i] = 0;
        sys->node_energy[i] = 0.0;
    }
    for (int j = 0; j < n_nodes; j++) {
        int i = first + j;
        if (j == n_nodes - 1 && !closed) {
            sys->length0[i] = 0.0;
            continue;
        }
        int jn = (j + 1) % n_nodes; /* the closing segment of a ring joins node n-1 to node 0 */
        double l0;
        if (length0) {
            l0 = length0[j];
        } else {
            double d[3] = {pos[jn][0] - pos[j][0], pos[jn][1] - pos[j][1], pos[jn][2] - pos[j][2]};
            if (image)
                for (int a = 0; a < 3; a++) d[a] += (image[jn][a] - image[j][a]) * sys->box.length[a];
            tn_box_min_image(&sys->box, d);
            l0 = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        }
        if (!(l0 > 0.0) || !isfinite(l0))
            return tn_error(TN_ERR_INPUT, "tube %ld segment %d: rest length %g A must be positive", tube->gid, j, l0);
        sys->length0[i] = l0;
    }
    sys->n_nodes += n_nodes;
    sys->n_tubes++;
    assign_masses(sys, first, sys->n_nodes);
    return TN_OK;
}

void tn_system_assign_masses(tn_system *sys) { assign_masses(sys, 0, sys->n_nodes); }

static void assign_masses(tn_system *sys, int begin, int end)
{
    for (int i = begin; i < end; i++) {
        double half_lengths = 0.5 * sys->length0[i];
        if (sys->prev[i] >= 0) half_lengths += 0.5 * sys->length0[sys->prev[i]];
        sys->mass[i] = sys->types[sys->type[i]].linear_density * half_lengths;
    }
}

void tn_system_unwrapped(const tn_system *sys, int i, double out[3])
{
    for (int a = 0; a < 3; a++) out[a] = sys->pos[i][a] + sys->image[i][a] * sys->box.length[a];
}

static void wrap_nodes(void *arg, int lo, int hi)
{
    tn_system *sys = arg;
    for (int i = lo; i < hi; i++) tn_box_wrap(&sys->box, sys->pos[i], sys->image[i]);
}

void tn_system_wrap(tn_system *sys) { tn_parallel_ranges(sys->n_nodes, TN_PAR_MIN_STREAM, wrap_nodes, sys); }

int tn_system_segment_count(const tn_system *sys)
{
    int n = 0;
    for (int i = 0; i < sys->n_nodes; i++) n += sys->next[i] >= 0;
    return n;
}

double tn_system_total_mass(const tn_system *sys)
{
    return tn_sum_fixed(sys->mass, (size_t)sys->n_nodes);
}

/* Blocks of fixed size (that of tn_sum_fixed) summed in order: bitwise independent of the thread count. */
enum { KINETIC_BLOCK = 2048 };

typedef struct {
    const tn_system *sys;
    double (*block_sums)[5]; /* per block: mass, kinetic energy (mass-velocity units), momentum */
} kinetic_sums;

static void kinetic_blocks(void *arg, int lo, int hi)
{
    const kinetic_sums *k = arg;
    const tn_system *sys = k->sys;
    for (int b = lo; b < hi; b++) {
        int end = (b + 1) * KINETIC_BLOCK < sys->n_nodes ? (b + 1) * KINETIC_BLOCK : sys->n_nodes;
        double s[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
        for (int i = b * KINETIC_BLOCK; i < end; i++) {
            const double *v = sys->vel[i], m = sys->mass[i];
            s[0] += m;
            s[1] += 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            for (int a = 0; a < 3; a++) s[2 + a] += m * v[a];
        }
        memcpy(k->block_sums[b], s, sizeof s);
    }
}

tn_status tn_system_kinetic_sums(const tn_system *sys, double *mass, double *kinetic, double p[3])
{
    enum { STACK_BLOCKS = 64 }; /* 131,072 nodes without an allocation */
    const int nblocks = (sys->n_nodes + KINETIC_BLOCK - 1) / KINETIC_BLOCK;
    double stack_sums[STACK_BLOCKS][5], (*block_sums)[5] = stack_sums;
    if (nblocks > STACK_BLOCKS) block_sums = tn_calloc((size_t)nblocks, sizeof *block_sums, "kinetic energy");
    if (block_sums == NULL) return TN_ERR_NOMEM;
    kinetic_sums k = {sys, block_sums};
    tn_parallel_ranges(nblocks, TN_PAR_MIN_STREAM / KINETIC_BLOCK, kinetic_blocks, &k);
    double total[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
    for (int b = 0; b < nblocks; b++)
        for (int c = 0; c < 5; c++) total[c] += block_sums[b][c];
    if (block_sums != stack_sums) free(block_sums);
    if (mass) *mass = total[0];
    if (kinetic) *kinetic = total[1] * TN_MVV2E;
    if (p)
        for (int a = 0; a < 3; a++) p[a] = total[2 + a];
    return TN_OK;
}

double tn_system_kinetic_energy(const tn_system *sys)
{
    double kinetic;
    return tn_system_kinetic_sums(sys, NULL, &kinetic, NULL) == TN_OK ? kinetic : NAN;
}

void tn_system_momentum(const tn_system *sys, double p[3])
{
    if (tn_system_kinetic_sums(sys, NULL, NULL, p) != TN_OK) p[0] = p[1] = p[2] = NAN;
}

tn_status tn_system_check_finite(const tn_system *sys, const char *where)
{
    for (int i = 0; i < sys->n_nodes; i++)
        for (int a = 0; a < 3; a++)
            if (!isfinite(sys->pos[i][a]) || !isfinite(sys->vel[i][a]) || !isfinite(sys->force[i][a]))
                return tn_error(TN_ERR_NUMERIC,
                                "%s: node %ld (tube %d, index %d) has a non-finite position, velocity or force "
                                "at step %ld (time step too large or overlapping tubes?)",
                                where, sys->gid[i], sys->tube[i], sys->k[i], sys->step);
    return TN_OK;
}

/* Binary search of gid among nodes lo .. hi - 1 (sorted by gid); -1 if absent. */
static int search_gid(const long *gids, int lo, int hi, long gid)
{
    hi--;
    while (lo <= hi) {
        int mid = lo + (hi - lo) / 2;
        if (gids[mid] == gid) return mid;
        if (gids[mid] < gid) lo = mid + 1;
        else hi = mid - 1;
    }
    return -1;
}

int tn_system_local_index(const tn_system *sys, long gid)
{
    int n = sys->n_nodes + sys->n_ghost;
    if (gid >= 0 && gid < n && sys->gid[gid] == gid) return (int)gid; /* serial runs: gid == index */
    int i = search_gid(sys->gid, 0, sys->n_nodes, gid); /* owned nodes are sorted by gid, and so are ghosts */
    return i >= 0 ? i : search_gid(sys->gid, sys->n_nodes, n, gid);
}
