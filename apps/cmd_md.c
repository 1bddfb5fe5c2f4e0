/* tubenet md SAMPLE: molecular dynamics with logging, dumps, checkpoints and resume. */
#include "cli.h"
#include "options.h"
#include "core/constants.h"
#include "core/error.h"
#include "core/util.h"
#include "io/checkpoint.h"
#include "io/lammps.h"
#include "io/resume.h"
#include "io/sample.h"
#include "sim/context.h"
#include "sim/observers.h"
#include "ff/vdw_tpm.h"
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char *md_usage =
    "usage: tubenet md SAMPLE --steps N [options]\n\n"
    "Velocity-Verlet dynamics of the mesoscopic force field; NVE unless --temp is given.\n"
    "SAMPLE is a tubenet sample file or a LAMMPS data file (MESOCNT layout: atom_style full, one molecule\n"
    "per tube, consecutive ids along a tube, bonds = segments; give --chirality).\n\n";

typedef struct {
    const char *thermo, *dump, *out, *checkpoint;
    long steps, run, thermo_every, dump_every, checkpoint_every, seed, vdw_every;
    int resume, force, quiet, json;
    double init_temp;
    tn_md_params md;
} md_args;

typedef struct {
    const char *sample;
    md_args a;
    cli_ff_args ff;
    cli_sample_options sample_opts;
    int have_run, have_init_temp, have_dt;
} md_options;

static tn_status parse_barostat(void *base, const char *value)
{
    md_args *a = base;
    a->md.barostat_axes = 0;
    for (const char *c = value; *c; c++) {
        if (*c < 'x' || *c > 'z') return tn_error(TN_ERR_INPUT, "--barostat '%s': axes are x, y, z", value);
        a->md.barostat_axes |= 1u << (*c - 'x');
    }
    if (!a->md.barostat_axes) return tn_error(TN_ERR_INPUT, "--barostat needs axes, e.g. xy");
    return TN_OK;
}

static tn_status parse_compressibility(void *base, const char *value)
{
    md_args *a = base;
    double v;
    if (strstr(value, "/GPa")) { /* "1/GPa", "0.5/GPa" */
        char buf[64];
        snprintf(buf, sizeof buf, "%s", value);
        *strstr(buf, "/GPa") = 0;
        TN_TRY(tn_parse_quantity(buf, TN_DIM_NONE, "--compressibility", &v));
        v *= TN_EVA3_GPA;
    } else {
        TN_TRY(tn_parse_quantity(value, TN_DIM_NONE, "--compressibility", &v));
    }
    if (!(v > 0)) return tn_error(TN_ERR_INPUT, "--compressibility %s must be positive", value);
    a->md.compressibility = v;
    return TN_OK;
}

