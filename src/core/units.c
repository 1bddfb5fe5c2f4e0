#include "core/units.h"
#include "core/constants.h"
#include "core/error.h"
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

typedef struct { const char *name; tn_dim dim; double factor; } unit_entry;

/* factor converts a value in the named unit to internal units. */
static const unit_entry unit_table[] = {
    {"A", TN_DIM_LENGTH, 1.0}, {"Angstrom", TN_DIM_LENGTH, 1.0}, {"nm", TN_DIM_LENGTH, 10.0},
    {"um", TN_DIM_LENGTH, 1.0e4}, {"m", TN_DIM_LENGTH, 1.0e10},
    {"ps", TN_DIM_TIME, 1.0}, {"fs", TN_DIM_TIME, 1.0e-3}, {"ns", TN_DIM_TIME, 1.0e3},
    {"s", TN_DIM_TIME, 1.0e12},
    {"eV", TN_DIM_ENERGY, 1.0}, {"meV", TN_DIM_ENERGY, 1.0e-3},
    {"kcal/mol", TN_DIM_ENERGY, 0.0433641043}, {"kJ/mol", TN_DIM_ENERGY, 0.0103642688},
    {"K", TN_DIM_TEMPERATURE, 1.0},
    {"g/cm3", TN_DIM_DENSITY, 1.0}, {"g/cm^3", TN_DIM_DENSITY, 1.0}, {"kg/m3", TN_DIM_DENSITY, 1.0e-3},
    {"kg/m^3", TN_DIM_DENSITY, 1.0e-3},
    {"1/A", TN_DIM_INV_LENGTH, 1.0}, {"/A", TN_DIM_INV_LENGTH, 1.0}, {"A^-1", TN_DIM_INV_LENGTH, 1.0},
    {"1/nm", TN_DIM_INV_LENGTH, 0.1}, {"/nm", TN_DIM_INV_LENGTH, 0.1}, {"nm^-1", TN_DIM_INV_LENGTH, 0.1},
    {"eV/A3", TN_DIM_PRESSURE, 1.0}, {"eV/A^3", TN_DIM_PRESSURE, 1.0},
    {"GPa", TN_DIM_PRESSURE, 1.0 / TN_EVA3_GPA}, {"MPa", TN_DIM_PRESSURE, 1.0e-3 / TN_EVA3_GPA},
    {"Pa", TN_DIM_PRESSURE, 1.0e-9 / TN_EVA3_GPA}, {"bar", TN_DIM_PRESSURE, 1.0e-4 / TN_EVA3_GPA},
    {"atm", TN_DIM_PRESSURE, 1.01325e-4 / TN_EVA3_GPA},
    {"rad", TN_DIM_ANGLE, 1.0}, {"deg", TN_DIM_ANGLE, TN_PI / 180.0},
    {"A/ps", TN_DIM_VELOCITY, 1.0}, {"m/s", TN_DIM_VELOCITY, 0.01}, {"nm/ns", TN_DIM_VELOCITY, 0.01},
    {"1/ps", TN_DIM_INV_TIME, 1.0}, {"/ps", TN_DIM_INV_TIME, 1.0}, {"1/ns", TN_DIM_INV_TIME, 1.0e-3},
    {"/ns", TN_DIM_INV_TIME, 1.0e-3}, {"1/s", TN_DIM_INV_TIME, 1.0e-12},
    {"amu", TN_DIM_MASS, 1.0}, {"g/mol", TN_DIM_MASS, 1.0},
};

static const char *dim_names[] = {"dimensionless", "length", "time", "energy", "temperature",
                                  "density", "inverse length", "pressure", "angle", "velocity",
                                  "rate", "mass"};

const char *tn_dim_unit(tn_dim dim)
{
    static const char *units[] = {"", "A", "ps", "eV", "K", "g/cm^3", "1/A", "eV/A^3", "rad",
                                  "A/ps", "1/ps", "amu"};
    return units[dim];
}

tn_status tn_parse_quantity(const char *text, tn_dim dim, const char *what, double *value)
{
    if (text == NULL || *text == '\0')
        return tn_error(TN_ERR_INPUT, "%s: empty value", what);
    char *end = NULL;
    double number = strtod(text, &end);
    if (end == text)
        return tn_error(TN_ERR_INPUT, "%s: '%s' is not a number", what, text);
    if (!isfinite(number))
        return tn_error(TN_ERR_INPUT, "%s: '%s' is not a finite number", what, text);
    while (isspace((unsigned char)*end)) end++;
    if (*end == '\0') {
        *value = number;
        return TN_OK;
    }
    char unit[32];
    size_t n = strcspn(end, " \t\n");
    if (n >= sizeof unit || end[n + strspn(end + n, " \t\n")] != '\0')
        return tn_error(TN_ERR_INPUT, "%s: cannot read unit in '%s'", what, text);
    memcpy(unit, end, n);
    unit[n] = '\0';
    for (size_t i = 0; i < sizeof unit_table / sizeof unit_table[0]; i++) {
        if (strcmp(unit, unit_table[i].name) != 0) continue;
        if (unit_table[i].dim != dim)
            return tn_error(TN_ERR_INPUT, "%s: unit '%s' in '%s' is a %s, expected a %s", what, unit,
                            text, dim_names[unit_table[i].dim], dim_names[dim]);
        *value = number * unit_table[i].factor;
        return TN_OK;
    }
    return tn_error(TN_ERR_INPUT, "%s: unknown unit '%s' in '%s' (expected a %s, e.g. %s)", what, unit,
                    text, dim_names[dim], dim == TN_DIM_NONE ? "a bare number" : tn_dim_unit(dim));
}
