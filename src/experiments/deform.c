#include "experiments/deform.h"
#include "analysis/percolation.h"
#include "analysis/structure.h"
#include "core/constants.h"
#include "core/error.h"
#include "core/util.h"
#include "parallel/domain.h"
#include "sim/run.h"
#include <gsl/gsl_multifit.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

tn_deform_options tn_deform_default_options(void)
{
    return (tn_deform_options){.axis = 0, .compression = 0, .affine = 0, .strain_rate = 2.5e-5, .max_strain = 0.05,
                               .clip = 500.0, .sample_strain = 1e-4, .eps_threshold = 1e-3,
                               .map_cell = 500.0, .map_min_nodes = 3, .structure_gap = 0.0, .structure_strain = 0.005};
}

void tn_deform_curve_destroy(tn_deform_curve *c)
{
    free(c->points);
    if (c->have_map) tn_surface_map_free(&c->ref_map);
    memset(c, 0, sizeof *c);
}

/* 1 if the segment from node i to next[i] crosses a periodic boundary along axis (its minimum-image
 * vector takes the wrapped start out of the box). */
static int crosses(const tn_system *sys, int i, int axis)
{
    int j = sys->next[i];
    double d[3];
    for (int a = 0; a < 3; a++) d[a] = sys->pos[j][a] - sys->pos[i][a];
    tn_box_min_image(&sys->box, d);
    double x = sys->pos[i][axis] + d[axis];
    return x < sys->box.lo[axis] || x >= sys->box.hi[axis];
}

tn_status tn_release_periodicity(const tn_system *in, int axis, tn_system *out, long *cut)
{
    if (axis < 0 || axis > 2) return tn_error(TN_ERR_INPUT, "release periodicity: axis %d", axis);
    tn_box box = in->box;
    int periodic[3] = {box.periodic[0], box.periodic[1], box.periodic[2]};
    periodic[axis] = 0;
    tn_box_set(&box, in->box.lo, in->box.hi, periodic);
    tn_system_init(out, &box);
    long n_cut = 0;
    for (int t = 0; t < in->n_types; t++) {
        int idx;
        TN_TRY(tn_system_add_type(out, in->types[t].n1, in->types[t].n2, &idx));
    }
    long *new_gid = malloc((size_t)(in->n_nodes ? in->n_nodes : 1) * sizeof *new_gid); /* old local -> new gid */
    double(*pos)[3] = malloc((size_t)(in->n_nodes + 1) * sizeof *pos);
    double(*vel)[3] = malloc((size_t)(in->n_nodes + 1) * sizeof *vel);
    int(*img)[3] = malloc((size_t)(in->n_nodes + 1) * sizeof *img);
    double *l0 = malloc((size_t)(in->n_nodes + 1) * sizeof *l0);
    int *order = malloc((size_t)(in->n_nodes + 1) * sizeof *order);
    tn_status st = TN_OK;
    if (!new_gid || !pos || !vel || !img || !l0 || !order) st = tn_error(TN_ERR_NOMEM, "release periodicity");
    for (int i = 0; st == TN_OK && i < in->n_nodes; i++) new_gid[i] = -1;
    for (int t = 0; st == TN_OK && t < in->n_tubes; t++) {
        const tn_tube *tube = &in->tubes[t];
        int n = tube->n_nodes, start = 0, closed = tube->closed;
        if (closed) { /* open the ring after a crossing segment, if it has one */
            for (int k = 0; k < n; k++)
                if (crosses(in, tube->first_node + k, axis)) {
                    start = (k + 1) % n;
                    closed = 0;
                    n_cut++; /* the closing crossing segment */
                    break;
                }
        }
        for (int k = 0; k < n; k++) order[k] = tube->first_node + (start + k) % n;
        const int count = n; /* nodes in order; pieces split where a segment crosses the boundary */
        int p0 = 0;
        for (int k = 0; k <= count && st == TN_OK; k++) {
            int end_piece = k == count;
            if (!end_piece && k > p0) {
                end_piece = crosses(in, order[k - 1], axis);
                if (end_piece) n_cut++;
            }
            if (!end_piece) continue;
            int m = k - p0;
            if (m >= 2 || (closed && m >= 3)) {
                /* along the axis: from the wrapped first node by minimum-image steps (no crossing inside) */
                double x_axis = in->pos[order[p0]][axis];
                for (int q = 0; q < m; q++) {
                    int i = order[p0 + q];
                    if (q > 0) {
                        double d[3];
                        for (int c = 0; c < 3; c++) d[c] = in->pos[i][c] - in->pos[order[p0 + q - 1]][c];
                        tn_box_min_image(&in->box, d);
                        x_axis += d[axis];
                    }
                    for (int c = 0; c < 3; c++) {
                        pos[q][c] = c == axis ? x_axis : in->pos[i][c];
                        img[q][c] = c == axis ? 0 : in->image[i][c];
                        vel[q][c] = in->vel[i][c];
                    }
                    l0[q] = in->length0[i];
                    new_gid[i] = (out->n_nodes ? out->gid[out->n_nodes - 1] + 1 : 0) + q;
                }
                if (!closed) l0[m - 1] = 0.0;
                st = tn_system_add_tube_ex(out, in->type[order[p0]], m, (const double(*)[3])pos, (const int(*)[3])img,
                                           (const double(*)[3])vel, l0, closed);
            }
            p0 = k;
        }
    }
    /* cross-links: kept when both segments survive (the segment starting at the node continues to its next) */
    const tn_crosslink_set *cs = &in->crosslinks;
    for (int p = 0; st == TN_OK && p < cs->n_params; p++) {
        int idx;
        st = tn_crosslinks_add_params(&out->crosslinks, cs->names[p], &cs->params[p], &idx);
    }
    for (int m = 0; st == TN_OK && m < cs->n; m++) {
        tn_crosslink cl = cs->items[m];
        int a = tn_system_local_index(in, cl.seg1_gid), b = tn_system_local_index(in, cl.seg2_gid);
        if (a < 0 || b < 0 || new_gid[a] < 0 || new_gid[b] < 0) continue;
        int na = tn_system_local_index(out, new_gid[a]), nb = tn_system_local_index(out, new_gid[b]);
        int an = in->next[a], bn = in->next[b];
        if (na < 0 || nb < 0 || an < 0 || bn < 0 || out->next[na] < 0 || out->next[nb] < 0 ||
            out->gid[out->next[na]] != new_gid[an] || out->gid[out->next[nb]] != new_gid[bn])
            continue; /* a segment of the CL was cut */
        /* A CL that itself crosses the boundary (its two segments in the pieces at opposite ends of the
         * released axis, joined through the minimum image) is cut too: kept, it would be as long as the
         * box and break at the first force evaluation, counted in f_b as if loading had broken it. */
        double d_in[3], d_out = 0.5 * (out->pos[na][axis] + out->pos[out->next[na]][axis]) -
                                0.5 * (out->pos[nb][axis] + out->pos[out->next[nb]][axis]);
        for (int c = 0; c < 3; c++) d_in[c] = 0.5 * (in->pos[a][c] + in->pos[an][c]) - 0.5 * (in->pos[b][c] + in->pos[bn][c]);
        tn_box_min_image(&in->box, d_in);
        if (fabs(d_out - d_in[axis]) > 0.5 * (in->box.hi[axis] - in->box.lo[axis])) continue;
        cl.seg1_gid = new_gid[a], cl.seg2_gid = new_gid[b];
        st = tn_crosslinks_add(&out->crosslinks, &cl);
    }
    out->step = in->step, out->time = in->time;
    free(new_gid), free(pos), free(vel), free(img), free(l0), free(order);
    if (cut) *cut = n_cut;
    if (st != TN_OK) tn_system_destroy(out);
    return st;
}

