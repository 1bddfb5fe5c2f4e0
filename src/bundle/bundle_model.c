#include "bundle/bundle_model.h"
#include "core/constants.h"
#include "core/error.h"
#include "ff/crosslink_bond.h"
#include "core/util.h"
#include "model/crosslinks.h"
#include "model/tube_type.h"
#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

double tn_vdw_density_eval(const tn_vdw_density *v, double dh, double *d1, double *d2)
{
    const double m = v->m, n = v->n, c = v->eps / (n - m);
    double lx = log(v->gap0 / dh), xn = exp(n * lx), xm = exp(m * lx);
    /* d/dh x^k = -k x^k / h */
    *d1 = c * (-m * n * xn + n * m * xm) / dh;
    *d2 = c * (m * n * (n + 1) * xn - n * m * (m + 1) * xm) / (dh * dh);
    return c * (m * xn - n * xm);
}

tn_vdw_density tn_vdw_density_26_0(void)
{
    return (tn_vdw_density){.eps = 0.123, .gap0 = 3.15, .m = 3.94, .n = 9.4};
}

typedef struct {
    double product, log_ratio; /* m n, ln(h0 / h*) */
} mn_ctx;

static double mn_residual(double m, void *vctx)
{
    const mn_ctx *c = vctx;
    double n = c->product / m;
    return (n - m) * c->log_ratio - log(n / m);
}

tn_status tn_vdw_density_fit(double eps, double gap0, double zero_gap, double stiffness, tn_vdw_density *out)
{
    if (!(eps > 0 && gap0 > zero_gap && zero_gap > 0 && stiffness > 0))
        return tn_error(TN_ERR_INPUT, "vdW density fit: eps %g, gap %g > zero gap %g > 0, stiffness %g must be positive",
                        eps, gap0, zero_gap, stiffness);
    mn_ctx c = {stiffness * gap0 * gap0 / eps, log(gap0 / zero_gap)};
    /* m < sqrt(m n) < n; the residual changes sign on (0, sqrt(mn)) */
    double hi = sqrt(c.product) * (1 - 1e-9), lo = 1e-3;
    if (mn_residual(lo, &c) * mn_residual(hi, &c) > 0)
        return tn_error(TN_ERR_NUMERIC, "vdW density fit: no m < n reproduces zero gap %g A and stiffness %g eV/A^3",
                        zero_gap, stiffness);
    gsl_function f = {mn_residual, &c};
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!s) return tn_error(TN_ERR_NOMEM, "root solver");
    gsl_root_fsolver_set(s, &f, lo, hi);
    int status = GSL_CONTINUE;
    for (int it = 0; it < 200 && status == GSL_CONTINUE; it++) {
        gsl_root_fsolver_iterate(s);
        status = gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s), 0, 1e-14);
    }
    double m = gsl_root_fsolver_root(s);
    gsl_root_fsolver_free(s);
    *out = (tn_vdw_density){.eps = eps, .gap0 = gap0, .m = m, .n = c.product / m};
    return TN_OK;
}

tn_status tn_bundle_model_default(int n1, int n2, tn_bundle_model_params *p)
{
    tn_tube_type t;
    TN_TRY(tn_tube_type_init(&t, n1, n2));
    memset(p, 0, sizeof *p);
    p->radius = t.radius;
    p->k_str = t.k_str;
    p->rho = t.linear_density;
    p->length = 59.6;
    p->dZ = 1.0;
    p->n0 = 0.49;
    p->n1 = 0.8;
    TN_TRY(tn_cl_preset("PH_2", &p->cl));
    p->vdw = tn_vdw_density_26_0();
    p->velocity = 0.01;
    p->distance = 8.0;
    p->sample_dz = 0.01;
    p->theta_deg = 20.3;
    return TN_OK;
}

/* CL length for gap h and axial offset dz with dr/dh, d2r/dh2, dr/d(dz) (Eqs. 2.36-2.39). */
static double bond(const tn_cl_params *cl, double R, double h, double dz, double *r_h, double *r_hh, double *r_z)
{
    const double g = cl->gamma;
    if (cl->gbm == TN_GBM_SURFACE) { /* Eq. 2.38 */
        double r = sqrt(h * h + g * dz * dz);
        *r_h = h / r;
        *r_hh = g * dz * dz / (r * r * r);
        *r_z = g * dz / r;
        return r;
    }
    double D = sqrt((2 * R + h) * (2 * R + h) + g * dz * dz); /* Eq. 2.36: r = D - 2R */
    *r_h = (2 * R + h) / D;
    *r_hh = g * dz * dz / (D * D * D);
    *r_z = g * dz / D;
    return D - 2 * R;
}

