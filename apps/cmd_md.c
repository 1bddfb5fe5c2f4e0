/* tubenet md SAMPLE: molecular dynamics with logging, dumps, checkpoints and resume. */
#include "cli.h"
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

static const char *md_help =
    "usage: tubenet md SAMPLE --steps N [options]\n\n"
    "Velocity-Verlet dynamics of the mesoscopic force field; NVE unless --temp is given.\n\n"
    "  --steps N              last step of the run (a resumed run continues to the same N)\n"
    "  --run N                or: N steps after the SAMPLE's own step (recipes chain md stages so)\n"
    "  --dt T                 time step (default 5fs x shortest segment / 2nm, see docs/model.md)\n"
    "  --temp T               Berendsen thermostat target temperature, e.g. 300K\n"
    "  --tau T                Berendsen coupling time (default 1ps)\n"
    "  --init-temp T          draw Maxwell-Boltzmann velocities at T before the run (zero momentum)\n"
    "  --seed S               random seed (default 1)\n"
    "  --thermo FILE          thermodynamic log as CSV (units in the column names)\n"
    "  --thermo-every N       steps between log rows (default 100)\n"
    "  --dump FILE            LAMMPS text dump for OVITO (id mol type x y z ix iy iz v f c_pe buckled)\n"
    "  --dump-every N         steps between frames (default 1000)\n"
    "  --out FILE             final state as a tubenet sample\n"
    "  --checkpoint FILE      binary checkpoint, written atomically every --checkpoint-every steps and at the end\n"
    "  --checkpoint-every N   (default 10000)\n"
    "  --resume               continue from --checkpoint FILE if it exists (same options otherwise);\n"
    "                         thermo and dump files are cut back to the checkpoint and appended\n"
    "  --force                start over although --checkpoint FILE exists (refused otherwise)\n"
    "  --no-buckling          harmonic bending only\n"
    "  --no-vdw               leave out the tubular van der Waals term\n"
    "  --vdw-mode MODE        chain (default: segment-chain assembly, spec 3.7) or segment (pairwise)\n"
    "  --pistons LO,HI        walls normal to z at z = LO and HI (films, Section 3.2): harmonic repulsion of\n"
    "                         nodes within R_T + 1 A of a wall; --piston-stiffness K (default 1 eV/A^3)\n"
    "  --barostat AXES        Berendsen pressure coupling along AXES (e.g. xy for a film, xyz for a fibre)\n"
    "  --pressure P           target pressure (default 0)  --tau-p T (default 10ps)\n"
    "  --compressibility B    beta in 1/GPa or A^3/eV (default 1/GPa)\n"
    "  --quiet                no progress line\n"
    "  --json                 one JSON object on stdout: steps, wall_s, node_steps_per_s, ns_per_day,\n"
    "                         stretch_eV, bend_eV, vdw_eV, crosslink_eV, potential_eV, kinetic_eV, total_eV,\n"
    "                         temperature_K, initial_total_eV, buckled_nodes, crosslinks, broken_crosslinks,\n"
    "                         vdw_chain_visits, vdw_chain_blended_fraction, vdw_chain_pairwise_fraction (chain\n"
    "                         visits of the run blended into / in the segment-segment form: kinked chains)\n";

typedef struct {
    const char *sample, *thermo, *dump, *out, *checkpoint;
    long steps, thermo_every, dump_every, checkpoint_every;
    int have_steps, have_run, resume, force, quiet, json, have_init_temp, have_dt, no_vdw;
    long run;
    double init_temp, piston_stiffness;
    unsigned long seed;
    tn_md_params md;
    tn_ff_options ff;
    cli_sample_options sample_opts;
} md_options;

