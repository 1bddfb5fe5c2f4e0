/* tubenet fit-scaling RESULTS.csv: the scaling laws of the modulus and strength, Eqs. 4.1-4.4 (Section 4.3). */
#include "analysis/scaling.h"
#include "cli.h"
#include "options.h"
#include "core/error.h"
#include "io/plot.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *fit_scaling_usage =
    "usage: tubenet fit-scaling RESULTS.csv [--out PREFIX] [--json]\n\n"
    "Least-squares fits of the scaling laws of Section 4.3 to a set of tension results, with N = L_T n_CL\n"
    "the mean number of CLs per tube:\n"
    "  Eq. 4.1  E     = A (N - N*)^alpha                 Eq. 4.2  S_max = B N^beta\n"
    "  Eq. 4.3  E     = C + A (N / n_CL^gamma)^alpha     Eq. 4.4  S_max = D + B (N / n_CL^delta)^beta\n"
    "(E in GPa, S_max in MPa, L_T in nm, n_CL in 1/nm), and their RMS deviations (Table 4.1). Eqs. 4.3/4.4\n"
    "need at least two CL densities; gamma and delta are scanned over -1..1.5 with the other parameters\n"
    "fitted, then all are refined together.\n\n"
    "  RESULTS.csv   a header naming the columns L_T_nm, n_CL_per_nm, E_GPa, S_max_MPa (any order; other\n"
    "                columns ignored: examples/chapter4/acceptance_small.sh writes such a file); rows with\n"
    "                n_CL = 0 (pristine) are skipped\n\n";

typedef struct {
    const char *prefix;
    int json;
} scaling_args;

static const cli_option scaling_table[] = {
    {.name = "out", .kind = CLI_TEXT, .offset = offsetof(scaling_args, prefix), .arg = "PREFIX",
     .help = "PREFIX_points.csv (data, N, the scaling variables and every law's value), PREFIX_curves.csv,\n"
             "PNG plots PREFIX_E_N.png, PREFIX_S_N.png (Figure 4.10), PREFIX_E_xi.png, PREFIX_S_xi.png\n"
             "(Figure 4.13)"},
    {.name = "json", .kind = CLI_FLAG, .offset = offsetof(scaling_args, json),
     .help = "eq41_A_GPa, eq41_N_star, eq41_alpha, eq41_rms_GPa, eq42_B_MPa, eq42_beta, eq42_rms_MPa,\n"
             "eq43_C_GPa, eq43_A, eq43_gamma, eq43_alpha, eq43_rms_GPa, eq44_D_MPa, eq44_B, eq44_delta,\n"
             "eq44_beta, eq44_rms_MPa, eqNN_determined (0 when a fit has no more results than\n"
             "parameters or leaves the law's domain: power outside (0, 5), N* < 0, prefactor <= 0,\n"
             "gamma/delta at the scan bound; the text output and a warning say why), points, skipped"},
    {0}};

/* The option tables of the command (recipe keys are checked against them). */
const cli_option *const cmd_fit_scaling_options[] = {scaling_table, NULL};

static const char *law_names[TN_LAW_COUNT] = {"4.1", "4.2", "4.3", "4.4"};

