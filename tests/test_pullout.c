/* The seven-tube bundle and the mesoscopic pullout test (Section 2.2.5): bundle geometry and CL
 * distributions (regular / random, eps_S = eps0 n0 / n_S), prescribed-velocity drive, the stress of an
 * axially rigid bundle against the closed form of the CL layer, and a full pull to CL breaking. */
#include "io/tpm_cache.h"
#include "sample/bundle.h"
#include "bundle/bundle_model.h"
#include "core/constants.h"
#include "core/error.h"
#include "ff/crosslink_bond.h"
#include "experiments/pullout.h"
#include "ff/crosslink.h"
#include "ff/standard.h"
#include "ff/vdw_tpm.h"
#include "tn_test.h"
#include <stdlib.h>
#include <string.h>

static tn_tpm_table table;
static double gap0;

static tn_bundle_options bundle_options(double length, double dl, tn_cl_distribution dist)
{
    tn_bundle_options b = {.n1 = 26, .n2 = 0, .length = length, .segment_length = dl, .gap = gap0, .cl_name = "PH_2",
                           .n0 = 0.3, .n1_density = 0.3, .distribution = dist, .seed = 7};
    REQUIRE_OK(tn_cl_preset("PH_2", &b.cl));
    return b;
}

static void build(tn_system *sys, const tn_bundle_options *b, tn_bundle_report *rep)
{
    tn_box empty = {0};
    tn_system_init(sys, &empty);
    REQUIRE_OK(tn_bundle_build(sys, b, rep));
}

static void test_bundle(void)
{
    tn_system sys;
    tn_bundle_report rep;
    tn_bundle_options b = bundle_options(120.0, 5.0, TN_CL_REGULAR);
    build(&sys, &b, &rep);
    CHECK(sys.n_tubes == 7 && rep.segments_per_tube == 24, "%d tubes, %d segments", sys.n_tubes, rep.segments_per_tube);
    CHECK(sys.box.periodic[2] && !sys.box.periodic[0] && sys.box.length[2] == 120.0, "box");
    for (int t = 0; t < 7; t++) CHECK(sys.tubes[t].closed, "tube %d closed", t);
    /* n_S = 6 / Delta l_S = 1.2 / A: eps_S = 19.2 eV * 0.3 / 1.2 */
    CHECK_CLOSE(rep.n_s, 1.2, 1e-12, 0);
    CHECK_CLOSE(rep.eps_centre, 4.8, 1e-12, 0);
    CHECK_CLOSE(sys.crosslinks.params[0].eps0, 4.8, 1e-12, 0);
    CHECK(rep.crosslinks_centre == 6 * 24 && rep.crosslinks_surround == 6 * 24, "%ld %ld CLs", rep.crosslinks_centre,
          rep.crosslinks_surround);
    /* every surface gap between neighbours is delta_h0, every regular CL has the length of the gap */
    double R = sys.types[0].radius;
    for (int j = 1; j <= 6; j++) {
        int a = sys.tubes[0].first_node, c = sys.tubes[j].first_node, d = sys.tubes[j % 6 + 1].first_node;
        CHECK_CLOSE(hypot(sys.pos[c][0] - sys.pos[a][0], sys.pos[c][1] - sys.pos[a][1]) - 2 * R, gap0, 1e-12, 1e-12);
        CHECK_CLOSE(hypot(sys.pos[c][0] - sys.pos[d][0], sys.pos[c][1] - sys.pos[d][1]) - 2 * R, gap0, 1e-12, 1e-12);
    }
    double rmin = 1e9, rmax = 0;
    for (int m = 0; m < sys.crosslinks.n; m++) {
        double r = tn_crosslink_length(&sys, m);
        rmin = fmin(rmin, r), rmax = fmax(rmax, r);
    }
    CHECK_CLOSE(rmin, gap0, 1e-9, 0);
    CHECK_CLOSE(rmax, gap0, 1e-9, 0);
    tn_system_destroy(&sys);

    /* random: as many CLs, both ends at one z, t uniform; deterministic for a seed */
    b = bundle_options(120.0, 5.0, TN_CL_RANDOM);
    tn_system s1, s2, s3;
    build(&s1, &b, &rep);
    build(&s2, &b, &rep);
    b.seed = 8;
    build(&s3, &b, &rep);
    CHECK(s1.crosslinks.n == 2 * 6 * 24, "%d random CLs", s1.crosslinks.n);
    int same = 1, differ = 0, same_z = 1;
    double tmean = 0;
    for (int m = 0; m < s1.crosslinks.n; m++) {
        const tn_crosslink *x = &s1.crosslinks.items[m], *y = &s2.crosslinks.items[m], *z = &s3.crosslinks.items[m];
        same &= x->t1 == y->t1 && x->seg1_gid == y->seg1_gid && x->seg2_gid == y->seg2_gid;
        differ |= x->t1 != z->t1;
        int i = tn_system_local_index(&s1, x->seg1_gid), k = tn_system_local_index(&s1, x->seg2_gid);
        same_z &= x->t1 == x->t2 && s1.k[i] == s1.k[k];
        tmean += x->t1 / s1.crosslinks.n;
    }
    CHECK(same && differ && same_z, "random CLs: same seed same %d, other seed differs %d, one z per CL %d", same, differ,
          same_z);
    CHECK(fabs(tmean - 0.5) < 0.06, "mean t of %d uniform draws = %g", s1.crosslinks.n, tmean);
    tn_system_destroy(&s1);
    tn_system_destroy(&s2);
    tn_system_destroy(&s3);

    b = bundle_options(10.0, 5.0, TN_CL_REGULAR);
    tn_system bad;
    tn_box empty = {0};
    tn_system_init(&bad, &empty);
    CHECK(tn_bundle_build(&bad, &b, &rep) == TN_ERR_INPUT, "2 segments per ring refused");
    tn_system_destroy(&bad);
}

