/* Nanotube type: everything that follows from the chirality (n1, n2). */
#ifndef TN_MODEL_TUBE_TYPE_H
#define TN_MODEL_TUBE_TYPE_H
#include "tubenet/tubenet.h"

enum { TN_MAX_CHIRAL_INDEX = 1000 }; /* largest accepted n1, n2 */

typedef struct {
    int n1, n2;               /* chiral indices */
    double radius;            /* R_T [A], Section 1.1 with l_c = 1.421 A */
    double k_str;             /* axial stiffness K_str [eV/A], Eq. 2.6: U = L0 K_str eps^2 / 2 */
    double k_bnd;             /* bending stiffness K_bnd [eV A], Eq. 2.8: U = K_bnd L0 kappa^2 / 2 */
    double linear_density;    /* rho = 2 pi R_T n_sigma m_C [amu/A] */
} tn_tube_type;

/* Surface atom density of graphene n_sigma = 4 / (3 sqrt(3) l_c^2) [1/A^2]. */
double tn_surface_density(void);

/* Fills all derived constants of chirality (n1, n2); rejects n1 < 0, n2 < 0, (0,0). */
tn_status tn_tube_type_init(tn_tube_type *type, int n1, int n2);

/* Parses "N,M" (or "N M", "(N,M)") into chiral indices. */
tn_status tn_parse_chirality(const char *text, int *n1, int *n2);
#endif
