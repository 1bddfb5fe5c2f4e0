/* tubenet analyze SAMPLE: structural characterization (Chapter 3): bundle size, HOF, tilt, tortuosity,
 * density, strain; PDFs as CSV and PNG, a dump with N_B and strain per node, top and side views. */
#include "analysis/structure.h"
#include "core/constants.h"
#include "analysis/surface.h"
#include "cli.h"
#include "options.h"
#include "core/error.h"
#include "io/lammps.h"
#include "io/vtk.h"
#include "io/plot.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *analyze_usage =
    "usage: tubenet analyze SAMPLE [options]\n\n"
    "Structure of a sample (native sample or LAMMPS data file with --chirality):\n"
    "  N_B   local bundle size of every segment: the tubes whose axes cross the plane through the\n"
    "        segment's centre normal to it, within --parallel-angle of it, connected to it in that\n"
    "        cross-section by surface gaps below --gap-threshold (breadth-first); its PDF, <N_B>, the\n"
    "        equivalent diameter D = (2 R_T + dh0) sqrt(6 N_B / (pi sqrt 3)), <D> = D(<N_B>), the most\n"
    "        probable D_0 (mode of the N_B PDF) and D_max\n"
    "  HOF   (3 <cos^2 theta> - 1) / 2 about --axis over segments (length-weighted), tilt PDF\n"
    "  tau   tortuosity C / L_T (end-to-end distance over contour length, unwrapped) per tube\n"
    "  rho   material density (box along periodic axes, tube extent + 2 R_T along the others)\n"
    "  strain PDF of the segment strain L / L0 - 1\n"
    "  h     films (z not periodic): thickness map on cells of --map-cell in x-y, h = highest z + R_T minus\n"
    "        lowest z - R_T of the cell's nodes (cells with fewer than 3 nodes left out); mean and spread\n\n";

typedef struct {
    int axis, json;
    double gap, gap_threshold, parallel, map_cell;
    const char *prefix;
} analyze_args;

#define AA(member) offsetof(analyze_args, member)
static const cli_option analyze_table[] = {
    {.name = "axis", .kind = CLI_CHOICE, .choices = "x|y|z", .offset = AA(axis), .arg = "x|y|z",
     .help = "orientation axis (default z)"},
    {.name = "gap", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = AA(gap), .arg = "L",
     .help = "equilibrium gap dh0 (default: the tubular potential's)"},
    {.name = "gap-threshold", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE,
     .offset = AA(gap_threshold), .arg = "L", .help = "bundle neighbours (default dh0 + 1A)"},
    {.name = "parallel-angle", .kind = CLI_QUANTITY, .dim = TN_DIM_ANGLE, .range = CLI_POSITIVE, .offset = AA(parallel),
     .arg = "A", .help = "bundle neighbours (default 20deg)"},
    {.name = "map-cell", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = AA(map_cell),
     .arg = "L", .help = "films: cell size of the thickness map (default 50nm)"},
    {.name = "out", .kind = CLI_TEXT, .offset = AA(prefix), .arg = "PREFIX",
     .help = "write PREFIX_bundle_pdf.csv, PREFIX_tilt_pdf.csv, PREFIX_strain_pdf.csv,\n"
             "PREFIX_tortuosity.csv, PNG plots of them, PREFIX_top.png and PREFIX_side.png\n"
             "(segments coloured by N_B), PREFIX.dump (columns N_B, strain, for OVITO), PREFIX.vtk\n"
             "(the same for ParaView: tubes as polylines with radius, CLs as lines) and,\n"
             "for films, PREFIX_thickness.csv and .png (the thickness map)"},
    {.name = "json", .kind = CLI_FLAG, .offset = AA(json),
     .help = "mean_bundle_size, mean_bundle_diameter_nm, most_probable_bundle_diameter_nm,\n"
             "max_bundle_diameter_nm, hof, mean_tilt_deg, mean_tortuosity, std_tortuosity,\n"
             "density_g_cm3, segments, tubes; films: mean_thickness_nm, std_thickness_nm,\n"
             "thickness_cells; cross-linked samples: cl_tube_pairs, cl_partners_per_tube,\n"
             "cl_max_per_pair, cl_linked_fraction, cl_largest_cluster_fraction,\n"
             "cl_spanning_fraction_x/y/z (see crosslink)"},
    {0}};
