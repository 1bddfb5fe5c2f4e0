#include "io/plot.h"
#include "core/error.h"
#include "model/system.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int tn_plot_available(void)
{
    return system("command -v gnuplot > /dev/null 2>&1") == 0;
}

/* gnuplot's exit status and the PNG itself: gnuplot exits 0 when the disk fills up under it, leaving a
 * truncated picture; a PNG that does not end with its IEND chunk is removed and reported. */
static tn_status finish_png(const char *png, int rc)
{
    if (rc != 0) return tn_error(TN_ERR_IO, "%s: gnuplot failed (status %d)", png, rc);
    static const unsigned char iend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
    unsigned char tail[12];
    FILE *f = fopen(png, "rb");
    int ok = f && fseek(f, -12, SEEK_END) == 0 && fread(tail, 1, 12, f) == 12 && memcmp(tail, iend, 12) == 0;
    if (f) fclose(f);
    if (!ok) {
        remove(png);
        return tn_error(TN_ERR_IO, "%s: the picture is incomplete (disk full?): removed", png);
    }
    return TN_OK;
}

/* gnuplot string literal: no quotes or backslashes inside (paths and titles are ours or the user's). */
static int plain(const char *s)
{
    return s && !strpbrk(s, "\"\\\n");
}

tn_status tn_plot_csv_png(const char *png, const char *csv, const char *title, const char *xlabel, const char *ylabel,
                          const char *y2label, const tn_plot_series *series, int n_series)
{
    if (!plain(png) || !plain(csv) || !plain(title) || !plain(xlabel) || !plain(ylabel) || (y2label && !plain(y2label)))
        return tn_error(TN_ERR_INPUT, "plot %s: names must not contain quotes or backslashes", png ? png : "(null)");
    if (!tn_plot_available()) return tn_error(TN_ERR_IO, "%s: gnuplot is not installed (apt-get install gnuplot-nox)", png);
    FILE *gp = popen("gnuplot 1>&2", "w"); /* its messages to stderr: stdout may carry --json */
    if (!gp) return tn_error(TN_ERR_IO, "%s: cannot start gnuplot", png);
    fprintf(gp, "set terminal pngcairo noenhanced size 900,600 font \",11\"\nset output \"%s\"\nset datafile separator \",\"\n", png);
    fprintf(gp, "set title \"%s\"\nset xlabel \"%s\"\nset ylabel \"%s\"\nset grid\nset key top right\n", title, xlabel,
            ylabel);
    if (y2label) fprintf(gp, "set y2label \"%s\"\nset y2tics\nset ytics nomirror\n", y2label);
    fprintf(gp, "plot ");
    for (int i = 0; i < n_series; i++)
        fprintf(gp, "%s\"%s\" using %d:%d every ::1 with %s axes x1y%d title \"%s\"", i ? ", " : "",
                series[i].csv && plain(series[i].csv) ? series[i].csv : csv, series[i].xcol, series[i].ycol,
                series[i].points ? "points pt 7 ps 1.5" : "lines lw 2", series[i].right_axis ? 2 : 1,
                plain(series[i].title) ? series[i].title : "");
    fprintf(gp, "\n");
    return finish_png(png, pclose(gp));
}

/* The palette of the renderings (blue, cyan, green, yellow, red over f in [0, 1]) as 0xRRGGBB, darkened by
 * shade in [0, 1] (1: full colour). */
static long palette_rgb(double f, double shade)
{
    static const double stops[5][3] = {{0, 0, 1}, {0, 1, 1}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}};
    f = f < 0 ? 0 : (f > 1 ? 1 : f);
    const double x = 4.0 * f;
    const int k = x >= 4.0 ? 3 : (int)x;
    const double u = x - k;
    long rgb = 0;
    for (int c = 0; c < 3; c++) {
        const double v = shade * ((1 - u) * stops[k][c] + u * stops[k + 1][c]);
        rgb = rgb << 8 | (long)(255.0 * (v < 0 ? 0 : (v > 1 ? 1 : v)) + 0.5);
    }
    return rgb;
}

