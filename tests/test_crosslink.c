/* Cross-link term in a system: finite-difference forces, zero total force and torque (Eq. 2.65),
 * virial, breaking at r_c (permanent, recorded), presets, and the CL records in sample files and
 * checkpoints. */
#include "core/error.h"
#include "ff/crosslink.h"
#include "ff/term_scratch.h"
#include "ff/standard.h"
#include "ff/vdw_tpm.h"
#include "neigh/neigh.h"
#include "md/md.h"
#include "io/checkpoint.h"
#include "io/sample.h"
#include "test_systems.h"
#include <math.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif
#include <unistd.h>

/* Two parallel (26,0) tubes of 6 nodes at gap 3.15 A, slightly bent, with CLs of two presets. */
static void make_crosslinked(tn_system *sys)
{
    tn_box box = make_box(600.0, 1, 1, 0);
    tn_system_init(sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(sys, 26, 0, &type));
    double R = sys->types[type].radius, pos[6][3];
    for (int t = 0; t < 2; t++) {
        for (int j = 0; j < 6; j++) {
            pos[j][0] = 590 + (t ? 2 * R + 3.15 : 0) + 0.3 * sin(1.3 * j + t); /* tube 1 crosses x = 600 */
            pos[j][1] = 300 + 0.2 * cos(0.7 * j);
            pos[j][2] = 250 + 20.0 * j + 0.4 * t;
        }
        REQUIRE_OK(tn_system_add_tube(sys, type, 6, (const double(*)[3])pos, NULL, NULL, NULL));
    }
    tn_cl_params pl2, ph1;
    REQUIRE_OK(tn_cl_preset("PL_2", &pl2));
    REQUIRE_OK(tn_cl_preset("PH_1", &ph1));
    int i_pl2, i_ph1;
    REQUIRE_OK(tn_crosslinks_add_params(&sys->crosslinks, "PL_2", &pl2, &i_pl2));
    REQUIRE_OK(tn_crosslinks_add_params(&sys->crosslinks, "PH_1", &ph1, &i_ph1));
    const struct { int s1, s2; double t1, t2; int param; } cls[4] = {
        {0, 6, 0.3, 0.25, 0}, {2, 8, 0.5, 0.5, 0}, {3, 9, 0.8, 0.7, 1}, {1, 7, 0.9, 0.88, 1}};
    for (int m = 0; m < 4; m++) {
        tn_crosslink cl = {.seg1_gid = cls[m].s1, .seg2_gid = cls[m].s2, .t1 = cls[m].t1, .t2 = cls[m].t2,
                           .param = cls[m].param ? i_ph1 : i_pl2, .broken = 0, .break_step = -1};
        REQUIRE_OK(tn_crosslinks_add(&sys->crosslinks, &cl));
    }
}

static double cl_energy(tn_term *term, tn_system *sys)
{
    tn_ff_request req = {.energy = 1};
    tn_term_result r = {0};
    memset(sys->force, 0, (size_t)sys->n_nodes * sizeof *sys->force);
    REQUIRE_OK(term->compute(term, sys, NULL, &req, &r));
    return r.energy;
}

