/* Spatial decomposition of a system over the processes of a run (Section 2.3: the sample is cut into
 * sub-domains, one per process; LAMMPS and CoMD do the same).
 *
 * The box is cut by a processor grid dims[0] x dims[1] x dims[2] into boxes, slabs along each axis whose
 * boundaries are fractions of the box (so a barostat or an affine deformation moves them with it) and
 * move at each exchange to even out the work (tn_domain_set_balance); along a non-periodic axis the
 * first and last sub-domains reach to infinity. A process owns the nodes inside its sub-domain and holds as
 * ghosts copies of every node of other processes within the ghost width of it. Interactions belong to
 * the owner of one node: a segment (stretching, its vdW visits) to the owner of its first node, a
 * triplet (bending) to the owner of its centre, a CL to the owner of the first node of its first
 * segment; their forces on ghosts are sent back and added on the owners (tn_domain_reverse). Energies
 * and virials are summed over the processes in rank order.
 *
 * Ghost-width rule: a vdW visit of an owned segment reads its list partners (centres within the list
 * range, cutoff + skin, of its own centre) and, for the kink blend and the tube-end flags, one more
 * node along the tube beyond each partner node. At a list build every owned node lies in the
 * sub-domain, so every node the visits read lies within
 *     reach = cutoff + skin + 2 L_max        (L_max: the longest segment now)
 * of it. The ghosts are all nodes within
 *     w = cutoff + skin + 3 (1.25 L0_max)    (tn_domain_ghost_width; the list's cutoff allows segments
 *                                             stretched by 25 %, the vdW term refuses longer ones)
 * and tn_domain_check_halo asserts after each exchange that every local node lacking a tube neighbour
 * (the halo's edge) lies farther than reach from the sub-domain. The nodes a ghost exchange sends are
 * fixed until the next list build (positions are forwarded every step); the list's skin covers the
 * motion meanwhile, as in a serial run.
 *
 * Every call here is collective: all processes make it, in the same order. With one process nothing
 * is communicated and the local system is the sample itself (a run on one process is the serial run,
 * bit for bit). */
#ifndef TN_PARALLEL_DOMAIN_H
#define TN_PARALLEL_DOMAIN_H
#include "model/system.h"
#include "neigh/neigh.h"
#include "parallel/comm.h"

typedef struct tn_domain tn_domain;

/* What a process holds and sends (this process; tn_domain_stats_reduce sums or maxes them over all). */
typedef struct {
    int dims[3], coord[3];   /* processor grid and this process's cell of it */
    double ghost_width;      /* w [A] */
    int owned, ghosts;       /* nodes now */
    int peers;               /* processes it exchanges ghosts with */
    long forward_bytes;      /* sent per step: ghost positions */
    long reverse_bytes;      /* sent per step: forces on ghosts */
    long exchanges;          /* migrations + ghost rebuilds so far */
    long migrated;           /* nodes sent to a new owner so far */
} tn_domain_stats;

/* The ghost width w of the rule above [A], for a list range cutoff + skin [A] and the longest segment
 * rest length L0_max [A] of the sample. */
double tn_domain_ghost_width(double list_range, double longest_rest_length);

/* The processor grid for n processes on this box: the factorisation of n with the least ghost volume
 * per process (an axis cut into one piece has no ghosts along it, so a film is cut in x-y). */
void tn_domain_choose_grid(const tn_box *box, int n_processes, double ghost_width, int dims[3]);

/* A decomposition for a segment list of range cutoff + skin [A] on a sample whose longest segment rest
 * length is L0_max [A] (the same values on every process). */
tn_status tn_domain_create(const tn_comm *comm, double list_range, double longest_rest_length, tn_domain **domain);
void tn_domain_destroy(tn_domain *domain);
const tn_comm *tn_domain_comm(const tn_domain *domain);

/* Load balance (on by default): at each exchange the cuts of the grid move to the quantiles of the work
 * estimated from the density around each node (a 3 x 3 x 3 block of half-list-range cells; equal slabs at
 * the scatter); off: equal slabs always. */
void tn_domain_set_balance(tn_domain *domain, int on);

/* The sample `global` of rank 0 (node gid == index, each tube a contiguous node range; other ranks
 * pass NULL) into every process's `local` (any state: it is replaced), with its ghosts. */
tn_status tn_domain_scatter(tn_domain *domain, const tn_system *global, tn_system *local);

/* Migration and ghosts anew: owned nodes that left the sub-domain (and the CLs they own) go to their
 * new owners, then the ghosts are built and checked (the list must then be rebuilt). */
tn_status tn_domain_exchange(tn_domain *domain, tn_system *local);

/* Ghost positions and image counters from their owners (every step between exchanges). */
tn_status tn_domain_forward(tn_domain *domain, tn_system *local);

/* Forces on ghosts (and node energies when node_energy) sent to their owners and added there, in rank
 * order; ghost forces are zero afterwards. */
tn_status tn_domain_reverse(tn_domain *domain, tn_system *local, int node_energy);

/* The whole sample on rank 0 (nodes in gid order, CLs in their original order); other ranks leave
 * `global` as it is. */
tn_status tn_domain_gather(tn_domain *domain, const tn_system *local, tn_system *global);

/* The whole sample in the local state, gathered (collective) into a copy the domain keeps until the next
 * exchange, forward or reverse (observers of one step share one gather): complete on rank 0, empty on
 * the others. With one process: local itself. */
tn_status tn_domain_whole(tn_domain *domain, const tn_system *local, const tn_system **whole);

/* Checks the ghost-width rule (see above) on the local system: nonzero on every process, with the
 * message naming the node, when any process breaks it. */
tn_status tn_domain_check_halo(const tn_domain *domain, const tn_system *local);

tn_domain_stats tn_domain_get_stats(const tn_domain *domain);
/* Over all processes: owned/ghosts/peers/bytes summed in total, their largest in max. */
void tn_domain_stats_reduce(const tn_domain *domain, tn_domain_stats *total, tn_domain_stats *max);
#endif
