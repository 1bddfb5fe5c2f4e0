#include "ff/vdw_tpm.h"
#include "core/vec3.h"
#include "core/error.h"
#include "core/util.h"
#include "ff/term_scratch.h"
#include "ff/tpm_segment.h"
#include "neigh/neigh.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define TPM_SKIN_IN_WEIGHTS 1.0 /* R_skin of spec 3.7.2 [A] (default; tests may change it) */
#define TPM_MEMBER_MARGIN 10.0  /* C3 of spec 3.7.2: member margin and end-blend width [A] */
/* G-table cells remembered per segment from its last visit and asked for at the start of the next (most
 * visits read the same cells again: the tubes move a fraction of a cell between force calls). */
#define TPM_G_SLOTS 6

/* One member segment of the interaction set of s (spec 3.7.2), unwrapped into the image of c_s. */
typedef struct {
    int node_a, node_b;  /* system nodes of the segment (k, k + 1) */
    double qa[3], qb[3];
    double length, ell, dist, d_hi;
    int kinked;          /* a node of the segment has a kink measure K > 0 */
    int tube_end;        /* bit 0: node_a ends its tube, bit 1: node_b does */
} member;

/* A member found by the scan of a visit (spec 3.7.2); the full member record is made only for the
 * members of a chain that carries weight. */
typedef struct {
    int t;            /* segment */
    int weighted;     /* dist < d_hi: its weight w (spec 3.7.2) is not zero */
    long long key;    /* (tube, k), for the rare lists not in tube order */
    double dist, d_hi; /* dist: squared centre distance [A^2], the distance [A] once the member is weighed */
    double mid[3];    /* minimum-image centre of t relative to the centre of s [A] */
} candidate;

/* Geometry of one segment for the force call, one cache line: what the member scan reads of a partner. */
typedef struct {
    double center[3]; /* first node + half the minimum-image segment vector [A] */
    double ell;       /* half-diagonal sqrt((L/2)^2 + R^2) [A] */
    double vec[3];    /* minimum-image segment vector [A] */
    double length;    /* 2 sqrt(ell^2 - R^2), the segment length [A] */
} seg_geom;

/* Identity of one segment: its nodes, tube, position k of its first node on the tube, and whether a node
 * of it has a kink measure K > 0 (32 bytes: two records a cache line). */
typedef struct {
    int node_a, node_b, tube, k;
    int kinked;   /* a node has a kink measure K > 0 */
    int tube_end; /* bit 0: node_a ends its tube (no prev), bit 1: node_b does (no next) */
    int unused[2];
} seg_ids;

/* Per-thread accumulators, each on cache lines of its own (the counters and the virial are written on
 * every visit: sharing a line with the next thread's pointers cost a third of the 2-thread speed-up). */
typedef struct {
    _Alignas(64) double *force; /* (n * 3) */
    double *node_energy;  /* (n) or NULL */
    double virial[9];
    int want_virial;      /* the request asks for the virial (deformation runs do not) */
    member *members;      /* the members of one chain */
    size_t cap_members;
    candidate *candidates;  /* the members found by the scan of one visit */
    size_t cap_candidates;
    double (*chain_pos)[3];
    int *chain_node;
    size_t cap_chain;
    tn_vdw_chain_stats stats;
    int *g_rec;           /* the G-table cells of the visit under way (TPM_G_SLOTS) */
    int g_nrec;
    int *semi_rec;        /* the u_s cells of the visit's first tube end (TN_TPM_SEMI_CELLS) */
    int semi_done;        /* semi_rec holds this visit's cells */
    /* this thread's share of the call's whole-list results: squared longest segment, farthest centre
     * beyond a periodic face [A], whether its segments are in (tube, k) order, and whether its scratch
     * could not grow */
    double longest, outside;
    int in_order, failed;
} thread_acc;

struct vdw_data;
/* One force call: what its part on the threads needs, and what it found. */
typedef struct {
    struct vdw_data *d;
    tn_system *sys;
    const tn_neigh *nl;
    const tn_ff_request *request;
    int n, ns, has_rings;
    int team;            /* the threads that really ran (fewer than asked when OMP_DYNAMIC is on) */
    int range_error;     /* the longest segment needs more than the list's range */
    int failed;          /* a thread's scratch could not grow */
    double longest;      /* squared longest segment [A^2] */
    double needed;       /* the list range it needs [A] */
} vdw_pass;

typedef struct vdw_data {
    vdw_pass pass;
    const tn_tpm_table *table;
    tn_vdw_mode mode;
    double r_skin;
    double kink_radius;          /* R_cr of the kink blend [A] */
    tn_vdw_chain_stats stats;    /* of the last force call */
    tn_vdw_chain_stats total;    /* since the term was created */
    double *node_kink;           /* (n): kink measure K of each node, see node_kink() */
    size_t cap_node_kink;
    tn_tpm_constants constants;
    double *thread_forces;
    size_t cap_thread_forces;
    double *thread_node_energy;
    size_t cap_thread_node_energy;
    double *segment_energy;      /* (segments): energy of the visits of segment s (already halved) */
    size_t cap_segment_energy;
    seg_geom *geom;              /* (segments), 64-byte aligned */
    seg_ids *ids;                /* (segments) */
    size_t cap_geom, cap_ids;
    thread_acc *acc;
    int n_acc;
    int *g_cells;                /* (segments x TPM_G_SLOTS): the G-table cells of each segment's last visit, -1 none */
    int *semi_cells;             /* (segments x TN_TPM_SEMI_CELLS): the u_s cells of its first tube end, -1 none */
    size_t cap_g_cells, cap_semi_cells, g_cells_set; /* capacities; segments whose slots hold cells or -1 */
} vdw_data;

/* Everything a visit needs. */
typedef struct {
    const tn_tpm_table *table;
    const tn_tpm_constants *k;
    tn_system *sys;
    double radius, r_cut, r_skin;
    /* per segment (list index), computed once per force call */
    const seg_geom *geom;           /* per segment */
    const seg_ids *ids;             /* per segment */
    int own_tube_check;             /* the list keeps own-tube segments within N_ex (its exclusion is smaller) */
    int has_rings;                  /* some tube is closed */
    int tube_order;                 /* segment indices increase with (tube, k): sorted rows are in run order */
    int runs_by_index;              /* tube order and no rings: a run continues only at the next segment index */
    const double *node_kink;        /* per node: kink measure K (node_kink()) */
    double kink_radius;             /* R_cr [A] */
    double face_reach;              /* a centre within this of a periodic face needs the minimum image [A] */
    int *g_cells;                   /* vdw_data.g_cells */
    int *semi_cells;                /* vdw_data.semi_cells */
} visit_ctx;

static double half_diagonal(double length, double radius) { return sqrt(0.25 * length * length + radius * radius); }

double tn_vdw_tpm_list_cutoff(const tn_tpm_table *table, const tn_system *sys)
{
    double longest = 0.0;
    for (int i = 0; i < sys->n_nodes; i++)
        if (sys->next[i] >= 0 && sys->length0[i] > longest) longest = sys->length0[i];
    double ell = half_diagonal(1.25 * longest, table->params.radius);
    return 2.0 * ell + table->params.r_cut + TPM_SKIN_IN_WEIGHTS + TPM_MEMBER_MARGIN;
}

/* Cubic smooth step S(tau) of spec Section 0 and dS/dtau. */
static inline double smooth_step(double tau, double *dS)
{
    if (tau <= 0.0) {
        *dS = 0.0;
        return 1.0;
    }
    if (tau >= 1.0) {
        *dS = 0.0;
        return 0.0;
    }
    *dS = 6.0 * tau * (tau - 1.0);
    return 1.0 - tau * tau * (3.0 - 2.0 * tau);
}

static inline void add_force(thread_acc *acc, int node, const double f[3], double scale)
{
    for (int a = 0; a < 3; a++) acc->force[3 * node + a] += scale * f[a];
}

static inline void add_virial(thread_acc *acc, const double x[3], const double cs[3], const double f[3], double scale)
{
    if (!acc->want_virial) return;
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) acc->virial[3 * a + b] += (x[a] - cs[a]) * scale * f[b];
}

#define TPM_REACH_MARGIN 1.0   /* [A], see chain_form */
/* The kink blend of a chain (see visit_chain) runs from the buckling curvature 1/R_cr of a node
 * (where the bending term switches to its buckled branch, spec 1.4) to TPM_KINK_WINDOW / R_cr. */
#define TPM_KINK_WINDOW 2.0
#define TPM_KINK_RADIUS 275.0  /* R_cr [A] default (spec 1.4); the force field passes the bending term's */

/* Shortest distance between the line (p, unit m) and the segment (r1, r2); *along gets the position
 * of the closest line point along m from p. */