static void test_forces(void)
{
    tn_system sys;
    make_crosslinked(&sys);
    tn_term *term;
    REQUIRE_OK(tn_crosslink_term_create(&term));
    tn_ff_request req = {.energy = 1, .virial = 1, .node_energy = 1};
    tn_term_result r = {0};
    memset(sys.node_energy, 0, (size_t)sys.n_nodes * sizeof *sys.node_energy);
    REQUIRE_OK(term->compute(term, &sys, NULL, &req, &r));
    int n = sys.n_nodes;
    double (*force)[3] = malloc((size_t)n * sizeof *force);
    memcpy(force, sys.force, (size_t)n * sizeof *force);
    double scale = 0, sum[3] = {0, 0, 0}, torque[3] = {0, 0, 0}, virial[3][3] = {{0}}, esum = 0;
    for (int i = 0; i < n; i++) {
        double x[3];
        tn_system_unwrapped(&sys, i, x);
        esum += sys.node_energy[i];
        for (int a = 0; a < 3; a++) {
            scale = fmax(scale, fabs(force[i][a]));
            sum[a] += force[i][a];
            for (int b = 0; b < 3; b++) virial[a][b] += x[a] * force[i][b];
        }
        torque[0] += x[1] * force[i][2] - x[2] * force[i][1];
        torque[1] += x[2] * force[i][0] - x[0] * force[i][2];
        torque[2] += x[0] * force[i][1] - x[1] * force[i][0];
    }
    CHECK(r.energy < -5.0, "four CLs near equilibrium must bind (E = %g eV)", r.energy);
    CHECK_CLOSE(esum, r.energy, 1e-12, 1e-12);
    double worst = 0, balance = 0;
    for (int a = 0; a < 3; a++) {
        balance = fmax(balance, fmax(fabs(sum[a]), fabs(torque[a]) / 300.0) / scale);
        for (int b = 0; b < 3; b++)
            CHECK(fabs(virial[a][b] - r.virial[a][b]) < 1e-9 * (fabs(virial[a][b]) + 100 * scale), "virial %d %d", a, b);
    }
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++) {
            double x0 = sys.pos[i][a], e = 1e-6;
            sys.pos[i][a] = x0 + e;
            double up = cl_energy(term, &sys);
            sys.pos[i][a] = x0 - e;
            double dn = cl_energy(term, &sys);
            sys.pos[i][a] = x0;
            worst = fmax(worst, fabs(-(up - dn) / (2 * e) - force[i][a]) / scale);
        }
    printf("  4 CLs (PL_2 S-S, PH_1 C-C) across a periodic boundary: U_CL = %.6f eV, FD error %.1e of max |F| %.3g "
           "eV/A, balance %.1e\n",
           r.energy, worst, scale, balance);
    CHECK(worst < 1e-7, "CL forces vs finite differences: %.2e", worst);
    CHECK(balance < 1e-12, "zero total force and torque (Eq. 2.65): %.2e", balance);
    CHECK(sys.crosslinks.n_broken == 0, "no CL may break near equilibrium");
    free(force);
    term->destroy(term);
    tn_system_destroy(&sys);
}

static void test_breaking(void)
{
    tn_system sys;
    make_crosslinked(&sys);
    tn_term *term;
    REQUIRE_OK(tn_crosslink_term_create(&term));
    double e0 = cl_energy(term, &sys);
    /* Pull tube 1 away from tube 0 in steps; every CL breaks once its length reaches r_c = 4.4 A. */
    double last = e0;
    int steps = 0;
    for (; steps < 60 && sys.crosslinks.n_broken < 4; steps++) {
        for (int i = 6; i < 12; i++) sys.pos[i][0] += 0.1;
        sys.step++;
        last = cl_energy(term, &sys);
    }
    CHECK(sys.crosslinks.n_broken == 4, "all 4 CLs must break when pulled 6 A apart (%ld broke)", sys.crosslinks.n_broken);
    CHECK(last == 0.0, "broken CLs carry no energy (%g eV)", last);
    for (int m = 0; m < 4; m++) {
        const tn_crosslink *cl = &sys.crosslinks.items[m];
        CHECK(cl->broken && cl->break_step > 0 && cl->break_step <= steps, "CL %d break record (step %ld)", m, cl->break_step);
        CHECK(cl->break_pos[2] > 240 && cl->break_pos[2] < 360, "CL %d break position z %g", m, cl->break_pos[2]);
    }
    /* Moving back does not re-form them (re-formation is a later feature). */
    for (int i = 6; i < 12; i++) sys.pos[i][0] -= 0.1 * steps;
    CHECK(cl_energy(term, &sys) == 0.0 && sys.crosslinks.n_broken == 4, "broken CLs stay broken");
    printf("  pulling the tubes apart: all CLs broken within %.1f A (energy %.3f -> 0 eV)\n", 0.1 * steps, e0);
    term->destroy(term);
    tn_system_destroy(&sys);
}

