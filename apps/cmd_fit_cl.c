/* tubenet fit-cl: CL parameters from atomistic pullout targets through the bundle model (Section 2.2.3). */
#include "bundle/fit.h"
#include "core/constants.h"
#include "cli.h"
#include "options.h"
#include "core/error.h"
#include "core/util.h"
#include "io/plot.h"
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *fit_usage =
    "usage: tubenet fit-cl --E-p G --S-p-max G --dz-max L --gbm cc|ss --a K --n0 N --n1 N [options]\n\n"
    "Finds eps0, r0 and gamma of the effective CL bond (Eq. 2.34 with the chosen bond model and a fixed)\n"
    "so that the bundle model (tubenet bundle-pullout) reproduces the pullout stiffness E_p (secant over\n"
    "the first 0.1 A), maximum stress S_p,max and its displacement dz_max of an atomistic pullout test.\n"
    "Levenberg-Marquardt on the relative residuals from several starts (run in parallel; the result does\n"
    "not depend on the thread count); says plainly when no start reproduces the targets.\n\n";

typedef struct {
    tn_pullout_targets t;
    double a, n0, n1d, length, r0, eps0, gamma, tolerance, velocity, dZ;
    long starts;
    int n1, n2, json, no_plot, gbm, vdw; /* gbm: 0 ss, 1 cc; vdw: 0 default, 1 paper, 2 tpm */
    const char *sweep, *csv, *plot;
} fit_args;

#define FA(member) offsetof(fit_args, member)
static const cli_option fit_table[] = {
    {.name = "E-p", .kind = CLI_QUANTITY, .dim = TN_DIM_PRESSURE, .range = CLI_POSITIVE, .offset = FA(t.E_p), .arg = "G",
     .help = "target pullout stiffness, e.g. 11GPa (Table 2.1)"},
    {.name = "S-p-max", .kind = CLI_QUANTITY, .dim = TN_DIM_PRESSURE, .range = CLI_POSITIVE, .offset = FA(t.S_max),
     .arg = "G", .help = "target maximum pullout stress, e.g. 6.4GPa"},
    {.name = "dz-max", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = FA(t.dz_max),
     .arg = "L", .help = "target displacement of the maximum, e.g. 3.45A"},
    {.name = "gbm", .kind = CLI_CHOICE, .choices = "ss|cc", .offset = FA(gbm), .arg = "ss|cc", .help = "bond model (default ss)"},
    {.name = "a", .kind = CLI_QUANTITY, .dim = TN_DIM_INV_LENGTH, .range = CLI_POSITIVE, .offset = FA(a), .arg = "K",
     .help = "Morse parameter a held fixed (1/A)"},
    {.name = "n0", .kind = CLI_QUANTITY, .dim = TN_DIM_INV_LENGTH, .range = CLI_POSITIVE, .offset = FA(n0), .arg = "N",
     .help = "CL density centre-surround of the atomistic bundle (default 0.49/A)"},
    {.name = "n1", .kind = CLI_QUANTITY, .dim = TN_DIM_INV_LENGTH, .range = CLI_NONNEGATIVE, .offset = FA(n1d), .arg = "N",
     .help = "CL density between the surrounding tubes (default 0.8/A)"},
    {.name = "length", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = FA(length), .arg = "L",
     .help = "bundle length (default 59.6A)"},
    {.name = "chirality", .kind = CLI_CHIRALITY, .offset = FA(n1), .offset2 = FA(n2), .arg = "N,M", .help = "(default 26,0)"},
    {.name = "r0", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = FA(r0), .arg = "L",
     .help = "the first start (default: the PH_2 or PL_2 preset by density)"},
    {.name = "eps0", .kind = CLI_QUANTITY, .dim = TN_DIM_ENERGY, .range = CLI_POSITIVE, .offset = FA(eps0), .arg = "E",
     .help = "the first start"},
    {.name = "gamma", .kind = CLI_QUANTITY, .dim = TN_DIM_NONE, .range = CLI_POSITIVE, .offset = FA(gamma), .arg = "G",
     .help = "the first start"},
    {.name = "starts", .kind = CLI_INTEGER, .min = 1, .offset = FA(starts), .arg = "N", .help = "number of starts (default 6)"},
    {.name = "tolerance", .kind = CLI_QUANTITY, .dim = TN_DIM_NONE, .range = CLI_POSITIVE, .offset = FA(tolerance),
     .arg = "X", .help = "relative (default 1e-3)"},
    {.name = "sweep-a", .kind = CLI_TEXT, .offset = FA(sweep), .arg = "A1:A2:N",
     .help = "fit at N values of a from A1 to A2 (Figure 2.8): CSV a, eps0, r0, gamma and\n"
             "residuals, and a PNG (each fit starts from the previous one)"},
    {.name = "csv", .kind = CLI_TEXT, .offset = FA(csv), .arg = "FILE", .help = "sweep table (default fit_cl_sweep.csv)"},
    {.name = "plot", .kind = CLI_TEXT, .offset = FA(plot), .arg = "FILE", .help = "its PNG (default: the CSV name with .png)"},
    {.name = "no-plot", .kind = CLI_FLAG, .offset = FA(no_plot), .help = "no PNG"},
    {.name = "velocity", .kind = CLI_QUANTITY, .dim = TN_DIM_VELOCITY, .range = CLI_POSITIVE, .offset = FA(velocity),
     .arg = "V", .help = "bundle-model pull velocity (as bundle-pullout)"},
    {.name = "dZ", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = FA(dZ), .arg = "L",
     .help = "bundle-model grid spacing"},
    {.name = "vdw", .kind = CLI_CHOICE, .choices = "default|paper|tpm", .offset = FA(vdw), .arg = "paper|tpm",
     .help = "bundle-model vdW density (default: paper for (26,0), tpm otherwise)"},
    {.name = "json", .kind = CLI_FLAG, .offset = FA(json),
     .help = "r0_A, eps0_eV, a_per_A, gamma, residuals, converged, evaluations, wall_s"},
    {0}};