/* The axial force on the left clip layer minus that on the right one, of the nodes this process owns
 * (side: 1 left, 2 right, 0 deformable, indexed by whole-sample index; ascending node order). */
static double clip_force_difference(const tn_md *md, const tn_system *sys, const unsigned char *side, int axis)
{
    double left = 0.0, right = 0.0;
    for (int i = 0; i < sys->n_nodes; i++) {
        const unsigned char s = side[tn_md_whole_index(md, sys, i)];
        if (s == 1) left += sys->force[i][axis];
        else if (s == 2) right += sys->force[i][axis];
    }
    return left - right;
}

/* f_b: the fraction of the CLs intact at the onset of loading that have broken since (CLs broken in
 * the preparation do not count: a relaxed sample starts at f_b = 0). Whole sample (collective). */
static double broken_fraction(const tn_md *md, const tn_system *sys, long broken0)
{
    long total, broken;
    tn_md_crosslink_counts(md, sys, &total, &broken);
    const long intact0 = total - broken0;
    return intact0 > 0 ? (double)(broken - broken0) / (double)intact0 : 0.0;
}

/* The film normal: the non-periodic axis other than the loading axis (-1 for a fibre or a bulk sample). */
static int film_normal(const tn_system *sys, int ax)
{
    int normal = -1;
    for (int a = 2; a >= 0; a--)
        if (a != ax && !sys->box.periodic[a]) normal = normal < 0 ? a : normal;
    return normal;
}

/* In-plane region of the deformable part: the loading axis between the clip layers, the other in-plane
 * axis over the box (periodic) or the node extent. */
static void map_region(const tn_system *sys, const tn_deform_curve *c, int normal, double lo[2], double hi[2])
{
    int axes[2] = {normal == 0 ? 1 : 0, normal == 2 ? 1 : 2};
    for (int d = 0; d < 2; d++) {
        const int a = axes[d];
        if (a == c->loading_axis) {
            lo[d] = c->center - 0.5 * c->length, hi[d] = c->center + 0.5 * c->length;
        } else if (sys->box.periodic[a]) {
            lo[d] = sys->box.lo[a], hi[d] = sys->box.hi[a];
        } else {
            lo[d] = INFINITY, hi[d] = -INFINITY;
            for (int i = 0; i < sys->n_nodes; i++) lo[d] = fmin(lo[d], sys->pos[i][a]), hi[d] = fmax(hi[d], sys->pos[i][a]);
        }
    }
}

tn_status tn_deform_surface_map(const tn_system *sys, const tn_deform_curve *c, tn_surface_map *m)
{
    if (!c->have_map) return tn_error(TN_ERR_INPUT, "deform: no film-plane map (the sample is not a film)");
    double lo[2], hi[2];
    map_region(sys, c, c->ref_map.normal, lo, hi);
    return tn_surface_map_assign(sys, c->ref_map.normal, lo, hi, c->map_cell, m);
}

