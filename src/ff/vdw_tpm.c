#include "ff/vdw_tpm.h"
#include "core/error.h"
#include "core/util.h"
#include "ff/term_scratch.h"
#include "ff/tpm_segment.h"
#include "neigh/neigh.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#define TPM_SKIN_IN_WEIGHTS 1.0 /* R_skin of spec 3.7.2 [A] (default; tests may change it) */
#define TPM_MEMBER_MARGIN 10.0  /* C3 of spec 3.7.2: member margin and end-blend width [A] */

/* One member segment of the interaction set of s (spec 3.7.2), unwrapped into the image of c_s. */
typedef struct {
    int node_a, node_b;  /* system nodes of the segment (k, k + 1) */
    int tube, k;
    double qa[3], qb[3];
    double length, ell, dist, d_hi;
} member;

/* Per-thread accumulators. */
typedef struct {
    double *force;        /* (n * 3) */
    double *node_energy;  /* (n) or NULL */
    double virial[9];
    int want_virial;      /* the request asks for the virial (deformation runs do not) */
    member *members;
    size_t cap_members;
    double (*chain_pos)[3];
    int *chain_node;
    size_t cap_chain;
} thread_acc;

typedef struct {
    const tn_tpm_table *table;
    tn_vdw_mode mode;
    double r_skin;
    tn_tpm_constants constants;
    double *thread_forces;
    size_t cap_thread_forces;
    double *thread_node_energy;
    size_t cap_thread_node_energy;
    double *segment_energy;      /* (segments): energy of the visits of segment s (already halved) */
    size_t cap_segment_energy;
    double (*seg_center)[3], (*seg_vec)[3], *seg_ell;
    size_t cap_seg_center, cap_seg_vec, cap_seg_ell;
    thread_acc *acc;
    int n_acc;
} vdw_data;

/* Everything a visit needs. */
typedef struct {
    const tn_tpm_table *table;
    const tn_tpm_constants *k;
    tn_system *sys;
    double radius, r_cut, r_skin;
    /* per segment (list index), computed once per force call */
    const double (*seg_center)[3];  /* first node + half the minimum-image segment vector [A] */
    const double (*seg_vec)[3];     /* minimum-image segment vector [A] */
    const double *seg_ell;          /* half-diagonal sqrt((L/2)^2 + R^2) [A] */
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

static int thread_count(void)
{
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

static int thread_id(void)
{
#ifdef _OPENMP
    return omp_get_thread_num();
#else
    return 0;
#endif
}

static inline double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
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

#define TPM_T_JUNCTION_GAP 2.5 /* [A], see visit_chain */
#define TPM_REACH_MARGIN 1.0   /* [A], see visit_chain */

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

/* Segment-segment term of s against one member, halved for the two visits (spec 3.8). */
/* Distance of point p to the segment (r1, r2). */
static double point_segment_distance(const double p[3], const double r1[3], const double r2[3])
{
    double e[3], d[3];
    for (int a = 0; a < 3; a++) e[a] = r2[a] - r1[a], d[a] = p[a] - r1[a];
    double ee = dot3(e, e), t = ee > 0 ? dot3(d, e) / ee : 0.0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    for (int a = 0; a < 3; a++) d[a] -= t * e[a];
    return sqrt(dot3(d, d));
}

static double visit_segment_pair(const visit_ctx *c, thread_acc *acc, int i1, int i2, const double r1[3],
                                 const double r2[3], const double cs[3], const member *m)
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
        add_force(acc, nodes[k], f[k], 0.5);
        add_virial(acc, pos[k], cs, f[k], 0.5);
        if (acc->node_energy) acc->node_energy[nodes[k]] += 0.125 * u; /* spec 3.7.8: 1/4 each, x 1/2 */
    }
    return 0.5 * u;
}

/* Equivalent-tube interaction of s with one chain (spec 3.7.5-3.7.8); returns the visit energy
 * (halved). q: chain nodes 0..nc (unwrapped), node: their system indices, mem: the nc segments. */
