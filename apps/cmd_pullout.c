/* tubenet pullout: the mesoscopic pullout test of Section 2.2.5 on a seven-tube cross-linked bundle. */
#include "sample/bundle.h"
#include "cli.h"
#include "core/error.h"
#include "core/util.h"
#include "experiments/pullout.h"
#include "io/lammps.h"
#include "io/plot.h"
#include "io/sample.h"
#include "md/md.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *pullout_help =
    "usage: tubenet pullout [options]\n\n"
    "Builds a bundle of seven hexagonally packed, cross-linked tubes, periodic along its axis z (the\n"
    "tubes are infinite: closed through the box), relaxes it and pulls the central tube along z at\n"
    "V_p while the surrounding tubes are held (Section 2.2.5). Node 0 of every tube is driven along z\n"
    "only. Writes S_p(dz) = -F_p/A_p (Eq. 2.22, A_p = 2 pi R_T L_T theta/30deg, theta = 20.3 deg) as CSV\n"
    "and PNG, and reports E_p = delta_h0 dS_p/d(dz) at dz = 0 (secant over 0.1 A and the fitted slope at 0),\n"
    "S_p,max and dz_max.\n\n"
    "  --chirality N,M        tube type (default 26,0)\n"
    "  --length L             bundle length L_T = box length (default 12nm)\n"
    "  --segment-length L     Delta l_S (default 2nm; the used one divides L_T)\n"
    "  --n0 N                 CL density centre-surround, total over the six pairs (default 0.3/A)\n"
    "  --n1 N                 CL density between the surrounding tubes, total (default 0.3/A)\n"
    "  --distribution D       regular (one CL per pair of neighbouring segments, default) or random\n"
    "                         (as many CLs, one z per CL uniform in [0, L_T)); eps_S = eps0 n / n_S,\n"
    "                         n_S = 6 / Delta l_S\n"
    "  --temperature T        Berendsen thermostat (default 1K)\n"
    "  --tau T                Berendsen coupling time of the pull (default 1ps)\n"
    "  --velocity V           pullout velocity V_p (default 1m/s = 0.01 A/ps)\n"
    "  --distance L           pull up to dz = L (default 8A)\n"
    "  --relax T              relaxation before the pull, strongly thermostatted (default 20ps)\n"
    "  --sample-dz L          spacing of curve points (default 0.01A); forces averaged in between\n"
    "  --secant L             E_p as the secant over [0, L] (default 0.1A)\n"
    "  --fit-range L          also the slope at 0 of a quadratic fit over [0, L] (default 0.2A)\n"
    "  --rigid                drive every node along z (axially rigid tubes, no shear lag)\n"
    "  --dt T                 time step (default 5fs x Delta l_S / 2nm)\n"
    "  --seed S               random CL distribution and initial velocities (default 1)\n"
    "  --vdw-mode MODE        chain (default) or segment\n"
    "  --csv FILE             the curve (default pullout.csv): dz_A, stress_GPa, force_eV_per_A,\n"
    "                         broken_fraction (CLs of the central tube), gap_A, time_ps, temperature_K,\n"
    "                         potential_eV\n"
    "  --plot FILE            PNG of the curve (default: the CSV name with .png); --no-plot: none\n"
    "  --sample FILE          the built bundle as a tubenet sample (before relaxation)\n"
    "  --out FILE             the final state as a tubenet sample\n"
    "  --dump FILE            LAMMPS dump for OVITO, a frame every --dump-dz (default 0.5A)\n"
    "  --quiet                no progress line\n"
    "  --json                 E_p_GPa, E_p_at_zero_GPa, S_p_max_GPa, dz_max_A, relaxed_gap_A,\n"
    "                         broken_fraction, crosslinks_centre, crosslinks_surround, eps_S_eV,\n"
    "                         segment_length_A, A_p_A2, delta_h0_A, wall_s, csv\n";

typedef struct {
    FILE *dump;
    long dump_stride, count;
    int quiet;
    double start, distance;
    tn_status status;
} progress_ctx;

