#include "ff/bend.h"
#include "core/constants.h"
#include "core/error.h"
#include "core/util.h"
#include "ff/term_scratch.h"
#include <math.h>
#include <stdlib.h>

/* Unit vector, length and inverse length of segment (j, next[j]) for every node j with a next node (owned
 * or ghost): each segment's minimum image, root and division once per call, not once for each of its two
 * triplets. */
typedef struct {
    double e[3], length, inv_length;
} segment_frame;

struct bend_data;
/* One force call: what its parallel part needs. */
typedef struct {
    tn_system *sys;
    struct bend_data *d;
    int n, n_owned, n_blocks, want_sums, node_e;
    int degenerate; /* the centre of a triplet with a zero-length segment, or -1 */
} bend_pass;

typedef struct bend_data {
    bend_pass pass;
    tn_bend_params params;
    double (*node_forces)[3][3];  /* (n) forces of the triplet centred on node i: on prev, on i, on next */
    double *node_energy;          /* (n) bending energy of the triplet centred on i [eV] */
    size_t cap_forces, cap_energy;
    tn_block_sum *blocks;
    size_t cap_blocks;
    segment_frame *frames; /* (n) */
    size_t cap_frames;
} bend_data;

tn_bend_params tn_bend_default_params(void)
{
    tn_bend_params p = {.buckling = 1, .critical_radius = 275.0, .buckling_number = 0.68};
    return p;
}

/* Energy and dU/dc of one triplet; half_inv_rcr = 1 / (2 R_cr). */
static double triplet_energy(const tn_bend_params *p, double half_inv_rcr, double k_bnd, double l0, double c,
                             double *dU_dc, int *buckled)
{
    const double harmonic_prefactor = 2.0 * k_bnd / l0;
    if (p->buckling) {
        /* psi_c = 2 atan(x), x = L0 / (2 R_cr): cos(psi_c) = (1 - x^2) / (1 + x^2); psi >= psi_c where
         * c >= -cos(psi_c), that is c (1 + x^2) + 1 - x^2 >= 0 (no trigonometry, no division) */
        const double x = l0 * half_inv_rcr, x2 = x * x;
        if (c * (1.0 + x2) + (1.0 - x2) >= 0.0) { /* buckled branch, Eq. 2.11 */
            double psi_c = 2.0 * atan(x);
            double k_bcl = p->buckling_number * k_bnd / p->critical_radius;
            double shift = (k_bnd / p->critical_radius) * (p->buckling_number * psi_c - x);
            double s2 = 1.0 - c * c;
            if (s2 < 1e-24) s2 = 1e-24;  /* c -> 1: a fully folded chain */
            *dU_dc = k_bcl / sqrt(s2);   /* d psi / dc = 1 / sqrt(1 - c^2) */
            *buckled = 1;
            return k_bcl * (TN_PI - acos(c)) - shift;
        }
    }
    double one_minus_c = 1.0 - c;
    if (one_minus_c < 1e-12) one_minus_c = 1e-12;
    const double inv = 1.0 / one_minus_c;
    *dU_dc = harmonic_prefactor * 2.0 * inv * inv;
    *buckled = 0;
    return harmonic_prefactor * (1.0 + c) * inv;
}

double tn_bend_energy(const tn_bend_params *params, double k_bnd, double l0, double psi, int *buckled)
{
    double dU_dc;
    return triplet_energy(params, 0.5 / params->critical_radius, k_bnd, l0, cos(TN_PI - psi), &dU_dc, buckled);
}

