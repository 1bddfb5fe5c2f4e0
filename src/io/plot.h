/* PNG plots of CSV curves through gnuplot (Debian gnuplot-nox, pngcairo terminal). */
#ifndef TN_IO_PLOT_H
#define TN_IO_PLOT_H
#include "tubenet/tubenet.h"
struct tn_system;

typedef struct {
    int xcol, ycol;      /* 1-based CSV columns */
    const char *title;
    int right_axis;      /* 1: plot against the y2 axis */
    int points;          /* 1: points (data), 0: lines */
    const char *csv;     /* another CSV file for this series (NULL: the plot's) */
} tn_plot_series;

/* 1 if gnuplot can be run. */
int tn_plot_available(void);

/* Writes png from the CSV file (header row skipped); y2label may be NULL. TN_ERR_IO when gnuplot is
 * missing or fails (the CSV is the result; the plot is a view of it). */
tn_status tn_plot_csv_png(const char *png, const char *csv, const char *title, const char *xlabel, const char *ylabel,
                          const char *y2label, const tn_plot_series *series, int n_series);

/* Top (x-y, seen from +z) and side (x-z, seen from -y) renderings PREFIX_top.png, PREFIX_side.png: the
 * segment starting at node seg_node[q] drawn as a line as wide as the tube at the picture's scale, coloured
 * by value[q] on a blue-red palette over [lo, hi] (lo >= hi: the range of the values) and darkened with
 * depth, back to front; segments with a NAN value are blanked (e.g. all but the load-transfer network).
 * what: the caption ("local strain"), label: the colour-bar label. */
tn_status tn_plot_segments(const char *prefix, const struct tn_system *sys, int n, const int *seg_node,
                           const double *value, double lo, double hi, const char *label, const char *what);

/* Heat map PNG of a CSV with the cell centres in columns xcol, ycol and the value in vcol (header row
 * skipped; empty cells as nan are left white). */
tn_status tn_plot_map_png(const char *png, const char *csv, int xcol, int ycol, int vcol, const char *title,
                          const char *xlabel, const char *ylabel, const char *cblabel);
#endif