#define MD(member) offsetof(md_args, member)
static const cli_option md_table[] = {
    {.name = "steps", .kind = CLI_INTEGER, .offset = MD(steps), .arg = "N",
     .help = "last step of the run (a resumed run continues to the same N)"},
    {.name = "run", .kind = CLI_INTEGER, .offset = MD(run), .arg = "N",
     .help = "or: N steps after the SAMPLE's own step (recipes chain md stages so)"},
    {.name = "dt", .kind = CLI_QUANTITY, .dim = TN_DIM_TIME, .range = CLI_POSITIVE, .offset = MD(md.dt), .arg = "T",
     .help = "time step (default 5fs x shortest segment / 2nm, see docs/model.md)"},
    {.name = "temp", .kind = CLI_QUANTITY, .dim = TN_DIM_TEMPERATURE, .range = CLI_NONNEGATIVE,
     .offset = MD(md.target_temperature), .arg = "T", .help = "Berendsen thermostat target temperature, e.g. 300K"},
    {.name = "tau", .kind = CLI_QUANTITY, .dim = TN_DIM_TIME, .range = CLI_POSITIVE, .offset = MD(md.tau), .arg = "T",
     .help = "Berendsen coupling time (default 1ps)"},
    {.name = "init-temp", .kind = CLI_QUANTITY, .dim = TN_DIM_TEMPERATURE, .range = CLI_NONNEGATIVE,
     .offset = MD(init_temp), .arg = "T", .help = "draw Maxwell-Boltzmann velocities at T before the run (zero momentum)"},
    {.name = "seed", .kind = CLI_INTEGER, .offset = MD(seed), .arg = "S", .help = "random seed (default 1)"},
    {.name = "thermo", .kind = CLI_TEXT, .offset = MD(thermo), .arg = "FILE",
     .help = "thermodynamic log as CSV (units in the column names)"},
    {.name = "thermo-every", .kind = CLI_INTEGER, .min = 1, .offset = MD(thermo_every), .arg = "N",
     .help = "steps between log rows (default 100)"},
    {.name = "dump", .kind = CLI_TEXT, .offset = MD(dump), .arg = "FILE",
     .help = "LAMMPS text dump for OVITO (id mol type x y z ix iy iz v f c_pe buckled radius)"},
    {.name = "dump-every", .kind = CLI_INTEGER, .min = 1, .offset = MD(dump_every), .arg = "N",
     .help = "steps between frames (default 1000)"},
    {.name = "out", .kind = CLI_TEXT, .offset = MD(out), .arg = "FILE", .help = "final state as a tubenet sample"},
    {.name = "checkpoint", .kind = CLI_TEXT, .offset = MD(checkpoint), .arg = "FILE",
     .help = "binary checkpoint, written atomically every --checkpoint-every steps and at the end"},
    {.name = "checkpoint-every", .kind = CLI_INTEGER, .min = 1, .offset = MD(checkpoint_every), .arg = "N",
     .help = "(default 10000)"},
    {.name = "resume", .kind = CLI_FLAG, .offset = MD(resume),
     .help = "continue from --checkpoint FILE if it exists (same options otherwise);\n"
             "thermo and dump files are cut back to the checkpoint and appended"},
    {.name = "force", .kind = CLI_FLAG, .offset = MD(force),
     .help = "start over although --checkpoint FILE exists (refused otherwise)"},
    {.name = "barostat", .kind = CLI_CUSTOM, .parse = parse_barostat, .arg = "AXES",
     .help = "Berendsen pressure coupling along AXES (e.g. xy for a film, xyz for a fibre)"},
    {.name = "pressure", .kind = CLI_QUANTITY, .dim = TN_DIM_PRESSURE, .offset = MD(md.target_pressure), .arg = "P",
     .help = "target pressure (default 0)"},
    {.name = "tau-p", .kind = CLI_QUANTITY, .dim = TN_DIM_TIME, .range = CLI_POSITIVE, .offset = MD(md.tau_p),
     .arg = "T", .help = "pressure coupling time (default 10ps)"},
    {.name = "compressibility", .kind = CLI_CUSTOM, .parse = parse_compressibility, .arg = "B",
     .help = "beta in 1/GPa or A^3/eV (default 1/GPa)"},
    {.name = "vdw-every", .kind = CLI_INTEGER, .min = 1, .offset = MD(vdw_every), .arg = "K",
     .help = "multiple time stepping: the tubular vdW term every K steps with K times its impulse\n"
             "(impulse r-RESPA, K <= 16; default 1). Its NVE drift and the self-assembly kinetics at\n"
             "K = 2, 3 are in docs/model.md; log at multiples of K (energies in between carry the\n"
             "cycle's larger fluctuation)"},
    {.name = "quiet", .kind = CLI_FLAG, .offset = MD(quiet), .help = "no progress line"},
    {.name = "json", .kind = CLI_FLAG, .offset = MD(json),
     .help = "one JSON object on stdout: steps, wall_s, node_steps_per_s, ns_per_day,\n"
             "stretch_eV, bend_eV, vdw_eV, crosslink_eV, potential_eV, kinetic_eV, total_eV,\n"
             "temperature_K, initial_total_eV, buckled_nodes, crosslinks, broken_crosslinks,\n"
             "vdw_chain_visits, vdw_chain_blended_fraction, vdw_chain_pairwise_fraction (chain\n"
             "visits of the run blended into / in the segment-segment form: kinked chains),\n"
             "vdw_chain_out_of_reach_fraction, vdw_chain_end_fraction (visits whose equivalent line\n"
             "lay beyond reach / that evaluated a tube end),\n"
             "seconds_stretch, seconds_bend, seconds_vdw, seconds_crosslink, seconds_wall (the piston\n"
             "term), seconds_neighbour, seconds_integrator: where the wall time of the steps went;\n"
             "threads, nodes, build (compiler, build type, instruction set, LTO, PGO);\n"
             "under mpirun also processes, ghosts, ghosts_max, owned_max, bytes_per_step, migrated and\n"
             "imbalance (force-term time of the busiest process over the mean)"},
    {0}};