/* The three passes, on every thread of a region (or alone). */
static void bend_body(tn_term *self)
{
    bend_pass *pass = &((bend_data *)self->data)->pass;
    tn_system *sys = pass->sys;
    bend_data *d = pass->d;
    const int n = pass->n, n_owned = pass->n_owned, n_blocks = pass->n_blocks, want_sums = pass->want_sums,
              node_e = pass->node_e;
    const tn_bend_params *params = &d->params;
    const double half_inv_rcr = 0.5 / params->critical_radius;
    segment_frame *frames = d->frames;
    /* Pass 0: the segment frames. */
#pragma omp for schedule(static)
    for (int j = 0; j < n; j++) {
        const int q = sys->next[j];
        if (q < 0) continue;
        double v[3] = {sys->pos[q][0] - sys->pos[j][0], sys->pos[q][1] - sys->pos[j][1],
                       sys->pos[q][2] - sys->pos[j][2]};
        tn_box_min_image(&sys->box, v);
        const double length = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        frames[j].length = length;
        if (!(length > 1e-10)) continue; /* reported by the triplets that use it */
        const double inv = 1.0 / length;
        frames[j].inv_length = inv;
        for (int a = 0; a < 3; a++) frames[j].e[a] = v[a] * inv;
    }
    /* Pass 1: per internal owned node, the three forces of its triplet (a triplet belongs to the process
     * that owns its centre; its forces on ghosts go back to their owners, parallel/domain.h). Blocks of
     * consecutive nodes in one piece per thread, as the passes before and after. */
#pragma omp for schedule(static)
    for (int b = 0; b < n_blocks; b++) {
        tn_block_sum sum = {0};
        int hi = (b + 1) * TN_BLOCK < n_owned ? (b + 1) * TN_BLOCK : n_owned;
        for (int i = b * TN_BLOCK; i < hi; i++) {
            int p = sys->prev[i], q = sys->next[i];
            if (p < 0 || q < 0) {
                sys->buckled[i] = 0;
                continue;
            }
            /* u = x_p - x_i along -e_p, v = x_q - x_i along e_i */
            const segment_frame *fu = &frames[p], *fv = &frames[i];
            const double lu = fu->length, lv = fv->length;
            if (!(lu > 1e-10 && lv > 1e-10)) {
#pragma omp atomic write
                pass->degenerate = i;
                continue;
            }
            const double inv_lu = fu->inv_length, inv_lv = fv->inv_length;
            const double uh[3] = {-fu->e[0], -fu->e[1], -fu->e[2]}, *vh = fv->e;
            double c = uh[0] * vh[0] + uh[1] * vh[1] + uh[2] * vh[2];
            if (c > 1.0) c = 1.0;
            if (c < -1.0) c = -1.0;
            double l0 = 0.5 * (sys->length0[p] + sys->length0[i]);
            double dU_dc;
            int buckled;
            const double k_bnd = sys->types[sys->type[i]].k_bnd;
            double energy = triplet_energy(params, half_inv_rcr, k_bnd, l0, c, &dU_dc, &buckled);
            sys->buckled[i] = (unsigned char)buckled;
            double (*f)[3] = d->node_forces[i];
            for (int a = 0; a < 3; a++) {
                f[0][a] = -dU_dc * (vh[a] - c * uh[a]) * inv_lu;  /* F = -dU/dc grad c */
                f[2][a] = -dU_dc * (uh[a] - c * vh[a]) * inv_lv;
                f[1][a] = -(f[0][a] + f[2][a]);
            }
            d->node_energy[i] = energy;
            if (want_sums) {
                const double u[3] = {uh[0] * lu, uh[1] * lu, uh[2] * lu};
                const double v[3] = {vh[0] * lv, vh[1] * lv, vh[2] * lv};
                sum.energy += energy;
                tn_virial_add(sum.virial, u, f[0]);
                tn_virial_add(sum.virial, v, f[2]);
            }
        }
        d->blocks[b] = sum;
    }
    /* Pass 2: gather, node i is the "next" of prev[i]'s triplet and the "prev" of next[i]'s; none after a
     * degenerate triplet (the call fails below with the forces untouched). */
    const int gather = tn_shared_flag(&pass->degenerate) < 0 ? n : 0;
#pragma omp for schedule(static) nowait /* the region's end waits */
    for (int i = 0; i < gather; i++) {
        int p = sys->prev[i], q = sys->next[i];
        double f[3] = {0.0, 0.0, 0.0}, e = 0.0;
        /* (unsigned) j < n_owned: j >= 0 and owned, in one comparison */
        if (p >= 0 && q >= 0 && i < n_owned) {
            for (int a = 0; a < 3; a++) f[a] += d->node_forces[i][1][a];
            if (node_e) e += 0.5 * d->node_energy[i];
        }
        if ((unsigned)p < (unsigned)n_owned && sys->prev[p] >= 0) {
            for (int a = 0; a < 3; a++) f[a] += d->node_forces[p][2][a];
            if (node_e) e += 0.25 * d->node_energy[p];
        }
        if ((unsigned)q < (unsigned)n_owned && sys->next[q] >= 0) {
            for (int a = 0; a < 3; a++) f[a] += d->node_forces[q][0][a];
            if (node_e) e += 0.25 * d->node_energy[q];
        }
        for (int a = 0; a < 3; a++) sys->force[i][a] += f[a];
        if (node_e) sys->node_energy[i] += e;
    }
}

