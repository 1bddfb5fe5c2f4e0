/* tubenet fit-cl: CL parameters from atomistic pullout targets through the bundle model (Section 2.2.3). */
#include "bundle/fit.h"
#include "core/constants.h"
#include "cli.h"
#include "core/error.h"
#include "core/util.h"
#include "io/plot.h"
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *fit_help =
    "usage: tubenet fit-cl --E-p G --S-p-max G --dz-max L --gbm cc|ss --a K --n0 N --n1 N [options]\n\n"
    "Finds eps0, r0 and gamma of the effective CL bond (Eq. 2.34 with the chosen bond model and a fixed)\n"
    "so that the bundle model (tubenet bundle-pullout) reproduces the pullout stiffness E_p (secant over\n"
    "the first 0.1 A), maximum stress S_p,max and its displacement dz_max of an atomistic pullout test.\n"
    "Levenberg-Marquardt on the relative residuals from several starts (run in parallel); says plainly\n"
    "when no start reproduces the targets.\n\n"
    "  --E-p G --S-p-max G --dz-max L   targets, e.g. 11GPa 6.4GPa 3.45A (Table 2.1)\n"
    "  --gbm cc|ss       bond model (default ss)\n"
    "  --a K             Morse parameter a held fixed (1/A)\n"
    "  --n0 N --n1 N     CL densities of the atomistic bundle (default 0.49/A, 0.8/A)\n"
    "  --length L        bundle length (default 59.6A)      --chirality N,M (default 26,0)\n"
    "  --r0 L --eps0 E --gamma G   the first start (default: the PH_2 or PL_2 preset by density)\n"
    "  --starts N        number of starts (default 6)       --tolerance X (default 1e-3, relative)\n"
    "  --sweep-a A1:A2:N fit at N values of a from A1 to A2 (Figure 2.8): CSV a, eps0, r0, gamma and\n"
    "                    residuals, and a PNG (each fit starts from the previous one)\n"
    "  --csv FILE        sweep table (default fit_cl_sweep.csv)   --plot FILE / --no-plot\n"
    "  --velocity V --dZ L --vdw paper|tpm   bundle-model settings (as bundle-pullout)\n"
    "  --json            r0_A, eps0_eV, a_per_A, gamma, residuals, converged, evaluations, wall_s\n";


static int parse_sweep(const char *text, double *a1, double *a2, int *n)
{
    char tail;
    return sscanf(text, "%lf:%lf:%d%c", a1, a2, n, &tail) == 3 && *a1 > 0 && *a2 > 0 && *n >= 2;
}