#undef MD

/* The option tables of the command (recipe keys are checked against them). */
const cli_option *const cmd_md_options[] = {md_table, cli_ff_group, cli_sample_group, NULL};

static int parse(int argc, char **argv, md_options *o)
{
    memset(o, 0, sizeof *o);
    o->a.thermo_every = 100, o->a.dump_every = 1000, o->a.checkpoint_every = 10000, o->a.seed = 1, o->a.vdw_every = 1;
    o->a.md = tn_md_default_params();
    cli_ff_args_default(&o->ff);
    cli_sample_options_default(&o->sample_opts);
    const cli_group groups[] = {{md_table, &o->a}, {cli_ff_group, &o->ff}, {cli_sample_group, &o->sample_opts}, {0}};
    cli_parsed p;
    int rc = cli_parse("md", md_usage, groups, argc, argv, &p);
    if (rc) return rc;
    if (p.n_positional != 1) return cli_usage_error("md", p.n_positional ? "more than one SAMPLE given" : "missing SAMPLE");
    o->sample = p.positional[0];
    o->a.md.thermostat = cli_given(&p, "temp");
    o->have_run = cli_given(&p, "run"), o->have_dt = cli_given(&p, "dt"), o->have_init_temp = cli_given(&p, "init-temp");
    if (cli_given(&p, "steps") == o->have_run) return cli_usage_error("md", "give one of --steps N (last step) or --run N");
    const md_args *a = &o->a;
    if (a->vdw_every > TN_MD_MAX_VDW_EVERY)
        return cli_usage_error("md", "--vdw-every %ld: at most %d", a->vdw_every, TN_MD_MAX_VDW_EVERY);
    o->a.md.vdw_every = (int)a->vdw_every;
    if (a->vdw_every > 1 && (a->thermo_every % a->vdw_every || (a->dump && a->dump_every % a->vdw_every)))
        fprintf(stderr, "tubenet md: note: --vdw-every %ld: log rows and frames between the slow steps show the larger "
                        "energy fluctuation within a cycle; make --thermo-every and --dump-every multiples of %ld\n",
                a->vdw_every, a->vdw_every);
    if (a->resume && !a->checkpoint) return cli_usage_error("md", "--resume needs --checkpoint FILE");
    if (cli_guard_checkpoint("md", a->checkpoint, a->resume, a->force)) return 1;
    if (cli_check_output("md", "--out", a->out, NULL) || cli_check_output("md", "--checkpoint", a->checkpoint, o->sample) ||
        cli_check_output("md", "--thermo", a->thermo, o->sample) || cli_check_output("md", "--dump", a->dump, o->sample))
        return 1;
    /* values far outside the physical range (a bare number is in internal units: ps, K) */
    if (o->have_dt && a->md.dt > 0.05)
        fprintf(stderr, "tubenet md: warning: --dt %g fs is beyond 50 fs (the default for 2 nm segments is 5 fs); "
                        "a bare number is in ps\n", a->md.dt * 1000);
    if (a->md.target_temperature > 1e5 || (o->have_init_temp && a->init_temp > 1e5))
        fprintf(stderr, "tubenet md: warning: a temperature of %g K is beyond 1e5 K (the self-assembly anneal is 10,000 K)\n",
                fmax(a->md.target_temperature, o->have_init_temp ? a->init_temp : 0.0));
    return 0;
}

static void print_progress(void *ctx, const tn_progress_info *p)
{
    char eta[32];
    tn_format_duration(p->eta_s, eta, sizeof eta);
    fprintf(stderr, "\rstep %ld/%ld  t = %.4g ps  %.3g ns/day  %.3g node-steps/s  ETA %s  E_tot = %.8g eV   ", p->step,
            p->last_step, p->time, p->ns_per_day, p->node_steps_per_s, eta, p->total_energy);
}

