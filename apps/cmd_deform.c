/* tubenet deform SAMPLE --tension|--compression: quasi-static loading with clip layers (Section 4.1). */
#include "cli.h"
#include "core/constants.h"
#include "core/error.h"
#include "core/util.h"
#include "analysis/percolation.h"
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

static const char *deform_help =
    "usage: tubenet deform SAMPLE --tension|--compression [options]\n\n"
    "Releases periodicity along the loading axis (tubes and CLs crossing its boundaries are cut), drives\n"
    "clip layers at both ends apart or together at V_D/2 each (or, with --affine, rescales every position\n"
    "by (L_D + V_D dt)/L_D each step: the modified approach), at a Berendsen temperature, and records\n"
    "the engineering strain and the stress S = (F_1 - F_2)/(2 A) of the forces on the clip layers\n"
    "(tension positive; A = the cross-section normal to the axis: box lengths along periodic axes, tube\n"
    "extent + 2 R_T along others).\n\n"
    "  --axis x|y|z          loading axis (default x)\n"
    "  --strain-rate R       (default 0.025/ns)          --max-strain E (default 0.05)\n"
    "  --clip L              clip-layer width (default 50nm)\n"
    "  --temperature T       (default 30K)   --tau T (default 1ps)   --dt T (default by segment length)\n"
    "  --affine              the modified approach (all positions rescaled)\n"
    "  --sample-strain E     spacing of the curve points (default 1e-4); forces averaged in between\n"
    "  --fit LO:HI           modulus from a linear fit over LO <= |eps| <= HI (default 0.001:0.004)\n"
    "  --eps-threshold E     percolating load-transfer network: segments with |eps| > E (default 0.001),\n"
    "                        connected along tubes or by intact CLs to both clip boundaries (Section 4.4)\n"
    "  --no-vdw --vdw-mode chain|segment --no-buckling   force-field choices (as md)\n"
    "  --map-cell L          films: cell size of the film-plane maps (default 50nm, at most a quarter of the\n"
    "                        smaller in-plane span; 0: no maps): local film\n"
    "                        thickness h (highest z + R_T minus lowest z - R_T of the cell's nodes), local\n"
    "                        Poisson coefficient nu = -(h - h0)/(h0 eps) with cells following the material,\n"
    "                        and the top-surface relief (height, dominant wavelengths) of the deformable part\n"
    "  --bundle-every-strain E  <N_B> recorded every E of strain (default 0.005)\n";
static const char *deform_help_outputs = /* two literals: ISO C limits one to 4095 characters */
    "  --csv FILE            the curve (default deform.csv): strain, stress_MPa, stretch_eV, bend_eV, vdw_eV,\n"
    "                        crosslink_eV (whole sample), broken_fraction, time_ps, temperature_K,\n"
    "                        percolating_fraction, mean_bundle_size (nan between records), poisson,\n"
    "                        relief_height_nm, stretch/bend/vdw/crosslink_deformable_eV (the nodes outside the clip\n"
    "                        layers: with --affine the clip layers are stretched but held, their U_str grows as\n"
    "                        eps^2 without load); PNG plots next to it: stress and f_b, PREFIX_energies.png (the\n"
    "                        deformable part), PREFIX_percolation.png (f_p, <N_B>)\n"
    "  --maps PREFIX         final maps and pictures (default: the CSV name without .csv): PREFIX_poisson.csv\n"
    "                        and .png, PREFIX_height.csv and .png (top surface), renderings (top and side)\n"
    "                        PREFIX_strain_*.png (by local strain), PREFIX_height_*.png (by height z),\n"
    "                        PREFIX_network_*.png (only the percolating load-transfer network)\n"
    "  --checkpoint FILE     binary checkpoint (system + curve so far), written atomically every\n"
    "                        --checkpoint-every-strain E (default 0.005) and at the end\n"
    "  --resume              continue from --checkpoint FILE if it exists (same SAMPLE and options): the\n"
    "                        setup is redone from SAMPLE, the dump is cut back to the checkpoint and appended\n"
    "  --force               start over although --checkpoint FILE exists (refused otherwise)\n"
    "  --out FILE            the final sample   --dump FILE --dump-every-strain E (default 0.005); the dump\n"
    "                        has the columns strain and network (1: segment in the load-transfer network)\n"
    "  --quiet   --json      modulus_GPa, strength_MPa, strain_at_strength, elastic_limit_strain,\n"
    "                        broken_fraction, percolating_fraction (at S_max), poisson_mean (at the end),\n"
    "                        relief_height_nm, relief_wavelength_nm (along the axis), relief_wavelength_cross_nm,\n"
    "                        relief_1d_fraction, mean_bundle_size_initial, mean_bundle_size_final,\n"
    "                        cut_segments, cut_crosslinks, clip_connected_fraction (before loading, the mass\n"
    "                        joined to both clip layers through tubes and intact CLs; a warning when 0),\n"
    "                        area_nm2, length_nm, wall_s\n";

