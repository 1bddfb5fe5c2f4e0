/* Quasi-static tension (Section 4.1): releasing periodicity cuts exactly the crossing segments and
 * keeps the CLs of intact segments; parallel straight tubes spanning the sample between the clip layers
 * give E = N K_str / A (the tubes stretch in parallel), with both loading approaches; the analysis
 * recovers modulus, strength (quartic fit) and the elastic limit of a synthetic curve. */
#include "core/constants.h"
#include "core/error.h"
#include "analysis/percolation.h"
#include "experiments/deform.h"
#include "ff/standard.h"
#include "io/checkpoint.h"
#include "test_deform_stop.h"
#include "tn_test.h"
#include <string.h>
#include <unistd.h>

/* N rings along x through a periodic box, far apart (no vdW), CL-free */
static void rings(tn_system *sys, int nt)
{
    tn_box box;
    tn_box_set(&box, (double[3]){0, 0, 0}, (double[3]){1000, 400, 400}, (int[3]){1, 1, 1});
    tn_system_init(sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(sys, 10, 10, &type));
    double pos[50][3], l0[50];
    for (int t = 0; t < nt; t++) {
        for (int k = 0; k < 50; k++)
            pos[k][0] = 20.0 * k + 7.0 + 3.0 * t, pos[k][1] = 100 + 100 * (t % 2), pos[k][2] = 100 + 100 * (t / 2), l0[k] = 20.0;
        REQUIRE_OK(tn_system_add_tube_ex(sys, type, 50, (const double(*)[3])pos, NULL, NULL, l0, 1));
    }
}

static void test_release(void)
{
    tn_system in, out;
    rings(&in, 4);
    long cut;
    REQUIRE_OK(tn_release_periodicity(&in, 0, &out, &cut));
    CHECK(cut == 4 && out.n_tubes == 4 && out.n_nodes == 200, "one cut per ring: %ld cuts, %d tubes, %d nodes", cut,
          out.n_tubes, out.n_nodes);
    int open = 1;
    double xmin = 1e9, xmax = -1e9;
    for (int t = 0; t < out.n_tubes; t++) open &= !out.tubes[t].closed;
    for (int i = 0; i < out.n_nodes; i++) xmin = fmin(xmin, out.pos[i][0]), xmax = fmax(xmax, out.pos[i][0]);
    CHECK(open && !out.box.periodic[0] && out.box.periodic[1], "opened tubes, x no longer periodic");
    CHECK(xmin >= 0 && xmax < 1000 && xmax - xmin > 980, "pieces inside the box, spanning it: %g..%g", xmin, xmax);
    tn_system_destroy(&out);
    /* a CL on a surviving segment is kept, one on a cut segment dropped */
    tn_cl_params p;
    REQUIRE_OK(tn_cl_preset("SS_10_10", &p));
    int idx;
    REQUIRE_OK(tn_crosslinks_add_params(&in.crosslinks, "SS_10_10", &p, &idx));
    tn_crosslink keep = {.seg1_gid = in.gid[10], .seg2_gid = in.gid[60], .t1 = 0.5, .t2 = 0.5, .param = idx, .break_step = -1};
    tn_crosslink drop = {.seg1_gid = in.gid[49], .seg2_gid = in.gid[60], .t1 = 0.5, .t2 = 0.5, .param = idx, .break_step = -1};
    /* ring 0 segment 0 (x 7..27) with ring 1 segment 48 (x 970..990): 34 A apart through the boundary,
     * 966 A apart once released: the CL crosses the boundary and is cut with it */
    tn_crosslink across = {.seg1_gid = in.gid[0], .seg2_gid = in.gid[50 + 48], .t1 = 0.5, .t2 = 0.5, .param = idx, .break_step = -1};
    REQUIRE_OK(tn_crosslinks_add(&in.crosslinks, &keep));
    REQUIRE_OK(tn_crosslinks_add(&in.crosslinks, &drop));
    REQUIRE_OK(tn_crosslinks_add(&in.crosslinks, &across));
    REQUIRE_OK(tn_release_periodicity(&in, 0, &out, &cut));
    CHECK(out.crosslinks.n == 1, "%d CLs kept (1 expected: one on a cut segment, one across the boundary)", out.crosslinks.n);
    if (out.crosslinks.n == 1) {
        int a = tn_system_local_index(&out, out.crosslinks.items[0].seg1_gid);
        double d = out.pos[a][0] - in.pos[10][0];
        CHECK(fabs(d) < 1e-9 || fabs(fabs(d) - 1000) < 1e-9, "the kept CL sits on the same segment (dx %g)", d);
    }
    tn_system_destroy(&out);
    tn_system_destroy(&in);
}

