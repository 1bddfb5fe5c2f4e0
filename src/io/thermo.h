/* Thermodynamic log: one CSV row per logging step, units in the column names. */
#ifndef TN_IO_THERMO_H
#define TN_IO_THERMO_H
#include "ff/forcefield.h"
#include <stdio.h>

typedef struct {
    long step;
    double time;              /* [ps] */
    double temperature;       /* [K] */
    double kinetic;           /* [eV] */
    double energy[TN_TERM_KIND_COUNT];  /* [eV] */
    double potential;         /* [eV] */
    double total;             /* [eV] */
    double pressure[3];       /* diagonal of the pressure tensor [GPa] */
    int buckled_nodes;
    long broken_crosslinks;   /* cumulative */
    int crosslinks;           /* all, intact and broken */
} tn_thermo_row;

/* Fills a row from the system and the last force evaluation (which must have computed energies). */
void tn_thermo_collect(const tn_system *sys, const tn_forcefield *ff, tn_thermo_row *row);
void tn_thermo_csv_header(FILE *out);
void tn_thermo_csv_row(FILE *out, const tn_thermo_row *row);
#endif