static double line_segment_distance(const double p[3], const double m[3], const double r1[3], const double r2[3],
                                    double *along)
{
    double a[3], b[3];
    for (int k = 0; k < 3; k++) {
        a[k] = r1[k] - p[k];
        b[k] = r2[k] - r1[k];
    }
    /* perpendicular parts: d(u) = a_perp + u b_perp */
    double am = dot3(a, m), bm = dot3(b, m), ap[3], bp[3];
    for (int k = 0; k < 3; k++) {
        ap[k] = a[k] - am * m[k];
        bp[k] = b[k] - bm * m[k];
    }
    double bb = dot3(bp, bp), u = bb > 0.0 ? -dot3(ap, bp) / bb : 0.0;
    if (u < 0.0) u = 0.0;
    if (u > 1.0) u = 1.0;
    double d[3];
    for (int k = 0; k < 3; k++) d[k] = ap[k] + u * bp[k];
    *along = am + u * bm;
    return sqrt(dot3(d, d));
}

/* Segment-segment term of s against one member, halved for the two visits (spec 3.8); forces and node
 * energies are added with the factor `scale` (the weight of the segment-segment form in a blended chain
 * visit). Returns the halved energy, unscaled. */
static double visit_segment_pair(const visit_ctx *c, thread_acc *acc, int i1, int i2, const double r1[3],
                                 const double r2[3], const double cs[3], const member *m, double scale)
{
    /* Out of reach: every surface point of s projects onto its axis within [0, L_s]; those of the member
     * within the member's projection widened by R sin(angle). A gap beyond r_cut between the two
     * ranges means no pair of surface points interacts (e.g. collinear segments of one straight tube
     * beyond the exclusion, which otherwise cost two quadratures each for an exact zero). */
    {
        double e[3] = {r2[0] - r1[0], r2[1] - r1[1], r2[2] - r1[2]}, v[3] = {m->qb[0] - m->qa[0], m->qb[1] - m->qa[1], m->qb[2] - m->qa[2]};
        double ls = sqrt(dot3(e, e)), lm = sqrt(dot3(v, v));
        if (ls > 0.0 && lm > 0.0) {
            for (int k = 0; k < 3; k++) e[k] /= ls;
            double pa = (m->qa[0] - r1[0]) * e[0] + (m->qa[1] - r1[1]) * e[1] + (m->qa[2] - r1[2]) * e[2];
            double pb = (m->qb[0] - r1[0]) * e[0] + (m->qb[1] - r1[1]) * e[1] + (m->qb[2] - r1[2]) * e[2];
            double cosang = fabs(pb - pa) / lm, sinang = sqrt(fmax(0.0, 1.0 - cosang * cosang));
            double lo = fmin(pa, pb) - c->radius * sinang, hi = fmax(pa, pb) + c->radius * sinang;
            double gap = lo > ls ? lo - ls : (hi < 0.0 ? -hi : 0.0);
            if (gap > c->r_cut + 1.0) return 0.0;
        }
    }
    double f[4][3] = {{0}};
    double u = tn_tpm_segment_segment(c->table, c->k, r1, r2, m->qa, m->qb, c->sys->gid[m->node_a],
                                      c->sys->gid[m->node_b], f[0], f[1], f[2], f[3]);
    if (u == 0.0) return 0.0;
    const int nodes[4] = {i1, i2, m->node_a, m->node_b};
    const double *pos[4] = {r1, r2, m->qa, m->qb};
    for (int k = 0; k < 4; k++) {
        add_force(acc, nodes[k], f[k], 0.5 * scale);
        add_virial(acc, pos[k], cs, f[k], 0.5 * scale);
        if (acc->node_energy) acc->node_energy[nodes[k]] += 0.125 * scale * u; /* spec 3.7.8: 1/4 each, x 1/2 */
    }
    return 0.5 * u;
}

/* Weights of the chain segments (spec 3.7.2) and their membership weights m_i = S((D_i - D_hi,i)/C3)
 * (1 while a segment carries weight, 0 where it leaves the member set). */
typedef struct {
    double w[256], dw[256], tau[256]; /* w_i, dw_i/dD_i [1/A], tau_i */
    double m[256], dm[256];           /* m_i, dm_i/dD_i [1/A] */
    double W, Lbar;                   /* sum of w_i, weighted mean segment length [A] */
} chain_weights;

/* The equivalent line of a chain (spec 3.7.5): through Q1 = sum w_i q_i / W and Q2 = sum w_i q_i+1 / W. */
typedef struct {
    double Q1[3], Q2[3], Qc[3];  /* [A] */
    double M[3], minus_M[3];     /* unit direction Q2 - Q1 and its opposite */
    double lambda, inv_lambda;   /* |Q2 - Q1| [A] and its inverse */
    int folded;                  /* lambda < Lbar / 2 (3.7.4 c): nothing else is set */
    int in_reach;                /* the line passes within h_max + TPM_REACH_MARGIN of s */
} equivalent_line;

/* Weights of the nc candidates of a chain (spec 3.7.2; their squared centre distances become distances
 * here, as make_member takes them); returns whether a member has a kinked node. */
static int chain_weights_of(const visit_ctx *c, candidate *cand, int nc, chain_weights *cw)
{
    const double d_lo = 2.0 * c->radius + c->r_cut + c->r_skin;
    int kinked = 0;
    cw->W = cw->Lbar = 0.0;
    for (int i = 0; i < nc; i++) {
        candidate *m = &cand[i];
        m->dist = sqrt(m->dist);
        const double inv_span = 1.0 / (m->d_hi - d_lo);
        cw->tau[i] = (m->dist - d_lo) * inv_span;
        cw->w[i] = smooth_step(cw->tau[i], &cw->dw[i]);
        cw->dw[i] *= inv_span;
        cw->W += cw->w[i];
        cw->Lbar += cw->w[i] * c->geom[m->t].length;
        kinked |= c->ids[m->t].kinked;
    }
    return kinked;
}

/* The equivalent line of chain nodes q[0..nc] with weights cw (W > 0, Lbar already the mean), and
 * whether it comes within reach of s = (r1, r2). Out of reach: every surface point of the equivalent
 * tube is farther than r_cut from every surface point of s when the axis line is farther than h_max =
 * 2R + r_cut from the segment s; then U_ST, the raw end sums and all their derivatives vanish (u_inf =
 * u_semi = 0 beyond h_max). In a bundle the second and third shells of neighbours are members (their
 * weights are not yet zero) but out of reach. The 1 A margin keeps the skip away from where the
 * tabulated G could still be non-zero. */
static void equivalent_line_of(const visit_ctx *c, const double (*q)[3], int nc, const chain_weights *cw,
                               const double r1[3], const double r2[3], equivalent_line *L)
{
    const double inv_W = 1.0 / cw->W;
    for (int a = 0; a < 3; a++) L->Q1[a] = L->Q2[a] = 0.0;
    for (int i = 0; i < nc; i++) {
        const double wi = cw->w[i] * inv_W;
        for (int a = 0; a < 3; a++) {
            L->Q1[a] += wi * q[i][a];
            L->Q2[a] += wi * q[i + 1][a];
        }
    }
    for (int a = 0; a < 3; a++) {
        L->Qc[a] = 0.5 * (L->Q1[a] + L->Q2[a]);
        L->M[a] = L->Q2[a] - L->Q1[a];
    }
    L->lambda = sqrt(dot3(L->M, L->M));
    L->folded = L->lambda < 0.5 * cw->Lbar;
    L->in_reach = 0;
    if (L->folded) return;
    L->inv_lambda = 1.0 / L->lambda;
    for (int a = 0; a < 3; a++) {
        L->M[a] *= L->inv_lambda;
        L->minus_M[a] = -L->M[a];
    }
    double along;
    L->in_reach = line_segment_distance(L->Qc, L->M, r1, r2, &along) <= c->table->h_max + TPM_REACH_MARGIN;
}

/* Adds -g grad(D_i - D_hi,i) to r1, r2 and the two nodes of chain segment i: the force of an energy
 * term g (D_i - D_hi,i) (used for the weight, end-blend and membership gradients, spec 3.7.7); tau_scale
 * is tau_i for the weights w_i (their D_lo does not move with the segment lengths), 1 otherwise. */
static void add_distance_gradient(double g, double tau_scale, const member *e, const double cs[3], const double ns_vec[3],
                                  double ell_s, double Fr1[3], double Fr2[3], double Fqa[3], double Fqb[3])
{
    const double inv_dist = 1.0 / e->dist, ks = tau_scale / (4 * ell_s), km = tau_scale / (4 * e->ell);
    for (int a = 0; a < 3; a++) {
        const double ne = (0.5 * (e->qa[a] + e->qb[a]) - cs[a]) * inv_dist, dq = e->qb[a] - e->qa[a];
        Fr1[a] -= g * (-0.5 * ne + ks * ns_vec[a]);
        Fr2[a] -= g * (-0.5 * ne - ks * ns_vec[a]);
        Fqa[a] -= g * (0.5 * ne + km * dq);
        Fqb[a] -= g * (0.5 * ne - km * dq);
    }
}

/* Membership weight of chain segment i, 0 outside the chain (i < 0 or i >= nc). */
static inline double segment_membership(const chain_weights *cw, int i, int nc) { return i >= 0 && i < nc ? cw->m[i] : 0.0; }

