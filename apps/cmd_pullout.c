/* tubenet pullout: the mesoscopic pullout test of Section 2.2.5 on a seven-tube cross-linked bundle. */
#include "sample/bundle.h"
#include "cli.h"
#include "options.h"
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

static const char *pullout_usage =
    "usage: tubenet pullout [options]\n\n"
    "Builds a bundle of seven hexagonally packed, cross-linked tubes, periodic along its axis z (the\n"
    "tubes are infinite: closed through the box), relaxes it and pulls the central tube along z at\n"
    "V_p while the surrounding tubes are held (Section 2.2.5). Node 0 of every tube is driven along z\n"
    "only. Writes S_p(dz) = -F_p/A_p (Eq. 2.22, A_p = 2 pi R_T L_T theta/30deg, theta = 20.3 deg) as CSV\n"
    "and PNG, and reports E_p = delta_h0 dS_p/d(dz) at dz = 0 (secant over 0.1 A and the fitted slope at 0),\n"
    "S_p,max and dz_max.\n\n";

typedef struct {
    tn_bundle_options b;
    int distribution;          /* 0: regular, 1: random */
    tn_pullout_options po;
    tn_md_params md;
    double fit_range, secant, dump_dz;
    long seed;
    int json, quiet, no_plot;
    const char *csv, *plot, *sample_out, *final_out, *dump;
} pullout_args;

static tn_status parse_sample_dz(void *base, const char *value)
{
    double v;
    TN_TRY(tn_parse_quantity(value, TN_DIM_LENGTH, "--sample-dz", &v));
    if (!(v > 0 && v <= 100)) return tn_error(TN_ERR_INPUT, "--sample-dz %s must lie in (0, 100 A]", value);
    ((pullout_args *)base)->po.sample_dz = v;
    return TN_OK;
}

#define PA(member) offsetof(pullout_args, member)
static const cli_option pullout_table[] = {
    {.name = "chirality", .kind = CLI_CHIRALITY, .offset = PA(b.n1), .offset2 = PA(b.n2), .arg = "N,M", .help = "tube type (default 26,0)"},
    {.name = "length", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = PA(b.length),
     .arg = "L", .help = "bundle length L_T = box length (default 12nm)"},
    {.name = "segment-length", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE,
     .offset = PA(b.segment_length), .arg = "L", .help = "Delta l_S (default 2nm; the used one divides L_T)"},
    {.name = "n0", .kind = CLI_QUANTITY, .dim = TN_DIM_INV_LENGTH, .range = CLI_NONNEGATIVE, .offset = PA(b.n0), .arg = "N",
     .help = "CL density centre-surround, total over the six pairs (default 0.3/A)"},
    {.name = "n1", .kind = CLI_QUANTITY, .dim = TN_DIM_INV_LENGTH, .range = CLI_NONNEGATIVE, .offset = PA(b.n1_density),
     .arg = "N", .help = "CL density between the surrounding tubes, total (default 0.3/A)"},
    {.name = "distribution", .kind = CLI_CHOICE, .choices = "regular|random", .offset = PA(distribution), .arg = "D",
     .help = "regular (one CL per pair of neighbouring segments, default) or random\n"
             "(as many CLs, one z per CL uniform in [0, L_T)); eps_S = eps0 n / n_S,\n"
             "n_S = 6 / Delta l_S"},
    {.name = "temperature", .kind = CLI_QUANTITY, .dim = TN_DIM_TEMPERATURE, .range = CLI_NONNEGATIVE,
     .offset = PA(md.target_temperature), .arg = "T", .help = "Berendsen thermostat (default 1K)"},
    {.name = "tau", .kind = CLI_QUANTITY, .dim = TN_DIM_TIME, .range = CLI_POSITIVE, .offset = PA(md.tau), .arg = "T",
     .help = "Berendsen coupling time of the pull (default 1ps)"},
    {.name = "velocity", .kind = CLI_QUANTITY, .dim = TN_DIM_VELOCITY, .range = CLI_POSITIVE, .offset = PA(po.velocity),
     .arg = "V", .help = "pullout velocity V_p (default 1m/s = 0.01 A/ps)"},
    {.name = "distance", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = PA(po.distance),
     .arg = "L", .help = "pull up to dz = L (default 8A)"},
    {.name = "relax", .kind = CLI_QUANTITY, .dim = TN_DIM_TIME, .range = CLI_NONNEGATIVE, .offset = PA(po.relax_time),
     .arg = "T", .help = "relaxation before the pull, strongly thermostatted (default 20ps)"},
    {.name = "sample-dz", .kind = CLI_CUSTOM, .parse = parse_sample_dz, .arg = "L",
     .help = "spacing of curve points (default 0.01A); forces averaged in between"},
    {.name = "secant", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = PA(secant), .arg = "L",
     .help = "E_p as the secant over [0, L] (default 0.1A)"},
    {.name = "fit-range", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = PA(fit_range),
     .arg = "L", .help = "also the slope at 0 of a quadratic fit over [0, L] (default 0.2A)"},
    {.name = "rigid", .kind = CLI_FLAG, .offset = PA(po.rigid), .help = "drive every node along z (axially rigid tubes, no shear lag)"},
    {.name = "dt", .kind = CLI_QUANTITY, .dim = TN_DIM_TIME, .range = CLI_POSITIVE, .offset = PA(md.dt), .arg = "T",
     .help = "time step (default 5fs x Delta l_S / 2nm)"},
    {.name = "seed", .kind = CLI_INTEGER, .offset = PA(seed), .arg = "S",
     .help = "random CL distribution and initial velocities (default 1)"},
    {.name = "csv", .kind = CLI_TEXT, .offset = PA(csv), .arg = "FILE",
     .help = "the curve (default pullout.csv): dz_A, stress_GPa, force_eV_per_A,\n"
             "broken_fraction (CLs of the central tube), gap_A, time_ps, temperature_K,\n"
             "potential_eV"},
    {.name = "plot", .kind = CLI_TEXT, .offset = PA(plot), .arg = "FILE",
     .help = "PNG of the curve (default: the CSV name with .png)"},
    {.name = "no-plot", .kind = CLI_FLAG, .offset = PA(no_plot), .help = "no PNG"},
    {.name = "sample", .kind = CLI_TEXT, .offset = PA(sample_out), .arg = "FILE",
     .help = "the built bundle as a tubenet sample (before relaxation)"},
    {.name = "out", .kind = CLI_TEXT, .offset = PA(final_out), .arg = "FILE", .help = "the final state as a tubenet sample"},
    {.name = "dump", .kind = CLI_TEXT, .offset = PA(dump), .arg = "FILE",
     .help = "LAMMPS dump for OVITO, a frame every --dump-dz"},
    {.name = "dump-dz", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = PA(dump_dz), .arg = "L",
     .help = "(default 0.5A)"},
    {.name = "quiet", .kind = CLI_FLAG, .offset = PA(quiet), .help = "no progress line"},
    {.name = "json", .kind = CLI_FLAG, .offset = PA(json),
     .help = "E_p_GPa, E_p_at_zero_GPa, S_p_max_GPa, dz_max_A, relaxed_gap_A,\n"
             "broken_fraction, crosslinks_centre, crosslinks_surround, eps_S_eV,\n"
             "segment_length_A, A_p_A2, delta_h0_A, wall_s, csv"},
    {0}};
