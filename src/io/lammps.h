/* LAMMPS interoperability: text dump (OVITO/ParaView readable), data files in the layout of
 * LAMMPS MESOCNT (atom_style full, one molecule per tube, consecutive atom ids along a tube,
 * bonds = segments, angles = node triplets, atom type 1 = tube end, 2 = inner node). */
#ifndef TN_IO_LAMMPS_H
#define TN_IO_LAMMPS_H
#include "model/system.h"
#include <stdio.h>

/* Appends one frame: id mol type x y z ix iy iz vx vy vz fx fy fz pe buckled radius
 * (pe = per-node potential energy; pass node energies valid for this frame; radius = R_T [A], which OVITO
 * takes as the particle radius). */
tn_status tn_lammps_dump_frame(FILE *out, const tn_system *sys);
/* Same with extra per-node columns (names[e], values[e][node]), e.g. N_B and strain for OVITO. */
tn_status tn_lammps_dump_frame_ex(FILE *out, const tn_system *sys, int n_extra, const char *const *names,
                                  const double *const *values);

/* Writes a LAMMPS data file (atom_style full) atomically. */
tn_status tn_lammps_data_write(const char *path, const tn_system *sys);

/* Writes a LAMMPS input script that runs the data file data_name (as the script names it, e.g. beside it)
 * with the MESOCNT styles: units metal, boundary from the box, bond/angle mesocnt (preset C of the
 * chirality, the segment rest length, buckling or harmonic bending), pair mesocnt in chain mode with the
 * table C_N_M.mesocnt and the tube-end atom type, special_bonds lj 1 1 1, a thermo line with the energy by
 * term, and `run 0`, then an NVE template. LAMMPS has no cross-links: a sample's CLs are named in a comment
 * (crosslinks_name: the file tn_lammps_crosslinks_write wrote, or NULL) and left out. Refused (TN_ERR_INPUT,
 * with the reason): tubes of more than one chirality (mesocnt reads one table) and segments of different
 * rest lengths (the data file has one bond type). Written atomically. */
tn_status tn_lammps_input_write(const char *path, const tn_system *sys, const char *data_name,
                                const char *crosslinks_name, int buckling);

/* The CLs of a sample as CSV (cl, atom_a1, atom_b1, t1, atom_a2, atom_b2, t2, preset, broken; atom ids
 * as in tn_lammps_data_write), for a LAMMPS user to see what the LAMMPS run lacks. Written atomically. */
tn_status tn_lammps_crosslinks_write(const char *path, const tn_system *sys);

/* Sets the positions (and images and velocities, where the frame has them) of sys, built from the matching
 * data file or sample, from frame `frame` (0-based; -1: the last) of a LAMMPS text dump: columns id and
 * x y z (with ix iy iz if given), xu yu zu (unwrapped) or xs ys zs (scaled), optionally vx vy vz; the box and
 * its periodicity (pp = periodic) from the frame. Every atom of sys must appear once, by id = gid + 1; a
 * triclinic box, a missing column, an unknown or repeated id, a missing atom or frame is an error naming the
 * file and line. *step (may be NULL) gets the frame's timestep. */
tn_status tn_lammps_dump_read(const char *path, long frame, tn_system *sys, long *step);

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
