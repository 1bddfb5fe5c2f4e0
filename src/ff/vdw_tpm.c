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

enum { TPM_SKIN_IN_WEIGHTS = 1, TPM_MEMBER_MARGIN = 10 }; /* R_skin and C3 of spec 3.7.2 [A] */

typedef struct {
    const tn_tpm_table *table;
    tn_tpm_constants constants;
    double *thread_forces;       /* (threads * n * 3) */
    size_t cap_thread_forces;
    double *segment_energy;      /* (segments) half of the visit energies of segment s */
    size_t cap_segment_energy;
    double (*thread_virial)[9];
    int n_threads_alloc;
} vdw_data;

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
    const int n = sys->n_nodes + sys->n_ghost, ns = nl->n_segments, threads = thread_count();
    TN_TRY(tn_reserve((void **)&d->thread_forces, &d->cap_thread_forces, (size_t)threads * n * 3, sizeof(double),
                      "vdw thread forces"));
    TN_TRY(tn_reserve((void **)&d->segment_energy, &d->cap_segment_energy, (size_t)ns, sizeof(double), "vdw energy"));
    if (d->n_threads_alloc < threads) {
        free(d->thread_virial);
        d->thread_virial = calloc((size_t)threads, sizeof *d->thread_virial);
        if (!d->thread_virial) return tn_error(TN_ERR_NOMEM, "vdw virial");
        d->n_threads_alloc = threads;
    }
    /* The list must reach every member (spec 3.7.3) for the current segment lengths. */
    double longest = 0.0;
    for (int s = 0; s < ns; s++) {
        int i = nl->segment_node[s], j = sys->next[i];
        double dr[3] = {sys->pos[j][0] - sys->pos[i][0], sys->pos[j][1] - sys->pos[i][1], sys->pos[j][2] - sys->pos[i][2]};
        tn_box_min_image(&sys->box, dr);
        double l2 = dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2];
        if (l2 > longest) longest = l2;
    }
    double ell_max = half_diagonal(sqrt(longest), radius);
    double needed = 2.0 * ell_max + table->params.r_cut + TPM_SKIN_IN_WEIGHTS + TPM_MEMBER_MARGIN;
    if (needed > nl->cutoff)
        return tn_error(TN_ERR_RANGE,
                        "vdw: a segment stretched to %.3g A needs a neighbour range of %.4g A, the list has %.4g A "
                        "(step %ld)",
                        sqrt(longest), needed, nl->cutoff, sys->step);
    memset(d->thread_forces, 0, (size_t)threads * n * 3 * sizeof(double));
    memset(d->thread_virial, 0, (size_t)threads * sizeof *d->thread_virial);

