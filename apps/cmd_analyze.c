/* tubenet analyze SAMPLE: structural characterization (Chapter 3): bundle size, HOF, tilt, tortuosity,
 * density, strain; PDFs as CSV and PNG, a dump with N_B and strain per node, top and side views. */
#include "analysis/structure.h"
#include "core/constants.h"
#include "analysis/surface.h"
#include "cli.h"
#include "core/error.h"
#include "io/lammps.h"
#include "io/plot.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *analyze_help =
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
    "        lowest z - R_T of the cell's nodes (cells with fewer than 3 nodes left out); mean and spread\n\n"
    "  --axis x|y|z          orientation axis (default z)\n"
    "  --gap L               equilibrium gap dh0 (default: the tubular potential's)\n"
    "  --gap-threshold L     bundle neighbours (default dh0 + 1A)\n"
    "  --parallel-angle A    bundle neighbours (default 20deg)\n"
    "  --map-cell L          films: cell size of the thickness map (default 50nm)\n"
    "  --out PREFIX          write PREFIX_bundle_pdf.csv, PREFIX_tilt_pdf.csv, PREFIX_strain_pdf.csv,\n"
    "                        PREFIX_tortuosity.csv, PNG plots of them, PREFIX_top.png and PREFIX_side.png\n"
    "                        (segments coloured by N_B), PREFIX.dump (columns N_B, strain, for OVITO) and,\n"
    "                        for films, PREFIX_thickness.csv and .png (the thickness map)\n"
    "  --json                mean_bundle_size, mean_bundle_diameter_nm, most_probable_bundle_diameter_nm,\n"
    "                        max_bundle_diameter_nm, hof, mean_tilt_deg, mean_tortuosity, std_tortuosity,\n"
    "                        density_g_cm3, segments, tubes; films: mean_thickness_nm, std_thickness_nm,\n"
    "                        thickness_cells; cross-linked samples: cl_tube_pairs, cl_partners_per_tube,\n"
    "                        cl_max_per_pair, cl_linked_fraction, cl_largest_cluster_fraction,\n"
    "                        cl_spanning_fraction_x/y/z (see crosslink)\n";

typedef struct {
    int have;
    double mean, std;
    int cells;
} thickness_stats;

