/* tubenet: mesoscopic simulation of carbon-nanotube materials. */
#include "cli.h"
#include "core/util.h"
#include "parallel/comm.h"
#include "tubenet/tubenet.h"
#include <gsl/gsl_errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

typedef struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
    const struct cli_option *const *options; /* NULL: run, which takes a recipe */
    int distributed; /* runs on several processes under mpirun (the others refuse to) */
} command;

static const command commands[] = {
    {"energy", cmd_energy, "energy terms of a sample and per-node forces", cmd_energy_options, 0},
    {"md", cmd_md, "molecular dynamics (velocity Verlet, NVE or Berendsen thermostat)", cmd_md_options, 1},
    {"build-tube", cmd_build_tube, "a single straight or uniformly bent nanotube", cmd_build_tube_options, 0},
    {"convert", cmd_convert, "convert between tubenet samples and LAMMPS data files", cmd_convert_options, 0},
    {"crosslink", cmd_crosslink, "insert cross-links at a linear density (acceptance-rejection)", cmd_crosslink_options, 0},
    {"pullout", cmd_pullout, "pullout test of the central tube of a cross-linked seven-tube bundle", cmd_pullout_options, 1},
    {"bundle-pullout", cmd_bundle_pullout, "the 1-D bundle model of the pullout test (Eqs. 2.23-2.33)", cmd_bundle_pullout_options, 0},
    {"build", cmd_build, "initial fiber or film of straight dispersed tubes (acceptance-rejection, Weibull lengths)", cmd_build_options, 0},
    {"analyze", cmd_analyze, "structure: bundle size, HOF, tilt, tortuosity, density, strain (Chapter 3)", cmd_analyze_options, 0},
    {"fit-cl", cmd_fit_cl, "fit CL parameters to atomistic pullout targets through the bundle model", cmd_fit_cl_options, 0},
    {"deform", cmd_deform, "quasi-static tension or compression with clip layers (Section 4.1)", cmd_deform_options, 1},
    {"fit-scaling", cmd_fit_scaling, "scaling laws of modulus and strength vs CLs per tube (Eqs. 4.1-4.4)", cmd_fit_scaling_options, 0},
    {"run", cmd_run, "run a recipe file: a protocol of commands from one seed, resumable", NULL, 1},
    {"tpm-table", cmd_tpm_table, "tubular-potential tables of a chirality: depth, gap, stiffness", cmd_tpm_table_options, 0},
};

cli_command_fn cli_find_command(const char *name)
{
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(commands[i].name, name) == 0) return commands[i].run;
    return NULL;
}

int cli_command_distributed(const char *name)
{
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(commands[i].name, name) == 0) return commands[i].distributed && commands[i].run != cmd_run;
    return 0;
}

const struct cli_option *const *cli_find_command_options(const char *name)
{
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(commands[i].name, name) == 0) return commands[i].options;
    return NULL;
}

static void usage(FILE *out)
{
    fprintf(out, "tubenet %s: mesoscopic simulation of carbon-nanotube materials\n\n", TUBENET_VERSION);
    fprintf(out, "usage: tubenet <command> [options]   (tubenet <command> --help for details)\n\ncommands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(out, "  %-12s %s\n", commands[i].name, commands[i].summary);
    fprintf(out, "\nUnits: internal A, eV, ps, amu, K; values accept units, e.g. 200nm, 10fs, 300K.\n"
                 "Threads: OMP_NUM_THREADS (now %d).\n", tn_num_threads());
}

int main(int argc, char **argv)
{
    gsl_set_error_handler_off(); /* library code checks every GSL status */
    if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "help") == 0) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("tubenet %s (%s)\n", TUBENET_VERSION, TUBENET_BUILD);
        return 0;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0) {
            tn_comm comm;
            if (tn_comm_init(&argc, &argv, &comm) != TN_OK) return cli_fail(argv[1]);
            if (comm.size > 1 && !commands[i].distributed) {
                if (comm.rank == 0)
                    fprintf(stderr, "tubenet %s: error: runs on one process; under mpirun only the dynamics runs distributed "
                                    "(md, deform, pullout, and those stages of a recipe: tubenet run); start %s "
                                    "without mpirun\n",
                            argv[1], argv[1]);
                tn_comm_finalize(&comm);
                return 2;
            }
            if (comm.rank > 0) cli_quiet_process(); /* rank 0 reports; the others only their errors */
            int rc = commands[i].run(argc - 1, argv + 1);
            cli_store_clear();
            /* a failed process ends the whole run: the others may wait for it in an exchange */
            if (comm.size > 1 && rc != 0) tn_comm_abort(&comm, rc);
            tn_comm_finalize(&comm);
            return rc;
        }
    fprintf(stderr, "tubenet: unknown command '%s'\n\n", argv[1]);
    usage(stderr);
    return 2;
}