static void on_point(void *vctx, const tn_system *sys, const tn_pullout_point *p, double fraction)
{
    progress_ctx *c = vctx;
    c->count++;
    if (c->dump && c->count % c->dump_stride == 0 && c->status == TN_OK) c->status = tn_lammps_dump_frame(c->dump, sys);
    if (c->quiet) return;
    static double last = 0.0;
    double now = tn_wall_time();
    if (now - last < 2.0 && fraction < 1.0) return;
    last = now;
    double eta = fraction > 0 ? (now - c->start) * (1.0 - fraction) / fraction : 0.0;
    fprintf(stderr, "\rstep %ld  dz = %.3f/%.3g A  S_p = %.4g GPa  broken %.1f%%  gap %.3f A  T = %.3g K  ETA %.0f s   ",
            sys->step, p->dz, c->distance, p->stress, 100.0 * p->broken_fraction, p->gap, p->temperature, eta);
}

int cmd_pullout(int argc, char **argv)
{
    static const char *const flags[] = {"json", "help", "quiet", "no-plot", "rigid", NULL};
    static const char *const valued[] = {CLI_CL_VALUED, "chirality", "length", "segment-length", "n0", "n1",
                                         "distribution", "temperature", "tau", "velocity", "distance", "relax",
                                         "sample-dz", "fit-range", "secant", "dt", "seed", "vdw-mode", "csv", "plot",
                                         "sample", "out", "dump", "dump-dz", NULL};
    cli_cl_options cl_opts;
    cli_cl_options_default(&cl_opts, "PH_2");
    tn_bundle_options b = {.n1 = 26, .n2 = 0, .length = 120.0, .segment_length = 20.0, .n0 = 0.3, .n1_density = 0.3,
                           .distribution = TN_CL_REGULAR, .seed = 1};
    tn_pullout_options po = tn_pullout_default_options();
    tn_md_params mp = tn_md_default_params();
    mp.thermostat = 1;
    mp.target_temperature = 1.0;
    mp.tau = 1.0;
    tn_ff_options ffo = tn_ff_default_options();
    double fit_range = 0.2, secant = 0.1, dump_dz = 0.5;
    int json = 0, quiet = 0, no_plot = 0, have_dt = 0;
    const char *csv = "pullout.csv", *plot = NULL, *sample_out = NULL, *final_out = NULL, *dump_path = NULL;
    long seed = 1;
    cli_args args;
    cli_args_init(&args, argc, argv, flags, valued);
    const char *name, *value;
    int got;
    while ((got = cli_args_next(&args, &name, &value)) > 0) {
        tn_status st = TN_OK;
        if (!name) return cli_usage_error("pullout", "unexpected argument '%s'", value);
        if (strcmp(name, "help") == 0) {
            printf("%s%s", pullout_help, cli_cl_options_help);
            return 0;
        } else if (strcmp(name, "json") == 0) json = 1;
        else if (strcmp(name, "quiet") == 0) quiet = 1;
        else if (strcmp(name, "no-plot") == 0) no_plot = 1;
        else if (strcmp(name, "rigid") == 0) po.rigid = 1;
        else if (cli_cl_option(&cl_opts, name, value, &st)) {
        } else if (strcmp(name, "chirality") == 0) st = tn_parse_chirality(value, &b.n1, &b.n2);
        else if (strcmp(name, "length") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &b.length);
        else if (strcmp(name, "segment-length") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &b.segment_length);
        else if (strcmp(name, "n0") == 0) st = cli_quantity(name, value, TN_DIM_INV_LENGTH, &b.n0);
        else if (strcmp(name, "n1") == 0) st = cli_quantity(name, value, TN_DIM_INV_LENGTH, &b.n1_density);
        else if (strcmp(name, "distribution") == 0) {
            if (strcmp(value, "regular") == 0) b.distribution = TN_CL_REGULAR;
            else if (strcmp(value, "random") == 0) b.distribution = TN_CL_RANDOM;
            else return cli_usage_error("pullout", "--distribution '%s' must be regular or random", value);
        } else if (strcmp(name, "temperature") == 0) st = cli_quantity(name, value, TN_DIM_TEMPERATURE, &mp.target_temperature);
        else if (strcmp(name, "tau") == 0) st = cli_quantity(name, value, TN_DIM_TIME, &mp.tau);
        else if (strcmp(name, "velocity") == 0) st = cli_quantity(name, value, TN_DIM_VELOCITY, &po.velocity);
        else if (strcmp(name, "distance") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &po.distance);
        else if (strcmp(name, "relax") == 0) st = cli_quantity(name, value, TN_DIM_TIME, &po.relax_time);
        else if (strcmp(name, "sample-dz") == 0) {
            st = cli_quantity(name, value, TN_DIM_LENGTH, &po.sample_dz);
            if (st == TN_OK && !(po.sample_dz > 0 && po.sample_dz <= 100))
                st = tn_error(TN_ERR_INPUT, "--sample-dz %s must lie in (0, 100 A]", value);
        }
        else if (strcmp(name, "fit-range") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &fit_range);
        else if (strcmp(name, "secant") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &secant);
        else if (strcmp(name, "dt") == 0) {
            st = cli_quantity(name, value, TN_DIM_TIME, &mp.dt);
            have_dt = 1;
        } else if (strcmp(name, "seed") == 0) st = cli_long(name, value, 0, &seed);
        else if (strcmp(name, "vdw-mode") == 0) {
            if (strcmp(value, "chain") != 0 && strcmp(value, "segment") != 0)
                return cli_usage_error("pullout", "--vdw-mode '%s' must be chain or segment", value);
            ffo.vdw_segment_segment = strcmp(value, "segment") == 0;
        } else if (strcmp(name, "csv") == 0) csv = value;
        else if (strcmp(name, "plot") == 0) plot = value;
        else if (strcmp(name, "sample") == 0) sample_out = value;
        else if (strcmp(name, "out") == 0) final_out = value;
        else if (strcmp(name, "dump") == 0) dump_path = value;
        else if (strcmp(name, "dump-dz") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &dump_dz);
        else return cli_usage_error("pullout", "unknown option --%s", name);
        if (st != TN_OK) return cli_fail("pullout");
    }
    if (got < 0) return cli_fail("pullout");
    if (cli_check_output("pullout", "--csv", csv, NULL) || cli_check_output("pullout", "--dump", dump_path, NULL) ||
        cli_check_output("pullout", "--out", final_out, NULL) || cli_check_output("pullout", "--plot", plot, NULL))
        return 1;
    b.seed = (uint64_t)seed;
    po.seed = (uint64_t)seed;
    if (!(fit_range > 0 && secant > 0 && dump_dz > 0 && mp.tau > 0 && mp.target_temperature >= 0 && (!have_dt || mp.dt > 0)))
        return cli_usage_error("pullout", "--fit-range, --secant, --dump-dz, --tau, --dt must be positive, --temperature >= 0");

    char cl_name[32];
    if (cli_cl_params(&cl_opts, &b.cl, cl_name, sizeof cl_name) != TN_OK) return cli_fail("pullout");
    b.cl_name = cl_name;

    /* delta_h0: the equilibrium gap of two parallel tubes without CLs (tubular potential). */
    tn_tube_type type;
    if (tn_tube_type_init(&type, b.n1, b.n2) != TN_OK) return cli_fail("pullout");
    tn_tpm_table tables; /* loaded once: delta_h0 here, the vdW term of the run */
    if (tn_sim_tables(type.radius, cli_cache_dir(), &tables, NULL) != TN_OK) return cli_fail("pullout");
    const double gap0 = tables.h_eq - 2.0 * type.radius;
    b.gap = gap0;

    tn_system sys;
    tn_box empty = {0};
    tn_system_init(&sys, &empty);
    tn_bundle_report rep;
    tn_sim sim;
    memset(&sim, 0, sizeof sim);
    tn_pullout_curve curve = {0};
    FILE *dump = NULL;
    tn_status st = tn_bundle_build(&sys, &b, &rep);
    if (st == TN_OK && sample_out) st = tn_sample_write(sample_out, &sys);
    tn_sim_config config = cli_sim_config(ffo, 0);
    config.md = mp;
    if (!have_dt) config.md.dt = 0.0;
    config.tables = &tables;
    if (st == TN_OK) st = cli_sim_init(&sim, &config, &sys, quiet);
    if (st == TN_OK && dump_path && !(dump = fopen(dump_path, "w")))
        st = tn_error(TN_ERR_IO, "%s: cannot open the dump for writing", dump_path);
    if (st != TN_OK) goto done;
    if (!quiet)
        fprintf(stderr,
                "tubenet pullout: (%d,%d) bundle, L_T = %.4g nm, %d segments of %.4g A per tube, %s CLs: %ld centre, "
                "%ld surround (eps_S %.4g / %.4g eV, %s), dt = %.3g fs, T = %g K\n",
                b.n1, b.n2, b.length / 10, rep.segments_per_tube, rep.segment_length,
                b.distribution == TN_CL_REGULAR ? "regular" : "random", rep.crosslinks_centre, rep.crosslinks_surround,
                rep.eps_centre, rep.eps_surround, cl_name, sim.md.params.dt * 1e3, mp.target_temperature);
    progress_ctx pc = {.dump = dump,
                       .dump_stride = (long)fmax(1.0, round(dump_dz / po.sample_dz)),
                       .quiet = quiet,
                       .start = tn_wall_time(),
                       .distance = po.distance,
                       .status = TN_OK};
    if (dump) st = tn_lammps_dump_frame(dump, &sim.sys);
    if (st == TN_OK) st = tn_pullout_run(&sim.sys, &sim.md, &po, &curve, on_point, &pc);
    if (!quiet) fputc('\n', stderr);
    if (st == TN_OK) st = pc.status;
    if (st != TN_OK) goto done;
    double wall = tn_wall_time() - pc.start;

    tn_atomic_file out;
    FILE *f = cli_output_open(&out, csv);
    if (!f) {
        st = TN_ERR_IO;
        goto done;
    }
    tn_pullout_csv(f, &curve);
    if ((st = tn_atomic_commit(&out)) != TN_OK) goto done;
    if (final_out && (st = tn_sample_write(final_out, &sim.sys)) != TN_OK) goto done;
    tn_pullout_summary sum;
    if ((st = tn_pullout_analyze(&curve, gap0, fit_range, secant, &sum)) != TN_OK) goto done;
    char png[1024] = "";
    if (!no_plot) {
        cli_png_path(plot, csv, png, sizeof png);
        char title[256];
        snprintf(title, sizeof title, "Pullout, (%d,%d) 7-tube bundle, L_T = %.4g nm, dl_S = %.3g nm, %s CLs, n0 = %.3g/A",
                 b.n1, b.n2, b.length / 10, rep.segment_length / 10,
                 b.distribution == TN_CL_REGULAR ? "regular" : "random", b.n0);
        tn_plot_series s[2] = {{1, 2, "S_p (GPa)", 0, 0, NULL}, {1, 4, "broken CL fraction", 1, 0, NULL}};
        if (tn_plot_csv_png(png, csv, title, "pullout displacement dz (A)", "pullout stress S_p (GPa)",
                            "broken fraction of central-tube CLs", s, 2) != TN_OK) {
            fprintf(stderr, "tubenet pullout: warning: no plot: %s\n", tn_last_error());
            png[0] = 0;
        }
    }
    if (json) {
        cli_json j;
        cli_json_begin(&j);
        cli_json_pullout_summary(&j, &sum);
        cli_json_number(&j, "relaxed_gap_A", curve.relaxed_gap);
        cli_json_number(&j, "broken_fraction", sum.final_broken_fraction);
        cli_json_integer(&j, "crosslinks_centre", rep.crosslinks_centre);
        cli_json_integer(&j, "crosslinks_surround", rep.crosslinks_surround);
        cli_json_number(&j, "eps_S_eV", rep.eps_centre);
        cli_json_number(&j, "segment_length_A", rep.segment_length);
        cli_json_number(&j, "A_p_A2", curve.area);
        cli_json_number(&j, "delta_h0_A", gap0);
        cli_json_number(&j, "wall_s", wall);
        cli_json_string(&j, "csv", csv);
        if (png[0]) cli_json_string(&j, "png", png);
        cli_json_end(&j);
    } else {
        cli_print_pullout_stiffness(&sum, secant, fit_range);
        printf("S_p,max = %.4g GPa at dz_max = %.3f A; broken CLs of the central tube at dz = %.3g A: %.1f%%\n",
               sum.max_stress, sum.dz_at_max, po.distance, 100.0 * sum.final_broken_fraction);
        printf("relaxed gap %.4f A (delta_h0 = %.4f A without CLs); A_p = %.6g A^2; %.1f s; wrote %s%s%s\n",
               curve.relaxed_gap, gap0, curve.area, wall, csv, png[0] ? " and " : "", png);
    }
done:
    if (dump && fclose(dump) != 0 && st == TN_OK) st = tn_error(TN_ERR_IO, "%s: write failed", dump_path);
    tn_pullout_curve_destroy(&curve);
    tn_sim_destroy(&sim);
    tn_system_destroy(&sys); /* a failed build (else it is the context's, and empty here) */
    tn_tpm_table_free(&tables); /* not taken over when the context was not set up */
    return st == TN_OK ? 0 : cli_fail("pullout");
}
