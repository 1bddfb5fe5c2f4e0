/* The bundle model of the pullout test (Section 2.2.2) and the fit of CL parameters (Section 2.2.3):
 * the vdW density of Eq. 2.25, Table 2.1 reproduced with the Table 2.2 presets, convergence in the grid
 * and the pullout velocity, the work-energy balance of the pull, the constant-gap variant, and the fit
 * recovering the presets from the Table 2.1 targets. "full" adds the fits of the other three presets. */
#include "bundle/fit.h"
#include "model/crosslinks.h"
#include "core/constants.h"
#include "core/error.h"
#include "tn_test.h"
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

static void test_vdw_density(void)
{
    tn_vdw_density v = tn_vdw_density_26_0();
    double d1, d2;
    CHECK_CLOSE(tn_vdw_density_eval(&v, v.gap0, &d1, &d2), -v.eps, 1e-14, 0);
    CHECK(fabs(d1) < 1e-14, "u'(dh0) = %g", d1);
    CHECK_CLOSE(d2, 0.4585, 3e-3, 0); /* K_vdW of Section 2.2.2 */
    double u_star = tn_vdw_density_eval(&v, 2.686, &d1, &d2);
    CHECK(fabs(u_star) < 2e-3 * v.eps, "u(dh* = 2.686 A) = %g eV/A", u_star);
    double worst = 0;
    for (double h = 2.2; h < 6.0; h += 0.173) {
        double a1, a2, b1, b2;
        tn_vdw_density_eval(&v, h, &d1, &d2);
        double up = tn_vdw_density_eval(&v, h + 1e-5, &a1, &a2), um = tn_vdw_density_eval(&v, h - 1e-5, &b1, &b2);
        worst = fmax(worst, fabs((up - um) / 2e-5 - d1) / (fabs(d1) + 1e-3));
        worst = fmax(worst, fabs((a1 - b1) / 2e-5 - d2) / (fabs(d2) + 1e-3));
    }
    CHECK(worst < 1e-6, "u', u'' vs differences: %g", worst);
    /* m and n back from the zero gap and the stiffness */
    tn_vdw_density fit;
    REQUIRE_OK(tn_vdw_density_fit(0.123, 3.15, 2.686, 0.4585, &fit));
    printf("  Eq. 2.25 from (eps, dh0, dh*, K) of Section 2.2.2: m = %.4f, n = %.4f (printed 3.94, 9.4)\n", fit.m, fit.n);
    CHECK_CLOSE(fit.m, 3.94, 0.01, 0);
    CHECK_CLOSE(fit.n, 9.4, 0.01, 0);
    CHECK(tn_vdw_density_fit(0.123, 3.15, 3.2, 0.4585, &fit) == TN_ERR_INPUT, "zero gap above the equilibrium refused");
}

static tn_bundle_model_params preset(const char *name, double n0, double n1)
{
    tn_bundle_model_params p;
    REQUIRE_OK(tn_bundle_model_default(26, 0, &p));
    REQUIRE_OK(tn_cl_preset(name, &p.cl));
    p.n0 = n0, p.n1 = n1;
    return p;
}

static void analyze(const tn_bundle_model_params *p, tn_pullout_curve *c, tn_pullout_summary *s, tn_bundle_model_info *info)
{
    REQUIRE_OK(tn_bundle_model_run(p, c, info));
    REQUIRE_OK(tn_pullout_analyze(c, p->vdw.gap0, 0.2, 0.1, s));
}

/* Table 2.1 (atomistic, Ref. 77) with the presets of Table 2.2: S_p,max and dz_max within 3 %, E_p (secant
 * over the first 0.1 A) within 8 %. */