/* <N_B>, mean Poisson coefficient and relief height of the current state into p. */
static tn_status record_structure(const tn_system *sys, const tn_deform_options *o, tn_deform_curve *c, tn_surface_map *cur,
                                  int with_bundles, tn_deform_point *p)
{
    p->mean_bundle_size = p->poisson = p->relief_height = NAN;
    if (with_bundles && o->structure_gap > 0) {
        tn_structure_options so;
        tn_structure_default_options(&so, o->structure_gap);
        tn_structure s;
        memset(&s, 0, sizeof s);
        TN_TRY(tn_structure_analyze(sys, &so, &s));
        p->mean_bundle_size = s.mean_bundle_size;
        tn_structure_free(&s);
    }
    if (!c->have_map) return TN_OK;
    TN_TRY(tn_surface_map_fill(sys, cur));
    double *nu = malloc((size_t)(cur->n[0] * cur->n[1]) * sizeof *nu);
    if (!nu) return tn_error(TN_ERR_NOMEM, "deform: Poisson map");
    tn_status st = p->strain != 0 ? tn_poisson_map(&c->ref_map, cur, p->strain, o->map_min_nodes, nu, &p->poisson, NULL) : TN_OK;
    free(nu);
    tn_surface_map euler;
    if (st == TN_OK) st = tn_deform_surface_map(sys, c, &euler);
    if (st == TN_OK) {
        tn_relief r;
        if (tn_surface_relief(&euler, o->map_min_nodes, &r) == TN_OK) p->relief_height = r.height;
        tn_surface_map_free(&euler);
    }
    return st;
}

enum { DEFORM_STATE_MAGIC = 0x54444632 }; /* "TDF2": points with the deformable-part energies */

tn_status tn_deform_state_pack(const tn_deform_state *s, void **buf, size_t *size)
{
    const size_t head = sizeof(uint32_t) + sizeof(int32_t) + sizeof(int64_t) + sizeof(double);
    *size = head + (size_t)s->n_points * sizeof *s->points;
    unsigned char *b = malloc(*size);
    if (!b) return tn_error(TN_ERR_NOMEM, "deform checkpoint state");
    uint32_t magic = DEFORM_STATE_MAGIC;
    int32_t n = s->n_points;
    int64_t point = s->point;
    memcpy(b, &magic, sizeof magic);
    memcpy(b + 4, &n, sizeof n);
    memcpy(b + 8, &point, sizeof point);
    memcpy(b + 16, &s->length, sizeof s->length);
    memcpy(b + head, s->points, (size_t)s->n_points * sizeof *s->points);
    *buf = b;
    return TN_OK;
}

tn_status tn_deform_state_unpack(const void *buf, size_t size, tn_deform_state *s)
{
    const unsigned char *b = buf;
    const size_t head = 24;
    uint32_t magic;
    int32_t n;
    int64_t point;
    if (!b || size < head) return tn_error(TN_ERR_CORRUPT, "the checkpoint holds no deformation state (an md checkpoint?)");
    memcpy(&magic, b, 4), memcpy(&n, b + 4, 4), memcpy(&point, b + 8, 8);
    if (magic != DEFORM_STATE_MAGIC || n < 1 || size != head + (size_t)n * sizeof *s->points || point != n - 1)
        return tn_error(TN_ERR_CORRUPT, "the checkpoint's deformation state is not valid (%zu bytes)", size);
    memset(s, 0, sizeof *s);
    s->n_points = n, s->point = point;
    memcpy(&s->length, b + 16, sizeof s->length);
    s->points = (const tn_deform_point *)(b + head);
    return TN_OK;
}

tn_status tn_deform_clip_connected(const tn_system *sys, const tn_deform_options *o, double *fraction)
{
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < sys->n_nodes; i++) lo = fmin(lo, sys->pos[i][o->axis]), hi = fmax(hi, sys->pos[i][o->axis]);
    /* every segment counts as loaded (threshold < 0): the paths that could carry load */
    return tn_percolating_network(sys, o->axis, lo + o->clip, hi - o->clip, -1.0, fraction, NULL);
}

/* The loading of a step: the affine rescaling (the modified approach: every position scaled with the
 * deformable length; each process its own nodes), L_D += V_D dt, and the clip-layer forces summed for the
 * point's mean (this process's part: summed over the processes at the point's end). */
typedef struct {
    tn_observer base;
    int affine, axis;
    double center, v_d, dt;
    double *length;
    const unsigned char *side;
    double force_sum;
} loading;

static tn_status loading_step(tn_observer *self, const tn_run *run)
{
    loading *l = (loading *)self;
    tn_system *sys = run->sys;
    const int ax = l->axis;
    if (l->affine) {
        double mu = (*l->length + l->v_d * l->dt) / *l->length;
        for (int i = 0; i < sys->n_nodes; i++) sys->pos[i][ax] = l->center + mu * (sys->pos[i][ax] - l->center);
    }
    *l->length += l->v_d * l->dt;
    l->force_sum += clip_force_difference(run->md, sys, l->side, ax);
    return TN_OK;
}

tn_status tn_deform_run(tn_system *sys, tn_md *md, const tn_deform_options *o, tn_deform_curve *curve,
                        tn_deform_progress progress, void *ctx)
{
    tn_deform_hooks h = {.progress = progress, .progress_ctx = ctx};
    return tn_deform_run_ex(sys, md, o, curve, &h);
}

