#include "ff/tpm_table.h"
#include "core/constants.h"
#include "core/error.h"
#include "core/util.h"
#include "model/tube_type.h"
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_min.h>
#include <gsl/gsl_roots.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

tn_tpm_params tn_tpm_default_params(double radius)
{
    tn_tpm_params p;
    memset(&p, 0, sizeof p);
    p.radius = radius;
    p.eps_lj = 0.00284;
    p.sigma = 3.4;
    p.r_cut0 = 2.16 * 3.4;
    p.r_cut = 3.0 * 3.4;
    p.n_sigma = tn_surface_density();
    /* 0.5 A arc spacing converges u_inf to 1e-5 relative (128 points for (26,0), 88 for (10,10)). */
    int n = (int)ceil(2.0 * TN_PI * radius / 0.5);
    p.n_angles = 4 * ((n + 3) / 4);
    if (p.n_angles < 16) p.n_angles = 16;
    p.n_h = 1000;
    p.n_x = 1000;
    return p;
}

/* Eqs. 2.12-2.13: LJ with the cubic smooth cutoff, as a function of r^2. */
static inline double lj_cut(const tn_tpm_params *p, double r2)
{
    if (r2 >= p->r_cut * p->r_cut) return 0.0;
    double s2 = p->sigma * p->sigma / r2, s6 = s2 * s2 * s2;
    double v = 4.0 * p->eps_lj * (s6 * s6 - s6);
    if (r2 > p->r_cut0 * p->r_cut0) {
        double tau = (sqrt(r2) - p->r_cut0) / (p->r_cut - p->r_cut0);
        v *= 1.0 - tau * tau * (3.0 - 2.0 * tau);
    }
    return v;
}

/* The squared transverse distances d^2 between points of the two circles (periodic rule, n_angles
 * per circle) that are within the cutoff, merged into weighted classes (the symmetries
 * (phi1, phi2) -> (-phi1, -phi2) and -> (pi - phi2, pi - phi1) make most of them equal). */
typedef struct {
    int n;
    double *d2, *weight;
    double prefactor;  /* n_sigma^2 R^2 (2 pi / N)^2 */
} circle_pairs;

static int compare_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static tn_status circle_pairs_make(const tn_tpm_params *p, double h, circle_pairs *cp)
{
    int na = p->n_angles;
    double *all = malloc((size_t)na * na * sizeof *all);
    cp->d2 = malloc((size_t)na * na * sizeof *cp->d2);
    cp->weight = malloc((size_t)na * na * sizeof *cp->weight);
    if (!all || !cp->d2 || !cp->weight) {
        free(all);
        free(cp->d2);
        free(cp->weight);
        return tn_error(TN_ERR_NOMEM, "TPM quadrature pairs");
    }
    double dphi = 2.0 * TN_PI / na, rc2 = p->r_cut * p->r_cut, R = p->radius;
    int m = 0;
    for (int i = 0; i < na; i++)
        for (int j = 0; j < na; j++) {
            double a = h + R * cos(j * dphi) - R * cos(i * dphi), b = R * (sin(j * dphi) - sin(i * dphi));
            double d2 = a * a + b * b;
            if (d2 < rc2) all[m++] = d2;
        }
    qsort(all, (size_t)m, sizeof *all, compare_double);
    cp->n = 0;
    for (int k = 0; k < m; k++) {
        if (cp->n > 0 && all[k] - cp->d2[cp->n - 1] <= 1e-12 * (1.0 + all[k])) {
            cp->weight[cp->n - 1] += 1.0;
            continue;
        }
        cp->d2[cp->n] = all[k];
        cp->weight[cp->n] = 1.0;
        cp->n++;
    }
    free(all);
    cp->prefactor = p->n_sigma * p->n_sigma * R * R * dphi * dphi;
    return TN_OK;
}

static void circle_pairs_free(circle_pairs *cp)
{
    free(cp->d2);
    free(cp->weight);
}

/* Cross-section pair density f_h(s): energy per unit length squared between two cross-sections a
 * distance s apart; u_inf = 2 int_0^inf f ds, u_s(h, x) = int_{-x}^inf f(|s|) ds. */
static double section_density(const tn_tpm_params *p, const circle_pairs *cp, double s)
{
    double s2 = s * s, sum = 0.0;
    for (int k = 0; k < cp->n; k++) sum += cp->weight[k] * lj_cut(p, cp->d2[k] + s2);
    return cp->prefactor * sum;
}