typedef struct {
    double depth;
    int q;
} depth_item;

static int compare_depth(const void *a, const void *b)
{
    const depth_item *x = a, *y = b;
    return (x->depth > y->depth) - (x->depth < y->depth);
}

tn_status tn_plot_segments(const char *prefix, const tn_system *sys, int n, const int *seg_node, const double *value,
                           double lo, double hi, const char *label, const char *what)
{
    char seg[1024], png[1024];
    snprintf(seg, sizeof seg, "%s_segments.dat", prefix);
    if (!plain(seg) || !plain(label) || !plain(what)) return tn_error(TN_ERR_INPUT, "%s: names must not contain quotes", seg);
    if (!tn_plot_available()) return tn_error(TN_ERR_IO, "gnuplot is not installed: no rendering");
    double vmin = INFINITY, vmax = -INFINITY;
    int shown = 0;
    for (int q = 0; q < n; q++)
        if (isfinite(value[q])) vmin = fmin(vmin, value[q]), vmax = fmax(vmax, value[q]), shown++;
    if (!(lo < hi)) lo = shown ? vmin : 0, hi = shown ? vmax : 1;
    if (!(lo < hi)) hi = lo + 1;
    depth_item *order = malloc(((size_t)n + 1) * sizeof *order);
    if (!order) return tn_error(TN_ERR_NOMEM, "rendering of %d segments", n);
    /* Each view drawn back to front (painter's order) with lines as wide as the tubes (at the picture's scale)
     * and darkened with depth, so that bundles read as bundles: top view x-y seen from +z, side view x-z seen
     * from -y. */
    const char *views[2][4] = {{"_top.png", "x (nm)", "y (nm)", "top"}, {"_side.png", "x (nm)", "z (nm)", "side"}};
    const int axis2[2] = {1, 2}, depth_axis[2] = {2, 1};
    const double depth_sign[2] = {1.0, -1.0};
    tn_status st = TN_OK;
    for (int v = 0; v < 2 && st == TN_OK; v++) {
        const int ay = axis2[v], az = depth_axis[v];
        double dlo = sys->box.lo[az], dhi = sys->box.hi[az];
        int m = 0;
        for (int q = 0; q < n; q++) {
            if (!isfinite(value[q])) continue;
            const double d = depth_sign[v] * sys->pos[seg_node[q]][az];
            order[m++] = (depth_item){d, q};
        }
        qsort(order, (size_t)m, sizeof *order, compare_depth);
        if (depth_sign[v] < 0) {
            const double t = dlo;
            dlo = -dhi, dhi = -t;
        }
        FILE *f = fopen(seg, "w");
        if (!f) {
            st = tn_error(TN_ERR_IO, "%s: cannot open for writing", seg);
            break;
        }
        for (int k = 0; k < m; k++) {
            const int q = order[k].q, i = seg_node[q];
            double d[3];
            for (int a = 0; a < 3; a++) d[a] = sys->pos[sys->next[i]][a] - sys->pos[i][a];
            tn_box_min_image(&sys->box, d);
            const double depth = dhi > dlo ? (order[k].depth - dlo) / (dhi - dlo) : 1.0;
            const long rgb = palette_rgb((value[q] - lo) / (hi - lo), 0.35 + 0.65 * (depth < 0 ? 0 : (depth > 1 ? 1 : depth)));
            fprintf(f, "%.6g %.6g %.6g %.6g %.6g %ld\n", sys->pos[i][0] / 10, sys->pos[i][ay] / 10, d[0] / 10, d[ay] / 10,
                    value[q], rgb);
        }
        if (!m) /* an empty picture (nothing to show) still gets the box as axes */
            fprintf(f, "%.6g %.6g 0 0 0 0\n%.6g %.6g 0 0 0 0\n", sys->box.lo[0] / 10, sys->box.lo[ay] / 10,
                    sys->box.hi[0] / 10, sys->box.hi[ay] / 10);
        if (fclose(f) != 0) {
            st = tn_error(TN_ERR_IO, "%s: write failed", seg);
            break;
        }
        /* the tube diameter in pixels: the plot area is about 800 px across the longer box edge */
        const double ex = sys->box.length[0], ey = sys->box.length[ay];
        const double px_per_A = 800.0 / (ex > ey ? ex : ey);
        double lw = 2.0 * sys->types[n > 0 ? sys->type[seg_node[0]] : 0].radius * px_per_A;
        if (sys->n_types == 0 || !(lw >= 1.0)) lw = 1.0;
        snprintf(png, sizeof png, "%s%s", prefix, views[v][0]);
        FILE *gp = popen("gnuplot 1>&2", "w");
        if (!gp) {
            st = tn_error(TN_ERR_IO, "cannot start gnuplot");
            break;
        }
        fprintf(gp, "set terminal pngcairo noenhanced rounded size 1000,1000 font \",11\"\nset output \"%s\"\nset size ratio -1\n", png);
        fprintf(gp, "set xlabel \"%s\"\nset ylabel \"%s\"\nset cblabel \"%s\"\nset cbrange [%.6g:%.6g]\n", views[v][1],
                views[v][2], label, lo, hi);
        fprintf(gp, "set xrange [%.6g:%.6g]\nset yrange [%.6g:%.6g]\n", sys->box.lo[0] / 10, sys->box.hi[0] / 10,
                sys->box.lo[ay] / 10, sys->box.hi[ay] / 10);
        fprintf(gp, "set palette defined (0 'blue', 1 'cyan', 2 'green', 3 'yellow', 4 'red')\nunset key\n");
        fprintf(gp, "set title \"%s view, segments coloured by %s (tube diameter to scale, darker = farther)\"\n",
                views[v][3], what);
        /* the segments in rgb colours, then a zero-length copy in palette colours for the colour bar */
        fprintf(gp, "plot \"%s\" using 1:2:3:4:6 with vectors nohead lw %.3g lc rgb variable, \\\n"
                    "     \"%s\" using 1:2:(0):(0):5 with vectors nohead lw 0 lc palette\n",
                seg, lw, seg);
        st = finish_png(png, pclose(gp));
    }
    remove(seg);
    free(order);
    return st;
}