#undef FA

/* The option tables of the command (recipe keys are checked against them). */
const cli_option *const cmd_fit_cl_options[] = {fit_table, NULL};

static int parse_sweep(const char *text, double *a1, double *a2, int *n)
{
    char tail;
    return sscanf(text, "%lf:%lf:%d%c", a1, a2, n, &tail) == 3 && *a1 > 0 && *a2 > 0 && *n >= 2;
}

static int parse(int argc, char **argv, fit_args *f)
{
    *f = (fit_args){.t = {-1, -1, -1}, .a = -1, .n0 = 0.49, .n1d = 0.8, .length = 59.6, .r0 = -1, .eps0 = -1, .gamma = -1,
                    .tolerance = 1e-3, .velocity = 0.01, .dZ = 1.0, .starts = 6, .n1 = 26, .n2 = 0,
                    .csv = "fit_cl_sweep.csv"};
    const cli_group groups[] = {{fit_table, f}, {0}};
    cli_parsed p;
    int rc = cli_parse("fit-cl", fit_usage, groups, argc, argv, &p);
    if (rc) return rc;
    if (p.n_positional) return cli_usage_error("fit-cl", "unexpected argument '%s'", p.positional[0]);
    tn_pullout_targets *t = &f->t;
    t->E_p *= TN_EVA3_GPA, t->S_max *= TN_EVA3_GPA; /* pressures were parsed into eV/A^3 */
    if (!(t->E_p > 0 && t->S_max > 0 && t->dz_max > 0))
        return cli_usage_error("fit-cl", "need the targets --E-p, --S-p-max and --dz-max (positive)");
    if (t->E_p > 1000 || t->S_max > 1000 || t->dz_max > 100) /* pullout targets are GPa and A (Table 2.1: 7-11 GPa, 1-3.5 A) */
        return cli_usage_error("fit-cl", "targets E_p %g GPa, S_p,max %g GPa, dz_max %g A are beyond 1000 GPa / 100 A: a bare "
                                         "number is in eV/A^3 (160 GPa) or A; give units, e.g. --E-p 11GPa --S-p-max 6.4GPa",
                               t->E_p, t->S_max, t->dz_max);
    double a1, a2;
    int na;
    if (f->sweep && !parse_sweep(f->sweep, &a1, &a2, &na))
        return cli_usage_error("fit-cl", "--sweep-a '%s' must be A1:A2:N with A1, A2 > 0 and N >= 2", f->sweep);
    if (!f->sweep && !(f->a > 0)) return cli_usage_error("fit-cl", "need --a (held fixed) or --sweep-a");
    return 0;
}