typedef struct {
    tn_forcefield ff;
    tn_neigh nl;
    tn_md md;
} rig;

static void rig_init(rig *r, tn_system *sys, double temperature)
{
    tn_ff_options opt = tn_ff_default_options();
    opt.tpm_table = &table;
    tn_forcefield_init(&r->ff);
    REQUIRE_OK(tn_forcefield_standard(&r->ff, &opt));
    REQUIRE_OK(tn_neigh_init(&r->nl, tn_vdw_tpm_list_cutoff(&table, sys), 2.0, TN_TPM_OWN_TUBE_EXCLUSION));
    tn_md_params mp = tn_md_default_params();
    mp.dt = tn_md_recommended_dt(sys);
    mp.thermostat = 1;
    mp.target_temperature = temperature;
    mp.tau = 1.0;
    REQUIRE_OK(tn_md_init(&r->md, &mp, &r->ff, &r->nl));
}

static void rig_destroy(rig *r)
{
    tn_forcefield_destroy(&r->ff);
    tn_neigh_destroy(&r->nl);
}

/* Builds the bundle, pulls at temperature T and analyses the curve over [0, fit] (secant over half of
 * it); sys stays for the caller's checks. */
static void pull(const tn_bundle_options *b, double temperature, const tn_pullout_options *po, double fit,
                 tn_system *sys, tn_bundle_report *rep, tn_pullout_curve *curve, tn_pullout_summary *s)
{
    build(sys, b, rep);
    rig r;
    rig_init(&r, sys, temperature);
    REQUIRE_OK(tn_pullout_run(sys, &r.md, po, curve, NULL, NULL));
    REQUIRE_OK(tn_pullout_analyze(curve, gap0, fit, 0.5 * fit, s));
    rig_destroy(&r);
}

/* Axially rigid tubes at T = 0: dS_p/d(dz) at 0 is the CL layer's alone. For the S-S GBM and parallel
 * tubes r^2 = dh^2 + gamma dz^2 (Eqs. 2.38, 2.49), so each CL adds phi'(r) gamma / r to dF_p/d(dz),
 * exactly at dz = 0 (the radial relaxation is of second order). */
