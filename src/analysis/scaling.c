#include "analysis/scaling.h"
#include "core/error.h"
#include <gsl/gsl_multifit_nlinear.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const int law_params[TN_LAW_COUNT] = {3, 2, 4, 4};
/* index of the prefactor (fitted as its logarithm: it stays positive) */
static const int law_prefactor[TN_LAW_COUNT] = {0, 0, 1, 1};

double tn_scaling_eval(tn_scaling_law law, const double *p, double length, double density)
{
    const double N = length * density;
    switch (law) {
    case TN_LAW_41: return N > p[1] ? p[0] * pow(N - p[1], p[2]) : 0.0;
    case TN_LAW_42: return p[0] * pow(N, p[1]);
    case TN_LAW_43:
    case TN_LAW_44: return p[0] + p[1] * pow(N / pow(density, p[2]), p[3]);
    default: return NAN;
    }
}

typedef struct {
    tn_scaling_law law;
    const tn_scaling_point *pts;
    int n;
    double fixed[4];   /* full parameter vector; the free entries are overwritten from x */
    int free_idx[4], n_free;
} fit_ctx;

static void unpack(const fit_ctx *c, const gsl_vector *x, double p[4])
{
    memcpy(p, c->fixed, sizeof c->fixed);
    for (int k = 0; k < c->n_free; k++) {
        int i = c->free_idx[k];
        double v = gsl_vector_get(x, (size_t)k);
        p[i] = i == law_prefactor[c->law] ? exp(v) : v;
    }
}

static double data_value(tn_scaling_law law, const tn_scaling_point *pt)
{
    return law == TN_LAW_41 || law == TN_LAW_43 ? pt->modulus : pt->strength;
}

static int residuals(const gsl_vector *x, void *v, gsl_vector *f)
{
    const fit_ctx *c = v;
    double p[4];
    unpack(c, x, p);
    for (int i = 0; i < c->n; i++) {
        double r = tn_scaling_eval(c->law, p, c->pts[i].length, c->pts[i].density) - data_value(c->law, &c->pts[i]);
        gsl_vector_set(f, (size_t)i, isfinite(r) ? r : 1e6);
    }
    return GSL_SUCCESS;
}

static double rms_of(tn_scaling_law law, const double *p, const tn_scaling_point *pts, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++) {
        double r = tn_scaling_eval(law, p, pts[i].length, pts[i].density) - data_value(law, &pts[i]);
        s += r * r;
    }
    return sqrt(s / n);
}

/* Levenberg-Marquardt from p (full vector) over the entries not in `fixed_mask`; p gets the result
 * when it improves the RMS. Returns the RMS. */
static double lm(tn_scaling_law law, const tn_scaling_point *pts, int n, double p[4], unsigned fixed_mask)
{
    fit_ctx c = {.law = law, .pts = pts, .n = n};
    memcpy(c.fixed, p, sizeof c.fixed);
    for (int i = 0; i < law_params[law]; i++)
        if (!(fixed_mask & (1u << i))) c.free_idx[c.n_free++] = i;
    double best = rms_of(law, p, pts, n);
    if (c.n_free == 0 || n < c.n_free) return best;
    gsl_multifit_nlinear_fdf fdf = {.f = residuals, .df = NULL, .fvv = NULL, .n = (size_t)n, .p = (size_t)c.n_free, .params = &c};
    gsl_multifit_nlinear_parameters par = gsl_multifit_nlinear_default_parameters();
    par.trs = gsl_multifit_nlinear_trs_lm;
    gsl_multifit_nlinear_workspace *w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &par, (size_t)n, (size_t)c.n_free);
    gsl_vector *x = gsl_vector_alloc((size_t)c.n_free);
    if (!w || !x) {
        if (w) gsl_multifit_nlinear_free(w);
        if (x) gsl_vector_free(x);
        return best;
    }
    for (int k = 0; k < c.n_free; k++) {
        int i = c.free_idx[k];
        gsl_vector_set(x, (size_t)k, i == law_prefactor[law] ? log(fmax(p[i], 1e-300)) : p[i]);
    }
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    if (gsl_multifit_nlinear_init(x, &fdf, w) == GSL_SUCCESS) {
        int info;
        for (int it = 0; it < 500; it++) {
            if (gsl_multifit_nlinear_iterate(w) != GSL_SUCCESS) break;
            if (gsl_multifit_nlinear_test(1e-12, 1e-12, 0.0, &info, w) == GSL_SUCCESS) break;
        }
        double q[4];
        unpack(&c, gsl_multifit_nlinear_position(w), q);
        double r = rms_of(law, q, pts, n);
        if (isfinite(r) && r < best) best = r, memcpy(p, q, sizeof q);
    }
    gsl_set_error_handler(old);
    gsl_multifit_nlinear_free(w);
    gsl_vector_free(x);
    return best;
}