#pragma omp parallel
    {
        const int tid = thread_id();
        double *force = d->thread_forces + (size_t)tid * n * 3;
        double *virial = d->thread_virial[tid];
#pragma omp for schedule(dynamic, 16)
        for (int s = 0; s < ns; s++) {
            const int i1 = nl->segment_node[s], i2 = sys->next[i1];
            double r1[3], r2[3], cs[3];
            double d12[3] = {sys->pos[i2][0] - sys->pos[i1][0], sys->pos[i2][1] - sys->pos[i1][1],
                             sys->pos[i2][2] - sys->pos[i1][2]};
            tn_box_min_image(&sys->box, d12);
            for (int a = 0; a < 3; a++) {
                r1[a] = sys->pos[i1][a];
                r2[a] = r1[a] + d12[a];
                cs[a] = r1[a] + 0.5 * d12[a];
            }
            const double ell_s = half_diagonal(sqrt(d12[0] * d12[0] + d12[1] * d12[1] + d12[2] * d12[2]), radius);
            double energy = 0.0;
            for (int m = nl->offset[s]; m < nl->offset[s + 1]; m++) {
                const int ja = nl->segment_node[nl->partner[m]], jb = sys->next[ja];
                /* own tube: only beyond N_ex positions (the list excludes those already) */
                if (sys->tube[ja] == sys->tube[i1] && abs(sys->k[ja] - sys->k[i1]) <= TN_TPM_OWN_TUBE_EXCLUSION) continue;
                double qa[3], qb[3], dq[3], dab[3];
                for (int a = 0; a < 3; a++) {
                    dq[a] = sys->pos[ja][a] - cs[a];
                    dab[a] = sys->pos[jb][a] - sys->pos[ja][a];
                }
                tn_box_min_image(&sys->box, dq);
                tn_box_min_image(&sys->box, dab);
                double mid[3];
                for (int a = 0; a < 3; a++) {
                    qa[a] = cs[a] + dq[a];
                    qb[a] = qa[a] + dab[a];
                    mid[a] = qa[a] + 0.5 * dab[a] - cs[a];
                }
                /* membership (spec 3.7.2): D < D_hi + C3 */
                double ell_j = half_diagonal(sqrt(dab[0] * dab[0] + dab[1] * dab[1] + dab[2] * dab[2]), radius);
                double dist = sqrt(mid[0] * mid[0] + mid[1] * mid[1] + mid[2] * mid[2]);
                if (dist >= ell_s + ell_j + table->params.r_cut + TPM_SKIN_IN_WEIGHTS + TPM_MEMBER_MARGIN) continue;
                double f[4][3] = {{0}};
                double u = tn_tpm_segment_segment(table, &d->constants, r1, r2, qa, qb, sys->gid[ja], sys->gid[jb], f[0],
                                                  f[1], f[2], f[3]);
                if (u == 0.0) continue;
                /* Each pair is visited from both sides: energy and forces x 1/2 (spec 3.8). */
                energy += 0.5 * u;
                const int nodes[4] = {i1, i2, ja, jb};
                const double *pos[4] = {r1, r2, qa, qb};
                for (int k = 0; k < 4; k++) {
                    for (int a = 0; a < 3; a++) force[3 * nodes[k] + a] += 0.5 * f[k][a];
                    for (int a = 0; a < 3; a++)
                        for (int b = 0; b < 3; b++) virial[3 * a + b] += (pos[k][a] - cs[a]) * 0.5 * f[k][b];
                }
            }
            d->segment_energy[s] = energy;
        }
    }
    /* Reduce the thread buffers in thread order (bitwise reproducible for a given thread count). */
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; i++)
        for (int t = 0; t < threads; t++)
            for (int a = 0; a < 3; a++) sys->force[i][a] += d->thread_forces[(size_t)t * n * 3 + 3 * i + a];
    if (request->node_energy) {
        /* Spec 3.7.8 gives each of the 4 nodes of a pair 1/4 of U_SS over the two visits; giving each
         * visit's half energy to the two nodes of the visiting segment is the same per-pair split. */
        for (int s = 0; s < ns; s++) {
            int i1 = nl->segment_node[s];
            sys->node_energy[i1] += 0.5 * d->segment_energy[s];
            sys->node_energy[sys->next[i1]] += 0.5 * d->segment_energy[s];
        }
    }
    if (request->energy || request->virial) {
        result->energy += tn_sum_fixed(d->segment_energy, (size_t)ns);
        for (int t = 0; t < threads; t++)
            for (int a = 0; a < 3; a++)
                for (int b = 0; b < 3; b++) result->virial[a][b] += d->thread_virial[t][3 * a + b];
    }
    return TN_OK;
}

static void vdw_destroy(tn_term *self)
{
    vdw_data *d = self->data;
    if (d) {
        free(d->thread_forces);
        free(d->segment_energy);
        free(d->thread_virial);
        free(d);
    }
    free(self);
}

tn_status tn_vdw_tpm_create(const tn_tpm_table *table, tn_term **term)
{
    tn_term *t = calloc(1, sizeof *t);
    vdw_data *d = calloc(1, sizeof *d);
    if (!t || !d) {
        free(t);
        free(d);
        return tn_error(TN_ERR_NOMEM, "cannot allocate the tubular potential term");
    }
    d->table = table;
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