/* Relevance rho_i = 1 - (1 - m_{i-1})(1 - m_i) of chain node i for the kink blend (see visit_chain). */
static inline double node_relevance(const chain_weights *cw, int i, int nc)
{
    return 1.0 - (1.0 - segment_membership(cw, i - 1, nc)) * (1.0 - segment_membership(cw, i, nc));
}

/* A raw semi-infinite sum of the visit: the first records its u_s-table cells for the segment's next visit,
 * which asks for them before its scan (hints only, as the G cells). */
static inline void visit_semi_raw(const visit_ctx *c, thread_acc *acc, const double r1[3], const double r2[3],
                                  const double e[3], const double dir[3], tn_tpm_result *out)
{
    if (acc->semi_done) {
        tn_tpm_segment_semi_raw(c->table, c->k, r1, r2, e, dir, out);
        return;
    }
    tn_tpm_segment_semi_raw_cells(c->table, c->k, r1, r2, e, dir, out, acc->semi_rec);
    acc->semi_done = 1;
}

/* Equivalent-tube energy U(s, c) of one chain (spec 3.7.5-3.7.7) for the full visit (the caller halves
 * it), with the forces -grad U added to Fr1, Fr2 and Fq (chain nodes 0..nc). *folded is set when the
 * folded-chain guard (3.7.4 c) applies; nothing is computed then.
 *
 * Tube ends (decided; replaces U_ST + sum W_k delta_k of spec 3.7.6): with the raw semi-infinite sums
 * Q_a = SST(E_a, +M), Q_b = SST(E_b, -M) and Q'_b = SST(E_b, +M) (spec 3.4 before the deficit form),
 *   U = (1 - W_a)(1 - W_b) U_ST + W_a Q_a + (1 - W_a) W_b Q_b - W_a W_b Q'_b,
 * which is U_ST without ends, Q_a or Q_b with one fully weighted end, Q_a - Q'_b (the finite equivalent
 * tube of spec 3.6) with two, and a C1 blend in the end weights W_k in between. By u_s(x) + u_s(-x) =
 * u_inf this equals the spec's form plus f (Q_inf - U_ST), f = 1 - (1 - W_a)(1 - W_b), Q_inf the
 * 20-point quadrature of the ST integrand: where an end is in reach, the whole chain energy is one
 * quadrature, so the part of the equivalent line behind a tube end is never first counted by the
 * G integral and then cancelled by a quadrature of u_inf. That cancellation failed where the line
 * behind an end passes through s (a tube pointing at the side of s, an end pressed against it: eV
 * to 1e12 eV of error) and needed the hard T-junction and end-against-side switches; both are gone.
 * Where an end is in reach but far from the crossing, Q_inf differs from U_ST by the quadrature error
 * (~1e-5 eV at contact), blended away smoothly over the end segment's C3 zone. */
static double chain_form(const visit_ctx *c, thread_acc *acc, const double r1[3], const double r2[3], const double cs[3], double ell_s,
                         int nc, const double (*q)[3], const int *node, const member *mem, const chain_weights *cw,
                         const equivalent_line *L, double Fr1[3], double Fr2[3], double (*Fq)[3], int *folded, int *active)
{
    const double *w = cw->w, *dw = cw->dw, *tau = cw->tau, W = cw->W;
    const double inv_W = 1.0 / W;
    *active = 0; /* until past the reach checks: no force was added */
    *folded = L->folded;
    if (*folded || !L->in_reach) return 0.0;
    const double *Q1 = L->Q1, *Q2 = L->Q2, *Qc = L->Qc, *M = L->M, *minus_M = L->minus_M, inv_lambda = L->inv_lambda;

    /* Tube ends (3.7.6): placement E_k at the distance D_k of the end node from Q_c, end weights W_k. */
    struct {
        int seg, end_node;
        double W, dW, D, n[3], E[3];
    } ends[2];
    const int is_end[2] = {mem[0].tube_end & 1, (mem[nc - 1].tube_end & 2) != 0};
    for (int side = 0; side < 2; side++) {
        ends[side].W = ends[side].dW = 0.0;
        if (!is_end[side]) continue;
        const int seg = side == 0 ? 0 : nc - 1;
        const double *qe = side == 0 ? q[0] : q[nc];
        double dS, We = smooth_step((mem[seg].dist - mem[seg].d_hi) / TPM_MEMBER_MARGIN, &dS);
        if (We <= 0.0) continue;
        double nvec[3], D;
        for (int a = 0; a < 3; a++) nvec[a] = qe[a] - Qc[a];
        D = sqrt(dot3(nvec, nvec));
        if (D < 1e-6)
            for (int a = 0; a < 3; a++) nvec[a] = side == 0 ? -M[a] : M[a];
        else
            for (int a = 0; a < 3; a++) nvec[a] /= D;
        ends[side].seg = seg;
        ends[side].end_node = side == 0 ? 0 : nc;
        ends[side].W = We;
        ends[side].dW = dS / TPM_MEMBER_MARGIN;
        ends[side].D = D;
        for (int a = 0; a < 3; a++) {
            ends[side].n[a] = nvec[a];
            ends[side].E[a] = side == 0 ? Qc[a] - D * M[a] : Qc[a] + D * M[a];
        }
    }
    const double Wa = ends[0].W, Wb = ends[1].W;
    /* Line-fixed evaluations (3.7.7 step 1) with their coefficients in U; one with a zero coefficient
     * is not needed for U nor for dU/dW_k where dW_k != 0. */
    const double c_st = (1.0 - Wa) * (1.0 - Wb), c_a = Wa, c_b = (1.0 - Wa) * Wb, c_bp = -Wa * Wb;
    tn_tpm_result ev[4]; /* ST, Q_a, Q_b, Q'_b */
    const double coef[4] = {c_st, c_a, c_b, c_bp};
    if (c_st != 0.0) {
        tn_tpm_segment_infinite(c->table, c->k, r1, r2, Qc, M, &ev[0]);
        for (int x = 0; x < 2; x++) /* remembered for the next visit of this segment */
            if (ev[0].g_cell[x] >= 0 && acc->g_nrec < TPM_G_SLOTS) acc->g_rec[acc->g_nrec++] = ev[0].g_cell[x];
    }
    acc->stats.chain_ends += c_a != 0.0 || c_b != 0.0 || c_bp != 0.0;
    if (c_a != 0.0) visit_semi_raw(c, acc, r1, r2, ends[0].E, M, &ev[1]);
    if (c_b != 0.0) visit_semi_raw(c, acc, r1, r2, ends[1].E, minus_M, &ev[2]);
    if (c_bp != 0.0) visit_semi_raw(c, acc, r1, r2, ends[1].E, M, &ev[3]);
    double energy = 0.0, F1[3] = {0, 0, 0}, F2[3] = {0, 0, 0}, u_ev[4] = {0, 0, 0, 0}, ue_ev[4] = {0, 0, 0, 0};
    for (int x = 0; x < 4; x++) {
        if (coef[x] == 0.0) continue;
        u_ev[x] = ev[x].energy;
        ue_ev[x] = ev[x].u_e;
        energy += coef[x] * ev[x].energy;
        for (int a = 0; a < 3; a++) {
            F1[a] += coef[x] * ev[x].f1[a];
            F2[a] += coef[x] * ev[x].f2[a];
        }
    }
    if (energy == 0.0 && Wa == 0.0 && Wb == 0.0) return 0.0; /* out of reach: all forces vanish */
    *active = 1;
    for (int i = 0; i <= nc; i++) Fq[i][0] = Fq[i][1] = Fq[i][2] = 0.0;

    /* Reaction on the reference pair (Q1, Q2), 3.7.7 step 1 (linear in the line-fixed forces). */
    double FT[3], MT[3], a1[3], a2[3], c1[3], c2[3], P1[3], P2[3], MxM[3];
    for (int a = 0; a < 3; a++) {
        FT[a] = -(F1[a] + F2[a]);
        a1[a] = r1[a] - Qc[a];
        a2[a] = r2[a] - Qc[a];
    }
    cross3(a1, F1, c1);
    cross3(a2, F2, c2);
    for (int a = 0; a < 3; a++) MT[a] = -(c1[a] + c2[a]);
    cross3(MT, M, MxM);
    for (int a = 0; a < 3; a++) {
        P1[a] = 0.5 * FT[a] - MxM[a] * inv_lambda;
        P2[a] = 0.5 * FT[a] + MxM[a] * inv_lambda;
    }
    for (int a = 0; a < 3; a++) {
        Fr1[a] += F1[a];
        Fr2[a] += F2[a];
    }
    double ns_vec[3];
    for (int a = 0; a < 3; a++) ns_vec[a] = r2[a] - r1[a];
    /* End position (step 2): d(eta_e)/dD_k = -1 for Q_a and Q_b (their t points into the tube), +1 for
     * Q'_b; g_k = -dU/dD_k. End blend: -(dU/dW_k) grad W_k. */
    const double g_end[2] = {c_a * ue_ev[1], c_b * ue_ev[2] - c_bp * ue_ev[3]};
    for (int side = 0; side < 2; side++) {
        if (ends[side].W == 0.0) continue;
        const double g = g_end[side];
        for (int a = 0; a < 3; a++) {
            Fq[ends[side].end_node][a] += g * ends[side].n[a];
            P1[a] -= 0.5 * g * ends[side].n[a];
            P2[a] -= 0.5 * g * ends[side].n[a];
        }
        if (ends[side].dW != 0.0) {
            const int seg = ends[side].seg;
            const double dU_dW = side == 0 ? -(1.0 - Wb) * u_ev[0] + u_ev[1] - Wb * u_ev[2] - Wb * u_ev[3]
                                           : -(1.0 - Wa) * u_ev[0] + (1.0 - Wa) * u_ev[2] - Wa * u_ev[3];
            add_distance_gradient(dU_dW * ends[side].dW, 1.0, &mem[seg], cs, ns_vec, ell_s, Fr1, Fr2, Fq[seg],
                                  Fq[seg + 1]);
        }
    }
    /* Step 3: P1, P2 to the chain nodes through Q1, Q2 and the weights. */
    for (int i = 0; i < nc; i++) {
        const double wi = w[i] * inv_W;
        for (int a = 0; a < 3; a++) {
            Fq[i][a] += wi * P1[a];
            Fq[i + 1][a] += wi * P2[a];
        }
        if (dw[i] == 0.0) continue;
        double Ci = 0.0;
        for (int a = 0; a < 3; a++) Ci += P1[a] * (q[i][a] - Q1[a]) + P2[a] * (q[i + 1][a] - Q2[a]);
        /* the energy depends on w_i through Q1, Q2: dU/dw_i = -C_i / W */
        add_distance_gradient(-Ci * inv_W * dw[i], tau[i], &mem[i], cs, ns_vec, ell_s, Fr1, Fr2, Fq[i], Fq[i + 1]);
    }
    return energy;
}