#undef AA

/* The option tables of the command (recipe keys are checked against them). */
const cli_option *const cmd_analyze_options[] = {analyze_table, cli_sample_group, NULL};

/* Films: the thickness map (analysis/surface.h) as CSV and PNG under prefix (if given). */
static tn_status thickness_map(const tn_system *sys, double cell, const char *prefix, tn_film_thickness *t)
{
    tn_surface_map m;
    TN_TRY(tn_film_thickness_map(sys, cell, 3, &m, t));
    if (!t->have) return TN_OK;
    t->have = t->cells > 0;
    tn_status st = TN_OK;
    if (prefix) {
        char path[1024], png[1024];
        snprintf(path, sizeof path, "%s_thickness.csv", prefix);
        tn_atomic_file out;
        FILE *f = cli_output_open(&out, path);
        if (!f) st = TN_ERR_IO;
        if (f) {
            tn_surface_thickness_csv(f, &m, 3);
            st = tn_atomic_commit(&out);
            snprintf(png, sizeof png, "%s_thickness.png", prefix);
            if (st == TN_OK && tn_plot_map_png(png, path, 1, 2, 3, "Film thickness", "x (nm)", "y (nm)", "h (nm)") != TN_OK)
                fprintf(stderr, "tubenet analyze: warning: no plot: %s\n", tn_last_error());
        }
    }
    tn_surface_map_free(&m);
    return st;
}

static FILE *open_out(tn_atomic_file *out, const char *prefix, const char *suffix, char *path, size_t n)
{
    snprintf(path, n, "%s%s", prefix, suffix);
    return cli_output_open(out, path);
}

/* Histogram PDF of values over [lo, hi) in nbins bins (density: integrates to 1). */
static tn_status write_pdf(const char *path, const char *xname, const double *v, int n, double lo, double hi, int nbins)
{
    double *h = calloc((size_t)nbins, sizeof *h);
    if (!h) return tn_error(TN_ERR_NOMEM, "histogram");
    int used = 0;
    for (int i = 0; i < n; i++) {
        if (!isfinite(v[i])) continue;
        int b = (int)floor((v[i] - lo) / (hi - lo) * nbins);
        if (b < 0) b = 0;
        if (b >= nbins) b = nbins - 1;
        h[b]++, used++;
    }
    tn_atomic_file out;
    FILE *f = cli_output_open(&out, path);
    if (!f) {
        free(h);
        return TN_ERR_IO;
    }
    fprintf(f, "%s,pdf\n", xname);
    const double w = (hi - lo) / nbins;
    for (int b = 0; b < nbins; b++) fprintf(f, "%.6g,%.6g\n", lo + (b + 0.5) * w, used ? h[b] / (used * w) : 0.0);
    free(h);
    return tn_atomic_commit(&out);
}

static void plot_pdf(const char *csv, const char *png, const char *title, const char *xlabel)
{
    tn_plot_series s = {1, 2, "PDF", 0, 0, NULL};
    if (tn_plot_csv_png(png, csv, title, xlabel, "probability density", NULL, &s, 1) != TN_OK)
        fprintf(stderr, "tubenet analyze: warning: no plot %s: %s\n", png, tn_last_error());
}

/* Top (x-y) and side (x-z) views: every segment a line coloured by N_B. */
static tn_status render(const tn_system *sys, const tn_structure *s, const char *prefix)
{
    double *nb = malloc((size_t)(s->n_segments ? s->n_segments : 1) * sizeof *nb);
    if (!nb) return tn_error(TN_ERR_NOMEM, "rendering");
    int max_nb = 1;
    for (int q = 0; q < s->n_segments; q++) nb[q] = s->bundle_size[q], max_nb = s->bundle_size[q] > max_nb ? s->bundle_size[q] : max_nb;
    tn_status st = tn_plot_segments(prefix, sys, s->n_segments, s->segment_node, nb, 1, max_nb > 1 ? max_nb : 2, "N_B",
                                    "local bundle size");
    free(nb);
    return st;
}

