/* Benchmark: intra-tube terms (stretching + bending/buckling) + velocity Verlet on >= 1e5 nodes,
 * at 1 and 2 threads (or the counts given as arguments). Prints node-steps per second, the
 * segment neighbour-list build time and peak memory. Usage: bench_intra [steps] [threads...] */
#include "core/constants.h"
#include "core/error.h"
#include "core/rng.h"
#include "core/util.h"
#include "ff/standard.h"
#include "md/md.h"
#include "neigh/neigh.h"
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#ifdef _OPENMP
#include <omp.h>
#endif

enum { N_TUBES = 1000, N_NODES = 101 };

/* A film-like sample: N_TUBES wavy (10,10) tubes of 100 segments of 2 nm lying in x-y planes of a
 * periodic box, with a small random initial velocity field. */
static tn_status make_sample(tn_system *sys)
{
    double lo[3] = {0, 0, 0}, hi[3] = {4000, 4000, 1000};
    int periodic[3] = {1, 1, 0};
    tn_box box;
    tn_box_set(&box, lo, hi, periodic);
    tn_system_init(sys, &box);
    int type;
    TN_TRY(tn_system_add_type(sys, 10, 10, &type));
    double (*pos)[3] = malloc(N_NODES * sizeof *pos);
    if (!pos) return tn_error(TN_ERR_NOMEM, "bench");
    for (int t = 0; t < N_TUBES; t++) {
        double u[4];
        tn_rng_uniform4(1, TN_RNG_BUILD, (uint64_t)t, 0, u);
        double theta = TN_PI * u[3];
        for (int j = 0; j < N_NODES; j++) {
            double s = 20.0 * j, wave = 15.0 * sin(s / 150.0 + 6.0 * u[2]);
            pos[j][0] = u[0] * 4000 + s * cos(theta) - wave * sin(theta);
            pos[j][1] = u[1] * 4000 + s * sin(theta) + wave * cos(theta);
            pos[j][2] = 20.0 + 17.0 * (t % 50);
        }
        TN_TRY(tn_system_add_tube(sys, type, N_NODES, (const double(*)[3])pos, NULL, NULL, NULL));
    }
    free(pos);
    for (int i = 0; i < sys->n_nodes; i++) sys->length0[i] = sys->next[i] >= 0 ? 20.0 : 0.0;
    tn_system_assign_masses(sys);
    tn_velocities_init(sys, 300.0, 2);
    return TN_OK;
}

static double peak_rss_mib(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss / 1024.0;
}

int main(int argc, char **argv)
{
    long steps = argc > 1 ? atol(argv[1]) : 300;
    int thread_counts[8] = {1, 2}, n_counts = 2;
    if (argc > 2) {
        n_counts = 0;
        for (int a = 2; a < argc && n_counts < 8; a++) thread_counts[n_counts++] = atoi(argv[a]);
    }
    printf("bench_intra: %d tubes x %d nodes = %d nodes, stretch + bend (buckling) + velocity Verlet, %ld steps\n",
           N_TUBES, N_NODES, N_TUBES * N_NODES, steps);
    for (int c = 0; c < n_counts; c++) {
#ifdef _OPENMP
        omp_set_num_threads(thread_counts[c]);
#else
        if (thread_counts[c] != 1) continue;
#endif
        tn_system sys;
        tn_forcefield ff;
        tn_md md;
        tn_ff_options opt = tn_ff_default_options();
        tn_md_params mp = tn_md_default_params();
        if (make_sample(&sys) != TN_OK || tn_forcefield_standard(&ff, &opt) != TN_OK ||
            tn_md_init(&md, &mp, &ff, NULL) != TN_OK || tn_md_compute_forces(&md, &sys) != TN_OK) {
            fprintf(stderr, "bench_intra: %s\n", tn_last_error());
            return 1;
        }
        md.request = (tn_ff_request){0};
        double e0 = ff.potential_energy + tn_system_kinetic_energy(&sys);
        double t0 = tn_wall_time();
        for (long s = 0; s < steps; s++)
            if (tn_md_step(&md, &sys) != TN_OK) {
                fprintf(stderr, "bench_intra: %s\n", tn_last_error());
                return 1;
            }
        double wall = tn_wall_time() - t0;
        md.request = (tn_ff_request){.energy = 1};
        tn_md_compute_forces(&md, &sys);
        double e1 = ff.potential_energy + tn_system_kinetic_energy(&sys);
        /* Segment list as the tubular potential will need it: r_list = 45.4 A + 2 A skin. */
        tn_neigh nl;
        tn_neigh_init(&nl, 45.37, 2.0, 5);
        double tb = tn_wall_time();
        if (tn_neigh_build(&nl, &sys) != TN_OK) {
            fprintf(stderr, "bench_intra: %s\n", tn_last_error());
            return 1;
        }
        double build = tn_wall_time() - tb;
        printf("threads %d: %.4g node-steps/s (%.3f s for %ld steps), %.3g ms/step; energy change %.2e relative; "
               "neighbour build %.3f s (%ld pairs)\n",
               tn_num_threads(), (double)steps * sys.n_nodes / wall, wall, steps, 1e3 * wall / steps,
               fabs(e1 - e0) / fabs(e0), build, tn_neigh_pair_count(&nl));
        tn_neigh_destroy(&nl);
        tn_forcefield_destroy(&ff);
        tn_system_destroy(&sys);
    }
    printf("peak memory (max RSS): %.1f MiB\n", peak_rss_mib());
    return 0;
}