/* Kink measure of node i for the chain blend: with t = tan(psi/2) (psi the bending angle, c the cosine
 * of spec 1.4) and x = 2 R_cr t / L0 (the node curvature times R_cr; x = 1 where the bending term
 * buckles), K = 1 - S((x - 1)/(TPM_KINK_WINDOW - 1)): 0 below the buckling curvature, 1 beyond
 * TPM_KINK_WINDOW times it. *dK_dc gets dK/dc. Returns 0 at tube ends. */
static double node_kink(double c, double l0, double kink_radius, double *dK_dc)
{
    *dK_dc = 0.0;
    const double x0 = l0 / (2.0 * kink_radius); /* t at the buckling threshold */
    if (1.0 + c <= x0 * x0 * (1.0 - c)) return 0.0;
    const double x1 = TPM_KINK_WINDOW * x0;
    if (1.0 + c >= x1 * x1 * (1.0 - c)) return 1.0;
    const double t = sqrt((1.0 + c) / (1.0 - c)), span = x1 - x0, tau = (t - x0) / span;
    *dK_dc = 6.0 * tau * (1.0 - tau) / span / ((1.0 - c) * (1.0 - c) * t); /* dt/dc = 1 / ((1 - c)^2 t) */
    return tau * tau * (3.0 - 2.0 * tau);
}

/* Cosine of the bending angle at node i of its tube and its gradient with respect to the previous node,
 * the node and the next node (positions unwrapped around x_i). */
static double bend_cosine(const double xp[3], const double xi[3], const double xn[3], double gp[3], double gi[3],
                          double gn[3])
{
    double u[3], v[3];
    for (int a = 0; a < 3; a++) {
        u[a] = xp[a] - xi[a];
        v[a] = xn[a] - xi[a];
    }
    double lu = sqrt(dot3(u, u)), lv = sqrt(dot3(v, v));
    for (int a = 0; a < 3; a++) {
        u[a] /= lu;
        v[a] /= lv;
    }
    double cs = dot3(u, v);
    for (int a = 0; a < 3; a++) {
        gp[a] = (v[a] - cs * u[a]) / lu;
        gn[a] = (u[a] - cs * v[a]) / lv;
        gi[a] = -(gp[a] + gn[a]);
    }
    return cs;
}

/* Interaction of s with one chain (spec 3.7.4-3.7.8) for one visit; returns the halved visit energy.
 * q: chain nodes 0..nc (unwrapped), node: their system indices, mem: the nc segments.
 *
 * Kinked chains (decided; replaces the hard switch of spec 3.7.4 a on the buckling flags): the visit is
 *   U = B U_chain + (1 - B) U_SS,  B = prod_i (1 - rho_i K_i)  over the chain nodes,
 * with U_SS the unweighted segment-segment sum over the chain (the fallback of 3.7.4), K_i the kink
 * measure of node_kink and rho_i = 1 - (1 - m_{i-1})(1 - m_i) the relevance of node i through the
 * membership weights of its two chain segments (0 for a node whose segments are leaving the member
 * set, so segments entering or leaving never switch the form). The force carries -(U_chain - U_SS)
 * grad B. Unkinked chains (every node below the buckling curvature) use the chain form alone, as
 * before; a chain with a node beyond twice that curvature on a weighted segment uses U_SS alone. */
static double visit_chain(const visit_ctx *c, thread_acc *acc, int i1, int i2, const double r1[3], const double r2[3],
                          const double cs[3], double ell_s, int nc, const double (*q)[3], const int *node,
                          const member *mem, chain_weights *cw, int kinked, const equivalent_line *L)
{
    tn_system *sys = c->sys;
    acc->stats.chain_visits++;
    if (nc > 256) { /* an absurdly long weighted run: the pairwise form */
        acc->stats.chain_fallback++;
        double u = 0.0;
        for (int i = 0; i < nc; i++) u += visit_segment_pair(c, acc, i1, i2, r1, r2, cs, &mem[i], 1.0);
        return u;
    }
    /* Kink factor B (node kinks precomputed per force call; most chains have none). */
    double B = 1.0;
    if (kinked) {
        for (int i = 0; i < nc; i++) {
            double dS;
            cw->m[i] = smooth_step((mem[i].dist - mem[i].d_hi) / TPM_MEMBER_MARGIN, &dS);
            cw->dm[i] = dS / TPM_MEMBER_MARGIN;
        }
        for (int i = 0; i <= nc; i++)
            if (c->node_kink[node[i]] > 0.0) {
                B *= 1.0 - node_relevance(cw, i, nc) * c->node_kink[node[i]];
            }
    }

    double (*Fq)[3] = acc->chain_pos + (nc + 1); /* scratch after the positions (chain_form clears it) */
    double Fr1[3] = {0, 0, 0}, Fr2[3] = {0, 0, 0};
    double u_chain = 0.0;
    int active = 0;
    if (B > 0.0) {
        int folded;
        u_chain = chain_form(c, acc, r1, r2, cs, ell_s, nc, q, node, mem, cw, L, Fr1, Fr2, Fq, &folded, &active);
        if (folded) { /* unreachable while B > 0 with the default kink window (docs/model.md) */
            acc->stats.chain_folded++;
            B = 0.0;
        } else if (!active && B == 1.0) {
            acc->stats.chain_out_of_reach++;
            return 0.0; /* out of reach: no energy, no force */
        }
    }
    if (!active)
        for (int i = 0; i <= nc; i++) Fq[i][0] = Fq[i][1] = Fq[i][2] = 0.0;
    double u_pairs = 0.0; /* halved */
    if (B < 1.0)
        for (int i = 0; i < nc; i++) u_pairs += visit_segment_pair(c, acc, i1, i2, r1, r2, cs, &mem[i], 1.0 - B);
    if (B == 0.0) {
        acc->stats.chain_fallback++;
        return u_pairs;
    }
    /* Blend force -(U_chain - U_SS) grad B (zero where B = 1). */
    double F_out[2][3] = {{0, 0, 0}, {0, 0, 0}}, x_out[2][3] = {{0, 0, 0}, {0, 0, 0}};
    int out_node[2] = {-1, -1};
    if (B < 1.0) {
        acc->stats.chain_blended++;
        for (int a = 0; a < 3; a++) {
            Fr1[a] *= B;
            Fr2[a] *= B;
        }
        for (int i = 0; i <= nc; i++)
            for (int a = 0; a < 3; a++) Fq[i][a] *= B;
        const double du = u_chain - 2.0 * u_pairs;
        double ns_vec[3];
        for (int a = 0; a < 3; a++) ns_vec[a] = r2[a] - r1[a];
        double beta[256]; /* dB/dm_i */
        for (int i = 0; i < nc; i++) beta[i] = 0.0;
        for (int i = 0; i <= nc; i++) {
            const double K = c->node_kink[node[i]];
            if (K <= 0.0) continue;
            const double m_lo = segment_membership(cw, i - 1, nc), m_hi = segment_membership(cw, i, nc);
            const double rho = node_relevance(cw, i, nc);
            /* B without this node's factor (a product over the other kinked nodes) */
            double others = 1.0;
            for (int j = 0; j <= nc; j++)
                if (j != i && c->node_kink[node[j]] > 0.0) others *= 1.0 - node_relevance(cw, j, nc) * c->node_kink[node[j]];
            if (others == 0.0) continue;
            if (i > 0) beta[i - 1] -= others * K * (1.0 - m_hi);
            if (i < nc) beta[i] -= others * K * (1.0 - m_lo);
            /* the kink of node i: its bending cosine through its tube neighbours */
            const int ip = sys->prev[node[i]], in = sys->next[node[i]];
            double xp[3], xn[3], gp[3], gi[3], gn[3];
            for (int a = 0; a < 3; a++) {
                xp[a] = sys->pos[ip][a] - sys->pos[node[i]][a];
                xn[a] = sys->pos[in][a] - sys->pos[node[i]][a];
            }
            tn_box_min_image(&sys->box, xp);
            tn_box_min_image(&sys->box, xn);
            for (int a = 0; a < 3; a++) {
                xp[a] += q[i][a];
                xn[a] += q[i][a];
            }
            const double l0 = 0.5 * (sys->length0[ip] + sys->length0[node[i]]);
            double dK_dc;
            node_kink(bend_cosine(xp, q[i], xn, gp, gi, gn), l0, c->kink_radius, &dK_dc);
            const double g = du * others * rho * dK_dc; /* force = -du dB/dc grad c, dB/dc = -others rho dK/dc */
            for (int a = 0; a < 3; a++) Fq[i][a] += g * gi[a];
            double *fp = i > 0 ? Fq[i - 1] : F_out[0], *fn = i < nc ? Fq[i + 1] : F_out[1];
            for (int a = 0; a < 3; a++) {
                fp[a] += g * gp[a];
                fn[a] += g * gn[a];
            }
            if (i == 0) {
                out_node[0] = ip;
                memcpy(x_out[0], xp, sizeof xp);
            }
            if (i == nc) {
                out_node[1] = in;
                memcpy(x_out[1], xn, sizeof xn);
            }
        }
        for (int i = 0; i < nc; i++)
            if (beta[i] != 0.0 && cw->dm[i] != 0.0)
                add_distance_gradient(du * beta[i] * cw->dm[i], 1.0, &mem[i], cs, ns_vec, ell_s, Fr1, Fr2, Fq[i], Fq[i + 1]);
    }
    add_force(acc, i1, Fr1, 0.5);
    add_force(acc, i2, Fr2, 0.5);
    add_virial(acc, r1, cs, Fr1, 0.5);
    add_virial(acc, r2, cs, Fr2, 0.5);
    for (int i = 0; i <= nc; i++) {
        add_force(acc, node[i], Fq[i], 0.5);
        add_virial(acc, q[i], cs, Fq[i], 0.5);
    }
    for (int k = 0; k < 2; k++)
        if (out_node[k] >= 0) {
            add_force(acc, out_node[k], F_out[k], 0.5);
            add_virial(acc, x_out[k], cs, F_out[k], 0.5);
        }
    const double energy = B * u_chain;
    if (acc->node_energy) { /* spec 3.7.8 (x 1/2): 1/4 to each node of s, 1/4 w_i / W to q_i and q_i+1 */
        acc->node_energy[i1] += 0.125 * energy;
        acc->node_energy[i2] += 0.125 * energy;
        for (int i = 0; i < nc; i++) {
            acc->node_energy[node[i]] += 0.125 * cw->w[i] / cw->W * energy;
            acc->node_energy[node[i + 1]] += 0.125 * cw->w[i] / cw->W * energy;
        }
    }
    return 0.5 * energy + (1.0 - B) * u_pairs;
}