/* The fit's options: the bundle model of the atomistic test, the first start from the preset of the same
 * density class and bond model (or the given parameters). */
static tn_status fit_options(const fit_args *f, tn_fit_options *o)
{
    tn_fit_default_options(o);
    o->n_starts = (int)f->starts;
    o->tolerance = f->tolerance;
    static const char *const vdw_modes[] = {NULL, "paper", "tpm"};
    TN_TRY(tn_bundle_model_default(f->n1, f->n2, &o->model));
    TN_TRY(tn_sim_bundle_vdw(f->n1, f->n2, vdw_modes[f->vdw], cli_cache_dir(), &o->model.vdw));
    o->model.length = f->length, o->model.n0 = f->n0, o->model.n1 = f->n1d, o->model.velocity = f->velocity;
    o->model.dZ = f->dZ;
    const int low = f->n0 < 0.25;
    TN_TRY(tn_cl_preset(f->gbm ? (low ? "PL_1" : "PH_1") : (low ? "PL_2" : "PH_2"), &o->model.cl));
    if (f->r0 > 0) o->model.cl.r0 = f->r0;
    if (f->eps0 > 0) o->model.cl.eps0 = f->eps0;
    if (f->gamma > 0) o->model.cl.gamma = f->gamma;
    return TN_OK;
}

static int fit_one(const fit_args *f, tn_fit_options *o, double t0)
{
    o->model.cl.a = f->a;
    tn_fit_result r;
    if (tn_fit_cl(o, &f->t, &r) != TN_OK) return cli_fail("fit-cl");
    double wall = tn_wall_time() - t0;
    if (f->json) {
        cli_json j;
        cli_json_begin(&j);
        cli_json_number(&j, "r0_A", r.cl.r0);
        cli_json_number(&j, "eps0_eV", r.cl.eps0);
        cli_json_number(&j, "a_per_A", r.cl.a);
        cli_json_number(&j, "gamma", r.cl.gamma);
        char res[160];
        snprintf(res, sizeof res, "[%.6g, %.6g, %.6g]", r.residual[0], r.residual[1], r.residual[2]);
        cli_json_raw(&j, "residuals", res);
        cli_json_number(&j, "E_p_GPa", r.achieved[0]);
        cli_json_number(&j, "S_p_max_GPa", r.achieved[1]);
        cli_json_number(&j, "dz_max_A", r.achieved[2]);
        cli_json_integer(&j, "converged", r.converged);
        cli_json_integer(&j, "evaluations", r.evaluations);
        cli_json_number(&j, "wall_s", wall);
        cli_json_end(&j);
    } else {
        printf("%s: %s GBM, a = %.4g 1/A: r0 = %.4g A, eps0 = %.4g eV, gamma = %.4g\n",
               r.converged ? "fit" : "NO FIT within the tolerance; best found", f->gbm ? "cc" : "ss", r.cl.a, r.cl.r0,
               r.cl.eps0, r.cl.gamma);
        printf("bundle model: E_p = %.4g GPa, S_p,max = %.4g GPa, dz_max = %.4g A (relative residuals %.2e %.2e %.2e); "
               "%ld solves, %.1f s\n",
               r.achieved[0], r.achieved[1], r.achieved[2], r.residual[0], r.residual[1], r.residual[2], r.evaluations, wall);
    }
    if (!r.converged) {
        fprintf(stderr, "tubenet fit-cl: no parameters reproduce the targets to %g (best residuals %.3g %.3g %.3g)\n",
                f->tolerance, r.residual[0], r.residual[1], r.residual[2]);
        return 3;
    }
    return 0;
}

