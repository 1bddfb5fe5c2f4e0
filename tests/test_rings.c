/* Closed tubes (rings through a periodic box: infinite tubes, as in the pullout bundle of Section
 * 2.2.5): bonded topology, periodic index distance, the tubular potential of two parallel infinite
 * tubes equals L u_inf(h) exactly, finite-difference forces, file round trips. */
#include "core/error.h"
#include "ff/standard.h"
#include "ff/vdw_tpm.h"
#include "io/checkpoint.h"
#include "io/lammps.h"
#include "io/sample.h"
#include "md/md.h"
#include "test_systems.h"
#include <string.h>
#include <unistd.h>

static tn_tpm_table table;

static void make_rings(tn_system *sys, double gap, double wiggle)
{
    double lo[3] = {0, 0, 0}, hi[3] = {200, 200, 200};
    int periodic[3] = {1, 1, 1};
    tn_box box;
    tn_box_set(&box, lo, hi, periodic);
    tn_system_init(sys, &box);
    int type;
    REQUIRE_OK(tn_system_add_type(sys, 10, 10, &type));
    double pos[10][3], l0[10];
    for (int t = 0; t < 2; t++) {
        for (int j = 0; j < 10; j++) {
            pos[j][0] = 100 + (t ? 2 * table.params.radius + gap : 0) + wiggle * sin(1.7 * j + t);
            pos[j][1] = 100 + wiggle * cos(0.9 * j + 2 * t);
            pos[j][2] = 5 + 20.0 * j + 3.0 * t; /* the last segment closes through z = 200 */
            l0[j] = 20.0;
        }
        REQUIRE_OK(tn_system_add_tube_ex(sys, type, 10, (const double(*)[3])pos, NULL, NULL, l0, 1));
    }
}

/* Full force field (segment-chain or segment-segment vdW) and its neighbour list for sys. */
static void setup(tn_system *sys, int segment_mode, tn_forcefield *ff, tn_neigh *nl)
{
    tn_ff_options opt = tn_ff_default_options();
    opt.tpm_table = &table;
    opt.vdw_segment_segment = segment_mode;
    REQUIRE_OK(tn_forcefield_standard(ff, &opt));
    REQUIRE_OK(tn_neigh_init(nl, tn_vdw_tpm_list_cutoff(&table, sys), 2.0, TN_TPM_OWN_TUBE_EXCLUSION));
    REQUIRE_OK(tn_neigh_build(nl, sys));
}

static void test_topology_and_energy(void)
{
    tn_system sys;
    make_rings(&sys, 3.1443, 0.0);
    CHECK(sys.tubes[0].closed && sys.next[9] == 0 && sys.prev[0] == 9, "ring topology");
    CHECK(tn_system_index_distance(&sys, 0, 9) == 1 && tn_system_index_distance(&sys, 2, 8) == 4, "periodic index distance");
    CHECK(tn_system_segment_count(&sys) == 20, "a ring of n nodes has n segments (%d)", tn_system_segment_count(&sys));
    CHECK_CLOSE(tn_system_total_mass(&sys), 2 * 200.0 * sys.types[0].linear_density, 1e-12, 0);
    for (int m = 0; m < 2; m++) {
        tn_forcefield ff;
        tn_neigh nl;
        setup(&sys, m, &ff, &nl);
        tn_ff_request req = {.energy = 1, .virial = 1};
        REQUIRE_OK(tn_forcefield_compute(&ff, &sys, &nl, &req));
        double expected = 200.0 * tn_tpm_u_inf(&table, 2 * table.params.radius + 3.1443, NULL);
        printf("  two parallel infinite (10,10) tubes, 200 A, gap 3.1443 A, %s: U_vdW = %.8f eV, L u_inf = %.8f eV\n",
               m ? "segment-segment" : "segment-chain", ff.energy[TN_TERM_VDW], expected);
        CHECK_CLOSE(ff.energy[TN_TERM_VDW], expected, 1e-6, 0);
        CHECK(fabs(ff.energy[TN_TERM_STRETCH]) < 1e-20 && fabs(ff.energy[TN_TERM_BEND]) < 1e-9, "straight rings are relaxed");
        tn_neigh_destroy(&nl);
        tn_forcefield_destroy(&ff);
    }
    tn_system_destroy(&sys);
}

static double total_energy(tn_forcefield *ff, tn_system *sys, tn_neigh *nl)
{
    tn_ff_request req = {.energy = 1};
    REQUIRE_OK(tn_forcefield_compute(ff, sys, nl, &req));
    return ff->potential_energy;
}