typedef struct {
    const tn_tpm_params *p;
    const circle_pairs *cp;
} density_ctx;

static double density_gsl(double s, void *ctx)
{
    density_ctx *c = ctx;
    return section_density(c->p, c->cp, s);
}

/* int_a^b f_h(s) ds by adaptive Gauss-Kronrod, split where the pairs' cutoffs start. */
static double integrate_density(const tn_tpm_params *p, const circle_pairs *cp, double a, double b)
{
    if (!(b > a)) return 0.0;
    gsl_integration_workspace *w = gsl_integration_workspace_alloc(2000);
    density_ctx ctx = {p, cp};
    gsl_function F = {density_gsl, &ctx};
    double total = 0.0;
    /* Subintervals of <= 0.5 A keep the integrand smooth enough for 1e-11 relative accuracy. */
    int pieces = (int)ceil((b - a) / 0.5);
    for (int k = 0; k < pieces; k++) {
        double lo = a + (b - a) * k / pieces, hi = a + (b - a) * (k + 1) / pieces, value, err;
        gsl_integration_qag(&F, lo, hi, 1e-14, 1e-11, 2000, GSL_INTEG_GAUSS41, w, &value, &err);
        total += value;
    }
    gsl_integration_workspace_free(w);
    return total;
}

double tn_tpm_direct_u_inf(const tn_tpm_params *p, double h)
{
    gsl_set_error_handler_off();
    circle_pairs cp;
    if (circle_pairs_make(p, h, &cp) != TN_OK) return NAN;
    double u = 2.0 * integrate_density(p, &cp, 0.0, p->r_cut);
    circle_pairs_free(&cp);
    return u;
}

double tn_tpm_direct_u_semi(const tn_tpm_params *p, double h, double x)
{
    gsl_set_error_handler_off();
    circle_pairs cp;
    if (circle_pairs_make(p, h, &cp) != TN_OK) return NAN;
    double u;
    if (x >= 0.0) u = integrate_density(p, &cp, 0.0, fmin(x, p->r_cut)) + integrate_density(p, &cp, 0.0, p->r_cut);
    else u = integrate_density(p, &cp, fmin(-x, p->r_cut), p->r_cut);
    circle_pairs_free(&cp);
    return u;
}

/* ---- characteristic numbers ---- */

static double u_inf_gsl(double h, void *params) { return tn_tpm_direct_u_inf(params, h); }

static tn_status characteristic_numbers(tn_tpm_table *t)
{
    const tn_tpm_params *p = &t->params;
    double R2 = 2.0 * p->radius;
    /* Bracket the minimum from the table column, then Brent on the direct quadrature. */
    int best = 0;
    for (int i = 1; i < t->u_inf.n; i++)
        if (t->u_inf.f[i] < t->u_inf.f[best]) best = i;
    double dh = t->u_inf.dx, h_best = t->u_inf.x0 + best * dh;
    gsl_function F = {u_inf_gsl, (void *)p};
    gsl_min_fminimizer *m = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
    if (!m) return tn_error(TN_ERR_NOMEM, "minimizer");
    tn_status st = TN_OK;
    if (gsl_min_fminimizer_set(m, &F, h_best, h_best - 2 * dh, h_best + 2 * dh) != GSL_SUCCESS)
        st = tn_error(TN_ERR_NUMERIC, "TPM: cannot bracket the minimum of u_inf near h = %g A", h_best);
    for (int it = 0; st == TN_OK && it < 100; it++) {
        gsl_min_fminimizer_iterate(m);
        if (gsl_min_fminimizer_x_upper(m) - gsl_min_fminimizer_x_lower(m) < 1e-8) break;
    }
    if (st == TN_OK) t->h_eq = gsl_min_fminimizer_x_minimum(m);
    gsl_min_fminimizer_free(m);
    TN_TRY(st);
    double u0 = tn_tpm_direct_u_inf(p, t->h_eq);
    t->well_depth = -u0;
    /* K_vdW by a 5-point second difference (step 0.02 A: truncation ~1e-6 relative). */
    double e = 0.02;
    double up1 = tn_tpm_direct_u_inf(p, t->h_eq + e), um1 = tn_tpm_direct_u_inf(p, t->h_eq - e);
    double up2 = tn_tpm_direct_u_inf(p, t->h_eq + 2 * e), um2 = tn_tpm_direct_u_inf(p, t->h_eq - 2 * e);
    t->stiffness = (-up2 + 16 * up1 - 30 * u0 + 16 * um1 - um2) / (12 * e * e);
    /* Zero crossing below h_eq. */
    gsl_root_fsolver *r = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!r) return tn_error(TN_ERR_NOMEM, "root solver");
    double lo = R2 + 1.5, hi = t->h_eq;
    if (tn_tpm_direct_u_inf(p, lo) <= 0.0 || gsl_root_fsolver_set(r, &F, lo, hi) != GSL_SUCCESS) {
        gsl_root_fsolver_free(r);
        return tn_error(TN_ERR_NUMERIC, "TPM: u_inf has no zero between gaps 1.5 A and %g A", hi - R2);
    }
    for (int it = 0; it < 100; it++) {
        gsl_root_fsolver_iterate(r);
        if (gsl_root_fsolver_x_upper(r) - gsl_root_fsolver_x_lower(r) < 1e-9) break;
    }
    t->zero_gap = gsl_root_fsolver_root(r) - R2;
    gsl_root_fsolver_free(r);
    return TN_OK;
}