/* A checkpoint's state must belong to the released input `sys` (the whole sample): same nodes and CLs. */
static tn_status check_state(const tn_system *sys, const tn_system *st)
{
    if (st->n_nodes != sys->n_nodes || st->crosslinks.n != sys->crosslinks.n || st->n_tubes != sys->n_tubes)
        return tn_error(TN_ERR_INPUT, "deform resume: the checkpoint (%d nodes, %d CLs) does not belong to this sample "
                        "(%d nodes, %d CLs after the release)", st->n_nodes, st->crosslinks.n, sys->n_nodes, sys->crosslinks.n);
    for (int i = 0; i < sys->n_nodes; i++)
        if (st->gid[i] != sys->gid[i]) return tn_error(TN_ERR_INPUT, "deform resume: node %d differs from the sample", i);
    return TN_OK;
}

/* The dynamic state of a checkpoint into the released input (same nodes and CLs). */
static tn_status restore_state(tn_system *sys, const tn_system *st)
{
    TN_TRY(check_state(sys, st));
    const size_t n = (size_t)sys->n_nodes;
    memcpy(sys->pos, st->pos, n * sizeof *sys->pos);
    memcpy(sys->vel, st->vel, n * sizeof *sys->vel);
    memcpy(sys->image, st->image, n * sizeof *sys->image);
    memcpy(sys->buckled, st->buckled, n * sizeof *sys->buckled);
    /* the forces of the checkpoint: with the affine approach the next half kick uses the forces of the
     * positions before the last rescaling, as the uninterrupted run does (recomputing them at the
     * rescaled positions changed the curve by 1e-5 after a resume) */
    memcpy(sys->force, st->force, n * sizeof *sys->force);
    if (st->crosslinks.n)
        memcpy(sys->crosslinks.items, st->crosslinks.items, (size_t)st->crosslinks.n * sizeof *sys->crosslinks.items);
    sys->crosslinks.n_broken = st->crosslinks.n_broken;
    sys->step = st->step, sys->time = st->time;
    return TN_OK;
}

/* What every process needs of the setup, made from the whole undeformed sample on the writing process. */
typedef struct {
    int status;
    int n_left, n_right;       /* clip-layer nodes */
    long nodes;                /* of the whole sample */
    double lo, hi, length0, area, center;
} deform_setup;

/* The setup on the whole sample: extents, L_D0, the cross-section, the reference map (films) and the clip
 * layers (*clip: the left layer's whole-sample indices, then the right one's, malloc'ed). */
static tn_status setup_on_whole(const tn_system *sys, const tn_deform_options *o, tn_deform_curve *curve,
                                tn_surface_map *cur, deform_setup *su, int **clip)
{
    const int ax = o->axis;
    double ext[3][2];
    for (int a = 0; a < 3; a++) ext[a][0] = INFINITY, ext[a][1] = -INFINITY;
    for (int i = 0; i < sys->n_nodes; i++)
        for (int a = 0; a < 3; a++) ext[a][0] = fmin(ext[a][0], sys->pos[i][a]), ext[a][1] = fmax(ext[a][1], sys->pos[i][a]);
    const double lo = ext[ax][0], hi = ext[ax][1], L0 = (hi - o->clip) - (lo + o->clip);
    if (!(L0 > 0))
        return tn_error(TN_ERR_INPUT, "deform: the sample (%g A along the axis) is shorter than two clip layers of %g A",
                        hi - lo, o->clip);
    const double radius = sys->n_types ? sys->types[0].radius : 0.0;
    su->area = 1.0;
    for (int a = 0; a < 3; a++)
        if (a != ax) su->area *= sys->box.periodic[a] ? sys->box.length[a] : ext[a][1] - ext[a][0] + 2 * radius;
    su->lo = lo, su->hi = hi, su->length0 = L0, su->center = 0.5 * (lo + hi), su->nodes = sys->n_nodes;
    curve->length0 = L0, curve->length = L0, curve->center = su->center, curve->loading_axis = ax;
    const int normal = o->map_cell > 0 ? film_normal(sys, ax) : -1;
    if (normal >= 0) {
        double mlo[2], mhi[2];
        map_region(sys, curve, normal, mlo, mhi);
        curve->map_cell = fmin(o->map_cell, 0.25 * fmin(mhi[0] - mlo[0], mhi[1] - mlo[1]));
        TN_TRY(tn_surface_map_assign(sys, normal, mlo, mhi, curve->map_cell, &curve->ref_map));
        curve->have_map = 1;
        *cur = curve->ref_map; /* same cells, own surfaces */
        const size_t cells = (size_t)cur->n[0] * cur->n[1];
        cur->top = malloc(cells * sizeof *cur->top), cur->bottom = malloc(cells * sizeof *cur->bottom);
        cur->count = malloc(cells * sizeof *cur->count);
        if (!cur->top || !cur->bottom || !cur->count) return tn_error(TN_ERR_NOMEM, "deform: film-plane map");
    }
    int *c = *clip = malloc(((size_t)sys->n_nodes + 1) * sizeof **clip);
    if (!c) return tn_error(TN_ERR_NOMEM, "deform: clip layers");
    int n = 0;
    for (int i = 0; i < sys->n_nodes; i++)
        if (sys->pos[i][ax] < lo + o->clip) c[n++] = i;
    su->n_left = n;
    for (int i = 0; i < sys->n_nodes; i++)
        if (!(sys->pos[i][ax] < lo + o->clip) && sys->pos[i][ax] > hi - o->clip) c[n++] = i;
    su->n_right = n - su->n_left;
    return TN_OK;
}

/* The analyses of a curve point on the whole sample (gathered; computed on the writing process and sent to
 * the others): the percolating fraction and the structure records. */
