#include "io/thermo.h"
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

void tn_thermo_csv_header(FILE *out)
{
    fprintf(out, "step,time_ps,temperature_K,kinetic_eV");
    for (int k = 0; k < TN_TERM_KIND_COUNT; k++) fprintf(out, ",%s_eV", tn_term_kind_name((tn_term_kind)k));
    fprintf(out, ",potential_eV,total_eV,pxx_GPa,pyy_GPa,pzz_GPa,buckled_nodes,broken_crosslinks,broken_fraction\n");
}

void tn_thermo_csv_row(FILE *out, const tn_thermo_row *row)
{
    fprintf(out, "%ld,%.10g,%.10g,%.12g", row->step, row->time, row->temperature, row->kinetic);
    for (int k = 0; k < TN_TERM_KIND_COUNT; k++) fprintf(out, ",%.12g", row->energy[k]);
    fprintf(out, ",%.12g,%.12g,%.8g,%.8g,%.8g,%d,%ld,%.8g\n", row->potential, row->total, row->pressure[0],
            row->pressure[1], row->pressure[2], row->buckled_nodes, row->broken_crosslinks,
            row->crosslinks ? (double)row->broken_crosslinks / row->crosslinks : 0.0);
}