#undef PA

/* The option tables of the command (recipe keys are checked against them). */
const cli_option *const cmd_pullout_options[] = {pullout_table, cli_cl_group, cli_ff_group, NULL};

typedef struct {
    FILE *dump;
    long dump_stride, count;
    int quiet;
    double start, distance, last;
    tn_status status;
} progress_ctx;

static void on_point(void *vctx, const tn_system *sys, const tn_pullout_point *p, double fraction)
{
    progress_ctx *c = vctx;
    c->count++;
    if (c->dump && c->count % c->dump_stride == 0 && c->status == TN_OK) c->status = tn_lammps_dump_frame(c->dump, sys);
    if (c->quiet) return;
    double now = tn_wall_time();
    if (now - c->last < 2.0 && fraction < 1.0) return;
    c->last = now;
    char eta[32];
    tn_format_duration(fraction > 0 ? (now - c->start) * (1.0 - fraction) / fraction : 0.0, eta, sizeof eta);
    fprintf(stderr, "\rstep %ld  dz = %.3f/%.3g A  S_p = %.4g GPa  broken %.1f%%  gap %.3f A  T = %.3g K  ETA %s   ",
            sys->step, p->dz, c->distance, p->stress, 100.0 * p->broken_fraction, p->gap, p->temperature, eta);
}

/* A run: the bundle in a context, its curve and analysis. */
typedef struct {
    tn_sim sim;
    tn_bundle_report rep;
    char cl_name[32];
    double gap0, wall;
    tn_pullout_curve curve;
    tn_pullout_summary sum;
    char png[1024];
} pullout_run;