/* The starting state: the SAMPLE, or the checkpoint of an earlier run (its logs cut back to it). */
static tn_status load_start(md_options *o, tn_system *sys, tn_checkpoint_meta *meta, int *resumed)
{
    struct stat st_buf;
    *resumed = o->a.resume && stat(o->a.checkpoint, &st_buf) == 0;
    if (o->have_run) { /* the last step from the SAMPLE's own step (also when resuming from a checkpoint) */
        TN_TRY(cli_load_system(o->sample, &o->sample_opts, sys));
        o->a.steps = sys->step + o->a.run;
        tn_system_destroy(sys);
    }
    if (!*resumed) {
        TN_TRY(cli_load_system(o->sample, &o->sample_opts, sys));
        if (o->have_init_temp) tn_velocities_init(sys, o->a.init_temp, (uint64_t)o->a.seed);
        return TN_OK;
    }
    TN_TRY(cli_checkpoint_read(o->a.checkpoint, sys, meta));
    free(meta->extra_out), meta->extra_out = NULL; /* md keeps no state of its own */
    if (meta->seed != (uint64_t)o->a.seed && !o->a.quiet)
        fprintf(stderr, "tubenet md: note: checkpoint seed %lu differs from --seed %lu; using the checkpoint's\n",
                (unsigned long)meta->seed, (unsigned long)o->a.seed);
    if (!o->a.quiet) fprintf(stderr, "tubenet md: resuming from %s at step %ld\n", o->a.checkpoint, sys->step);
    tn_status st = TN_OK;
    if (o->a.thermo) st = tn_log_truncate_after(o->a.thermo, TN_LOG_CSV, sys->step);
    if (st == TN_OK && o->a.dump) st = tn_log_truncate_after(o->a.dump, TN_LOG_LAMMPS_DUMP, sys->step);
    if (st != TN_OK) tn_system_destroy(sys);
    return st;
}

