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

tn_status tn_plot_segments(const char *prefix, const tn_system *sys, int n, const int *seg_node, const double *value,
                           double lo, double hi, const char *label, const char *what)
{
    char seg[1024], png[1024];
    snprintf(seg, sizeof seg, "%s_segments.dat", prefix);
    if (!plain(seg) || !plain(label) || !plain(what)) return tn_error(TN_ERR_INPUT, "%s: names must not contain quotes", seg);
    if (!tn_plot_available()) return tn_error(TN_ERR_IO, "gnuplot is not installed: no rendering");
    FILE *f = fopen(seg, "w");
    if (!f) return tn_error(TN_ERR_IO, "%s: cannot open for writing", seg);
    double vmin = INFINITY, vmax = -INFINITY;
    int shown = 0;
    for (int q = 0; q < n; q++) {
        if (!isfinite(value[q])) continue;
        int i = seg_node[q];
        double v[3];
        for (int a = 0; a < 3; a++) v[a] = sys->pos[sys->next[i]][a] - sys->pos[i][a];
        tn_box_min_image(&sys->box, v);
        fprintf(f, "%.6g %.6g %.6g %.6g %.6g %.6g %.6g\n", sys->pos[i][0] / 10, sys->pos[i][1] / 10, sys->pos[i][2] / 10,
                v[0] / 10, v[1] / 10, v[2] / 10, value[q]);
        vmin = fmin(vmin, value[q]), vmax = fmax(vmax, value[q]), shown++;
    }
    if (!shown) /* an empty picture (nothing to show) still gets the box as axes */
        fprintf(f, "%.6g %.6g %.6g 0 0 0 0\n%.6g %.6g %.6g 0 0 0 0\n", sys->box.lo[0] / 10, sys->box.lo[1] / 10,
                sys->box.lo[2] / 10, sys->box.hi[0] / 10, sys->box.hi[1] / 10, sys->box.hi[2] / 10);
    if (fclose(f) != 0) {
        remove(seg);
        return tn_error(TN_ERR_IO, "%s: write failed", seg);
    }
    if (!(lo < hi)) lo = shown ? vmin : 0, hi = shown ? vmax : 1;
    if (!(lo < hi)) hi = lo + 1;
    const char *views[2][4] = {{"_top.png", "1:2:4:5", "x (nm)", "y (nm)"}, {"_side.png", "1:3:4:6", "x (nm)", "z (nm)"}};
    tn_status st = TN_OK;
    for (int v = 0; v < 2 && st == TN_OK; v++) {
        snprintf(png, sizeof png, "%s%s", prefix, views[v][0]);
        FILE *gp = popen("gnuplot 1>&2", "w");
        if (!gp) {
            st = tn_error(TN_ERR_IO, "cannot start gnuplot");
            break;
        }
        fprintf(gp, "set terminal pngcairo noenhanced size 1000,1000 font \",11\"\nset output \"%s\"\nset size ratio -1\n", png);
        fprintf(gp, "set xlabel \"%s\"\nset ylabel \"%s\"\nset cblabel \"%s\"\nset cbrange [%.6g:%.6g]\n", views[v][2],
                views[v][3], label, lo, hi);
        fprintf(gp, "set palette defined (0 'blue', 1 'cyan', 2 'green', 3 'yellow', 4 'red')\nunset key\n");
        fprintf(gp, "set title \"%s, segments coloured by %s\"\n", v ? "side view" : "top view", what);
        fprintf(gp, "plot \"%s\" using %s:7 with vectors nohead lw 1 lc palette\n", seg, views[v][1]);
        st = finish_png(png, pclose(gp));
    }
    remove(seg);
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
