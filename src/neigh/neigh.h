/* Segment neighbour list: cell list + Verlet skin, full (every pair stored in both rows).
 *
 * Segment s starts at node segment_node[s] and ends at next[] of it. Segment j is a neighbour of
 * s when the minimum-image distance of their centres is < cutoff + skin, and j is not s or a
 * same-tube segment within n_exclude positions. Only segments of owned nodes have rows (a ghost's
 * segment has an empty one; it appears as a partner). Rows are sorted by segment index (with ghosts: by
 * the gid of the segment's first node, the whole sample's index), so loops over the list sum in a
 * canonical order (results do not depend on when the list was built). The
 * list stays valid until some node has moved more than skin/2 since the build. Cost O(N). */
#ifndef TN_NEIGH_NEIGH_H
#define TN_NEIGH_NEIGH_H
#include "model/system.h"
#include <stddef.h>

typedef struct tn_neigh {
    double cutoff;          /* centre-centre interaction distance [A] */
    double skin;            /* Verlet skin [A] */
    int n_exclude;          /* same-tube segments with |k_s - k_j| <= n_exclude are excluded */

    int n_segments;
    int *segment_node;      /* (n_segments) first node of each segment */
    int *segment_of_node;   /* (n nodes) segment starting at the node, -1 at a tube's last node */
    int *offset;            /* (n_segments + 1) CSR row offsets */
    int *partner;           /* (offset[n_segments]) neighbour segment indices, sorted per row */
    double (*reference)[3]; /* (n nodes) unwrapped positions at the last build [A] */
    int rows_by_gid;        /* rows sorted by the gid of each partner's first node (the system has ghosts),
                             * else by segment index */
    long *segment_gid;      /* (n_segments) that gid, when rows_by_gid */

    long n_builds;          /* number of builds so far */
    long step_built;        /* sys->step of the last build */
    int n_nodes_built;      /* owned + ghost nodes at the last build */

    /* private */
    size_t cap_segment_gid, cap_segment_of_node, cap_reference, cap_segment_node, cap_offset, cap_center, cap_cell_of,
        cap_cell_items, cap_row_count, cap_partners;
    double (*center)[3];
    int *cell_of, *cell_start, *cell_items;
    size_t cap_cells;
    int *row_count;
    struct tn_neigh_rows *rows;  /* one per thread: the rows of its block during a build */
    int n_rows;
} tn_neigh;

tn_status tn_neigh_init(tn_neigh *nl, double cutoff, double skin, int n_exclude);
void tn_neigh_destroy(tn_neigh *nl);

/* Rebuilds the list from the current positions. */
tn_status tn_neigh_build(tn_neigh *nl, const tn_system *sys);

/* 1 when no list was built, the node count changed, or some node moved more than skin/2 since the build. */
int tn_neigh_needs_build(const tn_neigh *nl, const tn_system *sys);

/* Rebuilds when any node moved more than skin/2 since the last build (or none was built);
 * *rebuilt (may be NULL) tells whether it did. */
tn_status tn_neigh_update(tn_neigh *nl, tn_system *sys, int *rebuilt);

/* Number of stored pairs (each unordered pair counts twice). */
static inline long tn_neigh_pair_count(const tn_neigh *nl) { return nl->n_segments ? nl->offset[nl->n_segments] : 0; }
#endif