static void test_rigid_stiffness(void)
{
    tn_system sys;
    tn_bundle_report rep;
    tn_bundle_options b = bundle_options(120.0, 20.0, TN_CL_REGULAR);
    tn_pullout_options po = tn_pullout_default_options();
    po.rigid = 1;
    po.distance = 0.25;
    po.relax_time = 30.0;
    tn_pullout_curve curve;
    tn_pullout_summary s;
    /* a quadratic fit over [0, L] misses the cubic term by ~0.6 c3 L^2: 0.1 A keeps it below 1e-3 */
    pull(&b, 0.0, &po, 0.1, &sys, &rep, &curve, &s);
    /* the relaxed CL length (all centre CLs alike by symmetry) */
    double rl = tn_crosslink_length(&sys, 0), dphi;
    const tn_cl_params *p = &sys.crosslinks.params[0];
    /* r at dz = 0.25 A: r^2 = r0^2 + gamma dz^2 (to the radial relaxation) */
    double r_relaxed = sqrt(fmax(rl * rl - p->gamma * 0.25 * 0.25, 0.0));
    CHECK_CLOSE(curve.relaxed_gap, r_relaxed, 2e-3, 0);
    tn_cl_potential(p, curve.relaxed_gap, &dphi);
    double slope = rep.crosslinks_centre * dphi * p->gamma / curve.relaxed_gap; /* eV/A^2 */
    double expected = gap0 * slope / curve.area * TN_EVA3_GPA;
    printf("  rigid bundle: relaxed gap %.4f A (delta_h0 %.4f), E_p = %.4f GPa, closed form %.4f GPa\n",
           curve.relaxed_gap, gap0, s.stiffness_at_zero, expected);
    CHECK_CLOSE(s.stiffness_at_zero, expected, 1.5e-3, 0);
    CHECK(curve.relaxed_gap < gap0 - 0.2, "the CLs pull the tubes together: gap %g", curve.relaxed_gap);
    tn_pullout_curve_destroy(&curve);
    tn_system_destroy(&sys);
}

/* The full pull at 1 K: elastic rise, maximum, all CLs of the central tube broken exactly once, no
 * friction after (smooth tubes), the surround-surround CLs never sheared; shear lag lowers E_p. */
static void test_pull_to_break(void)
{
    tn_system sys;
    tn_bundle_report rep;
    tn_bundle_options b = bundle_options(120.0, 20.0, TN_CL_REGULAR);
    tn_pullout_options po = tn_pullout_default_options();
    po.distance = 5.0;
    tn_pullout_curve curve;
    tn_pullout_summary s;
    pull(&b, 1.0, &po, 0.2, &sys, &rep, &curve, &s);
    printf("  flexible bundle, 12 nm, 2 nm segments: E_p = %.4f GPa (slope at 0: %.4f), S_p,max = %.4f GPa at %.3f A, "
           "broken %.2f\n",
           s.stiffness, s.stiffness_at_zero, s.max_stress, s.dz_at_max, s.final_broken_fraction);
    CHECK(s.stiffness > 2.0 && s.stiffness < 7.4, "E_p %g GPa: below the rigid bundle's, above half of it", s.stiffness);
    CHECK_CLOSE(s.stiffness_at_zero, s.stiffness, 0.05, 0);
    CHECK(s.dz_at_max > 2.0 && s.dz_at_max < 4.5, "dz_max %g A", s.dz_at_max);
    CHECK(s.max_stress > 1.0, "S_p,max %g GPa", s.max_stress);
    CHECK(s.final_broken_fraction == 1.0, "broken fraction %g", s.final_broken_fraction);
    CHECK(sys.crosslinks.n_broken == rep.crosslinks_centre, "%ld broken, %ld centre CLs", sys.crosslinks.n_broken,
          rep.crosslinks_centre);
    int surround_intact = 1;
    for (int m = 0; m < sys.crosslinks.n; m++) {
        const tn_crosslink *cl = &sys.crosslinks.items[m];
        int i = tn_system_local_index(&sys, cl->seg1_gid);
        if (sys.tube[i] != 0) surround_intact &= !cl->broken;
        else CHECK(cl->broken && cl->break_step > 0, "centre CL %d broken at step %ld", m, cl->break_step);
    }
    CHECK(surround_intact, "surround-surround CLs stay intact");
    CHECK(fabs(curve.points[curve.n - 1].stress) < 1e-3 * s.max_stress, "stress after the break %g GPa",
          curve.points[curve.n - 1].stress);
    /* monotonic elastic start */
    int rising = 1;
    for (int i = 1; i < curve.n && curve.points[i].dz < 1.5; i++) rising &= curve.points[i].stress > curve.points[i - 1].stress;
    CHECK(rising, "S_p rises over the first 1.5 A");
    double p[3];
    tn_system_momentum(&sys, p);
    double m_total = tn_system_total_mass(&sys);
    CHECK(fabs(p[0]) / m_total < 1e-6 && fabs(p[1]) / m_total < 1e-6, "no lateral drift: %g %g A/ps", p[0] / m_total,
          p[1] / m_total);
    tn_pullout_curve_destroy(&curve);
    tn_system_destroy(&sys);
}

