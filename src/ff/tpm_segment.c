#include "ff/tpm_segment.h"
#include "core/vec3.h"
#include <math.h>
#include <string.h>


/* 20-point Gauss-Legendre on [0, 1]: nodes theta_k and weights (sum 1). */
static const double gl20_x[20] = {
    -0.9931285991850949, -0.9639719272779138, -0.9122344282513259, -0.8391169718222188, -0.7463319064601508,
    -0.6360536807265150, -0.5108670019508271, -0.3737060887154195, -0.2277858511416451, -0.0765265211334973,
    0.0765265211334973,  0.2277858511416451,  0.3737060887154195,  0.5108670019508271,  0.6360536807265150,
    0.7463319064601508,  0.8391169718222188,  0.9122344282513259,  0.9639719272779138,  0.9931285991850949};
static const double gl20_w[20] = {
    0.0176140071391521, 0.0406014298003869, 0.0626720483341091, 0.0832767415767048, 0.1019301198172404,
    0.1181945319615184, 0.1316886384491766, 0.1420961093183820, 0.1491729864726037, 0.1527533871307258,
    0.1527533871307258, 0.1491729864726037, 0.1420961093183820, 0.1316886384491766, 0.1181945319615184,
    0.1019301198172404, 0.0832767415767048, 0.0626720483341091, 0.0406014298003869, 0.0176140071391521};

tn_tpm_constants tn_tpm_constants_for(double radius)
{
    tn_tpm_constants k = {.c_a = 0.275 * (1.0 - 1.0 / (1.0 + 0.59 * radius)), .c_e = 0.35 + 0.0226 * (radius - 6.785)};
    return k;
}

/* Reduced geometry of spec 3.1 (general branch). */
typedef struct {
    double length, e[3];            /* segment length and unit axis */
    double cos_a, sin_a, sin2;
    double h, ex[3], ey[3];
    double xi1, xi2;
    double o2[3];                   /* foot of the common perpendicular on line 2 */
} reduced_geometry;

/* Returns 0 in the parallel branch. */
static int reduce(const double r1[3], const double r2[3], const double c2[3], const double t[3], reduced_geometry *g)
{
    double c1[3], d[3];
    for (int a = 0; a < 3; a++) {
        g->e[a] = r2[a] - r1[a];
        c1[a] = 0.5 * (r1[a] + r2[a]);
    }
    g->length = sqrt(dot3(g->e, g->e));
    const double inv_length = 1.0 / g->length;
    for (int a = 0; a < 3; a++) g->e[a] *= inv_length;
    g->cos_a = dot3(g->e, t);
    double k = 1.0 - g->cos_a * g->cos_a;
    if (k < TN_TPM_PARALLEL_SIN2) return 0;
    g->sin2 = k;
    g->sin_a = sqrt(k);
    const double inv_k = 1.0 / k, inv_sin = 1.0 / g->sin_a;
    for (int a = 0; a < 3; a++) d[a] = c2[a] - c1[a];
    double da = dot3(d, g->e), db = dot3(d, t);
    double s1 = (da - db * g->cos_a) * inv_k, s2 = (da * g->cos_a - db) * inv_k;
    double o1[3], hv[3];
    for (int a = 0; a < 3; a++) {
        o1[a] = c1[a] + s1 * g->e[a];
        g->o2[a] = c2[a] + s2 * t[a];
        hv[a] = g->o2[a] - o1[a];
    }
    g->xi1 = -s1 - 0.5 * g->length;
    g->xi2 = -s1 + 0.5 * g->length;
    g->h = sqrt(dot3(hv, hv));
    if (g->h < 1e-6) { /* intersecting axes: e_x = +(e x t)/|e x t| (spec 3.1, decided) */
        cross3(g->e, t, g->ex);
        for (int a = 0; a < 3; a++) g->ex[a] *= inv_sin;
        g->h = 0.0;
    } else {
        const double inv_h = 1.0 / g->h;
        for (int a = 0; a < 3; a++) g->ex[a] = hv[a] * inv_h;
    }
    for (int a = 0; a < 3; a++) g->ey[a] = (g->cos_a * g->e[a] - t[a]) * inv_sin;
    return 1;
}

typedef struct {
    double u, u_h, u_alpha, u_1, u_2, u_e;
} partials;

