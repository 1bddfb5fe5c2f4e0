/* Native sample file, human-readable and versioned (format: docs/file-formats.md).
 *
 *   tubenet_sample 1
 *   box_lo  XLO YLO ZLO          # A
 *   box_hi  XHI YHI ZHI          # A
 *   periodic PX PY PZ            # 1 = periodic, 0 = not
 *   step N                       # optional, default 0
 *   time T                       # optional, ps, default 0
 *   tubes N_TUBES
 *   tube ID chirality N1 N2 nodes N [closed]   # closed: a ring through the periodic box
 *   x y z ix iy iz vx vy vz l0   # N lines: A, image flags, A/ps, rest length of the segment to
 *   ...                          #          the next node (A; 0 on the last node)
 *   end
 */
#ifndef TN_IO_SAMPLE_H
#define TN_IO_SAMPLE_H
#include "model/system.h"

enum { TN_SAMPLE_VERSION = 1 };

/* Reads a sample into an uninitialised *sys. Errors name file, line and value. */
tn_status tn_sample_read(const char *path, tn_system *sys);
/* Into an uninitialised *out, the system that writing `in` as a sample and reading it back gives (the
 * owned nodes with their positions, images, velocities and rest lengths; CLs; step and time; no forces,
 * buckling flags or per-node energies), built the way the reader builds it but without the file: the
 * in-memory hand-over between the stages of a recipe. */
tn_status tn_sample_copy(const tn_system *in, tn_system *out);
/* Writes owned nodes of sys atomically, with full double precision (exact round trip). */
tn_status tn_sample_write(const char *path, const tn_system *sys);

/* 1 if the file starts (after comments) with "tubenet_sample". */
int tn_sample_detect(const char *path);
#endif