static void report(const md_options *o, const tn_sim *sim, const tn_run *run, double wall)
{
    const tn_system *sys = &sim->sys;
    const tn_thermo_row *row = &run->row;
    long steps_done = sys->step - run->first_step;
    double node_steps = (double)steps_done * (double)sim->total_nodes / (wall > 0 ? wall : 1e-9);
    tn_domain_stats all = {0}, most = {0}; /* of a distributed run (collective) */
    if (sim->domain) tn_domain_stats_reduce(sim->domain, &all, &most);
    const int processes = sim->config.comm.size;
    double ns_per_day = (double)steps_done * sim->md.params.dt * 1e-3 / (wall > 0 ? wall : 1e-9) * 86400.0;
    if (!o->a.json) {
        printf("steps %ld (to step %ld, t = %.6g ps) in %.3f s: %.4g node-steps/s, %.4g ns/day\n", steps_done, sys->step,
               sys->time, wall, node_steps, ns_per_day);
        printf("final: stretch %.9g eV, bend %.9g eV, kinetic %.9g eV, total %.9g eV (start %.9g eV), T = %.4g K, "
               "%d buckled nodes\n",
               row->energy[TN_TERM_STRETCH], row->energy[TN_TERM_BEND], row->kinetic, row->total, run->initial_total,
               row->temperature, row->buckled_nodes);
        const tn_run_time_split ts = tn_run_times(run);
        const double total = ts.total > 0 ? ts.total : 1e-30;
        if (sim->domain)
            printf("decomposition: %d processes on a %d x %d x %d grid, ghost width %.4g A; nodes per process %.0f on "
                   "average, %d at most; ghosts %d in all, %d at most per process, %d peers at most; sent per step "
                   "%.4g MB (positions) + %.4g MB (forces); %ld nodes migrated; load imbalance %.3f (force-term time "
                   "of the busiest process over the mean)\n",
                   processes, all.dims[0], all.dims[1], all.dims[2], all.ghost_width,
                   (double)sim->total_nodes / processes, most.owned, all.ghosts, most.ghosts, most.peers,
                   all.forward_bytes / 1e6, all.reverse_bytes / 1e6, all.migrated, ts.imbalance);
        printf("time split: stretch %.1f %%, bend %.1f %%, vdW %.1f %%, CLs %.1f %%, walls %.1f %%, neighbour list %.1f %%, "
               "integrator %.1f %%\n", 100 * ts.term[TN_TERM_STRETCH] / total, 100 * ts.term[TN_TERM_BEND] / total,
               100 * ts.term[TN_TERM_VDW] / total, 100 * ts.term[TN_TERM_CROSSLINK] / total,
               100 * ts.term[TN_TERM_WALL] / total, 100 * ts.neighbour / total, 100 * ts.integrator / total);
        return;
    }
    cli_json j;
    cli_json_begin(&j);
    cli_json_integer(&j, "steps", steps_done);
    cli_json_integer(&j, "final_step", sys->step);
    cli_json_number(&j, "time_ps", sys->time);
    cli_json_number(&j, "wall_s", wall);
    cli_json_number(&j, "node_steps_per_s", node_steps);
    cli_json_number(&j, "ns_per_day", ns_per_day);
    cli_json_integer(&j, "threads", tn_num_threads());
    cli_json_integer(&j, "nodes", sim->total_nodes);
    cli_json_integer(&j, "processes", processes);
    cli_json_string(&j, "build", TUBENET_BUILD); /* compiler, build type, instruction set, LTO, PGO */
    if (sim->domain) {
        cli_json_integer(&j, "ghosts", all.ghosts);
        cli_json_integer(&j, "ghosts_max", most.ghosts);
        cli_json_integer(&j, "owned_max", most.owned);
        cli_json_integer(&j, "bytes_per_step", all.forward_bytes + all.reverse_bytes);
        cli_json_integer(&j, "migrated", all.migrated);
    }
    cli_json_number(&j, "stretch_eV", row->energy[TN_TERM_STRETCH]);
    cli_json_number(&j, "bend_eV", row->energy[TN_TERM_BEND]);
    cli_json_number(&j, "vdw_eV", row->energy[TN_TERM_VDW]);
    cli_json_number(&j, "crosslink_eV", row->energy[TN_TERM_CROSSLINK]);
    cli_json_number(&j, "potential_eV", row->potential);
    cli_json_number(&j, "kinetic_eV", row->kinetic);
    cli_json_number(&j, "total_eV", row->total);
    cli_json_number(&j, "initial_total_eV", run->initial_total);
    cli_json_number(&j, "temperature_K", row->temperature);
    cli_json_integer(&j, "buckled_nodes", row->buckled_nodes);
    cli_json_integer(&j, "crosslinks", row->crosslinks);
    cli_json_integer(&j, "broken_crosslinks", row->broken_crosslinks);
    for (int t = 0; t < sim->ff.n_terms; t++)
        if (sim->ff.terms[t]->kind == TN_TERM_VDW) { /* chain visits of the whole run (segment-chain mode) */
            tn_vdw_chain_stats cs = tn_vdw_tpm_chain_stats_total(sim->ff.terms[t]);
            cli_json_integer(&j, "vdw_chain_visits", cs.chain_visits);
            cli_json_number(&j, "vdw_chain_blended_fraction", cs.chain_visits ? (double)cs.chain_blended / cs.chain_visits : 0.0);
            cli_json_number(&j, "vdw_chain_pairwise_fraction", cs.chain_visits ? (double)cs.chain_fallback / cs.chain_visits : 0.0);
            cli_json_number(&j, "vdw_chain_out_of_reach_fraction",
                            cs.chain_visits ? (double)cs.chain_out_of_reach / cs.chain_visits : 0.0);
            cli_json_number(&j, "vdw_chain_end_fraction", cs.chain_visits ? (double)cs.chain_ends / cs.chain_visits : 0.0);
        }
    const tn_run_time_split ts = tn_run_times(run); /* where the steps' time went */
    for (int k = 0; k < TN_TERM_KIND_COUNT; k++) {
        char key[48];
        snprintf(key, sizeof key, "seconds_%s", tn_term_kind_name((tn_term_kind)k));
        cli_json_number(&j, key, ts.term[k]);
    }
    cli_json_number(&j, "seconds_neighbour", ts.neighbour);
    cli_json_number(&j, "seconds_integrator", ts.integrator);
    if (sim->domain) cli_json_number(&j, "imbalance", ts.imbalance);
    cli_json_end(&j);
}