/* Per segment (first node seg[q]) and per node (the segment starting there; the last node its previous):
 * local strain L / L0 - 1 and the load-transfer network flag. */
typedef struct {
    int n;
    int *seg;
    double *seg_strain, *node_strain, *node_network;
    unsigned char *network;
} segment_fields;

static void segment_fields_free(segment_fields *f)
{
    free(f->seg), free(f->seg_strain), free(f->node_strain), free(f->node_network), free(f->network);
    memset(f, 0, sizeof *f);
}

static tn_status segment_fields_fill(segment_fields *f, const tn_system *sys, const tn_deform_curve *c, double eps_th)
{
    if (!f->seg) {
        size_t n = (size_t)(sys->n_nodes ? sys->n_nodes : 1);
        f->seg = malloc(n * sizeof *f->seg), f->seg_strain = malloc(n * sizeof *f->seg_strain);
        f->node_strain = calloc(n, sizeof *f->node_strain), f->node_network = calloc(n, sizeof *f->node_network);
        f->network = calloc(n, 1);
        if (!f->seg || !f->seg_strain || !f->node_strain || !f->node_network || !f->network)
            return tn_error(TN_ERR_NOMEM, "deform: segment fields");
    }
    double fp;
    TN_TRY(tn_percolating_network(sys, c->loading_axis, c->center - 0.5 * c->length, c->center + 0.5 * c->length, eps_th, &fp,
                                  f->network));
    f->n = 0;
    for (int i = 0; i < sys->n_nodes; i++) {
        int j = sys->next[i];
        if (j < 0) continue;
        double d[3];
        for (int a = 0; a < 3; a++) d[a] = sys->pos[j][a] - sys->pos[i][a];
        tn_box_min_image(&sys->box, d);
        double e = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / sys->length0[i] - 1;
        f->seg[f->n] = i, f->seg_strain[f->n++] = e;
        f->node_strain[i] = e, f->node_network[i] = f->network[i];
        if (sys->next[j] < 0) f->node_strain[j] = e, f->node_network[j] = f->network[i];
    }
    return TN_OK;
}

typedef struct {
    FILE *dump;
    long stride, count;
    int quiet;
    double start, max_strain, last, eps_th;
    const tn_deform_curve *curve;
    segment_fields fields;
    tn_status status;
} deform_ctx;

static void on_point(void *v, const tn_system *sys, const tn_deform_point *p, double fraction)
{
    deform_ctx *c = v;
    c->count++;
    if (c->dump && c->count % c->stride == 0 && c->status == TN_OK) {
        c->status = segment_fields_fill(&c->fields, sys, c->curve, c->eps_th);
        const char *names[2] = {"strain", "network"};
        const double *vals[2] = {c->fields.node_strain, c->fields.node_network};
        if (c->status == TN_OK) c->status = tn_lammps_dump_frame_ex(c->dump, sys, 2, names, vals);
    }
    if (c->quiet) return;
    double now = tn_wall_time();
    if (now - c->last < 2.0 && fraction < 1.0) return;
    c->last = now;
    fprintf(stderr, "\rstep %ld  strain %.5f/%.4g  S = %.5g MPa  broken %.3f%%  T = %.3g K  ETA %.0f s   ", sys->step,
            p->strain, c->max_strain, p->stress * 1e3, 100 * p->broken_fraction, p->temperature,
            fraction > 0 ? (now - c->start) * (1 - fraction) / fraction : 0.0);
}

typedef struct {
    const char *path;
    uint64_t seed;
} deform_checkpoint_ctx;