/* A family of CLs: offset s (grid nodes) of the tube-2 end, axial offset at rest beta = s dZ, and
 * density w per pair [1/A]. */
typedef struct {
    int s;
    double beta, w12, w22;
} family;

typedef struct {
    const tn_bundle_model_params *p;
    int M, nf;
    family f[2];
    double *u1, *u2, *v1, *v2, *a1, *a2, *gap, *f1z, *gap_prev;
    unsigned char *broken12, *broken22; /* [family][node] of the tube-1 end (12) / lower end (22) */
    long n_broken12;
} state;

static int wrap(int i, int M)
{
    i %= M;
    return i < 0 ? i + M : i;
}

/* Radial balance (Eq. 2.24) at node j of tube 2 as the derivative of the radial energy per length:
 * G = sum_f w12 phi'(r12) dr12/dh + w22 phi'(r22) dr22/dh + 2 u_vdW'(h). */
static double radial(const state *st, int j, double h, double *dG)
{
    const tn_bundle_model_params *p = st->p;
    double G = 0, Gh = 0, d1, d2, rh, rhh, rz;
    for (int k = 0; k < st->nf; k++) {
        const family *f = &st->f[k];
        int i = wrap(j - f->s, st->M); /* tube-1 end */
        if (!st->broken12[k * st->M + i]) {
            double r = bond(&p->cl, p->radius, h, st->u2[j] + f->beta - st->u1[i], &rh, &rhh, &rz);
            tn_cl_potential2(&p->cl, r, &d1, &d2);
            G += f->w12 * d1 * rh;
            Gh += f->w12 * (d2 * rh * rh + d1 * rhh);
        }
        if (!st->broken22[k * st->M + i]) {
            double r = bond(&p->cl, p->radius, h, st->u2[j] + f->beta - st->u2[i], &rh, &rhh, &rz);
            tn_cl_potential2(&p->cl, r, &d1, &d2);
            G += f->w22 * d1 * rh;
            Gh += f->w22 * (d2 * rh * rh + d1 * rhh);
        }
    }
    tn_vdw_density_eval(&p->vdw, h, &d1, &d2);
    *dG = Gh + 2 * d2;
    return G + 2 * d1;
}

typedef struct {
    const state *st;
    int j;
} radial_ctx;

static double radial_f(double h, void *v)
{
    const radial_ctx *c = v;
    double dG;
    return radial(c->st, c->j, h, &dG);
}

/* delta_h at node j: Newton from the previous gap (continuation of the same equilibrium branch) with a
 * step limit and downhill steps where the radial energy is not convex; bracketed Brent (GSL) if Newton
 * fails. */
static tn_status solve_gap(state *st, int j)
{
    double h = 2.0 * st->gap[j] - st->gap_prev[j], dG; /* linear predictor from the last two steps */
    st->gap_prev[j] = st->gap[j];
    for (int it = 0; it < 60; it++) {
        double G = radial(st, j, h, &dG);
        double step = dG > 0 ? -G / dG : (G > 0 ? -0.05 : 0.05);
        if (step > 0.1) step = 0.1;
        if (step < -0.1) step = -0.1;
        if (h + step < 0.3 * st->p->vdw.gap0) step = 0.5 * (0.3 * st->p->vdw.gap0 - h) + 0.0;
        h += step;
        if (fabs(step) < 1e-7 && dG > 0) { /* quadratic convergence: the error after this step is ~1e-14 A */
            st->gap[j] = h;
            return TN_OK;
        }
    }
    /* Brent on a bracket grown around the previous gap */
    radial_ctx c = {st, j};
    gsl_function f = {radial_f, &c};
    double lo = st->gap[j] - 0.05, hi = st->gap[j] + 0.05;
    for (int k = 0; k < 40 && radial_f(lo, &c) * radial_f(hi, &c) > 0; k++) {
        lo = fmax(0.3 * st->p->vdw.gap0, lo - 0.05 * (k + 1));
        hi += 0.05 * (k + 1);
    }
    if (radial_f(lo, &c) * radial_f(hi, &c) > 0)
        return tn_error(TN_ERR_NUMERIC, "bundle model: no radial equilibrium near gap %g A at Z = %g A", st->gap[j],
                        j * st->p->length / st->M);
    gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    if (!s) return tn_error(TN_ERR_NOMEM, "root solver");
    gsl_root_fsolver_set(s, &f, lo, hi);
    int status = GSL_CONTINUE;
    for (int it = 0; it < 200 && status == GSL_CONTINUE; it++) {
        gsl_root_fsolver_iterate(s);
        status = gsl_root_test_interval(gsl_root_fsolver_x_lower(s), gsl_root_fsolver_x_upper(s), 1e-12, 0);
    }
    st->gap[j] = gsl_root_fsolver_root(s);
    gsl_root_fsolver_free(s);
    return TN_OK;
}