int cmd_md(int argc, char **argv)
{
    md_options o;
    int rc = parse(argc, argv, &o);
    if (rc) return rc;
    tn_system sys;
    tn_checkpoint_meta meta = {.seed = (uint64_t)o.a.seed, .forces_valid = 0};
    int resumed;
    if (load_start(&o, &sys, &meta, &resumed) != TN_OK) return cli_fail("md");
    tn_sim sim;
    tn_sim_config config = cli_sim_config_of(&o.ff);
    config.md = o.a.md;
    if (!o.have_dt) config.md.dt = 0.0; /* the recommended step of the sample */
    if (cli_sim_init(&sim, &config, &sys, o.a.quiet) != TN_OK) return cli_fail("md");
    sim.md.forces_valid = resumed && meta.forces_valid; /* the checkpoint's forces: a bit-identical continuation */

    tn_thermo_log thermo;
    tn_dump_log dump;
    tn_checkpointer checkpoint;
    tn_progress progress;
    tn_observer final = {.at_end = 1, .needs = {.energy = 1, .virial = 1}}; /* the energies of the report */
    tn_observer *obs[5];
    int n_obs = 0;
    memset(&thermo, 0, sizeof thermo), memset(&dump, 0, sizeof dump);
    tn_status st = TN_OK;
    if (o.a.thermo && (st = tn_thermo_log_open(&thermo, o.a.thermo, o.a.thermo_every, resumed)) == TN_OK) obs[n_obs++] = &thermo.base;
    if (st == TN_OK && o.a.dump && (st = tn_dump_log_open(&dump, o.a.dump, o.a.dump_every, resumed)) == TN_OK) obs[n_obs++] = &dump.base;
    if (st == TN_OK && o.a.checkpoint) {
        tn_checkpointer_init(&checkpoint, o.a.checkpoint, o.a.checkpoint_every, &meta);
        if (thermo.log.file) tn_checkpointer_add_log(&checkpoint, &thermo.log);
        if (dump.log.file) tn_checkpointer_add_log(&checkpoint, &dump.log);
        obs[n_obs++] = &checkpoint.base;
    }
    if (!o.a.quiet) {
        tn_progress_init(&progress, 2.0, print_progress, NULL);
        obs[n_obs++] = &progress.base;
    }
    obs[n_obs++] = &final;
    if (st == TN_OK && !o.a.quiet)
        fprintf(stderr, "tubenet md: %ld nodes, %d tubes, dt = %g fs, %s, steps %ld -> %ld, %d process(es) x %d thread(s)\n",
                sim.total_nodes, sim.sys.n_tubes, sim.md.params.dt * 1e3,
                o.a.md.thermostat ? "Berendsen thermostat" : "NVE", sim.sys.step, o.a.steps, sim.config.comm.size,
                tn_num_threads());
    tn_run run = {.wall_start = tn_wall_time()};
    tn_run_options ro = {.last_step = o.a.steps, .start_energies = 1};
    if (st == TN_OK) st = tn_run_steps(&sim.md, &sim.sys, &ro, obs, n_obs, &run);
    if (!o.a.quiet) fputc('\n', stderr);
    const double wall = tn_wall_time() - run.wall_start; /* the steps, not the setup */
    if (st == TN_OK && o.a.out) { /* the whole sample (gathered on rank 0 in a distributed run) */
        const tn_system *whole;
        st = tn_sim_whole(&sim, &whole);
        if (st == TN_OK) st = cli_write_sample(o.a.out, whole);
    }
    st = tn_log_file_close(&thermo.log, st);
    st = tn_log_file_close(&dump.log, st);
    if (st == TN_OK) report(&o, &sim, &run, wall);
    tn_sim_destroy(&sim);
    return st == TN_OK ? 0 : cli_fail("md");
}
