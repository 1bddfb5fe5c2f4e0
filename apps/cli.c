#include "io/tpm_cache.h"
#include "cli.h"
#include "options.h"
#include "core/error.h"
#include "core/util.h"
#include "ff/vdw_tpm.h"
#include "io/checkpoint.h"
#include "io/lammps.h"
#include "io/sample.h"
#include "parallel/comm.h"
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* A stage of a distributed recipe that runs on rank 0 alone sees one process (cli_run_alone). */
static int alone = 0;

void cli_run_alone(int on) { alone = on; }

tn_comm cli_comm(void)
{
    return alone ? tn_comm_self() : (tn_comm){.rank = tn_comm_world_rank(), .size = tn_comm_world_size()};
}

int cli_writes(void) { return cli_comm().rank == 0; }

tn_status cli_agree(tn_status st)
{
    const tn_comm comm = cli_comm();
    if (comm.size > 1 && tn_comm_any(&comm, st != TN_OK) && st == TN_OK)
        st = tn_error(TN_ERR_STATE, "stopped: another process failed (its message is on its standard error)");
    return st;
}

int cli_file_exists(const char *path)
{
    const tn_comm comm = cli_comm();
    struct stat sb;
    int there = comm.rank == 0 && stat(path, &sb) == 0;
    tn_comm_broadcast(&comm, &there, sizeof there, 0);
    return there;
}

/* The standard error of a process whose output is suppressed (rank > 0 of a distributed run), -1: none. */
static int error_fd = -1;

void cli_quiet_process(void)
{
    fflush(stdout);
    fflush(stderr);
    error_fd = dup(STDERR_FILENO);
    if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr)) error_fd = -1;
}

int cli_fail(const char *command)
{
    if (error_fd >= 0) { /* another rank: its own errors only (rank 0 reports the shared ones) */
        const char *msg = tn_last_error();
        if (!strstr(msg, "another process failed")) dprintf(error_fd, "tubenet %s (rank %d): error: %s\n", command,
                                                             tn_comm_world_rank(), msg);
        return 1;
    }
    fprintf(stderr, "tubenet %s: error: %s\n", command, tn_last_error());
    return 1;
}

FILE *cli_output_open(tn_atomic_file *out, const char *path)
{
    return tn_atomic_open(out, path) == TN_OK ? out->file : NULL;
}

int cli_check_output(const char *command, const char *option, const char *path, const char *input)
{
    if (!path) return 0;
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash == dir) dir[1] = '\0';
    else if (slash) *slash = '\0';
    else snprintf(dir, sizeof dir, ".");
    struct stat sd, si, so;
    if (stat(dir, &sd) != 0 || !S_ISDIR(sd.st_mode)) {
        fprintf(stderr, "tubenet %s: error: %s %s: the directory %s does not exist\n", command, option, path, dir);
        return 1;
    }
    if (access(dir, W_OK) != 0) {
        fprintf(stderr, "tubenet %s: error: %s %s: the directory %s is not writable\n", command, option, path, dir);
        return 1;
    }
    if (input && stat(input, &si) == 0 && stat(path, &so) == 0 && si.st_dev == so.st_dev && si.st_ino == so.st_ino &&
        S_ISREG(so.st_mode)) {
        fprintf(stderr, "tubenet %s: error: %s %s is the input file: it would be overwritten\n", command, option, path);
        return 1;
    }
    return 0;
}

int cli_guard_checkpoint(const char *command, const char *checkpoint, int resume, int force)
{
    struct stat sb;
    if (!checkpoint || resume || force || stat(checkpoint, &sb) != 0) return 0;
    fprintf(stderr,
            "tubenet %s: error: the checkpoint %s exists (the state of an earlier run): continue that run with "
            "--resume, or start over and replace it with --force\n",
            command, checkpoint);
    return 1;
}