static void test_parallel_tubes(int affine)
{
    tn_system in, sys;
    rings(&in, 4);
    REQUIRE_OK(tn_release_periodicity(&in, 0, &sys, NULL));
    tn_system_destroy(&in);
    tn_ff_options fo = tn_ff_default_options();
    tn_forcefield ff;
    REQUIRE_OK(tn_forcefield_standard(&ff, &fo));
    tn_md md;
    tn_md_params mp = tn_md_default_params();
    mp.thermostat = 1, mp.target_temperature = 0.0, mp.tau = 0.2;
    REQUIRE_OK(tn_md_init(&md, &mp, &ff, NULL));
    tn_deform_options o = tn_deform_default_options();
    o.clip = 200.0;
    o.max_strain = 0.005;
    o.strain_rate = 2.5e-4; /* 0.25 /ns: 20 ps for 0.5 % */
    o.sample_strain = 1e-4;
    o.affine = affine;
    tn_deform_curve c;
    REQUIRE_OK(tn_deform_run(&sys, &md, &o, &c, NULL, NULL));
    tn_deform_summary s;
    REQUIRE_OK(tn_deform_analyze(&c, 0.001, 0.004, &s));
    /* the tubes stretch between their last left-clip node and first right-clip node: with the clip layers
     * driven (a) that length L_eff exceeds L_D0 (the clip boundaries fall between nodes); the affine
     * rescaling (b) strains every segment by eps */
    /* every tube: nodes at 7 + 3t + 20k, clips x < 207 and x > 796: nodes 9 and 40 bound the free part */
    double l_eff = affine ? c.length0 : 31 * 20.0;
    double expected = 4 * sys.types[0].k_str / c.area * TN_EVA3_GPA * c.length0 / l_eff;
    printf("  4 parallel tubes, %s: E = %.5g GPa, N K_str / A = %.5g GPa (A = %g A^2, L_D0 = %g A, clip nodes %d + %d)\n",
           affine ? "affine rescaling" : "clip layers", s.modulus, expected, c.area, c.length0, c.clip_nodes[0],
           c.clip_nodes[1]);
    CHECK_CLOSE(s.modulus, expected, 1e-3, 0);
    CHECK(c.points[c.n - 1].strain > 0.0049 && c.points[c.n - 1].stress > 0, "tension positive");
    /* the load-transfer network: every tube percolates; with driven clip layers only the free 31 of 49
     * segments per tube are strained, with the affine rescaling all of them */
    CHECK(c.points[0].percolating_fraction == 0.0, "no network before loading: %g", c.points[0].percolating_fraction);
    CHECK_CLOSE(c.points[c.n - 1].percolating_fraction, affine ? 1.0 : 31.0 / 49.0, 1e-9, 0);
    /* the deformable part's stretching energy (nodes 10-39, half of each adjacent segment: 30 segments'
     * worth): of all 49 equally strained segments with the affine rescaling (the clip layers are stretched
     * too), of the 31 strained ones with driven clip layers (1 %: the strain near the driven ends lags) */
    const tn_deform_point *last = &c.points[c.n - 1];
    double share = last->energy_deformable[TN_TERM_STRETCH] / last->energy[TN_TERM_STRETCH];
    printf("  deformable part: U_str %.6g of %.6g eV (share %.5f, expected %.5f)\n", last->energy_deformable[TN_TERM_STRETCH],
           last->energy[TN_TERM_STRETCH], share, affine ? 30.0 / 49.0 : 30.0 / 31.0);
    CHECK_CLOSE(share, affine ? 30.0 / 49.0 : 30.0 / 31.0, affine ? 2e-3 : 1e-2, 0);
    tn_deform_curve_destroy(&c);
    tn_forcefield_destroy(&ff);
    tn_system_destroy(&sys);
}

