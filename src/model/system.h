/* The simulated system: box, tube types, tubes and nodes (struct-of-arrays).
 *
 * Nodes 0 .. n_nodes-1 are owned by this process; n_nodes .. n_nodes+n_ghost-1 are ghost copies
 * (domain decomposition, periodic images). Force terms reach bonded partners only through the
 * local indices prev[]/next[], never through global ids, so a tube may span domains. In a serial
 * run every tube is a contiguous node range in order k = 0 .. n-1 and gid == index. In a domain of a
 * distributed run (parallel/domain.h) owned nodes and ghosts are each sorted by gid, tubes[] is the
 * whole sample's tube table (first_node = -1: a tube's nodes are spread over the domains) and
 * crosslinks holds the CLs this process owns; a ghost sits at its owner's position (wrapped into the box
 * on periodic axes like every node: distances are minimum-image ones); a ghost at the edge of the halo may lack its prev or
 * next (-1 there), which no interaction of an owned node reads (the ghost-width rule). */
#ifndef TN_MODEL_SYSTEM_H
#define TN_MODEL_SYSTEM_H
#include "model/box.h"
#include "model/crosslinks.h"
#include "model/tube_type.h"
#include <stddef.h>

typedef struct {
    long gid;        /* global tube id (0-based) */
    int type;        /* index into tn_system.types */
    int first_node;  /* local index of node k = 0 */
    int n_nodes;     /* >= 2 (>= 3 when closed) */
    int closed;      /* 1: a ring, the last node bonded to the first (a tube periodic through the box) */
} tn_tube;

typedef struct tn_system {
    tn_box box;
    int n_types;
    size_t cap_types;
    tn_tube_type *types;          /* (n_types) */
    int n_tubes;
    size_t cap_tubes;
    tn_tube *tubes;               /* (n_tubes) */

    int n_nodes;                  /* owned nodes */
    int n_ghost;                  /* ghost nodes following the owned ones */
    int cap_nodes;
    double (*pos)[3];             /* (n, 3) position [A], wrapped into the box on periodic axes */
    double (*vel)[3];             /* (n, 3) velocity [A/ps] */
    double (*force)[3];           /* (n, 3) force [eV/A] */
    double *mass;                 /* (n) node mass [amu] */
    int (*image)[3];              /* (n, 3) periodic image counters: unwrapped = pos + image * L */
    long *gid;                    /* (n) global node id */
    int *tube;                    /* (n) global tube id */
    int *k;                       /* (n) index of the node along its tube */
    int *type;                    /* (n) tube type index */
    int *prev, *next;             /* (n) local index of the bonded neighbour along the tube, -1 at an end */
    double *length0;              /* (n) rest length L0 of segment (i, next[i]) [A]; 0 where next < 0 */
    unsigned char *buckled;       /* (n) 1 while the node's bending energy is on the buckled branch */
    double *node_energy;          /* (n) potential energy per node [eV], filled when requested */
    tn_crosslink_set crosslinks;  /* cross-links between segments (intact and broken) */

    long step;                    /* MD step counter */
    double time;                  /* simulated time [ps] */
} tn_system;

void tn_system_init(tn_system *sys, const tn_box *box);
void tn_system_destroy(tn_system *sys);

/* Index of the tube type of chirality (n1, n2), adding it if new. */
tn_status tn_system_add_type(tn_system *sys, int n1, int n2, int *type_index);

/* Appends a tube of n_nodes nodes. pos: (n_nodes, 3) positions, unwrapped or wrapped;
 * image: (n_nodes, 3) or NULL (zeros); vel: (n_nodes, 3) or NULL (zeros);
 * length0: (n_nodes - 1) segment rest lengths or NULL (taken from the geometry).
 * Positions are wrapped into the box on periodic axes; masses follow the half-segment rule. */
tn_status tn_system_add_tube(tn_system *sys, int type, int n_nodes, const double (*pos)[3],
                             const int (*image)[3], const double (*vel)[3], const double *length0);

/* Same, with closed = 1 for a ring (an infinite tube periodic through the box): node n-1 is bonded to
 * node 0 and length0 (if given) has n_nodes entries, the last for the closing segment. */
tn_status tn_system_add_tube_ex(tn_system *sys, int type, int n_nodes, const double (*pos)[3], const int (*image)[3],
                                const double (*vel)[3], const double *length0, int closed);

/* Distance along the tube between nodes i and j of one tube, in positions (periodic for rings). */
int tn_system_index_distance(const tn_system *sys, int i, int j);

/* Node mass = rho * (half rest length of each adjacent segment) (spec 1.2). */
void tn_system_assign_masses(tn_system *sys);

/* Unwrapped position of node i: pos + image * box length. */
void tn_system_unwrapped(const tn_system *sys, int i, double out[3]);

/* Wraps every owned node back into the box along periodic axes. */
void tn_system_wrap(tn_system *sys);

/* Number of segments among owned nodes (nodes with next >= 0). */
int tn_system_segment_count(const tn_system *sys);

/* Total mass [amu], kinetic energy [eV] and total momentum [amu A/ps] of owned nodes. */
double tn_system_total_mass(const tn_system *sys);
double tn_system_kinetic_energy(const tn_system *sys);
void tn_system_momentum(const tn_system *sys, double p[3]);
/* Total mass [amu], kinetic energy [eV] and momentum [amu A/ps] in one pass (any of them NULL); the
 * three functions above give the same values bitwise. */
tn_status tn_system_kinetic_sums(const tn_system *sys, double *mass, double *kinetic, double p[3]);

/* Capacity for `needed` nodes (owned + ghost) in every node array. */
tn_status tn_system_reserve_nodes(tn_system *sys, int needed);

/* Local index of the node with global id gid, -1 if it is not here (O(log n)). */
int tn_system_local_index(const tn_system *sys, long gid);

/* Checks every position, velocity and force is finite; names the first bad node. */
tn_status tn_system_check_finite(const tn_system *sys, const char *where);
#endif