static int parse(int argc, char **argv, pullout_args *a, cli_cl_options *cl, cli_ff_args *ff)
{
    memset(a, 0, sizeof *a);
    a->b = (tn_bundle_options){.n1 = 26, .n2 = 0, .length = 120.0, .segment_length = 20.0, .n0 = 0.3, .n1_density = 0.3,
                               .distribution = TN_CL_REGULAR, .seed = 1};
    a->po = tn_pullout_default_options();
    a->md = tn_md_default_params();
    a->md.thermostat = 1, a->md.target_temperature = 1.0, a->md.tau = 1.0, a->md.dt = 0.0; /* 0: by segment length */
    a->fit_range = 0.2, a->secant = 0.1, a->dump_dz = 0.5, a->seed = 1, a->csv = "pullout.csv";
    cli_cl_options_default(cl, "PH_2");
    cli_ff_args_default(ff);
    const cli_group groups[] = {{pullout_table, a}, {cli_cl_group, cl}, {cli_ff_group, ff}, {0}};
    cli_parsed p;
    int rc = cli_parse("pullout", pullout_usage, groups, argc, argv, &p);
    if (rc) return rc;
    if (p.n_positional) return cli_usage_error("pullout", "unexpected argument '%s'", p.positional[0]);
    if (cli_check_output("pullout", "--csv", a->csv, NULL) || cli_check_output("pullout", "--dump", a->dump, NULL) ||
        cli_check_output("pullout", "--out", a->final_out, NULL) || cli_check_output("pullout", "--plot", a->plot, NULL))
        return 1;
    a->b.distribution = a->distribution ? TN_CL_RANDOM : TN_CL_REGULAR;
    a->b.seed = a->po.seed = (uint64_t)a->seed;
    return 0;
}

/* The bundle (its CLs at delta_h0, the gap of the tables loaded once for the run) in a context. */
static tn_status setup(pullout_args *a, const cli_cl_options *cl, const cli_ff_args *ff, pullout_run *r)
{
    TN_TRY(cli_cl_params(cl, &a->b.cl, r->cl_name, sizeof r->cl_name));
    a->b.cl_name = r->cl_name;
    tn_tube_type type;
    TN_TRY(tn_tube_type_init(&type, a->b.n1, a->b.n2));
    const tn_tpm_table *tables = cli_shared_tables(type.radius, a->quiet); /* delta_h0 here, the vdW term of the run */
    if (!tables) return TN_ERR_IO;
    r->gap0 = tables->h_eq - 2.0 * type.radius; /* delta_h0: two parallel tubes without CLs */
    a->b.gap = r->gap0;
    tn_system sys;
    tn_box empty = {0};
    tn_system_init(&sys, &empty);
    tn_status st = cli_writes() ? tn_bundle_build(&sys, &a->b, &r->rep) : TN_OK; /* under mpirun rank 0 builds it */
    st = cli_agree(st);
    if (st == TN_OK && a->sample_out) st = cli_write_sample(a->sample_out, &sys);
    tn_sim_config config = cli_sim_config_of(ff);
    config.md = a->md;
    config.shared_tables = tables;
    if (st == TN_OK) st = cli_sim_init(&r->sim, &config, &sys, a->quiet);
    tn_system_destroy(&sys); /* a failed build (else it is the context's, and empty here) */
    return st;
}

static tn_status run(const pullout_args *a, pullout_run *r)
{
    FILE *dump = NULL; /* under mpirun rank 0 writes it, of the whole sample */
    if (a->dump && cli_writes() && !(dump = fopen(a->dump, "w")))
        tn_error(TN_ERR_IO, "%s: cannot open the dump for writing", a->dump);
    TN_TRY(cli_agree(a->dump && cli_writes() && !dump ? TN_ERR_IO : TN_OK));
    const tn_bundle_options *b = &a->b;
    if (!a->quiet)
        fprintf(stderr,
                "tubenet pullout: (%d,%d) bundle, L_T = %.4g nm, %d segments of %.4g A per tube, %s CLs: %ld centre, "
                "%ld surround (eps_S %.4g / %.4g eV, %s), dt = %.3g fs, T = %g K\n",
                b->n1, b->n2, b->length / 10, r->rep.segments_per_tube, r->rep.segment_length,
                b->distribution == TN_CL_REGULAR ? "regular" : "random", r->rep.crosslinks_centre,
                r->rep.crosslinks_surround, r->rep.eps_centre, r->rep.eps_surround, r->cl_name,
                r->sim.md.params.dt * 1e3, a->md.target_temperature);
    progress_ctx pc = {.dump = dump, .dump_stride = (long)fmax(1.0, round(a->dump_dz / a->po.sample_dz)),
                       .quiet = a->quiet, .start = tn_wall_time(), .distance = a->po.distance, .status = TN_OK};
    const tn_system *whole;
    tn_status st = tn_sim_whole(&r->sim, &whole);
    if (st == TN_OK && dump) st = tn_lammps_dump_frame(dump, whole);
    st = cli_agree(st);
    if (st == TN_OK) st = tn_pullout_run(&r->sim.sys, &r->sim.md, &a->po, &r->curve, on_point, &pc);
    if (!a->quiet) fputc('\n', stderr);
    if (st == TN_OK) st = pc.status;
    r->wall = tn_wall_time() - pc.start;
    if (dump && fclose(dump) != 0 && st == TN_OK) st = tn_error(TN_ERR_IO, "%s: write failed", a->dump);
    return cli_agree(st);
}