static int parse(int argc, char **argv, md_options *o)
{
    static const char *const flags[] = {"json", "no-buckling", "no-vdw", "help", "resume", "force", "quiet", "file-masses", NULL};
    memset(o, 0, sizeof *o);
    o->thermo_every = 100;
    o->dump_every = 1000;
    o->checkpoint_every = 10000;
    o->seed = 1;
    o->md = tn_md_default_params();
    o->ff = tn_ff_default_options();
    cli_sample_options_default(&o->sample_opts);
    cli_args args;
    static const char *const valued[] = {"steps", "run", "dt", "temp", "tau", "init-temp", "seed", "thermo", "thermo-every", "dump", "dump-every", "out", "checkpoint", "checkpoint-every", "vdw-mode", "pistons", "piston-stiffness", "barostat", "pressure", "tau-p", "compressibility", CLI_SAMPLE_VALUED, NULL};
    cli_args_init(&args, argc, argv, flags, valued);
    const char *name, *value;
    int got;
    while ((got = cli_args_next(&args, &name, &value)) > 0) {
        tn_status st = TN_OK;
        long v;
        if (!name) {
            if (o->sample) return cli_usage_error("md", "more than one SAMPLE given ('%s')", value);
            o->sample = value;
        } else if (strcmp(name, "help") == 0) {
            printf("%s\n%s", md_help, cli_sample_options_help);
            exit(0);
        } else if (strcmp(name, "steps") == 0) {
            st = cli_long(name, value, 0, &o->steps);
            o->have_steps = 1;
        } else if (strcmp(name, "run") == 0) {
            st = cli_long(name, value, 0, &o->run);
            o->have_run = 1;
        } else if (strcmp(name, "dt") == 0) {
            st = cli_quantity(name, value, TN_DIM_TIME, &o->md.dt);
            o->have_dt = 1;
            if (st == TN_OK && !(o->md.dt > 0.0)) st = tn_error(TN_ERR_INPUT, "--dt: %s must be positive", value);
        } else if (strcmp(name, "temp") == 0) {
            st = cli_quantity(name, value, TN_DIM_TEMPERATURE, &o->md.target_temperature);
            if (st == TN_OK && !(o->md.target_temperature >= 0.0))
                st = tn_error(TN_ERR_INPUT, "--temp: %s must be >= 0 K", value);
            o->md.thermostat = 1;
        } else if (strcmp(name, "tau") == 0) {
            st = cli_quantity(name, value, TN_DIM_TIME, &o->md.tau);
            if (st == TN_OK && !(o->md.tau > 0.0)) st = tn_error(TN_ERR_INPUT, "--tau: %s must be positive", value);
        } else if (strcmp(name, "init-temp") == 0) {
            st = cli_quantity(name, value, TN_DIM_TEMPERATURE, &o->init_temp);
            if (st == TN_OK && !(o->init_temp >= 0.0)) st = tn_error(TN_ERR_INPUT, "--init-temp: %s must be >= 0 K", value);
            o->have_init_temp = 1;
        } else if (strcmp(name, "seed") == 0) {
            st = cli_long(name, value, 0, &v);
            o->seed = (unsigned long)v;
        } else if (strcmp(name, "thermo") == 0) {
            o->thermo = value;
        } else if (strcmp(name, "thermo-every") == 0) {
            st = cli_long(name, value, 1, &o->thermo_every);
        } else if (strcmp(name, "dump") == 0) {
            o->dump = value;
        } else if (strcmp(name, "dump-every") == 0) {
            st = cli_long(name, value, 1, &o->dump_every);
        } else if (strcmp(name, "out") == 0) {
            o->out = value;
        } else if (strcmp(name, "checkpoint") == 0) {
            o->checkpoint = value;
        } else if (strcmp(name, "checkpoint-every") == 0) {
            st = cli_long(name, value, 1, &o->checkpoint_every);
        } else if (strcmp(name, "resume") == 0) {
            o->resume = 1;
        } else if (strcmp(name, "force") == 0) {
            o->force = 1;
        } else if (strcmp(name, "quiet") == 0) {
            o->quiet = 1;
        } else if (strcmp(name, "json") == 0) {
            o->json = 1;
        } else if (strcmp(name, "no-buckling") == 0) {
            o->ff.bend_params.buckling = 0;
        } else if (strcmp(name, "no-vdw") == 0) {
            o->no_vdw = 1;
        } else if (strcmp(name, "vdw-mode") == 0) {
            if (strcmp(value, "chain") != 0 && strcmp(value, "segment") != 0)
                return cli_usage_error("md", "--vdw-mode '%s' must be chain or segment", value);
            o->ff.vdw_segment_segment = strcmp(value, "segment") == 0;
        } else if (strcmp(name, "pistons") == 0) {
            char buf[128], *comma;
            snprintf(buf, sizeof buf, "%s", value);
            if (!(comma = strchr(buf, ','))) return cli_usage_error("md", "--pistons '%s' must be LO,HI", value);
            *comma = 0;
            o->ff.pistons = 1;
            o->ff.walls = tn_wall_default_params(2, 0, 0);
            st = cli_quantity(name, buf, TN_DIM_LENGTH, &o->ff.walls.lo);
            if (st == TN_OK) st = cli_quantity(name, comma + 1, TN_DIM_LENGTH, &o->ff.walls.hi);
            if (st == TN_OK && !(o->ff.walls.hi > o->ff.walls.lo))
                st = tn_error(TN_ERR_INPUT, "--pistons: %s must have LO < HI", value);
        } else if (strcmp(name, "piston-stiffness") == 0) {
            st = cli_quantity(name, value, TN_DIM_PRESSURE, &o->piston_stiffness);
            if (st == TN_OK && !(o->piston_stiffness > 0.0))
                st = tn_error(TN_ERR_INPUT, "--piston-stiffness: %s must be positive", value);
        } else if (strcmp(name, "barostat") == 0) {
            o->md.barostat_axes = 0;
            for (const char *c = value; *c; c++) {
                if (*c < 'x' || *c > 'z') return cli_usage_error("md", "--barostat '%s': axes are x, y, z", value);
                o->md.barostat_axes |= 1u << (*c - 'x');
            }
            if (!o->md.barostat_axes) return cli_usage_error("md", "--barostat needs axes, e.g. xy");
        } else if (strcmp(name, "pressure") == 0) {
            st = cli_quantity(name, value, TN_DIM_PRESSURE, &o->md.target_pressure);
        } else if (strcmp(name, "tau-p") == 0) {
            st = cli_quantity(name, value, TN_DIM_TIME, &o->md.tau_p);
        } else if (strcmp(name, "compressibility") == 0) {
            double inv;
            if (strstr(value, "/GPa")) { /* "1/GPa", "0.5/GPa" */
                char buf[64];
                snprintf(buf, sizeof buf, "%s", value);
                *strstr(buf, "/GPa") = 0;
                st = cli_quantity(name, buf, TN_DIM_NONE, &inv);
                o->md.compressibility = inv * TN_EVA3_GPA;
            } else {
                st = cli_quantity(name, value, TN_DIM_NONE, &o->md.compressibility);
            }
            if (st == TN_OK && !(o->md.compressibility > 0))
                st = tn_error(TN_ERR_INPUT, "--compressibility %s must be positive", value);
        } else if (!cli_sample_option(&o->sample_opts, name, value, &st)) {
            return cli_usage_error("md", "unknown option --%s", name);
        }
        if (st != TN_OK) return cli_fail("md");
    }
    if (got < 0) return cli_fail("md");
    if (o->piston_stiffness > 0) o->ff.walls.stiffness = o->piston_stiffness;
    if (!o->sample) return cli_usage_error("md", "missing SAMPLE");
    if (o->have_steps == o->have_run) return cli_usage_error("md", "give one of --steps N (last step) or --run N");
    if (o->resume && !o->checkpoint) return cli_usage_error("md", "--resume needs --checkpoint FILE");
    if (cli_guard_checkpoint("md", o->checkpoint, o->resume, o->force)) return 1;
    if (cli_check_output("md", "--out", o->out, NULL) || cli_check_output("md", "--checkpoint", o->checkpoint, o->sample) ||
        cli_check_output("md", "--thermo", o->thermo, o->sample) || cli_check_output("md", "--dump", o->dump, o->sample))
        return 1;
    /* values far outside the physical range (a bare number is in internal units: ps, K) */
    if (o->have_dt && o->md.dt > 0.05)
        fprintf(stderr, "tubenet md: warning: --dt %g fs is beyond 50 fs (the default for 2 nm segments is 5 fs); "
                        "a bare number is in ps\n", o->md.dt * 1000);
    if (o->md.target_temperature > 1e5 || (o->have_init_temp && o->init_temp > 1e5))
        fprintf(stderr, "tubenet md: warning: a temperature of %g K is beyond 1e5 K (the self-assembly anneal is 10,000 K)\n",
                fmax(o->md.target_temperature, o->have_init_temp ? o->init_temp : 0.0));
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
    *resumed = o->resume && stat(o->checkpoint, &st_buf) == 0;
    if (o->have_run) { /* the last step from the SAMPLE's own step (also when resuming from a checkpoint) */
        TN_TRY(cli_load_system(o->sample, &o->sample_opts, sys));
        o->steps = sys->step + o->run;
        tn_system_destroy(sys);
    }
    if (!*resumed) {
        TN_TRY(cli_load_system(o->sample, &o->sample_opts, sys));
        if (o->have_init_temp) tn_velocities_init(sys, o->init_temp, o->seed);
        return TN_OK;
    }
    TN_TRY(tn_checkpoint_read(o->checkpoint, sys, meta));
    free(meta->extra_out), meta->extra_out = NULL; /* md keeps no state of its own */
    if (meta->seed != o->seed && !o->quiet)
        fprintf(stderr, "tubenet md: note: checkpoint seed %lu differs from --seed %lu; using the checkpoint's\n",
                (unsigned long)meta->seed, o->seed);
    if (!o->quiet) fprintf(stderr, "tubenet md: resuming from %s at step %ld\n", o->checkpoint, sys->step);
    tn_status st = TN_OK;
    if (o->thermo) st = tn_log_truncate_after(o->thermo, TN_LOG_CSV, sys->step);
    if (st == TN_OK && o->dump) st = tn_log_truncate_after(o->dump, TN_LOG_LAMMPS_DUMP, sys->step);
    if (st != TN_OK) tn_system_destroy(sys);
    return st;
}