static tn_status build_derived(tn_tpm_table *t, const double *a_values, int n_a_values);

/* ---- tables ---- */

static tn_status check_params(const tn_tpm_params *p)
{
    if (!(p->radius > 0 && p->eps_lj > 0 && p->sigma > 0 && p->r_cut0 > 0 && p->r_cut > p->r_cut0 && p->n_sigma > 0) ||
        p->n_angles < 8 || p->n_angles % 4 || p->n_h < 10 || p->n_x < 10 || p->n_x % 2 ||
        p->n_h > TN_TPM_MAX_GRID || p->n_x > TN_TPM_MAX_GRID)
        return tn_error(TN_ERR_INPUT, "TPM: invalid table parameters (R %g A, r_c %g A, %d angles, %d x %d grid)",
                        p->radius, p->r_cut, p->n_angles, p->n_h, p->n_x);
    return TN_OK;
}

static void table_geometry(const tn_tpm_params *p, double *h_max, double *x_max)
{
    *h_max = 2.0 * p->radius + p->r_cut;
    *x_max = p->r_cut + 0.25;
}

/* Computes the node values: u_inf (n_h + 1) and u_s ((n_h + 1) x (n_x + 1)), spec 2.3 with the
 * corner rule (linear extrapolation in h into the overlap corner). */
static tn_status compute_nodes(const tn_tpm_params *p, double *u_inf, double *u_semi)
{
    double h_max, x_max;
    table_geometry(p, &h_max, &x_max);
    const int nh = p->n_h, nx = p->n_x, K = nx / 2;
    const double dh = h_max / nh, dx = 2.0 * x_max / nx;
    const int i_a = 1 + (int)floor((2.0 * p->radius + 0.25) / dh);
    const int j_a = (int)floor((x_max - 0.5) / dx) - 1;
    if (i_a + 1 > nh) return tn_error(TN_ERR_INPUT, "TPM: grid too coarse");
    /* 3-point Gauss-Legendre per grid interval of the cumulative integral in s. */
    static const double gl_x[3] = {-0.7745966692414834, 0.0, 0.7745966692414834};
    static const double gl_w[3] = {0.5555555555555556, 0.8888888888888888, 0.5555555555555556};
    tn_status status = TN_OK;
#pragma omp parallel for schedule(dynamic, 4)
    for (int i = 0; i <= nh; i++) {
        double *row = u_semi + (size_t)i * (nx + 1);
        if (i == nh) { /* h = 2R + r_c: beyond every pair */
            for (int j = 0; j <= nx; j++) row[j] = 0.0;
            u_inf[i] = 0.0;
            continue;
        }
        circle_pairs cp;
        if (circle_pairs_make(p, i * dh, &cp) != TN_OK) {
#pragma omp atomic write
            status = TN_ERR_NOMEM;
            continue;
        }
        int overlap_row = i < i_a;
        int k_min = overlap_row ? K - j_a : 0;
        /* tail[k] = int_{s_k}^{s_K} f ds, s_k = k dx */
        double *tail = malloc((size_t)(K + 1) * sizeof *tail);
        if (!tail) {
            circle_pairs_free(&cp);
#pragma omp atomic write
            status = TN_ERR_NOMEM;
            continue;
        }
        tail[K] = 0.0;
        for (int k = K - 1; k >= k_min; k--) {
            double mid = (k + 0.5) * dx, acc = 0.0;
            for (int q = 0; q < 3; q++) acc += gl_w[q] * section_density(p, &cp, mid + 0.5 * dx * gl_x[q]);
            tail[k] = tail[k + 1] + 0.5 * dx * acc;
        }
        if (overlap_row) {
            for (int j = 0; j <= j_a; j++) row[j] = tail[K - j];
        } else {
            double total = 2.0 * tail[0];
            u_inf[i] = total;
            for (int j = 0; j <= K; j++) row[j] = tail[K - j];        /* x = -s: behind the end */
            for (int j = K + 1; j <= nx; j++) row[j] = total - tail[j - K]; /* complementarity */
        }
        free(tail);
        circle_pairs_free(&cp);
    }
    if (status != TN_OK) return tn_error(status, "TPM: out of memory while computing tables");
    /* Corner rule: overlapping rows, columns j > j_a, and u_inf below i_a. */
    for (int i = 0; i < i_a; i++) {
        const double *ra = u_semi + (size_t)i_a * (nx + 1), *rb = u_semi + (size_t)(i_a + 1) * (nx + 1);
        double *row = u_semi + (size_t)i * (nx + 1);
        for (int j = j_a + 1; j <= nx; j++) row[j] = ra[j] + (i - i_a) * (rb[j] - ra[j]);
        u_inf[i] = u_inf[i_a] + (i - i_a) * (u_inf[i_a + 1] - u_inf[i_a]);
    }
    return TN_OK;
}

