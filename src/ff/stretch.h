/* Stretching term, Eq. 2.5: U = sum_segments L0 K_str eps^2 / 2, eps = (L - L0) / L0. */
#ifndef TN_FF_STRETCH_H
#define TN_FF_STRETCH_H
#include "ff/forcefield.h"

tn_status tn_stretch_create(tn_term **term);
#endif