tn_status tn_plot_map_png(const char *png, const char *csv, int xcol, int ycol, int vcol, const char *title,
                          const char *xlabel, const char *ylabel, const char *cblabel)
{
    if (!plain(png) || !plain(csv) || !plain(title) || !plain(xlabel) || !plain(ylabel) || !plain(cblabel))
        return tn_error(TN_ERR_INPUT, "plot %s: names must not contain quotes or backslashes", png ? png : "(null)");
    if (!tn_plot_available()) return tn_error(TN_ERR_IO, "%s: gnuplot is not installed (apt-get install gnuplot-nox)", png);
    FILE *gp = popen("gnuplot 1>&2", "w");
    if (!gp) return tn_error(TN_ERR_IO, "%s: cannot start gnuplot", png);
    fprintf(gp, "set terminal pngcairo noenhanced size 1000,800 font \",11\"\nset output \"%s\"\nset datafile separator \",\"\n", png);
    fprintf(gp, "set size ratio -1\nset title \"%s\"\nset xlabel \"%s\"\n", title, xlabel);
    fprintf(gp, "set ylabel \"%s\"\nset cblabel \"%s\"\nunset key\n", ylabel, cblabel);
    fprintf(gp, "set palette defined (0 'blue', 1 'cyan', 2 'green', 3 'yellow', 4 'red')\n");
    fprintf(gp, "plot \"%s\" using %d:%d:%d skip 1 with image\n", csv, xcol, ycol, vcol);
    return finish_png(png, pclose(gp));
}
