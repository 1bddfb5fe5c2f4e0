/* Fitting the effective-bond parameters to atomistic pullout targets (Section 2.2.3): with a fixed,
 * find eps0, r0 and gamma so that the bundle model reproduces E_p, S_p,max and Delta z_max (a square
 * system). Levenberg-Marquardt with a geodesic-acceleration trust region (GSL multifit_nlinear) on the
 * relative residuals in log-parameters, from several starts. */
#ifndef TN_BUNDLE_FIT_H
#define TN_BUNDLE_FIT_H
#include "bundle/bundle_model.h"

typedef struct {
    double E_p;      /* [GPa] (secant over the first 0.1 A, as tn_pullout_summary.stiffness) */
    double S_max;    /* [GPa] */
    double dz_max;   /* [A] */
} tn_pullout_targets;

typedef struct {
    tn_bundle_model_params model;  /* geometry, densities, V_p, vdW; model.cl gives gbm, a, cutoffs, and a start */
    int n_starts;                  /* starts tried (the first from model.cl), default 6 */
    double tolerance;              /* converged when every |relative residual| < tolerance (1e-3) */
    int max_iterations;            /* per start (40) */
} tn_fit_options;

typedef struct {
    tn_cl_params cl;           /* best parameters found */
    double achieved[3];        /* E_p, S_p,max, dz_max of the bundle model with them */
    double residual[3];        /* achieved / target - 1 */
    int converged;             /* 1: every residual below the tolerance */
    int start;                 /* the start that gave the best fit */
    long evaluations;          /* bundle-model solves */
} tn_fit_result;

void tn_fit_default_options(tn_fit_options *o);

/* Pullout targets of the bundle model for o->model: E_p, S_p,max, dz_max. */
tn_status tn_bundle_model_targets(const tn_bundle_model_params *p, tn_pullout_targets *out);

/* Fits; returns TN_OK with converged = 0 (and the best residuals) when no start reaches the tolerance. */
tn_status tn_fit_cl(const tn_fit_options *o, const tn_pullout_targets *t, tn_fit_result *r);
#endif
