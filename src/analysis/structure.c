#include "analysis/structure.h"
#include "core/constants.h"
#include "core/vec3.h"
#include "core/error.h"
#include "core/util.h"
#include "neigh/neigh.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif


void tn_structure_default_options(tn_structure_options *o, double gap)
{
    *o = (tn_structure_options){.axis = {0, 0, 1}, .gap = gap, .gap_threshold = gap + 1.0, .parallel_deg = 20.0};
}

void tn_structure_free(tn_structure *s)
{
    free(s->segment_node);
    free(s->bundle_size);
    free(s->tilt_deg);
    free(s->strain);
    free(s->length);
    free(s->tortuosity);
    memset(s, 0, sizeof *s);
}

double tn_bundle_diameter(const tn_structure *s, double n_b)
{
    return s->diameter_per_sqrt_nb * sqrt(n_b);
}

/* Segment vector (minimum image) of segment starting at node i. */
static void seg_vector(const tn_system *sys, int i, double v[3])
{
    int j = sys->next[i];
    for (int a = 0; a < 3; a++) v[a] = sys->pos[j][a] - sys->pos[i][a];
    tn_box_min_image(&sys->box, v);
}

/* N_B of segment s (Section 3.1.2): the tubes whose axes cross the plane through the centre of s normal
 * to it, nearly parallel to s, connected to s in that cross-section by surface gaps below the threshold
 * (breadth-first over the neighbour lists of the segments found). stamp: per-tube marks of this thread. */
static int bundle_size(const tn_system *sys, const tn_neigh *nl, int s, double radius, double link, double cos_par,
                       int *stamp, int mark, int *queue, double (*point)[3])
{
    const int i = nl->segment_node[s];
    double e[3], c[3];
    seg_vector(sys, i, e);
    double len = sqrt(dot3(e, e));
    for (int a = 0; a < 3; a++) {
        e[a] /= len;
        c[a] = sys->pos[i][a] + 0.5 * len * e[a];
    }
    int head = 0, tail = 0, count = 1;
    stamp[sys->tube[i]] = mark;
    queue[tail] = s;
    for (int a = 0; a < 3; a++) point[tail][a] = c[a];
    tail++;
    const double link2 = (2.0 * radius + link) * (2.0 * radius + link);
    while (head < tail) {
        int g = queue[head];
        const double *pg = point[head];
        head++;
        for (int q = nl->offset[g]; q < nl->offset[g + 1]; q++) {
            int u = nl->partner[q], iu = nl->segment_node[u];
            int tube = sys->tube[iu];
            if (stamp[tube] == mark) continue;
            double v[3], d[3];
            seg_vector(sys, iu, v);
            double lv = sqrt(dot3(v, v)), ve = dot3(v, e);
            if (fabs(ve) < cos_par * lv) continue; /* not nearly parallel */
            for (int a = 0; a < 3; a++) d[a] = sys->pos[iu][a] - c[a];
            tn_box_min_image(&sys->box, d);
            double t = -dot3(d, e) / ve; /* where the axis of u crosses the plane */
            if (t < -1e-9 || t > 1.0 + 1e-9) continue;
            double p[3], dp[3];
            for (int a = 0; a < 3; a++) {
                p[a] = c[a] + d[a] + t * v[a];
                dp[a] = p[a] - pg[a];
            }
            tn_box_min_image(&sys->box, dp);
            if (dot3(dp, dp) >= link2) continue;
            stamp[tube] = mark;
            queue[tail] = u;
            for (int a = 0; a < 3; a++) point[tail][a] = pg[a] + dp[a];
            tail++;
            count++;
        }
    }
    return count;
}

