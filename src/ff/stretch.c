#include "ff/stretch.h"
#include "core/error.h"
#include "core/util.h"
#include "ff/term_scratch.h"
#include <math.h>
#include <stdlib.h>

struct stretch_data;
/* One force call: what its parallel part needs. */
typedef struct {
    tn_system *sys;
    struct stretch_data *d;
    int n, n_owned, n_blocks, want_sums, node_energy;
    int collapsed; /* a zero-length segment's first node, or -1 */
} stretch_pass;

typedef struct stretch_data {
    stretch_pass pass;
    double (*force_on_first)[3];  /* (n) force of segment (i, next[i]) on node i [eV/A] */
    double *segment_energy;       /* (n) [eV] */
    size_t cap_force, cap_energy;
    tn_block_sum *blocks;
    size_t cap_blocks;
} stretch_data;

/* Both passes, on every thread of a region (or alone). */
static void stretch_body(tn_term *self)
{
    stretch_pass *c = &((stretch_data *)self->data)->pass;
    tn_system *sys = c->sys;
    stretch_data *d = c->d;
    const int n_owned = c->n_owned;
    /* Pass 1: per segment (i, next[i]) of an owned node i: a segment belongs to the process that owns its
     * first node (its forces on ghosts go back to their owners, parallel/domain.h). */
#pragma omp for schedule(static)
    for (int b = 0; b < c->n_blocks; b++) {
        tn_block_sum sum = {0};
        int hi = (b + 1) * TN_BLOCK < n_owned ? (b + 1) * TN_BLOCK : n_owned;
        for (int i = b * TN_BLOCK; i < hi; i++) {
            int j = sys->next[i];
            if (j < 0) continue;
            double dr[3] = {sys->pos[j][0] - sys->pos[i][0], sys->pos[j][1] - sys->pos[i][1],
                            sys->pos[j][2] - sys->pos[i][2]};
            tn_box_min_image(&sys->box, dr);
            double length = sqrt(dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2]);
            if (!(length > 1e-10)) {
#pragma omp atomic write
                c->collapsed = i;
                continue;
            }
            double k_str = sys->types[sys->type[i]].k_str;
            double l0 = sys->length0[i];
            double strain = (length - l0) / l0;
            double tension = k_str * strain;                    /* dU/dL, Eq. 2.5 */
            const double tension_per_length = tension / length; /* one division, not one per component */
            double f_first[3];
            for (int a = 0; a < 3; a++) f_first[a] = tension_per_length * dr[a];
            for (int a = 0; a < 3; a++) d->force_on_first[i][a] = f_first[a];
            double energy = 0.5 * k_str * l0 * strain * strain;
            d->segment_energy[i] = energy;
            if (c->want_sums) {
                double f_second[3] = {-f_first[0], -f_first[1], -f_first[2]};
                sum.energy += energy;
                tn_virial_add(sum.virial, dr, f_second);
            }
        }
        d->blocks[b] = sum;
    }
    /* Pass 2: each node gathers its two segments (no write conflicts, fixed order), unless a segment
     * collapsed (then the call fails with the forces untouched) */
    const int n_gather = tn_shared_flag(&c->collapsed) >= 0 ? 0 : c->n;
#pragma omp for schedule(static) nowait /* the region's end waits */
    for (int i = 0; i < n_gather; i++) {
        int p = sys->prev[i];
        double f[3] = {0.0, 0.0, 0.0};
        const int own_first = sys->next[i] >= 0 && i < n_owned, own_prev = (unsigned)p < (unsigned)n_owned;
        if (own_first)
            for (int a = 0; a < 3; a++) f[a] += d->force_on_first[i][a];
        if (own_prev)
            for (int a = 0; a < 3; a++) f[a] -= d->force_on_first[p][a];
        for (int a = 0; a < 3; a++) sys->force[i][a] += f[a];
        if (c->node_energy) {
            double e = 0.0;
            if (own_first) e += 0.5 * d->segment_energy[i];
            if (own_prev) e += 0.5 * d->segment_energy[p];
            sys->node_energy[i] += e;
        }
    }
}

static tn_status stretch_begin(tn_term *self, tn_system *sys, const struct tn_neigh *neigh,
                               const tn_ff_request *request, int *threads)
{
    (void)neigh;
    stretch_data *d = self->data;
    int n = sys->n_nodes + sys->n_ghost;
    TN_TRY(tn_reserve((void **)&d->force_on_first, &d->cap_force, (size_t)n, sizeof *d->force_on_first,
                      "stretch"));
    TN_TRY(tn_reserve((void **)&d->segment_energy, &d->cap_energy, (size_t)n, sizeof *d->segment_energy,
                      "stretch"));
    int n_blocks = (n + TN_BLOCK - 1) / TN_BLOCK;
    TN_TRY(tn_reserve((void **)&d->blocks, &d->cap_blocks, (size_t)n_blocks, sizeof *d->blocks, "stretch"));
    const int n_owned = sys->n_nodes;
    d->pass = (stretch_pass){.sys = sys, .d = d, .n = n, .n_owned = n_owned,
                             .n_blocks = (n_owned + TN_BLOCK - 1) / TN_BLOCK,
                             .want_sums = request->energy || request->virial, .node_energy = request->node_energy,
                             .collapsed = -1};
    *threads = n >= TN_PAR_MIN_NODES ? tn_num_threads() : 1;
    return TN_OK;
}

static tn_status stretch_end(tn_term *self, tn_system *sys, tn_term_result *result)
{
    const stretch_pass *c = &((stretch_data *)self->data)->pass;
    return tn_bonded_end("stretch", sys, c->collapsed, c->want_sums, c->d->blocks, c->n_blocks, result);
}

static void stretch_destroy(tn_term *self)
{
    stretch_data *d = self->data;
    if (d) {
        free(d->force_on_first);
        free(d->segment_energy);
        free(d->blocks);
        free(d);
    }
    free(self);
}

tn_status tn_stretch_create(tn_term **term)
{
    tn_term *t = calloc(1, sizeof *t);
    stretch_data *d = calloc(1, sizeof *d);
    if (!t || !d) {
        free(t);
        free(d);
        return tn_error(TN_ERR_NOMEM, "cannot allocate the stretching term");
    }
    t->name = "stretch";
    t->kind = TN_TERM_STRETCH;
    t->compute = tn_term_compute_split;
    t->begin = stretch_begin;
    t->body = stretch_body;
    t->end = stretch_end;
    t->body_splits = 1;
    t->destroy = stretch_destroy;
    t->data = d;
    *term = t;
    return TN_OK;
}
