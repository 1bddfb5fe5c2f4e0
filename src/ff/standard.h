/* Assembly of the mesoscopic force field (Eq. 2.4) from its terms, in evaluation order. */
#ifndef TN_FF_STANDARD_H
#define TN_FF_STANDARD_H
#include "ff/bend.h"
#include "ff/forcefield.h"
#include "ff/tpm_table.h"
#include "ff/wall.h"

typedef struct {
    int stretch;              /* include the stretching term */
    int bend;                 /* include the bending term */
    tn_bend_params bend_params;
    const tn_tpm_table *tpm_table; /* tables of the tubular vdW term (borrowed); NULL: no vdW term */
    int vdw_segment_segment;       /* 1: segment-segment assembly instead of segment-chain (default) */
    int pistons;                   /* 1: add the wall term with `walls` */
    tn_wall_params walls;
} tn_ff_options;

tn_ff_options tn_ff_default_options(void);

/* Initialises ff with the selected terms (stretch, bend, CLs, vdW, walls); the vdW kink blend takes
 * the bending term's R_cr. */
tn_status tn_forcefield_standard(tn_forcefield *ff, const tn_ff_options *options);
#endif
