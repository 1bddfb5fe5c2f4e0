#include "md/thermo.h"
#include "core/constants.h"
#include "md/md.h"
#include "parallel/domain.h"

void tn_thermo_collect(const tn_md *md, const tn_system *sys, tn_thermo_row *row)
{
    const tn_forcefield *ff = md->ff;
    row->step = sys->step;
    row->time = sys->time;
    int buckled = 0;
    for (int i = 0; i < sys->n_nodes; i++) buckled += sys->buckled[i];
    row->temperature = tn_md_sample_temperature(md, sys); /* relative to the centre of mass, as the thermostat */
    double sums[4] = {tn_system_kinetic_energy(sys), buckled, (double)sys->crosslinks.n_broken, sys->crosslinks.n};
    if (md->domain) tn_comm_sum(tn_domain_comm(md->domain), sums, 4);
    row->kinetic = sums[0];
    for (int k = 0; k < TN_TERM_KIND_COUNT; k++) row->energy[k] = ff->energy[k];
    row->potential = ff->potential_energy;
    row->total = row->kinetic + row->potential;
    double p[3];
    tn_md_pressure_diagonal(md, sys, p);
    for (int a = 0; a < 3; a++) row->pressure[a] = p[a] * TN_EVA3_GPA;
    row->buckled_nodes = (int)sums[1];
    row->broken_crosslinks = (long)sums[2];
    row->crosslinks = (int)sums[3];
}