static tn_status write_checkpoint(void *v, const tn_system *sys, const tn_deform_state *state)
{
    deform_checkpoint_ctx *c = v;
    void *buf;
    size_t size;
    TN_TRY(tn_deform_state_pack(state, &buf, &size));
    tn_checkpoint_meta meta = {.seed = c->seed, .forces_valid = 0, .extra = buf, .extra_size = size};
    tn_status st = tn_checkpoint_write(c->path, sys, &meta);
    free(buf);
    return st;
}

typedef struct {
    double poisson_mean;
    int poisson_cells;
    tn_relief relief;
    int have_relief;
} deform_maps;

/* Final film-plane maps (CSV + PNG) and renderings by strain, height and network. */
static tn_status write_maps(const char *prefix, const tn_system *sys, const tn_deform_curve *c, const tn_deform_options *o,
                            segment_fields *fl, deform_maps *res)
{
    char path[1024], png[1024];
    tn_status st = TN_OK;
    res->poisson_mean = NAN, res->have_relief = 0;
    if (c->have_map) {
        const tn_surface_map *ref = &c->ref_map;
        tn_surface_map cur = *ref, top;
        const int cells = ref->n[0] * ref->n[1];
        cur.top = malloc((size_t)cells * sizeof *cur.top), cur.bottom = malloc((size_t)cells * sizeof *cur.bottom);
        cur.count = malloc((size_t)cells * sizeof *cur.count);
        double *nu = malloc((size_t)cells * sizeof *nu);
        const double strain = c->n ? c->points[c->n - 1].strain : 0;
        if (!cur.top || !cur.bottom || !cur.count || !nu) st = tn_error(TN_ERR_NOMEM, "deform: maps");
        if (st == TN_OK) st = tn_surface_map_fill(sys, &cur);
        if (st == TN_OK) st = tn_poisson_map(ref, &cur, strain, o->map_min_nodes, nu, &res->poisson_mean, &res->poisson_cells);
        FILE *f = NULL;
        tn_atomic_file out;
        if (st == TN_OK) {
            snprintf(path, sizeof path, "%s_poisson.csv", prefix);
            if (!(f = cli_output_open(&out, path))) st = TN_ERR_IO;
        }
        if (f) { /* cells at their undeformed centres (the material they hold) */
            fprintf(f, "x0_nm,y0_nm,h0_nm,h_nm,poisson,nodes\n");
            for (int iy = 0; iy < ref->n[1]; iy++)
                for (int ix = 0; ix < ref->n[0]; ix++) {
                    int k = ix + ref->n[0] * iy;
                    fprintf(f, "%.6g,%.6g,%.6g,%.6g,%.6g,%d\n", (ref->lo[0] + (ix + 0.5) * ref->cell[0]) / 10,
                            (ref->lo[1] + (iy + 0.5) * ref->cell[1]) / 10, tn_surface_thickness(ref, k, o->map_min_nodes) / 10,
                            tn_surface_thickness(&cur, k, o->map_min_nodes) / 10, nu[k], cur.count[k]);
                }
            st = tn_atomic_commit(&out);
            snprintf(png, sizeof png, "%s_poisson.png", prefix);
            if (st == TN_OK && tn_plot_map_png(png, path, 1, 2, 5, "Local Poisson coefficient", "x0 (nm)", "y0 (nm)", "nu") != TN_OK)
                fprintf(stderr, "tubenet deform: warning: no plot: %s\n", tn_last_error());
        }
        free(cur.top), free(cur.bottom), free(cur.count), free(nu);
        if (st == TN_OK) st = tn_deform_surface_map(sys, c, &top);
        if (st == TN_OK) {
            if (tn_surface_relief(&top, o->map_min_nodes, &res->relief) == TN_OK) res->have_relief = 1;
            snprintf(path, sizeof path, "%s_height.csv", prefix);
            if (!(f = cli_output_open(&out, path))) st = TN_ERR_IO;
            if (f) {
                fprintf(f, "x_nm,y_nm,top_nm,bottom_nm,thickness_nm,nodes\n");
                for (int iy = 0; iy < top.n[1]; iy++)
                    for (int ix = 0; ix < top.n[0]; ix++) {
                        int k = ix + top.n[0] * iy;
                        int ok = top.count[k] >= o->map_min_nodes;
                        fprintf(f, "%.6g,%.6g,%.6g,%.6g,%.6g,%d\n", (top.lo[0] + (ix + 0.5) * top.cell[0]) / 10,
                                (top.lo[1] + (iy + 0.5) * top.cell[1]) / 10, ok ? top.top[k] / 10 : NAN,
                                ok ? top.bottom[k] / 10 : NAN, tn_surface_thickness(&top, k, o->map_min_nodes) / 10, top.count[k]);
                    }
                st = tn_atomic_commit(&out);
                snprintf(png, sizeof png, "%s_height.png", prefix);
                if (st == TN_OK && tn_plot_map_png(png, path, 1, 2, 3, "Top surface height", "x (nm)", "y (nm)", "z (nm)") != TN_OK)
                    fprintf(stderr, "tubenet deform: warning: no plot: %s\n", tn_last_error());
            }
            tn_surface_map_free(&top);
        }
    }
    if (st == TN_OK) st = segment_fields_fill(fl, sys, c, o->eps_threshold);
    if (st != TN_OK) return st;
    /* renderings: by strain, by height, the network only (Figures 4.2, 4.6, 4.17, 4.32) */
    double *v = malloc((size_t)(fl->n ? fl->n : 1) * sizeof *v);
    if (!v) return tn_error(TN_ERR_NOMEM, "deform: renderings");
    double emax = 0;
    for (int q = 0; q < fl->n; q++) emax = fmax(emax, fabs(fl->seg_strain[q]));
    emax = fmin(fmax(emax, 1e-4), 0.02);
    snprintf(path, sizeof path, "%s_strain", prefix);
    tn_status warn = tn_plot_segments(path, sys, fl->n, fl->seg, fl->seg_strain, -emax, emax, "strain", "local strain");
    const int z = c->have_map ? c->ref_map.normal : 2;
    for (int q = 0; q < fl->n && warn == TN_OK; q++) v[q] = sys->pos[fl->seg[q]][z] / 10;
    snprintf(path, sizeof path, "%s_height", prefix);
    if (warn == TN_OK) warn = tn_plot_segments(path, sys, fl->n, fl->seg, v, 0, 0, "height (nm)", "height");
    for (int q = 0; q < fl->n && warn == TN_OK; q++) v[q] = fl->network[fl->seg[q]] ? fl->seg_strain[q] : NAN;
    snprintf(path, sizeof path, "%s_network", prefix);
    if (warn == TN_OK) warn = tn_plot_segments(path, sys, fl->n, fl->seg, v, -emax, emax, "strain", "strain, network only");
    if (warn != TN_OK) fprintf(stderr, "tubenet deform: warning: no rendering: %s\n", tn_last_error());
    free(v);
    return TN_OK;
}

