#include "sample/dispersed.h"
#include "core/vec3.h"
#include "core/constants.h"
#include "core/error.h"
#include "core/util.h"
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define AMU_A3_TO_G_CM3 1.66053906660

void tn_dispersed_default_options(tn_dispersed_options *o)
{
    memset(o, 0, sizeof *o);
    o->kind = TN_SAMPLE_FILM;
    o->n1 = 10, o->n2 = 10;
    o->segment_length = 20.0;
    o->length = 2000.0;
    o->weibull_shape = 2.08, o->weibull_scale = 4300.0, o->l_min = 1000.0, o->l_max = 20000.0;
    o->theta_max = 15.0 * TN_PI / 180.0;
    o->axis = 2;
    o->min_gap = 3.0;
    o->wall_gap = 1.0;
    o->seed = 1;
    o->max_attempts = 1000000; /* the dissertation's films at 0.1 g/cm3 need ~1e5 near the end (docs/model.md) */
}

typedef struct {
    double shape, scale;
} weibull_ctx;

static double weibull_x_pdf(double x, void *v)
{
    const weibull_ctx *w = v;
    return x * gsl_ran_weibull_pdf(x, w->scale, w->shape);
}

double tn_weibull_truncated_mean(double shape, double scale, double lo, double hi)
{
    weibull_ctx w = {shape, scale};
    gsl_function f = {weibull_x_pdf, &w};
    gsl_integration_workspace *ws = gsl_integration_workspace_alloc(200);
    if (!ws) return NAN;
    double num, err;
    gsl_integration_qags(&f, lo, hi, 0, 1e-10, 200, ws, &num, &err);
    gsl_integration_workspace_free(ws);
    double mass = gsl_cdf_weibull_P(hi, scale, shape) - gsl_cdf_weibull_P(lo, scale, shape);
    return num / mass;
}

/* ---- placed segments on a cell grid ---- */
typedef struct {
    double (*a)[3], (*v)[3]; /* start (wrapped) and vector */
    int *next;
    int n, cap;
    int *head, nc[3];
    double cell[3];
    const tn_box *box;
} grid;

static int cell_index(const grid *g, const double x[3])
{
    int c[3];
    for (int k = 0; k < 3; k++) {
        double u = (x[k] - g->box->lo[k]) / g->cell[k];
        c[k] = (int)floor(u);
        if (g->box->periodic[k]) c[k] = ((c[k] % g->nc[k]) + g->nc[k]) % g->nc[k];
        else c[k] = c[k] < 0 ? 0 : (c[k] >= g->nc[k] ? g->nc[k] - 1 : c[k]);
    }
    return (c[0] * g->nc[1] + c[1]) * g->nc[2] + c[2];
}