static void report(const md_options *o, const tn_sim *sim, const tn_run *run, double wall)
{
    const tn_system *sys = &sim->sys;
    const tn_thermo_row *row = &run->row;
    long steps_done = sys->step - run->first_step;
    double node_steps = (double)steps_done * sys->n_nodes / (wall > 0 ? wall : 1e-9);
    double ns_per_day = (double)steps_done * sim->md.params.dt * 1e-3 / (wall > 0 ? wall : 1e-9) * 86400.0;
    if (!o->json) {
        printf("steps %ld (to step %ld, t = %.6g ps) in %.3f s: %.4g node-steps/s, %.4g ns/day\n", steps_done, sys->step,
               sys->time, wall, node_steps, ns_per_day);
        printf("final: stretch %.9g eV, bend %.9g eV, kinetic %.9g eV, total %.9g eV (start %.9g eV), T = %.4g K, "
               "%d buckled nodes\n",
               row->energy[TN_TERM_STRETCH], row->energy[TN_TERM_BEND], row->kinetic, row->total, run->initial_total,
               row->temperature, row->buckled_nodes);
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
    cli_json_integer(&j, "nodes", sys->n_nodes);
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
        }
    cli_json_end(&j);
}

int cmd_md(int argc, char **argv)
{
    md_options o;
    int rc = parse(argc, argv, &o);
    if (rc) return rc;
    tn_system sys;
    tn_checkpoint_meta meta = {.seed = o.seed, .forces_valid = 0};
    int resumed;
    if (load_start(&o, &sys, &meta, &resumed) != TN_OK) return cli_fail("md");
    tn_sim sim;
    tn_sim_config config = cli_sim_config(o.ff, o.no_vdw);
    config.md = o.md;
    if (!o.have_dt) config.md.dt = 0.0; /* the recommended step of the sample */
    if (cli_sim_init(&sim, &config, &sys, o.quiet) != TN_OK) return cli_fail("md");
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
    if (o.thermo && (st = tn_thermo_log_open(&thermo, o.thermo, o.thermo_every, resumed)) == TN_OK) obs[n_obs++] = &thermo.base;
    if (st == TN_OK && o.dump && (st = tn_dump_log_open(&dump, o.dump, o.dump_every, resumed)) == TN_OK) obs[n_obs++] = &dump.base;
    if (st == TN_OK && o.checkpoint) {
        tn_checkpointer_init(&checkpoint, o.checkpoint, o.checkpoint_every, &meta);
        if (thermo.log.file) tn_checkpointer_add_log(&checkpoint, &thermo.log);
        if (dump.log.file) tn_checkpointer_add_log(&checkpoint, &dump.log);
        obs[n_obs++] = &checkpoint.base;
    }
    if (!o.quiet) {
        tn_progress_init(&progress, 2.0, print_progress, NULL);
        obs[n_obs++] = &progress.base;
    }
    obs[n_obs++] = &final;
    if (st == TN_OK && !o.quiet)
        fprintf(stderr, "tubenet md: %d nodes, %d tubes, dt = %g fs, %s, steps %ld -> %ld, %d thread(s)\n", sim.sys.n_nodes,
                sim.sys.n_tubes, sim.md.params.dt * 1e3, o.md.thermostat ? "Berendsen thermostat" : "NVE", sim.sys.step,
                o.steps, tn_num_threads());
    tn_run run = {.wall_start = tn_wall_time()};
    tn_run_options ro = {.last_step = o.steps, .start_energies = 1};
    if (st == TN_OK) st = tn_run_steps(&sim.md, &sim.sys, &ro, obs, n_obs, &run);
    if (!o.quiet) fputc('\n', stderr);
    const double wall = tn_wall_time() - run.wall_start; /* the steps, not the setup */
    if (st == TN_OK && o.out) st = tn_sample_write(o.out, &sim.sys);
    st = tn_log_file_close(&thermo.log, st);
    st = tn_log_file_close(&dump.log, st);
    if (st == TN_OK) report(&o, &sim, &run, wall);
    tn_sim_destroy(&sim);
    return st == TN_OK ? 0 : cli_fail("md");
}
