/* tubenet build fiber|film: initial samples of straight dispersed tubes (Sections 3.1.1, 3.2). */
#include "sample/dispersed.h"
#include "cli.h"
#include "core/constants.h"
#include "core/error.h"
#include "io/lammps.h"
#include "io/sample.h"
#include <math.h>
#include <string.h>

static const char *build_help =
    "usage: tubenet build fiber|film --out FILE [options]\n\n"
    "Straight, dispersed tubes placed by acceptance-rejection: random centres, a tube accepted only if\n"
    "its surface gap to every tube already placed exceeds --min-gap. fiber: periodic in x, y, z, axes\n"
    "uniform (in solid angle) within a cone of half-angle --theta-max about --axis; film: periodic in x\n"
    "and y, axes uniform in the x-y plane, centres within the thickness (z in [0, H]).\n\n"
    "  --chirality N,M       (default 10,10)\n"
    "  --box LX,LY,LZ        box lengths, e.g. 1um,1um,1um (film: LZ is the thickness H)\n"
    "  --density RHO         target material density, e.g. 0.01g/cm3   (or --tubes N)\n"
    "  --length L            tube length (default 200nm)\n"
    "  --weibull             lengths from Eq. 3.1 (b 2.08, a 430nm, truncated to 100nm..2000nm; change with\n"
    "                        --weibull-shape, --weibull-scale, --length-min, --length-max)\n"
    "  --theta-max A         fiber cone half-angle (default 15deg)   --axis x|y|z (default z)\n"
    "  --segment-length L    (default 2nm)   --min-gap L (default 3A)   --seed S (default 1)\n"
    "  --max-attempts N      placements tried per tube before the target is declared unreachable (20000)\n"
    "  --out FILE            the sample (tubenet format)   --data FILE  also a LAMMPS data file\n"
    "  --json                tubes, density_g_cm3, mean_length_nm, attempts, reached\n";

static tn_status parse_box(const char *text, double box[3])
{
    char buf[256];
    snprintf(buf, sizeof buf, "%s", text);
    char *save = NULL, *tok = strtok_r(buf, ",", &save);
    for (int k = 0; k < 3; k++) {
        if (!tok) return tn_error(TN_ERR_INPUT, "--box: '%s' needs three lengths LX,LY,LZ", text);
        TN_TRY(cli_quantity("box", tok, TN_DIM_LENGTH, &box[k]));
        tok = strtok_r(NULL, ",", &save);
    }
    if (tok) return tn_error(TN_ERR_INPUT, "--box: '%s' has more than three lengths", text);
    return TN_OK;
}

