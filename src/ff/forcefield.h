/* Force-term interface and the force field that sums the terms.
 *
 * A term adds its forces to sys->force (and, on request, its energy to sys->node_energy) and
 * reports its energy and virial. New terms (tubular vdW, cross-links, walls) plug in through
 * tn_forcefield_add() without changes to the integrator. Terms are evaluated in the order
 * added (the bending term sets the buckling flags that the thermo log and dumps report). */
#ifndef TN_FF_FORCEFIELD_H
#define TN_FF_FORCEFIELD_H
#include "model/system.h"

struct tn_neigh;

typedef enum {
    TN_TERM_STRETCH = 0,  /* Eq. 2.5 */
    TN_TERM_BEND,         /* Eqs. 2.7-2.11 */
    TN_TERM_VDW,          /* tubular potential, Eqs. 2.12-2.20 */
    TN_TERM_CROSSLINK,    /* Eq. 2.34 with the geometric bond models */
    TN_TERM_WALL,         /* pistons, clip layers */
    TN_TERM_KIND_COUNT
} tn_term_kind;

/* Names used in output and as JSON key stems ("stretch" -> "stretch_eV"). */
const char *tn_term_kind_name(tn_term_kind kind);

typedef struct {
    int energy;       /* compute the term's total energy */
    int virial;       /* compute the virial tensor */
    int node_energy;  /* add per-node energies to sys->node_energy */
    const unsigned char *energy_mask; /* (owned + ghost nodes) or NULL: with energy, also the energy by kind of the nodes with
                                       * mask 1 (ff->masked_energy), from each term's per-node split */
    /* Multiple time stepping (impulse r-RESPA, md/md.h vdw_every): with slow_every > 1 the tubular term
     * (TN_TERM_VDW) is the slow force. slow_step 1: its forces are added times slow_every (the impulse of the
     * k inner steps it stands for); 0: none are added, and the term is evaluated only for requested energies
     * (else its energy and virial are those of its last evaluation). slow_every 0 or 1: every term always. */
    int slow_every;
    int slow_step;
} tn_ff_request;

typedef struct {
    double energy;        /* [eV] */
    double virial[3][3];  /* W_ab = sum over the term's interactions of r_a F_b, relative positions [eV] */
} tn_term_result;

typedef struct tn_term tn_term;
struct tn_term {
    const char *name;
    tn_term_kind kind;
    int needs_neighbors;  /* 1 if compute() reads the segment neighbour list */
    tn_status (*compute)(tn_term *self, tn_system *sys, const struct tn_neigh *neigh,
                         const tn_ff_request *request, tn_term_result *result);
    void (*destroy)(tn_term *self);   /* frees data and the term itself */
    void *data;
    /* Optional, compute in three parts, so that the force field runs the parallel parts of consecutive
     * terms in one OpenMP region (one fork and join for them all: with libgomp each costs two system calls,
     * a few microseconds a term on this kind of machine). begin: the serial set-up, and the threads the
     * parallel part asks for (1: it runs on its own, with no region). body: run by every thread of the
     * region; it writes sys->force and sys->node_energy only at the nodes of its thread's share of
     * [0, n_nodes + n_ghost) under schedule(static) (so bodies need no barrier between them) and reads
     * no other term's results. end: the serial rest (errors, sums). compute may be tn_term_compute_split. */
    tn_status (*begin)(tn_term *self, tn_system *sys, const struct tn_neigh *neigh, const tn_ff_request *request,
                       int *threads);
    int body_splits; /* the body splits its work over any team, also where begin asked for one thread: it then
                      * joins the region of the terms before it rather than running alone */
    void (*body)(tn_term *self);
    tn_status (*end)(tn_term *self, tn_system *sys, tn_term_result *result);
};
/* begin, the body in a region of its own (or none on one thread), end. */
tn_status tn_term_compute_split(tn_term *self, tn_system *sys, const struct tn_neigh *neigh,
                                const tn_ff_request *request, tn_term_result *result);

enum { TN_FF_MAX_TERMS = 8 };

typedef struct {
    int n_terms;
    tn_term *terms[TN_FF_MAX_TERMS];
    tn_term_result results[TN_FF_MAX_TERMS];  /* of the last compute */
    double energy[TN_TERM_KIND_COUNT];        /* by kind [eV], of the last compute */
    double masked_energy[TN_TERM_KIND_COUNT]; /* by kind, of the masked nodes (request.energy_mask) [eV] */
    double potential_energy;                  /* sum [eV] */
    double virial[3][3];                      /* sum [eV] */
    double seconds[TN_TERM_KIND_COUNT];       /* wall time spent in the terms of each kind, summed over every
                                               * compute since init [s] (the benchmarks' time split) */
    /* multiple time stepping (tn_ff_request.slow_every): the slow term's forces of one call, and its result
     * (this process's, before any sum over processes) of its last evaluation */
    double (*slow_force)[3];
    size_t cap_slow_force;
    tn_term_result slow_result;
    int have_slow_result;
} tn_forcefield;

void tn_forcefield_init(tn_forcefield *ff);
/* Takes ownership of term. */
tn_status tn_forcefield_add(tn_forcefield *ff, tn_term *term);
void tn_forcefield_destroy(tn_forcefield *ff);
int tn_forcefield_needs_neighbors(const tn_forcefield *ff);
/* Whether tn_forcefield_compute with this request evaluates a term that reads the neighbour list: not on an
 * inner step of multiple time stepping without energies (the slow term is skipped; its list need not be
 * current then). */
int tn_forcefield_reads_neighbors(const tn_forcefield *ff, const tn_ff_request *request);
int tn_forcefield_has_kind(const tn_forcefield *ff, tn_term_kind kind);

/* Zeroes forces (and node energies when requested), evaluates every term, sums the results; with
 * request->slow_every > 1 the tubular term as the slow force of multiple time stepping (see tn_ff_request). */
tn_status tn_forcefield_compute(tn_forcefield *ff, tn_system *sys, const struct tn_neigh *neigh,
                                const tn_ff_request *request);

/* Work on the nodes once their forces are final (the integrator's second half kick): after(arg, lo, hi) is
 * called by every thread of the force call's last region with its share [lo, hi) of [0, n_nodes + n_ghost)
 * under schedule(static), once the bodies of every term are done on that thread (its nodes' forces are
 * then complete: each body writes only its thread's share). Where the last term runs on its own, after
 * runs in a region of its own (tn_parallel_ranges from min_parallel nodes). It runs before the terms' ends:
 * on an error the forces it saw are not valid (the call then fails). A barrier in after is allowed (every
 * thread of the team calls it). after_seconds gets the master thread's time in after, which the terms'
 * time split leaves out [s]. */
typedef struct {
    void (*after)(void *arg, int lo, int hi);
    void *arg;
    int min_parallel;
    double after_seconds;
} tn_ff_node_work;
tn_status tn_forcefield_compute_then(tn_forcefield *ff, tn_system *sys, const struct tn_neigh *neigh,
                                     const tn_ff_request *request, tn_ff_node_work *work);
#endif