static double visit_chain(const visit_ctx *c, thread_acc *acc, int i1, int i2, const double r1[3], const double r2[3],
                          const double cs[3], double ell_s, int nc, const double (*q)[3], const int *node,
                          const member *mem)
{
    tn_system *sys = c->sys;
    const double R = c->radius, d_lo = 2.0 * R + c->r_cut + c->r_skin;
    /* Mode a: a buckled node anywhere in the chain -> segment-segment fallback, unweighted. */
    int buckled = 0;
    for (int i = 0; i <= nc; i++) buckled |= sys->buckled[node[i]];
    /* weights (3.7.2) */
    double w[256], dw[256], tau[256], W = 0.0, Lbar = 0.0;
    if (nc > 256) buckled = 1; /* an absurdly long weighted run: use the pairwise form */
    if (!buckled)
        for (int i = 0; i < nc; i++) {
            double span = mem[i].d_hi - d_lo;
            tau[i] = (mem[i].dist - d_lo) / span;
            w[i] = smooth_step(tau[i], &dw[i]);
            dw[i] /= span;
            W += w[i];
            Lbar += w[i] * mem[i].length;
        }
    double Q1[3] = {0, 0, 0}, Q2[3] = {0, 0, 0}, Qc[3], M[3], lambda = 0.0;
    if (!buckled) {
        if (W <= 1e-6) return 0.0;
        for (int i = 0; i < nc; i++)
            for (int a = 0; a < 3; a++) {
                Q1[a] += w[i] * q[i][a] / W;
                Q2[a] += w[i] * q[i + 1][a] / W;
            }
        for (int a = 0; a < 3; a++) {
            Qc[a] = 0.5 * (Q1[a] + Q2[a]);
            M[a] = Q2[a] - Q1[a];
        }
        lambda = sqrt(dot3(M, M));
        Lbar /= W;
        if (lambda < 0.5 * Lbar) buckled = 1; /* folded chain guard (3.7.4 c) */
        else
            for (int a = 0; a < 3; a++) M[a] /= lambda;
    }
    /* Out of reach: every surface point of the equivalent tube is farther than r_cut from every surface
     * point of s when the axis line is farther than h_max = 2R + r_cut from the segment s; then U_ST, both
     * end deficits and all their derivatives vanish (u_inf = u_semi = 0 beyond h_max). In a bundle the
     * second and third shells of neighbours are members (their weights are not yet zero) but out of
     * reach (in the thin bundles of an annealed (26,0) film this skips ~14 % of the visits). The 1 A
     * margin keeps the skip away from where the tabulated G could still be non-zero. */
    if (!buckled) {
        double along;
        if (line_segment_distance(Qc, M, r1, r2, &along) > c->table->h_max + TPM_REACH_MARGIN) return 0.0;
    }
    /* Decided (not in the spec): when the equivalent line passes within 2R + 2.5 A of the axis of s
     * *behind* a tube end of the chain (the end of a tube pointing at the side of s: a T-junction),
     * the chain uses the segment-segment form. There the end deficit must cancel U_ST over the part
     * of the line outside the tube, but U_ST's G integral excludes the overlap zone (spec 3.3) and
     * the deficit's 20-point quadrature of the steep u_inf does not match it: U_ST + delta lost all
     * meaning (1e12 eV in the reference film) or jumped by eV at close approach. */
    if (!buckled && (sys->prev[node[0]] < 0 || sys->next[node[nc]] < 0)) {
        double along, dist = line_segment_distance(Qc, M, r1, r2, &along);
        if (dist < 2.0 * R + TPM_T_JUNCTION_GAP) {
            double va[3], vb[3];
            for (int a = 0; a < 3; a++) {
                va[a] = q[0][a] - Qc[a];
                vb[a] = q[nc][a] - Qc[a];
            }
            /* end a sits at Q_c - D_a M, end b at Q_c + D_b M (3.7.6) */
            double behind_a = -(along + sqrt(dot3(va, va))), behind_b = along - sqrt(dot3(vb, vb));
            if ((sys->prev[node[0]] < 0 && behind_a > 0.0) || (sys->next[node[nc]] < 0 && behind_b > 0.0)) buckled = 1;
            /* Also when a tube end itself is that close to s: U_ST drops the overlap zone but the deficit
             * of the end still subtracts u_inf there, so an end pressed against the side of s had an
             * energy of -1.6e5 eV (a 10,000 K film blew up; tests/test_vdw.c). */
            if ((sys->prev[node[0]] < 0 && point_segment_distance(q[0], r1, r2) < 2.0 * R + TPM_T_JUNCTION_GAP) ||
                (sys->next[node[nc]] < 0 && point_segment_distance(q[nc], r1, r2) < 2.0 * R + TPM_T_JUNCTION_GAP))
                buckled = 1;
        }
    }
    if (buckled) {
        double u = 0.0;
        for (int i = 0; i < nc; i++) u += visit_segment_pair(c, acc, i1, i2, r1, r2, cs, &mem[i]);
        return u;
    }

    /* Line-fixed evaluations: ST and the end deficits (3.7.6). */
    tn_tpm_result st;
    tn_tpm_segment_infinite(c->table, c->k, r1, r2, Qc, M, &st);
    double energy = st.energy, F1[3], F2[3];
    for (int a = 0; a < 3; a++) {
        F1[a] = st.f1[a];
        F2[a] = st.f2[a];
    }
    struct {
        int active, end_node, seg;
        double W, dW_tau, delta, u_e, n[3];
    } ends[2];
    int has_end[2] = {sys->prev[node[0]] < 0, sys->next[node[nc]] < 0};
    for (int side = 0; side < 2; side++) {
        ends[side].active = 0;
        if (!has_end[side]) continue;
        int seg = side == 0 ? 0 : nc - 1;
        const double *qe = side == 0 ? q[0] : q[nc];
        double nvec[3], D = 0.0;
        for (int a = 0; a < 3; a++) nvec[a] = qe[a] - Qc[a];
        D = sqrt(dot3(nvec, nvec));
        if (D < 1e-6)
            for (int a = 0; a < 3; a++) nvec[a] = side == 0 ? -M[a] : M[a];
        else
            for (int a = 0; a < 3; a++) nvec[a] /= D;
        double dS, We = smooth_step((mem[seg].dist - mem[seg].d_hi) / TPM_MEMBER_MARGIN, &dS);
        if (We <= 0.0) continue;
        double E[3], t[3];
        for (int a = 0; a < 3; a++) {
            t[a] = side == 0 ? M[a] : -M[a];
            E[a] = side == 0 ? Qc[a] - D * M[a] : Qc[a] + D * M[a];
        }
        tn_tpm_result def;
        tn_tpm_segment_semi_deficit(c->table, c->k, r1, r2, E, t, &def);
        ends[side].active = 1;
        ends[side].end_node = side == 0 ? 0 : nc;
        ends[side].seg = seg;
        ends[side].W = We;
        ends[side].dW_tau = dS / TPM_MEMBER_MARGIN;
        ends[side].delta = def.energy;
        ends[side].u_e = def.u_e;
        memcpy(ends[side].n, nvec, sizeof nvec);
        energy += We * def.energy;
        for (int a = 0; a < 3; a++) {
            F1[a] += We * def.f1[a];
            F2[a] += We * def.f2[a];
        }
    }
    if (energy == 0.0 && !ends[0].active && !ends[1].active) return 0.0; /* out of reach: all forces vanish */

    /* Reaction on the reference pair (Q1, Q2), 3.7.7 step 1 (linear in the line-fixed forces). */
    double FT[3], MT[3] = {0, 0, 0}, a1[3], a2[3], c1[3], c2[3], P1[3], P2[3], MxM[3];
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
        P1[a] = 0.5 * FT[a] - MxM[a] / lambda;
        P2[a] = 0.5 * FT[a] + MxM[a] / lambda;
    }
    /* Forces on r1, r2 (x 1/2 for the two visits). */
    double Fr1[3], Fr2[3];
    memcpy(Fr1, F1, sizeof Fr1);
    memcpy(Fr2, F2, sizeof Fr2);
    /* Chain-node forces gathered here, then written once. */
    double (*Fq)[3] = acc->chain_pos + (nc + 1); /* scratch after the positions */
    for (int i = 0; i <= nc; i++) Fq[i][0] = Fq[i][1] = Fq[i][2] = 0.0;
    double ns_vec[3];
    for (int a = 0; a < 3; a++) ns_vec[a] = r2[a] - r1[a];
    for (int side = 0; side < 2; side++) {
        if (!ends[side].active) continue;
        /* End position (step 2). */
        double g = ends[side].W * ends[side].u_e;
        for (int a = 0; a < 3; a++) {
            Fq[ends[side].end_node][a] += g * ends[side].n[a];
            P1[a] -= 0.5 * g * ends[side].n[a];
            P2[a] -= 0.5 * g * ends[side].n[a];
        }
        /* End blend: -dU_k grad W_k (zero while W_k = 1). */
        double wp = ends[side].dW_tau;
        if (wp != 0.0) {
            const member *e = &mem[ends[side].seg];
            double ne[3], mid[3], dq[3];
            for (int a = 0; a < 3; a++) {
                mid[a] = 0.5 * (e->qa[a] + e->qb[a]);
                ne[a] = (mid[a] - cs[a]) / e->dist;
                dq[a] = e->qb[a] - e->qa[a];
            }
            double du = ends[side].delta;
            int ia = ends[side].seg, ib = ends[side].seg + 1;
            for (int a = 0; a < 3; a++) {
                Fr1[a] -= du * wp * (-0.5 * ne[a] + ns_vec[a] / (4 * ell_s));
                Fr2[a] -= du * wp * (-0.5 * ne[a] - ns_vec[a] / (4 * ell_s));
                Fq[ia][a] -= du * wp * (0.5 * ne[a] + dq[a] / (4 * e->ell));
                Fq[ib][a] -= du * wp * (0.5 * ne[a] - dq[a] / (4 * e->ell));
            }
        }
    }
    /* Step 3: P1, P2 to the chain nodes through Q1, Q2 and the weights. */
    for (int i = 0; i < nc; i++) {
        for (int a = 0; a < 3; a++) {
            Fq[i][a] += w[i] / W * P1[a];
            Fq[i + 1][a] += w[i] / W * P2[a];
        }
        if (dw[i] == 0.0) continue;
        double Ci = 0.0, ni[3], dq[3];
        for (int a = 0; a < 3; a++) {
            Ci += P1[a] * (q[i][a] - Q1[a]) + P2[a] * (q[i + 1][a] - Q2[a]);
            ni[a] = (0.5 * (mem[i].qa[a] + mem[i].qb[a]) - cs[a]) / mem[i].dist;
            dq[a] = q[i + 1][a] - q[i][a];
        }
        double s = Ci / W * dw[i];
        for (int a = 0; a < 3; a++) {
            Fr1[a] += s * (-0.5 * ni[a] + tau[i] * ns_vec[a] / (4 * ell_s));
            Fr2[a] += s * (-0.5 * ni[a] - tau[i] * ns_vec[a] / (4 * ell_s));
            Fq[i][a] += s * (0.5 * ni[a] + tau[i] * dq[a] / (4 * mem[i].ell));
            Fq[i + 1][a] += s * (0.5 * ni[a] - tau[i] * dq[a] / (4 * mem[i].ell));
        }
    }
    add_force(acc, i1, Fr1, 0.5);
    add_force(acc, i2, Fr2, 0.5);
    add_virial(acc, r1, cs, Fr1, 0.5);
    add_virial(acc, r2, cs, Fr2, 0.5);
    for (int i = 0; i <= nc; i++) {
        add_force(acc, node[i], Fq[i], 0.5);
        add_virial(acc, q[i], cs, Fq[i], 0.5);
    }
    if (acc->node_energy) { /* spec 3.7.8 (x 1/2): 1/4 to each node of s, 1/4 w_i / W to q_i and q_i+1 */
        acc->node_energy[i1] += 0.125 * energy;
        acc->node_energy[i2] += 0.125 * energy;
        for (int i = 0; i < nc; i++) {
            acc->node_energy[node[i]] += 0.125 * w[i] / W * energy;
            acc->node_energy[node[i + 1]] += 0.125 * w[i] / W * energy;
        }
    }
    return 0.5 * energy;
}