int cmd_build(int argc, char **argv)
{
    static const char *const flags[] = {"json", "help", "weibull", NULL};
    static const char *const valued[] = {"chirality", "box", "density", "tubes", "length", "weibull-shape",
                                         "weibull-scale", "length-min", "length-max", "theta-max", "axis",
                                         "segment-length", "min-gap", "seed", "max-attempts", "out", "data", NULL};
    tn_dispersed_options o;
    tn_dispersed_default_options(&o);
    const char *kind = NULL, *out = NULL, *data = NULL;
    int json = 0, have_box = 0;
    long v;
    cli_args args;
    cli_args_init(&args, argc, argv, flags, valued);
    const char *name, *value;
    int got;
    while ((got = cli_args_next(&args, &name, &value)) > 0) {
        tn_status st = TN_OK;
        if (!name) {
            if (kind) return cli_usage_error("build", "more than one kind given ('%s')", value);
            kind = value;
        } else if (strcmp(name, "help") == 0) {
            printf("%s", build_help);
            return 0;
        } else if (strcmp(name, "json") == 0) json = 1;
        else if (strcmp(name, "weibull") == 0) o.weibull = 1;
        else if (strcmp(name, "chirality") == 0) st = tn_parse_chirality(value, &o.n1, &o.n2);
        else if (strcmp(name, "box") == 0) {
            st = parse_box(value, o.box);
            have_box = 1;
        } else if (strcmp(name, "density") == 0) {
            st = cli_quantity(name, value, TN_DIM_DENSITY, &o.density);
            if (st == TN_OK && o.n_tubes > 0) st = tn_error(TN_ERR_INPUT, "give one of --density or --tubes");
        } else if (strcmp(name, "tubes") == 0) {
            st = cli_long(name, value, 1, &o.n_tubes);
            if (st == TN_OK && o.density > 0) st = tn_error(TN_ERR_INPUT, "give one of --density or --tubes");
        }
        else if (strcmp(name, "length") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &o.length);
        else if (strcmp(name, "weibull-shape") == 0) st = cli_quantity(name, value, TN_DIM_NONE, &o.weibull_shape);
        else if (strcmp(name, "weibull-scale") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &o.weibull_scale);
        else if (strcmp(name, "length-min") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &o.l_min);
        else if (strcmp(name, "length-max") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &o.l_max);
        else if (strcmp(name, "theta-max") == 0) {
            st = cli_quantity(name, value, TN_DIM_ANGLE, &o.theta_max);
            if (st == TN_OK && !(o.theta_max >= 0 && o.theta_max <= 0.5 * TN_PI + 1e-12))
                st = tn_error(TN_ERR_INPUT, "--theta-max: %s must lie in 0..90 deg (a cone half-angle)", value);
        }
        else if (strcmp(name, "axis") == 0) {
            if (strlen(value) != 1 || !strchr("xyz", value[0]))
                return cli_usage_error("build", "--axis '%s' must be x, y or z", value);
            o.axis = value[0] - 'x';
        } else if (strcmp(name, "segment-length") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &o.segment_length);
        else if (strcmp(name, "min-gap") == 0) st = cli_quantity(name, value, TN_DIM_LENGTH, &o.min_gap);
        else if (strcmp(name, "seed") == 0) {
            st = cli_long(name, value, 0, &v);
            o.seed = (uint64_t)v;
        } else if (strcmp(name, "max-attempts") == 0) st = cli_long(name, value, 1, &o.max_attempts);
        else if (strcmp(name, "out") == 0) out = value;
        else if (strcmp(name, "data") == 0) data = value;
        else return cli_usage_error("build", "unknown option --%s", name);
        if (st != TN_OK) return cli_fail("build");
    }
    if (got < 0) return cli_fail("build");
    if (!kind || (strcmp(kind, "fiber") != 0 && strcmp(kind, "film") != 0))
        return cli_usage_error("build", "give the kind: fiber or film");
    o.kind = strcmp(kind, "fiber") == 0 ? TN_SAMPLE_FIBER : TN_SAMPLE_FILM;
    if (!have_box) return cli_usage_error("build", "missing --box LX,LY,LZ");
    if (!out) return cli_usage_error("build", "missing --out FILE");
    if (cli_check_output("build", "--out", out, NULL) || cli_check_output("build", "--data", data, NULL)) return 1;
    if (!(o.density > 0) && o.n_tubes <= 0) return cli_usage_error("build", "give --density or --tubes");
    tn_system sys;
    tn_box empty = {0};
    tn_system_init(&sys, &empty);
    tn_dispersed_report r;
    tn_status st = tn_build_dispersed(&sys, &o, &r);
    if (st == TN_OK) st = tn_sample_write(out, &sys);
    if (st == TN_OK && data) st = tn_lammps_data_write(data, &sys);
    if (st == TN_OK) {
        if (json) {
            cli_json j;
            cli_json_begin(&j);
            cli_json_integer(&j, "tubes", r.tubes);
            cli_json_integer(&j, "nodes", sys.n_nodes);
            cli_json_number(&j, "density_g_cm3", r.density);
            cli_json_number(&j, "mean_length_nm", r.mean_length / 10);
            cli_json_integer(&j, "attempts", r.attempts);
            cli_json_integer(&j, "reached", r.reached);
            cli_json_end(&j);
        } else {
            printf("%s: %ld tubes (%d nodes), density %.5g g/cm^3, mean length %.4g nm, %ld placements tried; wrote %s\n",
                   r.reached ? "built" : "TARGET NOT REACHED", r.tubes, sys.n_nodes, r.density, r.mean_length / 10,
                   r.attempts, out);
        }
        if (!r.reached)
            fprintf(stderr,
                    "tubenet build: warning: a tube could not be placed in %ld attempts at %.4g g/cm^3 (target %.4g): "
                    "the excluded-volume limit of straight tubes (Section 3.1.2); stopped there\n",
                    r.rejected_last, r.density, o.density);
    }
    tn_system_destroy(&sys);
    if (st != TN_OK) return cli_fail("build");
    return r.reached ? 0 : 3;
}