/* Gaps, breaking, and the axial forces F_1z, F_2z (per unit length) -> accelerations. */
static tn_status forces(state *st)
{
    const tn_bundle_model_params *p = st->p;
    const int M = st->M;
    if (!p->constant_gap)
        for (int j = 0; j < M; j++) TN_TRY(solve_gap(st, j));
    double rh, rhh, rz, d1;
    for (int i = 0; i < M; i++) st->f1z[i] = st->a2[i] = 0.0;
    for (int k = 0; k < st->nf; k++) {
        const family *f = &st->f[k];
        for (int i = 0; i < M; i++) {
            int j = wrap(i + f->s, M);
            unsigned char *b12 = &st->broken12[k * M + i], *b22 = &st->broken22[k * M + i];
            if (!*b12) {
                double r = bond(&p->cl, p->radius, st->gap[j], st->u2[j] + f->beta - st->u1[i], &rh, &rhh, &rz);
                if (r >= p->cl.r_cut) {
                    *b12 = 1;
                    st->n_broken12++;
                } else {
                    tn_cl_potential(&p->cl, r, &d1);
                    st->f1z[i] += 6 * f->w12 * d1 * rz; /* -dE/du1, E = 6 w12 phi, d(dz)/du1 = -1 */
                    st->a2[j] -= f->w12 * d1 * rz;      /* per surrounding tube */
                }
            }
            if (!*b22) {
                double r = bond(&p->cl, p->radius, st->gap[j], st->u2[j] + f->beta - st->u2[i], &rh, &rhh, &rz);
                if (r >= p->cl.r_cut) *b22 = 1;
                else {
                    tn_cl_potential(&p->cl, r, &d1);
                    st->a2[i] += f->w22 * d1 * rz;
                    st->a2[j] -= f->w22 * d1 * rz;
                }
            }
        }
    }
    const double c = TN_FTM2V / p->rho, k = p->k_str / (st->p->length / M) / (st->p->length / M);
    for (int i = 0; i < M; i++) {
        int l = wrap(i - 1, M), r = wrap(i + 1, M);
        double lap1 = k * (st->u1[r] - 2 * st->u1[i] + st->u1[l]), lap2 = k * (st->u2[r] - 2 * st->u2[i] + st->u2[l]);
        st->a1[i] = c * (lap1 + st->f1z[i]);
        st->a2[i] = c * (lap2 + st->a2[i]);
    }
    return TN_OK;
}

static double total_axial_force(const state *st)
{
    double s = 0;
    for (int i = 0; i < st->M; i++) s += st->f1z[i];
    return s * st->p->length / st->M; /* periodic trapezoid = rectangle rule, Eq. 2.30 */
}

static double mean_gap(const state *st)
{
    double s = 0;
    for (int i = 0; i < st->M; i++) s += st->gap[i];
    return s / st->M;
}