/* Power-law start: least squares of ln y = ln a + b ln x over the points with x, y > 0. */
static void loglog(const double *xv, const double *yv, int n, double *a, double *b)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int m = 0;
    for (int i = 0; i < n; i++) {
        if (!(xv[i] > 0 && yv[i] > 0)) continue;
        double lx = log(xv[i]), ly = log(yv[i]);
        sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly, m++;
    }
    if (m < 2 || m * sxx - sx * sx <= 0) {
        *a = 1.0, *b = 0.5;
        return;
    }
    *b = (m * sxy - sx * sy) / (m * sxx - sx * sx);
    *a = exp((sy - *b * sx) / m);
}

static void why_append(tn_scaling_result *r, const char *fmt, double v)
{
    size_t l = strlen(r->why);
    snprintf(r->why + l, sizeof r->why - l, fmt, l ? "; " : "", v);
    r->determined = 0;
}

/* The fit inside the law's domain? (see the header) */
static void assess(tn_scaling_law law, tn_scaling_result *r, int n, int distinct_n, int distinct_pairs, double n_max)
{
    const int n_distinct = law <= TN_LAW_42 ? distinct_n : distinct_pairs; /* of N, or of (L_T, n_CL) */
    r->determined = 1;
    r->why[0] = 0;
    if (!r->fitted) return;
    for (int k = 0; k < r->n_params; k++)
        if (!isfinite(r->p[k])) why_append(r, "%sparameter %g not finite", k + 1);
    if (!isfinite(r->rms)) why_append(r, "%sRMS %g", r->rms);
    if (n <= r->n_params) why_append(r, "%s%g points for as many parameters: an exact fit", n);
    else if (n_distinct < r->n_params)
        why_append(r, "%sonly %g distinct values of the variable: the law's shape is not constrained", n_distinct);
    const int power = law == TN_LAW_41 ? 2 : law == TN_LAW_42 ? 1 : 3, prefactor = law <= TN_LAW_42 ? 0 : 1;
    const char *power_name = law == TN_LAW_41 || law == TN_LAW_43 ? "alpha" : "beta";
    char fmt[64];
    if (!(r->p[prefactor] > 0)) {
        snprintf(fmt, sizeof fmt, "%%s%s %%g not positive", law == TN_LAW_41 || law == TN_LAW_43 ? "A" : "B");
        why_append(r, fmt, r->p[prefactor]);
    }
    if (!(r->p[power] > 0 && r->p[power] < 5)) {
        snprintf(fmt, sizeof fmt, "%%s%s %%g outside (0, 5)", power_name);
        why_append(r, fmt, r->p[power]);
    }
    if (law == TN_LAW_41) {
        if (r->p[1] < 0) why_append(r, "%sN* %g < 0", r->p[1]);
        if (r->p[1] >= n_max) why_append(r, "%sN* %g above every N", r->p[1]);
    }
    if (law >= TN_LAW_43 && (r->p[2] <= -0.995 || r->p[2] >= 1.495)) {
        snprintf(fmt, sizeof fmt, "%%s%s %%g at the scan bound (-1, 1.5)", law == TN_LAW_43 ? "gamma" : "delta");
        why_append(r, fmt, r->p[2]);
    }
}

