#include "analysis/surface.h"
#include "core/error.h"
#include <gsl/gsl_errno.h>
#include <gsl/gsl_fft_real.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

void tn_surface_map_free(tn_surface_map *m)
{
    free(m->cell_of_node), free(m->top), free(m->bottom), free(m->count);
    memset(m, 0, sizeof *m);
}

static double node_radius(const tn_system *sys, int i) { return sys->types[sys->type[i]].radius; }

tn_status tn_surface_map_assign(const tn_system *sys, int normal, const double lo[2], const double hi[2], double cell,
                                tn_surface_map *m)
{
    memset(m, 0, sizeof *m);
    if (normal < 0 || normal > 2) return tn_error(TN_ERR_INPUT, "surface map: normal axis %d", normal);
    if (!(cell > 0)) return tn_error(TN_ERR_INPUT, "surface map: cell size %g A must be positive", cell);
    m->normal = normal;
    m->axis[0] = normal == 0 ? 1 : 0;
    m->axis[1] = normal == 2 ? 1 : 2;
    for (int d = 0; d < 2; d++) {
        double span = hi[d] - lo[d];
        if (!(span > 0)) return tn_error(TN_ERR_INPUT, "surface map: empty region along %c", 'x' + m->axis[d]);
        m->n[d] = (int)fmax(1.0, round(span / cell));
        m->lo[d] = lo[d], m->cell[d] = span / m->n[d];
        m->periodic[d] = sys->box.periodic[m->axis[d]];
    }
    const size_t cells = (size_t)m->n[0] * (size_t)m->n[1];
    m->n_nodes = sys->n_nodes;
    m->cell_of_node = malloc((size_t)(sys->n_nodes ? sys->n_nodes : 1) * sizeof *m->cell_of_node);
    m->top = malloc(cells * sizeof *m->top), m->bottom = malloc(cells * sizeof *m->bottom);
    m->count = malloc(cells * sizeof *m->count);
    if (!m->cell_of_node || !m->top || !m->bottom || !m->count) {
        tn_surface_map_free(m);
        return tn_error(TN_ERR_NOMEM, "surface map of %zu cells", cells);
    }
    for (int i = 0; i < sys->n_nodes; i++) {
        int idx[2], inside = 1;
        for (int d = 0; d < 2; d++) {
            const int a = m->axis[d];
            double x = sys->pos[i][a];
            if (sys->box.periodic[a]) { /* fold into the region's periodic window */
                double L = sys->box.length[a];
                x = m->lo[d] + fmod(fmod(x - m->lo[d], L) + L, L);
            }
            double u = floor((x - m->lo[d]) / m->cell[d]);
            if (u < 0 || u >= m->n[d]) inside = 0;
            idx[d] = (int)u;
        }
        m->cell_of_node[i] = inside ? idx[0] + m->n[0] * idx[1] : -1;
    }
    return tn_surface_map_fill(sys, m);
}

tn_status tn_surface_map_fill(const tn_system *sys, tn_surface_map *m)
{
    if (sys->n_nodes != m->n_nodes)
        return tn_error(TN_ERR_INPUT, "surface map: assigned for %d nodes, the sample has %d", m->n_nodes, sys->n_nodes);
    const int cells = m->n[0] * m->n[1], z = m->normal;
    for (int c = 0; c < cells; c++) m->top[c] = -INFINITY, m->bottom[c] = INFINITY, m->count[c] = 0;
    for (int i = 0; i < sys->n_nodes; i++) {
        int c = m->cell_of_node[i];
        if (c < 0) continue;
        double r = node_radius(sys, i), h = sys->pos[i][z] + (sys->box.periodic[z] ? sys->image[i][z] * sys->box.length[z] : 0);
        m->top[c] = fmax(m->top[c], h + r), m->bottom[c] = fmin(m->bottom[c], h - r);
        m->count[c]++;
    }
    for (int c = 0; c < cells; c++)
        if (!m->count[c]) m->top[c] = m->bottom[c] = NAN;
    return TN_OK;
}

double tn_surface_thickness(const tn_surface_map *m, int cell, int min_count)
{
    return m->count[cell] >= (min_count > 1 ? min_count : 1) ? m->top[cell] - m->bottom[cell] : NAN;
}