static void test_files(void)
{
    char path[128], ckpt[128];
    snprintf(path, sizeof path, "/tmp/tubenet_cl_%d.sample", (int)getpid());
    snprintf(ckpt, sizeof ckpt, "/tmp/tubenet_cl_%d.ckpt", (int)getpid());
    tn_system a, b, c;
    make_crosslinked(&a);
    a.crosslinks.items[2].broken = 1;
    a.crosslinks.items[2].break_step = 77;
    a.crosslinks.items[2].break_pos[1] = 1.5;
    a.crosslinks.n_broken = 1;
    REQUIRE_OK(tn_sample_write(path, &a));
    REQUIRE_OK(tn_sample_read(path, &b));
    tn_checkpoint_meta meta = {.seed = 1, .forces_valid = 0};
    REQUIRE_OK(tn_checkpoint_write(ckpt, &a, &meta));
    REQUIRE_OK(tn_checkpoint_read(ckpt, &c, &meta));
    const tn_system *copies[2] = {&b, &c};
    for (int q = 0; q < 2; q++) {
        const tn_crosslink_set *x = &a.crosslinks, *y = &copies[q]->crosslinks;
        int same = x->n == y->n && x->n_params == y->n_params && x->n_broken == y->n_broken;
        for (int m = 0; same && m < x->n; m++)
            same = memcmp(&x->items[m], &y->items[m], sizeof x->items[m]) == 0;
        for (int i = 0; same && i < x->n_params; i++)
            same = memcmp(&x->params[i], &y->params[i], sizeof x->params[i]) == 0 && strcmp(x->names[i], y->names[i]) == 0;
        CHECK(same, "cross-links not restored exactly by the %s", q ? "checkpoint" : "sample file");
    }
    /* A CL naming a node that does not start a segment is rejected with file and line. */
    FILE *f = fopen(path, "a");
    fclose(f);
    char text[4096];
    f = fopen(path, "r");
    size_t len = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[len] = '\0';
    char *cl_line = strstr(text, "\ncl 0 ");
    CHECK(cl_line != NULL, "sample has CL lines");
    if (cl_line) {
        cl_line[4] = '5'; /* node 5 is the last node of tube 0: no segment starts there */
        f = fopen(path, "w");
        fputs(text, f);
        fclose(f);
        tn_system d;
        CHECK(tn_sample_read(path, &d) == TN_ERR_INPUT, "bad CL segment accepted");
        CHECK(strstr(tn_last_error(), "segment 5") != NULL && strstr(tn_last_error(), path) != NULL, "message: %s",
              tn_last_error());
    }
    tn_cl_params p;
    CHECK(tn_cl_preset("PX_9", &p) == TN_ERR_INPUT && strstr(tn_last_error(), "PL_1"), "unknown preset message");
    REQUIRE_OK(tn_cl_preset("PH_2", &p));
    CHECK(p.gbm == TN_GBM_SURFACE && p.r0 == 1.71 && p.eps0 == 19.2 && p.a == 1.3 && p.gamma == 0.64, "PH_2 values");
    remove(path);
    remove(ckpt);
    tn_system_destroy(&a);
    tn_system_destroy(&b);
    tn_system_destroy(&c);
}

/* NVE with CLs (stretch + bend + CL, no vdW): energy conserved, momentum zero; a slightly perturbed
 * pair vibrates without breaking. */