/* Energy: stretching + CLs + vdW of the central tube and six surrounding tubes, per bundle [eV]. */
static double bundle_energy(const state *st)
{
    const tn_bundle_model_params *p = st->p;
    const int M = st->M;
    const double dZ = p->length / M;
    double e = 0, rh, rhh, rz, d1, d2;
    for (int i = 0; i < M; i++) {
        int r = wrap(i + 1, M);
        double s1 = (st->u1[r] - st->u1[i]) / dZ, s2 = (st->u2[r] - st->u2[i]) / dZ;
        e += 0.5 * p->k_str * dZ * (s1 * s1 + 6 * s2 * s2);
        e += dZ * 12 * tn_vdw_density_eval(&p->vdw, st->gap[i], &d1, &d2);
        for (int k = 0; k < st->nf; k++) {
            const family *f = &st->f[k];
            int j = wrap(i + f->s, M);
            if (!st->broken12[k * M + i])
                e += dZ * 6 * f->w12 * tn_cl_potential(&p->cl, bond(&p->cl, p->radius, st->gap[j], st->u2[j] + f->beta - st->u1[i], &rh, &rhh, &rz), NULL);
            if (!st->broken22[k * M + i])
                e += dZ * 6 * f->w22 * tn_cl_potential(&p->cl, bond(&p->cl, p->radius, st->gap[j], st->u2[j] + f->beta - st->u2[i], &rh, &rhh, &rz), NULL);
        }
    }
    return e;
}

static void state_free(state *st)
{
    free(st->u1);
    free(st->broken12);
}

