/* tubenet deform SAMPLE --tension|--compression: quasi-static loading with clip layers (Section 4.1). */
#include "cli.h"
#include "options.h"
#include "core/constants.h"
#include "core/error.h"
#include "core/util.h"
#include "experiments/deform.h"
#include "io/checkpoint.h"
#include "io/lammps.h"
#include "io/resume.h"
#include "io/plot.h"
#include "io/sample.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char *deform_usage =
    "usage: tubenet deform SAMPLE --tension|--compression [options]\n\n"
    "Releases periodicity along the loading axis (tubes and CLs crossing its boundaries are cut), drives\n"
    "clip layers at both ends apart or together at V_D/2 each (or, with --affine, rescales every position\n"
    "by (L_D + V_D dt)/L_D each step: the modified approach), at a Berendsen temperature, and records\n"
    "the engineering strain and the stress S = (F_1 - F_2)/(2 A) of the forces on the clip layers\n"
    "(tension positive; A = the cross-section normal to the axis: box lengths along periodic axes, tube\n"
    "extent + 2 R_T along others).\n\n";

typedef struct {
    tn_deform_options o;
    tn_md_params md;
    const char *csv, *out, *dump, *maps, *checkpoint;
    double checkpoint_every, dump_every, fit_lo, fit_hi;
    int resume, force, json, quiet, tension, compression;
} deform_args;

static tn_status parse_sample_strain(void *base, const char *value)
{
    double v;
    TN_TRY(tn_parse_quantity(value, TN_DIM_NONE, "--sample-strain", &v));
    if (!(v > 0 && v < 1)) return tn_error(TN_ERR_INPUT, "--sample-strain %s must lie in (0, 1)", value);
    ((deform_args *)base)->o.sample_strain = v;
    return TN_OK;
}

static tn_status parse_fit(void *base, const char *value)
{
    deform_args *a = base;
    char tail;
    if (sscanf(value, "%lf:%lf%c", &a->fit_lo, &a->fit_hi, &tail) != 2 || !(a->fit_hi > a->fit_lo && a->fit_lo >= 0))
        return tn_error(TN_ERR_INPUT, "--fit '%s' must be LO:HI with 0 <= LO < HI", value);
    return TN_OK;
}

