/* tubenet build fiber|film: initial samples of straight dispersed tubes (Sections 3.1.1, 3.2). */
#include "sample/dispersed.h"
#include "cli.h"
#include "options.h"
#include "core/constants.h"
#include "core/error.h"
#include "io/lammps.h"
#include "io/sample.h"
#include <math.h>
#include <string.h>

static const char *build_usage =
    "usage: tubenet build fiber|film --out FILE [options]\n\n"
    "Straight, dispersed tubes placed by acceptance-rejection: random centres, a tube accepted only if\n"
    "its surface gap to every tube already placed exceeds --min-gap. fiber: periodic in x, y, z, axes\n"
    "uniform (in solid angle) within a cone of half-angle --theta-max about --axis; film: periodic in x\n"
    "and y, axes uniform in the x-y plane, centres within the thickness (z in [0, H]).\n\n";

typedef struct {
    tn_dispersed_options o;
    long seed;
    int json;
    const char *out, *data;
} build_args;

static tn_status parse_box(void *base, const char *text)
{
    double *box = ((build_args *)base)->o.box;
    char buf[256], *part[4], *c = buf;
    snprintf(buf, sizeof buf, "%s", text);
    int n = 0;
    while (n < 4) {
        part[n++] = c;
        char *comma = strchr(c, ',');
        if (!comma) break;
        *comma = '\0';
        c = comma + 1;
    }
    if (n < 3) return tn_error(TN_ERR_INPUT, "--box: '%s' needs three lengths LX,LY,LZ", text);
    if (n > 3) return tn_error(TN_ERR_INPUT, "--box: '%s' has more than three lengths", text);
    for (int k = 0; k < 3; k++) TN_TRY(tn_parse_quantity(part[k], TN_DIM_LENGTH, "--box", &box[k]));
    return TN_OK;
}

static tn_status parse_theta(void *base, const char *value)
{
    double v;
    TN_TRY(tn_parse_quantity(value, TN_DIM_ANGLE, "--theta-max", &v));
    if (!(v >= 0 && v <= 0.5 * TN_PI + 1e-12))
        return tn_error(TN_ERR_INPUT, "--theta-max: %s must lie in 0..90 deg (a cone half-angle)", value);
    ((build_args *)base)->o.theta_max = v;
    return TN_OK;
}

#define BA(member) offsetof(build_args, member)
static const cli_option build_table[] = {
    {.name = "chirality", .kind = CLI_CHIRALITY, .offset = BA(o.n1), .offset2 = BA(o.n2), .arg = "N,M", .help = "(default 10,10)"},
    {.name = "box", .kind = CLI_CUSTOM, .parse = parse_box, .arg = "LX,LY,LZ",
     .help = "box lengths, e.g. 1um,1um,1um (film: LZ is the thickness H; required)"},
    {.name = "density", .kind = CLI_QUANTITY, .dim = TN_DIM_DENSITY, .range = CLI_POSITIVE, .offset = BA(o.density),
     .arg = "RHO", .help = "target material density, e.g. 0.01g/cm3"},
    {.name = "tubes", .kind = CLI_INTEGER, .min = 1, .offset = BA(o.n_tubes), .arg = "N", .help = "or the number of tubes"},
    {.name = "length", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = BA(o.length),
     .arg = "L", .help = "tube length (default 200nm)"},
    {.name = "weibull", .kind = CLI_FLAG, .offset = BA(o.weibull),
     .help = "lengths from Eq. 3.1 (b 2.08, a 430nm, truncated to 100nm..2000nm)"},
    {.name = "weibull-shape", .kind = CLI_QUANTITY, .dim = TN_DIM_NONE, .range = CLI_POSITIVE, .offset = BA(o.weibull_shape),
     .arg = "B", .help = "Eq. 3.1 shape b"},
    {.name = "weibull-scale", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE,
     .offset = BA(o.weibull_scale), .arg = "L", .help = "Eq. 3.1 scale a"},
    {.name = "length-min", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = BA(o.l_min),
     .arg = "L", .help = "truncation of the Weibull lengths"},
    {.name = "length-max", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE, .offset = BA(o.l_max),
     .arg = "L", .help = "truncation of the Weibull lengths"},
    {.name = "theta-max", .kind = CLI_CUSTOM, .parse = parse_theta, .arg = "A", .help = "fiber cone half-angle (default 15deg)"},
    {.name = "axis", .kind = CLI_CHOICE, .choices = "x|y|z", .offset = BA(o.axis), .arg = "x|y|z", .help = "fiber axis (default z)"},
    {.name = "segment-length", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .range = CLI_POSITIVE,
     .offset = BA(o.segment_length), .arg = "L", .help = "(default 2nm)"},
    {.name = "min-gap", .kind = CLI_QUANTITY, .dim = TN_DIM_LENGTH, .offset = BA(o.min_gap), .arg = "L",
     .help = "smallest surface gap between placed tubes (default 3A)"},
    {.name = "seed", .kind = CLI_INTEGER, .offset = BA(seed), .arg = "S", .help = "(default 1)"},
    {.name = "max-attempts", .kind = CLI_INTEGER, .min = 1, .offset = BA(o.max_attempts), .arg = "N",
     .help = "placements tried per tube before the target is declared unreachable (1000000)"},
    {.name = "out", .kind = CLI_TEXT, .offset = BA(out), .arg = "FILE", .help = "the sample (tubenet format)"},
    {.name = "data", .kind = CLI_TEXT, .offset = BA(data), .arg = "FILE", .help = "also a LAMMPS data file"},
    {.name = "json", .kind = CLI_FLAG, .offset = BA(json), .help = "tubes, density_g_cm3, mean_length_nm, attempts, reached"},
    {0}};
#undef BA

/* The option tables of the command (recipe keys are checked against them). */
const cli_option *const cmd_build_options[] = {build_table, NULL};

int cmd_build(int argc, char **argv)
{
    build_args a = {.seed = 1};
    tn_dispersed_default_options(&a.o);
    a.seed = (long)a.o.seed;
    const cli_group groups[] = {{build_table, &a}, {0}};
    cli_parsed p;
    int rc = cli_parse("build", build_usage, groups, argc, argv, &p);
    if (rc) return rc;
    if (p.n_positional > 1) return cli_usage_error("build", "more than one kind given ('%s')", p.positional[1]);
    if (cli_given(&p, "density") && cli_given(&p, "tubes")) {
        tn_error(TN_ERR_INPUT, "give one of --density or --tubes");
        return cli_fail("build");
    }
    tn_dispersed_options o = a.o;
    o.seed = (uint64_t)a.seed;
    const char *kind = p.n_positional ? p.positional[0] : NULL, *out = a.out, *data = a.data;
    const int json = a.json, have_box = cli_given(&p, "box");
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
    if (st == TN_OK) st = cli_write_sample(out, &sys);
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