static tn_status build_splines(tn_tpm_table *t, const double *u_inf, const double *u_semi)
{
    const tn_tpm_params *p = &t->params;
    table_geometry(p, &t->h_max, &t->x_max);
    double dh = t->h_max / p->n_h, dx = 2.0 * t->x_max / p->n_x;
    TN_TRY(tn_cubic1d_build(&t->u_inf, p->n_h + 1, 0.0, dh, u_inf));
    return tn_bicubic_build(&t->u_semi, p->n_h + 1, p->n_x + 1, 0.0, dh, -t->x_max, dx, u_semi);
}

tn_status tn_tpm_table_build(const tn_tpm_params *p, tn_tpm_table *t)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked here; never abort the program */
    memset(t, 0, sizeof *t);
    TN_TRY(check_params(p));
    t->params = *p;
    size_t n_semi = (size_t)(p->n_h + 1) * (p->n_x + 1);
    double *u_inf = malloc((size_t)(p->n_h + 1) * sizeof *u_inf), *u_semi = malloc(n_semi * sizeof *u_semi);
    tn_status st = (u_inf && u_semi) ? TN_OK : tn_error(TN_ERR_NOMEM, "TPM tables");
    if (st == TN_OK) st = compute_nodes(p, u_inf, u_semi);
    if (st == TN_OK) st = build_splines(t, u_inf, u_semi);
    free(u_inf);
    free(u_semi);
    if (st == TN_OK) st = characteristic_numbers(t);
    if (st == TN_OK) st = build_derived(t, NULL, 0);
    if (st != TN_OK) tn_tpm_table_free(t);
    return st;
}

void tn_tpm_table_free(tn_tpm_table *t)
{
    tn_cubic1d_free(&t->u_inf);
    tn_bicubic_free(&t->u_semi);
    tn_bicubic_free(&t->g_table);
    tn_cubic1d_free(&t->g_total);
    tn_cubic1d_free(&t->line_integral);
}

/* ---- derived tables: line integral, A(h), G(h, X) ---- */

typedef struct {
    const tn_tpm_params *p;
    double d2;
} line_ctx;

static double line_integrand(double s, void *ctx)
{
    line_ctx *c = ctx;
    return lj_cut(c->p, c->d2 + s * s);
}

/* Lambda(d) = 2 int_0^sqrt(rc^2 - d^2) phi(sqrt(d^2 + s^2)) ds on d in [0.5 A, r_c]. */
static tn_status build_line_integral(tn_tpm_table *t)
{
    const tn_tpm_params *p = &t->params;
    enum { N = 4001 };
    const double d_lo = 0.5, dd = (p->r_cut - d_lo) / (N - 1);
    double *values = malloc(N * sizeof *values);
    if (!values) return tn_error(TN_ERR_NOMEM, "line integral table");
#pragma omp parallel
    {
        gsl_integration_workspace *w = gsl_integration_workspace_alloc(1000);
#pragma omp for schedule(static)
        for (int k = 0; k < N; k++) {
            double d = d_lo + k * dd, top = sqrt(fmax(p->r_cut * p->r_cut - d * d, 0.0)), v = 0.0, err;
            line_ctx ctx = {p, d * d};
            gsl_function F = {line_integrand, &ctx};
            /* A roundoff status near the cutoff still returns the best estimate (error far below 1e-10). */
            if (top > 0.0 && w) gsl_integration_qag(&F, 0.0, top, 1e-16, 1e-11, 1000, GSL_INTEG_GAUSS41, w, &v, &err);
            values[k] = 2.0 * v;
        }
        if (w) gsl_integration_workspace_free(w);
    }
    tn_status st = tn_cubic1d_build(&t->line_integral, N, d_lo, dd, values);
    free(values);
    return st;
}

