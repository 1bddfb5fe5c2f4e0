/* VTK legacy PolyData (ASCII) of a sample for ParaView: every tube a polyline through its nodes (unwrapped
 * along the tube, so a tube crossing a periodic face stays whole), every intact cross-link a line between
 * the axis points of its two segments (Eq. 2.45; the CL proper spans the gap between the surfaces), in the
 * image nearest its first end. Cell data: kind (0 tube, 1 CL),
 * tube (1-based; 0 for CLs). Point data: radius [A] (R_T of the tube; CL points 1 A), tube, buckled, and
 * any extra per-node arrays (e.g. N_B and strain; CL points carry the value of their first segment's node).
 * For tubes drawn to scale in ParaView: Tube filter, Vary Radius "By Absolute Scalar", Scalars "radius". */
#ifndef TN_IO_VTK_H
#define TN_IO_VTK_H
#include "model/system.h"

/* Written atomically. A ring (closed tube) is drawn open at its first node: its closing segment would
 * cross the box in unwrapped coordinates. */
tn_status tn_vtk_write(const char *path, const tn_system *sys, int n_extra, const char *const *names,
                       const double *const *values);
#endif
