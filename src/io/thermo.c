#include "io/thermo.h"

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