static void test_forces(void)
{
    for (int m = 0; m < 2; m++) {
        tn_system sys;
        make_rings(&sys, 3.3, 0.4);
        tn_forcefield ff;
        tn_neigh nl;
        setup(&sys, m, &ff, &nl);
        total_energy(&ff, &sys, &nl);
        int n = sys.n_nodes;
        double (*force)[3] = malloc((size_t)n * sizeof *force), scale = 0, sum[3] = {0, 0, 0};
        memcpy(force, sys.force, (size_t)n * sizeof *force);
        for (int i = 0; i < n; i++)
            for (int a = 0; a < 3; a++) {
                scale = fmax(scale, fabs(force[i][a]));
                sum[a] += force[i][a];
            }
        double worst = 0;
        for (int i = 0; i < n; i++)
            for (int a = 0; a < 3; a++) {
                double x0 = sys.pos[i][a], e = 1e-5;
                sys.pos[i][a] = x0 + e;
                double up = total_energy(&ff, &sys, &nl);
                sys.pos[i][a] = x0 - e;
                double dn = total_energy(&ff, &sys, &nl);
                sys.pos[i][a] = x0;
                worst = fmax(worst, fabs(-(up - dn) / (2 * e) - force[i][a]) / scale);
            }
        printf("  perturbed rings, %s: FD error %.1e of max |F| %.3g eV/A, |sum F| %.1e\n",
               m ? "segment-segment" : "segment-chain", worst, scale, fabs(sum[0]) + fabs(sum[1]) + fabs(sum[2]));
        CHECK(worst < 1e-6, "ring forces vs differences: %.2e", worst);
        CHECK(fabs(sum[0]) + fabs(sum[1]) + fabs(sum[2]) < 1e-10 * scale * n, "total force");
        free(force);
        tn_neigh_destroy(&nl);
        tn_forcefield_destroy(&ff);
        tn_system_destroy(&sys);
    }
}

static void test_files(void)
{
    char path[128], ckpt[128];
    snprintf(path, sizeof path, "/tmp/tubenet_rings_%d.sample", (int)getpid());
    snprintf(ckpt, sizeof ckpt, "/tmp/tubenet_rings_%d.ckpt", (int)getpid());
    tn_system a, b, c;
    make_rings(&a, 3.3, 0.2);
    REQUIRE_OK(tn_sample_write(path, &a));
    REQUIRE_OK(tn_sample_read(path, &b));
    tn_checkpoint_meta meta = {0};
    REQUIRE_OK(tn_checkpoint_write(ckpt, &a, &meta));
    REQUIRE_OK(tn_checkpoint_read(ckpt, &c, &meta));
    for (int q = 0; q < 2; q++) {
        const tn_system *x = q ? &c : &b;
        CHECK(x->tubes[0].closed == 1 && x->tubes[1].closed == 1 && x->next[9] == 0 && x->prev[10] == 19,
              "closed tubes restored by the %s", q ? "checkpoint" : "sample file");
        CHECK(memcmp(a.length0, x->length0, (size_t)a.n_nodes * sizeof *a.length0) == 0, "closing rest lengths restored");
    }
    /* LAMMPS data: the closing bond (last node to first) makes the molecule a ring again */
    char data[128];
    snprintf(data, sizeof data, "/tmp/tubenet_rings_%d.data", (int)getpid());
    REQUIRE_OK(tn_lammps_data_write(data, &a));
    tn_lammps_read_options lo = {.n1 = 10, .n2 = 10, .segment_length0 = 20.0, .periodic = {1, 1, 1}};
    tn_system d;
    REQUIRE_OK(tn_lammps_data_read(data, &lo, &d));
    CHECK(d.n_tubes == 2 && d.tubes[0].closed && d.tubes[1].closed && d.next[9] == 0 && d.prev[10] == 19,
          "closed tubes restored from the LAMMPS data file (%d tubes)", d.n_tubes);
    double max_dx = 0;
    for (int i = 0; i < a.n_nodes; i++)
        for (int k = 0; k < 3; k++) max_dx = fmax(max_dx, fabs(a.pos[i][k] - d.pos[i][k]));
    CHECK(max_dx == 0.0 && memcmp(a.length0, d.length0, (size_t)a.n_nodes * sizeof *a.length0) == 0,
          "positions and closing rest lengths from the data file (max dx %g)", max_dx);
    tn_system_destroy(&d);
    /* a bond inside a molecule that is neither consecutive nor closing is refused */
    FILE *f = fopen(data, "w");
    fprintf(f, "bad\n\n4 atoms\n1 bonds\n1 atom types\n0 100 xlo xhi\n0 100 ylo yhi\n0 100 zlo zhi\n\nAtoms # full\n\n"
               "1 1 1 0 0 0 0\n2 1 1 0 0 0 20\n3 1 1 0 0 0 40\n4 1 1 0 0 0 60\n\nBonds\n\n1 1 1 3\n");
    fclose(f);
    CHECK(tn_lammps_data_read(data, &lo, &d) == TN_ERR_INPUT && strstr(tn_last_error(), "1-3"),
          "bond 1-3 refused: %s", tn_last_error());
    tn_system_destroy(&d);
    remove(data);
    remove(path);
    remove(ckpt);
    tn_system_destroy(&a);
    tn_system_destroy(&b);
    tn_system_destroy(&c);
}

int main(int argc, char **argv)
{
    int full = argc > 1 && strcmp(argv[1], "full") == 0;
    load_table_10_10(&table, full);
    test_topology_and_energy();
    test_forces();
    test_files();
    tn_tpm_table_free(&table);
    return tn_test_report("test_rings");
}