/* The PDFs and tortuosities as CSV with plots, the dump with N_B and strain per node, the renderings. */
static tn_status write_outputs(const char *prefix, tn_system *sys, const tn_structure *s, const double *count, int max_nb)
{
    char path[1024], png[1024];
    tn_atomic_file out;
    FILE *f = open_out(&out, prefix, "_bundle_pdf.csv", path, sizeof path);
    if (!f) return TN_ERR_IO;
    fprintf(f, "N_B,pdf,D_nm\n");
    for (int k = 1; k <= max_nb; k++)
        fprintf(f, "%d,%.6g,%.5g\n", k, count[k] / (s->n_segments ? s->n_segments : 1), tn_bundle_diameter(s, k) / 10);
    TN_TRY(tn_atomic_commit(&out));
    snprintf(png, sizeof png, "%s_bundle_pdf.png", prefix);
    plot_pdf(path, png, "Local bundle size", "N_B (tubes in the bundle cross-section)");
    snprintf(path, sizeof path, "%s_tilt_pdf.csv", prefix);
    TN_TRY(write_pdf(path, "tilt_deg", s->tilt_deg, s->n_segments, 0.0, 90.0, 45));
    snprintf(png, sizeof png, "%s_tilt_pdf.png", prefix);
    plot_pdf(path, png, "Segment tilt to the axis", "tilt (deg)");
    double lo = 0, hi = 0;
    for (int q = 0; q < s->n_segments; q++) lo = fmin(lo, s->strain[q]), hi = fmax(hi, s->strain[q]);
    if (hi - lo < 1e-6) lo -= 1e-3, hi += 1e-3;
    snprintf(path, sizeof path, "%s_strain_pdf.csv", prefix);
    TN_TRY(write_pdf(path, "strain", s->strain, s->n_segments, lo, hi, 50));
    snprintf(png, sizeof png, "%s_strain_pdf.png", prefix);
    plot_pdf(path, png, "Segment strain", "L / L0 - 1");
    if (!(f = open_out(&out, prefix, "_tortuosity.csv", path, sizeof path))) return TN_ERR_IO;
    fprintf(f, "tube,tortuosity\n");
    for (int t = 0; t < s->n_tubes; t++) fprintf(f, "%d,%.8g\n", t + 1, s->tortuosity[t]);
    TN_TRY(tn_atomic_commit(&out));
    /* per node: N_B and strain of the segment starting there (the last node: its previous segment) */
    double *nb = calloc((size_t)sys->n_nodes + 1, sizeof *nb), *strain = calloc((size_t)sys->n_nodes + 1, sizeof *strain);
    tn_status st = nb && strain ? TN_OK : tn_error(TN_ERR_NOMEM, "dump columns");
    for (int q = 0; st == TN_OK && q < s->n_segments; q++) {
        int i = s->segment_node[q], j = sys->next[i];
        nb[i] = s->bundle_size[q], strain[i] = s->strain[q];
        if (j >= 0 && sys->next[j] < 0) nb[j] = s->bundle_size[q], strain[j] = s->strain[q];
    }
    if (st == TN_OK && !(f = open_out(&out, prefix, ".dump", path, sizeof path))) st = TN_ERR_IO;
    if (st == TN_OK) {
        const char *names[2] = {"N_B", "strain"};
        const double *vals[2] = {nb, strain};
        memset(sys->force, 0, (size_t)sys->n_nodes * sizeof *sys->force);
        st = tn_lammps_dump_frame_ex(f, sys, 2, names, vals);
        if (st == TN_OK) st = tn_atomic_commit(&out);
        else tn_atomic_abort(&out);
        if (st == TN_OK) { /* the same for ParaView */
            snprintf(path, sizeof path, "%s.vtk", prefix);
            st = tn_vtk_write(path, sys, 2, names, vals);
        }
    }
    free(nb), free(strain);
    if (st == TN_OK && render(sys, s, prefix) != TN_OK)
        fprintf(stderr, "tubenet analyze: warning: no rendering: %s\n", tn_last_error());
    return st;
}

