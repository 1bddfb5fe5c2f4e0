#include "md/thermo.h"
#include "core/constants.h"
#include "md/md.h"

void tn_thermo_collect(const tn_system *sys, const tn_forcefield *ff, tn_thermo_row *row)
{
    row->step = sys->step;
    row->time = sys->time;
    row->kinetic = tn_system_kinetic_energy(sys);
    row->temperature = tn_temperature(sys); /* relative to the centre of mass, as the thermostat */
    for (int k = 0; k < TN_TERM_KIND_COUNT; k++) row->energy[k] = ff->energy[k];
    row->potential = ff->potential_energy;
    row->total = row->kinetic + row->potential;
    double p[3];
    tn_pressure_diagonal(sys, ff, p);
    for (int a = 0; a < 3; a++) row->pressure[a] = p[a] * TN_EVA3_GPA;
    int buckled = 0;
    for (int i = 0; i < sys->n_nodes; i++) buckled += sys->buckled[i];
    row->buckled_nodes = buckled;
    row->broken_crosslinks = sys->crosslinks.n_broken;
    row->crosslinks = sys->crosslinks.n;
}
