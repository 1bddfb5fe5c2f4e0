#include "bundle/fit.h"
#include "core/error.h"
#include <gsl/gsl_blas.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

void tn_fit_default_options(tn_fit_options *o)
{
    memset(o, 0, sizeof *o);
    o->n_starts = 6;
    o->tolerance = 1e-3;
    o->max_iterations = 40;
}

tn_status tn_bundle_model_targets(const tn_bundle_model_params *p, tn_pullout_targets *out)
{
    tn_pullout_curve c;
    TN_TRY(tn_bundle_model_run(p, &c, NULL));
    tn_pullout_summary s;
    tn_status st = tn_pullout_analyze(&c, p->vdw.gap0, 0.2, 0.1, &s);
    tn_pullout_curve_destroy(&c);
    TN_TRY(st);
    *out = (tn_pullout_targets){s.stiffness, s.max_stress, s.dz_at_max};
    return TN_OK;
}

typedef struct {
    tn_bundle_model_params model;
    tn_pullout_targets target;
    long evaluations;
} fit_ctx;

static void params_from(const gsl_vector *x, tn_cl_params *cl)
{
    cl->eps0 = exp(gsl_vector_get(x, 0));
    cl->r0 = exp(gsl_vector_get(x, 1));
    cl->gamma = exp(gsl_vector_get(x, 2));
}

/* Relative residuals; a failed or degenerate solve gives a large residual (the trust region shrinks). */
static int residuals(const gsl_vector *x, void *vctx, gsl_vector *f)
{
    fit_ctx *c = vctx;
    tn_bundle_model_params p = c->model;
    params_from(x, &p.cl);
    p.stop_below = 0.8; /* the maximum is passed once S_p fell to 80 % of it */
    tn_pullout_targets got;
    c->evaluations++;
    int ok = p.cl.r0 < p.cl.r_star && isfinite(p.cl.eps0) && isfinite(p.cl.gamma) && tn_bundle_model_targets(&p, &got) == TN_OK;
    double v[3] = {10.0, 10.0, 10.0};
    if (ok) {
        v[0] = got.E_p / c->target.E_p - 1.0;
        v[1] = got.S_max / c->target.S_max - 1.0;
        v[2] = got.dz_max / c->target.dz_max - 1.0;
    }
    for (int k = 0; k < 3; k++) gsl_vector_set(f, (size_t)k, isfinite(v[k]) ? v[k] : 10.0);
    return GSL_SUCCESS;
}

/* Start k: the given parameters first, then a spread of r0 and gamma with eps0 scaled so that
 * n0 eps0 a (the scale of the maximum CL force per length) matches the target strength roughly. */
static void start_point(const tn_fit_options *o, const tn_pullout_targets *t, int k, double x[3])
{
    const tn_cl_params *cl = &o->model.cl;
    if (k == 0) {
        x[0] = log(cl->eps0), x[1] = log(cl->r0), x[2] = log(cl->gamma);
        return;
    }
    static const double r0s[] = {1.0, 2.0, 2.8, 1.5, 2.5, 0.8, 2.2, 1.2};
    static const double gammas[] = {1.0, 4.0, 0.6, 15.0, 2.0, 8.0, 0.8, 3.0};
    int i = (k - 1) % 8;
    /* 12 eV at the high-density targets of Table 2.1 (S_p,max 6.4 GPa, n0 0.49 /A, a 1.3 /A) */
    double eps = 12.0 * (t->S_max / 6.4) * (0.49 / fmax(o->model.n0, 1e-3)) * (1.3 / fmax(cl->a, 0.1));
    x[0] = log(fmin(fmax(eps, 0.5), 200.0)), x[1] = log(r0s[i]), x[2] = log(gammas[i]);
}

/* One start of the least-squares fit, run to its end (independent of the other starts). */
typedef struct {
    double norm;                 /* |residual| at the end (INFINITY: no fit) */
    double x[3], residual[3];
    long evaluations;
    int reached;                 /* well inside the tolerance */
} fit_start;

/* lowest_reached: the lowest index of a start that reached the tolerance so far (shared); a start above it
 * can no longer be the result and stops. */