tn_status tn_bundle_model_run(const tn_bundle_model_params *p, tn_pullout_curve *curve, tn_bundle_model_info *info)
{
    memset(curve, 0, sizeof *curve);
    if (!(p->length > 0 && p->dZ > 0 && p->k_str > 0 && p->rho > 0 && p->radius > 0 && p->velocity > 0 &&
          p->distance > 0 && p->sample_dz > 0 && p->n0 >= 0 && p->n1 >= 0 && p->tilt >= 0))
        return tn_error(TN_ERR_INPUT, "bundle model: length %g, dZ %g, velocity %g, distance %g, sample spacing %g A "
                                      "must be positive, n0 %g, n1 %g, tilt %g >= 0",
                        p->length, p->dZ, p->velocity, p->distance, p->sample_dz, p->n0, p->n1, p->tilt);
    if (!(p->vdw.n > p->vdw.m && p->vdw.m > 0 && p->vdw.eps > 0 && p->vdw.gap0 > 0))
        return tn_error(TN_ERR_INPUT, "bundle model: vdW density needs 0 < m < n, eps > 0, gap > 0");
    state st;
    memset(&st, 0, sizeof st);
    st.p = p;
    st.M = (int)lround(p->length / p->dZ);
    if (st.M < 4) return tn_error(TN_ERR_INPUT, "bundle model: L_T %g A holds fewer than 4 grid cells of %g A", p->length, p->dZ);
    const int M = st.M;
    const double dZ = p->length / M;
    int s = (int)lround(p->tilt / dZ);
    if (p->tilt > 0 && fabs(p->tilt - s * dZ) > 0.01 * dZ) { /* the tilted families sit on grid nodes */
        double suggest = 0;
        for (int k = 1; k <= 64 && !suggest; k++) {
            int m = (int)lround(p->length / (p->tilt / k));
            if (m >= 4 && p->length / m <= p->dZ * 1.0001 && fabs(p->tilt - k * p->length / m) <= 0.01 * p->length / m)
                suggest = p->length / m;
        }
        return tn_error(TN_ERR_INPUT,
                        "bundle model: the tilt b = %g A is not a multiple of the grid spacing %g A (L_T / %d): the CLs "
                        "would sit at %g A; %s%.6g A",
                        p->tilt, dZ, M, s * dZ, suggest ? "a grid that holds b: --dZ " : "choose --dZ so that b / dZ and L_T / dZ are integers, e.g. ",
                        suggest ? suggest : p->tilt / ceil(p->tilt / dZ));
    }
    if (s == 0) {
        st.nf = 1;
        st.f[0] = (family){0, 0.0, p->n0 / 6, p->n1 / 6};
    } else {
        st.nf = 2;
        st.f[0] = (family){s, s * dZ, p->n0 / 12, p->n1 / 12};
        st.f[1] = (family){-s, -s * dZ, p->n0 / 12, p->n1 / 12};
    }
    double *mem = calloc((size_t)M * 9, sizeof(double));
    unsigned char *flags = calloc((size_t)M * 4, 1);
    if (!mem || !flags) {
        free(mem);
        free(flags);
        return tn_error(TN_ERR_NOMEM, "bundle model grid");
    }
    st.u1 = mem, st.u2 = mem + M, st.v1 = mem + 2 * M, st.v2 = mem + 3 * M, st.a1 = mem + 4 * M, st.a2 = mem + 5 * M;
    st.gap = mem + 6 * M, st.f1z = mem + 7 * M, st.gap_prev = mem + 8 * M;
    st.broken12 = flags, st.broken22 = flags + 2 * M;
    for (int i = 0; i < M; i++) st.gap[i] = st.gap_prev[i] = p->vdw.gap0;

    const double c = sqrt(p->k_str * TN_FTM2V / p->rho); /* axial sound speed [A/ps] */
    const double dt = p->dt > 0 ? p->dt : 0.8 * dZ / c; /* Courant number 0.8 (limit 1 for the wave equation) */
    curve->area = 2.0 * TN_PI * p->radius * p->length * p->theta_deg / 30.0;
    const double to_gpa = TN_EVA3_GPA / curve->area;
    const double t_start = tn_wall_time();
    tn_status status = forces(&st);
    double f0 = total_axial_force(&st);
    tn_pullout_point pt = {0.0, -f0 * to_gpa, f0, 0.0, mean_gap(&st), 0.0, 0.0, bundle_energy(&st)};
    if (status == TN_OK) {
        curve->relaxed_gap = pt.gap;
        curve->crosslinks = (long)lround(p->n0 * p->length);
        status = tn_reserve((void **)&curve->points, &curve->cap, 1, sizeof *curve->points, "bundle curve");
    }
    if (status == TN_OK) curve->points[curve->n++] = pt;
    const long steps_per_point = (long)fmax(1.0, round(p->sample_dz / (p->velocity * dt)));
    const long n_points = (long)ceil(p->distance / (p->velocity * dt * steps_per_point));
    long step = 0;
    double s_max = pt.stress;
    const long n12 = (long)st.nf * M;
    for (long q = 1; q <= n_points && status == TN_OK; q++) {
        double f_sum = 0;
        for (long k = 0; k < steps_per_point && status == TN_OK; k++) {
            /* velocity Verlet; node 0 (Z = 0 = L_T) prescribed: u1 = V_p t, u2 = 0 (Eqs. 2.32-2.33) */
            for (int i = 1; i < M; i++) {
                st.v1[i] += 0.5 * dt * st.a1[i];
                st.v2[i] += 0.5 * dt * st.a2[i];
                st.u1[i] += dt * st.v1[i];
                st.u2[i] += dt * st.v2[i];
            }
            step++;
            st.u1[0] = p->velocity * dt * step;
            st.v1[0] = p->velocity;
            status = forces(&st);
            for (int i = 1; i < M; i++) {
                st.v1[i] += 0.5 * dt * st.a1[i];
                st.v2[i] += 0.5 * dt * st.a2[i];
            }
            f_sum += total_axial_force(&st);
        }
        if (status != TN_OK) break;
        double f = f_sum / steps_per_point;
        pt = (tn_pullout_point){p->velocity * dt * (step - 0.5 * (steps_per_point - 1)),
                                -f * to_gpa,
                                f,
                                (double)st.n_broken12 / n12,
                                mean_gap(&st),
                                step * dt,
                                0.0,
                                bundle_energy(&st)};
        status = tn_reserve((void **)&curve->points, &curve->cap, (size_t)curve->n + 1, sizeof *curve->points, "bundle curve");
        if (status != TN_OK) break;
        curve->points[curve->n++] = pt;
        if (pt.stress > s_max) s_max = pt.stress;
        if (st.n_broken12 == n12 && pt.dz > 0.3 + curve->points[0].dz && fabs(pt.stress) < 1e-9 * fmax(s_max, 1e-30))
            break; /* every centre-surround CL is gone: nothing more happens */
        if (p->stop_below > 0 && pt.stress < p->stop_below * s_max && s_max > 0) break;
    }
    if (info) {
        info->nodes = M;
        info->dZ = dZ;
        info->dt = dt;
        info->tilt = s * dZ;
        info->steps = step;
        info->initial_gap = curve->n ? curve->points[0].gap : NAN;
        info->wall_s = tn_wall_time() - t_start;
    }
    state_free(&st);
    if (status != TN_OK) tn_pullout_curve_destroy(curve);
    return status;
}