#define DA(member) offsetof(deform_args, member)
static const cli_option deform_table[] = {
    {.name = "tension", .kind = CLI_FLAG, .offset = DA(tension), .help = "pull the clip layers apart"},
    {.name = "compression", .kind = CLI_FLAG, .offset = DA(compression), .help = "or push them together"},
    {.name = "axis", .kind = CLI_CHOICE, .choices = "x|y|z", .offset = DA(o.axis), .arg = "x|y|z",
     .help = "loading axis (default x)"},
    {.name = "strain-rate", .kind = CLI_QUANTITY, .dim = TN_DIM_INV_TIME, .range = CLI_POSITIVE, .offset = DA(o.strain_rate),
     .arg = "R", .help = "(default 0.025/ns)"},
    {.name = "max-strain", .kind = CLI_QUANTITY, .dim = TN_DIM_NONE, .range = CLI_POSITIVE, .offset = DA(o.max_strain),
     .arg = "E", .help = "(default 0.05)"},
    {.name = "clip", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = DA(o.clip), .arg = "L",
     .help = "clip-layer width (default 50nm)"},
    {.name = "temperature", .kind = CLI_QUANTITY, .dim = TN_DIM_TEMPERATURE, .range = CLI_NONNEGATIVE,
     .offset = DA(md.target_temperature), .arg = "T", .help = "Berendsen temperature (default 30K)"},
    {.name = "tau", .kind = CLI_QUANTITY, .dim = TN_DIM_TIME, .range = CLI_POSITIVE, .offset = DA(md.tau), .arg = "T",
     .help = "its coupling time (default 1ps)"},
    {.name = "dt", .kind = CLI_QUANTITY, .dim = TN_DIM_TIME, .range = CLI_POSITIVE, .offset = DA(md.dt), .arg = "T",
     .help = "time step (default by segment length)"},
    {.name = "affine", .kind = CLI_FLAG, .offset = DA(o.affine), .help = "the modified approach (all positions rescaled)"},
    {.name = "sample-strain", .kind = CLI_CUSTOM, .parse = parse_sample_strain, .arg = "E",
     .help = "spacing of the curve points (default 1e-4); forces averaged in between"},
    {.name = "fit", .kind = CLI_CUSTOM, .parse = parse_fit, .arg = "LO:HI",
     .help = "modulus from a linear fit over LO <= |eps| <= HI (default 0.001:0.004)"},
    {.name = "eps-threshold", .kind = CLI_QUANTITY, .dim = TN_DIM_NONE, .range = CLI_POSITIVE, .offset = DA(o.eps_threshold),
     .arg = "E", .help = "percolating load-transfer network: segments with |eps| > E (default 0.001),\n"
                         "connected along tubes or by intact CLs to both clip boundaries (Section 4.4)"},
    {.name = "map-cell", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_NONNEGATIVE, .offset = DA(o.map_cell),
     .arg = "L", .help = "films: cell size of the film-plane maps (default 50nm, at most a quarter of the\n"
                         "smaller in-plane span; 0: no maps): local film thickness h (highest z + R_T minus\n"
                         "lowest z - R_T of the cell's nodes), local Poisson coefficient nu = -(h - h0)/(h0 eps)\n"
                         "with cells following the material, and the top-surface relief (height, dominant\n"
                         "wavelengths) of the deformable part"},
    {.name = "bundle-every-strain", .kind = CLI_QUANTITY, .dim = TN_DIM_NONE, .range = CLI_POSITIVE,
     .offset = DA(o.structure_strain), .arg = "E", .help = "<N_B> recorded every E of strain (default 0.005)"},
    {.name = "csv", .kind = CLI_TEXT, .offset = DA(csv), .arg = "FILE",
     .help = "the curve (default deform.csv): strain, stress_MPa, stretch_eV, bend_eV, vdw_eV,\n"
             "crosslink_eV (whole sample), broken_fraction, time_ps, temperature_K,\n"
             "percolating_fraction, mean_bundle_size (nan between records), poisson,\n"
             "relief_height_nm, stretch/bend/vdw/crosslink_deformable_eV (the nodes outside the clip\n"
             "layers: with --affine the clip layers are stretched but held, their U_str grows as\n"
             "eps^2 without load); PNG plots next to it: stress and f_b, PREFIX_energies.png (the\n"
             "deformable part), PREFIX_percolation.png (f_p, <N_B>)"},
    {.name = "maps", .kind = CLI_TEXT, .offset = DA(maps), .arg = "PREFIX",
     .help = "final maps and pictures (default: the CSV name without .csv): PREFIX_poisson.csv\n"
             "and .png, PREFIX_height.csv and .png (top surface), renderings (top and side)\n"
             "PREFIX_strain_*.png (by local strain), PREFIX_height_*.png (by height z),\n"
             "PREFIX_network_*.png (only the percolating load-transfer network)"},
    {.name = "checkpoint", .kind = CLI_TEXT, .offset = DA(checkpoint), .arg = "FILE",
     .help = "binary checkpoint (system + curve so far), written atomically every\n"
             "--checkpoint-every-strain E (default 0.005) and at the end"},
    {.name = "checkpoint-every-strain", .kind = CLI_QUANTITY, .dim = TN_DIM_NONE, .range = CLI_POSITIVE,
     .offset = DA(checkpoint_every), .arg = "E", .help = "(default 0.005)"},
    {.name = "resume", .kind = CLI_FLAG, .offset = DA(resume),
     .help = "continue from --checkpoint FILE if it exists (same SAMPLE and options): the\n"
             "setup is redone from SAMPLE, the dump is cut back to the checkpoint and appended"},
    {.name = "force", .kind = CLI_FLAG, .offset = DA(force),
     .help = "start over although --checkpoint FILE exists (refused otherwise)"},
    {.name = "out", .kind = CLI_TEXT, .offset = DA(out), .arg = "FILE", .help = "the final sample"},
    {.name = "dump", .kind = CLI_TEXT, .offset = DA(dump), .arg = "FILE",
     .help = "LAMMPS dump with the columns strain and network (1: segment in the load-transfer network)"},
    {.name = "dump-every-strain", .kind = CLI_QUANTITY, .dim = TN_DIM_NONE, .range = CLI_POSITIVE, .offset = DA(dump_every),
     .arg = "E", .help = "(default 0.005)"},
    {.name = "quiet", .kind = CLI_FLAG, .offset = DA(quiet), .help = "no progress line"},
    {.name = "json", .kind = CLI_FLAG, .offset = DA(json),
     .help = "modulus_GPa, strength_MPa, strain_at_strength, elastic_limit_strain,\n"
             "broken_fraction, percolating_fraction (at S_max), poisson_mean (at the end),\n"
             "relief_height_nm, relief_wavelength_nm (along the axis), relief_wavelength_cross_nm,\n"
             "relief_1d_fraction, mean_bundle_size_initial, mean_bundle_size_final,\n"
             "cut_segments, cut_crosslinks, clip_connected_fraction (before loading, the mass\n"
             "joined to both clip layers through tubes and intact CLs; a warning when 0),\n"
             "area_nm2, length_nm, wall_s"},
    {0}};