static void reverse_members(member *m, int n)
{
    for (int i = 0, j = n - 1; i < j; i++, j--) {
        member tmp = m[i];
        m[i] = m[j];
        m[j] = tmp;
    }
}

static int compare_members(const void *a, const void *b)
{
    const member *x = a, *y = b;
    if (x->tube != y->tube) return (x->tube > y->tube) - (x->tube < y->tube);
    return (x->k > y->k) - (x->k < y->k);
}

/* All interactions of segment s (one visit). */
static double visit(const visit_ctx *c, const tn_neigh *nl, tn_vdw_mode mode, thread_acc *acc, int s)
{
    tn_system *sys = c->sys;
    const int i1 = nl->segment_node[s], i2 = sys->next[i1];
    double r1[3], r2[3], cs[3];
    for (int a = 0; a < 3; a++) { /* the segment vector was formed once per force call */
        r1[a] = sys->pos[i1][a];
        r2[a] = r1[a] + c->seg_vec[s][a];
        cs[a] = c->seg_center[s][a];
    }
    const double ell_s = c->seg_ell[s], reach = ell_s + c->r_cut + c->r_skin;
    /* Members (3.7.2, 3.7.4 step 1): centre distance below D_hi + C3. */
    int nm = 0, sorted = 1;
    for (int p = nl->offset[s]; p < nl->offset[s + 1]; p++) {
        const int t = nl->partner[p], ja = nl->segment_node[t];
        if (sys->tube[ja] == sys->tube[i1] && tn_system_index_distance(sys, ja, i1) <= TN_TPM_OWN_TUBE_EXCLUSION) continue;
        double mid[3];
        for (int a = 0; a < 3; a++) mid[a] = c->seg_center[t][a] - cs[a];
        tn_box_min_image(&sys->box, mid);
        double d_hi = reach + c->seg_ell[t], d_mem = d_hi + TPM_MEMBER_MARGIN, d2 = dot3(mid, mid);
        if (d2 >= d_mem * d_mem) continue;
        member *m = &acc->members[nm];
        for (int a = 0; a < 3; a++) {
            m->qa[a] = cs[a] + mid[a] - 0.5 * c->seg_vec[t][a];
            m->qb[a] = m->qa[a] + c->seg_vec[t][a];
        }
        m->ell = c->seg_ell[t];
        m->length = 2.0 * sqrt(fmax(m->ell * m->ell - c->radius * c->radius, 0.0));
        m->dist = sqrt(d2);
        m->d_hi = d_hi;
        m->node_a = ja;
        m->node_b = sys->next[ja];
        m->tube = sys->tube[ja];
        m->k = sys->k[ja];
        if (nm > 0 && compare_members(&acc->members[nm - 1], m) > 0) sorted = 0;
        nm++;
    }
    if (nm == 0) return 0.0;
    if (!sorted) qsort(acc->members, (size_t)nm, sizeof *acc->members, compare_members);
    /* Rings (closed tubes): a run may pass from segment n-1 to segment 0. Rotate each ring's block so
     * that it starts after its last gap; runs are then consecutive modulo n. */
    for (int b0 = 0; b0 < nm;) {
        int b1 = b0 + 1;
        while (b1 < nm && acc->members[b1].tube == acc->members[b0].tube) b1++;
        const tn_tube *tube = &sys->tubes[acc->members[b0].tube];
        if (tube->closed && acc->members[b0].k == 0 && acc->members[b1 - 1].k == tube->n_nodes - 1) {
            int last_gap = -1;
            for (int m = b0 + 1; m < b1; m++)
                if (acc->members[m].k != acc->members[m - 1].k + 1) last_gap = m;
            if (last_gap > 0) {
                reverse_members(acc->members + b0, last_gap - b0);
                reverse_members(acc->members + last_gap, b1 - last_gap);
                reverse_members(acc->members + b0, b1 - b0);
            }
        }
        b0 = b1;
    }
    double energy = 0.0;
    for (int first = 0; first < nm;) {
        int last = first;
        const member *m0 = &acc->members[first];
        if (mode == TN_VDW_SEGMENT_SEGMENT || m0->tube == sys->tube[i1]) {
            /* own tube (beyond N_ex) and the segment-segment mode: pairwise, unweighted */
            energy += visit_segment_pair(c, acc, i1, i2, r1, r2, cs, m0);
            first++;
            continue;
        }
        const tn_tube *tube = &sys->tubes[m0->tube];
        while (last + 1 < nm && acc->members[last + 1].tube == m0->tube && last + 1 - first < tube->n_nodes &&
               acc->members[last + 1].k == (tube->closed ? (acc->members[last].k + 1) % tube->n_nodes : acc->members[last].k + 1))
            last++;
        int nc = last - first + 1;
        /* Chain nodes unwrapped along the chain from the first member's image (3.7.4 step 4). */
        double (*q)[3] = acc->chain_pos;
        int *node = acc->chain_node;
        for (int i = 0; i < nc; i++) {
            const member *mi = &acc->members[first + i];
            node[i] = mi->node_a;
            if (i == 0) memcpy(q[0], mi->qa, sizeof q[0]);
            double dab[3];
            for (int a = 0; a < 3; a++) dab[a] = mi->qb[a] - mi->qa[a];
            for (int a = 0; a < 3; a++) q[i + 1][a] = q[i][a] + dab[a];
        }
        node[nc] = acc->members[last].node_b;
        /* Members carry positions in the image of c_s; keep them consistent with the chain image. */
        for (int i = 1; i < nc; i++) {
            member *mi = &acc->members[first + i];
            memcpy(mi->qa, q[i], sizeof q[i]);
            memcpy(mi->qb, q[i + 1], sizeof q[i + 1]);
        }
        energy += visit_chain(c, acc, i1, i2, r1, r2, cs, ell_s, nc, (const double(*)[3])q, node, acc->members + first);
        first = last + 1;
    }
    return energy;
}

