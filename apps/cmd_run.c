/* tubenet run RECIPE.ini: a protocol as a sequence of commands (Sections 3.1-3.2, 4.6), one per INI
 * section "[command label]", keys = the command's options. Reproducible from one seed, resumable. */
#include "cli.h"
#include "options.h"
#include "core/error.h"
#include <ini.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

static const char *run_help =
    "usage: tubenet run RECIPE.ini [--resume | --force] [--dry-run]\n\n"
    "Runs the sections of an INI recipe in order. A section [COMMAND LABEL] runs `tubenet COMMAND`\n"
    "with one option per key (key = value gives --key value; key = true gives the flag --key; the\n"
    "keys `sample` and `kind` give the positional argument). The optional first section [recipe] sets\n"
    "  seed = S      passed as --seed to every stage that takes one and does not set its own\n"
    "Each finished stage leaves RECIPE.stageN.done; with --resume finished stages are skipped and an md or\n"
    "deform stage with a checkpoint continues from it (--resume is passed on), so a killed protocol resumes\n"
    "where it stopped. Without --resume a recipe with finished stages is refused; --force starts it over\n"
    "(replacing the stages' checkpoints). --dry-run prints the commands. Examples: examples/recipes/*.ini.\n\n";

enum { MAX_STAGES = 64, MAX_ARGS = 96 };

typedef struct {
    char command[32], label[64];
    int argc;
    char *argv[MAX_ARGS];
    int has_seed, has_checkpoint, has_resume;
} stage;

typedef struct {
    stage stages[MAX_STAGES];
    int n;
    char current[128];
    char seed[64];
    int in_recipe;
    char error[512];
} recipe;

static int add_arg(stage *s, const char *text)
{
    if (s->argc >= MAX_ARGS - 1) return 0;
    s->argv[s->argc++] = strdup(text);
    return s->argv[s->argc - 1] != NULL;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    recipe *r = user;
    if (strcmp(section, r->current) != 0) { /* a new section */
        snprintf(r->current, sizeof r->current, "%s", section);
        r->in_recipe = strcmp(section, "recipe") == 0;
        if (!r->in_recipe) {
            if (r->n == MAX_STAGES) {
                snprintf(r->error, sizeof r->error, "more than %d stages", MAX_STAGES);
                return 0;
            }
            stage *s = &r->stages[r->n++];
            memset(s, 0, sizeof *s);
            if (sscanf(section, "%31s %63[^\n]", s->command, s->label) < 1 || !cli_find_command(s->command) ||
                strcmp(s->command, "run") == 0) {
                snprintf(r->error, sizeof r->error, "section [%s]: '%s' is not a tubenet command", section, s->command);
                return 0;
            }
            add_arg(s, s->command);
        }
    }
    if (r->in_recipe) {
        if (strcmp(name, "seed") == 0) snprintf(r->seed, sizeof r->seed, "%s", value);
        else {
            snprintf(r->error, sizeof r->error, "section [recipe]: unknown key '%s' (known: seed)", name);
            return 0;
        }
        return 1;
    }
    if (r->n == 0) { /* keys outside a stage section (the prescan catches them first) */
        snprintf(r->error, sizeof r->error, "key '%s' outside a [COMMAND LABEL] section", name);
        return 0;
    }
    stage *s = &r->stages[r->n - 1];
    if (strcmp(name, "help") == 0) {
        snprintf(r->error, sizeof r->error, "section [%s]: 'help' is not a recipe key (a stage must run)", section);
        return 0;
    }
    char opt[96];
    if (strcmp(name, "sample") == 0 || strcmp(name, "kind") == 0) {
        if (!add_arg(s, value)) goto full;
        return 1;
    }
    /* the key must be an option of the stage's command (its option table), a flag given true or false */
    const cli_option *o = cli_find_option_in(cli_find_command_options(s->command), name);
    const int boolean = strcmp(value, "true") == 0 || strcmp(value, "yes") == 0 || strcmp(value, "false") == 0 ||
                        strcmp(value, "no") == 0;
    if (!o) {
        snprintf(r->error, sizeof r->error, "section [%s]: '%s' is not an option of tubenet %s (tubenet %s --help lists them)",
                 section, name, s->command, s->command);
        return 0;
    }
    if (o->kind == CLI_FLAG && !boolean) {
        snprintf(r->error, sizeof r->error, "section [%s]: '%s = %s': --%s is a flag (true or false)", section, name, value,
                 name);
        return 0;
    }
    if (o->kind != CLI_FLAG && boolean && o->kind != CLI_TEXT) {
        snprintf(r->error, sizeof r->error, "section [%s]: '%s = %s': --%s needs a value", section, name, value, name);
        return 0;
    }
    snprintf(opt, sizeof opt, "--%s", name);
    if (strcmp(name, "seed") == 0) s->has_seed = 1;
    if (strcmp(name, "checkpoint") == 0) s->has_checkpoint = 1;
    if (strcmp(name, "resume") == 0) s->has_resume = 1;
    if (o->kind == CLI_FLAG) {
        if ((strcmp(value, "true") == 0 || strcmp(value, "yes") == 0) && !add_arg(s, opt)) goto full;
        return 1;
    }
    if (!add_arg(s, opt) || !add_arg(s, value)) goto full;
    return 1;
full:
    snprintf(r->error, sizeof r->error, "section [%s]: too many options or out of memory", section);
    return 0;
}