tn_status tn_poisson_map(const tn_surface_map *ref, const tn_surface_map *cur, double strain, int min_count, double *nu,
                         double *mean, int *used)
{
    if (ref->n[0] != cur->n[0] || ref->n[1] != cur->n[1])
        return tn_error(TN_ERR_INPUT, "Poisson map: the two maps have different meshes");
    const int cells = ref->n[0] * ref->n[1];
    double sum = 0;
    int k = 0;
    for (int c = 0; c < cells; c++) {
        double h0 = tn_surface_thickness(ref, c, min_count), h = tn_surface_thickness(cur, c, min_count);
        nu[c] = NAN;
        if (!isfinite(h0) || !isfinite(h) || !(h0 > 0) || strain == 0) continue;
        nu[c] = -(h - h0) / (h0 * strain);
        sum += nu[c], k++;
    }
    *mean = k ? sum / k : NAN;
    if (used) *used = k;
    return TN_OK;
}

/* Mean power spectrum of `lines` sequences of length n (element j of line l at v[l * ls + j * js]),
 * each detrended by a least-squares line (a non-periodic direction: detrend = 1) or its mean; returns
 * the dominant wavelength in units of the spacing (0 when there is no mode). */
static tn_status dominant_wavelength(const double *v, int n, int lines, int js, int ls, int detrend, double *wavelength)
{
    *wavelength = 0;
    if (n < 4) return TN_OK;
    double *line = malloc((size_t)n * sizeof *line), *power = calloc((size_t)n / 2 + 1, sizeof *power);
    gsl_fft_real_wavetable *wt = gsl_fft_real_wavetable_alloc((size_t)n);
    gsl_fft_real_workspace *ws = gsl_fft_real_workspace_alloc((size_t)n);
    tn_status st = TN_OK;
    if (!line || !power || !wt || !ws) st = tn_error(TN_ERR_NOMEM, "relief spectrum");
    for (int l = 0; st == TN_OK && l < lines; l++) {
        double sx = 0, sy = 0, sxx = 0, sxy = 0;
        for (int j = 0; j < n; j++) {
            line[j] = v[(size_t)l * ls + (size_t)j * js];
            sx += j, sy += line[j], sxx += (double)j * j, sxy += j * line[j];
        }
        double slope = detrend ? (n * sxy - sx * sy) / (n * sxx - sx * sx) : 0.0, icpt = (sy - slope * sx) / n;
        for (int j = 0; j < n; j++) line[j] -= icpt + slope * j;
        if (gsl_fft_real_transform(line, 1, (size_t)n, wt, ws) != GSL_SUCCESS) {
            st = tn_error(TN_ERR_NUMERIC, "relief spectrum: FFT of %d points failed", n);
            break;
        }
        for (int k = 1; k <= n / 2; k++) {
            double re = line[2 * k - 1], im = (2 * k < n) ? line[2 * k] : 0.0;
            if (2 * k == n) re = line[n - 1], im = 0.0;
            power[k] += re * re + im * im;
        }
    }
    if (st == TN_OK) {
        int best = 1;
        for (int k = 2; k <= n / 2; k++)
            if (power[k] > power[best]) best = k;
        if (power[best] > 0) {
            double kk = best;
            if (best > 1 && best < n / 2) { /* parabola through the peak and its neighbours */
                double a = power[best - 1], b = power[best], c = power[best + 1], den = a - 2 * b + c;
                if (den < 0) kk += 0.5 * (a - c) / den;
            }
            *wavelength = n / kk;
        }
    }
    free(line), free(power);
    if (wt) gsl_fft_real_wavetable_free(wt);
    if (ws) gsl_fft_real_workspace_free(ws);
    return st;
}