static tn_status write_outputs(const char *prefix, const tn_scaling_point *p, int n, const tn_scaling_result *r)
{
    char pts[1024], crv[1024], png[1100];
    snprintf(pts, sizeof pts, "%s_points.csv", prefix);
    snprintf(crv, sizeof crv, "%s_curves.csv", prefix);
    tn_atomic_file out;
    FILE *f = cli_output_open(&out, pts);
    if (!f) return TN_ERR_IO;
    const double gamma = r[TN_LAW_43].fitted ? r[TN_LAW_43].p[2] : 0, delta = r[TN_LAW_44].fitted ? r[TN_LAW_44].p[2] : 0;
    fprintf(f, "N,xi_E,xi_S,E_GPa,S_max_MPa,L_T_nm,n_CL_per_nm,E_eq41,S_eq42,E_eq43,S_eq44\n");
    double nmin = INFINITY, nmax = 0, xe[2] = {INFINITY, 0}, xs[2] = {INFINITY, 0};
    for (int i = 0; i < n; i++) {
        double N = p[i].length * p[i].density, xi_e = N / pow(p[i].density, gamma), xi_s = N / pow(p[i].density, delta);
        double v[TN_LAW_COUNT];
        for (int l = 0; l < TN_LAW_COUNT; l++) v[l] = r[l].fitted ? tn_scaling_eval((tn_scaling_law)l, r[l].p, p[i].length, p[i].density) : NAN;
        fprintf(f, "%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g\n", N, xi_e, xi_s, p[i].modulus, p[i].strength,
                p[i].length, p[i].density, v[0], v[1], v[2], v[3]);
        nmin = fmin(nmin, N), nmax = fmax(nmax, N);
        xe[0] = fmin(xe[0], xi_e), xe[1] = fmax(xe[1], xi_e), xs[0] = fmin(xs[0], xi_s), xs[1] = fmax(xs[1], xi_s);
    }
    TN_TRY(tn_atomic_commit(&out));
    /* the laws as curves of their own variable (4.3/4.4 at n_CL = 1/nm: xi = N there) */
    if (!(f = cli_output_open(&out, crv))) return TN_ERR_IO;
    fprintf(f, "N,E_eq41,S_eq42,xi_E,E_eq43,xi_S,S_eq44\n");
    for (int k = 0; k <= 200; k++) {
        double t = k / 200.0, N = nmin + t * (nmax - nmin), a = xe[0] + t * (xe[1] - xe[0]), b = xs[0] + t * (xs[1] - xs[0]);
        fprintf(f, "%.8g,%.8g,%.8g,%.8g,%.8g,%.8g,%.8g\n", N,
                r[0].fitted ? tn_scaling_eval(TN_LAW_41, r[0].p, N, 1.0) : NAN,
                r[1].fitted ? tn_scaling_eval(TN_LAW_42, r[1].p, N, 1.0) : NAN, a,
                r[2].fitted ? r[2].p[0] + r[2].p[1] * pow(a, r[2].p[3]) : NAN, b,
                r[3].fitted ? r[3].p[0] + r[3].p[1] * pow(b, r[3].p[3]) : NAN);
    }
    TN_TRY(tn_atomic_commit(&out));
    struct {
        const char *suffix, *title, *xlabel, *ylabel;
        int xp, yp, xc, yc, law;
    } plots[4] = {{"_E_N.png", "Modulus vs CLs per tube (Eq. 4.1)", "N = L_T n_CL", "E (GPa)", 1, 4, 1, 2, 0},
                  {"_S_N.png", "Strength vs CLs per tube (Eq. 4.2)", "N = L_T n_CL", "S_max (MPa)", 1, 5, 1, 3, 1},
                  {"_E_xi.png", "Modulus vs N / n_CL^gamma (Eq. 4.3)", "N / n_CL^gamma", "E (GPa)", 2, 4, 4, 5, 2},
                  {"_S_xi.png", "Strength vs N / n_CL^delta (Eq. 4.4)", "N / n_CL^delta", "S_max (MPa)", 3, 5, 6, 7, 3}};
    for (int k = 0; k < 4; k++) {
        if (!r[plots[k].law].fitted) continue;
        snprintf(png, sizeof png, "%s%s", prefix, plots[k].suffix);
        tn_plot_series s[2] = {{plots[k].xp, plots[k].yp, "simulations", 0, 1, NULL},
                               {plots[k].xc, plots[k].yc, "fit", 0, 0, crv}};
        if (tn_plot_csv_png(png, pts, plots[k].title, plots[k].xlabel, plots[k].ylabel, NULL, s, 2) != TN_OK) {
            fprintf(stderr, "tubenet fit-scaling: warning: no plot: %s\n", tn_last_error());
            break;
        }
    }
    return TN_OK;
}

