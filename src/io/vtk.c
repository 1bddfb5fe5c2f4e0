#include "io/vtk.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include <stdlib.h>
#include <string.h>

/* The end point of a CL on the segment starting at node i (unwrapped), t along it. */
static void cl_point(const tn_system *sys, int i, double t, double out[3])
{
    double a[3], b[3];
    tn_system_unwrapped(sys, i, a);
    tn_system_unwrapped(sys, sys->next[i], b);
    double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    tn_box_min_image(&sys->box, d); /* the closing segment of a ring */
    for (int k = 0; k < 3; k++) out[k] = a[k] + t * d[k];
}

/* The intact CLs whose segments are in the sample: their end points and first nodes. */
static int cl_lines(const tn_system *sys, double (*ends)[2][3], int *first_node)
{
    int n = 0;
    for (int m = 0; m < sys->crosslinks.n; m++) {
        const tn_crosslink *cl = &sys->crosslinks.items[m];
        const int a = tn_system_local_index(sys, cl->seg1_gid), b = tn_system_local_index(sys, cl->seg2_gid);
        if (cl->broken || a < 0 || b < 0 || sys->next[a] < 0 || sys->next[b] < 0) continue;
        cl_point(sys, a, cl->t1, ends[n][0]);
        cl_point(sys, b, cl->t2, ends[n][1]);
        double d[3] = {ends[n][1][0] - ends[n][0][0], ends[n][1][1] - ends[n][0][1], ends[n][1][2] - ends[n][0][2]};
        tn_box_min_image(&sys->box, d);
        for (int k = 0; k < 3; k++) ends[n][1][k] = ends[n][0][k] + d[k];
        first_node[n++] = a;
    }
    return n;
}

tn_status tn_vtk_write(const char *path, const tn_system *sys, int n_extra, const char *const *names,
                       const double *const *values)
{
    const int n_nodes = sys->n_nodes, n_cl_max = sys->crosslinks.n;
    double (*ends)[2][3] = malloc(((size_t)n_cl_max + 1) * sizeof *ends);
    int *first_node = malloc(((size_t)n_cl_max + 1) * sizeof *first_node);
    if (!ends || !first_node) {
        free(ends);
        free(first_node);
        return tn_error(TN_ERR_NOMEM, "vtk: %d cross-links", n_cl_max);
    }
    const int n_cl = cl_lines(sys, ends, first_node), n_points = n_nodes + 2 * n_cl;
    tn_atomic_file f;
    tn_status st = tn_atomic_open(&f, path);
    if (st != TN_OK) {
        free(ends);
        free(first_node);
        return st;
    }
    FILE *out = f.file;
    fprintf(out, "# vtk DataFile Version 3.0\ntubenet %s: %d tubes, %d nodes, %d cross-links (lines: tubes, then CLs)\n",
            TUBENET_VERSION, sys->n_tubes, n_nodes, n_cl);
    fprintf(out, "ASCII\nDATASET POLYDATA\nPOINTS %d double\n", n_points);
    for (int i = 0; i < n_nodes; i++) {
        double u[3];
        tn_system_unwrapped(sys, i, u);
        fprintf(out, "%.9g %.9g %.9g\n", u[0], u[1], u[2]);
    }
    for (int m = 0; m < n_cl; m++)
        for (int e = 0; e < 2; e++) fprintf(out, "%.9g %.9g %.9g\n", ends[m][e][0], ends[m][e][1], ends[m][e][2]);
    /* tubes: nodes in order from the first (prev < 0, or for rings the node with k = 0) */
    long ints = 0;
    for (int t = 0; t < sys->n_tubes; t++) ints += 1 + sys->tubes[t].n_nodes;
    ints += 3L * n_cl;
    fprintf(out, "LINES %d %ld\n", sys->n_tubes + n_cl, ints);
    int *start = malloc(((size_t)sys->n_tubes + 1) * sizeof *start);
    if (!start) st = tn_error(TN_ERR_NOMEM, "vtk: %d tubes", sys->n_tubes);
    for (int t = 0; st == TN_OK && t < sys->n_tubes; t++) start[t] = -1;
    for (int i = 0; st == TN_OK && i < n_nodes; i++)
        if (sys->k[i] == 0) start[sys->tube[i]] = i;
    for (int t = 0; st == TN_OK && t < sys->n_tubes; t++) {
        fprintf(out, "%d", sys->tubes[t].n_nodes);
        int i = start[t];
        for (int k = 0; k < sys->tubes[t].n_nodes && i >= 0; k++, i = sys->next[i]) fprintf(out, " %d", i);
        fputc('\n', out);
    }
    for (int m = 0; st == TN_OK && m < n_cl; m++) fprintf(out, "2 %d %d\n", n_nodes + 2 * m, n_nodes + 2 * m + 1);
    if (st == TN_OK) {
        fprintf(out, "CELL_DATA %d\nSCALARS kind int 1\nLOOKUP_TABLE default\n", sys->n_tubes + n_cl);
        for (int c = 0; c < sys->n_tubes + n_cl; c++) fprintf(out, "%d\n", c >= sys->n_tubes);
        fprintf(out, "SCALARS tube int 1\nLOOKUP_TABLE default\n");
        for (int c = 0; c < sys->n_tubes + n_cl; c++) fprintf(out, "%d\n", c < sys->n_tubes ? c + 1 : 0);
        fprintf(out, "POINT_DATA %d\nSCALARS radius double 1\nLOOKUP_TABLE default\n", n_points);
        for (int i = 0; i < n_nodes; i++) fprintf(out, "%.6g\n", sys->types[sys->type[i]].radius);
        for (int p = 0; p < 2 * n_cl; p++) fprintf(out, "1\n");
        fprintf(out, "SCALARS tube int 1\nLOOKUP_TABLE default\n");
        for (int i = 0; i < n_nodes; i++) fprintf(out, "%d\n", sys->tube[i] + 1);
        for (int p = 0; p < 2 * n_cl; p++) fprintf(out, "0\n");
        fprintf(out, "SCALARS buckled int 1\nLOOKUP_TABLE default\n");
        for (int i = 0; i < n_nodes; i++) fprintf(out, "%d\n", sys->buckled[i]);
        for (int p = 0; p < 2 * n_cl; p++) fprintf(out, "0\n");
        for (int e = 0; e < n_extra; e++) {
            fprintf(out, "SCALARS %s double 1\nLOOKUP_TABLE default\n", names[e]);
            for (int i = 0; i < n_nodes; i++) fprintf(out, "%.7g\n", values[e][i]);
            for (int p = 0; p < 2 * n_cl; p++) fprintf(out, "%.7g\n", values[e][first_node[p / 2]]);
        }
    }
    free(start);
    free(ends);
    free(first_node);
    if (st != TN_OK) {
        tn_atomic_abort(&f);
        return st;
    }
    return tn_atomic_commit(&f); /* checks the writes */
}