tn_status tn_scaling_fit(const tn_scaling_point *pts, int n, tn_scaling_result out[TN_LAW_COUNT])
{
    memset(out, 0, TN_LAW_COUNT * sizeof *out);
    for (int i = 0; i < n; i++)
        if (!(pts[i].length > 0 && pts[i].density > 0) || !isfinite(pts[i].modulus) || !isfinite(pts[i].strength))
            return tn_error(TN_ERR_INPUT, "scaling fit: point %d has L_T %g nm, n_CL %g /nm (both must be > 0), E %g, S %g",
                            i + 1, pts[i].length, pts[i].density, pts[i].modulus, pts[i].strength);
    double *N = malloc((size_t)(n ? n : 1) * sizeof *N), *E = malloc((size_t)(n ? n : 1) * sizeof *E),
           *S = malloc((size_t)(n ? n : 1) * sizeof *S), *xi = malloc((size_t)(n ? n : 1) * sizeof *xi);
    if (!N || !E || !S || !xi) {
        free(N), free(E), free(S), free(xi);
        return tn_error(TN_ERR_NOMEM, "scaling fit");
    }
    double n_min = INFINITY;
    int distinct_density = 0;
    for (int i = 0; i < n; i++) {
        N[i] = pts[i].length * pts[i].density, E[i] = pts[i].modulus, S[i] = pts[i].strength;
        n_min = fmin(n_min, N[i]);
        if (pts[i].density != pts[0].density) distinct_density = 1;
    }
    for (int law = 0; law < TN_LAW_COUNT; law++) out[law].n_params = law_params[law];
    /* Eq. 4.1: starts with N* at 0, half and 0.9 of the smallest N, from the log-log slope */
    if (n >= 4) {
        double best = INFINITY, p[4] = {0, 0, 0, 0}; /* set with best */
        for (int s = 0; s < 3; s++) {
            double ns = n_min * (s == 0 ? 0.0 : s == 1 ? 0.5 : 0.9), a, b;
            for (int i = 0; i < n; i++) xi[i] = N[i] - ns;
            loglog(xi, E, n, &a, &b);
            double q[4] = {a, ns, b, 0};
            double r = lm(TN_LAW_41, pts, n, q, 0);
            if (r < best) best = r, memcpy(p, q, sizeof q);
        }
        if (isfinite(best)) out[TN_LAW_41].fitted = 1, memcpy(out[TN_LAW_41].p, p, sizeof p), out[TN_LAW_41].rms = best;
    }
    /* Eq. 4.2 */
    if (n >= 3) {
        double a, b;
        loglog(N, S, n, &a, &b);
        double p[4] = {a, b, 0, 0};
        out[TN_LAW_42].rms = lm(TN_LAW_42, pts, n, p, 0);
        out[TN_LAW_42].fitted = 1;
        memcpy(out[TN_LAW_42].p, p, sizeof p);
    }
    /* Eqs. 4.3, 4.4: scan the n_CL exponent (-1 .. 1.5 by 0.01) with offset, prefactor and power fitted,
     * then refine all four from the best point */
    for (int law = TN_LAW_43; law <= TN_LAW_44 && n >= 5 && distinct_density; law++) {
        const double *y = law == TN_LAW_43 ? E : S;
        double best = INFINITY, p[4] = {0, 1, 0, 0.5};
        for (int g = -100; g <= 150; g++) {
            double gamma = 0.01 * g, a, b;
            for (int i = 0; i < n; i++) xi[i] = N[i] / pow(pts[i].density, gamma);
            loglog(xi, y, n, &a, &b);
            for (int s = 0; s < 2; s++) {
                double q[4] = {0, a, gamma, b};
                if (s == 1) { /* offset start: the smallest value below the power law */
                    double lo = INFINITY;
                    for (int i = 0; i < n; i++) lo = fmin(lo, y[i]);
                    q[0] = lo < 0 ? 2 * lo : -0.5 * lo, q[3] = 0.5 * (b > 0 ? b : 0.5);
                }
                double r = lm((tn_scaling_law)law, pts, n, q, 1u << 2);
                if (r < best) best = r, memcpy(p, q, sizeof q);
            }
        }
        best = lm((tn_scaling_law)law, pts, n, p, 0);
        out[law].fitted = isfinite(best);
        out[law].rms = best;
        memcpy(out[law].p, p, sizeof p);
    }
    double n_max = 0;
    for (int i = 0; i < n; i++) n_max = fmax(n_max, N[i]);
    int distinct_n = 0, distinct_pairs = 0;
    for (int i = 0; i < n; i++) {
        int new_n = 1, new_pair = 1;
        for (int j = 0; j < i; j++) {
            if (N[j] == N[i]) new_n = 0;
            if (pts[j].length == pts[i].length && pts[j].density == pts[i].density) new_pair = 0;
        }
        distinct_n += new_n, distinct_pairs += new_pair;
    }
    for (int law = 0; law < TN_LAW_COUNT; law++)
        assess((tn_scaling_law)law, &out[law], n, distinct_n, distinct_pairs, n_max);
    free(N), free(E), free(S), free(xi);
    return TN_OK;
}

