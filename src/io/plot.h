/* PNG plots of CSV curves through gnuplot (Debian gnuplot-nox, pngcairo terminal). */
#ifndef TN_IO_PLOT_H
#define TN_IO_PLOT_H
#include "tubenet/tubenet.h"

typedef struct {
    int xcol, ycol;      /* 1-based CSV columns */
    const char *title;
    int right_axis;      /* 1: plot against the y2 axis */
} tn_plot_series;

/* 1 if gnuplot can be run. */
int tn_plot_available(void);

/* Writes png from the CSV file (header row skipped); y2label may be NULL. TN_ERR_IO when gnuplot is
 * missing or fails (the CSV is the result; the plot is a view of it). */
tn_status tn_plot_csv_png(const char *png, const char *csv, const char *title, const char *xlabel, const char *ylabel,
                          const char *y2label, const tn_plot_series *series, int n_series);
#endif