static tn_status point_analyses(const tn_md *md, const tn_system *sys, const tn_deform_options *o, tn_deform_curve *c,
                                tn_surface_map *cur, double xc, double ld, int with_bundles, tn_deform_point *p)
{
    const tn_system *whole;
    TN_TRY(tn_md_whole(md, sys, &whole));
    tn_status st = TN_OK;
    if (tn_md_writes(md)) {
        st = tn_percolating_network(whole, o->axis, xc - 0.5 * ld, xc + 0.5 * ld, o->eps_threshold, &p->percolating_fraction, NULL);
        if (st == TN_OK) st = record_structure(whole, o, c, cur, with_bundles, p);
    }
    TN_TRY(tn_md_agree(md, st));
    tn_md_broadcast(md, p, sizeof *p);
    return TN_OK;
}

static tn_status push_point(tn_deform_curve *c, const tn_deform_point *p)
{
    TN_TRY(tn_reserve((void **)&c->points, &c->cap, (size_t)c->n + 1, sizeof *c->points, "deform curve"));
    c->points[c->n++] = *p;
    return TN_OK;
}

/* A resumed run: the loop state (read on the writing process) on every process, and the dynamic state of
 * the checkpoint (serial: into sys; distributed: scattered anew, the forces with it). */
static tn_status resume_from(tn_md *md, tn_system *sys, const tn_deform_state *resume, tn_deform_curve *curve,
                             double *ld, long *q_first)
{
    const int root = tn_md_writes(md);
    if (!md->domain) TN_TRY(restore_state(sys, resume->state));
    else {
        const tn_system *whole;
        TN_TRY(tn_md_whole(md, sys, &whole));
        TN_TRY(tn_md_agree(md, root ? check_state(whole, resume->state) : TN_OK));
        TN_TRY(tn_domain_scatter(md->domain, root ? resume->state : NULL, sys));
        md->exchange_pending = 1; /* the list for the new layout, at the first force call */
    }
    struct {
        long point;
        double length;
        int n_points;
    } h = {0, 0.0, 0};
    if (root) h.point = resume->point, h.length = resume->length, h.n_points = resume->n_points;
    tn_md_broadcast(md, &h, sizeof h);
    tn_status st = tn_reserve((void **)&curve->points, &curve->cap, (size_t)h.n_points, sizeof *curve->points, "deform curve");
    TN_TRY(tn_md_agree(md, st));
    if (root) memcpy(curve->points, resume->points, (size_t)h.n_points * sizeof *curve->points);
    tn_md_broadcast(md, curve->points, (size_t)h.n_points * sizeof *curve->points);
    curve->n = h.n_points;
    *ld = h.length, curve->length = h.length, *q_first = h.point + 1;
    return TN_OK;
}

