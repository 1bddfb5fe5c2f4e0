/* Thermodynamic state of a step: temperature, energies by term, pressure, buckling and CL counts
 * (written as a CSV row by io/thermo.h). */
#ifndef TN_MD_THERMO_H
#define TN_MD_THERMO_H
#include "ff/forcefield.h"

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

struct tn_md;
/* Fills a row from the system and the last force evaluation of md (which must have computed energies);
 * in a distributed run (md->domain, collective) the whole sample's. */
void tn_thermo_collect(const struct tn_md *md, const tn_system *sys, tn_thermo_row *row);
#endif
