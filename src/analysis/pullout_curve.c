#include "analysis/pullout_curve.h"
#include "core/error.h"
#include <gsl/gsl_multifit.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

void tn_pullout_curve_destroy(tn_pullout_curve *c)
{
    free(c->points);
    memset(c, 0, sizeof *c);
}

/* Linear interpolation of S_p at dz. */
static double stress_at(const tn_pullout_curve *c, double dz)
{
    for (int i = 1; i < c->n; i++)
        if (c->points[i].dz >= dz) {
            const tn_pullout_point *a = &c->points[i - 1], *b = &c->points[i];
            double w = (dz - a->dz) / (b->dz - a->dz);
            return a->stress + w * (b->stress - a->stress);
        }
    return NAN;
}

tn_status tn_pullout_analyze(const tn_pullout_curve *c, double gap0, double fit_dz, double secant_dz,
                             tn_pullout_summary *s)
{
    memset(s, 0, sizeof *s);
    if (c->n < 4) return tn_error(TN_ERR_INPUT, "pullout analysis: %d curve points, need at least 4", c->n);
    int best = 0;
    for (int i = 1; i < c->n; i++)
        if (c->points[i].stress > c->points[best].stress) best = i;
    s->max_stress = c->points[best].stress;
    s->dz_at_max = c->points[best].dz;
    if (best > 0 && best + 1 < c->n) { /* parabola through the maximum and its neighbours (smooth in parameters) */
        const tn_pullout_point *a = &c->points[best - 1], *b = &c->points[best], *d = &c->points[best + 1];
        double h1 = b->dz - a->dz, h2 = d->dz - b->dz;
        double s1 = (b->stress - a->stress) / h1, s2 = (d->stress - b->stress) / h2, curv = (s2 - s1) / (0.5 * (h1 + h2));
        if (curv < 0) {
            double slope_b = (s1 * h2 + s2 * h1) / (h1 + h2), x = -slope_b / curv;
            if (fabs(x) <= 0.5 * fmax(h1, h2)) {
                s->dz_at_max = b->dz + x;
                s->max_stress = b->stress + slope_b * x + 0.5 * curv * x * x;
            }
        }
    }
    s->final_broken_fraction = c->points[c->n - 1].broken_fraction;

    /* Slope at zero: least-squares S = c0 + c1 dz + c2 dz^2 over [0, fit_dz] (GSL). */
    int m = 0;
    while (m < c->n && c->points[m].dz <= fit_dz * (1.0 + 1e-9)) m++;
    if (m < 4) return tn_error(TN_ERR_INPUT, "pullout analysis: %d points within the fit range %g A, need 4", m, fit_dz);
    gsl_matrix *X = gsl_matrix_alloc((size_t)m, 3);
    gsl_vector *y = gsl_vector_alloc((size_t)m), *coef = gsl_vector_alloc(3);
    gsl_matrix *cov = gsl_matrix_alloc(3, 3);
    gsl_multifit_linear_workspace *w = gsl_multifit_linear_alloc((size_t)m, 3);
    if (!X || !y || !coef || !cov || !w) {
        gsl_matrix_free(X), gsl_vector_free(y), gsl_vector_free(coef), gsl_matrix_free(cov);
        gsl_multifit_linear_free(w);
        return tn_error(TN_ERR_NOMEM, "pullout fit");
    }
    for (int i = 0; i < m; i++) {
        double x = c->points[i].dz;
        gsl_matrix_set(X, (size_t)i, 0, 1.0);
        gsl_matrix_set(X, (size_t)i, 1, x);
        gsl_matrix_set(X, (size_t)i, 2, x * x);
        gsl_vector_set(y, (size_t)i, c->points[i].stress);
    }
    double chisq;
    int rc = gsl_multifit_linear(X, y, coef, cov, &chisq, w);
    double slope = gsl_vector_get(coef, 1);
    gsl_matrix_free(X), gsl_vector_free(y), gsl_vector_free(coef), gsl_matrix_free(cov);
    gsl_multifit_linear_free(w);
    if (rc) return tn_error(TN_ERR_NUMERIC, "pullout fit failed (GSL error %d)", rc);
    s->stiffness_at_zero = gap0 * slope;
    double s_secant = stress_at(c, secant_dz);
    s->stiffness = gap0 * (s_secant - c->points[0].stress) / secant_dz;
    return TN_OK;
}

void tn_pullout_csv(FILE *out, const tn_pullout_curve *c)
{
    fprintf(out, "dz_A,stress_GPa,force_eV_per_A,broken_fraction,gap_A,time_ps,temperature_K,potential_eV\n");
    for (int i = 0; i < c->n; i++) {
        const tn_pullout_point *p = &c->points[i];
        fprintf(out, "%.6f,%.9g,%.9g,%.6f,%.6f,%.6f,%.6g,%.10g\n", p->dz, p->stress, p->force, p->broken_fraction, p->gap,
                p->time, p->temperature, p->potential);
    }
}