/* What inih would accept silently or misread: a key before the first section, an unclosed section
 * header, a line longer than inih's 200-character buffer (split into bogus lines), and one section
 * name twice (inih merges the two into one stage). Returns 0, or the line of the first problem with
 * the message in `error`; *n_sections gets the number of stage sections. */
static int prescan(FILE *f, char *error, size_t size, int *n_sections)
{
    enum { MAX_NAMES = 2 * MAX_STAGES + 2 };
    char names[MAX_NAMES][128];
    int name_line[MAX_NAMES], n_names = 0, line_no = 0, in_section = 0;
    char *line = NULL;
    size_t cap = 0;
    ssize_t len;
    *n_sections = 0;
    while ((len = getline(&line, &cap, f)) >= 0) {
        line_no++;
        if (len >= 199 && !(len == 199 && line[len - 1] == '\n')) {
            snprintf(error, size, "line longer than 198 characters");
            break;
        }
        char *p = line;
        while (*p == ' ' || *p == '\t') p++;
        char *end = p + strlen(p);
        while (end > p && (end[-1] == '\n' || end[-1] == '\r' || end[-1] == ' ' || end[-1] == '\t')) *--end = '\0';
        if (*p == '\0' || *p == ';' || *p == '#') continue;
        if (*p == '[') {
            char *close = strchr(p, ']');
            if (!close) {
                snprintf(error, size, "section header '%s' is not closed with ']'", p);
                break;
            }
            *close = '\0';
            char *name = p + 1;
            while (*name == ' ') name++;
            for (char *e = name + strlen(name); e > name && e[-1] == ' ';) *--e = '\0';
            int dup = -1;
            for (int k = 0; k < n_names && dup < 0; k++)
                if (strcmp(names[k], name) == 0) dup = k;
            if (dup >= 0) {
                snprintf(error, size, "section [%s] appears twice (first at line %d): give each stage its own label, "
                                      "e.g. [md relax] and [md anneal]", name, name_line[dup]);
                break;
            }
            if (n_names < MAX_NAMES) {
                snprintf(names[n_names], sizeof names[n_names], "%s", name);
                name_line[n_names++] = line_no;
            }
            if (strcmp(name, "recipe") != 0) (*n_sections)++;
            in_section = 1;
        } else if (!in_section) {
            snprintf(error, size, "'%s' comes before the first [section]", p);
            break;
        }
    }
    free(line);
    return error[0] ? line_no : 0;
}

static void free_recipe(recipe *r)
{
    for (int i = 0; i < r->n; i++)
        for (int a = 0; a < r->stages[i].argc; a++) free(r->stages[i].argv[a]);
}

typedef struct {
    int resume, force, dry;
} run_args;

static const cli_option run_table[] = {
    {.name = "resume", .kind = CLI_FLAG, .offset = offsetof(run_args, resume),
     .help = "skip the finished stages, continue a checkpointed md or deform stage"},
    {.name = "force", .kind = CLI_FLAG, .offset = offsetof(run_args, force),
     .help = "start over (replacing the stages' checkpoints)"},
    {.name = "dry-run", .kind = CLI_FLAG, .offset = offsetof(run_args, dry), .help = "print the commands only"},
    {0}};

/* The recipe: prescanned for what inih would misread, then parsed into stages (keys checked against the
 * stage commands' option tables). */
static tn_status load_recipe(const char *path, recipe *r)
{
    FILE *scan = fopen(path, "r");
    if (!scan) return tn_error(TN_ERR_IO, "%s: cannot read the recipe", path);
    int n_sections = 0, bad_line = prescan(scan, r->error, sizeof r->error, &n_sections);
    fclose(scan);
    if (bad_line) return tn_error(TN_ERR_INPUT, "%s:%d: %s", path, bad_line, r->error);
    if (n_sections == 0) return tn_error(TN_ERR_INPUT, "%s: no stage: a recipe needs at least one [COMMAND LABEL] section", path);
    int line = ini_parse(path, handler, r);
    if (line < 0) return tn_error(TN_ERR_IO, "%s: cannot read the recipe", path);
    if (r->error[0] && line > 0) return tn_error(TN_ERR_INPUT, "%s:%d: %s", path, line, r->error);
    if (r->error[0]) return tn_error(TN_ERR_INPUT, "%s: %s", path, r->error);
    if (line) return tn_error(TN_ERR_INPUT, "%s:%d: not INI syntax", path, line);
    return TN_OK;
}