/* The curve CSV and plot, the final sample, the analysis. */
static tn_status write_outputs_here(const pullout_args *a, pullout_run *r, const tn_system *sys);

/* Under mpirun: the whole sample gathered, the files written on rank 0. */
static tn_status write_outputs(const pullout_args *a, pullout_run *r)
{
    const tn_system *whole;
    TN_TRY(tn_sim_whole(&r->sim, &whole));
    TN_TRY(cli_agree(cli_writes() ? write_outputs_here(a, r, whole) : TN_OK));
    return tn_pullout_analyze(&r->curve, r->gap0, a->fit_range, a->secant, &r->sum); /* the same curve everywhere */
}

static tn_status write_outputs_here(const pullout_args *a, pullout_run *r, const tn_system *sys)
{
    tn_atomic_file out;
    FILE *f = cli_output_open(&out, a->csv);
    if (!f) return TN_ERR_IO;
    tn_pullout_csv(f, &r->curve);
    TN_TRY(tn_atomic_commit(&out));
    if (a->final_out) TN_TRY(cli_write_sample(a->final_out, sys));
    r->png[0] = 0;
    if (a->no_plot) return TN_OK;
    cli_png_path(a->plot, a->csv, r->png, sizeof r->png);
    const tn_bundle_options *b = &a->b;
    char title[256];
    snprintf(title, sizeof title, "Pullout, (%d,%d) 7-tube bundle, L_T = %.4g nm, dl_S = %.3g nm, %s CLs, n0 = %.3g/A",
             b->n1, b->n2, b->length / 10, r->rep.segment_length / 10,
             b->distribution == TN_CL_REGULAR ? "regular" : "random", b->n0);
    tn_plot_series s[2] = {{1, 2, "S_p (GPa)", 0, 0, NULL}, {1, 4, "broken CL fraction", 1, 0, NULL}};
    if (tn_plot_csv_png(r->png, a->csv, title, "pullout displacement dz (A)", "pullout stress S_p (GPa)",
                        "broken fraction of central-tube CLs", s, 2) != TN_OK) {
        fprintf(stderr, "tubenet pullout: warning: no plot: %s\n", tn_last_error());
        r->png[0] = 0;
    }
    return TN_OK;
}

static void report(const pullout_args *a, const pullout_run *r)
{
    const tn_pullout_summary *sum = &r->sum;
    if (a->json) {
        cli_json j;
        cli_json_begin(&j);
        cli_json_pullout_summary(&j, sum);
        cli_json_number(&j, "relaxed_gap_A", r->curve.relaxed_gap);
        cli_json_number(&j, "broken_fraction", sum->final_broken_fraction);
        cli_json_integer(&j, "crosslinks_centre", r->rep.crosslinks_centre);
        cli_json_integer(&j, "crosslinks_surround", r->rep.crosslinks_surround);
        cli_json_number(&j, "eps_S_eV", r->rep.eps_centre);
        cli_json_number(&j, "segment_length_A", r->rep.segment_length);
        cli_json_number(&j, "A_p_A2", r->curve.area);
        cli_json_number(&j, "delta_h0_A", r->gap0);
        cli_json_number(&j, "wall_s", r->wall);
        cli_json_string(&j, "csv", a->csv);
        if (r->png[0]) cli_json_string(&j, "png", r->png);
        cli_json_end(&j);
        return;
    }
    cli_print_pullout_stiffness(sum, a->secant, a->fit_range);
    printf("S_p,max = %.4g GPa at dz_max = %.3f A; broken CLs of the central tube at dz = %.3g A: %.1f%%\n",
           sum->max_stress, sum->dz_at_max, a->po.distance, 100.0 * sum->final_broken_fraction);
    printf("relaxed gap %.4f A (delta_h0 = %.4f A without CLs); A_p = %.6g A^2; %.1f s; wrote %s%s%s\n",
           r->curve.relaxed_gap, r->gap0, r->curve.area, r->wall, a->csv, r->png[0] ? " and " : "", r->png);
}

int cmd_pullout(int argc, char **argv)
{
    pullout_args a;
    cli_cl_options cl;
    cli_ff_args ff;
    int rc = parse(argc, argv, &a, &cl, &ff);
    if (rc) return rc;
    pullout_run *r = calloc(1, sizeof *r);
    if (!r) return tn_error(TN_ERR_NOMEM, "pullout"), cli_fail("pullout");
    tn_status st = setup(&a, &cl, &ff, r);
    if (st == TN_OK) st = run(&a, r);
    if (st == TN_OK) st = write_outputs(&a, r);
    if (st == TN_OK) report(&a, r);
    tn_pullout_curve_destroy(&r->curve);
    tn_sim_destroy(&r->sim);
    free(r);
    return st == TN_OK ? 0 : cli_fail("pullout");
}
