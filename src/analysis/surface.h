/* Film-plane maps (Sections 4.2 and 4.9): the film plane is divided into a 2-D mesh of square cells;
 * every node is assigned to a cell, and the cell's top and bottom surfaces are the highest z + R_T and
 * lowest z - R_T of its nodes. From them: the local film thickness h = top - bottom, the local Poisson
 * coefficient nu = -(h - h0) / (h0 eps) between a reference and a deformed state (cells follow the
 * material: nodes keep the cell of their reference position), and the surface relief of compressed
 * films (maximum relief height, dominant wavelengths from the power spectrum of the top surface). */
#ifndef TN_ANALYSIS_SURFACE_H
#define TN_ANALYSIS_SURFACE_H
#include <stdio.h>
#include "model/system.h"

typedef struct {
    int axis[2];            /* in-plane axes (map rows run along axis[0]) */
    int normal;             /* out-of-plane axis */
    int n[2];               /* cells along axis[0], axis[1] */
    double lo[2], cell[2];  /* origin and cell size along the in-plane axes [A] */
    int periodic[2];        /* the box is periodic along axis[d] (no detrending of the spectrum) */
    int n_nodes;            /* nodes the map was assigned for */
    int *cell_of_node;      /* (n_nodes) cell index ix + n[0] * iy, -1 outside the mapped region */
    double *top, *bottom;   /* (n[0] n[1]) highest z + R, lowest z - R (NAN where empty) [A] */
    int *count;             /* (n[0] n[1]) nodes in the cell */
} tn_surface_map;

/* Assigns every node of sys to a cell of the region lo..hi (in-plane axes; periodic axes use the box)
 * with cells of about `cell` A (the region divided evenly), normal = the out-of-plane axis, then fills
 * top/bottom from sys (tn_surface_map_fill). Nodes outside the region get cell -1. */
tn_status tn_surface_map_assign(const tn_system *sys, int normal, const double lo[2], const double hi[2], double cell,
                                tn_surface_map *m);

/* Refills top/bottom/count from the current positions of sys, keeping the cell of every node (the
 * Lagrangian map of a deformed state). sys must have the same nodes in the same order. */
tn_status tn_surface_map_fill(const tn_system *sys, tn_surface_map *m);
void tn_surface_map_free(tn_surface_map *m);

/* Cell thickness top - bottom [A]; NAN where the cell has fewer than min_count nodes. */
double tn_surface_thickness(const tn_surface_map *m, int cell, int min_count);

/* Local Poisson coefficient per cell, nu = -(h - h0) / (h0 eps), for cells with at least min_count
 * nodes in both maps (NAN elsewhere); *mean: the average over those cells, *used: their number. */
tn_status tn_poisson_map(const tn_surface_map *ref, const tn_surface_map *cur, double strain, int min_count, double *nu,
                         double *mean, int *used);

typedef struct {
    double height;          /* maximum relief height h: highest minus lowest top surface [A] */
    double mean_top;        /* mean top surface [A] */
    double rms;             /* RMS of the top surface about its mean [A] */
    double wavelength[2];   /* dominant wavelength along axis[0], axis[1] [A] (0: no dominant mode) */
    double one_d_fraction;  /* variance of the top surface averaged along axis[1] over the total
                             * variance: 1 for a 1-D wavy pattern with crests along axis[1], ~0 for
                             * an uncorrelated 2-D landscape */
    int cells;              /* cells used */
} tn_relief;

/* Surface relief of the top surface (cells with at least min_count nodes; empty cells take the mean
 * of their row for the spectrum). Dominant wavelength: the peak of the mean power spectrum (GSL real
 * FFT) of the rows (axis[0]) or columns (axis[1]), linearly detrended along non-periodic axes, refined by a parabola through the peak. */
tn_status tn_surface_relief(const tn_surface_map *m, int min_count, tn_relief *r);

/* The thickness map of a film (z not periodic): cells of about `cell` A in x-y over the box along
 * periodic axes and the node extent otherwise; the mean and spread of the thickness of the cells with at
 * least min_count nodes. *have = 0 (and m untouched) for a sample that is not a film or has no nodes. */
typedef struct {
    int have, cells;
    double mean, std;     /* [A] */
} tn_film_thickness;
tn_status tn_film_thickness_map(const tn_system *sys, double cell, int min_count, tn_surface_map *m, tn_film_thickness *t);
/* The map as CSV: x_nm,y_nm,thickness_nm,top_nm,bottom_nm,nodes. */
void tn_surface_thickness_csv(FILE *out, const tn_surface_map *m, int min_count);
#endif