int cmd_fit_scaling(int argc, char **argv)
{
    scaling_args sa = {0};
    const cli_group groups[] = {{scaling_table, &sa}, {0}};
    cli_parsed parsed;
    int rc = cli_parse("fit-scaling", fit_scaling_usage, groups, argc, argv, &parsed);
    if (rc) return rc;
    if (parsed.n_positional > 1) return cli_usage_error("fit-scaling", "more than one RESULTS file given");
    const char *input = parsed.n_positional ? parsed.positional[0] : NULL, *prefix = sa.prefix;
    const int json = sa.json;
    if (!input) return cli_usage_error("fit-scaling", "missing RESULTS.csv");
    tn_scaling_point *p;
    int n, skipped;
    if (tn_scaling_read_csv(input, &p, &n, &skipped) != TN_OK) return cli_fail("fit-scaling");
    tn_scaling_result r[TN_LAW_COUNT];
    tn_status st = n >= 3 ? TN_OK : tn_error(TN_ERR_INPUT, "%s: %d cross-linked results, the fits need at least 3", input, n);
    if (st == TN_OK) st = tn_scaling_fit(p, n, r);
    if (st == TN_OK && prefix) st = write_outputs(prefix, p, n, r);
    if (st == TN_OK && json) {
        static const char *keys[TN_LAW_COUNT][5] = {{"eq41_A_GPa", "eq41_N_star", "eq41_alpha", NULL, "eq41_rms_GPa"},
                                                    {"eq42_B_MPa", "eq42_beta", NULL, NULL, "eq42_rms_MPa"},
                                                    {"eq43_C_GPa", "eq43_A", "eq43_gamma", "eq43_alpha", "eq43_rms_GPa"},
                                                    {"eq44_D_MPa", "eq44_B", "eq44_delta", "eq44_beta", "eq44_rms_MPa"}};
        cli_json j;
        cli_json_begin(&j);
        for (int l = 0; l < TN_LAW_COUNT; l++) {
            if (!r[l].fitted) continue;
            for (int k = 0; k < 4; k++)
                if (keys[l][k]) cli_json_number(&j, keys[l][k], r[l].p[k]);
            cli_json_number(&j, keys[l][4], r[l].rms);
            char key[32];
            snprintf(key, sizeof key, "%.4s_determined", keys[l][0]);
            cli_json_integer(&j, key, r[l].determined);
        }
        cli_json_integer(&j, "points", n);
        cli_json_integer(&j, "skipped", skipped);
        cli_json_end(&j);
    } else if (st == TN_OK) {
        printf("%d results (%d pristine rows skipped) from %s\n", n, skipped, input);
        static const char *forms[TN_LAW_COUNT] = {"E = A (N - N*)^alpha: A = %.4g GPa, N* = %.4g, alpha = %.4g",
                                                  "S_max = B N^beta: B = %.4g MPa, beta = %.4g",
                                                  "E = C + A (N/n^gamma)^alpha: C = %.4g GPa, A = %.4g, gamma = %.4g, alpha = %.4g",
                                                  "S_max = D + B (N/n^delta)^beta: D = %.4g MPa, B = %.4g, delta = %.4g, beta = %.4g"};
        for (int l = 0; l < TN_LAW_COUNT; l++) {
            printf("Eq. %s  ", law_names[l]);
            if (!r[l].fitted) {
                printf("not fitted (%s)\n", l >= 2 ? "needs 5 results at two or more CL densities" : "too few results");
                continue;
            }
            printf(forms[l], r[l].p[0], r[l].p[1], r[l].p[2], r[l].p[3]);
            printf("   RMS %.4g %s\n", r[l].rms, l == 0 || l == 2 ? "GPa" : "MPa");
            if (!r[l].determined) printf("         NOT DETERMINED by these results: %s\n", r[l].why);
        }
        printf("RMS deviations (Table 4.1: 0.46, 0.2 GPa; 5.2, 3.2 MPa): E %.4g (4.1) %.4g (4.3) GPa, S_max %.4g (4.2) %.4g (4.4) MPa\n",
               r[0].fitted ? r[0].rms : NAN, r[2].fitted ? r[2].rms : NAN, r[1].fitted ? r[1].rms : NAN,
               r[3].fitted ? r[3].rms : NAN);
        if (prefix) printf("wrote %s_points.csv, %s_curves.csv and PNG plots\n", prefix, prefix);
    }
    for (int l = 0; st == TN_OK && l < TN_LAW_COUNT; l++)
        if (r[l].fitted && !r[l].determined)
            fprintf(stderr, "tubenet fit-scaling: warning: Eq. %s is not determined by these results (%s): more results "
                    "over a wider range of N are needed\n", law_names[l], r[l].why);
    free(p);
    return st == TN_OK ? 0 : cli_fail("fit-scaling");
}
