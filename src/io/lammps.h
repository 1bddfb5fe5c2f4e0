/* LAMMPS interoperability: text dump (OVITO/ParaView readable), data files in the layout of
 * LAMMPS MESOCNT (atom_style full, one molecule per tube, consecutive atom ids along a tube,
 * bonds = segments, angles = node triplets, atom type 1 = tube end, 2 = inner node). */
#ifndef TN_IO_LAMMPS_H
#define TN_IO_LAMMPS_H
#include "model/system.h"
#include <stdio.h>

/* Appends one frame: id mol type x y z ix iy iz vx vy vz fx fy fz pe buckled
 * (pe = per-node potential energy; pass node energies valid for this frame). */
tn_status tn_lammps_dump_frame(FILE *out, const tn_system *sys);
/* Same with extra per-node columns (names[e], values[e][node]), e.g. N_B and strain for OVITO. */
tn_status tn_lammps_dump_frame_ex(FILE *out, const tn_system *sys, int n_extra, const char *const *names,
                                  const double *const *values);

/* Writes a LAMMPS data file (atom_style full) atomically. */
tn_status tn_lammps_data_write(const char *path, const tn_system *sys);

typedef struct {
    int n1, n2;              /* chirality of every tube */
    double segment_length0;  /* > 0: rest length of every segment [A]; <= 0: from the file's geometry */
    int periodic[3];         /* data files do not carry boundary conditions */
    int use_file_masses;     /* 1: node masses from the Masses section; 0: from chirality (half-segment rule) */
} tn_lammps_read_options;

/* Reads a data file into an uninitialised *sys. Atoms of a molecule form one tube ordered by
 * atom id; its bonds must join every pair of consecutive ids (one chain per molecule), and may join its
 * first and last atom: a closed tube (ring through the periodic box, as tn_lammps_data_write writes one).
 * Unknown sections, incomplete Velocities and counts that cannot fit in the file are errors. */
tn_status tn_lammps_data_read(const char *path, const tn_lammps_read_options *options, tn_system *sys);
#endif
