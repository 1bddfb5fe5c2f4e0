/* Thermodynamic log: one CSV row per logging step (md/thermo.h), units in the column names. */
#ifndef TN_IO_THERMO_H
#define TN_IO_THERMO_H
#include "md/thermo.h"
#include <stdio.h>

void tn_thermo_csv_header(FILE *out);
void tn_thermo_csv_row(FILE *out, const tn_thermo_row *row);
#endif