tn_status tn_deform_run_ex(tn_system *sys, tn_md *md, const tn_deform_options *o, tn_deform_curve *curve,
                           const tn_deform_hooks *hooks)
{
    tn_deform_progress progress = hooks ? hooks->progress : NULL;
    void *ctx = hooks ? hooks->progress_ctx : NULL;
    const tn_deform_state *resume = hooks ? hooks->resume : NULL;
    memset(curve, 0, sizeof *curve);
    const int ax = o->axis;
    if (ax < 0 || ax > 2 || sys->box.periodic[ax])
        return tn_error(TN_ERR_INPUT, "deform: the sample must be non-periodic along the loading axis (release it first)");
    if (!(o->strain_rate > 0 && o->max_strain > 0 && o->clip > 0 && o->sample_strain > 0))
        return tn_error(TN_ERR_INPUT, "deform: strain rate, maximum strain, clip width and sampling must be positive");
    /* the setup from the whole undeformed sample (on the writing process; the others get what they need) */
    const int root = tn_md_writes(md);
    const tn_system *whole;
    TN_TRY(tn_md_whole(md, sys, &whole));
    deform_setup su = {.status = TN_OK};
    tn_surface_map cur;
    memset(&cur, 0, sizeof cur);
    int *clip = NULL;
    if (root) su.status = setup_on_whole(whole, o, curve, &cur, &su, &clip);
    tn_md_broadcast(md, &su, sizeof su);
    tn_status st = su.status == TN_OK || root ? (tn_status)su.status : tn_error((tn_status)su.status, "deform: the setup failed on rank 0");
    if (st == TN_OK && !root) {
        clip = malloc(((size_t)su.n_left + su.n_right + 1) * sizeof *clip);
        if (!clip) st = tn_error(TN_ERR_NOMEM, "deform: clip layers");
        curve->length0 = curve->length = su.length0, curve->center = su.center, curve->loading_axis = ax;
    }
    if (su.status == TN_OK) st = tn_md_agree(md, st);
    if (st == TN_OK) tn_md_broadcast(md, clip, ((size_t)su.n_left + su.n_right) * sizeof *clip);
    curve->area = su.area;
    curve->clip_nodes[0] = su.n_left, curve->clip_nodes[1] = su.n_right;
    /* per whole-sample node: its clip layer (side) and the energy mask of the part outside them */
    unsigned char *side = st == TN_OK ? calloc((size_t)su.nodes + 1, 1) : NULL;
    unsigned char *deformable = st == TN_OK ? malloc((size_t)su.nodes + 1) : NULL;
    if (st == TN_OK && (!side || !deformable)) st = tn_error(TN_ERR_NOMEM, "deform: energy mask");
    if (su.status == TN_OK) st = tn_md_agree(md, st);
    const double sign = o->compression ? -1.0 : 1.0, vd = sign * o->strain_rate * su.length0; /* V_D */
    tn_md_drive drive;
    tn_md_drive_init(&drive);
    if (st == TN_OK) {
        for (int k = 0; k < su.n_left + su.n_right; k++) side[clip[k]] = k < su.n_left ? 1 : 2;
        for (long i = 0; i < su.nodes; i++) deformable[i] = side[i] == 0;
        for (int k = 0; root && k < su.n_left + su.n_right && st == TN_OK; k++) {
            double v[3] = {0, 0, 0}; /* affine: the rescaling moves the clip layers */
            v[ax] = o->affine ? 0.0 : (k < su.n_left ? -0.5 : 0.5) * vd;
            st = tn_md_drive_add(&drive, clip[k], 1u << ax, v);
        }
        st = tn_md_agree(md, st);
        if (st == TN_OK) st = tn_md_drive_share(md, &drive);
    }
    free(clip);
    md->drive = &drive;
    const double dt = md->params.dt, to_gpa = TN_EVA3_GPA / su.area, L0 = su.length0, xc = su.center;
    const long per_point = (long)fmax(1.0, round(o->sample_strain / (o->strain_rate * dt)));
    const long n_points = (long)ceil(o->max_strain / (o->strain_rate * dt * per_point));
    const long structure_every = (long)fmax(1.0, round(o->structure_strain / o->sample_strain));
    double ld = L0;
    long n_cl = 0, broken0 = 0; /* of the undeformed input (also when resuming) */
    if (st == TN_OK) tn_md_crosslink_counts(md, sys, &n_cl, &broken0);
    long q_first = 1;
    int resuming = resume != NULL;
    if (st == TN_OK) tn_md_broadcast(md, &resuming, sizeof resuming);
    if (st == TN_OK && resuming) st = resume_from(md, sys, resume, curve, &ld, &q_first);
    if (st == TN_OK) {
        st = tn_md_drive_set_velocities(md, sys);
        md->request = (tn_ff_request){.energy = 1, .virial = 0, .node_energy = 0, .energy_mask = deformable};
        if (resuming) md->forces_valid = 1; /* the checkpoint's forces: a bit-identical continuation */
        else if (st == TN_OK) st = tn_md_compute_forces(md, sys);
    }
    tn_deform_point pt = {0};
    if (st == TN_OK && !resuming) {
        double f = clip_force_difference(md, sys, side, ax);
        tn_md_sum(md, &f, 1);
        pt.stress = f / 2.0 * to_gpa;
        for (int k = 0; k < TN_TERM_KIND_COUNT; k++) pt.energy[k] = md->ff->energy[k], pt.energy_deformable[k] = md->ff->masked_energy[k];
        pt.broken_fraction = broken_fraction(md, sys, broken0), pt.time = sys->time, pt.temperature = tn_md_temperature(md, sys);
        st = point_analyses(md, sys, o, curve, &cur, xc, ld, 1, &pt);
        if (st == TN_OK) st = push_point(curve, &pt);
    }
    md->request.energy = 0; /* energies at the end of each point (the driver's observers ask) */
    loading load = {.base = {.every = 1, .observe = loading_step}, .affine = o->affine, .axis = ax, .center = xc,
                    .v_d = vd, .dt = dt, .length = &ld, .side = side};
    tn_observer point_end = {.at_end = 1, .needs = {.energy = 1}};
    tn_observer *observers[2] = {&load.base, &point_end};
    for (long q = q_first; q <= n_points && st == TN_OK; q++) {
        load.force_sum = 0;
        tn_run_options ro = {.last_step = sys->step + per_point};
        st = tn_run_steps(md, sys, &ro, observers, 2, NULL);
        if (st != TN_OK) break;
        double f = load.force_sum;
        tn_md_sum(md, &f, 1);
        pt.strain = (ld - L0) / L0;
        pt.stress = f / per_point / 2.0 * to_gpa;
        for (int k = 0; k < TN_TERM_KIND_COUNT; k++) pt.energy[k] = md->ff->energy[k], pt.energy_deformable[k] = md->ff->masked_energy[k];
        pt.broken_fraction = broken_fraction(md, sys, broken0), pt.time = sys->time, pt.temperature = tn_md_temperature(md, sys);
        curve->length = ld;
        st = point_analyses(md, sys, o, curve, &cur, xc, ld, q % structure_every == 0 || q == n_points, &pt);
        if (st == TN_OK) st = push_point(curve, &pt);
        const int checkpoint = hooks && hooks->checkpoint && hooks->checkpoint_every > 0 &&
                               (q % hooks->checkpoint_every == 0 || q == n_points);
        if (st == TN_OK && (progress || checkpoint)) st = tn_md_whole(md, sys, &whole); /* the analyses' gather */
        if (st == TN_OK && progress && root) progress(ctx, whole, &pt, (double)q / n_points);
        if (st == TN_OK && checkpoint) {
            tn_deform_state ds = {.point = q, .length = ld, .points = curve->points, .n_points = curve->n};
            st = tn_md_agree(md, root ? hooks->checkpoint(hooks->checkpoint_ctx, whole, &ds) : TN_OK);
            /* a run resumed from here decomposes the sample anew at its first step: so does this one */
            if (md->domain) md->exchange_pending = 1;
        }
    }
    md->drive = NULL;
    md->request.energy_mask = NULL;
    tn_md_drive_destroy(&drive);
    free(side), free(deformable);
    if (curve->have_map) free(cur.top), free(cur.bottom), free(cur.count);
    return st;
}

