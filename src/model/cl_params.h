/* Parameters of the effective cross-link bond (Section 2.2.4, Eq. 2.34 and the geometric bond models of
 * Eqs. 2.47-2.49): data of the model, shared by the CL records (model/crosslinks.h), the force term
 * (ff/crosslink_bond.h) and the bundle model. */
#ifndef TN_MODEL_CL_PARAMS_H
#define TN_MODEL_CL_PARAMS_H

typedef enum { TN_GBM_CENTER = 0, TN_GBM_SURFACE = 1 } tn_gbm;

typedef struct {
    tn_gbm gbm;      /* geometric bond model */
    double r0;       /* equilibrium CL length [A] */
    double eps0;     /* well depth [eV] */
    double a;        /* Morse parameter [1/A] (stiffness 2 a^2 eps0) */
    double gamma;    /* direction parameter [-] */
    double r_star;   /* start of the cutoff, 3.2 A */
    double r_cut;    /* end of the cutoff (and breaking length), 4.4 A */
} tn_cl_params;
#endif
