/* Periodic replication of a sample (as LAMMPS's `replicate`): copies of it side by side along its periodic
 * axes, in a box that many times longer, e.g. a self-assembled film tiled to the lateral size of the
 * dissertation's samples. The copies are exact images (positions, velocities, rest lengths, buckling
 * flags and cross-links, broken ones included), so the tiled sample repeats the original's structure. */
#ifndef TN_SAMPLE_REPLICATE_H
#define TN_SAMPLE_REPLICATE_H
#include "model/system.h"

/* out: reps[a] copies of in along axis a (reps[a] >= 1, and > 1 only along periodic axes), copy (ix, iy, iz)
 * shifted by (ix L_x, iy L_y, iz L_z); tubes and nodes copy after copy in x-fastest order, so node i of
 * copy c has index c n + i and CL segment ids move the same way. Rings (tubes closed through the box)
 * are refused: a copy would have to be one longer ring. in must be a whole sample (no ghosts). */
tn_status tn_sample_replicate(const tn_system *in, const int reps[3], tn_system *out);
#endif