/* Spec 4.1: node forces from the partial derivatives, line 2 held fixed. */
static void partials_to_forces(const reduced_geometry *g, const partials *p, double f1[3], double f2[3])
{
    const double inv_delta = 1.0 / (g->xi2 - g->xi1), sum = p->u_1 + p->u_2, h = g->h;
    const double inv_sin = 1.0 / g->sin_a, cot = g->cos_a * inv_sin, inv_s2 = inv_sin * inv_sin;
    const double hx = h * (sum + g->cos_a * p->u_e) * inv_s2; /* h (u_1 + u_2 + cos u_e) / sin^2 */
    const double ye = p->u_e * inv_sin;
    double x1 = (g->xi2 * p->u_h - hx) * inv_delta;
    double x2 = (-g->xi1 * p->u_h + hx) * inv_delta;
    double y1 = (p->u_alpha - g->xi2 * (cot * sum + ye)) * inv_delta;
    double y2 = (-p->u_alpha + g->xi1 * (cot * sum + ye)) * inv_delta;
    double z1 = -p->u_1, z2 = -p->u_2;
    for (int a = 0; a < 3; a++) {
        f1[a] = x1 * g->ex[a] + y1 * g->ey[a] + z1 * g->e[a];
        f2[a] = x2 * g->ex[a] + y2 * g->ey[a] + z2 * g->e[a];
    }
}

/* Corrections of spec 3.2/3.4 and their derivatives. */
typedef struct {
    double c_u, dcu_dh, dcu_da, c_a, dca_da, c_e, dce_da;
} corrections;

static void corrections_at(const tn_tpm_table *t, const tn_tpm_constants *k, const reduced_geometry *g, corrections *c)
{
    double da_dh, a = tn_tpm_correction_a(t, g->h, &da_dh);
    double s = g->sin_a, co = g->cos_a, s2 = g->sin2;
    c->c_u = 1.0 + (a - 1.0) * s2;
    c->dcu_dh = da_dh * s2;
    c->dcu_da = 2.0 * (a - 1.0) * s * co;
    double kk = 1.0 / (1.0 - k->c_a * s2);
    c->c_a = s * kk;
    c->dca_da = kk * co + s * 2.0 * k->c_a * s * co * kk * kk;
    c->c_e = 1.0 - k->c_e * s2;
    c->dce_da = -2.0 * k->c_e * s * co;
}

/* ---- parallel branch (spec 3.5) ---- */

/* Perpendicular distance of p to the line (c, t) and the unit vector from the line towards p. */
static double line_distance(const double p[3], const double c[3], const double t[3], double towards_p[3])
{
    double d[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]}, along = dot3(d, t);
    for (int a = 0; a < 3; a++) towards_p[a] = d[a] - along * t[a];
    double h = sqrt(dot3(towards_p, towards_p));
    if (h > 0.0)
        for (int a = 0; a < 3; a++) towards_p[a] /= h;
    return h;
}

static void parallel_infinite(const tn_tpm_table *t, const double r1[3], const double r2[3], const double c[3],
                              const double dir[3], tn_tpm_result *out)
{
    double e[3], c1[3], n[3];
    for (int a = 0; a < 3; a++) {
        e[a] = r2[a] - r1[a];
        c1[a] = 0.5 * (r1[a] + r2[a]);
    }
    double length = sqrt(dot3(e, e));
    for (int a = 0; a < 3; a++) e[a] /= length;
    out->g_cell[0] = out->g_cell[1] = -1;
    double du, h = line_distance(c1, c, dir, n);
    double u = tn_tpm_u_inf(t, h, &du);
    out->energy = length * u;
    out->u_e = 0.0;
    /* U = L u(h(c1)): dh/dr_i = n/2 (n from the line towards c1), dL/dr2 = e = -dL/dr1 */
    for (int a = 0; a < 3; a++) {
        out->f1[a] = -0.5 * length * du * n[a] + u * e[a];
        out->f2[a] = -0.5 * length * du * n[a] - u * e[a];
    }
}

/* raw = 0: the deficit sum of u_s - u_inf (spec 3.4); raw = 1: the raw sum of u_s. */
/* Asks the memory system for the u_s-table cells of the 20 quadrature arguments (h, x) before any is
 * evaluated, so that their misses overlap; cells (may be NULL) gets those read, in order, then -1. */