static tn_status bend_begin(tn_term *self, tn_system *sys, const struct tn_neigh *neigh,
                            const tn_ff_request *request, int *threads)
{
    (void)neigh;
    bend_data *d = self->data;
    int n = sys->n_nodes + sys->n_ghost;
    TN_TRY(tn_reserve((void **)&d->node_forces, &d->cap_forces, (size_t)n, sizeof *d->node_forces, "bend"));
    TN_TRY(tn_reserve((void **)&d->node_energy, &d->cap_energy, (size_t)n, sizeof *d->node_energy, "bend"));
    TN_TRY(tn_reserve((void **)&d->frames, &d->cap_frames, (size_t)n, sizeof *d->frames, "bend"));
    const int n_owned = sys->n_nodes, n_blocks = (n_owned + TN_BLOCK - 1) / TN_BLOCK;
    TN_TRY(tn_reserve((void **)&d->blocks, &d->cap_blocks, (size_t)(n_blocks > 0 ? n_blocks : 1), sizeof *d->blocks,
                      "bend"));
    d->pass = (bend_pass){.sys = sys, .d = d, .n = n, .n_owned = n_owned, .n_blocks = n_blocks,
                          .want_sums = request->energy || request->virial, .node_e = request->node_energy,
                          .degenerate = -1};
    *threads = n >= TN_PAR_MIN_NODES ? tn_num_threads() : 1;
    return TN_OK;
}

static tn_status bend_end(tn_term *self, tn_system *sys, tn_term_result *result)
{
    const bend_pass *c = &((bend_data *)self->data)->pass;
    return tn_bonded_end("bend", sys, c->degenerate, c->want_sums, c->d->blocks, c->n_blocks, result);
}

static void bend_destroy(tn_term *self)
{
    bend_data *d = self->data;
    if (d) {
        free(d->node_forces);
        free(d->node_energy);
        free(d->blocks);
        free(d->frames);
        free(d);
    }
    free(self);
}

tn_status tn_bend_create(const tn_bend_params *params, tn_term **term)
{
    if (params->buckling && !(params->critical_radius > 0.0 && params->buckling_number >= 0.0))
        return tn_error(TN_ERR_INPUT, "bend: critical radius %g A must be > 0 and buckling number %g >= 0",
                        params->critical_radius, params->buckling_number);
    tn_term *t = calloc(1, sizeof *t);
    bend_data *d = calloc(1, sizeof *d);
    if (!t || !d) {
        free(t);
        free(d);
        return tn_error(TN_ERR_NOMEM, "cannot allocate the bending term");
    }
    d->params = *params;
    t->name = "bend";
    t->kind = TN_TERM_BEND;
    t->compute = tn_term_compute_split;
    t->begin = bend_begin;
    t->body = bend_body;
    t->end = bend_end;
    t->body_splits = 1;
    t->destroy = bend_destroy;
    t->data = d;
    *term = t;
    return TN_OK;
}