int cli_usage_error(const char *command, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "tubenet %s: ", command);
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\n(see 'tubenet %s --help')\n", command);
    va_end(ap);
    return 2;
}

void cli_sample_options_default(cli_sample_options *o)
{
    memset(o, 0, sizeof *o);
    o->periodic[0] = o->periodic[1] = o->periodic[2] = 1;
}

/* ---- the in-memory hand-over between the stages of a recipe ---- */

enum { STORE_SAMPLES = 4, STORE_TABLES = 4 };
static struct {
    int samples_on;
    long clock;
    struct {
        int used;
        long age;
        char path[1024];
        struct stat file;
        tn_system sys;
    } samples[STORE_SAMPLES];
    struct {
        int used;
        tn_tpm_table t;
    } tables[STORE_TABLES];
} store;

void cli_sample_store_enable(void) { store.samples_on = 1; }

void cli_store_clear(void)
{
    for (int k = 0; k < STORE_SAMPLES; k++)
        if (store.samples[k].used) tn_system_destroy(&store.samples[k].sys);
    for (int k = 0; k < STORE_TABLES; k++)
        if (store.tables[k].used) tn_tpm_table_free(&store.tables[k].t);
    memset(&store, 0, sizeof store);
}

static int same_file(const struct stat *a, const struct stat *b)
{
    return a->st_dev == b->st_dev && a->st_ino == b->st_ino && a->st_size == b->st_size &&
           a->st_mtim.tv_sec == b->st_mtim.tv_sec && a->st_mtim.tv_nsec == b->st_mtim.tv_nsec;
}

tn_status cli_write_sample(const char *path, const tn_system *sys)
{
    if (tn_comm_world_rank() != 0) return TN_OK; /* a distributed run's whole sample is on rank 0 */
    TN_TRY(tn_sample_write(path, sys));
    struct stat sb;
    if (!store.samples_on || stat(path, &sb) != 0 || strlen(path) >= sizeof store.samples[0].path) return TN_OK;
    int slot = 0; /* the same path, else a free slot, else the oldest */
    for (int k = 0; k < STORE_SAMPLES; k++) {
        if (store.samples[k].used && strcmp(store.samples[k].path, path) == 0) {
            slot = k;
            break;
        }
        if (!store.samples[k].used || store.samples[k].age < store.samples[slot].age) slot = k;
        if (!store.samples[slot].used) break;
    }
    if (store.samples[slot].used) tn_system_destroy(&store.samples[slot].sys);
    store.samples[slot].used = tn_sample_copy(sys, &store.samples[slot].sys) == TN_OK; /* else: read from the file */
    store.samples[slot].age = ++store.clock;
    store.samples[slot].file = sb;
    snprintf(store.samples[slot].path, sizeof store.samples[slot].path, "%s", path);
    return TN_OK;
}

/* The stored copy of the sample at path if the file is the one that was written, else 0. */
static int stored_sample(const char *path, tn_system *sys)
{
    struct stat sb;
    if (!store.samples_on || stat(path, &sb) != 0) return 0;
    for (int k = 0; k < STORE_SAMPLES; k++)
        if (store.samples[k].used && strcmp(store.samples[k].path, path) == 0 && same_file(&store.samples[k].file, &sb))
            return tn_sample_copy(&store.samples[k].sys, sys) == TN_OK;
    return 0;
}