static tn_status vdw_compute(tn_term *self, tn_system *sys, const struct tn_neigh *nl, const tn_ff_request *request,
                             tn_term_result *result)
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
    const int threads = ns >= TN_PAR_MIN_SEGMENTS ? thread_count() : 1;
    TN_TRY(tn_reserve((void **)&d->thread_forces, &d->cap_thread_forces, (size_t)threads * n * 3, sizeof(double),
                      "vdw thread forces"));
    if (request->node_energy)
        TN_TRY(tn_reserve((void **)&d->thread_node_energy, &d->cap_thread_node_energy, (size_t)threads * n,
                          sizeof(double), "vdw node energies"));
    TN_TRY(tn_reserve((void **)&d->segment_energy, &d->cap_segment_energy, (size_t)ns, sizeof(double), "vdw energy"));
    if (d->n_acc < threads) {
        thread_acc *grown = realloc(d->acc, (size_t)threads * sizeof *grown);
        if (!grown) return tn_error(TN_ERR_NOMEM, "vdw thread scratch");
        memset(grown + d->n_acc, 0, (size_t)(threads - d->n_acc) * sizeof *grown);
        d->acc = grown;
        d->n_acc = threads;
    }
    /* The list must reach every member (spec 3.7.3) for the current segment lengths. */
    double longest = 0.0;
    int max_row = 0;