double tn_tpm_direct_u_cross90(const tn_tpm_table *t, double h, double xi)
{
    const tn_tpm_params *p = &t->params;
    const int na = p->n_angles;
    const double R = p->radius, dphi = 2.0 * TN_PI / na, rc2 = p->r_cut * p->r_cut;
    /* Section of tube 1 at z = xi: (R cos f1, R sin f1, xi); tube 2 along y through x = h:
     * (h + R cos f2, eta, R sin f2). The eta integral is the full line integral at distance d. */
    double stack[2 * 512], *rc = na <= 512 ? stack : malloc(2 * (size_t)na * sizeof *rc), *rs = rc + na;
    if (!rc) return NAN;
    for (int i = 0; i < na; i++) { /* the circle once, not na^2 sincos calls */
        rc[i] = R * cos(i * dphi);
        rs[i] = R * sin(i * dphi);
    }
    double sum = 0.0;
    for (int i = 0; i < na; i++)
        for (int j = 0; j < na; j++) {
            double a = rc[i] - h - rc[j], b = xi - rs[j], d2 = a * a + b * b;
            if (d2 < rc2) sum += tn_cubic1d_eval(&t->line_integral, sqrt(d2), NULL);
        }
    if (rc != stack) free(rc);
    return p->n_sigma * p->n_sigma * R * R * dphi * dphi * sum;
}

typedef struct {
    const tn_tpm_table *t;
    double h;
} cross_ctx;

static double cross_gsl(double xi, void *ctx)
{
    cross_ctx *c = ctx;
    return tn_tpm_direct_u_cross90(c->t, c->h, xi);
}

/* min over xi of the true 90-degree section density (symmetric in xi: search xi >= 0). */
static double min_cross_density(const tn_tpm_table *t, double h)
{
    double best_xi = 0.0, best = tn_tpm_direct_u_cross90(t, h, 0.0);
    for (double xi = 0.25; xi <= 8.0; xi += 0.25) {
        double v = tn_tpm_direct_u_cross90(t, h, xi);
        if (v < best) best = v, best_xi = xi;
    }
    if (best_xi == 0.0) { /* minimum at the crossing or within the first step */
        double v = tn_tpm_direct_u_cross90(t, h, 0.125);
        if (v >= best) return best;
        best_xi = 0.125;
        best = v;
    }
    cross_ctx ctx = {t, h};
    gsl_function F = {cross_gsl, &ctx};
    gsl_min_fminimizer *m = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
    double lo = fmax(best_xi - 0.25, 0.0), hi = best_xi + 0.25;
    if (m && gsl_min_fminimizer_set(m, &F, best_xi, lo, hi) == GSL_SUCCESS) {
        for (int it = 0; it < 100; it++) {
            gsl_min_fminimizer_iterate(m);
            if (gsl_min_fminimizer_x_upper(m) - gsl_min_fminimizer_x_lower(m) < 1e-7) break;
        }
        best = gsl_min_fminimizer_f_minimum(m);
    }
    if (m) gsl_min_fminimizer_free(m);
    return best;
}