/* Squared distance between segments p + s u and q + t v, s, t in [0, 1] (closest points, clamped). */
static double segment_distance2(const double p[3], const double u[3], const double q[3], const double v[3])
{
    double w[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
    double a = dot3(u, u), b = dot3(u, v), c = dot3(v, v), d = dot3(u, w), e = dot3(v, w);
    double den = a * c - b * b, s, t;
    if (den > 1e-12 * a * c) s = (b * e - c * d) / den;
    else s = 0.0;
    s = fmin(1.0, fmax(0.0, s));
    t = (b * s + e) / c;
    if (t < 0.0) t = 0.0, s = fmin(1.0, fmax(0.0, -d / a));
    else if (t > 1.0) t = 1.0, s = fmin(1.0, fmax(0.0, (b - d) / a));
    double r[3];
    for (int k = 0; k < 3; k++) r[k] = w[k] + s * u[k] - t * v[k];
    return dot3(r, r);
}

/* 1 if segment (p, u) comes closer than dmin to any placed segment. */
static int overlaps(const grid *g, const double p[3], const double u[3], double dmin)
{
    double mid[3] = {p[0] + 0.5 * u[0], p[1] + 0.5 * u[1], p[2] + 0.5 * u[2]};
    double wrapped[3] = {mid[0], mid[1], mid[2]};
    int img[3] = {0, 0, 0};
    tn_box_wrap(g->box, wrapped, img);
    int c0 = cell_index(g, wrapped), cz = c0 % g->nc[2], cy = (c0 / g->nc[2]) % g->nc[1], cx = c0 / (g->nc[1] * g->nc[2]);
    int lo[3], hi[3], cc[3] = {cx, cy, cz};
    for (int k = 0; k < 3; k++) {
        lo[k] = g->nc[k] < 3 ? 0 : cc[k] - 1;
        hi[k] = g->nc[k] < 3 ? g->nc[k] - 1 : cc[k] + 1;
    }
    for (int ix = lo[0]; ix <= hi[0]; ix++)
        for (int iy = lo[1]; iy <= hi[1]; iy++)
            for (int iz = lo[2]; iz <= hi[2]; iz++) {
                int x = ix, y = iy, z = iz;
                if (g->box->periodic[0]) x = (x + g->nc[0]) % g->nc[0];
                else if (x < 0 || x >= g->nc[0]) continue;
                if (g->box->periodic[1]) y = (y + g->nc[1]) % g->nc[1];
                else if (y < 0 || y >= g->nc[1]) continue;
                if (g->box->periodic[2]) z = (z + g->nc[2]) % g->nc[2];
                else if (z < 0 || z >= g->nc[2]) continue;
                for (int m = g->head[(x * g->nc[1] + y) * g->nc[2] + z]; m >= 0; m = g->next[m]) {
                    /* bring the placed segment to the image nearest the new one */
                    double d[3], q[3];
                    for (int k = 0; k < 3; k++) d[k] = g->a[m][k] + 0.5 * g->v[m][k] - mid[k];
                    tn_box_min_image(g->box, d);
                    for (int k = 0; k < 3; k++) q[k] = mid[k] + d[k] - 0.5 * g->v[m][k];
                    if (segment_distance2(p, u, q, g->v[m]) < dmin * dmin) return 1;
                }
            }
    return 0;
}

static tn_status grid_add(grid *g, const double p[3], const double u[3])
{
    if (g->n == g->cap) {
        int cap = g->cap ? 2 * g->cap : 1024;
        double(*a)[3] = realloc(g->a, (size_t)cap * sizeof *a);
        if (a) g->a = a;
        double(*v)[3] = realloc(g->v, (size_t)cap * sizeof *v);
        if (v) g->v = v;
        int *nx = realloc(g->next, (size_t)cap * sizeof *nx);
        if (nx) g->next = nx;
        if (!a || !v || !nx) return tn_error(TN_ERR_NOMEM, "builder: segment grid");
        g->cap = cap;
    }
    double mid[3] = {p[0] + 0.5 * u[0], p[1] + 0.5 * u[1], p[2] + 0.5 * u[2]};
    int img[3] = {0, 0, 0};
    tn_box_wrap(g->box, mid, img);
    int c = cell_index(g, mid);
    for (int k = 0; k < 3; k++) {
        g->a[g->n][k] = mid[k] - 0.5 * u[k];
        g->v[g->n][k] = u[k];
    }
    g->next[g->n] = g->head[c];
    g->head[c] = g->n++;
    return TN_OK;
}

tn_status tn_build_dispersed(tn_system *sys, const tn_dispersed_options *o, tn_dispersed_report *r)
{
    memset(r, 0, sizeof *r);
    if (!(o->box[0] > 0 && o->box[1] > 0 && o->box[2] > 0 && o->segment_length > 0 && o->min_gap >= 0))
        return tn_error(TN_ERR_INPUT, "build: box %g x %g x %g A, segment length %g A must be positive, min gap %g A >= 0",
                        o->box[0], o->box[1], o->box[2], o->segment_length, o->min_gap);
    for (int a = 0; a < 3; a++)
        if (!(o->box[a] <= TN_MAX_COORDINATE))
            return tn_error(TN_ERR_INPUT, "build: box length %g A along %c is beyond %g A (10 cm)", o->box[a], "xyz"[a],
                            TN_MAX_COORDINATE);
    if (!(o->density > 0 || o->n_tubes > 0)) return tn_error(TN_ERR_INPUT, "build: give a density or a tube count");
    const double lmax = o->weibull ? o->l_max : o->length, lmin = o->weibull ? o->l_min : o->length;
    if (!(lmin > 0 && lmax >= lmin && lmax <= TN_MAX_COORDINATE))
        return tn_error(TN_ERR_INPUT, "build: tube lengths %g..%g A must be positive and below %g A", lmin, lmax,
                        TN_MAX_COORDINATE);
    if (lmax / o->segment_length > 1e7)
        return tn_error(TN_ERR_INPUT, "build: tubes of %g A in segments of %g A would have over 1e7 nodes each", lmax,
                        o->segment_length);
    if (o->weibull && !(o->weibull_shape > 0 && o->weibull_scale > 0))
        return tn_error(TN_ERR_INPUT, "build: Weibull shape %g and scale %g must be positive", o->weibull_shape,
                        o->weibull_scale);
    /* a tube must not reach its own periodic image */
    double span = o->kind == TN_SAMPLE_FILM ? fmin(o->box[0], o->box[1]) : fmin(o->box[0], fmin(o->box[1], o->box[2]));
    if (lmax >= span)
        return tn_error(TN_ERR_INPUT, "build: tubes up to %g nm would reach their own periodic image in a %g nm box; "
                                      "enlarge the box or shorten the tubes",
                        lmax / 10, span / 10);
    int type;
    TN_TRY(tn_system_add_type(sys, o->n1, o->n2, &type));
    const tn_tube_type *tt = &sys->types[type];
    const double R = tt->radius;
    if (o->kind == TN_SAMPLE_FILM && o->box[2] < 2 * R + 2 * o->wall_gap)
        return tn_error(TN_ERR_INPUT, "build: film thickness %g A below a tube diameter %g A", o->box[2], 2 * R);
    tn_box box;
    int periodic[3] = {1, 1, o->kind == TN_SAMPLE_FIBER};
    tn_box_set(&box, (double[3]){0, 0, 0}, o->box, periodic);
    sys->box = box;
    const double volume = o->box[0] * o->box[1] * o->box[2];
    const double target_mass = o->density > 0 ? o->density / AMU_A3_TO_G_CM3 * volume : INFINITY;

    grid g = {0};
    g.box = &sys->box;
    long cells = 1;
    for (int k = 0; k < 3; k++) {
        double want = 2 * R + o->min_gap + o->segment_length * 1.5 + 1.0;
        g.nc[k] = (int)fmax(1.0, floor(o->box[k] / want));
        if (g.nc[k] > 1024) g.nc[k] = 1024;
        g.cell[k] = o->box[k] / g.nc[k];
        cells *= g.nc[k];
    }
    g.head = malloc((size_t)cells * sizeof(int));
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    double(*pos)[3] = NULL;
    tn_status st = TN_OK;
    if (!g.head || !rng) st = tn_error(TN_ERR_NOMEM, "builder");
    if (st == TN_OK) {
        for (long c = 0; c < cells; c++) g.head[c] = -1;
        gsl_rng_set(rng, (unsigned long)(o->seed * 2654435761u + 1));
    }
    double mass = 0, total_length = 0;
    const double dmin = 2 * R + o->min_gap;
    r->reached = 1;
    while (st == TN_OK && (o->density > 0 ? mass < target_mass : r->tubes < o->n_tubes)) {
        double L = o->length;
        if (o->weibull)
            do L = gsl_ran_weibull(rng, o->weibull_scale, o->weibull_shape);
            while (L < o->l_min || L > o->l_max);
        int nseg = (int)fmax(1.0, round(L / o->segment_length));
        double dl = L / nseg;
        pos = realloc(pos, (size_t)(nseg + 1) * sizeof *pos);
        if (!pos) {
            st = tn_error(TN_ERR_NOMEM, "builder: tube");
            break;
        }
        int placed = 0;
        long attempt = 0;
        for (; attempt < o->max_attempts && !placed; attempt++) {
            double c[3], d[3];
            for (int k = 0; k < 3; k++) c[k] = gsl_rng_uniform(rng) * o->box[k];
            double phi = 2 * TN_PI * gsl_rng_uniform(rng);
            if (o->kind == TN_SAMPLE_FILM) {
                c[2] = R + o->wall_gap + gsl_rng_uniform(rng) * (o->box[2] - 2 * (R + o->wall_gap));
                d[0] = cos(phi), d[1] = sin(phi), d[2] = 0;
            } else { /* uniform in solid angle within the cone about the axis */
                double ct = 1.0 - gsl_rng_uniform(rng) * (1.0 - cos(o->theta_max)), stt = sqrt(fmax(0.0, 1 - ct * ct));
                double local[3] = {stt * cos(phi), stt * sin(phi), ct};
                int a0 = (o->axis + 1) % 3, a1 = (o->axis + 2) % 3;
                d[a0] = local[0], d[a1] = local[1], d[o->axis] = local[2];
            }
            for (int k = 0; k <= nseg; k++)
                for (int a = 0; a < 3; a++) pos[k][a] = c[a] + (k - 0.5 * nseg) * dl * d[a];
            int clash = 0;
            for (int k = 0; k < nseg && !clash; k++) {
                double u[3] = {pos[k + 1][0] - pos[k][0], pos[k + 1][1] - pos[k][1], pos[k + 1][2] - pos[k][2]};
                clash = overlaps(&g, pos[k], u, dmin);
            }
            placed = !clash;
        }
        r->attempts += attempt;
        if (!placed) {
            r->reached = 0;
            r->rejected_last = attempt;
            break;
        }
        for (int k = 0; k < nseg && st == TN_OK; k++) {
            double u[3] = {pos[k + 1][0] - pos[k][0], pos[k + 1][1] - pos[k][1], pos[k + 1][2] - pos[k][2]};
            st = grid_add(&g, pos[k], u);
        }
        if (st == TN_OK) st = tn_system_add_tube(sys, type, nseg + 1, (const double(*)[3])pos, NULL, NULL, NULL);
        if (st != TN_OK) break;
        mass += tt->linear_density * L;
        total_length += L;
        r->tubes++;
    }
    free(pos);
    free(g.head);
    free(g.a);
    free(g.v);
    free(g.next);
    if (rng) gsl_rng_free(rng);
    r->density = mass / volume * AMU_A3_TO_G_CM3;
    r->mean_length = r->tubes ? total_length / r->tubes : 0;
    return st;
}
