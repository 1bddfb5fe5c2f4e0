/* tubenet energy SAMPLE: each energy term [eV] and optionally per-node forces. */
#include "cli.h"
#include "options.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include <string.h>

static const char *energy_usage =
    "usage: tubenet energy SAMPLE [options]\n\n"
    "Prints every energy term of the mesoscopic force field (Eq. 2.4) in eV.\n\n";

typedef struct {
    const char *forces;
    int json;
} energy_args;

static const cli_option energy_table[] = {
    {.name = "forces", .kind = CLI_TEXT, .offset = offsetof(energy_args, forces), .arg = "FILE",
     .help = "write per-node forces as CSV: id,tube,k,x_A,y_A,z_A,fx_eV_per_A,fy_eV_per_A,\n"
             "fz_eV_per_A,energy_eV,buckled"},
    {.name = "json", .kind = CLI_FLAG, .offset = offsetof(energy_args, json),
     .help = "one JSON object on stdout: stretch_eV, bend_eV, vdw_eV, crosslink_eV, total_eV,\n"
             "missing_terms, nodes, tubes, buckled_nodes"},
    {0}};

/* The option tables of the command (recipe keys are checked against them). */
const cli_option *const cmd_energy_options[] = {energy_table, cli_ff_group, cli_sample_group, NULL};

static tn_status write_forces(const char *path, const tn_system *sys)
{
    tn_atomic_file f;
    TN_TRY(tn_atomic_open(&f, path));
    fprintf(f.file, "id,tube,k,x_A,y_A,z_A,fx_eV_per_A,fy_eV_per_A,fz_eV_per_A,energy_eV,buckled\n");
    for (int i = 0; i < sys->n_nodes; i++)
        fprintf(f.file, "%ld,%d,%d,%.10g,%.10g,%.10g,%.12g,%.12g,%.12g,%.12g,%d\n", sys->gid[i] + 1, sys->tube[i] + 1,
                sys->k[i], sys->pos[i][0], sys->pos[i][1], sys->pos[i][2], sys->force[i][0], sys->force[i][1],
                sys->force[i][2], sys->node_energy[i], sys->buckled[i]);
    return tn_atomic_commit(&f);
}

int cmd_energy(int argc, char **argv)
{
    energy_args ea = {0};
    cli_ff_args ffa;
    cli_ff_args_default(&ffa);
    cli_sample_options sample_opts;
    cli_sample_options_default(&sample_opts);
    const cli_group groups[] = {{energy_table, &ea}, {cli_ff_group, &ffa}, {cli_sample_group, &sample_opts}, {0}};
    cli_parsed p;
    int prc = cli_parse("energy", energy_usage, groups, argc, argv, &p);
    if (prc) return prc;
    const char *sample_path = NULL;
    if (cli_one_positional("energy", &p, "SAMPLE", &sample_path)) return 2;
    const char *forces_path = ea.forces;
    const int json = ea.json;
    tn_system sys;
    if (cli_load_system(sample_path, &sample_opts, &sys) != TN_OK) return cli_fail("energy");
    tn_sim sim;
    tn_sim_config config = cli_sim_config_of(&ffa);
    if (cli_sim_init(&sim, &config, &sys, json) != TN_OK) return cli_fail("energy");
    sim.md.request = (tn_ff_request){.energy = 1, .virial = 1, .node_energy = 1};
    int rc = 0;
    if (tn_md_compute_forces(&sim.md, &sim.sys) != TN_OK || tn_system_check_finite(&sim.sys, sample_path) != TN_OK ||
        (forces_path && write_forces(forces_path, &sim.sys) != TN_OK)) {
        rc = cli_fail("energy");
    } else {
        const tn_forcefield ff = sim.ff;
        int buckled = 0;
        for (int i = 0; i < sim.sys.n_nodes; i++) buckled += sim.sys.buckled[i];
        char missing[128] = "[";
        for (int k = 0; k < TN_TERM_KIND_COUNT; k++) {
            if (k == TN_TERM_WALL || tn_forcefield_has_kind(&ff, (tn_term_kind)k)) continue;
            snprintf(missing + strlen(missing), sizeof missing - strlen(missing), "%s\"%s\"", strlen(missing) > 1 ? ", " : "",
                     tn_term_kind_name((tn_term_kind)k));
        }
        strcat(missing, "]");
        if (json) {
            cli_json j;
            cli_json_begin(&j);
            cli_json_number(&j, "stretch_eV", ff.energy[TN_TERM_STRETCH]);
            cli_json_number(&j, "bend_eV", ff.energy[TN_TERM_BEND]);
            cli_json_number(&j, "vdw_eV", ff.energy[TN_TERM_VDW]);
            cli_json_number(&j, "crosslink_eV", ff.energy[TN_TERM_CROSSLINK]);
            cli_json_number(&j, "total_eV", ff.potential_energy);
            cli_json_raw(&j, "missing_terms", missing);
            cli_json_integer(&j, "nodes", sim.sys.n_nodes);
            cli_json_integer(&j, "tubes", sim.sys.n_tubes);
            cli_json_integer(&j, "buckled_nodes", buckled);
            cli_json_integer(&j, "crosslinks", sim.sys.crosslinks.n);
            cli_json_integer(&j, "broken_crosslinks", sim.sys.crosslinks.n_broken);
            cli_json_end(&j);
        } else {
            printf("sample      %s: %d tubes, %d nodes, %d segments\n", sample_path, sim.sys.n_tubes, sim.sys.n_nodes,
                   tn_system_segment_count(&sys));
            printf("stretch     %18.9f eV\n", ff.energy[TN_TERM_STRETCH]);
            printf("bend        %18.9f eV   (%d buckled nodes)\n", ff.energy[TN_TERM_BEND], buckled);
            printf("vdw         %18.9f eV%s\n", ff.energy[TN_TERM_VDW],
                   tn_forcefield_has_kind(&ff, TN_TERM_VDW) ? "" : "   (term not available yet: missing_terms in --json)");
            printf("crosslink   %18.9f eV   (%d cross-links, %ld broken)\n", ff.energy[TN_TERM_CROSSLINK],
                   sim.sys.crosslinks.n, sim.sys.crosslinks.n_broken);
            printf("total       %18.9f eV\n", ff.potential_energy);
            if (forces_path) printf("forces      written to %s\n", forces_path);
        }
    }
    tn_sim_destroy(&sim);
    return rc;
}