#undef DA

/* The option tables of the command (recipe keys are checked against them). */
const cli_option *const cmd_deform_options[] = {deform_table, cli_ff_group, cli_sample_group, NULL};

typedef struct {
    const char *sample;
    deform_args a;
    cli_ff_args ff;
    cli_sample_options so;
} deform_options;

static int parse(int argc, char **argv, deform_options *d)
{
    memset(d, 0, sizeof *d);
    deform_args *a = &d->a;
    a->o = tn_deform_default_options();
    a->md = tn_md_default_params();
    a->md.thermostat = 1, a->md.target_temperature = 30.0, a->md.tau = 1.0, a->md.dt = 0.0; /* 0: by segment length */
    a->csv = "deform.csv", a->checkpoint_every = 0.005, a->dump_every = 0.005, a->fit_lo = 0.001, a->fit_hi = 0.004;
    cli_ff_args_default(&d->ff);
    cli_sample_options_default(&d->so);
    const cli_group groups[] = {{deform_table, a}, {cli_ff_group, &d->ff}, {cli_sample_group, &d->so}, {0}};
    cli_parsed p;
    int rc = cli_parse("deform", deform_usage, groups, argc, argv, &p);
    if (rc) return rc;
    if (cli_one_positional("deform", &p, "SAMPLE", &d->sample)) return 2;
    if (a->tension == a->compression) return cli_usage_error("deform", "give one of --tension or --compression");
    if (a->resume && !a->checkpoint) return cli_usage_error("deform", "--resume needs --checkpoint FILE");
    if (cli_guard_checkpoint("deform", a->checkpoint, a->resume, a->force)) return 1;
    if (cli_check_output("deform", "--out", a->out, NULL) || cli_check_output("deform", "--checkpoint", a->checkpoint, d->sample) ||
        cli_check_output("deform", "--csv", a->csv, d->sample) || cli_check_output("deform", "--dump", a->dump, d->sample) ||
        cli_check_output("deform", "--maps", a->maps, d->sample))
        return 1;
    a->o.compression = a->compression;
    return 0;
}

typedef struct {
    FILE *dump;
    long stride, count;
    int quiet;
    double start, max_strain, last, eps_th;
    const tn_deform_curve *curve;
    tn_deform_fields fields;
    tn_status status;
} deform_ctx;

