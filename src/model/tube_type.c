#include "model/tube_type.h"
#include "core/constants.h"
#include "core/error.h"
#include <math.h>
#include <stdio.h>

double tn_surface_density(void) { return 4.0 / (3.0 * sqrt(3.0) * TN_CC_BOND * TN_CC_BOND); }

tn_status tn_tube_type_init(tn_tube_type *type, int n1, int n2)
{
    if (n1 < 0 || n2 < 0 || (n1 == 0 && n2 == 0))
        return tn_error(TN_ERR_INPUT, "chirality (%d,%d) is not a valid nanotube", n1, n2);
    if (n1 > TN_MAX_CHIRAL_INDEX || n2 > TN_MAX_CHIRAL_INDEX) /* (1000,1000): R_T = 67.8 nm */
        return tn_error(TN_ERR_INPUT, "chirality (%d,%d): chiral indices above %d are not single-wall nanotubes", n1, n2,
                        TN_MAX_CHIRAL_INDEX);
    type->n1 = n1;
    type->n2 = n2;
    /* Section 1.1: D_T = sqrt(3) l_c sqrt(n1^2 + n1 n2 + n2^2) / pi (the square root is missing in print). */
    type->radius = TN_CC_BOND * sqrt(3.0 * ((double)n1 * n1 + (double)n1 * n2 + (double)n2 * n2)) / (2.0 * TN_PI);
    type->k_str = 86.64 + 100.56 * type->radius;            /* Eq. 2.6 */
    type->k_bnd = 63.8 * pow(type->radius, 2.93);           /* Eq. 2.8 */
    type->linear_density = 2.0 * TN_PI * type->radius * tn_surface_density() * TN_CARBON_MASS;
    return TN_OK;
}

tn_status tn_parse_chirality(const char *text, int *n1, int *n2)
{
    char tail;
    if (sscanf(text, " ( %d , %d ) %c", n1, n2, &tail) == 2 || sscanf(text, " %d , %d %c", n1, n2, &tail) == 2 ||
        sscanf(text, " %d %d %c", n1, n2, &tail) == 2)
        return TN_OK;
    return tn_error(TN_ERR_INPUT, "chirality '%s' is not of the form N,M (e.g. 10,10)", text);
}