tn_status tn_surface_relief(const tn_surface_map *m, int min_count, tn_relief *r)
{
    memset(r, 0, sizeof *r);
    const int nx = m->n[0], ny = m->n[1], cells = nx * ny;
    double *top = malloc((size_t)cells * sizeof *top), *col = calloc((size_t)nx, sizeof *col);
    if (!top || !col) {
        free(top), free(col);
        return tn_error(TN_ERR_NOMEM, "relief");
    }
    double lo = INFINITY, hi = -INFINITY, sum = 0;
    int used = 0;
    for (int c = 0; c < cells; c++) {
        top[c] = m->count[c] >= (min_count > 1 ? min_count : 1) ? m->top[c] : NAN;
        if (!isfinite(top[c])) continue;
        lo = fmin(lo, top[c]), hi = fmax(hi, top[c]), sum += top[c], used++;
    }
    if (!used) {
        free(top), free(col);
        return tn_error(TN_ERR_INPUT, "relief: no cell has %d nodes", min_count);
    }
    const double mean = sum / used;
    r->cells = used, r->height = hi - lo, r->mean_top = mean;
    double var = 0;
    for (int c = 0; c < cells; c++)
        if (isfinite(top[c])) var += (top[c] - mean) * (top[c] - mean);
    r->rms = sqrt(var / used);
    /* empty cells: the mean of their row (along axis[0]), or the global mean */
    for (int iy = 0; iy < ny; iy++) {
        double s = 0;
        int k = 0;
        for (int ix = 0; ix < nx; ix++)
            if (isfinite(top[ix + nx * iy])) s += top[ix + nx * iy], k++;
        for (int ix = 0; ix < nx; ix++)
            if (!isfinite(top[ix + nx * iy])) top[ix + nx * iy] = k ? s / k : mean;
    }
    /* the 1-D part: the profile averaged along axis[1] */
    double var_all = 0, var_1d = 0;
    for (int ix = 0; ix < nx; ix++) {
        for (int iy = 0; iy < ny; iy++) col[ix] += top[ix + nx * iy] / ny;
    }
    double fm = 0;
    for (int c = 0; c < cells; c++) fm += top[c] / cells;
    for (int c = 0; c < cells; c++) var_all += (top[c] - fm) * (top[c] - fm) / cells;
    for (int ix = 0; ix < nx; ix++) var_1d += (col[ix] - fm) * (col[ix] - fm) / nx;
    r->one_d_fraction = var_all > 0 ? var_1d / var_all : 0.0;
    double w0, w1;
    tn_status st = dominant_wavelength(top, nx, ny, 1, nx, !m->periodic[0], &w0);
    if (st == TN_OK) st = dominant_wavelength(top, ny, nx, nx, 1, !m->periodic[1], &w1);
    if (st == TN_OK) r->wavelength[0] = w0 * m->cell[0], r->wavelength[1] = w1 * m->cell[1];
    free(top), free(col);
    return st;
}

tn_status tn_film_thickness_map(const tn_system *sys, double cell, int min_count, tn_surface_map *m, tn_film_thickness *t)
{
    memset(t, 0, sizeof *t);
    if (sys->box.periodic[2] || sys->n_nodes == 0 || !(cell > 0)) return TN_OK;
    double lo[2], hi[2];
    for (int a = 0; a < 2; a++) {
        if (sys->box.periodic[a]) {
            lo[a] = sys->box.lo[a], hi[a] = sys->box.hi[a];
            continue;
        }
        lo[a] = INFINITY, hi[a] = -INFINITY;
        for (int i = 0; i < sys->n_nodes; i++) lo[a] = fmin(lo[a], sys->pos[i][a]), hi[a] = fmax(hi[a], sys->pos[i][a] + 1e-9);
    }
    TN_TRY(tn_surface_map_assign(sys, 2, lo, hi, cell, m));
    const int cells = m->n[0] * m->n[1];
    double s = 0, s2 = 0;
    for (int c = 0; c < cells; c++) {
        double h = tn_surface_thickness(m, c, min_count);
        if (!isfinite(h)) continue;
        s += h, s2 += h * h, t->cells++;
    }
    t->have = 1;
    if (t->cells > 0) t->mean = s / t->cells, t->std = sqrt(fmax(0.0, s2 / t->cells - t->mean * t->mean));
    return TN_OK;
}

void tn_surface_thickness_csv(FILE *f, const tn_surface_map *m, int min_count)
{
    fprintf(f, "x_nm,y_nm,thickness_nm,top_nm,bottom_nm,nodes\n");
    for (int iy = 0; iy < m->n[1]; iy++)
        for (int ix = 0; ix < m->n[0]; ix++) {
            int c = ix + m->n[0] * iy;
            double h = tn_surface_thickness(m, c, min_count);
            fprintf(f, "%.6g,%.6g,%.6g,%.6g,%.6g,%d\n", (m->lo[0] + (ix + 0.5) * m->cell[0]) / 10,
                    (m->lo[1] + (iy + 0.5) * m->cell[1]) / 10, h / 10, isfinite(h) ? m->top[c] / 10 : NAN,
                    isfinite(h) ? m->bottom[c] / 10 : NAN, m->count[c]);
        }
}