#pragma omp parallel for schedule(static) reduction(max : longest, max_row) num_threads(threads)
    for (int s = 0; s < ns; s++) {
        int i = nl->segment_node[s], j = sys->next[i];
        double dr[3] = {sys->pos[j][0] - sys->pos[i][0], sys->pos[j][1] - sys->pos[i][1], sys->pos[j][2] - sys->pos[i][2]};
        tn_box_min_image(&sys->box, dr);
        longest = fmax(longest, dot3(dr, dr));
        int row = nl->offset[s + 1] - nl->offset[s];
        if (row > max_row) max_row = row;
    }
    double needed = 2.0 * half_diagonal(sqrt(longest), radius) + table->params.r_cut + TPM_SKIN_IN_WEIGHTS + TPM_MEMBER_MARGIN;
    if (needed > nl->cutoff)
        return tn_error(TN_ERR_RANGE,
                        "vdw: a segment stretched to %.3g A needs a neighbour range of %.4g A, the list has %.4g A "
                        "(step %ld)",
                        sqrt(longest), needed, nl->cutoff, sys->step);
    for (int t = 0; t < threads; t++) {
        thread_acc *acc = &d->acc[t];
        TN_TRY(tn_reserve((void **)&acc->members, &acc->cap_members, (size_t)max_row + 1, sizeof *acc->members,
                          "vdw members"));
        TN_TRY(tn_reserve((void **)&acc->chain_pos, &acc->cap_chain, 2 * ((size_t)max_row + 2), sizeof *acc->chain_pos,
                          "vdw chain"));
        int *grown = realloc(acc->chain_node, ((size_t)max_row + 2) * sizeof *acc->chain_node);
        if (!grown) return tn_error(TN_ERR_NOMEM, "vdw chain nodes");
        acc->chain_node = grown;
        acc->force = d->thread_forces + (size_t)t * n * 3;
        acc->node_energy = request->node_energy ? d->thread_node_energy + (size_t)t * n : NULL;
        memset(acc->virial, 0, sizeof acc->virial);
        acc->want_virial = request->virial;
    }
    TN_TRY(tn_reserve((void **)&d->seg_center, &d->cap_seg_center, (size_t)ns, sizeof *d->seg_center, "vdw segments"));
    TN_TRY(tn_reserve((void **)&d->seg_vec, &d->cap_seg_vec, (size_t)ns, sizeof *d->seg_vec, "vdw segments"));
    TN_TRY(tn_reserve((void **)&d->seg_ell, &d->cap_seg_ell, (size_t)ns, sizeof *d->seg_ell, "vdw segments"));