/* Percolation through a CL: two overlapping collinear-parallel tubes, each crossing one clip boundary */
static void test_percolation(void)
{
    tn_system sys;
    tn_box box;
    tn_box_set(&box, (double[3]){0, 0, 0}, (double[3]){1000, 200, 200}, (int[3]){0, 1, 1});
    tn_system_init(&sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(&sys, 10, 10, &type));
    double pos[31][3], l0[31];
    for (int t = 0; t < 2; t++) {
        for (int k = 0; k < 31; k++) pos[k][0] = 10 + 400 * t + 20.0 * k, pos[k][1] = 100 + 16.7 * t, pos[k][2] = 100, l0[k] = 19.8;
        REQUIRE_OK(tn_system_add_tube(&sys, type, 31, (const double(*)[3])pos, NULL, NULL, l0)); /* strained 1 % */
    }
    double fp;
    REQUIRE_OK(tn_percolating_network(&sys, 0, 100, 900, 1e-3, &fp, NULL));
    CHECK(fp == 0.0, "no CL: no path between the clip layers (f_p %g)", fp);
    tn_deform_options dopt = tn_deform_default_options();
    dopt.axis = 0, dopt.clip = 90.0; /* node extent 10 .. 1010: inner clip boundaries at 100 and 920 */
    double joined;
    REQUIRE_OK(tn_deform_clip_connected(&sys, &dopt, &joined));
    CHECK(joined == 0.0, "no CL: nothing joins the clip layers (%g)", joined);
    tn_cl_params p;
    REQUIRE_OK(tn_cl_preset("SS_10_10", &p));
    int idx;
    REQUIRE_OK(tn_crosslinks_add_params(&sys.crosslinks, "SS_10_10", &p, &idx));
    /* tube 0 segment 25 (x 510..530) with tube 1 segment 5 (x 510..530) */
    tn_crosslink cl = {.seg1_gid = sys.gid[25], .seg2_gid = sys.gid[31 + 5], .t1 = 0.5, .t2 = 0.5, .param = idx, .break_step = -1};
    REQUIRE_OK(tn_crosslinks_add(&sys.crosslinks, &cl));
    unsigned char flag[62];
    REQUIRE_OK(tn_percolating_network(&sys, 0, 100, 900, 1e-3, &fp, flag));
    CHECK_CLOSE(fp, 1.0, 1e-12, 0);
    CHECK(flag[0] && flag[31 + 29] && !flag[30], "flags on segments, none on last nodes");
    sys.length0[12] = 20.0; /* an unstrained segment of tube 0 between the left boundary and the CL cuts the path */
    REQUIRE_OK(tn_percolating_network(&sys, 0, 100, 900, 1e-3, &fp, NULL));
    CHECK(fp == 0.0, "path broken by an unloaded segment: f_p %g", fp);
    REQUIRE_OK(tn_deform_clip_connected(&sys, &dopt, &joined)); /* no strain threshold: the CL path counts */
    CHECK_CLOSE(joined, 1.0, 1e-12, 0);
    sys.length0[12] = 19.8;
    sys.crosslinks.items[0].broken = 1;
    REQUIRE_OK(tn_percolating_network(&sys, 0, 100, 900, 1e-3, &fp, NULL));
    CHECK(fp == 0.0, "a broken CL carries no load: f_p %g", fp);
    tn_system_destroy(&sys);
}

static void test_analysis(void)
{
    /* S = E eps - B eps^2 with a peak at eps* = E / (2B); broken fraction from eps = 0.01 */
    tn_deform_curve c = {0};
    const double E = 2.0, B = 50.0;
    c.n = 400;
    c.points = calloc(400, sizeof *c.points);
    for (int i = 0; i < 400; i++) {
        double e = 1e-4 * i;
        c.points[i].strain = e;
        c.points[i].stress = E * e - B * e * e;
        c.points[i].broken_fraction = e > 0.01 ? (e - 0.01) : 0.0;
    }
    tn_deform_summary s;
    REQUIRE_OK(tn_deform_analyze(&c, 0.001, 0.004, &s));
    CHECK_CLOSE(s.modulus, E - B * 0.005, 1e-9, 0); /* slope of the secant fit of a parabola over the range */
    CHECK_CLOSE(s.strain_at_strength, E / (2 * B), 1e-4, 0);
    CHECK_CLOSE(s.strength, E * E / (4 * B), 1e-6, 0);
    CHECK_CLOSE(s.elastic_limit, 0.01, 1e-3, 0);
    CHECK(s.modulus_points == 31, "%d points in 0.001..0.004 (31 expected)", s.modulus_points);
    /* a curve that ends below the fit range: no modulus (NaN), the rest still analysed */
    c.n = 8; /* strains 0 .. 0.0007 */
    REQUIRE_OK(tn_deform_analyze(&c, 0.001, 0.004, &s));
    CHECK(isnan(s.modulus) && s.modulus_points == 0, "short curve: E %g from %d points (NaN, 0 expected)", s.modulus,
          s.modulus_points);
    CHECK_CLOSE(s.strength, E * 7e-4 - B * 49e-8, 1e-9, 0); /* rising curve: its last point */
    free(c.points);
}