static void test_nve(void)
{
    tn_system sys;
    make_crosslinked(&sys);
    /* PL_2 only: its S-S bond (r0 = 2.79 A, about the gap) holds the pair without the vdW repulsion,
     * which the PH_1 C-C bond (r0 = 0.81 A between centre lines) needs. */
    for (int m = 0; m < sys.crosslinks.n; m++) sys.crosslinks.items[m].param = 0;
    tn_velocities_init(&sys, 50.0, 9);
    tn_ff_options opt = tn_ff_default_options();
    tn_forcefield ff;
    REQUIRE_OK(tn_forcefield_standard(&ff, &opt));
    tn_md md;
    tn_md_params mp = tn_md_default_params();
    mp.dt = 0.001; /* the CLs contract from 3.15 to 2.79 A onto the steep Morse wall: 1 fs (2 fs: 1.9e-2 eV, 0.5 fs: 7e-4 eV) */
    REQUIRE_OK(tn_md_init(&md, &mp, &ff, NULL));
    REQUIRE_OK(tn_md_compute_forces(&md, &sys));
    double e0 = ff.potential_energy + tn_system_kinetic_energy(&sys), worst = 0, pmax = 0;
    for (int s = 1; s <= 20000; s++) {
        REQUIRE_OK(tn_md_step(&md, &sys));
        if (s % 50) continue;
        worst = fmax(worst, fabs(ff.potential_energy + tn_system_kinetic_energy(&sys) - e0));
        double p[3];
        tn_system_momentum(&sys, p);
        pmax = fmax(pmax, fabs(p[0]) + fabs(p[1]) + fabs(p[2]));
    }
    printf("  NVE with 4 PL_2 CLs, 20000 steps of 1 fs at 50 K: |dE| <= %.2e eV (E_CL %.4f eV), |P| <= %.1e, %ld broken\n",
           worst, ff.energy[TN_TERM_CROSSLINK], pmax, sys.crosslinks.n_broken);
    CHECK(sys.crosslinks.n_broken == 0, "no CL may break at 50 K");
    CHECK(worst < 1e-3 * fabs(e0) + 1e-3, "energy drift %.2e eV", worst);
    CHECK(pmax < 1e-8, "momentum %.2e", pmax);
    tn_forcefield_destroy(&ff);
    tn_system_destroy(&sys);
}

/* Energies of a node subset (request.energy_mask, used by deform for the part outside the clip layers):
 * every term's per-node split sums to its total, and a subset plus its complement gives the total. */
static void test_masked_energy(void)
{
    tn_system sys;
    make_crosslinked(&sys);
    for (int i = 0; i < sys.n_nodes; i++) sys.pos[i][2] = 250 + 1.01 * (sys.pos[i][2] - 250); /* stretched 1 % */
    tn_tpm_params tp = tn_tpm_default_params(sys.types[0].radius);
    tp.n_h = tp.n_x = 300; /* coarse tables: only the bookkeeping is tested */
    tn_tpm_table table;
    REQUIRE_OK(tn_tpm_table_build(&tp, &table));
    test_md run;
    test_md_init(&run, &sys, &table, 0, tn_md_default_params().dt);
    tn_md *md = &run.md;
    tn_forcefield *ff = &run.ff;
    unsigned char all[12], some[12], rest[12];
    for (int i = 0; i < sys.n_nodes; i++) all[i] = 1, some[i] = (i % 3 == 0), rest[i] = !some[i];
    double by_mask[3][TN_TERM_KIND_COUNT];
    const unsigned char *masks[3] = {all, some, rest};
    for (int m = 0; m < 3; m++) {
        md->request = (tn_ff_request){.energy = 1, .energy_mask = masks[m]};
        REQUIRE_OK(tn_md_compute_forces(md, &sys));
        memcpy(by_mask[m], ff->masked_energy, sizeof by_mask[m]);
    }
    printf("  masked energies: stretch %.6g bend %.6g vdW %.6g CL %.6g eV (totals %.6g %.6g %.6g %.6g)\n",
           by_mask[0][TN_TERM_STRETCH], by_mask[0][TN_TERM_BEND], by_mask[0][TN_TERM_VDW], by_mask[0][TN_TERM_CROSSLINK],
           ff->energy[TN_TERM_STRETCH], ff->energy[TN_TERM_BEND], ff->energy[TN_TERM_VDW], ff->energy[TN_TERM_CROSSLINK]);
    CHECK(fabs(ff->energy[TN_TERM_VDW]) > 1 && fabs(ff->energy[TN_TERM_CROSSLINK]) > 1 && ff->energy[TN_TERM_BEND] > 0 &&
          ff->energy[TN_TERM_STRETCH] > 0.1, "a system with every term");
    for (int k = TN_TERM_STRETCH; k <= TN_TERM_CROSSLINK; k++) {
        CHECK_CLOSE(by_mask[0][k], ff->energy[k], 1e-10, 1e-12);
        CHECK_CLOSE(by_mask[1][k] + by_mask[2][k], ff->energy[k], 1e-10, 1e-12);
    }
    CHECK(fabs(by_mask[1][TN_TERM_CROSSLINK]) > 0 && fabs(by_mask[1][TN_TERM_CROSSLINK]) < fabs(ff->energy[TN_TERM_CROSSLINK]),
          "a subset holds part of the CL energy");
    test_md_destroy(&run);
    tn_tpm_table_free(&table);
    tn_system_destroy(&sys);
}