static void on_point(void *v, const tn_system *sys, const tn_deform_point *p, double fraction)
{
    deform_ctx *c = v;
    c->count++;
    if (c->dump && c->count % c->stride == 0 && c->status == TN_OK) {
        c->status = tn_deform_fields_fill(&c->fields, sys, c->curve, c->eps_th);
        const char *names[2] = {"strain", "network"};
        const double *vals[2] = {c->fields.node_strain, c->fields.node_network};
        if (c->status == TN_OK) c->status = tn_lammps_dump_frame_ex(c->dump, sys, 2, names, vals);
    }
    if (c->quiet) return;
    double now = tn_wall_time();
    if (now - c->last < 2.0 && fraction < 1.0) return;
    c->last = now;
    char eta[32];
    tn_format_duration(fraction > 0 ? (now - c->start) * (1 - fraction) / fraction : 0.0, eta, sizeof eta);
    fprintf(stderr, "\rstep %ld  strain %.5f/%.4g  S = %.5g MPa  broken %.3f%%  T = %.3g K  ETA %s   ", sys->step,
            p->strain, c->max_strain, p->stress * 1e3, 100 * p->broken_fraction, p->temperature, eta);
}

static tn_status write_checkpoint(void *v, const tn_system *sys, const tn_deform_state *state)
{
    const char *path = v;
    void *buf;
    size_t size;
    TN_TRY(tn_deform_state_pack(state, &buf, &size));
    tn_checkpoint_meta meta = {.seed = 0, .forces_valid = 0, .extra = buf, .extra_size = size};
    tn_status st = tn_checkpoint_write(path, sys, &meta);
    free(buf);
    return st;
}

/* A run's state: the context over the released sample, its resume state, the curve and the outputs. */
typedef struct {
    tn_sim sim;
    long cut, cut_cl;
    double connected;
    int resumed, have_ck;
    tn_system ck_sys;
    tn_checkpoint_meta ck_meta;
    tn_deform_state ck_state;
    tn_deform_curve curve;
    tn_deform_summary summary;
    deform_ctx ctx;
    tn_deform_maps maps;
    char png[1024], prefix[1024];
} deform_run;

/* The released sample in a context (the tables loaded once: <N_B> gap and vdW term) and the checkpoint. */
static tn_status setup(deform_options *d, deform_run *r)
{
    deform_args *a = &d->a;
    tn_system loaded, sys;
    TN_TRY(cli_load_system(d->sample, &d->so, &loaded));
    if (loaded.box.periodic[a->o.axis]) {
        tn_status st = tn_release_periodicity(&loaded, a->o.axis, &sys, &r->cut);
        if (st == TN_OK) r->cut_cl = loaded.crosslinks.n - sys.crosslinks.n;
        tn_system_destroy(&loaded);
        TN_TRY(st);
    } else {
        sys = loaded;
    }
    const tn_tpm_table *tables = NULL; /* shared: the <N_B> gap here, the vdW term of the run */
    tn_status st = TN_OK;
    if (sys.n_types > 0 && !(tables = cli_shared_tables(sys.types[0].radius, a->quiet))) st = TN_ERR_IO;
    if (tables) a->o.structure_gap = tables->h_eq - 2.0 * sys.types[0].radius;
    /* resume: the stored system and loop state (the setup is redone from SAMPLE; under mpirun both are read
     * on rank 0, which hands them to the others in the run) */
    r->resumed = a->resume && cli_file_exists(a->checkpoint);
    if (st == TN_OK && r->resumed) {
        st = cli_checkpoint_read(a->checkpoint, &r->ck_sys, &r->ck_meta);
        r->have_ck = st == TN_OK;
        if (st == TN_OK && cli_writes()) st = tn_deform_state_unpack(r->ck_meta.extra_out, r->ck_meta.extra_size, &r->ck_state);
        if (st == TN_OK) {
            r->ck_state.state = &r->ck_sys;
            if (!a->quiet && cli_writes())
                fprintf(stderr, "tubenet deform: resuming from %s at step %ld, strain %.5g\n", a->checkpoint,
                        r->ck_sys.step, r->ck_state.points[r->ck_state.n_points - 1].strain);
        } else if (st == TN_ERR_CORRUPT && r->have_ck) { /* the state is bad, not the file: name the file */
            st = tn_error(TN_ERR_CORRUPT, "%s: %s", a->checkpoint, tn_last_error());
        }
        st = cli_agree(st);
    }
    tn_sim_config config = cli_sim_config_of(&d->ff);
    config.md = a->md;
    config.shared_tables = tables;
    if (st == TN_OK) st = cli_sim_init(&r->sim, &config, &sys, a->quiet);
    tn_system_destroy(&sys); /* when the context was not set up (else it is the context's, and empty) */
    return st;
}