static void reverse_candidates(candidate *m, int n)
{
    for (int i = 0, j = n - 1; i < j; i++, j--) {
        candidate tmp = m[i];
        m[i] = m[j];
        m[j] = tmp;
    }
}

static int compare_candidates(const void *a, const void *b)
{
    const candidate *x = a, *y = b;
    return (x->key > y->key) - (x->key < y->key);
}

/* The full record of candidate m with its nodes at qa, qa + vec (unwrapped); m->dist is the centre
 * distance by now (not its square). */
static void make_member(const visit_ctx *c, const candidate *m, const double qa[3], member *e)
{
    const seg_geom *g = &c->geom[m->t];
    const seg_ids *id = &c->ids[m->t];
    for (int a = 0; a < 3; a++) {
        e->qa[a] = qa[a];
        e->qb[a] = qa[a] + g->vec[a];
    }
    e->ell = g->ell;
    e->length = g->length;
    e->dist = m->dist;
    e->d_hi = m->d_hi;
    e->node_a = id->node_a;
    e->node_b = id->node_b;
    e->kinked = id->kinked;
    e->tube_end = id->tube_end;
}

/* Rings (closed tubes): a run may pass from segment n-1 to segment 0. Rotates each ring's block of
 * candidates (sorted by tube and k) so that it starts after its last gap; runs are then consecutive
 * modulo n. */
static void rotate_rings(const visit_ctx *c, candidate *cand, int nm)
{
    const tn_system *sys = c->sys;
    for (int b0 = 0; b0 < nm;) {
        const int tube_b = c->ids[cand[b0].t].tube;
        int b1 = b0 + 1;
        while (b1 < nm && c->ids[cand[b1].t].tube == tube_b) b1++;
        const tn_tube *tube = &sys->tubes[tube_b];
        if (tube->closed && c->ids[cand[b0].t].k == 0 && c->ids[cand[b1 - 1].t].k == tube->n_nodes - 1) {
            int last_gap = -1;
            for (int m = b0 + 1; m < b1; m++)
                if (c->ids[cand[m].t].k != c->ids[cand[m - 1].t].k + 1) last_gap = m;
            if (last_gap > 0) {
                reverse_candidates(cand + b0, last_gap - b0);
                reverse_candidates(cand + last_gap, b1 - last_gap);
                reverse_candidates(cand + b0, b1 - b0);
            }
        }
        b0 = b1;
    }
}