int cmd_deform(int argc, char **argv)
{
    static const char *const flags[] = {"json", "help", "quiet", "tension", "compression", "affine", "no-vdw",
                                        "no-buckling", "file-masses", "resume", "force", NULL};
    static const char *const valued[] = {"axis", "strain-rate", "max-strain", "clip", "temperature", "tau", "dt",
                                         "sample-strain", "fit", "eps-threshold", "vdw-mode", "csv", "out", "dump", "dump-every-strain",
                                         "map-cell", "maps", "bundle-every-strain", "checkpoint", "checkpoint-every-strain",
                                         CLI_SAMPLE_VALUED, NULL};
    tn_deform_options o = tn_deform_default_options();
    tn_md_params mp = tn_md_default_params();
    mp.thermostat = 1, mp.target_temperature = 30.0, mp.tau = 1.0;
    tn_ff_options ffo = tn_ff_default_options();
    cli_sample_options so;
    cli_sample_options_default(&so);
    const char *sample = NULL, *csv = "deform.csv", *out = NULL, *dump_path = NULL, *maps = NULL, *checkpoint = NULL;
    double checkpoint_every = 0.005;
    int resume = 0, force = 0;
    double fit_lo = 0.001, fit_hi = 0.004, dump_every = 0.005;
    int json = 0, quiet = 0, tension = 0, compression = 0, have_dt = 0, no_vdw = 0;
    cli_args args;
    cli_args_init(&args, argc, argv, flags, valued);
    const char *name, *value;
    int got;
    while ((got = cli_args_next(&args, &name, &value)) > 0) {
        tn_status st = TN_OK;
        if (!name) {
            if (sample) return cli_usage_error("deform", "more than one SAMPLE given ('%s')", value);
            sample = value;
        } else if (strcmp(name, "help") == 0) {
            printf("%s%s\n%s", deform_help, deform_help_outputs, cli_sample_options_help);
            return 0;
        } else if (strcmp(name, "json") == 0) json = 1;
        else if (strcmp(name, "quiet") == 0) quiet = 1;
        else if (strcmp(name, "tension") == 0) tension = 1;
        else if (strcmp(name, "compression") == 0) compression = 1;
        else if (strcmp(name, "affine") == 0) o.affine = 1;
        else if (strcmp(name, "no-vdw") == 0) no_vdw = 1;
        else if (strcmp(name, "no-buckling") == 0) ffo.bend_params.buckling = 0;
        else if (strcmp(name, "axis") == 0) {
            if (strlen(value) != 1 || !strchr("xyz", value[0]))
                return cli_usage_error("deform", "--axis '%s' must be x, y or z", value);
            o.axis = value[0] - 'x';
        } else if (strcmp(name, "strain-rate") == 0) st = cli_quantity(name, value, TN_DIM_INV_TIME, &o.strain_rate);
        else if (strcmp(name, "max-strain") == 0) st = cli_quantity(name, value, TN_DIM_NONE, &o.max_strain);
        else if (strcmp(name, "clip") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &o.clip);
        else if (strcmp(name, "temperature") == 0) st = cli_quantity(name, value, TN_DIM_TEMPERATURE, &mp.target_temperature);
        else if (strcmp(name, "tau") == 0) st = cli_quantity(name, value, TN_DIM_TIME, &mp.tau);
        else if (strcmp(name, "dt") == 0) {
            st = cli_quantity(name, value, TN_DIM_TIME, &mp.dt);
            have_dt = 1;
        } else if (strcmp(name, "sample-strain") == 0) {
            st = cli_quantity(name, value, TN_DIM_NONE, &o.sample_strain);
            if (st == TN_OK && !(o.sample_strain > 0 && o.sample_strain < 1))
                st = tn_error(TN_ERR_INPUT, "--sample-strain %s must lie in (0, 1)", value);
        }
        else if (strcmp(name, "eps-threshold") == 0) st = cli_quantity(name, value, TN_DIM_NONE, &o.eps_threshold);
        else if (strcmp(name, "fit") == 0) {
            char tail;
            if (sscanf(value, "%lf:%lf%c", &fit_lo, &fit_hi, &tail) != 2 || !(fit_hi > fit_lo && fit_lo >= 0))
                return cli_usage_error("deform", "--fit '%s' must be LO:HI with 0 <= LO < HI", value);
        } else if (strcmp(name, "vdw-mode") == 0) {
            if (strcmp(value, "chain") != 0 && strcmp(value, "segment") != 0)
                return cli_usage_error("deform", "--vdw-mode '%s' must be chain or segment", value);
            ffo.vdw_segment_segment = strcmp(value, "segment") == 0;
        } else if (strcmp(name, "csv") == 0) csv = value;
        else if (strcmp(name, "out") == 0) out = value;
        else if (strcmp(name, "dump") == 0) dump_path = value;
        else if (strcmp(name, "dump-every-strain") == 0) st = cli_quantity(name, value, TN_DIM_NONE, &dump_every);
        else if (strcmp(name, "map-cell") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &o.map_cell);
        else if (strcmp(name, "bundle-every-strain") == 0) st = cli_quantity(name, value, TN_DIM_NONE, &o.structure_strain);
        else if (strcmp(name, "maps") == 0) maps = value;
        else if (strcmp(name, "checkpoint") == 0) checkpoint = value;
        else if (strcmp(name, "checkpoint-every-strain") == 0) st = cli_quantity(name, value, TN_DIM_NONE, &checkpoint_every);
        else if (strcmp(name, "resume") == 0) resume = 1;
        else if (strcmp(name, "force") == 0) force = 1;
        else if (!cli_sample_option(&so, name, value, &st)) return cli_usage_error("deform", "unknown option --%s", name);
        if (st != TN_OK) return cli_fail("deform");
    }
    if (got < 0) return cli_fail("deform");
    if (!sample) return cli_usage_error("deform", "missing SAMPLE");
    if (tension == compression) return cli_usage_error("deform", "give one of --tension or --compression");
    if (resume && !checkpoint) return cli_usage_error("deform", "--resume needs --checkpoint FILE");
    if (cli_guard_checkpoint("deform", checkpoint, resume, force)) return 1;
    if (cli_check_output("deform", "--out", out, NULL) || cli_check_output("deform", "--checkpoint", checkpoint, sample) ||
        cli_check_output("deform", "--csv", csv, sample) || cli_check_output("deform", "--dump", dump_path, sample) ||
        cli_check_output("deform", "--maps", maps, sample))
        return 1;
    o.compression = compression;
    tn_system loaded, sys;
    if (cli_load_system(sample, &so, &loaded) != TN_OK) return cli_fail("deform");
    long cut = 0, cut_cl = 0;
    tn_status st = TN_OK;
    if (loaded.box.periodic[o.axis]) {
        st = tn_release_periodicity(&loaded, o.axis, &sys, &cut);
        if (st == TN_OK) cut_cl = loaded.crosslinks.n - sys.crosslinks.n;
        tn_system_destroy(&loaded);
        if (st != TN_OK) return cli_fail("deform");
    } else {
        sys = loaded;
    }
    if (!have_dt) mp.dt = tn_md_recommended_dt(&sys);
    tn_tpm_table tables = {0}; /* loaded once: the <N_B> gap here, the vdW term of the run */
    if (sys.n_types > 0) {
        if (tn_sim_tables(sys.types[0].radius, cli_cache_dir(), &tables, NULL) != TN_OK) {
            tn_system_destroy(&sys);
            return cli_fail("deform");
        }
        o.structure_gap = tables.h_eq - 2.0 * sys.types[0].radius;
    }
    tn_sim sim;
    memset(&sim, 0, sizeof sim);
    tn_deform_curve curve = {0};
    FILE *dump = NULL;
    /* resume: the stored system and loop state (the setup is redone from SAMPLE) */
    struct stat st_buf;
    int resumed = resume && stat(checkpoint, &st_buf) == 0;
    tn_system ck_sys;
    tn_checkpoint_meta ck_meta = {0};
    tn_deform_state ck_state;
    int have_ck = 0;
    if (resumed) {
        st = tn_checkpoint_read(checkpoint, &ck_sys, &ck_meta);
        have_ck = st == TN_OK;
        if (st == TN_OK) st = tn_deform_state_unpack(ck_meta.extra_out, ck_meta.extra_size, &ck_state);
        if (st == TN_OK) {
            ck_state.state = &ck_sys;
            if (!quiet) fprintf(stderr, "tubenet deform: resuming from %s at step %ld, strain %.5g\n", checkpoint, ck_sys.step,
                                ck_state.points[ck_state.n_points - 1].strain);
        } else if (st == TN_ERR_CORRUPT && have_ck) { /* the state is bad, not the file: name the file */
            char msg[512];
            snprintf(msg, sizeof msg, "%s", tn_last_error());
            tn_error(TN_ERR_CORRUPT, "%s: %s", checkpoint, msg);
        }
    }
    tn_sim_config config = cli_sim_config(ffo, no_vdw);
    config.md = mp;
    if (sys.n_types > 0) config.tables = &tables;
    if (st == TN_OK) st = cli_sim_init(&sim, &config, &sys, quiet);
    if (st == TN_OK && dump_path && resumed) st = tn_log_truncate_after(dump_path, TN_LOG_LAMMPS_DUMP, ck_sys.step);
    if (st == TN_OK && dump_path && !(dump = fopen(dump_path, resumed ? "a" : "w")))
        st = tn_error(TN_ERR_IO, "%s: cannot open the dump for writing", dump_path);
    deform_ctx ctx = {.dump = dump, .stride = (long)fmax(1, round(dump_every / o.sample_strain)), .quiet = quiet,
                      .start = tn_wall_time(), .max_strain = o.max_strain, .eps_th = o.eps_threshold, .curve = &curve,
                      .status = TN_OK};
    if (st == TN_OK && !quiet)
        fprintf(stderr, "tubenet deform: %s along %c, %d nodes, %ld segments cut, strain rate %g /ns, T = %g K, dt = %g fs\n",
                compression ? "compression" : "tension", 'x' + o.axis, sim.sys.n_nodes, cut, o.strain_rate * 1e3,
                mp.target_temperature, mp.dt * 1e3);
    deform_checkpoint_ctx cctx = {.path = checkpoint, .seed = 0};
    tn_deform_hooks hooks = {.progress = on_point, .progress_ctx = &ctx, .checkpoint = checkpoint ? write_checkpoint : NULL,
                             .checkpoint_ctx = &cctx,
                             .checkpoint_every = (long)fmax(1, round(checkpoint_every / o.sample_strain)),
                             .resume = resumed && st == TN_OK ? &ck_state : NULL};
    if (hooks.resume) ctx.count = ck_state.point;
    double connected = NAN;
    if (st == TN_OK) st = tn_deform_clip_connected(&sim.sys, &o, &connected);
    if (st == TN_OK && sim.sys.crosslinks.n > 0 && !(connected > 0))
        fprintf(stderr, "tubenet deform: warning: no path of tubes and intact CLs joins the two clip layers: only vdW "
                        "friction can carry the load (`tubenet analyze` shows the CL network)\n");
    if (st == TN_OK) st = tn_deform_run_ex(&sim.sys, &sim.md, &o, &curve, &hooks);
    if (have_ck) tn_system_destroy(&ck_sys);
    free(ck_meta.extra_out);
    if (!quiet) fputc('\n', stderr);
    if (st == TN_OK) st = ctx.status;
    tn_deform_summary s;
    if (st == TN_OK) st = tn_deform_analyze(&curve, fit_lo, fit_hi, &s);
    if (st == TN_OK && s.modulus_points < 3)
        fprintf(stderr, "tubenet deform: warning: no modulus: %d curve points with %g <= |strain| <= %g (raise "
                        "--max-strain above %g or change --fit)\n", s.modulus_points, fit_lo, fit_hi, fit_hi);
    tn_atomic_file curve_file;
    FILE *f = st == TN_OK ? cli_output_open(&curve_file, csv) : NULL;
    if (st == TN_OK && !f) st = TN_ERR_IO;
    if (f) {
        tn_deform_csv(f, &curve);
        st = tn_atomic_commit(&curve_file);
    }
    if (st == TN_OK && out) st = tn_sample_write(out, &sim.sys);
    char png[1024] = "", prefix[1024];
    if (st == TN_OK) {
        cli_png_path(NULL, csv, png, sizeof png);
        tn_plot_series ser[2] = {{1, 2, "stress (MPa)", 0, 0, NULL}, {1, 7, "broken CL fraction", 1, 0, NULL}};
        if (tn_plot_csv_png(png, csv, compression ? "Compression" : "Tension", "engineering strain", "stress (MPa)",
                            "broken fraction", ser, 2) != TN_OK) {
            fprintf(stderr, "tubenet deform: warning: no plot: %s\n", tn_last_error());
            png[0] = 0;
        }
    }
    snprintf(prefix, sizeof prefix, "%s", maps ? maps : csv);
    if (!maps && strlen(prefix) > 4 && strcmp(prefix + strlen(prefix) - 4, ".csv") == 0) prefix[strlen(prefix) - 4] = 0;
    if (st == TN_OK && png[0]) { /* energies (Figures 4.5, 4.29); network and bundles (Figures 4.14, 4.23, 4.34) */
        char p2[1100];
        snprintf(p2, sizeof p2, "%s_energies.png", prefix);
        /* the deformable part: the clip layers' stretching under the affine approach carries no load */
        tn_plot_series ser[4] = {{1, 14, "U_str", 0, 0, NULL}, {1, 15, "U_bnd", 0, 0, NULL}, {1, 16, "U_vdW", 0, 0, NULL},
                                 {1, 17, "U_CL", 0, 0, NULL}};
        if (tn_plot_csv_png(p2, csv, "Energies of the deformable part", "engineering strain", "energy (eV)", NULL, ser, 4) != TN_OK)
            fprintf(stderr, "tubenet deform: warning: no plot: %s\n", tn_last_error());
        snprintf(p2, sizeof p2, "%s_percolation.png", prefix);
        tn_plot_series ser2[2] = {{1, 10, "percolating fraction f_p", 0, 0, NULL}, {1, 11, "<N_B>", 1, 1, NULL}};
        if (tn_plot_csv_png(p2, csv, "Load-transfer network and bundles", "engineering strain", "f_p", "<N_B>", ser2, 2) != TN_OK)
            fprintf(stderr, "tubenet deform: warning: no plot: %s\n", tn_last_error());
    }
    deform_maps dm = {.poisson_mean = NAN};
    if (st == TN_OK) st = write_maps(prefix, &sim.sys, &curve, &o, &ctx.fields, &dm);
    if (st == TN_OK) {
        double wall = tn_wall_time() - ctx.start;
        if (json) {
            cli_json j;
            cli_json_begin(&j);
            cli_json_number(&j, "modulus_GPa", s.modulus);
            cli_json_number(&j, "strength_MPa", s.strength * 1e3);
            cli_json_number(&j, "strain_at_strength", s.strain_at_strength);
            cli_json_number(&j, "elastic_limit_strain", s.elastic_limit);
            cli_json_number(&j, "broken_fraction", s.broken_fraction);
            cli_json_number(&j, "percolating_fraction", s.percolating_fraction);
            cli_json_number(&j, "poisson_mean", dm.poisson_mean);
            if (dm.have_relief) {
                cli_json_number(&j, "relief_height_nm", dm.relief.height / 10);
                cli_json_number(&j, "relief_wavelength_nm", dm.relief.wavelength[curve.ref_map.axis[0] == o.axis ? 0 : 1] / 10);
                cli_json_number(&j, "relief_wavelength_cross_nm", dm.relief.wavelength[curve.ref_map.axis[0] == o.axis ? 1 : 0] / 10);
                cli_json_number(&j, "relief_1d_fraction", dm.relief.one_d_fraction);
            }
            cli_json_number(&j, "mean_bundle_size_initial", curve.n ? curve.points[0].mean_bundle_size : NAN);
            cli_json_number(&j, "mean_bundle_size_final", curve.n ? curve.points[curve.n - 1].mean_bundle_size : NAN);
            cli_json_integer(&j, "cut_segments", cut);
            cli_json_integer(&j, "cut_crosslinks", cut_cl);
            cli_json_number(&j, "clip_connected_fraction", connected);
            cli_json_number(&j, "area_nm2", curve.area / 100);
            cli_json_number(&j, "length_nm", curve.length0 / 10);
            cli_json_number(&j, "wall_s", wall);
            cli_json_string(&j, "csv", csv);
            if (png[0]) cli_json_string(&j, "png", png);
            cli_json_end(&j);
        } else {
            printf("E = %.4g GPa (fit %g..%g), S_max = %.4g MPa at strain %.4g, elastic limit %.4g, broken %.3f%%, "
                   "percolating network %.3f%% of the mass at S_max\n",
                   s.modulus, fit_lo, fit_hi, s.strength * 1e3, s.strain_at_strength, s.elastic_limit,
                   100 * s.broken_fraction, 100 * s.percolating_fraction);
            if (curve.n)
                printf("<N_B> %.3f -> %.3f", curve.points[0].mean_bundle_size, curve.points[curve.n - 1].mean_bundle_size);
            if (isfinite(dm.poisson_mean)) printf(", mean Poisson coefficient %.3f (%d cells)", dm.poisson_mean, dm.poisson_cells);
            if (dm.have_relief)
                printf(", relief height %.4g nm, dominant wavelength %.4g nm along the axis, %.4g nm across (1-D part %.2f)",
                       dm.relief.height / 10, dm.relief.wavelength[curve.ref_map.axis[0] == o.axis ? 0 : 1] / 10,
                       dm.relief.wavelength[curve.ref_map.axis[0] == o.axis ? 1 : 0] / 10, dm.relief.one_d_fraction);
            printf("\n%ld segments cut, A = %.4g nm^2, L_D0 = %.4g nm, %.1f s; wrote %s%s%s, maps and pictures %s_*\n", cut,
                   curve.area / 100, curve.length0 / 10, wall, csv, png[0] ? " and " : "", png, prefix);
        }
    }
    if (dump) fclose(dump);
    segment_fields_free(&ctx.fields);
    tn_deform_curve_destroy(&curve);
    tn_sim_destroy(&sim);
    tn_system_destroy(&sys); /* when the run did not start (else it is the context's, and empty here) */
    tn_tpm_table_free(&tables);
    return st == TN_OK ? 0 : cli_fail("deform");
}