/* Rows appear as the sweep runs; a failed write stops it. */
static int sweep(const fit_args *f, tn_fit_options *o, double t0)
{
    double a1, a2;
    int na;
    parse_sweep(f->sweep, &a1, &a2, &na);
    FILE *out = fopen(f->csv, "w");
    if (!out) return tn_error(TN_ERR_IO, "%s: cannot open for writing", f->csv), cli_fail("fit-cl");
    fprintf(out, "a_per_A,eps0_eV,r0_A,gamma,res_E_p,res_S_p_max,res_dz_max,converged\n");
    int failures = 0;
    for (int k = 0; k < na; k++) {
        o->model.cl.a = a1 + (a2 - a1) * k / (na - 1);
        tn_fit_result r;
        tn_status st = tn_fit_cl(o, &f->t, &r);
        if (st == TN_OK) {
            fprintf(out, "%.6g,%.8g,%.8g,%.8g,%.3e,%.3e,%.3e,%d\n", o->model.cl.a, r.cl.eps0, r.cl.r0, r.cl.gamma,
                    r.residual[0], r.residual[1], r.residual[2], r.converged);
            if (fflush(out) != 0 || ferror(out)) st = tn_error(TN_ERR_IO, "%s: write failed: %s", f->csv, strerror(errno));
        }
        if (st != TN_OK) {
            fclose(out);
            return cli_fail("fit-cl");
        }
        if (!f->json)
            printf("a = %.4g 1/A: eps0 = %.4g eV, r0 = %.4g A, gamma = %.4g %s\n", o->model.cl.a, r.cl.eps0, r.cl.r0,
                   r.cl.gamma, r.converged ? "" : "(no fit within the tolerance)");
        failures += !r.converged;
        if (r.converged) o->model.cl = r.cl; /* continuation: the next a starts here */
    }
    if (fclose(out) != 0) return tn_error(TN_ERR_IO, "%s: write failed: %s", f->csv, strerror(errno)), cli_fail("fit-cl");
    char png[1024] = "";
    if (!f->no_plot) {
        cli_png_path(f->plot, f->csv, png, sizeof png);
        tn_plot_series s[3] = {{1, 3, "r0 (A)", 0, 0, NULL}, {1, 4, "gamma", 0, 0, NULL}, {1, 2, "eps0 (eV)", 1, 0, NULL}};
        char title[200];
        snprintf(title, sizeof title, "Best-fit CL parameters vs a, %s GBM, n0 = %.3g/A, n1 = %.3g/A", f->gbm ? "cc" : "ss",
                 f->n0, f->n1d);
        if (tn_plot_csv_png(png, f->csv, title, "a (1/A)", "r0 (A), gamma", "eps0 (eV)", s, 3) != TN_OK) {
            fprintf(stderr, "tubenet fit-cl: warning: no plot: %s\n", tn_last_error());
            png[0] = 0;
        }
    }
    if (f->json) {
        cli_json j;
        cli_json_begin(&j);
        cli_json_integer(&j, "fits", na);
        cli_json_integer(&j, "failed", failures);
        cli_json_string(&j, "csv", f->csv);
        if (png[0]) cli_json_string(&j, "png", png);
        cli_json_number(&j, "wall_s", tn_wall_time() - t0);
        cli_json_end(&j);
    }
    return failures ? 3 : 0;
}

int cmd_fit_cl(int argc, char **argv)
{
    fit_args f;
    int rc = parse(argc, argv, &f);
    if (rc) return rc;
    tn_fit_options o;
    if (fit_options(&f, &o) != TN_OK) return cli_fail("fit-cl");
    const double t0 = tn_wall_time();
    return f.sweep ? sweep(&f, &o, t0) : fit_one(&f, &o, t0);
}
