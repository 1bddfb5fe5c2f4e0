/* A program on the tubenet library (what `pkg-config tubenet` gives): reads a tubenet sample, sets up a
 * simulation context with the standard force field (stretching, bending with buckling, CLs; the tubular
 * vdW term with --vdw), runs N steps of NVE through the run driver with a thermo observer of its own and
 * prints the energy drift.
 *   cc nve.c $(pkg-config --cflags --libs tubenet) -o nve && ./nve SAMPLE STEPS [--vdw]
 */
#include "io/sample.h"
#include "io/tpm_cache.h"
#include "sim/context.h"
#include "sim/run.h"
#include "tubenet/tubenet.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* An observer: one line every `every` steps from the thermo row the driver collected. */
typedef struct {
    tn_observer base;
    double first_total, first_potential;
} printer;

static tn_status print_row(tn_observer *self, const tn_run *run)
{
    printer *p = (printer *)self;
    const tn_thermo_row *row = &run->row;
    printf("step %6ld  t %8.4f ps  T %9.4f K  E_pot %.10g eV  E_tot %.10g eV  drift %+.3e eV\n", row->step, row->time,
           row->temperature, row->potential, row->total, row->total - p->first_total);
    return TN_OK;
}

static tn_status begin(tn_observer *self, const tn_run *run)
{
    ((printer *)self)->first_total = run->initial_total;
    ((printer *)self)->first_potential = run->row.potential;
    return print_row(self, run);
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: %s SAMPLE STEPS [--vdw]\n", argv[0]);
        return 2;
    }
    long steps = strtol(argv[2], NULL, 10);
    tn_system sys;
    tn_sim sim;
    char cache[1024];
    tn_sim_config config = tn_sim_default_config(); /* NVE, the recommended time step */
    config.vdw = argc > 3 && strcmp(argv[3], "--vdw") == 0;
    config.table_cache_dir = tn_tpm_cache_default_dir(cache, sizeof cache);
    if (tn_sample_read(argv[1], &sys) != TN_OK || tn_sim_init(&sim, &config, &sys) != TN_OK) {
        fprintf(stderr, "error: %s\n", tn_last_error());
        return 1;
    }
    printer p = {.base = {.every = steps > 10 ? steps / 10 : 1, .at_end = 1, .needs = {.energy = 1},
                          .begin = begin, .observe = print_row}};
    tn_observer *observers[] = {&p.base};
    tn_run_options o = {.last_step = sim.sys.step + steps, .start_energies = 1};
    tn_run run;
    tn_status st = tn_run_steps(&sim.md, &sim.sys, &o, observers, 1, &run);
    if (st != TN_OK) fprintf(stderr, "error: %s\n", tn_last_error());
    else printf("%d nodes, dt = %g fs, %ld steps: E_pot0 %.12g eV, drift per node %.6e eV\n", sim.sys.n_nodes,
                sim.md.params.dt * 1e3, steps, p.first_potential, (run.row.total - run.initial_total) / sim.sys.n_nodes);
    tn_sim_destroy(&sim);
    return st == TN_OK ? 0 : 1;
}