const tn_tpm_table *cli_shared_tables(double radius, int quiet)
{
    int free_slot = -1;
    for (int k = 0; k < STORE_TABLES; k++) {
        if (store.tables[k].used && fabs(store.tables[k].t.params.radius - radius) < 1e-9) return &store.tables[k].t;
        if (!store.tables[k].used && free_slot < 0) free_slot = k;
    }
    if (free_slot < 0) { /* more radii than slots (not in one sample): the first slot is reused */
        tn_tpm_table_free(&store.tables[0].t);
        store.tables[0].used = 0;
        free_slot = 0;
    }
    tn_tpm_params p = tn_tpm_default_params(radius);
    int from_cache = 0;
    char path[1024];
    double t0 = tn_wall_time();
    if (tn_tpm_cache_load_or_build(&p, cli_cache_dir(), &store.tables[free_slot].t, &from_cache, path, sizeof path) != TN_OK)
        return NULL;
    store.tables[free_slot].used = 1;
    if (!quiet && !from_cache)
        fprintf(stderr, "tubenet: computed tubular-potential tables for R = %.4f A in %.1f s%s%s\n", radius,
                tn_wall_time() - t0, path[0] ? ", cached in " : "", path);
    return &store.tables[free_slot].t;
}

tn_status cli_equilibrium_gap(double radius, double *gap)
{
    const tn_tpm_table *t = cli_shared_tables(radius, 0);
    if (!t) return TN_ERR_IO; /* the message is the table loader's */
    *gap = t->h_eq - 2.0 * radius;
    return TN_OK;
}

static tn_status load_system_here(const char *path, const cli_sample_options *o, tn_system *sys);

/* A distributed run reads its input on rank 0 (the context scatters it); the other ranks get an empty
 * system with the sample's step and time, or rank 0's failure. */
static tn_status shared_read_outcome(tn_status st, const char *path, tn_system *sys)
{
    const tn_comm comm = cli_comm();
    struct {
        int status;
        long step;
        double time;
    } h = {st, comm.rank == 0 && st == TN_OK ? sys->step : 0, comm.rank == 0 && st == TN_OK ? sys->time : 0.0};
    tn_comm_broadcast(&comm, &h, sizeof h, 0);
    if (comm.rank == 0) return st;
    if (h.status != TN_OK) return tn_error((tn_status)h.status, "%s: rank 0 could not read it", path);
    double lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
    int periodic[3] = {0, 0, 0};
    tn_box box;
    tn_box_set(&box, lo, hi, periodic);
    tn_system_init(sys, &box);
    sys->step = h.step;
    sys->time = h.time;
    return TN_OK;
}

tn_status cli_load_system(const char *path, const cli_sample_options *o, tn_system *sys)
{
    const tn_comm comm = cli_comm();
    if (comm.size == 1) return load_system_here(path, o, sys);
    tn_status st = comm.rank == 0 ? load_system_here(path, o, sys) : TN_OK;
    return shared_read_outcome(st, path, sys);
}

tn_status cli_checkpoint_read(const char *path, tn_system *sys, tn_checkpoint_meta *meta)
{
    const tn_comm comm = cli_comm();
    if (comm.size == 1) return tn_checkpoint_read(path, sys, meta);
    tn_status st = comm.rank == 0 ? tn_checkpoint_read(path, sys, meta) : TN_OK;
    struct {
        uint64_t seed;
        int forces_valid;
    } m = {meta->seed, meta->forces_valid};
    tn_comm_broadcast(&comm, &m, sizeof m, 0);
    meta->seed = m.seed;
    meta->forces_valid = m.forces_valid;
    if (comm.rank != 0) meta->extra_out = NULL; /* an experiment's state stays on rank 0 */
    return shared_read_outcome(st, path, sys);
}

