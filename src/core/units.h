/* Values with units from user input ("200 nm", "1 ns", "0.1 g/cm3", "0.5 /nm", "300 K")
 * converted to internal units, and unit names for output. */
#ifndef TN_CORE_UNITS_H
#define TN_CORE_UNITS_H
#include "tubenet/tubenet.h"

typedef enum {
    TN_DIM_NONE,         /* dimensionless */
    TN_DIM_LENGTH,       /* A */
    TN_DIM_TIME,         /* ps */
    TN_DIM_ENERGY,       /* eV */
    TN_DIM_TEMPERATURE,  /* K */
    TN_DIM_DENSITY,      /* g/cm^3 (the only mass density unit used internally for reporting) */
    TN_DIM_INV_LENGTH,   /* 1/A */
    TN_DIM_PRESSURE,     /* eV/A^3 */
    TN_DIM_ANGLE,        /* rad */
    TN_DIM_VELOCITY,     /* A/ps */
    TN_DIM_INV_TIME,     /* 1/ps */
    TN_DIM_MASS          /* amu */
} tn_dim;

/* Parses "<number>[ ]<unit>" expecting dimension dim; a bare number is taken in internal units
 * (for TN_DIM_ANGLE: degrees are never assumed, a bare number is radians). `what` names the
 * quantity in the error message. Rejects NaN, Inf and trailing garbage. */
tn_status tn_parse_quantity(const char *text, tn_dim dim, const char *what, double *value);

/* Internal unit name of a dimension, for printing. */
const char *tn_dim_unit(tn_dim dim);
#endif