/* The mesoscopic test against the bundle model (Section 2.2.5, Figure 2.12): L_T = 12 nm, n0 = n1 = 0.3 /A,
 * PH_2, 1 K; regular CLs at Delta l_S = 1 nm: E_p within 2 %, S_p,max within 3 %; random CLs at 2 nm: 10 %. */
static double meso_vs_bundle(void)
{
    tn_system sys;
    tn_bundle_report rep;
    tn_bundle_options b = bundle_options(120.0, 10.0, TN_CL_REGULAR);
    tn_pullout_options po = tn_pullout_default_options();
    po.distance = 4.6;
    tn_pullout_curve meso, bm;
    tn_pullout_summary sm, sb;
    pull(&b, 1.0, &po, 0.2, &sys, &rep, &meso, &sm);
    tn_bundle_model_params p;
    REQUIRE_OK(tn_bundle_model_default(26, 0, &p));
    p.length = 120.0, p.n0 = 0.3, p.n1 = 0.3;
    REQUIRE_OK(tn_cl_preset("PH_2", &p.cl));
    REQUIRE_OK(tn_bundle_model_run(&p, &bm, NULL));
    REQUIRE_OK(tn_pullout_analyze(&bm, p.vdw.gap0, 0.2, 0.1, &sb));
    printf("  12 nm bundle, regular CLs, 1 nm segments: mesoscopic E_p %.4f GPa, S_p,max %.4f GPa at %.3f A, gap %.4f A;"
           " bundle model %.4f GPa, %.4f GPa at %.3f A, gap %.4f A\n",
           sm.stiffness, sm.max_stress, sm.dz_at_max, meso.relaxed_gap, sb.stiffness, sb.max_stress, sb.dz_at_max,
           bm.relaxed_gap);
    CHECK_CLOSE(sm.stiffness, sb.stiffness, 0.02, 0);
    CHECK_CLOSE(sm.max_stress, sb.max_stress, 0.03, 0);
    CHECK_CLOSE(sm.dz_at_max, sb.dz_at_max, 0.05, 0);
    CHECK_CLOSE(meso.relaxed_gap, bm.relaxed_gap, 0.01, 0);
    tn_pullout_curve_destroy(&meso);
    tn_system_destroy(&sys);

    /* random CLs (one z per CL, 2 nm segments): within +-10 % of the bundle model (Figure 2.12b) */
    b = bundle_options(120.0, 20.0, TN_CL_RANDOM);
    b.seed = 1;
    pull(&b, 1.0, &po, 0.2, &sys, &rep, &meso, &sm);
    printf("  random CLs (seed 1), 2 nm segments: E_p %.4f GPa, S_p,max %.4f GPa at %.3f A\n", sm.stiffness, sm.max_stress,
           sm.dz_at_max);
    CHECK_CLOSE(sm.stiffness, sb.stiffness, 0.10, 0);
    CHECK_CLOSE(sm.max_stress, sb.max_stress, 0.10, 0);
    tn_pullout_curve_destroy(&meso);
    tn_pullout_curve_destroy(&bm);
    tn_system_destroy(&sys);
    return sm.stiffness;
}

int main(void)
{
    tn_tube_type tt;
    REQUIRE_OK(tn_tube_type_init(&tt, 26, 0));
    tn_tpm_params p = tn_tpm_default_params(tt.radius);
    char cache_dir[1024];
    REQUIRE_OK(tn_tpm_cache_load_or_build(&p, tn_tpm_cache_default_dir(cache_dir, sizeof cache_dir), &table, NULL, NULL, 0));
    gap0 = table.h_eq - 2 * tt.radius;
    test_bundle();
    test_rigid_stiffness();
    test_pull_to_break();
    meso_vs_bundle();
    tn_tpm_table_free(&table);
    return tn_test_report("test_pullout");
}
