/* Pistons (Section 3.2): two planes normal to an axis that push tube nodes back with a short-range
 * harmonic repulsion. A node i of radius R_T and length share l_i (half its adjacent rest lengths) at
 * distance d from a wall feels U = K l_i (R_T + d_w - d)^2 / 2 while d < R_T + d_w (C1: the force
 * vanishes continuously at the range). Removable: a run without the term has no pistons. */
#ifndef TN_FF_WALL_H
#define TN_FF_WALL_H
#include "ff/forcefield.h"

typedef struct {
    int axis;          /* 0, 1, 2 */
    double lo, hi;     /* wall positions [A]: nodes are kept in (lo, hi) */
    double stiffness;  /* K [eV/A^3] (per unit tube length) */
    double range;      /* d_w: surface distance where the repulsion starts [A] */
} tn_wall_params;

tn_wall_params tn_wall_default_params(int axis, double lo, double hi);
tn_status tn_wall_create(const tn_wall_params *p, tn_term **term);
#endif