tn_status tn_structure_analyze(const tn_system *sys, const tn_structure_options *o, tn_structure *s)
{
    memset(s, 0, sizeof *s);
    if (sys->n_types < 1 || sys->n_tubes < 1) return tn_error(TN_ERR_INPUT, "analyze: the sample has no tubes");
    const double radius = sys->types[0].radius;
    for (int t = 1; t < sys->n_types; t++)
        if (fabs(sys->types[t].radius - radius) > 1e-9)
            return tn_error(TN_ERR_INPUT, "analyze: one tube radius per sample (found %g and %g A)", radius,
                            sys->types[t].radius);
    double axis[3] = {o->axis[0], o->axis[1], o->axis[2]}, an = sqrt(dot3(axis, axis));
    if (!(an > 0)) return tn_error(TN_ERR_INPUT, "analyze: zero orientation axis");
    for (int a = 0; a < 3; a++) axis[a] /= an;
    if (!(o->gap_threshold > 0 && o->parallel_deg > 0 && o->parallel_deg < 90))
        return tn_error(TN_ERR_INPUT, "analyze: gap threshold %g A > 0 and parallel angle %g deg in (0, 90)",
                        o->gap_threshold, o->parallel_deg);

    double longest = 0;
    for (int i = 0; i < sys->n_nodes; i++)
        if (sys->next[i] >= 0) {
            double v[3];
            seg_vector(sys, i, v);
            longest = fmax(longest, sqrt(dot3(v, v)));
        }
    tn_neigh nl;
    TN_TRY(tn_neigh_init(&nl, 2.0 * radius + o->gap_threshold + longest + 1.0, 0.0, 1 << 30));
    tn_status st = tn_neigh_build(&nl, sys);
    const int ns = nl.n_segments;
    s->n_segments = ns;
    s->n_tubes = sys->n_tubes;
    s->segment_node = malloc((size_t)ns * sizeof(int) + 1);
    s->bundle_size = malloc((size_t)ns * sizeof(int) + 1);
    s->tilt_deg = malloc((size_t)ns * sizeof(double) + 1);
    s->strain = malloc((size_t)ns * sizeof(double) + 1);
    s->length = malloc((size_t)ns * sizeof(double) + 1);
    s->tortuosity = malloc((size_t)sys->n_tubes * sizeof(double) + 1);
    if (st == TN_OK && (!s->segment_node || !s->bundle_size || !s->tilt_deg || !s->strain || !s->length || !s->tortuosity))
        st = tn_error(TN_ERR_NOMEM, "analyze: per-segment arrays");
    if (st != TN_OK) {
        tn_neigh_destroy(&nl);
        tn_structure_free(s);
        return st;
    }
    const double cos_par = cos(o->parallel_deg * TN_PI / 180.0);
    int failed = 0;
#pragma omp parallel
    {
        int *stamp = calloc((size_t)sys->n_tubes, sizeof(int));
        int *queue = malloc((size_t)sys->n_tubes * sizeof(int));
        double(*point)[3] = malloc((size_t)sys->n_tubes * sizeof *point);
        if (!stamp || !queue || !point) {
#pragma omp atomic write
            failed = 1;
        }
#pragma omp for schedule(dynamic, 64)
        for (int q = 0; q < ns; q++) {
            if (!stamp || !queue || !point) continue;
            s->bundle_size[q] = bundle_size(sys, &nl, q, radius, o->gap_threshold, cos_par, stamp, q + 1, queue, point);
        }
        free(stamp);
        free(queue);
        free(point);
    }
    double sum_nb = 0, sum_cos2 = 0, sum_len = 0, sum_tilt = 0;
    s->diameter_per_sqrt_nb = (2.0 * radius + o->gap) * sqrt(6.0 / (TN_PI * sqrt(3.0)));
    for (int q = 0; q < ns; q++) {
        int i = nl.segment_node[q];
        double v[3];
        seg_vector(sys, i, v);
        double len = sqrt(dot3(v, v)), c = fabs(dot3(v, axis)) / len;
        s->segment_node[q] = i;
        s->length[q] = len;
        s->strain[q] = sys->length0[i] > 0 ? len / sys->length0[i] - 1.0 : 0.0;
        s->tilt_deg[q] = acos(fmin(1.0, c)) * 180.0 / TN_PI;
        sum_nb += s->bundle_size[q];
        sum_cos2 += len * c * c; /* HOF over segments, weighted by length */
        sum_len += len;
        sum_tilt += s->tilt_deg[q];
    }
    s->mean_bundle_size = ns ? sum_nb / ns : 0;
    /* <D> = D(<N_B>): with it Table 3.2 is consistent (CN200: <N_B> 9.48 -> 7.6 nm for (26,0)) */
    s->mean_bundle_diameter = ns ? tn_bundle_diameter(s, s->mean_bundle_size) : 0;
    s->mean_tilt_deg = ns ? sum_tilt / ns : 0;
    s->hof = sum_len > 0 ? 0.5 * (3.0 * sum_cos2 / sum_len - 1.0) : 0;

    /* tortuosity tau = C / L_T (Section 3.1.2) from unwrapped end positions */
    double st1 = 0, st2 = 0;
    int nt = 0;
    for (int t = 0; t < sys->n_tubes; t++) {
        const tn_tube *tube = &sys->tubes[t];
        if (tube->closed) {
            s->tortuosity[t] = NAN;
            continue;
        }
        double contour = 0, a[3], b[3];
        for (int k = 0; k + 1 < tube->n_nodes; k++) {
            double v[3];
            seg_vector(sys, tube->first_node + k, v);
            contour += sqrt(dot3(v, v));
        }
        tn_system_unwrapped(sys, tube->first_node, a);
        tn_system_unwrapped(sys, tube->first_node + tube->n_nodes - 1, b);
        double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double tau = contour > 0 ? sqrt(dot3(d, d)) / contour : NAN;
        s->tortuosity[t] = tau;
        st1 += tau, st2 += tau * tau, nt++;
    }
    s->mean_tortuosity = nt ? st1 / nt : NAN;
    s->std_tortuosity = nt ? sqrt(fmax(0.0, st2 / nt - s->mean_tortuosity * s->mean_tortuosity)) : NAN;
    /* material density: total mass over the volume, the box length along periodic axes and the extent
     * of the tubes (node range + 2 R_T) along the others (a film's thickness) (amu/A^3 -> g/cm^3) */
    double volume = 1.0;
    for (int a = 0; a < 3; a++) {
        if (sys->box.periodic[a]) {
            volume *= sys->box.length[a];
            continue;
        }
        double lo = INFINITY, hi = -INFINITY;
        for (int i = 0; i < sys->n_nodes; i++) lo = fmin(lo, sys->pos[i][a]), hi = fmax(hi, sys->pos[i][a]);
        volume *= hi - lo + 2.0 * radius;
    }
    s->density_g_cm3 = tn_system_total_mass(sys) / volume * 1.66053906660;
    tn_neigh_destroy(&nl);
    if (failed) {
        tn_structure_free(s);
        return tn_error(TN_ERR_NOMEM, "analyze: bundle search scratch");
    }
    return TN_OK;
}

tn_status tn_structure_bundle_histogram(const tn_structure *s, double **count_out, int *max_size, int *mode_out)
{
    int max_nb = 1;
    for (int q = 0; q < s->n_segments; q++) max_nb = s->bundle_size[q] > max_nb ? s->bundle_size[q] : max_nb;
    double *count = calloc((size_t)max_nb + 1, sizeof *count);
    if (!count) return tn_error(TN_ERR_NOMEM, "bundle-size histogram up to %d", max_nb);
    for (int q = 0; q < s->n_segments; q++) count[s->bundle_size[q]]++;
    int mode = 1;
    for (int k = 1; k <= max_nb; k++)
        if (count[k] > count[mode]) mode = k;
    *count_out = count, *max_size = max_nb, *mode_out = mode;
    return TN_OK;
}