static void ask_for_semi_cells(const tn_tpm_table *t, const double h[20], const double x[20], int *cells)
{
    int n = 0;
    for (int q = 0; q < 20; q++)
        if (tn_tpm_u_semi_reads_table(t, h[q], x[q])) {
            const size_t cell = tn_bicubic_cell(&t->u_semi, h[q], x[q]);
            tn_bicubic_prefetch_cell(&t->u_semi, cell);
            if (cells) cells[n++] = (int)cell;
        }
    if (cells)
        for (int q = n; q < TN_TPM_SEMI_CELLS; q++) cells[q] = -1;
}

/* cells (may be NULL): the u_s-table cells the quadrature reads, in the order read, then -1 (TN_TPM_SEMI_CELLS). */
static void parallel_semi(const tn_tpm_table *t, const double r1[3], const double r2[3], const double end[3],
                          const double dir[3], int raw, tn_tpm_result *out, int *cells)
{
    double e[3];
    for (int a = 0; a < 3; a++) e[a] = r2[a] - r1[a];
    double length = sqrt(dot3(e, e));
    for (int a = 0; a < 3; a++) e[a] /= length;
    out->g_cell[0] = out->g_cell[1] = -1;
    double sum = 0.0, sum_dx = 0.0, g1[3] = {0, 0, 0}, g2[3] = {0, 0, 0}, hs[20], xs[20], ns[20][3];
    for (int q = 0; q < 20; q++) { /* the table arguments first: their cache misses overlap */
        double theta = 0.5 * (1.0 + gl20_x[q]), p[3];
        for (int a = 0; a < 3; a++) p[a] = r1[a] + theta * (r2[a] - r1[a]);
        hs[q] = line_distance(p, end, dir, ns[q]);
        xs[q] = (p[0] - end[0]) * dir[0] + (p[1] - end[1]) * dir[1] + (p[2] - end[2]) * dir[2];
    }
    ask_for_semi_cells(t, hs, xs, cells);
    for (int q = 0; q < 20; q++) {
        double theta = 0.5 * (1.0 + gl20_x[q]), w = 0.5 * gl20_w[q], *n = ns[q];
        double h = hs[q], x = xs[q];
        double ds_dh, ds_dx, di_dh = 0.0;
        double d = tn_tpm_u_semi(t, h, x, &ds_dh, &ds_dx) - (raw ? 0.0 : tn_tpm_u_inf(t, h, &di_dh));
        double dd_dh = ds_dh - di_dh;
        sum += w * d;
        sum_dx += w * ds_dx;
        for (int a = 0; a < 3; a++) {
            double grad = dd_dh * n[a] + ds_dx * dir[a]; /* d(d_k)/d(p_k) */
            g1[a] += w * (1.0 - theta) * grad;
            g2[a] += w * theta * grad;
        }
    }
    out->energy = length * sum;
    out->u_e = -length * sum_dx;
    for (int a = 0; a < 3; a++) {
        out->f1[a] = -length * g1[a] + sum * e[a];
        out->f2[a] = -length * g2[a] - sum * e[a];
    }
}

/* ---- general branch ---- */

static void general_infinite(const tn_tpm_table *t, const tn_tpm_constants *k, const double r1[3], const double r2[3],
                             const double c[3], const double dir[3], tn_tpm_result *out, int *cells)
{
    (void)cells; /* reads the G table, whose cells out->g_cell reports */
    reduced_geometry g;
    if (!reduce(r1, r2, c, dir, &g)) {
        parallel_infinite(t, r1, r2, c, dir, out);
        return;
    }
    corrections cr;
    corrections_at(t, k, &g, &cr);
    double gh, gx1, gx2,
        dg = tn_tpm_g_difference_cells(t, g.h, cr.c_a * g.xi1, cr.c_a * g.xi2, &gh, &gx1, &gx2, out->g_cell);
    partials p;
    const double inv_ca = 1.0 / cr.c_a, cu_ca = cr.c_u * inv_ca;
    p.u = cu_ca * dg;
    p.u_1 = -cr.c_u * gx1;
    p.u_2 = cr.c_u * gx2;
    p.u_h = cr.dcu_dh * inv_ca * dg + cu_ca * gh; /* (dC_u/dh / C_u) U + ... */
    p.u_alpha = (cr.dcu_da - cu_ca * cr.dca_da) * inv_ca * dg + cu_ca * cr.dca_da * (g.xi2 * gx2 - g.xi1 * gx1);
    p.u_e = 0.0;
    out->energy = p.u;
    out->u_e = 0.0;
    partials_to_forces(&g, &p, out->f1, out->f2);
}

