/* Cross-link term: U_CL = sum over intact CLs of phi(r_m) (Eqs. 2.21, 2.34) with the bond length of
 * the CL's geometric bond model (Eqs. 2.48/2.49). A CL whose length reaches r_c breaks: it is marked
 * broken permanently with the step and position of the break (phi and its force vanish at r_c, so
 * breaking is continuous). */
#ifndef TN_FF_CROSSLINK_H
#define TN_FF_CROSSLINK_H
#include "ff/forcefield.h"

tn_status tn_crosslink_term_create(tn_term **term);

/* Current length of cross-link m [A] (-1 if degenerate or its nodes are not here). */
double tn_crosslink_length(const tn_system *sys, int m);
#endif