/* A run interrupted after a checkpoint and resumed from it gives the uninterrupted curve. */

static void deform_setup(tn_system *sys, tn_forcefield *ff, tn_md *md, tn_deform_options *o)
{
    tn_system in;
    rings(&in, 4);
    REQUIRE_OK(tn_release_periodicity(&in, 0, sys, NULL));
    tn_system_destroy(&in);
    tn_ff_options fo = tn_ff_default_options();
    REQUIRE_OK(tn_forcefield_standard(ff, &fo));
    tn_md_params mp = tn_md_default_params();
    mp.thermostat = 1, mp.target_temperature = 0.0, mp.tau = 0.2;
    REQUIRE_OK(tn_md_init(md, &mp, ff, NULL));
    *o = tn_deform_default_options();
    o->clip = 200.0, o->max_strain = 0.004, o->strain_rate = 2.5e-4, o->sample_strain = 1e-4;
}

static void test_resume(void)
{
    tn_system sys;
    tn_forcefield ff;
    tn_md md;
    tn_deform_options o;
    tn_deform_curve full, part, resumed;
    deform_setup(&sys, &ff, &md, &o);
    REQUIRE_OK(tn_deform_run(&sys, &md, &o, &full, NULL, NULL));
    tn_forcefield_destroy(&ff);
    tn_system_destroy(&sys);
    /* interrupted after the checkpoint at point 20 (checkpoints every 10 points) */
    char path[] = "/tmp/tn_deform_ckpt_XXXXXX";
    int fd = mkstemp(path);
    close(fd);
    stop_ctx sc = {path, 20};
    tn_deform_hooks h = {.checkpoint = save_and_maybe_stop, .checkpoint_ctx = &sc, .checkpoint_every = 10};
    deform_setup(&sys, &ff, &md, &o);
    CHECK(tn_deform_run_ex(&sys, &md, &o, &part, &h) == TN_ERR_INPUT && part.n == 21, "stopped at point 20 (%d points)", part.n);
    tn_deform_curve_destroy(&part);
    tn_forcefield_destroy(&ff);
    tn_system_destroy(&sys);
    /* resumed from the file on a freshly released sample */
    tn_system ck;
    tn_checkpoint_meta meta;
    REQUIRE_OK(tn_checkpoint_read(path, &ck, &meta));
    tn_deform_state ds;
    REQUIRE_OK(tn_deform_state_unpack(meta.extra_out, meta.extra_size, &ds));
    ds.state = &ck;
    CHECK(ds.point == 20 && ds.n_points == 21, "state: point %ld, %d points", ds.point, ds.n_points);
    deform_setup(&sys, &ff, &md, &o);
    tn_deform_hooks hr = {.resume = &ds};
    REQUIRE_OK(tn_deform_run_ex(&sys, &md, &o, &resumed, &hr));
    CHECK(resumed.n == full.n, "%d points resumed, %d uninterrupted", resumed.n, full.n);
    double worst = 0;
    for (int i = 0; i < full.n && i < resumed.n; i++)
        worst = fmax(worst, fabs(resumed.points[i].stress - full.points[i].stress) + fabs(resumed.points[i].strain - full.points[i].strain));
    CHECK(worst == 0.0, "resumed curve differs from the uninterrupted one by %g", worst);
    /* a checkpoint of another sample is refused */
    ck.n_nodes -= 1;
    tn_deform_curve bad;
    tn_system sys2;
    tn_forcefield ff2;
    tn_md md2;
    deform_setup(&sys2, &ff2, &md2, &o);
    CHECK(tn_deform_run_ex(&sys2, &md2, &o, &bad, &hr) == TN_ERR_INPUT && strstr(tn_last_error(), "does not belong"),
          "foreign checkpoint refused: %s", tn_last_error());
    ck.n_nodes += 1;
    tn_deform_curve_destroy(&bad);
    tn_forcefield_destroy(&ff2);
    tn_system_destroy(&sys2);
    CHECK(tn_deform_state_unpack(meta.extra_out, meta.extra_size - 1, &ds) == TN_ERR_CORRUPT, "short state refused");
    free(meta.extra_out);
    tn_system_destroy(&ck);
    remove(path);
    tn_deform_curve_destroy(&full);
    tn_deform_curve_destroy(&resumed);
    tn_forcefield_destroy(&ff);
    tn_system_destroy(&sys);
}

int main(void)
{
    test_release();
    test_parallel_tubes(0);
    test_parallel_tubes(1);
    test_percolation();
    test_analysis();
    test_resume();
    return tn_test_report("test_deform");
}