/* All interactions of segment s (one visit). */
static double visit(const visit_ctx *c, const tn_neigh *nl, tn_vdw_mode mode, thread_acc *acc, int s)
{
    tn_system *sys = c->sys;
    const seg_geom *gs = &c->geom[s];
    const int i1 = c->ids[s].node_a, i2 = c->ids[s].node_b, tube_s = c->ids[s].tube;
    double r1[3], r2[3], cs[3];
    for (int a = 0; a < 3; a++) { /* the segment vector was formed once per force call */
        r1[a] = sys->pos[i1][a];
        r2[a] = r1[a] + gs->vec[a];
        cs[a] = gs->center[a];
    }
    const double ell_s = gs->ell, reach = ell_s + c->r_cut + c->r_skin;
    /* minimum image of the centre differences: the periodic axes and their lengths, hoisted */
    const tn_box *box = &sys->box;
    /* the centre lies within list range + a segment of a periodic face: partners need the minimum image */
    int near_face = 0; /* ghosts lie where their owners have them, wrapped into the box like every node */
    for (int a = 0; a < 3; a++)
        near_face |= box->periodic[a] && (cs[a] - box->lo[a] < c->face_reach || box->hi[a] - cs[a] < c->face_reach);
    /* The G-table cells this segment's last visit read: their misses overlap the scan below (hints only). */
    int *g_slots = c->g_cells + (size_t)s * TPM_G_SLOTS;
    for (int q = 0; q < TPM_G_SLOTS && g_slots[q] >= 0; q++) tn_bicubic_prefetch_cell(&c->table->g_table, (size_t)g_slots[q]);
    acc->g_rec = g_slots, acc->g_nrec = 0;
    int *semi_slots = c->semi_cells + (size_t)s * TN_TPM_SEMI_CELLS;
    for (int q = 0; q < TN_TPM_SEMI_CELLS && semi_slots[q] >= 0; q++)
        tn_bicubic_prefetch_cell(&c->table->u_semi, (size_t)semi_slots[q]);
    acc->semi_rec = semi_slots, acc->semi_done = 0;
    const int px = near_face && box->periodic[0], py = near_face && box->periodic[1], pz = near_face && box->periodic[2];
    const double lx = box->length[0], ly = box->length[1], lz = box->length[2];
    const double ix = box->inv_length[0], iy = box->inv_length[1], iz = box->inv_length[2];
    /* Members (3.7.2, 3.7.4 step 1): centre distance below D_hi + C3. */
    candidate *cand = acc->candidates;
    int nm = 0;
    const int row_end = nl->offset[s + 1];
    for (int p = nl->offset[s]; p < row_end; p++) {
        const int t = nl->partner[p];
#if defined(__GNUC__)
        if (p + 8 < row_end) __builtin_prefetch(&c->geom[nl->partner[p + 8]]); /* the records lie scattered */
#endif
        const seg_geom *g = &c->geom[t];
        double mid[3] = {g->center[0] - cs[0], g->center[1] - cs[1], g->center[2] - cs[2]};
        if (px) mid[0] -= lx * tn_round_nearest(mid[0] * ix);
        if (py) mid[1] -= ly * tn_round_nearest(mid[1] * iy);
        if (pz) mid[2] -= lz * tn_round_nearest(mid[2] * iz);
        const double d_hi = reach + g->ell, d_mem = d_hi + TPM_MEMBER_MARGIN, d2 = dot3(mid, mid);
        /* The record is written at cand[nm] either way and kept by counting it: whether a partner is a
         * member is a coin toss in a film (a branch on it was mispredicted about three times a visit in the
         * (26,0) bench film, by callgrind's branch simulation; skipping it made the bundled film 10 % faster). */
        candidate *m = &cand[nm];
        m->t = t;
        m->dist = d2; /* squared until the member is made (most are in chains without weight) */
        m->d_hi = d_hi;
        m->weighted = d2 < d_hi * d_hi;
        for (int a = 0; a < 3; a++) m->mid[a] = mid[a];
        int keep = d2 < d_mem * d_mem;
        if (c->own_tube_check && keep && c->ids[t].tube == tube_s &&
            tn_system_index_distance(sys, c->ids[t].node_a, i1) <= TN_TPM_OWN_TUBE_EXCLUSION)
            keep = 0;
#if defined(__GNUC__)
        __builtin_prefetch(&c->ids[t]); /* read by the grouping below */
#endif
        nm += keep;
    }
    if (nm == 0) return 0.0;
    if (!c->tube_order) { /* rows are sorted by segment index; runs need (tube, k) order */
        for (int i = 0; i < nm; i++) cand[i].key = (long long)c->ids[cand[i].t].tube << 32 | (unsigned)c->ids[cand[i].t].k;
        qsort(cand, (size_t)nm, sizeof *cand, compare_candidates);
    }
    if (c->has_rings) rotate_rings(c, cand, nm);
    double energy = 0.0;
    member *mem = acc->members;
    double (*q)[3] = acc->chain_pos;
    int *node = acc->chain_node;
    chain_weights weights, *cw = &weights; /* of the chain under way */
    for (int first = 0; first < nm;) {
        candidate *m0 = &cand[first];
        double qa0[3];
        if (mode == TN_VDW_SEGMENT_SEGMENT || c->ids[m0->t].tube == tube_s) {
            for (int a = 0; a < 3; a++) qa0[a] = cs[a] + m0->mid[a] - 0.5 * c->geom[m0->t].vec[a];
            /* own tube (beyond N_ex) and the segment-segment mode: pairwise, unweighted */
            m0->dist = sqrt(m0->dist);
            make_member(c, m0, qa0, &mem[0]);
            energy += visit_segment_pair(c, acc, i1, i2, r1, r2, cs, &mem[0], 1.0);
            first++;
            continue;
        }
        /* the run of consecutive segments of one tube (each member once: a ring's run is at most the ring) */
        int last = first, weighted = m0->weighted;
        while (last + 1 < nm && (!c->runs_by_index || cand[last + 1].t == cand[last].t + 1) &&
               c->ids[cand[last + 1].t].node_a == c->ids[cand[last].t].node_b) {
            last++;
            weighted |= cand[last].weighted;
        }
        const int nc = last - first + 1;
        if (!weighted) { /* every weight w_i is zero (3.7.4 b): the chain does not interact */
            first = last + 1;
            continue;
        }
        /* Chain nodes unwrapped along the chain from the first member's image (3.7.4 step 4); the
         * members carry the chain's image. */
        for (int a = 0; a < 3; a++) q[0][a] = cs[a] + m0->mid[a] - 0.5 * c->geom[m0->t].vec[a];
        for (int i = 0; i < nc; i++)
            for (int a = 0; a < 3; a++) q[i + 1][a] = q[i][a] + c->geom[cand[first + i].t].vec[a];
        /* The weights and the equivalent line come first, from the candidates: a chain that carries no
         * weight (3.7.4 b) or whose line lies beyond reach needs no member records (41 % of the visits in
         * the bundled film: its second shell). A kinked chain goes on whether or not its line reaches:
         * its segment-segment part counts either way. */
        int kinked = 0;
        equivalent_line line;
        if (nc <= 256) {
            kinked = chain_weights_of(c, cand + first, nc, cw);
            if (cw->W <= 1e-6) { /* the chain does not interact (its segments are beyond reach) */
                acc->stats.chain_visits++;
                first = last + 1;
                continue;
            }
            cw->Lbar /= cw->W;
            equivalent_line_of(c, (const double(*)[3])q, nc, cw, r1, r2, &line);
            if (!kinked && !line.folded && !line.in_reach) { /* out of reach: no energy, no force */
                acc->stats.chain_visits++;
                acc->stats.chain_out_of_reach++;
                first = last + 1;
                continue;
            }
        } else {
            for (int i = 0; i < nc; i++) cand[first + i].dist = sqrt(cand[first + i].dist);
        }
        for (int i = 0; i < nc; i++) {
            make_member(c, &cand[first + i], q[i], &mem[i]);
            node[i] = mem[i].node_a;
        }
        node[nc] = mem[nc - 1].node_b;
        energy += visit_chain(c, acc, i1, i2, r1, r2, cs, ell_s, nc, (const double(*)[3])q, node, mem, cw, kinked, &line);
        first = last + 1;
    }
    return energy;
}

/* The segments split into `team` blocks of consecutive segments of about equal cost, the cost of a visit
 * taken as its list row plus a fixed part (a function of the list alone: the assignment, and with it the
 * order of the force sums, is the same for the same state and thread count): the first segment of block t
 * (0 < t < team). Consecutive segments are neighbours along tubes, so a block also keeps its partners'
 * records in cache. */