tn_status tn_deform_analyze(const tn_deform_curve *c, double fit_lo, double fit_hi, tn_deform_summary *s)
{
    memset(s, 0, sizeof *s);
    if (c->n < 2) return tn_error(TN_ERR_INPUT, "deform analysis: %d curve points, need 2", c->n);
    /* sign rule: tension positive; compression curves are analysed in |strain|, |stress| */
    double sg = c->points[c->n - 1].strain < 0 ? -1.0 : 1.0;
    /* modulus: least squares through the points with fit_lo <= |eps| <= fit_hi */
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int m = 0;
    for (int i = 0; i < c->n; i++) {
        double e = sg * c->points[i].strain, y = sg * c->points[i].stress;
        if (e < fit_lo || e > fit_hi) continue;
        sx += e, sy += y, sxx += e * e, sxy += e * y, m++;
    }
    s->modulus_points = m; /* fewer than 3 (a curve that ends below the fit range): no modulus */
    s->modulus = m >= 3 ? (m * sxy - sx * sy) / (m * sxx - sx * sx) : NAN;
    /* strength: quartic least squares over the points within 80 % of the discrete maximum around it */
    int best = 0;
    for (int i = 1; i < c->n; i++)
        if (sg * c->points[i].stress > sg * c->points[best].stress) best = i;
    double top = sg * c->points[best].stress;
    int a = best, b = best;
    while (a > 0 && sg * c->points[a - 1].stress > 0.8 * top) a--;
    while (b + 1 < c->n && sg * c->points[b + 1].stress > 0.8 * top) b++;
    s->strength = top, s->strain_at_strength = sg * c->points[best].strain;
    if (b - a + 1 >= 7) {
        int np = b - a + 1;
        gsl_matrix *X = gsl_matrix_alloc((size_t)np, 5), *cov = gsl_matrix_alloc(5, 5);
        gsl_vector *y = gsl_vector_alloc((size_t)np), *cf = gsl_vector_alloc(5);
        gsl_multifit_linear_workspace *w = gsl_multifit_linear_alloc((size_t)np, 5);
        if (X && cov && y && cf && w) {
            double e0 = sg * c->points[best].strain;
            for (int i = 0; i < np; i++) {
                double e = sg * c->points[a + i].strain - e0, p = 1;
                for (int k = 0; k < 5; k++, p *= e) gsl_matrix_set(X, (size_t)i, (size_t)k, p);
                gsl_vector_set(y, (size_t)i, sg * c->points[a + i].stress);
            }
            double chisq;
            if (gsl_multifit_linear(X, y, cf, cov, &chisq, w) == 0) {
                double e_lo = sg * c->points[a].strain - e0, e_hi = sg * c->points[b].strain - e0, best_v = -INFINITY, best_e = 0;
                for (int k = 0; k <= 2000; k++) {
                    double e = e_lo + (e_hi - e_lo) * k / 2000.0, v = 0, p = 1;
                    for (int j = 0; j < 5; j++, p *= e) v += gsl_vector_get(cf, (size_t)j) * p;
                    if (v > best_v) best_v = v, best_e = e;
                }
                s->strength = best_v, s->strain_at_strength = e0 + best_e;
            }
        }
        gsl_matrix_free(X), gsl_matrix_free(cov), gsl_vector_free(y), gsl_vector_free(cf);
        gsl_multifit_linear_free(w);
    }
    s->strength *= sg, s->strain_at_strength *= sg;
    s->elastic_limit = 0;
    for (int i = 0; i < c->n && c->points[i].broken_fraction <= 1e-4; i++) s->elastic_limit = c->points[i].strain;
    s->broken_fraction = c->points[c->n - 1].broken_fraction;
    int near = 0;
    for (int i = 1; i < c->n; i++)
        if (fabs(c->points[i].strain - s->strain_at_strength) < fabs(c->points[near].strain - s->strain_at_strength)) near = i;
    s->percolating_fraction = c->points[near].percolating_fraction;
    return TN_OK;
}

void tn_deform_csv(FILE *out, const tn_deform_curve *c)
{
    fprintf(out, "strain,stress_MPa,stretch_eV,bend_eV,vdw_eV,crosslink_eV,broken_fraction,time_ps,temperature_K,"
                 "percolating_fraction,mean_bundle_size,poisson,relief_height_nm,stretch_deformable_eV,bend_deformable_eV,"
                 "vdw_deformable_eV,crosslink_deformable_eV\n");
    for (int i = 0; i < c->n; i++) {
        const tn_deform_point *p = &c->points[i];
        fprintf(out, "%.7g,%.8g,%.10g,%.10g,%.10g,%.10g,%.7g,%.6f,%.6g,%.6g,%.6g,%.6g,%.6g,%.10g,%.10g,%.10g,%.10g\n",
                p->strain, p->stress * 1e3, p->energy[TN_TERM_STRETCH], p->energy[TN_TERM_BEND], p->energy[TN_TERM_VDW],
                p->energy[TN_TERM_CROSSLINK], p->broken_fraction, p->time, p->temperature, p->percolating_fraction,
                p->mean_bundle_size, p->poisson, p->relief_height / 10, p->energy_deformable[TN_TERM_STRETCH],
                p->energy_deformable[TN_TERM_BEND], p->energy_deformable[TN_TERM_VDW],
                p->energy_deformable[TN_TERM_CROSSLINK]);
    }
}

void tn_deform_fields_free(tn_deform_fields *f)
{
    free(f->seg), free(f->seg_strain), free(f->node_strain), free(f->node_network), free(f->network);
    memset(f, 0, sizeof *f);
}

