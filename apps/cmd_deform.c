/* tubenet deform SAMPLE --tension|--compression: quasi-static loading with clip layers (Section 4.1). */
#include "cli.h"
#include "core/constants.h"
#include "core/error.h"
#include "core/util.h"
#include "experiments/deform.h"
#include "io/lammps.h"
#include "io/plot.h"
#include "io/sample.h"
#include <math.h>
#include <string.h>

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
    "  --csv FILE            the curve (default deform.csv): strain, stress_MPa, stretch_eV, bend_eV, vdw_eV,\n"
    "                        crosslink_eV, broken_fraction, time_ps, temperature_K, percolating_fraction;\n"
    "                        PNG next to it\n"
    "  --out FILE            the final sample   --dump FILE --dump-every-strain E (default 0.005)\n"
    "  --quiet   --json      modulus_GPa, strength_MPa, strain_at_strength, elastic_limit_strain,\n"
    "                        broken_fraction, percolating_fraction (at S_max), cut_segments, area_nm2,\n"
    "                        length_nm, wall_s\n";

typedef struct {
    FILE *dump;
    long stride, count;
    int quiet;
    double start, max_strain, last;
    tn_status status;
} deform_ctx;

static void on_point(void *v, const tn_system *sys, const tn_deform_point *p, double fraction)
{
    deform_ctx *c = v;
    c->count++;
    if (c->dump && c->count % c->stride == 0 && c->status == TN_OK) c->status = tn_lammps_dump_frame(c->dump, sys);
    if (c->quiet) return;
    double now = tn_wall_time();
    if (now - c->last < 2.0 && fraction < 1.0) return;
    c->last = now;
    fprintf(stderr, "\rstep %ld  strain %.5f/%.4g  S = %.5g MPa  broken %.3f%%  T = %.3g K  ETA %.0f s   ", sys->step,
            p->strain, c->max_strain, p->stress * 1e3, 100 * p->broken_fraction, p->temperature,
            fraction > 0 ? (now - c->start) * (1 - fraction) / fraction : 0.0);
}

int cmd_deform(int argc, char **argv)
{
    static const char *const flags[] = {"json", "help", "quiet", "tension", "compression", "affine", "no-vdw",
                                        "no-buckling", "file-masses", NULL};
    static const char *const valued[] = {"axis", "strain-rate", "max-strain", "clip", "temperature", "tau", "dt",
                                         "sample-strain", "fit", "eps-threshold", "vdw-mode", "csv", "out", "dump", "dump-every-strain",
                                         CLI_SAMPLE_VALUED, NULL};
    tn_deform_options o = tn_deform_default_options();
    tn_md_params mp = tn_md_default_params();
    mp.thermostat = 1, mp.target_temperature = 30.0, mp.tau = 1.0;
    tn_ff_options ffo = tn_ff_default_options();
    cli_sample_options so;
    cli_sample_options_default(&so);
    const char *sample = NULL, *csv = "deform.csv", *out = NULL, *dump_path = NULL;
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
            printf("%s\n%s", deform_help, cli_sample_options_help);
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
        } else if (strcmp(name, "sample-strain") == 0) st = cli_quantity(name, value, TN_DIM_NONE, &o.sample_strain);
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
        else if (!cli_sample_option(&so, name, value, &st)) return cli_usage_error("deform", "unknown option --%s", name);
        if (st != TN_OK) return cli_fail("deform");
    }
    if (got < 0) return cli_fail("deform");
    if (!sample) return cli_usage_error("deform", "missing SAMPLE");
    if (tension == compression) return cli_usage_error("deform", "give one of --tension or --compression");
    o.compression = compression;
    tn_system loaded, sys;
    if (cli_load_system(sample, &so, &loaded) != TN_OK) return cli_fail("deform");
    long cut = 0;
    tn_status st = TN_OK;
    if (loaded.box.periodic[o.axis]) {
        st = tn_release_periodicity(&loaded, o.axis, &sys, &cut);
        tn_system_destroy(&loaded);
        if (st != TN_OK) return cli_fail("deform");
    } else {
        sys = loaded;
    }
    if (!have_dt) mp.dt = tn_md_recommended_dt(&sys);
    cli_forcefield cf;
    tn_md md;
    tn_deform_curve curve = {0};
    FILE *dump = NULL;
    st = cli_forcefield_setup(&cf, &sys, ffo, no_vdw, quiet);
    if (st == TN_OK) st = tn_md_init(&md, &mp, &cf.ff, cf.have_neigh ? &cf.neigh : NULL);
    if (st == TN_OK && dump_path && !(dump = fopen(dump_path, "w")))
        st = tn_error(TN_ERR_IO, "%s: cannot open the dump for writing", dump_path);
    deform_ctx ctx = {.dump = dump, .stride = (long)fmax(1, round(dump_every / o.sample_strain)), .quiet = quiet,
                      .start = tn_wall_time(), .max_strain = o.max_strain, .status = TN_OK};
    if (st == TN_OK && !quiet)
        fprintf(stderr, "tubenet deform: %s along %c, %d nodes, %ld segments cut, strain rate %g /ns, T = %g K, dt = %g fs\n",
                compression ? "compression" : "tension", 'x' + o.axis, sys.n_nodes, cut, o.strain_rate * 1e3,
                mp.target_temperature, mp.dt * 1e3);
    if (st == TN_OK) st = tn_deform_run(&sys, &md, &o, &curve, on_point, &ctx);
    if (!quiet) fputc('\n', stderr);
    if (st == TN_OK) st = ctx.status;
    tn_deform_summary s;
    if (st == TN_OK) st = tn_deform_analyze(&curve, fit_lo, fit_hi, &s);
    FILE *f = st == TN_OK ? fopen(csv, "w") : NULL;
    if (st == TN_OK && !f) st = tn_error(TN_ERR_IO, "%s: cannot open for writing", csv);
    if (f) {
        tn_deform_csv(f, &curve);
        if (fclose(f) != 0) st = tn_error(TN_ERR_IO, "%s: write failed", csv);
    }
    if (st == TN_OK && out) st = tn_sample_write(out, &sys);
    char png[1024] = "";
    if (st == TN_OK) {
        cli_png_path(NULL, csv, png, sizeof png);
        tn_plot_series ser[2] = {{1, 2, "stress (MPa)", 0}, {1, 7, "broken CL fraction", 1}};
        if (tn_plot_csv_png(png, csv, compression ? "Compression" : "Tension", "engineering strain", "stress (MPa)",
                            "broken fraction", ser, 2) != TN_OK) {
            fprintf(stderr, "tubenet deform: warning: no plot: %s\n", tn_last_error());
            png[0] = 0;
        }
    }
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
            cli_json_integer(&j, "cut_segments", cut);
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
            printf("%ld segments cut, A = %.4g nm^2, L_D0 = %.4g nm, %.1f s; wrote %s%s%s\n", cut, curve.area / 100,
                   curve.length0 / 10, wall, csv, png[0] ? " and " : "", png);
        }
    }
    if (dump) fclose(dump);
    tn_deform_curve_destroy(&curve);
    cli_forcefield_destroy(&cf);
    tn_system_destroy(&sys);
    return st == TN_OK ? 0 : cli_fail("deform");
}