static void general_semi(const tn_tpm_table *t, const tn_tpm_constants *k, const double r1[3], const double r2[3],
                         const double end[3], const double dir[3], int raw, tn_tpm_result *out, int *cells)
{
    reduced_geometry g;
    if (!reduce(r1, r2, end, dir, &g)) {
        parallel_semi(t, r1, r2, end, dir, raw, out, cells);
        return;
    }
    out->g_cell[0] = out->g_cell[1] = -1;
    corrections cr;
    corrections_at(t, k, &g, &cr);
    double eta_e = (end[0] - g.o2[0]) * dir[0] + (end[1] - g.o2[1]) * dir[1] + (end[2] - g.o2[2]) * dir[2];
    double delta = g.xi2 - g.xi1, ca2 = cr.c_a * cr.c_a;
    double sum = 0, s1 = 0, s2 = 0, sh = 0, salpha = 0, sx = 0, hts[20], xts[20];
    for (int q = 0; q < 20; q++) { /* the table arguments first: their cache misses overlap */
        const double xi = g.xi1 + 0.5 * (1.0 + gl20_x[q]) * delta;
        hts[q] = sqrt(g.h * g.h + xi * xi * ca2);
        xts[q] = xi * g.cos_a - cr.c_e * eta_e;
    }
    ask_for_semi_cells(t, hts, xts, cells);
    for (int q = 0; q < 20; q++) {
        double theta = 0.5 * (1.0 + gl20_x[q]), w = 0.5 * gl20_w[q] * delta;
        double xi = g.xi1 + theta * delta;
        double ht = hts[q], xt = xts[q];
        double ds_dh, ds_dx, di_dh = 0.0;
        double d = tn_tpm_u_semi(t, ht, xt, &ds_dh, &ds_dx) - (raw ? 0.0 : tn_tpm_u_inf(t, ht, &di_dh));
        double dd_dh = ds_dh - di_dh, inv_ht = ht > 1e-6 ? 1.0 / ht : 0.0;
        double fp = dd_dh * xi * ca2 * inv_ht + ds_dx * g.cos_a;
        sum += w * d;
        s1 += w * (1.0 - theta) * fp;
        s2 += w * theta * fp;
        sh += w * dd_dh * g.h * inv_ht;
        salpha += w * (dd_dh * xi * xi * cr.c_a * cr.dca_da * inv_ht - ds_dx * (xi * g.sin_a + cr.dce_da * eta_e));
        sx += w * ds_dx;
    }
    partials p;
    p.u = cr.c_u * sum;
    p.u_1 = -p.u / delta + cr.c_u * s1;
    p.u_2 = p.u / delta + cr.c_u * s2;
    p.u_h = cr.dcu_dh / cr.c_u * p.u + cr.c_u * sh;
    p.u_alpha = cr.dcu_da / cr.c_u * p.u + cr.c_u * salpha;
    p.u_e = -cr.c_u * cr.c_e * sx;
    out->energy = p.u;
    out->u_e = p.u_e;
    partials_to_forces(&g, &p, out->f1, out->f2);
}

/* Weight W of the general formula, W = S(tau), tau = (cos^2 - cos^2 3deg) / (1 - 1e-6 - cos^2 3deg),
 * and its gradient with respect to r2 (that for r1 is the opposite). Returns -1 outside the blend
 * zone (general formula alone), 0 in the parallel zone. */
static double blend_weight(const double r1[3], const double r2[3], const double dir[3], double grad_r2[3])
{
    double e[3];
    for (int a = 0; a < 3; a++) e[a] = r2[a] - r1[a];
    const double c2_blend = TN_TPM_BLEND_COS2, c2_parallel = 1.0 - TN_TPM_PARALLEL_SIN2;
    const double ed = dot3(e, dir), ee = dot3(e, e);
    if (ed * ed <= 0.999 * c2_blend * ee) return -1.0; /* clearly outside the blend zone: no root needed */
    double L = sqrt(ee);
    for (int a = 0; a < 3; a++) e[a] /= L;
    double c = dot3(e, dir), c2 = c * c;
    if (c2 <= c2_blend) return -1.0;
    if (c2 >= c2_parallel) return 0.0;
    double span = c2_parallel - c2_blend, tau = (c2 - c2_blend) / span;
    double w = 1.0 - tau * tau * (3.0 - 2.0 * tau), dw_dtau = 6.0 * tau * (tau - 1.0);
    /* d(c^2)/d r2 = 2 c (dir - c e) / L */
    for (int a = 0; a < 3; a++) grad_r2[a] = dw_dtau / span * 2.0 * c * (dir[a] - c * e[a]) / L;
    return w;
}