/* Many CLs (the term runs threaded): energy and virial bit for bit
 * those of one thread (block sums in block order), forces equal to round-off, breaking counted once. */
static void make_many_crosslinked(tn_system *sys)
{
    make_crosslinked(sys);
    const int n_extra = 5 * TN_BLOCK;
    for (int m = 0; m < n_extra; m++) { /* the same few segment pairs at spread positions, some stretched */
        const int s1 = m % 5, s2 = 6 + (m * 7 + 3) % 5;
        tn_crosslink cl = {.seg1_gid = s1, .seg2_gid = s2, .t1 = (m % 97) / 97.0, .t2 = ((m * 31) % 89) / 89.0,
                           .param = 0, .broken = 0, .break_step = -1};
        REQUIRE_OK(tn_crosslinks_add(&sys->crosslinks, &cl));
    }
}

static void test_threads(void)
{
#ifdef _OPENMP
    tn_system sys, copy;
    make_many_crosslinked(&sys);
    make_many_crosslinked(&copy);
    tn_term *term;
    REQUIRE_OK(tn_crosslink_term_create(&term));
    tn_ff_request req = {.energy = 1, .virial = 1};
    tn_term_result r1 = {0}, r2 = {0};
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    memset(sys.force, 0, (size_t)sys.n_nodes * sizeof *sys.force);
    REQUIRE_OK(term->compute(term, &sys, NULL, &req, &r1));
    omp_set_num_threads(2);
    memset(copy.force, 0, (size_t)copy.n_nodes * sizeof *copy.force);
    REQUIRE_OK(term->compute(term, &copy, NULL, &req, &r2));
    omp_set_num_threads(saved);
    CHECK(r1.energy == r2.energy, "threads: energy %.17g vs %.17g", r1.energy, r2.energy);
    CHECK(memcmp(r1.virial, r2.virial, sizeof r1.virial) == 0, "threads: the virial differs");
    double worst = 0.0, scale = 0.0;
    for (int i = 0; i < sys.n_nodes; i++)
        for (int a = 0; a < 3; a++) {
            worst = fmax(worst, fabs(sys.force[i][a] - copy.force[i][a]));
            scale = fmax(scale, fabs(sys.force[i][a]));
        }
    CHECK(scale > 0.0 && worst <= 1e-12 * scale, "threads: forces differ by %.3g of %.3g", worst, scale);
    CHECK(sys.crosslinks.n_broken == copy.crosslinks.n_broken && sys.crosslinks.n_broken > 0,
          "threads: broken %ld vs %ld (some must break)", sys.crosslinks.n_broken, copy.crosslinks.n_broken);
    term->destroy(term);
    tn_system_destroy(&sys);
    tn_system_destroy(&copy);
#endif
}

int main(void)
{
    test_threads();
    test_masked_energy();
    test_nve();
    test_forces();
    test_breaking();
    test_files();
    return tn_test_report("test_crosslink");
}