static int block_start(const tn_neigh *nl, int team, int t)
{
    /* A visit's cost besides its row, in partners. Timed visit by visit (rdtsc, one thread), a visit cost 93
     * cycles a partner and 4 besides on the reference film (2.6 partners a row): with 8 the first half of
     * that film (2.9 partners a row against 2.3) took 1.29 times the second's time on two threads, with 1
     * 1.05 times. The (26,0) film's visits cost more besides their rows (818 cycles for 5.8 partners: its
     * chains' quadratures), and its two blocks balance at 8 to 16 (with 1 the second block took 198 us and
     * the first 176, whichever thread took which). 4 is the compromise: against 1, the reference film's vdW
     * time on two threads +2 %, the (26,0) film's -3 %, the bundled film's the same. */
    enum { FIXED_COST = 4 };
    const int ns = nl->n_segments;
    const double total = (double)nl->offset[ns] + (double)FIXED_COST * ns, target = total * t / team;
    int lo = 0, hi = ns; /* the first s whose cost up to s + 1 exceeds the target (ns: none) */
    while (lo < hi) {
        const int mid = lo + (hi - lo) / 2;
        if ((double)nl->offset[mid + 1] + (double)FIXED_COST * (mid + 1) <= target)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

static tn_status reserve_thread_scratch(thread_acc *acc, int max_row)
{
    TN_TRY(tn_reserve((void **)&acc->members, &acc->cap_members, (size_t)max_row + 1, sizeof *acc->members,
                      "vdw members"));
    TN_TRY(tn_reserve((void **)&acc->candidates, &acc->cap_candidates, (size_t)max_row + 1, sizeof *acc->candidates,
                      "vdw members"));
    const size_t old_cap = acc->cap_chain;
    TN_TRY(tn_reserve((void **)&acc->chain_pos, &acc->cap_chain, 2 * ((size_t)max_row + 2), sizeof *acc->chain_pos,
                      "vdw chain"));
    if (acc->cap_chain != old_cap || !acc->chain_node) {
        int *grown = realloc(acc->chain_node, acc->cap_chain * sizeof *acc->chain_node);
        if (!grown) return tn_error(TN_ERR_NOMEM, "vdw chain nodes");
        acc->chain_node = grown;
    }
    return TN_OK;
}

/* Kink measure of node i (node_kink) from its two segment vectors u = x_i - x_prev and v = x_next - x_i
 * (minimum image); 0 below the buckling curvature without a root. */
static inline double kink_of(const tn_system *sys, int i, const double u[3], const double v[3], double half_inv_radius,
                      double kink_radius)
{
    const int ip = sys->prev[i];
    const double l0 = 0.5 * (sys->length0[ip] + sys->length0[i]), x0 = l0 * half_inv_radius;
    /* below the buckling curvature (tan^2(psi/2) <= x0^2, the common case): |u||v| (1 - x0^2) <= (u.v) (1 + x0^2) */
    const double uv = dot3(u, v), a = 1.0 - x0 * x0, b = 1.0 + x0 * x0;
    if (uv > 0.0 && a > 0.0 && dot3(u, u) * dot3(v, v) * a * a <= uv * uv * b * b) return 0.0;
    double dK_dc;
    return node_kink(-uv / sqrt(dot3(u, u) * dot3(v, v)), l0, kink_radius, &dK_dc);
}

/* The minimum-image vector x_j - x_i. */
static inline void segment_vector(const tn_system *sys, int i, int j, double v[3])
{
    for (int a = 0; a < 3; a++) v[a] = sys->pos[j][a] - sys->pos[i][a];
    tn_box_min_image(&sys->box, v);
}

/* The first segment of this thread's block of visits and the first after it, found by each thread itself
 * (block_start bisects: its cost function increases with s), so no thread waits for a shared split. */
static void own_block(const tn_neigh *nl, int team, int tid, int *first, int *end)
{
    *first = tid == 0 ? 0 : block_start(nl, team, tid);
    *end = tid + 1 == team ? nl->n_segments : block_start(nl, team, tid + 1);
}

/* On every thread of a region (or alone): the segment records, kinks and flags, the visits, the reduction.
 * Two barriers: the records before the visits, the visits before the reduction. */
static void vdw_body(tn_term *self)
{
    vdw_pass *pass = &((vdw_data *)self->data)->pass;
    vdw_data *d = pass->d;
    tn_system *sys = pass->sys;
    const tn_neigh *nl = pass->nl;
    const tn_tpm_table *table = d->table;
    const double radius = table->params.radius;
    const int n = pass->n, ns = pass->ns, tid = tn_thread_index(), team = tn_team_size();
    thread_acc *acc = &d->acc[tid];
    /* This thread's block of visits (a function of the list alone) and its scratch for their rows. */
    int first, end, max_row = 0;
    own_block(nl, team, tid, &first, &end);
    for (int s = first; s < end; s++)
        if (nl->offset[s + 1] - nl->offset[s] > max_row) max_row = nl->offset[s + 1] - nl->offset[s];
    acc->failed = reserve_thread_scratch(acc, max_row) != TN_OK;
    acc->force = d->thread_forces + (size_t)tid * n * 3;
    acc->node_energy = pass->request->node_energy ? d->thread_node_energy + (size_t)tid * n : NULL;
    memset(acc->virial, 0, sizeof acc->virial);
    memset(&acc->stats, 0, sizeof acc->stats);
    acc->want_virial = pass->request->virial;
    memset(acc->force, 0, (size_t)n * 3 * sizeof(double)); /* each thread clears its own buffer */
    if (acc->node_energy) memset(acc->node_energy, 0, (size_t)n * sizeof(double));
    /* The segment records; this thread's longest segment (the list must reach every member, spec 3.7.3) and
     * how far a segment centre lies beyond a periodic face [A]; the kink measure of the segment's first node
     * and the kink flag (the chain blend of visit_chain; the cosine is that of the bending term, from the
     * same minimum-image segment vectors), and whether the segment indices increase with (tube, k): rows
     * sorted by segment index are then in run order. Rows sorted by gid (a sub-domain with ghosts) are when
     * gid order is: owned nodes and ghosts each come in gid order, and (tube, k) increasing along each block
     * shows it (a distributed sample numbers its nodes along tubes). Each segment's own record only: the
     * vectors of the neighbouring segments a kink needs are formed again here, so no thread waits for
     * another's records before the visits. */
    const int chain_mode = d->mode == TN_VDW_SEGMENT_CHAIN;
    const double half_inv_radius = 0.5 / d->kink_radius;
    double longest = 0.0, outside = 0.0;
    int in_order = 1;
    /* the next segment's vector and its first node's kink measure, formed for this one's kink flag, carried
     * to the next iteration (a thread's segments are consecutive: most vectors and measures are formed once) */
    int carry_node = -1;
    double carry_v[3] = {0, 0, 0}, carry_kink = 0.0;
#pragma omp for schedule(static) nowait
    for (int s = 0; s < ns; s++) {
        const int i = nl->segment_node[s], j = sys->next[i];
        const int carried = carry_node == i;
        double v[3];
        if (carried)
            memcpy(v, carry_v, sizeof v);
        else
            segment_vector(sys, i, j, v);
        const double v2 = dot3(v, v);
        if (v2 > longest) longest = v2; /* comparisons, not fmax: a libm call each at -O3 (NaN rules) */
        seg_geom *g = &d->geom[s];
        for (int a = 0; a < 3; a++) {
            g->vec[a] = v[a];
            g->center[a] = sys->pos[i][a] + 0.5 * v[a];
        }
        g->ell = half_diagonal(sqrt(v2), radius);
        const double half2 = g->ell * g->ell - radius * radius;
        g->length = half2 > 0.0 ? 2.0 * sqrt(half2) : 0.0;
        for (int a = 0; a < 3; a++)
            if (sys->box.periodic[a]) {
                const double below = sys->box.lo[a] - g->center[a], above = g->center[a] - sys->box.hi[a];
                if (below > outside) outside = below;
                if (above > outside) outside = above;
            }
        double kink_i = carried ? carry_kink : 0.0, kink_j = 0.0;
        if (!carried && chain_mode && sys->prev[i] >= 0) {
            double u[3];
            segment_vector(sys, sys->prev[i], i, u);
            kink_i = kink_of(sys, i, u, v, half_inv_radius, d->kink_radius);
        }
        const int jn = sys->next[j];
        carry_node = -1;
        if (jn >= 0) { /* node j's own segment writes its measure; here only the flag */
            segment_vector(sys, j, jn, carry_v);
            if (chain_mode) kink_j = kink_of(sys, j, v, carry_v, half_inv_radius, d->kink_radius);
            carry_node = j, carry_kink = kink_j;
        }
        d->node_kink[i] = kink_i;
        if (jn < 0) d->node_kink[j] = 0.0; /* a tube's last node starts no segment */
        d->ids[s] = (seg_ids){i, j, sys->tube[i], sys->k[i], kink_i > 0.0 || kink_j > 0.0,
                              (sys->prev[i] < 0) | (jn < 0) << 1, {0, 0}};
        if (s == 0 || (nl->rows_by_gid && i >= sys->n_nodes && nl->segment_node[s - 1] < sys->n_nodes))
            continue; /* the first ghost segment starts a block of its own */
        const int h = nl->segment_node[s - 1];
        in_order &= sys->tube[h] < sys->tube[i] || (sys->tube[h] == sys->tube[i] && sys->k[h] < sys->k[i]);
    }
    acc->longest = longest, acc->outside = outside, acc->in_order = in_order;
#pragma omp barrier
    /* Every thread takes the whole list's results from the partials (the same values, the same decisions) */
    int failed = 0;
    for (int t = 0; t < team; t++) {
        if (d->acc[t].longest > longest) longest = d->acc[t].longest;
        if (d->acc[t].outside > outside) outside = d->acc[t].outside;
        in_order &= d->acc[t].in_order, failed |= d->acc[t].failed;
    }
    const double needed =
        2.0 * half_diagonal(sqrt(longest), radius) + table->params.r_cut + TPM_SKIN_IN_WEIGHTS + TPM_MEMBER_MARGIN;
    if (tid == 0) {
        pass->longest = longest, pass->needed = needed;
        pass->range_error = needed > nl->cutoff, pass->team = team, pass->failed = failed;
    }
    if (needed > nl->cutoff || failed) return; /* every thread leaves here (reported by the caller) */
    /* Every centre lies within `outside` of the box (positions are wrapped each step: about half a segment).
     * A segment whose centre is farther than face_reach from every periodic face finds each partner within
     * the list range in the image of the partner's stored centre (any other image lies L away, beyond the
     * box): its row needs no minimum image. */
    const double face_reach = nl->cutoff + nl->skin + 2.0 * outside + 1.0;
    visit_ctx ctx = {.table = table, .k = &d->constants, .sys = sys, .radius = radius, .r_cut = table->params.r_cut,
                     .r_skin = d->r_skin, .geom = d->geom, .ids = d->ids,
                     .own_tube_check = nl->n_exclude < TN_TPM_OWN_TUBE_EXCLUSION, .has_rings = pass->has_rings,
                     .tube_order = in_order, .runs_by_index = in_order && !pass->has_rings && !nl->rows_by_gid,
                     .node_kink = d->node_kink, .kink_radius = d->kink_radius, .face_reach = face_reach,
                     .g_cells = d->g_cells, .semi_cells = d->semi_cells};
    /* a fixed assignment (bitwise reproducible per thread count): one block of consecutive segments */
    const tn_vdw_mode mode = d->mode;
    for (int s = first; s < end; s++) {
        d->segment_energy[s] = visit(&ctx, nl, mode, acc, s);
        for (int q = acc->g_nrec; q < TPM_G_SLOTS; q++) acc->g_rec[q] = -1; /* fewer cells than last time */
        if (!acc->semi_done) acc->semi_rec[0] = -1; /* no tube end this time */
    }
    /* Reduce the thread buffers in thread order (bitwise reproducible for a given thread count), once the
     * barrier has seen every visit done. */
    const int node_energy = pass->request->node_energy;
#pragma omp barrier
#pragma omp for schedule(static) nowait /* the region's end waits */
    for (int i = 0; i < n; i++)
        for (int t = 0; t < team; t++) {
            for (int a = 0; a < 3; a++) sys->force[i][a] += d->acc[t].force[3 * i + a];
            if (node_energy) sys->node_energy[i] += d->acc[t].node_energy[i];
        }
}

static tn_status vdw_begin(tn_term *self, tn_system *sys, const struct tn_neigh *nl, const tn_ff_request *request,
                           int *threads_wanted)
{
    vdw_data *d = self->data;
    const tn_tpm_table *table = d->table;
    const double radius = table->params.radius;
    if (!nl) return tn_error(TN_ERR_STATE, "vdw: the tubular potential needs the segment neighbour list");
    for (int t = 0; t < sys->n_types; t++)
        if (fabs(sys->types[t].radius - radius) > 1e-9)
            return tn_error(TN_ERR_INPUT, "vdw: tube type (%d,%d) has radius %g A, the tables are for %g A; one "
                                          "chirality per sample",
                            sys->types[t].n1, sys->types[t].n2, sys->types[t].radius, radius);
    const int n = sys->n_nodes + sys->n_ghost, ns = nl->n_segments;
    const int threads = ns >= TN_PAR_MIN_SEGMENTS ? tn_num_threads() : 1;
    TN_TRY(tn_reserve((void **)&d->thread_forces, &d->cap_thread_forces, (size_t)threads * n * 3, sizeof(double),
                      "vdw thread forces"));
    if (request->node_energy)
        TN_TRY(tn_reserve((void **)&d->thread_node_energy, &d->cap_thread_node_energy, (size_t)threads * n,
                          sizeof(double), "vdw node energies"));
    TN_TRY(tn_reserve((void **)&d->segment_energy, &d->cap_segment_energy, (size_t)ns, sizeof(double), "vdw energy"));
    if (d->n_acc < threads) {
        thread_acc *grown = aligned_alloc(64, (size_t)threads * sizeof *grown); /* sizeof is a multiple of 64 */
        if (!grown) return tn_error(TN_ERR_NOMEM, "vdw thread scratch");
        if (d->n_acc) memcpy(grown, d->acc, (size_t)d->n_acc * sizeof *grown);
        memset(grown + d->n_acc, 0, (size_t)(threads - d->n_acc) * sizeof *grown);
        free(d->acc);
        d->acc = grown;
        d->n_acc = threads;
    }
    if (d->cap_geom < (size_t)ns) {
        free(d->geom);
        d->cap_geom = 0;
        d->geom = aligned_alloc(64, (size_t)ns * sizeof *d->geom);
        if (!d->geom) return tn_error(TN_ERR_NOMEM, "vdw segments (%d)", ns);
        d->cap_geom = (size_t)ns;
    }
    TN_TRY(tn_reserve((void **)&d->ids, &d->cap_ids, (size_t)ns, sizeof *d->ids, "vdw segments"));
    TN_TRY(tn_reserve((void **)&d->node_kink, &d->cap_node_kink, (size_t)n, sizeof *d->node_kink, "vdw kinks"));
    TN_TRY(tn_reserve((void **)&d->g_cells, &d->cap_g_cells, (size_t)ns * TPM_G_SLOTS + 1, sizeof *d->g_cells,
                      "vdw table cells"));
    TN_TRY(tn_reserve((void **)&d->semi_cells, &d->cap_semi_cells, (size_t)ns * TN_TPM_SEMI_CELLS + 1,
                      sizeof *d->semi_cells, "vdw table cells"));
    for (size_t i = d->g_cells_set * TPM_G_SLOTS; i < (size_t)ns * TPM_G_SLOTS; i++) d->g_cells[i] = -1;
    for (size_t i = d->g_cells_set * TN_TPM_SEMI_CELLS; i < (size_t)ns * TN_TPM_SEMI_CELLS; i++) d->semi_cells[i] = -1;
    if ((size_t)ns > d->g_cells_set) d->g_cells_set = (size_t)ns;
    d->pass = (vdw_pass){.d = d, .sys = sys, .nl = nl, .request = request, .n = n, .ns = ns, .team = 1};
    for (int t = 0; t < sys->n_tubes && !d->pass.has_rings; t++) d->pass.has_rings = sys->tubes[t].closed;
    *threads_wanted = threads;
    return TN_OK;
}

static tn_status vdw_end(tn_term *self, tn_system *sys, tn_term_result *result)
{
    vdw_data *d = self->data;
    const vdw_pass pass = d->pass;
    const tn_neigh *nl = pass.nl;
    const tn_ff_request *request = pass.request;
    const int ns = pass.ns;
    if (pass.range_error) {
        int worst = 0; /* the longest segment, for the message */
        for (int s = 0; s < ns; s++)
            if (dot3(d->geom[s].vec, d->geom[s].vec) >= pass.longest) {
                worst = nl->segment_node[s];
                break;
            }
        return tn_error(TN_ERR_RANGE,
                        "vdw (step %ld): the segment from node %ld (tube %d, node %d of it) is stretched to %.3g A (rest "
                        "length %.3g A) and needs a neighbour range of %.4g A, the list has %.4g A: the dynamics blew up "
                        "(time step too long, or a force out of range)",
                        sys->step, sys->gid[worst], sys->tube[worst], sys->k[worst], sqrt(pass.longest),
                        sys->length0[worst], pass.needed, nl->cutoff);
    }
    if (pass.failed)
        return tn_error(TN_ERR_NOMEM, "vdw: cannot grow the thread scratch for the list rows of %d segments", ns);
    const int team = pass.team;
    memset(&d->stats, 0, sizeof d->stats);
    for (int t = 0; t < team; t++) {
        d->stats.chain_visits += d->acc[t].stats.chain_visits;
        d->stats.chain_blended += d->acc[t].stats.chain_blended;
        d->stats.chain_fallback += d->acc[t].stats.chain_fallback;
        d->stats.chain_folded += d->acc[t].stats.chain_folded;
        d->stats.chain_out_of_reach += d->acc[t].stats.chain_out_of_reach;
        d->stats.chain_ends += d->acc[t].stats.chain_ends;
    }
    d->total.chain_visits += d->stats.chain_visits;
    d->total.chain_blended += d->stats.chain_blended;
    d->total.chain_fallback += d->stats.chain_fallback;
    d->total.chain_folded += d->stats.chain_folded;
    d->total.chain_out_of_reach += d->stats.chain_out_of_reach;
    d->total.chain_ends += d->stats.chain_ends;
    if (request->energy || request->virial) {
        result->energy += tn_sum_fixed(d->segment_energy, (size_t)ns);
        for (int t = 0; t < team; t++)
            for (int a = 0; a < 3; a++)
                for (int b = 0; b < 3; b++) result->virial[a][b] += d->acc[t].virial[3 * a + b];
    }
    return TN_OK;
}

void tn_vdw_tpm_set_weight_skin(tn_term *term, double r_skin)
{
    ((vdw_data *)term->data)->r_skin = r_skin;
}

void tn_vdw_tpm_set_kink_radius(tn_term *term, double critical_radius)
{
    ((vdw_data *)term->data)->kink_radius = critical_radius;
}

tn_vdw_chain_stats tn_vdw_tpm_chain_stats(const tn_term *term)
{
    return ((const vdw_data *)term->data)->stats;
}

tn_vdw_chain_stats tn_vdw_tpm_chain_stats_total(const tn_term *term)
{
    return ((const vdw_data *)term->data)->total;
}

static void vdw_destroy(tn_term *self)
{
    vdw_data *d = self->data;
    if (d) {
        for (int t = 0; t < d->n_acc; t++) {
            free(d->acc[t].members);
            free(d->acc[t].candidates);
            free(d->acc[t].chain_pos);
            free(d->acc[t].chain_node);
        }
        free(d->acc);
        free(d->thread_forces);
        free(d->thread_node_energy);
        free(d->segment_energy);
        free(d->geom);
        free(d->g_cells);
        free(d->semi_cells);
        free(d->ids);
        free(d->node_kink);
        free(d);
    }
    free(self);
}

tn_status tn_vdw_tpm_create(const tn_tpm_table *table, tn_vdw_mode mode, tn_term **term)
{
    tn_term *t = calloc(1, sizeof *t);
    vdw_data *d = calloc(1, sizeof *d);
    if (!t || !d) {
        free(t);
        free(d);
        return tn_error(TN_ERR_NOMEM, "cannot allocate the tubular potential term");
    }
    d->table = table;
    d->mode = mode;
    d->r_skin = TPM_SKIN_IN_WEIGHTS;
    d->kink_radius = TPM_KINK_RADIUS;
    d->constants = tn_tpm_constants_for(table->params.radius);
    t->name = "vdw";
    t->kind = TN_TERM_VDW;
    t->needs_neighbors = 1;
    t->compute = tn_term_compute_split;
    t->begin = vdw_begin;
    t->body = vdw_body;
    t->end = vdw_end;
    t->destroy = vdw_destroy;
    t->data = d;
    *term = t;
    return TN_OK;
}