/* Final sample, curve CSV, plots, maps and renderings. */
static tn_status write_outputs_here(const deform_args *a, deform_run *r, const tn_system *sys);

/* Under mpirun: the whole sample gathered, the files written and the maps computed on rank 0. */
static tn_status write_outputs(const deform_args *a, deform_run *r)
{
    const tn_system *whole;
    TN_TRY(tn_sim_whole(&r->sim, &whole));
    return cli_agree(cli_writes() ? write_outputs_here(a, r, whole) : TN_OK);
}

static tn_status write_outputs_here(const deform_args *a, deform_run *r, const tn_system *sys)
{
    tn_atomic_file curve_file;
    FILE *f = cli_output_open(&curve_file, a->csv);
    if (!f) return TN_ERR_IO;
    tn_deform_csv(f, &r->curve);
    TN_TRY(tn_atomic_commit(&curve_file));
    if (a->out) TN_TRY(cli_write_sample(a->out, sys));
    cli_png_path(NULL, a->csv, r->png, sizeof r->png);
    tn_plot_series ser[2] = {{1, 2, "stress (MPa)", 0, 0, NULL}, {1, 7, "broken CL fraction", 1, 0, NULL}};
    if (tn_plot_csv_png(r->png, a->csv, a->compression ? "Compression" : "Tension", "engineering strain", "stress (MPa)",
                        "broken fraction", ser, 2) != TN_OK) {
        fprintf(stderr, "tubenet deform: warning: no plot: %s\n", tn_last_error());
        r->png[0] = 0;
    }
    snprintf(r->prefix, sizeof r->prefix, "%s", a->maps ? a->maps : a->csv);
    size_t len = strlen(r->prefix);
    if (!a->maps && len > 4 && strcmp(r->prefix + len - 4, ".csv") == 0) r->prefix[len - 4] = 0;
    char path[1100], png[1100];
    if (r->png[0]) { /* energies (Figures 4.5, 4.29); network and bundles (Figures 4.14, 4.23, 4.34) */
        snprintf(path, sizeof path, "%s_energies.png", r->prefix);
        /* the deformable part: the clip layers' stretching under the affine approach carries no load */
        tn_plot_series e[4] = {{1, 14, "U_str", 0, 0, NULL}, {1, 15, "U_bnd", 0, 0, NULL}, {1, 16, "U_vdW", 0, 0, NULL},
                               {1, 17, "U_CL", 0, 0, NULL}};
        if (tn_plot_csv_png(path, a->csv, "Energies of the deformable part", "engineering strain", "energy (eV)", NULL, e, 4) != TN_OK)
            fprintf(stderr, "tubenet deform: warning: no plot: %s\n", tn_last_error());
        snprintf(path, sizeof path, "%s_percolation.png", r->prefix);
        tn_plot_series q[2] = {{1, 10, "percolating fraction f_p", 0, 0, NULL}, {1, 11, "<N_B>", 1, 1, NULL}};
        if (tn_plot_csv_png(path, a->csv, "Load-transfer network and bundles", "engineering strain", "f_p", "<N_B>", q, 2) != TN_OK)
            fprintf(stderr, "tubenet deform: warning: no plot: %s\n", tn_last_error());
    }
    const int min_nodes = a->o.map_min_nodes;
    TN_TRY(tn_deform_maps_compute(sys, &r->curve, min_nodes, &r->maps));
    if (r->maps.have) {
        tn_atomic_file out;
        snprintf(path, sizeof path, "%s_poisson.csv", r->prefix);
        if (!(f = cli_output_open(&out, path))) return TN_ERR_IO;
        tn_deform_poisson_csv(f, &r->curve, &r->maps, min_nodes);
        TN_TRY(tn_atomic_commit(&out));
        snprintf(png, sizeof png, "%s_poisson.png", r->prefix);
        if (tn_plot_map_png(png, path, 1, 2, 5, "Local Poisson coefficient", "x0 (nm)", "y0 (nm)", "nu") != TN_OK)
            fprintf(stderr, "tubenet deform: warning: no plot: %s\n", tn_last_error());
        snprintf(path, sizeof path, "%s_height.csv", r->prefix);
        if (!(f = cli_output_open(&out, path))) return TN_ERR_IO;
        tn_deform_height_csv(f, &r->maps, min_nodes);
        TN_TRY(tn_atomic_commit(&out));
        snprintf(png, sizeof png, "%s_height.png", r->prefix);
        if (tn_plot_map_png(png, path, 1, 2, 3, "Top surface height", "x (nm)", "y (nm)", "z (nm)") != TN_OK)
            fprintf(stderr, "tubenet deform: warning: no plot: %s\n", tn_last_error());
    }
    /* renderings: by strain, by height, the network only (Figures 4.2, 4.6, 4.17, 4.32) */
    tn_deform_fields *fl = &r->ctx.fields;
    TN_TRY(tn_deform_fields_fill(fl, sys, &r->curve, a->o.eps_threshold));
    double *v = malloc((size_t)(fl->n ? fl->n : 1) * sizeof *v);
    if (!v) return tn_error(TN_ERR_NOMEM, "deform: renderings");
    double emax = 0;
    for (int k = 0; k < fl->n; k++) emax = fmax(emax, fabs(fl->seg_strain[k]));
    emax = fmin(fmax(emax, 1e-4), 0.02);
    snprintf(path, sizeof path, "%s_strain", r->prefix);
    tn_status warn = tn_plot_segments(path, sys, fl->n, fl->seg, fl->seg_strain, -emax, emax, "strain", "local strain");
    const int z = r->curve.have_map ? r->curve.ref_map.normal : 2;
    for (int k = 0; k < fl->n && warn == TN_OK; k++) v[k] = sys->pos[fl->seg[k]][z] / 10;
    snprintf(path, sizeof path, "%s_height", r->prefix);
    if (warn == TN_OK) warn = tn_plot_segments(path, sys, fl->n, fl->seg, v, 0, 0, "height (nm)", "height");
    for (int k = 0; k < fl->n && warn == TN_OK; k++) v[k] = fl->network[fl->seg[k]] ? fl->seg_strain[k] : NAN;
    snprintf(path, sizeof path, "%s_network", r->prefix);
    if (warn == TN_OK) warn = tn_plot_segments(path, sys, fl->n, fl->seg, v, -emax, emax, "strain", "strain, network only");
    if (warn != TN_OK) fprintf(stderr, "tubenet deform: warning: no rendering: %s\n", tn_last_error());
    free(v);
    return TN_OK;
}