/* Film thickness map (z not periodic): over the box along periodic axes, the node extent otherwise. */
static tn_status thickness_map(const tn_system *sys, double cell, const char *prefix, thickness_stats *t)
{
    memset(t, 0, sizeof *t);
    if (sys->box.periodic[2] || sys->n_nodes == 0 || !(cell > 0)) return TN_OK;
    double lo[2], hi[2];
    for (int a = 0; a < 2; a++) {
        if (sys->box.periodic[a]) {
            lo[a] = sys->box.lo[a], hi[a] = sys->box.hi[a];
            continue;
        }
        lo[a] = INFINITY, hi[a] = -INFINITY;
        for (int i = 0; i < sys->n_nodes; i++) lo[a] = fmin(lo[a], sys->pos[i][a]), hi[a] = fmax(hi[a], sys->pos[i][a] + 1e-9);
    }
    tn_surface_map m;
    TN_TRY(tn_surface_map_assign(sys, 2, lo, hi, cell, &m));
    const int cells = m.n[0] * m.n[1];
    double s = 0, s2 = 0;
    for (int c = 0; c < cells; c++) {
        double h = tn_surface_thickness(&m, c, 3);
        if (!isfinite(h)) continue;
        s += h, s2 += h * h, t->cells++;
    }
    t->have = t->cells > 0;
    if (t->have) t->mean = s / t->cells, t->std = sqrt(fmax(0.0, s2 / t->cells - t->mean * t->mean));
    tn_status st = TN_OK;
    if (prefix) {
        char path[1024], png[1024];
        snprintf(path, sizeof path, "%s_thickness.csv", prefix);
        tn_atomic_file out;
        FILE *f = cli_output_open(&out, path);
        if (!f) st = TN_ERR_IO;
        if (f) {
            fprintf(f, "x_nm,y_nm,thickness_nm,top_nm,bottom_nm,nodes\n");
            for (int iy = 0; iy < m.n[1]; iy++)
                for (int ix = 0; ix < m.n[0]; ix++) {
                    int c = ix + m.n[0] * iy;
                    double h = tn_surface_thickness(&m, c, 3);
                    fprintf(f, "%.6g,%.6g,%.6g,%.6g,%.6g,%d\n", (m.lo[0] + (ix + 0.5) * m.cell[0]) / 10,
                            (m.lo[1] + (iy + 0.5) * m.cell[1]) / 10, h / 10, isfinite(h) ? m.top[c] / 10 : NAN,
                            isfinite(h) ? m.bottom[c] / 10 : NAN, m.count[c]);
                }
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

int cmd_analyze(int argc, char **argv)
{
    static const char *const flags[] = {"json", "help", "file-masses", NULL};
    static const char *const valued[] = {"axis", "gap", "gap-threshold", "parallel-angle", "out", "map-cell", CLI_SAMPLE_VALUED, NULL};
    cli_sample_options so;
    cli_sample_options_default(&so);
    const char *sample = NULL, *prefix = NULL;
    double gap = -1, gap_threshold = -1, parallel = 20.0 * TN_PI / 180.0, map_cell = 500.0;
    int axis = 2, json = 0;
    cli_args args;
    cli_args_init(&args, argc, argv, flags, valued);
    const char *name, *value;
    int got;
    while ((got = cli_args_next(&args, &name, &value)) > 0) {
        tn_status st = TN_OK;
        if (!name) {
            if (sample) return cli_usage_error("analyze", "more than one SAMPLE given ('%s')", value);
            sample = value;
        } else if (strcmp(name, "help") == 0) {
            printf("%s\n%s", analyze_help, cli_sample_options_help);
            return 0;
        } else if (strcmp(name, "json") == 0) json = 1;
        else if (strcmp(name, "axis") == 0) {
            if (strlen(value) != 1 || !strchr("xyz", value[0]))
                return cli_usage_error("analyze", "--axis '%s' must be x, y or z", value);
            axis = value[0] - 'x';
        } else if (strcmp(name, "gap") == 0) {
            st = cli_quantity(name, value, TN_DIM_LENGTH, &gap);
            if (st == TN_OK && !(gap > 0)) st = tn_error(TN_ERR_INPUT, "--gap: %s must be positive", value);
        }
        else if (strcmp(name, "gap-threshold") == 0) {
            st = cli_quantity(name, value, TN_DIM_LENGTH, &gap_threshold);
            if (st == TN_OK && !(gap_threshold > 0)) st = tn_error(TN_ERR_INPUT, "--gap-threshold: %s must be positive", value);
        }
        else if (strcmp(name, "parallel-angle") == 0) st = cli_quantity(name, value, TN_DIM_ANGLE, &parallel);
        else if (strcmp(name, "out") == 0) prefix = value;
        else if (strcmp(name, "map-cell") == 0) {
            st = cli_quantity(name, value, TN_DIM_LENGTH, &map_cell);
            if (st == TN_OK && !(map_cell > 0)) st = tn_error(TN_ERR_INPUT, "--map-cell: %s must be positive", value);
        }
        else if (!cli_sample_option(&so, name, value, &st)) return cli_usage_error("analyze", "unknown option --%s", name);
        if (st != TN_OK) return cli_fail("analyze");
    }
    if (got < 0) return cli_fail("analyze");
    if (!sample) return cli_usage_error("analyze", "missing SAMPLE");
    tn_system sys;
    if (cli_load_system(sample, &so, &sys) != TN_OK) return cli_fail("analyze");
    tn_status st = TN_OK;
    if (gap <= 0 && sys.n_types > 0) {
        st = tn_sim_equilibrium_gap(sys.types[0].radius, cli_cache_dir(), &gap);
    }
    tn_structure_options o;
    tn_structure_default_options(&o, gap);
    o.axis[0] = o.axis[1] = o.axis[2] = 0;
    o.axis[axis] = 1;
    if (gap_threshold > 0) o.gap_threshold = gap_threshold;
    o.parallel_deg = parallel * 180.0 / TN_PI;
    tn_structure s;
    memset(&s, 0, sizeof s);
    if (st == TN_OK) st = tn_structure_analyze(&sys, &o, &s);
    if (st != TN_OK) {
        tn_system_destroy(&sys);
        return cli_fail("analyze");
    }
    int max_nb = 1;
    for (int q = 0; q < s.n_segments; q++) max_nb = s.bundle_size[q] > max_nb ? s.bundle_size[q] : max_nb;
    /* N_B PDF by integer value; its mode gives D_0 */
    double *count = calloc((size_t)max_nb + 1, sizeof *count);
    if (!count) {
        tn_structure_free(&s);
        tn_system_destroy(&sys);
        tn_error(TN_ERR_NOMEM, "histogram");
        return cli_fail("analyze");
    }
    for (int q = 0; q < s.n_segments; q++) count[s.bundle_size[q]]++;
    int mode = 1;
    for (int k = 1; k <= max_nb; k++)
        if (count[k] > count[mode]) mode = k;
    const double d0 = tn_bundle_diameter(&s, mode), dmax = tn_bundle_diameter(&s, max_nb);

    if (prefix) {
        char path[1024], png[1024];
        tn_atomic_file out;
        FILE *f = open_out(&out, prefix, "_bundle_pdf.csv", path, sizeof path);
        if (!f) st = TN_ERR_IO;
        else {
            fprintf(f, "N_B,pdf,D_nm\n");
            for (int k = 1; k <= max_nb; k++)
                fprintf(f, "%d,%.6g,%.5g\n", k, count[k] / (s.n_segments ? s.n_segments : 1), tn_bundle_diameter(&s, k) / 10);
            st = tn_atomic_commit(&out);
            snprintf(png, sizeof png, "%s_bundle_pdf.png", prefix);
            if (st == TN_OK) plot_pdf(path, png, "Local bundle size", "N_B (tubes in the bundle cross-section)");
        }
        if (st == TN_OK) {
            snprintf(path, sizeof path, "%s_tilt_pdf.csv", prefix);
            st = write_pdf(path, "tilt_deg", s.tilt_deg, s.n_segments, 0.0, 90.0, 45);
            snprintf(png, sizeof png, "%s_tilt_pdf.png", prefix);
            if (st == TN_OK) plot_pdf(path, png, "Segment tilt to the axis", "tilt (deg)");
        }
        if (st == TN_OK) {
            double lo = 0, hi = 0;
            for (int q = 0; q < s.n_segments; q++) lo = fmin(lo, s.strain[q]), hi = fmax(hi, s.strain[q]);
            if (hi - lo < 1e-6) lo -= 1e-3, hi += 1e-3;
            snprintf(path, sizeof path, "%s_strain_pdf.csv", prefix);
            st = write_pdf(path, "strain", s.strain, s.n_segments, lo, hi, 50);
            snprintf(png, sizeof png, "%s_strain_pdf.png", prefix);
            if (st == TN_OK) plot_pdf(path, png, "Segment strain", "L / L0 - 1");
        }
        if (st == TN_OK && (f = open_out(&out, prefix, "_tortuosity.csv", path, sizeof path))) {
            fprintf(f, "tube,tortuosity\n");
            for (int t = 0; t < s.n_tubes; t++) fprintf(f, "%d,%.8g\n", t + 1, s.tortuosity[t]);
            st = tn_atomic_commit(&out);
        } else if (st == TN_OK) st = TN_ERR_IO;
        if (st == TN_OK) {
            /* per node: N_B and strain of the segment starting there (the last node: its previous segment) */
            double *nb = calloc((size_t)sys.n_nodes, sizeof *nb), *strain = calloc((size_t)sys.n_nodes, sizeof *strain);
            if (!nb || !strain) st = tn_error(TN_ERR_NOMEM, "dump columns");
            for (int q = 0; st == TN_OK && q < s.n_segments; q++) {
                int i = s.segment_node[q], j = sys.next[i];
                nb[i] = s.bundle_size[q], strain[i] = s.strain[q];
                if (j >= 0 && sys.next[j] < 0) nb[j] = s.bundle_size[q], strain[j] = s.strain[q];
            }
            if (st == TN_OK && (f = open_out(&out, prefix, ".dump", path, sizeof path))) {
                const char *names[2] = {"N_B", "strain"};
                const double *vals[2] = {nb, strain};
                memset(sys.force, 0, (size_t)sys.n_nodes * sizeof *sys.force);
                if (st == TN_OK) st = tn_lammps_dump_frame_ex(f, &sys, 2, names, vals);
                if (st == TN_OK) st = tn_atomic_commit(&out);
                else tn_atomic_abort(&out);
            } else if (st == TN_OK) st = TN_ERR_IO;
            free(nb);
            free(strain);
        }
        if (st == TN_OK && render(&sys, &s, prefix) != TN_OK)
            fprintf(stderr, "tubenet analyze: warning: no rendering: %s\n", tn_last_error());
    }
    thickness_stats th = {0};
    if (st == TN_OK) st = thickness_map(&sys, map_cell, prefix, &th);
    if (st == TN_OK) {
        if (json) {
            cli_json j;
            cli_json_begin(&j);
            cli_json_number(&j, "mean_bundle_size", s.mean_bundle_size);
            cli_json_number(&j, "mean_bundle_diameter_nm", s.mean_bundle_diameter / 10);
            cli_json_number(&j, "most_probable_bundle_diameter_nm", d0 / 10);
            cli_json_number(&j, "max_bundle_diameter_nm", dmax / 10);
            cli_json_integer(&j, "max_bundle_size", max_nb);
            cli_json_number(&j, "hof", s.hof);
            cli_json_number(&j, "mean_tilt_deg", s.mean_tilt_deg);
            cli_json_number(&j, "mean_tortuosity", s.mean_tortuosity);
            cli_json_number(&j, "std_tortuosity", s.std_tortuosity);
            cli_json_number(&j, "density_g_cm3", s.density_g_cm3);
            cli_json_integer(&j, "segments", s.n_segments);
            cli_json_integer(&j, "tubes", s.n_tubes);
            if (th.have) {
                cli_json_number(&j, "mean_thickness_nm", th.mean / 10);
                cli_json_number(&j, "std_thickness_nm", th.std / 10);
                cli_json_integer(&j, "thickness_cells", th.cells);
            }
            st = cli_report_cl_network(&sys, &j, "analyze");
            cli_json_end(&j);
        } else {
            printf("segments %d, tubes %d, material density %.4g g/cm^3\n", s.n_segments, s.n_tubes, s.density_g_cm3);
            printf("bundle size <N_B> %.3f (max %d); <D> %.3f nm, D_0 %.3f nm, D_max %.3f nm\n", s.mean_bundle_size, max_nb,
                   s.mean_bundle_diameter / 10, d0 / 10, dmax / 10);
            printf("HOF about %c %.4f, mean tilt %.2f deg; tortuosity %.4f +- %.4f\n", 'x' + axis, s.hof, s.mean_tilt_deg,
                   s.mean_tortuosity, s.std_tortuosity);
            if (th.have)
                printf("film thickness %.4g +- %.3g nm over %d cells of %.3g nm\n", th.mean / 10, th.std / 10, th.cells, map_cell / 10);
            st = cli_report_cl_network(&sys, NULL, "analyze");
        }
    }
    free(count);
    tn_structure_free(&s);
    tn_system_destroy(&sys);
    return st == TN_OK ? 0 : cli_fail("analyze");
}