#pragma omp parallel for schedule(static) num_threads(threads)
    for (int s = 0; s < ns; s++) {
        int i = nl->segment_node[s], j = sys->next[i];
        double v[3] = {sys->pos[j][0] - sys->pos[i][0], sys->pos[j][1] - sys->pos[i][1], sys->pos[j][2] - sys->pos[i][2]};
        tn_box_min_image(&sys->box, v);
        for (int a = 0; a < 3; a++) {
            d->seg_vec[s][a] = v[a];
            d->seg_center[s][a] = sys->pos[i][a] + 0.5 * v[a];
        }
        d->seg_ell[s] = half_diagonal(sqrt(dot3(v, v)), radius);
    }
    visit_ctx ctx = {table, &d->constants, sys, radius, table->params.r_cut, d->r_skin,
                     (const double(*)[3])d->seg_center, (const double(*)[3])d->seg_vec, d->seg_ell};
    const tn_vdw_mode mode = d->mode;
    int team = 1; /* the threads that really ran (fewer than asked when OMP_DYNAMIC is on) */
#pragma omp parallel num_threads(threads)
    {
#ifdef _OPENMP
#pragma omp master
        team = omp_get_num_threads();
#endif
        thread_acc *acc = &d->acc[thread_id()];
        memset(acc->force, 0, (size_t)n * 3 * sizeof(double)); /* each thread clears its own buffer */
        if (acc->node_energy) memset(acc->node_energy, 0, (size_t)n * sizeof(double));
#pragma omp for schedule(static, 16) /* a fixed assignment: bitwise reproducible per thread count */
        for (int s = 0; s < ns; s++) d->segment_energy[s] = visit(&ctx, nl, mode, acc, s);
    }
    /* Reduce the thread buffers in thread order (bitwise reproducible for a given thread count). */
#pragma omp parallel for schedule(static) num_threads(threads)
    for (int i = 0; i < n; i++)
        for (int t = 0; t < team; t++) {
            for (int a = 0; a < 3; a++) sys->force[i][a] += d->acc[t].force[3 * i + a];
            if (request->node_energy) sys->node_energy[i] += d->acc[t].node_energy[i];
        }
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

static void vdw_destroy(tn_term *self)
{
    vdw_data *d = self->data;
    if (d) {
        for (int t = 0; t < d->n_acc; t++) {
            free(d->acc[t].members);
            free(d->acc[t].chain_pos);
            free(d->acc[t].chain_node);
        }
        free(d->acc);
        free(d->thread_forces);
        free(d->thread_node_energy);
        free(d->segment_energy);
        free(d->seg_center);
        free(d->seg_vec);
        free(d->seg_ell);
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
    d->constants = tn_tpm_constants_for(table->params.radius);
    t->name = "vdw";
    t->kind = TN_TERM_VDW;
    t->needs_neighbors = 1;
    t->compute = vdw_compute;
    t->destroy = vdw_destroy;
    t->data = d;
    *term = t;
    return TN_OK;
}