static void report(const deform_args *a, const deform_run *r, double wall)
{
    const tn_deform_summary *s = &r->summary;
    const tn_deform_curve *c = &r->curve;
    const tn_deform_maps *m = &r->maps;
    const int along = c->ref_map.axis[0] == a->o.axis ? 0 : 1; /* the relief wavelength along the loading axis */
    if (a->json) {
        cli_json j;
        cli_json_begin(&j);
        cli_json_number(&j, "modulus_GPa", s->modulus);
        cli_json_number(&j, "strength_MPa", s->strength * 1e3);
        cli_json_number(&j, "strain_at_strength", s->strain_at_strength);
        cli_json_number(&j, "elastic_limit_strain", s->elastic_limit);
        cli_json_number(&j, "broken_fraction", s->broken_fraction);
        cli_json_number(&j, "percolating_fraction", s->percolating_fraction);
        cli_json_number(&j, "poisson_mean", m->poisson_mean);
        if (m->have_relief) {
            cli_json_number(&j, "relief_height_nm", m->relief.height / 10);
            cli_json_number(&j, "relief_wavelength_nm", m->relief.wavelength[along] / 10);
            cli_json_number(&j, "relief_wavelength_cross_nm", m->relief.wavelength[1 - along] / 10);
            cli_json_number(&j, "relief_1d_fraction", m->relief.one_d_fraction);
        }
        cli_json_number(&j, "mean_bundle_size_initial", c->n ? c->points[0].mean_bundle_size : NAN);
        cli_json_number(&j, "mean_bundle_size_final", c->n ? c->points[c->n - 1].mean_bundle_size : NAN);
        cli_json_integer(&j, "cut_segments", r->cut);
        cli_json_integer(&j, "cut_crosslinks", r->cut_cl);
        cli_json_number(&j, "clip_connected_fraction", r->connected);
        cli_json_number(&j, "area_nm2", c->area / 100);
        cli_json_number(&j, "length_nm", c->length0 / 10);
        cli_json_number(&j, "wall_s", wall);
        cli_json_string(&j, "csv", a->csv);
        if (r->png[0]) cli_json_string(&j, "png", r->png);
        cli_json_end(&j);
        return;
    }
    printf("E = %.4g GPa (fit %g..%g), S_max = %.4g MPa at strain %.4g, elastic limit %.4g, broken %.3f%%, "
           "percolating network %.3f%% of the mass at S_max\n",
           s->modulus, a->fit_lo, a->fit_hi, s->strength * 1e3, s->strain_at_strength, s->elastic_limit,
           100 * s->broken_fraction, 100 * s->percolating_fraction);
    if (c->n) printf("<N_B> %.3f -> %.3f", c->points[0].mean_bundle_size, c->points[c->n - 1].mean_bundle_size);
    if (isfinite(m->poisson_mean)) printf(", mean Poisson coefficient %.3f (%d cells)", m->poisson_mean, m->poisson_cells);
    if (m->have_relief)
        printf(", relief height %.4g nm, dominant wavelength %.4g nm along the axis, %.4g nm across (1-D part %.2f)",
               m->relief.height / 10, m->relief.wavelength[along] / 10, m->relief.wavelength[1 - along] / 10,
               m->relief.one_d_fraction);
    printf("\n%ld segments cut, A = %.4g nm^2, L_D0 = %.4g nm, %.1f s; wrote %s%s%s, maps and pictures %s_*\n", r->cut,
           c->area / 100, c->length0 / 10, wall, a->csv, r->png[0] ? " and " : "", r->png, r->prefix);
}

