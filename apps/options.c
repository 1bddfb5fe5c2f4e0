#include "options.h"
#include "cli.h"
#include "core/error.h"
#include "model/tube_type.h"
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The i-th option over the groups (flat index) and its group. */
static const cli_option *lookup(const cli_group *groups, const char *name, size_t name_length, int *index,
                                const cli_group **group)
{
    int k = 0;
    for (const cli_group *g = groups; g && g->options; g++)
        for (const cli_option *o = g->options; o->name; o++, k++)
            if (strlen(o->name) == name_length && strncmp(o->name, name, name_length) == 0) {
                if (index) *index = k;
                if (group) *group = g;
                return o;
            }
    return NULL;
}

static int choice_index(const char *choices, const char *value)
{
    size_t n = strlen(value);
    int k = 0;
    for (const char *c = choices; *c; k++) {
        const char *bar = strchr(c, '|');
        size_t len = bar ? (size_t)(bar - c) : strlen(c);
        if (len == n && strncmp(c, value, n) == 0) return k;
        if (!bar) break;
        c = bar + 1;
    }
    return -1;
}

static tn_status set_value(const cli_option *o, void *base, const char *value)
{
    char *dest = (char *)base + o->offset;
    switch (o->kind) {
    case CLI_FLAG:
        if (o->parse) return o->parse(base, NULL);
        *(int *)dest = 1;
        return TN_OK;
    case CLI_TEXT: *(const char **)dest = value; return TN_OK;
    case CLI_CHIRALITY: return tn_parse_chirality(value, (int *)dest, (int *)((char *)base + o->offset2));
    case CLI_CUSTOM: return o->parse(base, value);
    case CLI_CHOICE: {
        int k = choice_index(o->choices, value);
        if (k < 0) return tn_error(TN_ERR_INPUT, "--%s '%s' must be one of %s", o->name, value, o->choices);
        *(int *)dest = k;
        return TN_OK;
    }
    case CLI_INTEGER: {
        char *end;
        errno = 0;
        long v = strtol(value, &end, 10);
        if (end == value || *end != '\0' || errno)
            return tn_error(TN_ERR_INPUT, "--%s: '%s' is not an integer", o->name, value);
        if (v < o->min) return tn_error(TN_ERR_INPUT, "--%s: %ld must be >= %ld", o->name, v, o->min);
        *(long *)dest = v;
        return TN_OK;
    }
    case CLI_QUANTITY: {
        char what[80];
        snprintf(what, sizeof what, "--%s", o->name);
        double v;
        TN_TRY(tn_parse_quantity(value, o->dim, what, &v));
        if (o->range == CLI_POSITIVE && !(v > 0))
            return tn_error(TN_ERR_INPUT, "--%s: %s must be positive", o->name, value);
        if (o->range == CLI_NONNEGATIVE && !(v >= 0))
            return tn_error(TN_ERR_INPUT, "--%s: %s must be >= 0", o->name, value);
        *(double *)dest = v;
        return TN_OK;
    }
    }
    return tn_error(TN_ERR_STATE, "--%s: unknown option kind", o->name);
}

int cli_parse(const char *command, const char *usage, const cli_group *groups, int argc, char **argv, cli_parsed *out)
{
    memset(out, 0, sizeof *out);
    out->groups = groups;
    char message[512];
    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        if (strncmp(arg, "--", 2) != 0 || arg[2] == '\0') {
            if (out->n_positional == CLI_MAX_POSITIONAL) {
                snprintf(message, sizeof message, "unexpected argument '%s'", arg);
                return cli_usage_error(command, "%s", message);
            }
            out->positional[out->n_positional++] = arg;
            continue;
        }
        const char *name = arg + 2, *eq = strchr(name, '='), *value = eq ? eq + 1 : NULL;
        size_t len = eq ? (size_t)(eq - name) : strlen(name);
        if (len == 4 && strncmp(name, "help", 4) == 0) {
            cli_print_help(usage, groups);
            exit(0);
        }
        int index = 0;
        const cli_group *group = NULL;
        const cli_option *o = lookup(groups, name, len, &index, &group);
        if (!o) {
            snprintf(message, sizeof message, "unknown option --%.*s", (int)len, name);
            return cli_usage_error(command, "%s", message);
        }
        if (o->kind == CLI_FLAG && value) {
            fprintf(stderr, "tubenet %s: error: option --%s takes no value (given '%s')\n", command, o->name, value);
            return 1;
        }
        if (o->kind != CLI_FLAG && !value) {
            if (i + 1 >= argc) {
                fprintf(stderr, "tubenet %s: error: option --%s needs a value\n", command, o->name);
                return 1;
            }
            value = argv[++i];
        }
        if (set_value(o, group->base, value) != TN_OK) {
            if (o->kind == CLI_CHOICE) return cli_usage_error(command, "%s", tn_last_error()); /* not one of the choices */
            fprintf(stderr, "tubenet %s: error: %s\n", command, tn_last_error());
            return 1;
        }
        if (index < CLI_MAX_OPTIONS) out->given[index] = 1;
    }
    return 0;
}

int cli_given(const cli_parsed *p, const char *name)
{
    int index = -1;
    return lookup(p->groups, name, strlen(name), &index, NULL) && index < CLI_MAX_OPTIONS && p->given[index];
}

void cli_print_help(const char *usage, const cli_group *groups)
{
    fputs(usage, stdout);
    for (const cli_group *g = groups; g && g->options; g++)
        for (const cli_option *o = g->options; o->name; o++) {
            char head[64];
            snprintf(head, sizeof head, "  --%s%s%s", o->name, o->arg ? " " : "", o->arg ? o->arg : "");
            printf("%-24s", head);
            if (strlen(head) >= 24) printf("\n%24s", "");
            for (const char *c = o->help; *c; c++) {
                fputc(*c, stdout);
                if (*c == '\n') printf("%24s", "");
            }
            fputc('\n', stdout);
        }
}

int cli_one_positional(const char *command, const cli_parsed *p, const char *what, const char **value)
{
    char message[128];
    if (p->n_positional == 1) {
        *value = p->positional[0];
        return 0;
    }
    snprintf(message, sizeof message, p->n_positional ? "more than one %s given" : "missing %s", what);
    cli_usage_error(command, "%s", message);
    return 1;
}

const cli_option *cli_find_option_in(const cli_option *const *tables, const char *name)
{
    for (; tables && *tables; tables++)
        for (const cli_option *o = *tables; o->name; o++)
            if (strcmp(o->name, name) == 0) return o;
    return NULL;
}