static tn_status report(const analyze_args *a, const tn_system *sys, const tn_structure *s, int max_nb, int mode,
                        const tn_film_thickness *th)
{
    const double d0 = tn_bundle_diameter(s, mode), dmax = tn_bundle_diameter(s, max_nb);
    if (!a->json) {
        printf("segments %d, tubes %d, material density %.4g g/cm^3\n", s->n_segments, s->n_tubes, s->density_g_cm3);
        printf("bundle size <N_B> %.3f (max %d); <D> %.3f nm, D_0 %.3f nm, D_max %.3f nm\n", s->mean_bundle_size, max_nb,
               s->mean_bundle_diameter / 10, d0 / 10, dmax / 10);
        printf("HOF about %c %.4f, mean tilt %.2f deg; tortuosity %.4f +- %.4f\n", 'x' + a->axis, s->hof,
               s->mean_tilt_deg, s->mean_tortuosity, s->std_tortuosity);
        if (th->have)
            printf("film thickness %.4g +- %.3g nm over %d cells of %.3g nm\n", th->mean / 10, th->std / 10, th->cells,
                   a->map_cell / 10);
        return cli_report_cl_network(sys, NULL, "analyze");
    }
    cli_json j;
    cli_json_begin(&j);
    cli_json_number(&j, "mean_bundle_size", s->mean_bundle_size);
    cli_json_number(&j, "mean_bundle_diameter_nm", s->mean_bundle_diameter / 10);
    cli_json_number(&j, "most_probable_bundle_diameter_nm", d0 / 10);
    cli_json_number(&j, "max_bundle_diameter_nm", dmax / 10);
    cli_json_integer(&j, "max_bundle_size", max_nb);
    cli_json_number(&j, "hof", s->hof);
    cli_json_number(&j, "mean_tilt_deg", s->mean_tilt_deg);
    cli_json_number(&j, "mean_tortuosity", s->mean_tortuosity);
    cli_json_number(&j, "std_tortuosity", s->std_tortuosity);
    cli_json_number(&j, "density_g_cm3", s->density_g_cm3);
    cli_json_integer(&j, "segments", s->n_segments);
    cli_json_integer(&j, "tubes", s->n_tubes);
    if (th->have) {
        cli_json_number(&j, "mean_thickness_nm", th->mean / 10);
        cli_json_number(&j, "std_thickness_nm", th->std / 10);
        cli_json_integer(&j, "thickness_cells", th->cells);
    }
    tn_status st = cli_report_cl_network(sys, &j, "analyze");
    cli_json_end(&j);
    return st;
}

int cmd_analyze(int argc, char **argv)
{
    analyze_args a = {.axis = 2, .gap = -1, .gap_threshold = -1, .parallel = 20.0 * TN_PI / 180.0, .map_cell = 500.0};
    cli_sample_options so;
    cli_sample_options_default(&so);
    const cli_group groups[] = {{analyze_table, &a}, {cli_sample_group, &so}, {0}};
    cli_parsed p;
    int rc = cli_parse("analyze", analyze_usage, groups, argc, argv, &p);
    if (rc) return rc;
    const char *sample;
    if (cli_one_positional("analyze", &p, "SAMPLE", &sample)) return 2;
    tn_system sys;
    if (cli_load_system(sample, &so, &sys) != TN_OK) return cli_fail("analyze");
    tn_status st = TN_OK;
    double gap = a.gap;
    if (gap <= 0 && sys.n_types > 0) st = cli_equilibrium_gap(sys.types[0].radius, &gap);
    tn_structure_options o;
    tn_structure_default_options(&o, gap);
    o.axis[0] = o.axis[1] = o.axis[2] = 0;
    o.axis[a.axis] = 1;
    if (a.gap_threshold > 0) o.gap_threshold = a.gap_threshold;
    o.parallel_deg = a.parallel * 180.0 / TN_PI;
    tn_structure s;
    memset(&s, 0, sizeof s);
    double *count = NULL;
    int max_nb = 1, mode = 1;
    tn_film_thickness th = {0};
    if (st == TN_OK) st = tn_structure_analyze(&sys, &o, &s);
    if (st == TN_OK) st = tn_structure_bundle_histogram(&s, &count, &max_nb, &mode);
    if (st == TN_OK && a.prefix) st = write_outputs(a.prefix, &sys, &s, count, max_nb);
    if (st == TN_OK) st = thickness_map(&sys, a.map_cell, a.prefix, &th);
    if (st == TN_OK) st = report(&a, &sys, &s, max_nb, mode, &th);
    free(count);
    tn_structure_free(&s);
    tn_system_destroy(&sys);
    return st == TN_OK ? 0 : cli_fail("analyze");
}