/* The loading with its progress line, dump frames and checkpoints; then the curve's analysis. */
static tn_status run(deform_options *d, deform_run *r)
{
    deform_args *a = &d->a;
    tn_system *sys = &r->sim.sys;
    const int writes = cli_writes(); /* under mpirun: rank 0 writes the dump */
    if (a->dump && r->resumed) TN_TRY(cli_agree(tn_log_truncate_after(a->dump, TN_LOG_LAMMPS_DUMP, r->ck_sys.step)));
    FILE *dump = NULL;
    if (a->dump && writes && !(dump = fopen(a->dump, r->resumed ? "a" : "w")))
        tn_error(TN_ERR_IO, "%s: cannot open the dump for writing", a->dump);
    TN_TRY(cli_agree(a->dump && writes && !dump ? TN_ERR_IO : TN_OK));
    r->ctx = (deform_ctx){.dump = dump, .stride = (long)fmax(1, round(a->dump_every / a->o.sample_strain)),
                          .quiet = a->quiet, .start = tn_wall_time(), .max_strain = a->o.max_strain,
                          .eps_th = a->o.eps_threshold, .curve = &r->curve, .status = TN_OK};
    if (!a->quiet)
        fprintf(stderr, "tubenet deform: %s along %c, %ld nodes, %ld segments cut, strain rate %g /ns, T = %g K, dt = %g fs, "
                "%d process(es) x %d thread(s)\n", a->compression ? "compression" : "tension", 'x' + a->o.axis,
                r->sim.total_nodes, r->cut, a->o.strain_rate * 1e3, r->sim.md.params.target_temperature,
                r->sim.md.params.dt * 1e3, r->sim.config.comm.size, tn_num_threads());
    tn_deform_hooks hooks = {.progress = on_point, .progress_ctx = &r->ctx,
                             .checkpoint = a->checkpoint ? write_checkpoint : NULL, .checkpoint_ctx = (void *)a->checkpoint,
                             .checkpoint_every = (long)fmax(1, round(a->checkpoint_every / a->o.sample_strain)),
                             .resume = r->resumed ? &r->ck_state : NULL};
    if (hooks.resume) r->ctx.count = r->ck_state.point;
    r->connected = NAN;
    const tn_system *whole; /* the connection before loading, on the whole sample (rank 0's under mpirun) */
    tn_status st = tn_sim_whole(&r->sim, &whole);
    if (st == TN_OK && writes) st = tn_deform_clip_connected(whole, &a->o, &r->connected);
    st = cli_agree(st);
    if (st == TN_OK && writes && whole->crosslinks.n > 0 && !(r->connected > 0))
        fprintf(stderr, "tubenet deform: warning: no path of tubes and intact CLs joins the two clip layers: only vdW "
                        "friction can carry the load (`tubenet analyze` shows the CL network)\n");
    if (st == TN_OK) st = tn_deform_run_ex(sys, &r->sim.md, &a->o, &r->curve, &hooks);
    if (!a->quiet) fputc('\n', stderr);
    if (st == TN_OK) st = r->ctx.status;
    if (dump && fclose(dump) != 0 && st == TN_OK) st = tn_error(TN_ERR_IO, "%s: write failed", a->dump);
    st = cli_agree(st);
    if (st == TN_OK) st = tn_deform_analyze(&r->curve, a->fit_lo, a->fit_hi, &r->summary);
    if (st == TN_OK && r->summary.modulus_points < 3)
        fprintf(stderr, "tubenet deform: warning: no modulus: %d curve points with %g <= |strain| <= %g (raise "
                        "--max-strain above %g or change --fit)\n", r->summary.modulus_points, a->fit_lo, a->fit_hi, a->fit_hi);
    return st;
}

int cmd_deform(int argc, char **argv)
{
    deform_options d;
    int rc = parse(argc, argv, &d);
    if (rc) return rc;
    deform_run *r = calloc(1, sizeof *r);
    if (!r) return tn_error(TN_ERR_NOMEM, "deform"), cli_fail("deform");
    r->maps.poisson_mean = NAN;
    tn_status st = setup(&d, r);
    if (st == TN_OK) st = run(&d, r);
    if (st == TN_OK) st = write_outputs(&d.a, r);
    if (st == TN_OK) report(&d.a, r, tn_wall_time() - r->ctx.start);
    if (r->have_ck) tn_system_destroy(&r->ck_sys);
    free(r->ck_meta.extra_out);
    tn_deform_fields_free(&r->ctx.fields);
    tn_deform_maps_free(&r->maps);
    tn_deform_curve_destroy(&r->curve);
    tn_sim_destroy(&r->sim);
    free(r);
    return st == TN_OK ? 0 : cli_fail("deform");
}