static void test_table_2_1(void)
{
    struct { const char *name; double n0, n1, E_p, S_max, dz_max; } cases[4] = {
        {"PL_1", 0.12, 0.55, 7.19, 2.98, 0.92}, {"PL_2", 0.12, 0.55, 7.19, 2.98, 0.92},
        {"PH_1", 0.49, 0.8, 11.0, 6.4, 3.45},   {"PH_2", 0.49, 0.8, 11.0, 6.4, 3.45}};
    for (int k = 0; k < 4; k++) {
        tn_bundle_model_params p = preset(cases[k].name, cases[k].n0, cases[k].n1);
        tn_pullout_curve c;
        tn_pullout_summary s;
        tn_bundle_model_info info;
        analyze(&p, &c, &s, &info);
        printf("  %s: E_p %.3f GPa (slope at 0: %.3f), S_p,max %.3f GPa, dz_max %.3f A (Table 2.1: %.3g, %.3g, %.3g); "
               "gap at rest %.4f A; %d nodes, %ld steps, %.2f s\n",
               cases[k].name, s.stiffness, s.stiffness_at_zero, s.max_stress, s.dz_at_max, cases[k].E_p, cases[k].S_max,
               cases[k].dz_max, info.initial_gap, info.nodes, info.steps, info.wall_s);
        CHECK_CLOSE(s.stiffness, cases[k].E_p, 0.08, 0);
        CHECK_CLOSE(s.max_stress, cases[k].S_max, 0.03, 0);
        CHECK_CLOSE(s.dz_at_max, cases[k].dz_max, 0.03, 0);
        CHECK(c.points[c.n - 1].broken_fraction == 1.0, "every CL broke by the end");
        /* work of the pull = change of the bundle's potential energy up to the maximum (quasi-static) */
        double work = 0;
        int i = 1;
        for (; i < c.n && c.points[i].dz <= s.dz_at_max; i++)
            work += 0.5 * (c.points[i].stress + c.points[i - 1].stress) * (c.points[i].dz - c.points[i - 1].dz);
        /* the energy of a point is that at the end of its averaging interval, half an interval past its dz */
        work += c.points[i - 1].stress * 0.5 * (c.points[i].dz - c.points[i - 1].dz);
        work *= c.area / TN_EVA3_GPA;
        double de = c.points[i - 1].potential - c.points[0].potential;
        CHECK_CLOSE(de, work, 2e-3, 0);
        tn_pullout_curve_destroy(&c);
    }
}

static void test_convergence_and_gap(void)
{
    tn_bundle_model_params p = preset("PH_2", 0.49, 0.8);
    tn_pullout_curve c;
    tn_pullout_summary a, b, g;
    tn_bundle_model_info info;
    analyze(&p, &c, &a, &info);
    tn_pullout_curve_destroy(&c);
    p.dZ *= 0.5;
    p.velocity *= 0.5;
    analyze(&p, &c, &b, &info);
    tn_pullout_curve_destroy(&c);
    printf("  halving dZ and V_p: E_p %.4f -> %.4f GPa, S_p,max %.4f -> %.4f GPa, dz_max %.4f -> %.4f A\n", a.stiffness,
           b.stiffness, a.max_stress, b.max_stress, a.dz_at_max, b.dz_at_max);
    CHECK_CLOSE(b.stiffness, a.stiffness, 0.01, 0);
    CHECK_CLOSE(b.max_stress, a.max_stress, 0.01, 0);
    CHECK_CLOSE(b.dz_at_max, a.dz_at_max, 0.01, 0);
    /* constant gap (thin curves of Figure 2.7): the gap stays delta_h0, the response changes strongly */
    p = preset("PH_2", 0.49, 0.8);
    p.constant_gap = 1;
    analyze(&p, &c, &g, &info);
    int constant = 1;
    for (int i = 0; i < c.n; i++) constant &= fabs(c.points[i].gap - p.vdw.gap0) < 1e-12;
    printf("  constant gap: E_p %.4f GPa, S_p,max %.4f GPa at %.4f A\n", g.stiffness, g.max_stress, g.dz_at_max);
    CHECK(constant, "gap held at delta_h0");
    CHECK(fabs(g.max_stress / a.max_stress - 1) > 0.05 || fabs(g.dz_at_max / a.dz_at_max - 1) > 0.05,
          "the variable gap matters (Section 2.2.3)");
    tn_pullout_curve_destroy(&c);
    /* tilted CLs (Eqs. 2.40-2.41): b on the grid; the rest length l0 = sqrt(dh0^2 + gamma b^2) > dh0 */
    p = preset("PH_2", 0.49, 0.8);
    p.tilt = 1.0;
    analyze(&p, &c, &g, &info);
    printf("  tilted CLs, b = %.3f A: E_p %.4f GPa, S_p,max %.4f GPa at %.4f A\n", info.tilt, g.stiffness, g.max_stress,
           g.dz_at_max);
    CHECK(info.tilt > 0.9 && g.max_stress > 0 && fabs(g.max_stress / a.max_stress - 1) > 1e-3, "tilted run");
    tn_pullout_curve_destroy(&c);
}