typedef void (*segment_fn)(const tn_tpm_table *, const tn_tpm_constants *, const double *, const double *,
                           const double *, const double *, tn_tpm_result *, int *);

/* U = W U_general + (1 - W) U_parallel inside the blend zone, with the exact gradient. cells (may be
 * NULL): the u_s cells of the evaluation that the result mostly comes from (the general one in the zone). */
static void blended(segment_fn general, segment_fn parallel, const tn_tpm_table *t, const tn_tpm_constants *k,
                    const double r1[3], const double r2[3], const double p[3], const double dir[3], tn_tpm_result *out,
                    int *cells)
{
    double grad[3];
    double w = blend_weight(r1, r2, dir, grad);
    if (w < 0.0) {
        general(t, k, r1, r2, p, dir, out, cells);
        return;
    }
    if (w == 0.0) {
        parallel(t, k, r1, r2, p, dir, out, cells);
        return;
    }
    tn_tpm_result g, q;
    general(t, k, r1, r2, p, dir, &g, cells);
    parallel(t, k, r1, r2, p, dir, &q, NULL);
    out->g_cell[0] = g.g_cell[0], out->g_cell[1] = g.g_cell[1];
    double du = g.energy - q.energy;
    out->energy = w * g.energy + (1 - w) * q.energy;
    out->u_e = w * g.u_e + (1 - w) * q.u_e;
    for (int a = 0; a < 3; a++) {
        out->f1[a] = w * g.f1[a] + (1 - w) * q.f1[a] + du * grad[a];  /* grad_r1 W = -grad_r2 W */
        out->f2[a] = w * g.f2[a] + (1 - w) * q.f2[a] - du * grad[a];
    }
}

static void parallel_infinite_fn(const tn_tpm_table *t, const tn_tpm_constants *k, const double *r1, const double *r2,
                                 const double *c, const double *dir, tn_tpm_result *out, int *cells)
{
    (void)k, (void)cells;
    parallel_infinite(t, r1, r2, c, dir, out);
}

static void parallel_semi_fn(const tn_tpm_table *t, const tn_tpm_constants *k, const double *r1, const double *r2,
                             const double *e, const double *dir, tn_tpm_result *out, int *cells)
{
    (void)k;
    parallel_semi(t, r1, r2, e, dir, 0, out, cells);
}

static void parallel_semi_raw_fn(const tn_tpm_table *t, const tn_tpm_constants *k, const double *r1, const double *r2,
                                 const double *e, const double *dir, tn_tpm_result *out, int *cells)
{
    (void)k;
    parallel_semi(t, r1, r2, e, dir, 1, out, cells);
}

static void general_semi_deficit(const tn_tpm_table *t, const tn_tpm_constants *k, const double *r1, const double *r2,
                                 const double *e, const double *dir, tn_tpm_result *out, int *cells)
{
    general_semi(t, k, r1, r2, e, dir, 0, out, cells);
}

static void general_semi_raw(const tn_tpm_table *t, const tn_tpm_constants *k, const double *r1, const double *r2,
                             const double *e, const double *dir, tn_tpm_result *out, int *cells)
{
    general_semi(t, k, r1, r2, e, dir, 1, out, cells);
}

void tn_tpm_segment_infinite(const tn_tpm_table *t, const tn_tpm_constants *k, const double r1[3], const double r2[3],
                             const double c[3], const double dir[3], tn_tpm_result *out)
{
    blended(general_infinite, parallel_infinite_fn, t, k, r1, r2, c, dir, out, NULL);
}

void tn_tpm_segment_semi_deficit(const tn_tpm_table *t, const tn_tpm_constants *k, const double r1[3],
                                 const double r2[3], const double end[3], const double dir[3], tn_tpm_result *out)
{
    blended(general_semi_deficit, parallel_semi_fn, t, k, r1, r2, end, dir, out, NULL);
}

void tn_tpm_segment_semi_raw(const tn_tpm_table *t, const tn_tpm_constants *k, const double r1[3], const double r2[3],
                             const double end[3], const double dir[3], tn_tpm_result *out)
{
    blended(general_semi_raw, parallel_semi_raw_fn, t, k, r1, r2, end, dir, out, NULL);
}

