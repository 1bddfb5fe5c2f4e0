/* The percolating load-transfer network (Section 4.4): segments strained beyond |eps| > eps_th, kept
 * when connected - through the neighbouring segment of the same tube or through an intact CL to
 * another such segment - to segments crossing both clip-layer boundaries. Union-find, linear time. */
#ifndef TN_ANALYSIS_PERCOLATION_H
#define TN_ANALYSIS_PERCOLATION_H
#include "model/system.h"

/* axis: loading axis; x_left, x_right: the inner boundaries of the clip layers. *mass_fraction: mass of
 * the network over the mass of all segments (f_p). in_network (per node, may be NULL): 1 for the
 * segment starting at the node when it belongs to the network. */
tn_status tn_percolating_network(const tn_system *sys, int axis, double x_left, double x_right, double eps_th,
                                 double *mass_fraction, unsigned char *in_network);
#endif
