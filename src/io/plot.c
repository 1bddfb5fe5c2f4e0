#include "io/plot.h"
#include "core/error.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int tn_plot_available(void)
{
    return system("command -v gnuplot > /dev/null 2>&1") == 0;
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
    fprintf(gp, "set terminal pngcairo size 900,600 font \",11\"\nset output \"%s\"\nset datafile separator \",\"\n", png);
    fprintf(gp, "set title \"%s\"\nset xlabel \"%s\"\nset ylabel \"%s\"\nset grid\nset key top right\n", title, xlabel,
            ylabel);
    if (y2label) fprintf(gp, "set y2label \"%s\"\nset y2tics\nset ytics nomirror\n", y2label);
    fprintf(gp, "plot ");
    for (int i = 0; i < n_series; i++)
        fprintf(gp, "%s\"%s\" using %d:%d every ::1 with lines lw 2 axes x1y%d title \"%s\"", i ? ", " : "", csv,
                series[i].xcol, series[i].ycol, series[i].right_axis ? 2 : 1, plain(series[i].title) ? series[i].title : "");
    fprintf(gp, "\n");
    int rc = pclose(gp);
    if (rc != 0) return tn_error(TN_ERR_IO, "%s: gnuplot failed (status %d)", png, rc);
    return TN_OK;
}