tn_status tn_deform_fields_fill(tn_deform_fields *f, const tn_system *sys, const tn_deform_curve *c, double eps_threshold)
{
    if (!f->seg) {
        size_t n = (size_t)(sys->n_nodes ? sys->n_nodes : 1);
        f->seg = malloc(n * sizeof *f->seg), f->seg_strain = malloc(n * sizeof *f->seg_strain);
        f->node_strain = calloc(n, sizeof *f->node_strain), f->node_network = calloc(n, sizeof *f->node_network);
        f->network = calloc(n, 1);
        if (!f->seg || !f->seg_strain || !f->node_strain || !f->node_network || !f->network)
            return tn_error(TN_ERR_NOMEM, "deform: segment fields");
    }
    double fp;
    TN_TRY(tn_percolating_network(sys, c->loading_axis, c->center - 0.5 * c->length, c->center + 0.5 * c->length,
                                  eps_threshold, &fp, f->network));
    f->n = 0;
    for (int i = 0; i < sys->n_nodes; i++) {
        int j = sys->next[i];
        if (j < 0) continue;
        double d[3];
        for (int a = 0; a < 3; a++) d[a] = sys->pos[j][a] - sys->pos[i][a];
        tn_box_min_image(&sys->box, d);
        double e = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / sys->length0[i] - 1;
        f->seg[f->n] = i, f->seg_strain[f->n++] = e;
        f->node_strain[i] = e, f->node_network[i] = f->network[i];
        if (sys->next[j] < 0) f->node_strain[j] = e, f->node_network[j] = f->network[i];
    }
    return TN_OK;
}

void tn_deform_maps_free(tn_deform_maps *m)
{
    if (m->have) {
        free(m->current.top), free(m->current.bottom), free(m->current.count), free(m->poisson);
        tn_surface_map_free(&m->top);
    }
    memset(m, 0, sizeof *m);
    m->poisson_mean = NAN;
}

tn_status tn_deform_maps_compute(const tn_system *sys, const tn_deform_curve *c, int min_nodes, tn_deform_maps *m)
{
    memset(m, 0, sizeof *m);
    m->poisson_mean = NAN;
    if (!c->have_map) return TN_OK;
    const tn_surface_map *ref = &c->ref_map;
    const size_t cells = (size_t)ref->n[0] * ref->n[1];
    m->have = 1;
    m->current = *ref; /* same cells, own surfaces */
    m->current.top = malloc(cells * sizeof *m->current.top), m->current.bottom = malloc(cells * sizeof *m->current.bottom);
    m->current.count = malloc(cells * sizeof *m->current.count);
    m->poisson = malloc(cells * sizeof *m->poisson);
    memset(&m->top, 0, sizeof m->top);
    tn_status st = TN_OK;
    if (!m->current.top || !m->current.bottom || !m->current.count || !m->poisson) st = tn_error(TN_ERR_NOMEM, "deform: maps");
    const double strain = c->n ? c->points[c->n - 1].strain : 0;
    if (st == TN_OK) st = tn_surface_map_fill(sys, &m->current);
    if (st == TN_OK) st = tn_poisson_map(ref, &m->current, strain, min_nodes, m->poisson, &m->poisson_mean, &m->poisson_cells);
    if (st == TN_OK) st = tn_deform_surface_map(sys, c, &m->top);
    if (st == TN_OK) m->have_relief = tn_surface_relief(&m->top, min_nodes, &m->relief) == TN_OK;
    if (st != TN_OK) tn_deform_maps_free(m);
    return st;
}

void tn_deform_poisson_csv(FILE *f, const tn_deform_curve *c, const tn_deform_maps *m, int min_nodes)
{
    const tn_surface_map *ref = &c->ref_map, *cur = &m->current;
    fprintf(f, "x0_nm,y0_nm,h0_nm,h_nm,poisson,nodes\n");
    for (int iy = 0; iy < ref->n[1]; iy++)
        for (int ix = 0; ix < ref->n[0]; ix++) {
            int k = ix + ref->n[0] * iy;
            fprintf(f, "%.6g,%.6g,%.6g,%.6g,%.6g,%d\n", (ref->lo[0] + (ix + 0.5) * ref->cell[0]) / 10,
                    (ref->lo[1] + (iy + 0.5) * ref->cell[1]) / 10, tn_surface_thickness(ref, k, min_nodes) / 10,
                    tn_surface_thickness(cur, k, min_nodes) / 10, m->poisson[k], cur->count[k]);
        }
}

void tn_deform_height_csv(FILE *f, const tn_deform_maps *m, int min_nodes)
{
    const tn_surface_map *top = &m->top;
    fprintf(f, "x_nm,y_nm,top_nm,bottom_nm,thickness_nm,nodes\n");
    for (int iy = 0; iy < top->n[1]; iy++)
        for (int ix = 0; ix < top->n[0]; ix++) {
            int k = ix + top->n[0] * iy;
            int ok = top->count[k] >= min_nodes;
            fprintf(f, "%.6g,%.6g,%.6g,%.6g,%.6g,%d\n", (top->lo[0] + (ix + 0.5) * top->cell[0]) / 10,
                    (top->lo[1] + (iy + 0.5) * top->cell[1]) / 10, ok ? top->top[k] / 10 : NAN,
                    ok ? top->bottom[k] / 10 : NAN, tn_surface_thickness(top, k, min_nodes) / 10, top->count[k]);
        }
}