/* The fit is the same at one thread and at two (its starts run in parallel). */
static void check_thread_independent(const tn_fit_options *o, const tn_pullout_targets *t, const tn_fit_result *r)
{
#ifdef _OPENMP
    const int threads = omp_get_max_threads();
    tn_fit_result other;
    omp_set_num_threads(threads == 1 ? 2 : 1);
    REQUIRE_OK(tn_fit_cl(o, t, &other));
    omp_set_num_threads(threads);
    CHECK(other.start == r->start && memcmp(&other.cl, &r->cl, sizeof r->cl) == 0 &&
              memcmp(other.residual, r->residual, sizeof r->residual) == 0,
          "fit at %d and %d threads: start %d / %d, r0 %.17g / %.17g", threads, threads == 1 ? 2 : 1, r->start,
          other.start, r->cl.r0, other.cl.r0);
#else
    (void)o, (void)t, (void)r;
#endif
}

/* From a start away from the presets, the fit recovers the Table 2.2 parameters from the Table 2.1
 * targets within 10 % per parameter. */
static void fit_case(const char *name, tn_gbm gbm, double a, double n0, double n1, double E, double S, double dz,
                     int check_threads)
{
    tn_fit_options o;
    tn_fit_default_options(&o);
    REQUIRE_OK(tn_bundle_model_default(26, 0, &o.model));
    o.model.n0 = n0, o.model.n1 = n1;
    o.model.cl.gbm = gbm;
    o.model.cl.a = a;
    o.model.cl.r0 = 2.0, o.model.cl.eps0 = 10.0, o.model.cl.gamma = 2.0;
    tn_pullout_targets t = {E, S, dz};
    tn_fit_result r;
    REQUIRE_OK(tn_fit_cl(&o, &t, &r));
    tn_cl_params ref;
    REQUIRE_OK(tn_cl_preset(name, &ref));
    printf("  fit to Table 2.1 (%s GBM, a = %g): r0 %.4f A, eps0 %.4f eV, gamma %.4f; %s: %.4g, %.4g, %.4g; residuals "
           "%.1e %.1e %.1e; %ld solves\n",
           gbm == TN_GBM_SURFACE ? "S-S" : "C-C", a, r.cl.r0, r.cl.eps0, r.cl.gamma, name, ref.r0, ref.eps0, ref.gamma,
           r.residual[0], r.residual[1], r.residual[2], r.evaluations);
    CHECK(r.converged, "%s fit converged", name);
    CHECK_CLOSE(r.cl.r0, ref.r0, 0.10, 0);
    CHECK_CLOSE(r.cl.eps0, ref.eps0, 0.10, 0);
    CHECK_CLOSE(r.cl.gamma, ref.gamma, 0.10, 0);
    if (check_threads) check_thread_independent(&o, &t, &r);
}

static void test_no_solution(void)
{
    /* a stiffness far beyond what any CL of this density and a can give: reported, not hidden */
    tn_fit_options o;
    tn_fit_default_options(&o);
    o.n_starts = 2;
    o.max_iterations = 8;
    REQUIRE_OK(tn_bundle_model_default(26, 0, &o.model));
    o.model.n0 = 0.12, o.model.n1 = 0.55;
    o.model.cl.a = 5.0;
    tn_pullout_targets t = {500.0, 2.98, 0.92};
    tn_fit_result r;
    REQUIRE_OK(tn_fit_cl(&o, &t, &r));
    CHECK(!r.converged, "E_p = 500 GPa with S_p,max 2.98 GPa at 0.92 A is not reachable (residuals %g %g %g)",
          r.residual[0], r.residual[1], r.residual[2]);
    check_thread_independent(&o, &t, &r); /* no start reaches: the smallest residual of all */
}

int main(int argc, char **argv)
{
    int full = argc > 1 && strcmp(argv[1], "full") == 0;
    test_vdw_density();
    test_table_2_1();
    test_convergence_and_gap();
    fit_case("PH_2", TN_GBM_SURFACE, 1.3, 0.49, 0.8, 11.0, 6.4, 3.45, full);
    test_no_solution();
    if (full) {
        fit_case("PH_1", TN_GBM_CENTER, 1.3, 0.49, 0.8, 11.0, 6.4, 3.45, 0);
        fit_case("PL_2", TN_GBM_SURFACE, 5.0, 0.12, 0.55, 7.19, 2.98, 0.92, 0);
        fit_case("PL_1", TN_GBM_CENTER, 5.0, 0.12, 0.55, 7.19, 2.98, 0.92, 0);
    }
    return tn_test_report("test_bundle_model");
}