static tn_status run_start(const tn_fit_options *o, const tn_pullout_targets *t, int k, int *lowest_reached,
                           fit_start *out)
{
    out->norm = INFINITY, out->evaluations = 0, out->reached = 0;
    fit_ctx ctx = {o->model, *t, 0};
    gsl_multifit_nlinear_fdf fdf = {.f = residuals, .df = NULL, .fvv = NULL, .n = 3, .p = 3, .params = &ctx};
    gsl_multifit_nlinear_parameters par = gsl_multifit_nlinear_default_parameters();
    par.trs = gsl_multifit_nlinear_trs_lm;
    par.h_df = 1e-4; /* finite-difference step in log-parameters: well above the solver's noise */
    gsl_multifit_nlinear_workspace *w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &par, 3, 3);
    if (!w) return tn_error(TN_ERR_NOMEM, "fit-cl: workspace of start %d", k);
    double x0[3];
    start_point(o, t, k, x0);
    gsl_vector_view xv = gsl_vector_view_array(x0, 3);
    int info = 0;
    gsl_multifit_nlinear_init(&xv.vector, &fdf, w);
    gsl_vector *f = gsl_multifit_nlinear_residual(w);
    for (int it = 0; it < o->max_iterations; it++) {
        double worst = 0;
        for (int i = 0; i < 3; i++) worst = fmax(worst, fabs(gsl_vector_get(f, (size_t)i)));
        if (worst < 0.1 * o->tolerance) {
            out->reached = 1;
#pragma omp critical(tn_fit_reached)
            if (k < *lowest_reached) *lowest_reached = k;
            break;
        }
        int lowest;
#pragma omp atomic read
        lowest = *lowest_reached;
        if (lowest < k) break;
        if (gsl_multifit_nlinear_iterate(w) != GSL_SUCCESS) break; /* no further progress possible */
        if (gsl_multifit_nlinear_test(1e-9, 1e-9, 1e-12, &info, w) == GSL_SUCCESS) break;
    }
    out->norm = gsl_blas_dnrm2(f);
    for (int i = 0; i < 3; i++) out->x[i] = gsl_vector_get(gsl_multifit_nlinear_position(w), (size_t)i);
    for (int i = 0; i < 3; i++) out->residual[i] = gsl_vector_get(f, (size_t)i);
    out->evaluations = ctx.evaluations;
    gsl_multifit_nlinear_free(w);
    return TN_OK;
}

tn_status tn_fit_cl(const tn_fit_options *o, const tn_pullout_targets *t, tn_fit_result *r)
{
    if (!(t->E_p > 0 && t->S_max > 0 && t->dz_max > 0))
        return tn_error(TN_ERR_INPUT, "fit-cl: targets E_p %g GPa, S_p,max %g GPa, dz_max %g A must be positive", t->E_p,
                        t->S_max, t->dz_max);
    if (o->n_starts < 1) return tn_error(TN_ERR_INPUT, "fit-cl: %d starts", o->n_starts);
    memset(r, 0, sizeof *r);
    /* The result: the lowest-index start that reaches the tolerance, else the start with the smallest
     * residual (then the lowest index). Every start is deterministic and independent of the others, and
     * a start is cut short only when a lower one has reached the tolerance (so it cannot be the result):
     * the result is the same at any thread count and timing (the evaluation count is not). */
    fit_start *starts = malloc((size_t)o->n_starts * sizeof *starts);
    if (!starts) return tn_error(TN_ERR_NOMEM, "fit-cl: %d starts", o->n_starts);
    tn_error_slot failure;
    tn_error_slot_init(&failure);
    int lowest_reached = o->n_starts;
#pragma omp parallel for schedule(dynamic, 1)
    for (int k = 0; k < o->n_starts; k++) {
        int lowest;
#pragma omp atomic read
        lowest = lowest_reached;
        starts[k].norm = INFINITY, starts[k].evaluations = 0, starts[k].reached = 0;
        if (lowest < k) continue;
        tn_error_slot_record(&failure, k, run_start(o, t, k, &lowest_reached, &starts[k]));
    }
    tn_status status = tn_error_slot_raise(&failure);
    double best_norm = INFINITY;
    long evaluations = 0;
    for (int k = 0; status == TN_OK && k < o->n_starts; k++) evaluations += starts[k].evaluations;
    for (int k = 0; status == TN_OK && k < o->n_starts; k++) {
        if (lowest_reached < o->n_starts ? k == lowest_reached : starts[k].norm < best_norm || k == 0) {
            best_norm = starts[k].norm;
            r->start = k;
            r->cl = o->model.cl;
            gsl_vector_view xv = gsl_vector_view_array(starts[k].x, 3);
            params_from(&xv.vector, &r->cl);
            for (int i = 0; i < 3; i++) r->residual[i] = starts[k].residual[i];
        }
    }
    free(starts);
    TN_TRY(status);
    r->evaluations = evaluations;
    const double tv[3] = {t->E_p, t->S_max, t->dz_max};
    r->converged = 1;
    for (int i = 0; i < 3; i++) {
        r->achieved[i] = tv[i] * (1.0 + r->residual[i]);
        if (!(fabs(r->residual[i]) < o->tolerance)) r->converged = 0;
    }
    return TN_OK;
}