/* Fritsch-Carlson slopes (spec 3.2, normative). */
static void pchip_slopes(int n, const double *x, const double *y, double *d)
{
    double h[32], delta[32];
    for (int j = 0; j < n - 1; j++) {
        h[j] = x[j + 1] - x[j];
        delta[j] = (y[j + 1] - y[j]) / h[j];
    }
    for (int j = 1; j < n - 1; j++) {
        if (delta[j - 1] == 0.0 || delta[j] == 0.0 || (delta[j - 1] > 0) != (delta[j] > 0)) {
            d[j] = 0.0;
        } else {
            double w1 = 2 * h[j] + h[j - 1], w2 = h[j] + 2 * h[j - 1];
            d[j] = (w1 + w2) / (w1 / delta[j - 1] + w2 / delta[j]);
        }
    }
    for (int side = 0; side < 2; side++) {
        /* end slope: three-point formula, then the shape-preserving limits */
        int e = side ? n - 1 : 0;
        double h0 = side ? h[n - 2] : h[0], h1 = side ? h[n - 3] : h[1];
        double d0 = side ? delta[n - 2] : delta[0], d1 = side ? delta[n - 3] : delta[1];
        double v = ((2 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
        if ((v > 0) != (d0 > 0) || v == 0.0) v = 0.0;
        else if ((d0 > 0) != (d1 > 0) && fabs(v) > 3 * fabs(d0)) v = 3 * d0;
        d[e] = v;
    }
}

/* The knots of A(h); their values by direct quadrature unless cached (known != NULL, n_known values). */
static tn_status build_correction_a(tn_tpm_table *t, const double *known, int n_known)
{
    const tn_tpm_params *p = &t->params;
    double h_a0 = 2 * p->radius + 1.0, h_a1 = 2 * p->radius + 0.95 * p->r_cut;
    int n = 0;
    for (int k = 0; k < 20; k++) {
        double h = h_a0 + k * (h_a1 - h_a0) / 19.0;
        if (n > 0 && t->a_knot_h[n - 1] < t->h_eq && h > t->h_eq) t->a_knot_h[n++] = t->h_eq;
        t->a_knot_h[n++] = h;
    }
    t->n_a_knots = n;
    t->a_knot_inv_step = (n - 1) / (t->a_knot_h[n - 1] - t->a_knot_h[0]);
    tn_status st = TN_OK;
    if (known && n_known == n) {
        memcpy(t->a_knot_value, known, (size_t)n * sizeof *known);
        pchip_slopes(n, t->a_knot_h, t->a_knot_value, t->a_knot_slope);
        return TN_OK;
    }
#pragma omp parallel for schedule(dynamic, 1)
    for (int k = 0; k < n; k++) {
        double h = t->a_knot_h[k];
        double reference = tn_tpm_direct_u_inf(p, fmax(h, t->h_eq));
        double value = min_cross_density(t, h) / reference;
        if (!isfinite(value)) {
#pragma omp atomic write
            st = TN_ERR_NUMERIC;
        }
        t->a_knot_value[k] = value;
    }
    if (st != TN_OK) return tn_error(st, "TPM: correction A(h) is not finite");
    pchip_slopes(n, t->a_knot_h, t->a_knot_value, t->a_knot_slope);
    return TN_OK;
}

double tn_tpm_correction_a(const tn_tpm_table *t, double h, double *da_dh)
{
    const int n = t->n_a_knots;
    if (h <= t->a_knot_h[0] || h >= t->a_knot_h[n - 1]) {
        if (da_dh) *da_dh = 0.0;
        return h <= t->a_knot_h[0] ? t->a_knot_value[0] : t->a_knot_value[n - 1];
    }
    /* the interval knot[j] < h <= knot[j + 1]: the knots are nearly uniform (h_eq inserted), so a guess
     * from the mean spacing is at most one or two knots off */
    const double guess = (h - t->a_knot_h[0]) * t->a_knot_inv_step;
    int j = guess < n - 2 ? (int)guess : n - 2; /* also NaN (no conversion), which then gives NaN as before */
    while (j > 0 && h <= t->a_knot_h[j]) j--;
    while (j < n - 2 && h > t->a_knot_h[j + 1]) j++;
    double w = t->a_knot_h[j + 1] - t->a_knot_h[j], u = (h - t->a_knot_h[j]) / w, u2 = u * u, u3 = u2 * u;
    double y0 = t->a_knot_value[j], y1 = t->a_knot_value[j + 1];
    double m0 = t->a_knot_slope[j] * w, m1 = t->a_knot_slope[j + 1] * w;
    if (da_dh)
        *da_dh = ((6 * u2 - 6 * u) * y0 + (3 * u2 - 4 * u + 1) * m0 + (-6 * u2 + 6 * u) * y1 + (3 * u2 - 2 * u) * m1) / w;
    return (2 * u3 - 3 * u2 + 1) * y0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * y1 + (u3 - u2) * m1;
}

/* X_min(h), X_max(h) of spec 3.3 and their derivatives. */
static void g_abscissa(const tn_tpm_table *t, double h, double *x_min, double *dx_min, double *x_max, double *dx_max)
{
    double h1 = 2 * t->params.radius, h2 = h1 + 1.0;
    double root = h < h2 ? sqrt(h2 * h2 - h * h) : 0.0;
    double droot = h < h2 && root > 0 ? -h / root : 0.0;
    if (h <= h1) {
        *x_min = root;
        *dx_min = droot;
    } else if (h < h2) {
        double tau = (h - h1) / (h2 - h1), s5 = 1 - tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
        double ds5 = -30 * tau * tau * (1 - tau) * (1 - tau) / (h2 - h1);
        *x_min = root * s5;
        *dx_min = droot * s5 + root * ds5;
    } else {
        *x_min = 0.0;
        *dx_min = 0.0;
    }
    double xs = t->g_x_star;
    *x_max = sqrt(xs * xs - h * h);
    *dx_max = -h / *x_max;
}

/* The G table holds the tail T(h, t) = int_{X(h,t)}^{X_max(h)} u_inf(sqrt(h^2 + s^2)) ds, summed from
 * X_max down, and g_total(h) = T(h, 0) = F(h, 1) (spec 3.3: G(h, X) = sign(X) (T(h, 0) - T(h, t(|X|)))).
 * A segment on one side of the closest approach of a line then gets G(X2) - G(X1) = T1 - T2 from two
 * moderate tails. Below a gap of ~2 A the integral from X_min holds the huge repulsive core (1e4-1e5
 * eV in the overlap rows), and the difference of two such cumulative values lost 1e-11 eV in U and
 * 1e-7 eV/A in the forces (a nearly parallel equivalent line whose axis line passes 100 A away at a
 * 0.5 A gap; found as forces changing when positions moved by 1e-13 A). */
static tn_status build_g_table(tn_tpm_table *t)
{
    const int nh = t->params.n_h, nt = 1000;
    const double dh = t->h_max / nh;
    t->g_x_star = t->h_max + 1.0;
    double *values = malloc((size_t)(nh + 1) * (nt + 1) * sizeof *values), *total = malloc((size_t)(nh + 1) * sizeof *total);
    if (!values || !total) {
        free(values);
        free(total);
        return tn_error(TN_ERR_NOMEM, "G table");
    }
    static const double gl_x[3] = {-0.7745966692414834, 0.0, 0.7745966692414834};
    static const double gl_w[3] = {0.5555555555555556, 0.8888888888888888, 0.5555555555555556};
#pragma omp parallel for schedule(static)
    for (int i = 0; i <= nh; i++) {
        double h = i * dh, x_min, dx_min, x_max, dx_max;
        g_abscissa(t, h, &x_min, &dx_min, &x_max, &dx_max);
        double step = (x_max - x_min) / nt, acc = 0.0;
        double *row = values + (size_t)i * (nt + 1);
        row[nt] = 0.0;
        for (int j = nt - 1; j >= 0; j--) {
            double mid = x_min + (j + 0.5) * step, part = 0.0;
            for (int q = 0; q < 3; q++) {
                double s = mid + 0.5 * step * gl_x[q];
                part += gl_w[q] * tn_tpm_u_inf(t, sqrt(h * h + s * s), NULL);
            }
            acc += 0.5 * step * part;
            row[j] = acc;
        }
        total[i] = row[0];
    }
    tn_status st = tn_bicubic_build(&t->g_table, nh + 1, nt + 1, 0.0, dh, 0.0, 1.0 / nt, values);
    if (st == TN_OK) st = tn_cubic1d_build(&t->g_total, nh + 1, 0.0, dh, total);
    free(values);
    free(total);
    return st;
}

/* The abscissa map of the G table at one h: X = X_min + t (X_max - X_min). */
typedef struct {
    double x_min, dx_min, dx_max, inv_width;
} g_map;

static g_map g_map_at(const tn_tpm_table *t, double h)
{
    g_map m;
    double x_max;
    g_abscissa(t, h, &m.x_min, &m.dx_min, &x_max, &m.dx_max);
    m.inv_width = 1.0 / (x_max - m.x_min);
    return m;
}

/* Tail T(h, |x|) with dT/dh at fixed |x| and dT/d|x|. */
static double g_tail(const tn_tpm_table *t, const g_map *m, double h, double a, double *dt_dh, double *dt_da)
{
    double tt = (a - m->x_min) * m->inv_width, f_h, f_t;
    if (tt >= 1.0) { /* beyond X_max(h): the tail is zero (the table's last column, exactly), no read */
        *dt_dh = *dt_da = 0.0;
        return 0.0;
    }
    double f = tn_bicubic_eval(&t->g_table, h, tt, &f_h, &f_t);
    *dt_da = f_t * m->inv_width;
    *dt_dh = f_h - f_t * (tt * m->dx_max + (1 - tt) * m->dx_min) * m->inv_width;
    return f;
}

double tn_tpm_g(const tn_tpm_table *t, double h, double x, double *dg_dh, double *dg_dx)
{
    if (h >= t->h_max) {
        if (dg_dh) *dg_dh = 0.0;
        if (dg_dx) *dg_dx = 0.0;
        return 0.0;
    }
    double sign = x < 0 ? -1.0 : 1.0, th, ta, d_total;
    const g_map m = g_map_at(t, h);
    double tail = g_tail(t, &m, h, fabs(x), &th, &ta), total = tn_cubic1d_eval(&t->g_total, h, &d_total);
    if (dg_dx) *dg_dx = -ta;
    if (dg_dh) *dg_dh = sign * (d_total - th);
    return sign * (total - tail);
}

double tn_tpm_g_difference(const tn_tpm_table *t, double h, double x1, double x2, double *d_dh, double *d_dx1,
                           double *d_dx2)
{
    int cells[2];
    return tn_tpm_g_difference_cells(t, h, x1, x2, d_dh, d_dx1, d_dx2, cells);
}

double tn_tpm_g_difference_cells(const tn_tpm_table *t, double h, double x1, double x2, double *d_dh, double *d_dx1,
                                 double *d_dx2, int cells[2])
{
    cells[0] = cells[1] = -1;
    if (h >= t->h_max) {
        *d_dh = *d_dx1 = *d_dx2 = 0.0;
        return 0.0;
    }
    double th1, ta1, th2, ta2;
    const g_map m = g_map_at(t, h); /* one h for both tails */
    const double t1 = (fabs(x1) - m.x_min) * m.inv_width, t2 = (fabs(x2) - m.x_min) * m.inv_width;
    if (t1 < 1.0) { /* the two misses overlap */
        cells[0] = (int)tn_bicubic_cell(&t->g_table, h, t1);
        tn_bicubic_prefetch_cell(&t->g_table, (size_t)cells[0]);
    }
    if (t2 < 1.0) {
        cells[1] = (int)tn_bicubic_cell(&t->g_table, h, t2);
        tn_bicubic_prefetch_cell(&t->g_table, (size_t)cells[1]);
    }
    double tail1 = g_tail(t, &m, h, fabs(x1), &th1, &ta1), tail2 = g_tail(t, &m, h, fabs(x2), &th2, &ta2);
    *d_dx1 = -ta1;
    *d_dx2 = -ta2;
    if ((x1 >= 0.0) == (x2 >= 0.0)) { /* one side of the closest approach: the two tails alone */
        double sign = x2 >= 0.0 ? 1.0 : -1.0;
        *d_dh = sign * (th1 - th2);
        return sign * (tail1 - tail2);
    }
    double d_total, total = tn_cubic1d_eval(&t->g_total, h, &d_total), sign2 = x2 >= 0.0 ? 1.0 : -1.0;
    *d_dh = sign2 * (2.0 * d_total - th1 - th2);
    return sign2 * (2.0 * total - tail1 - tail2);
}

/* Tables derived from u_inf: built after the densities, whether computed or read from the cache
 * (which also holds the A(h) knot values: their 90-degree surface quadratures cost seconds). */
static tn_status build_derived(tn_tpm_table *t, const double *a_values, int n_a_values)
{
    TN_TRY(build_line_integral(t));
    TN_TRY(build_g_table(t));
    return build_correction_a(t, a_values, n_a_values);
}

tn_status tn_tpm_table_assemble(const tn_tpm_params *p, const double *u_inf, const double *u_semi,
                                const double numbers[4], const double *a_values, int n_a_values, tn_tpm_table *t)
{
    TN_TRY(check_params(p));
    gsl_set_error_handler_off();
    if (n_a_values < 1 || n_a_values > (int)(sizeof t->a_knot_value / sizeof t->a_knot_value[0]))
        return tn_error(TN_ERR_CORRUPT, "tubular-potential tables: %d correction knots", n_a_values);
    memset(t, 0, sizeof *t);
    t->params = *p;
    tn_status st = build_splines(t, u_inf, u_semi);
    t->h_eq = numbers[0];
    t->well_depth = numbers[1];
    t->zero_gap = numbers[2];
    t->stiffness = numbers[3];
    if (st == TN_OK) st = build_derived(t, a_values, n_a_values);
    if (st != TN_OK) tn_tpm_table_free(t);
    return st;
}