/* A finished or interrupted protocol is not started over by accident. */
static tn_status check_markers(const char *path, const recipe *r)
{
    for (int i = 0; i < r->n; i++) {
        char marker[1100];
        snprintf(marker, sizeof marker, "%s.stage%d.done", path, i + 1);
        if (cli_file_exists(marker))
            return tn_error(TN_ERR_INPUT, "%s: stage %d finished in an earlier run (%s): continue with --resume, or start "
                                          "over with --force", path, i + 1, marker);
    }
    return TN_OK;
}

/* Stage i: its arguments completed (the recipe's seed, --resume/--force of a checkpointed stage), run. */
static int run_stage(const char *path, const run_args *a, recipe *r, int i)
{
    stage *s = &r->stages[i];
    const cli_option *const *options = cli_find_command_options(s->command);
    if (cli_find_option_in(options, "seed") && r->seed[0] && !s->has_seed) add_arg(s, "--seed"), add_arg(s, r->seed);
    char marker[1100];
    snprintf(marker, sizeof marker, "%s.stage%d.done", path, i + 1);
    if (a->resume && cli_file_exists(marker)) {
        fprintf(stderr, "tubenet run: stage %d [%s%s%s] finished before, skipped\n", i + 1, s->command,
                s->label[0] ? " " : "", s->label);
        return 0;
    }
    const int checkpointed = cli_find_option_in(options, "resume") && s->has_checkpoint;
    if (a->resume && checkpointed && !s->has_resume) add_arg(s, "--resume");
    if (a->force && checkpointed) add_arg(s, "--force");
    s->argv[s->argc] = NULL;
    fprintf(stderr, "tubenet run: stage %d/%d [%s%s%s]: tubenet", i + 1, r->n, s->command, s->label[0] ? " " : "", s->label);
    for (int k = 0; k < s->argc; k++) fprintf(stderr, " %s", s->argv[k]);
    fputc('\n', stderr);
    if (a->dry) return 0;
    const tn_comm comm = cli_comm();
    if (comm.rank == 0) remove(marker);
    fflush(stdout);
    int rc = 0;
    if (comm.size == 1 || cli_command_distributed(s->command)) {
        rc = cli_find_command(s->command)(s->argc, s->argv);
    } else { /* a stage that is not distributed: rank 0 runs it alone, the others wait for its outcome */
        if (comm.rank == 0) {
            cli_run_alone(1);
            rc = cli_find_command(s->command)(s->argc, s->argv);
            cli_run_alone(0);
        }
        tn_comm_broadcast_idle(&comm, &rc, sizeof rc, 0); /* the others sleep meanwhile: the cores are rank 0's */
    }
    fflush(stdout);
    if (rc != 0) {
        fprintf(stderr, "tubenet run: %s: stage %d [%s%s%s] failed (exit %d); fix it and rerun with --resume\n", path, i + 1,
                s->command, s->label[0] ? " " : "", s->label, rc);
        return rc;
    }
    FILE *f = comm.rank == 0 ? fopen(marker, "w") : NULL;
    if (f) {
        for (int k = 0; k < s->argc; k++) fprintf(f, "%s%s", k ? " " : "", s->argv[k]);
        fputc('\n', f);
        fclose(f);
    }
    return 0;
}

int cmd_run(int argc, char **argv)
{
    run_args a = {0};
    const cli_group groups[] = {{run_table, &a}, {0}};
    cli_parsed p;
    int rc = cli_parse("run", run_help, groups, argc, argv, &p);
    if (rc) return rc;
    if (p.n_positional > 1) return cli_usage_error("run", "more than one recipe given ('%s')", p.positional[1]);
    if (!p.n_positional) return cli_usage_error("run", "missing RECIPE.ini");
    if (a.resume && a.force) return cli_usage_error("run", "--resume and --force exclude each other");
    const char *path = p.positional[0];
    cli_sample_store_enable(); /* the stages hand their samples on in memory (their files are written too) */
    recipe *r = calloc(1, sizeof *r);
    if (!r) return tn_error(TN_ERR_NOMEM, "recipe"), cli_fail("run");
    tn_status st = load_recipe(path, r);
    if (st == TN_OK && !a.resume && !a.force && !a.dry) st = check_markers(path, r);
    for (int i = 0; st == TN_OK && i < r->n && rc == 0; i++) rc = run_stage(path, &a, r, i);
    free_recipe(r);
    free(r);
    return st != TN_OK ? cli_fail("run") : rc;
}