void tn_tpm_segment_semi_raw_cells(const tn_tpm_table *t, const tn_tpm_constants *k, const double r1[3],
                                   const double r2[3], const double end[3], const double dir[3], tn_tpm_result *out,
                                   int cells[TN_TPM_SEMI_CELLS])
{
    blended(general_semi_raw, parallel_semi_raw_fn, t, k, r1, r2, end, dir, out, cells);
}

/* Squared distance of node q to segment (r1, r2) (spec 3.6 near-node rule). */
static double node_segment_distance2(const double q[3], const double r1[3], const double r2[3])
{
    double e[3], d1[3], d2[3];
    for (int a = 0; a < 3; a++) {
        e[a] = r2[a] - r1[a];
        d1[a] = q[a] - r1[a];
        d2[a] = q[a] - r2[a];
    }
    double best = fmin(dot3(d1, d1), dot3(d2, d2)), ll = dot3(e, e), along = dot3(d1, e);
    if (along > 0.0 && along < ll) best = fmin(best, dot3(d1, d1) - along * along / ll);
    return best;
}

/* Reaction of one semi-infinite term on the real segment (q_end, q_other): perpendicular force and
 * torque split over both nodes, the whole axial force on the end node (spec 4.3). */
static void add_reaction(const tn_tpm_result *r, const double r1[3], const double r2[3], const double q_end[3],
                         const double q_other[3], double sign, double f_end[3], double f_other[3])
{
    double tv[3], mid[3], ft[3], mt[3] = {0, 0, 0}, a1[3], a2[3], c1[3], c2[3];
    for (int a = 0; a < 3; a++) {
        tv[a] = q_other[a] - q_end[a];
        mid[a] = 0.5 * (q_end[a] + q_other[a]);
        ft[a] = -(r->f1[a] + r->f2[a]);
        a1[a] = r1[a] - mid[a];
        a2[a] = r2[a] - mid[a];
    }
    double ell = sqrt(dot3(tv, tv));
    for (int a = 0; a < 3; a++) tv[a] /= ell;
    cross3(a1, r->f1, c1);
    cross3(a2, r->f2, c2);
    for (int a = 0; a < 3; a++) mt[a] = -(c1[a] + c2[a]);
    double axial = dot3(ft, tv), mxt[3];
    cross3(mt, tv, mxt);
    for (int a = 0; a < 3; a++) {
        double perp = ft[a] - axial * tv[a];
        f_end[a] += sign * (0.5 * perp - mxt[a] / ell + axial * tv[a]);
        f_other[a] += sign * (0.5 * perp + mxt[a] / ell);
    }
}

double tn_tpm_segment_segment(const tn_tpm_table *t, const tn_tpm_constants *k, const double r1[3], const double r2[3],
                              const double qa[3], const double qb[3], long id_a, long id_b, double f_r1[3],
                              double f_r2[3], double f_qa[3], double f_qb[3])
{
    double da = node_segment_distance2(qa, r1, r2), db = node_segment_distance2(qb, r1, r2);
    int a_is_near = da < db || (da == db && id_a < id_b);
    const double *q_near = a_is_near ? qa : qb, *q_far = a_is_near ? qb : qa;
    double *f_near = a_is_near ? f_qa : f_qb, *f_far = a_is_near ? f_qb : f_qa;
    double dir[3];
    for (int a = 0; a < 3; a++) dir[a] = q_far[a] - q_near[a];
    double ell = sqrt(dot3(dir, dir));
    for (int a = 0; a < 3; a++) dir[a] /= ell;
    /* U_SS = delta(end at the near node) - delta(end at the far node), both running along dir: the
     * U_ST of the common line cancels (spec 3.4, consistency), and so do the u_inf terms of the two
     * deficits at the same quadrature points. The raw sums are used: where the line passes through s
     * (a tube end pointing at s) u_inf there is huge and its cancellation would leave round-off. */
    tn_tpm_result near, far;
    tn_tpm_segment_semi_raw(t, k, r1, r2, q_near, dir, &near);
    tn_tpm_segment_semi_raw(t, k, r1, r2, q_far, dir, &far);
    for (int a = 0; a < 3; a++) {
        f_r1[a] += near.f1[a] - far.f1[a];
        f_r2[a] += near.f2[a] - far.f2[a];
    }
    add_reaction(&near, r1, r2, q_near, q_far, 1.0, f_near, f_far);
    add_reaction(&far, r1, r2, q_far, q_near, -1.0, f_far, f_near);
    return near.energy - far.energy;
}