/* Column index of name in the header fields, -1 when absent. */
static int column(char **fields, int nf, const char *name)
{
    for (int i = 0; i < nf; i++)
        if (strcmp(fields[i], name) == 0) return i;
    return -1;
}

static int split_csv(char *line, char **fields, int max)
{
    int n = 0;
    line[strcspn(line, "\r\n")] = 0;
    for (char *p = line;; ) {
        while (*p == ' ' || *p == '\t') p++;
        if (n < max) fields[n++] = p;
        char *c = strchr(p, ',');
        char *end = c ? c : p + strlen(p);
        while (end > p && (end[-1] == ' ' || end[-1] == '\t')) end--;
        if (c) {
            *end = 0;
            p = c + 1;
        } else {
            *end = 0;
            break;
        }
    }
    return n;
}

tn_status tn_scaling_read_csv(const char *path, tn_scaling_point **pts, int *n, int *skipped)
{
    *pts = NULL, *n = 0, *skipped = 0;
    FILE *f = fopen(path, "r");
    if (!f) return tn_error(TN_ERR_IO, "%s: cannot open", path);
    char line[4096], *fields[64];
    int line_no = 0, idx[4] = {-1, -1, -1, -1};
    static const char *const names[4] = {"L_T_nm", "n_CL_per_nm", "E_GPa", "S_max_MPa"};
    tn_status st = TN_OK;
    size_t cap = 0;
    while (st == TN_OK && fgets(line, sizeof line, f)) {
        line_no++;
        if (line[0] == '#' || strspn(line, " \t\r\n") == strlen(line)) continue;
        int nf = split_csv(line, fields, 64);
        if (idx[0] < 0) { /* the header */
            for (int k = 0; k < 4 && st == TN_OK; k++)
                if ((idx[k] = column(fields, nf, names[k])) < 0)
                    st = tn_error(TN_ERR_INPUT, "%s:%d: the header has no column '%s' (needs L_T_nm, n_CL_per_nm, E_GPa, S_max_MPa)",
                                  path, line_no, names[k]);
            continue;
        }
        double v[4];
        for (int k = 0; k < 4 && st == TN_OK; k++) {
            char *end;
            if (idx[k] >= nf) {
                st = tn_error(TN_ERR_INPUT, "%s:%d: %d fields, column '%s' missing", path, line_no, nf, names[k]);
                break;
            }
            v[k] = strtod(fields[idx[k]], &end);
            if (end == fields[idx[k]] || *end || !isfinite(v[k]))
                st = tn_error(TN_ERR_INPUT, "%s:%d: %s '%s' is not a finite number", path, line_no, names[k], fields[idx[k]]);
        }
        if (st != TN_OK) break;
        if (v[0] <= 0 || v[1] < 0) {
            st = tn_error(TN_ERR_INPUT, "%s:%d: L_T %g nm and n_CL %g /nm must be positive", path, line_no, v[0], v[1]);
            break;
        }
        if (v[1] == 0) {
            (*skipped)++;
            continue;
        }
        if ((size_t)*n == cap) {
            cap = cap ? 2 * cap : 16;
            tn_scaling_point *q = realloc(*pts, cap * sizeof *q);
            if (!q) {
                st = tn_error(TN_ERR_NOMEM, "%s: %zu points", path, cap);
                break;
            }
            *pts = q;
        }
        (*pts)[(*n)++] = (tn_scaling_point){v[0], v[1], v[2], v[3]};
    }
    fclose(f);
    if (st == TN_OK && idx[0] < 0) st = tn_error(TN_ERR_INPUT, "%s: empty (no header line)", path);
    if (st != TN_OK) free(*pts), *pts = NULL, *n = 0;
    return st;
}