static tn_status load_system_here(const char *path, const cli_sample_options *o, tn_system *sys)
{
    if (!o->have_data_options && stored_sample(path, sys)) return TN_OK;
    if (tn_sample_detect(path)) {
        if (o->have_data_options)
            return tn_error(TN_ERR_INPUT, "%s is a tubenet sample: it carries its chirality, rest lengths, periodicity and "
                                          "masses; --chirality, --segment-length, --periodic and --file-masses are for "
                                          "LAMMPS data files",
                            path);
        return tn_sample_read(path, sys);
    }
    FILE *probe = fopen(path, "r");
    if (!probe) return tn_error(TN_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    fclose(probe);
    if (!o->have_chirality)
        return tn_error(TN_ERR_INPUT,
                        "%s is not a tubenet sample; to read it as a LAMMPS data file give --chirality N,M", path);
    tn_lammps_read_options lo = {.n1 = o->n1, .n2 = o->n2, .segment_length0 = o->segment_length0,
                                 .use_file_masses = o->use_file_masses};
    memcpy(lo.periodic, o->periodic, sizeof lo.periodic);
    return tn_lammps_data_read(path, &lo, sys);
}

void cli_json_begin(cli_json *j)
{
    j->out = stdout;
    j->n_fields = 0;
    fputc('{', j->out);
}

static void json_key(cli_json *j, const char *key)
{
    fprintf(j->out, "%s\"%s\": ", j->n_fields++ ? ", " : "", key);
}

void cli_json_number(cli_json *j, const char *key, double value)
{
    json_key(j, key);
    if (isfinite(value)) fprintf(j->out, "%.12g", value);
    else fputs("null", j->out);
}

void cli_json_integer(cli_json *j, const char *key, long value)
{
    json_key(j, key);
    fprintf(j->out, "%ld", value);
}

void cli_json_string(cli_json *j, const char *key, const char *value)
{
    json_key(j, key);
    fputc('"', j->out);
    for (const char *c = value; *c; c++) {
        if (*c == '"' || *c == '\\') fputc('\\', j->out);
        fputc(*c, j->out);
    }
    fputc('"', j->out);
}

void cli_json_raw(cli_json *j, const char *key, const char *raw_json)
{
    json_key(j, key);
    fputs(raw_json, j->out);
}

void cli_json_end(cli_json *j) { fputs("}\n", j->out); }

const char *cli_cache_dir(void)
{
    static char buffer[1024];
    return tn_tpm_cache_default_dir(buffer, sizeof buffer);
}

tn_status cli_sim_init(tn_sim *sim, const tn_sim_config *config, tn_system *sys, int quiet)
{
    tn_sim_config c = *config;
    if (c.vdw && !c.shared_tables && sys->n_types > 0) {
        c.shared_tables = cli_shared_tables(sys->types[0].radius, quiet);
        if (!c.shared_tables) {
            tn_system_destroy(sys);
            return TN_ERR_IO;
        }
    }
    config = &c;
    TN_TRY(tn_sim_init(sim, config, sys));
    if (!quiet && sim->table_computed)
        fprintf(stderr, "tubenet: computed tubular-potential tables for (%d,%d) in %.1f s%s%s\n", sim->sys.types[0].n1,
                sim->sys.types[0].n2, sim->table_seconds, sim->table_path[0] ? ", cached in " : "", sim->table_path);
    return TN_OK;
}

void cli_cl_options_default(cli_cl_options *o, const char *preset)
{
    *o = (cli_cl_options){.preset = preset, .r0 = -1, .eps0 = -1, .a = -1, .gamma = -1, .r_star = -1, .r_cut = -1, .gbm = NULL};
}

tn_status cli_cl_params(const cli_cl_options *o, tn_cl_params *p, char *name, size_t name_size)
{
    TN_TRY(tn_cl_preset(o->preset, p));
    if (o->r0 > 0) p->r0 = o->r0;
    if (o->eps0 > 0) p->eps0 = o->eps0;
    if (o->a > 0) p->a = o->a;
    if (o->gamma > 0) p->gamma = o->gamma;
    if (o->r_star > 0) p->r_star = o->r_star;
    if (o->r_cut > 0) p->r_cut = o->r_cut;
    if (!(p->r_cut > p->r_star))
        return tn_error(TN_ERR_INPUT, "cross-link cutoff: r_* = %g A must be below r_c = %g A", p->r_star, p->r_cut);
    if (o->gbm) p->gbm = strcmp(o->gbm, "cc") == 0 ? TN_GBM_CENTER : TN_GBM_SURFACE;
    int custom = o->r0 > 0 || o->eps0 > 0 || o->a > 0 || o->gamma > 0 || o->r_star > 0 || o->r_cut > 0 || o->gbm;
    snprintf(name, name_size, "%.20s%s", o->preset, custom ? "_custom" : "");
    return TN_OK;
}

void cli_png_path(const char *plot, const char *csv, char *out, size_t n)
{
    if (plot) {
        snprintf(out, n, "%s", plot);
        return;
    }
    snprintf(out, n, "%s", csv);
    char *dot = strrchr(out, '.');
    if (dot && !strchr(dot, '/')) *dot = 0;
    strncat(out, ".png", n - strlen(out) - 1);
}

void cli_json_pullout_summary(cli_json *j, const tn_pullout_summary *s)
{
    cli_json_number(j, "E_p_GPa", s->stiffness);
    cli_json_number(j, "E_p_at_zero_GPa", s->stiffness_at_zero);
    cli_json_number(j, "S_p_max_GPa", s->max_stress);
    cli_json_number(j, "dz_max_A", s->dz_at_max);
}

void cli_print_pullout_stiffness(const tn_pullout_summary *s, double secant, double fit_range)
{
    printf("E_p = %.4g GPa (secant over the first %.3g A; slope at 0 from a quadratic fit over %.3g A: %.4g GPa)\n",
           s->stiffness, secant, fit_range, s->stiffness_at_zero);
}

tn_status cli_report_cl_network(const tn_system *sys, cli_json *j, const char *command)
{
    if (sys->crosslinks.n == 0) return TN_OK;
    tn_cl_network net;
    tn_status st = tn_cl_network_analyze(sys, &net);
    if (st != TN_OK) return st;
    char missing[16] = ""; /* periodic axes no cluster spans, e.g. "x and y" */
    for (int a = 0; a < 3; a++)
        if (sys->box.periodic[a] && !(net.spanning_fraction[a] > 0)) {
            size_t l = strlen(missing);
            snprintf(missing + l, sizeof missing - l, "%s%c", l ? " and " : "", 'x' + a);
        }
    if (j) {
        cli_json_integer(j, "cl_tube_pairs", net.tube_pairs);
        cli_json_number(j, "cl_partners_per_tube", net.partners_per_tube);
        cli_json_integer(j, "cl_max_per_pair", net.max_per_pair);
        cli_json_number(j, "cl_linked_fraction", net.linked_fraction);
        cli_json_number(j, "cl_largest_cluster_fraction", net.largest_cluster_fraction);
        cli_json_number(j, "cl_spanning_fraction_x", net.spanning_fraction[0]);
        cli_json_number(j, "cl_spanning_fraction_y", net.spanning_fraction[1]);
        cli_json_number(j, "cl_spanning_fraction_z", net.spanning_fraction[2]);
    } else {
        printf("CL network: %ld intact CLs join %ld tube pairs (%.3g partners per tube, at most %ld CLs on one pair), "
               "%.1f %% of the tubes linked; largest cluster %ld tubes (%.1f %% of the mass); mass in clusters spanning "
               "the box along x %.1f %%, y %.1f %%, z %.1f %%\n",
               net.crosslinks, net.tube_pairs, net.partners_per_tube, net.max_per_pair, 100 * net.linked_fraction,
               net.largest_cluster_tubes, 100 * net.largest_cluster_fraction, 100 * net.spanning_fraction[0],
               100 * net.spanning_fraction[1], 100 * net.spanning_fraction[2]);
    }
    if (net.crosslinks > 0 && missing[0])
        fprintf(stderr,
                "tubenet %s: warning: no CL-joined cluster of tubes wraps around the periodic box along %s (largest "
                "cluster %.1f %% of the tube mass, %.3g CL partners per tube, %ld tube pairs for %ld CLs, up to %ld on "
                "one pair): the CL network does not percolate there (a deformable part shorter than the box may still "
                "be bridged: `deform` reports clip_connected_fraction). More CL contacts come with a higher CL density "
                "or longer tubes; straight dispersed tubes touch within the CL range (gap < r_c) at few places, a short "
                "relaxation before the insertion brings more crossings into contact (docs/recipes.md, dispersed "
                "networks)\n",
                command, missing, 100 * net.largest_cluster_fraction, net.partners_per_tube, net.tube_pairs,
                net.crosslinks, net.max_per_pair);
    return TN_OK;
}

/* ---- the shared option groups ---- */

void cli_ff_args_default(cli_ff_args *a) { memset(a, 0, sizeof *a); }

static tn_status parse_pistons(void *base, const char *value)
{
    cli_ff_args *a = base;
    char buf[128], *comma;
    snprintf(buf, sizeof buf, "%s", value);
    if (!(comma = strchr(buf, ','))) return tn_error(TN_ERR_INPUT, "--pistons '%s' must be LO,HI", value);
    *comma = 0;
    TN_TRY(tn_parse_quantity(buf, TN_DIM_LENGTH, "--pistons", &a->piston_lo));
    TN_TRY(tn_parse_quantity(comma + 1, TN_DIM_LENGTH, "--pistons", &a->piston_hi));
    if (!(a->piston_hi > a->piston_lo)) return tn_error(TN_ERR_INPUT, "--pistons: %s must have LO < HI", value);
    a->pistons = 1;
    return TN_OK;
}

const cli_option cli_ff_group[] = {
    {.name = "no-buckling", .kind = CLI_FLAG, .offset = offsetof(cli_ff_args, no_buckling), .help = "harmonic bending only"},
    {.name = "no-vdw", .kind = CLI_FLAG, .offset = offsetof(cli_ff_args, no_vdw),
     .help = "leave out the tubular van der Waals term"},
    {.name = "vdw-mode", .kind = CLI_CHOICE, .offset = offsetof(cli_ff_args, vdw_mode), .choices = "chain|segment",
     .arg = "MODE", .help = "chain (default: segment-chain assembly, spec 3.7) or segment (pairwise)"},
    {.name = "pistons", .kind = CLI_CUSTOM, .parse = parse_pistons, .arg = "LO,HI",
     .help = "walls normal to z at z = LO and HI (films, Section 3.2): harmonic repulsion of\n"
             "nodes within R_T + 1 A of a wall"},
    {.name = "piston-stiffness", .kind = CLI_QUANTITY, .dim = TN_DIM_PRESSURE, .range = CLI_POSITIVE,
     .offset = offsetof(cli_ff_args, piston_stiffness), .arg = "K", .help = "of the walls (default 1 eV/A^3)"},
    {0}};

tn_sim_config cli_sim_config_of(const cli_ff_args *a)
{
    tn_ff_options ff = tn_ff_default_options();
    ff.bend_params.buckling = !a->no_buckling;
    ff.vdw_segment_segment = a->vdw_mode == 1;
    if (a->pistons) {
        ff.pistons = 1;
        ff.walls = tn_wall_default_params(2, 0, 0);
        ff.walls.lo = a->piston_lo, ff.walls.hi = a->piston_hi;
        if (a->piston_stiffness > 0) ff.walls.stiffness = a->piston_stiffness;
    }
    tn_sim_config c = tn_sim_default_config();
    c.ff = ff;
    c.vdw = !a->no_vdw;
    c.table_cache_dir = cli_cache_dir();
    c.comm = cli_comm(); /* several under mpirun */
    return c;
}

static tn_status parse_chirality(void *base, const char *value)
{
    cli_sample_options *o = base;
    o->have_data_options = 1;
    TN_TRY(tn_parse_chirality(value, &o->n1, &o->n2));
    o->have_chirality = 1;
    return TN_OK;
}

static tn_status parse_segment_length(void *base, const char *value)
{
    cli_sample_options *o = base;
    o->have_data_options = 1;
    TN_TRY(tn_parse_quantity(value, TN_DIM_LENGTH, "--segment-length", &o->segment_length0));
    if (!(o->segment_length0 > 0.0)) return tn_error(TN_ERR_INPUT, "--segment-length: %s must be positive", value);
    return TN_OK;
}

static tn_status parse_periodic(void *base, const char *value)
{
    cli_sample_options *o = base;
    o->have_data_options = 1;
    o->periodic[0] = o->periodic[1] = o->periodic[2] = 0;
    if (strcmp(value, "none") == 0) return TN_OK;
    for (const char *c = value; *c; c++) {
        if (*c < 'x' || *c > 'z')
            return tn_error(TN_ERR_INPUT, "--periodic: '%s' must list axes from x, y, z or be 'none'", value);
        o->periodic[*c - 'x'] = 1;
    }
    return TN_OK;
}

static tn_status parse_file_masses(void *base, const char *value)
{
    cli_sample_options *o = base;
    o->have_data_options = 1;
    o->use_file_masses = 1;
    return TN_OK;
}

const cli_option cli_sample_group[] = {
    {.name = "chirality", .kind = CLI_CUSTOM, .parse = parse_chirality, .arg = "N,M",
     .help = "LAMMPS data files: chirality of the tubes (required for data files)"},
    {.name = "segment-length", .kind = CLI_CUSTOM, .parse = parse_segment_length, .arg = "L",
     .help = "LAMMPS data files: rest length of every segment (default: from the geometry)"},
    {.name = "periodic", .kind = CLI_CUSTOM, .parse = parse_periodic, .arg = "AXES",
     .help = "LAMMPS data files: periodic axes, e.g. xy, xyz (default), none"},
    {.name = "file-masses", .kind = CLI_FLAG, .parse = parse_file_masses,
     .help = "LAMMPS data files: node masses from the Masses section (default: from chirality)"},
    {0}};

static tn_status parse_gbm(void *base, const char *value)
{
    if (strcmp(value, "cc") != 0 && strcmp(value, "ss") != 0)
        return tn_error(TN_ERR_INPUT, "--gbm: '%s' must be cc (centre-to-centre) or ss (surface-to-surface)", value);
    ((cli_cl_options *)base)->gbm = value;
    return TN_OK;
}

#define CL(member) offsetof(cli_cl_options, member)
const cli_option cli_cl_group[] = {
    {.name = "preset", .kind = CLI_TEXT, .offset = CL(preset), .arg = "NAME",
     .help = "CL parameters: PL_1, PL_2, PH_1, PH_2 ((26,0), Table 2.2) or SS_10_10"},
    {.name = "r0", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = CL(r0), .arg = "L",
     .help = "override the preset: equilibrium CL length"},
    {.name = "eps0", .kind = CLI_QUANTITY, .dim = TN_DIM_ENERGY, .range = CLI_POSITIVE, .offset = CL(eps0), .arg = "E",
     .help = "well depth"},
    {.name = "a", .kind = CLI_QUANTITY, .dim = TN_DIM_INV_LENGTH, .range = CLI_POSITIVE, .offset = CL(a), .arg = "K",
     .help = "Morse parameter"},
    {.name = "gamma", .kind = CLI_QUANTITY, .dim = TN_DIM_NONE, .range = CLI_POSITIVE, .offset = CL(gamma), .arg = "G",
     .help = "direction parameter"},
    {.name = "gbm", .kind = CLI_CUSTOM, .parse = parse_gbm, .arg = "cc|ss", .help = "geometric bond model"},
    {.name = "r-star", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = CL(r_star), .arg = "L",
     .help = "start of the CL cutoff, Eq. 2.34 (default 3.2A)"},
    {.name = "r-cut", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = CL(r_cut), .arg = "L",
     .help = "end of the CL cutoff (default 4.4A; a CL breaks at r_c)"},
    {0}};
#undef CL