int cmd_fit_cl(int argc, char **argv)
{
    static const char *const flags[] = {"json", "help", "no-plot", NULL};
    static const char *const valued[] = {"E-p", "S-p-max", "dz-max", "gbm", "a", "n0", "n1", "length", "chirality",
                                         "r0", "eps0", "gamma", "starts", "tolerance", "sweep-a", "csv", "plot",
                                         "velocity", "dZ", "vdw", NULL};
    tn_pullout_targets t = {-1, -1, -1};
    double a = -1, n0 = 0.49, n1d = 0.8, length = 59.6, r0 = -1, eps0 = -1, gamma = -1, tolerance = 1e-3;
    double velocity = 0.01, dZ = 1.0;
    long starts = 6;
    int n1 = 26, n2 = 0, json = 0, no_plot = 0;
    const char *gbm = "ss", *sweep = NULL, *csv = "fit_cl_sweep.csv", *plot = NULL, *vdw_mode = NULL;
    cli_args args;
    cli_args_init(&args, argc, argv, flags, valued);
    const char *name, *value;
    int got;
    while ((got = cli_args_next(&args, &name, &value)) > 0) {
        tn_status st = TN_OK;
        if (!name) return cli_usage_error("fit-cl", "unexpected argument '%s'", value);
        if (strcmp(name, "help") == 0) {
            printf("%s", fit_help);
            return 0;
        } else if (strcmp(name, "json") == 0) json = 1;
        else if (strcmp(name, "no-plot") == 0) no_plot = 1;
        else if (strcmp(name, "E-p") == 0) st = cli_quantity(name, value, TN_DIM_PRESSURE, &t.E_p);
        else if (strcmp(name, "S-p-max") == 0) st = cli_quantity(name, value, TN_DIM_PRESSURE, &t.S_max);
        else if (strcmp(name, "dz-max") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &t.dz_max);
        else if (strcmp(name, "gbm") == 0) {
            if (strcmp(value, "cc") != 0 && strcmp(value, "ss") != 0)
                return cli_usage_error("fit-cl", "--gbm '%s' must be cc or ss", value);
            gbm = value;
        } else if (strcmp(name, "a") == 0) st = cli_quantity(name, value, TN_DIM_INV_LENGTH, &a);
        else if (strcmp(name, "n0") == 0) st = cli_quantity(name, value, TN_DIM_INV_LENGTH, &n0);
        else if (strcmp(name, "n1") == 0) st = cli_quantity(name, value, TN_DIM_INV_LENGTH, &n1d);
        else if (strcmp(name, "length") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &length);
        else if (strcmp(name, "chirality") == 0) st = tn_parse_chirality(value, &n1, &n2);
        else if (strcmp(name, "r0") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &r0);
        else if (strcmp(name, "eps0") == 0) st = cli_quantity(name, value, TN_DIM_ENERGY, &eps0);
        else if (strcmp(name, "gamma") == 0) st = cli_quantity(name, value, TN_DIM_NONE, &gamma);
        else if (strcmp(name, "starts") == 0) st = cli_long(name, value, 1, &starts);
        else if (strcmp(name, "tolerance") == 0) st = cli_quantity(name, value, TN_DIM_NONE, &tolerance);
        else if (strcmp(name, "sweep-a") == 0) sweep = value;
        else if (strcmp(name, "csv") == 0) csv = value;
        else if (strcmp(name, "plot") == 0) plot = value;
        else if (strcmp(name, "velocity") == 0) st = cli_quantity(name, value, TN_DIM_VELOCITY, &velocity);
        else if (strcmp(name, "dZ") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &dZ);
        else if (strcmp(name, "vdw") == 0) {
            if (strcmp(value, "paper") != 0 && strcmp(value, "tpm") != 0)
                return cli_usage_error("fit-cl", "--vdw '%s' must be paper or tpm", value);
            vdw_mode = value;
        } else return cli_usage_error("fit-cl", "unknown option --%s", name);
        if (st != TN_OK) return cli_fail("fit-cl");
    }
    if (got < 0) return cli_fail("fit-cl");
    /* pressures were parsed into eV/A^3 */
    const double gpa = TN_EVA3_GPA;
    t.E_p *= gpa, t.S_max *= gpa;
    if (!(t.E_p > 0 && t.S_max > 0 && t.dz_max > 0))
        return cli_usage_error("fit-cl", "need the targets --E-p, --S-p-max and --dz-max (positive)");
    if (t.E_p > 1000 || t.S_max > 1000 || t.dz_max > 100) /* pullout targets are GPa and A (Table 2.1: 7-11 GPa, 1-3.5 A) */
        return cli_usage_error("fit-cl", "targets E_p %g GPa, S_p,max %g GPa, dz_max %g A are beyond 1000 GPa / 100 A: a bare "
                                         "number is in eV/A^3 (160 GPa) or A; give units, e.g. --E-p 11GPa --S-p-max 6.4GPa",
                               t.E_p, t.S_max, t.dz_max);
    double a1 = 0, a2 = 0;
    int na = 0;
    if (sweep && !parse_sweep(sweep, &a1, &a2, &na))
        return cli_usage_error("fit-cl", "--sweep-a '%s' must be A1:A2:N with A1, A2 > 0 and N >= 2", sweep);
    if (!sweep && !(a > 0)) return cli_usage_error("fit-cl", "need --a (held fixed) or --sweep-a");
    if (!(tolerance > 0)) return cli_usage_error("fit-cl", "--tolerance must be positive");

    tn_fit_options o;
    tn_fit_default_options(&o);
    o.n_starts = (int)starts;
    o.tolerance = tolerance;
    if (tn_bundle_model_default(n1, n2, &o.model) != TN_OK || cli_bundle_vdw(n1, n2, vdw_mode, &o.model.vdw) != TN_OK)
        return cli_fail("fit-cl");
    o.model.length = length, o.model.n0 = n0, o.model.n1 = n1d, o.model.velocity = velocity, o.model.dZ = dZ;
    /* first start: the preset of the same density class and bond model */
    const int low = n0 < 0.25;
    const char *preset = strcmp(gbm, "cc") == 0 ? (low ? "PL_1" : "PH_1") : (low ? "PL_2" : "PH_2");
    if (tn_cl_preset(preset, &o.model.cl) != TN_OK) return cli_fail("fit-cl");
    if (r0 > 0) o.model.cl.r0 = r0;
    if (eps0 > 0) o.model.cl.eps0 = eps0;
    if (gamma > 0) o.model.cl.gamma = gamma;

    const double t0 = tn_wall_time();
    if (!sweep) {
        o.model.cl.a = a;
        tn_fit_result r;
        if (tn_fit_cl(&o, &t, &r) != TN_OK) return cli_fail("fit-cl");
        double wall = tn_wall_time() - t0;
        if (json) {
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
                   r.converged ? "fit" : "NO FIT within the tolerance; best found", gbm, r.cl.a, r.cl.r0, r.cl.eps0,
                   r.cl.gamma);
            printf("bundle model: E_p = %.4g GPa, S_p,max = %.4g GPa, dz_max = %.4g A (relative residuals %.2e %.2e %.2e); "
                   "%ld solves, %.1f s\n",
                   r.achieved[0], r.achieved[1], r.achieved[2], r.residual[0], r.residual[1], r.residual[2],
                   r.evaluations, wall);
        }
        if (!r.converged) {
            fprintf(stderr, "tubenet fit-cl: no parameters reproduce the targets to %g (best residuals %.3g %.3g %.3g)\n",
                    tolerance, r.residual[0], r.residual[1], r.residual[2]);
            return 3;
        }
        return 0;
    }

    FILE *f = fopen(csv, "w");
    if (!f) {
        tn_error(TN_ERR_IO, "%s: cannot open for writing", csv);
        return cli_fail("fit-cl");
    }
    fprintf(f, "a_per_A,eps0_eV,r0_A,gamma,res_E_p,res_S_p_max,res_dz_max,converged\n");
    int failures = 0;
    for (int k = 0; k < na; k++) {
        o.model.cl.a = a1 + (a2 - a1) * k / (na - 1);
        tn_fit_result r;
        if (tn_fit_cl(&o, &t, &r) != TN_OK) {
            fclose(f);
            return cli_fail("fit-cl");
        }
        fprintf(f, "%.6g,%.8g,%.8g,%.8g,%.3e,%.3e,%.3e,%d\n", o.model.cl.a, r.cl.eps0, r.cl.r0, r.cl.gamma, r.residual[0],
                r.residual[1], r.residual[2], r.converged);
        if (fflush(f) != 0 || ferror(f)) { /* rows appear as the sweep runs; a failed write stops it */
            tn_error(TN_ERR_IO, "%s: write failed: %s", csv, strerror(errno));
            fclose(f);
            return cli_fail("fit-cl");
        }
        if (!json)
            printf("a = %.4g 1/A: eps0 = %.4g eV, r0 = %.4g A, gamma = %.4g %s\n", o.model.cl.a, r.cl.eps0, r.cl.r0,
                   r.cl.gamma, r.converged ? "" : "(no fit within the tolerance)");
        failures += !r.converged;
        if (r.converged) o.model.cl = r.cl; /* continuation: the next a starts here */
    }
    if (fclose(f) != 0) {
        tn_error(TN_ERR_IO, "%s: write failed: %s", csv, strerror(errno));
        return cli_fail("fit-cl");
    }
    char png[1024] = "";
    if (!no_plot) {
        cli_png_path(plot, csv, png, sizeof png);
        tn_plot_series s[3] = {{1, 3, "r0 (A)", 0, 0, NULL}, {1, 4, "gamma", 0, 0, NULL}, {1, 2, "eps0 (eV)", 1, 0, NULL}};
        char title[200];
        snprintf(title, sizeof title, "Best-fit CL parameters vs a, %s GBM, n0 = %.3g/A, n1 = %.3g/A", gbm, n0, n1d);
        if (tn_plot_csv_png(png, csv, title, "a (1/A)", "r0 (A), gamma", "eps0 (eV)", s, 3) != TN_OK) {
            fprintf(stderr, "tubenet fit-cl: warning: no plot: %s\n", tn_last_error());
            png[0] = 0;
        }
    }
    if (json) {
        cli_json j;
        cli_json_begin(&j);
        cli_json_integer(&j, "fits", na);
        cli_json_integer(&j, "failed", failures);
        cli_json_string(&j, "csv", csv);
        if (png[0]) cli_json_string(&j, "png", png);
        cli_json_number(&j, "wall_s", tn_wall_time() - t0);
        cli_json_end(&j);
    }
    return failures ? 3 : 0;
}
