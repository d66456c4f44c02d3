/* The table-driven option parser and the help generated from the same
 * tables (options.h). */
#include <limits.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/numbers.h"
#include "bemfit/engine/effects.h"
#include "messages.h"
#include "options.h"
#include "outfile.h"

#define HELP_COLUMN 21 /* where the help text of an option starts */

/* -q and -h belong to every command; --help is answered by main.c before
 * the command runs, so here it only has to be known. */
typedef struct {
    int quiet, help;
} common_opts;

static const cli_option common_table[] = {
    {"--quiet", 'q', NULL, "no progress, summaries or warnings on standard error", CLI_FLAG,
     .off = offsetof(common_opts, quiet)},
    {"--help", 'h', NULL, "this help, on standard output", CLI_FLAG, .off = offsetof(common_opts, help)},
};
static const cli_group common_group = CLI_GROUP("", common_table, common_opts, NULL, CLI_OWN);

int cli_parse_int(const char *cmd, const char *opt, const char *s, long lo, long hi, long *out)
{
    long v;
    if (bem_parse_long(s, strlen(s), &v) != BEM_OK || v < lo || v > hi) {
        cli_usage_error(cmd, "%s: expected an integer in %ld..%ld, got '%s'", opt, lo, hi, s);
        return 0;
    }
    *out = v;
    return 1;
}

int cli_parse_double(const char *cmd, const char *opt, const char *s, double *out)
{
    if (bem_parse_double(s, strlen(s), out) != BEM_OK) {
        cli_usage_error(cmd, "%s: expected a number, got '%s'", opt, s);
        return 0;
    }
    return 1;
}

/* "A,B" into two doubles. */
static int in_range(const cli_option *o, double v)
{
    const int lo_ok = o->open & CLI_OPEN_LO ? v > o->lo : v >= o->lo;
    const int hi_ok = o->open & CLI_OPEN_HI ? v < o->hi : v <= o->hi;
    return lo_ok && hi_ok; /* false for NaN */
}

static int parse_pair(const char *cmd, const cli_option *o, const char *opt, const char *s,
                      double *a, double *b)
{
    const char *comma = strchr(s, ',');
    char first[64];
    if (!comma || (size_t)(comma - s) >= sizeof first) {
        cli_usage_error(cmd, "%s: expected %s, got '%s'", opt, o->expect, s);
        return 0;
    }
    memcpy(first, s, (size_t)(comma - s));
    first[comma - s] = '\0';
    if (!cli_parse_double(cmd, opt, first, a) || !cli_parse_double(cmd, opt, comma + 1, b))
        return 0;
    /* A pair with a range (lo < hi) has it for both numbers. */
    if (o->lo < o->hi && (!in_range(o, *a) || !in_range(o, *b))) {
        cli_usage_error(cmd, "%s: expected %s, got '%s'", opt, o->expect, s);
        return 0;
    }
    return 1;
}

/* Store the value of option o (given as opt) in its group. */
static int store(const char *cmd, const cli_option *o, const char *opt, const char *v, char *grp)
{
    void *field = grp + o->off;
    long n;
    switch (o->kind) {
    case CLI_FLAG: *(int *)field = 1; break;
    case CLI_UNSET: *(int *)field = 0; break;
    case CLI_TEXT: *(const char **)field = v; break;
    case CLI_INT:
    case CLI_LONG:
    case CLI_U64:
        /* The range is held as doubles; the largest long is not one. */
        if (!cli_parse_int(cmd, opt, v, (long)o->lo, o->hi >= 0x1p63 ? LONG_MAX : (long)o->hi, &n))
            return 0;
        if (o->kind == CLI_INT) *(int *)field = (int)n;
        else if (o->kind == CLI_LONG) *(long *)field = n;
        else *(uint64_t *)field = (uint64_t)n;
        break;
    case CLI_REAL:
        if (!cli_parse_double(cmd, opt, v, field)) return 0;
        if (o->expect && !in_range(o, *(double *)field)) {
            cli_usage_error(cmd, "%s: expected %s, got '%s'", opt, o->expect, v);
            return 0;
        }
        break;
    case CLI_PAIR:
        if (!parse_pair(cmd, o, opt, v, field, (double *)(void *)(grp + o->off2))) return 0;
        break;
    case CLI_CALL:
        if (!o->call(cmd, opt, v, grp)) return 0;
        break;
    }
    if (o->given) *(int *)(grp + o->given - 1) = 1;
    return 1;
}

/* 1 when name (of length n) is one of the space-separated names of list. */
static int listed(const char *list, const char *name, size_t n)
{
    for (const char *p = list; p && *p;) {
        const size_t len = strcspn(p, " ");
        if (len == n && strncmp(p, name, n) == 0) return 1;
        p += len + (p[len] == ' ');
    }
    return 0;
}

/* The option arg names (up to '=' for a long option), or NULL. */
static const cli_option *lookup(const cli_command *c, const char *arg, size_t n, int *use)
{
    for (int k = -1; k < c->n_uses; k++) {
        const cli_group *g = k < 0 ? &common_group : c->uses[k].group;
        for (int i = 0; i < g->n; i++) {
            const cli_option *o = &g->opt[i];
            const int hit = arg[1] == '-'
                                ? (strlen(o->name) == n && strncmp(o->name, arg, n) == 0) ||
                                      (o->alias && strlen(o->alias) == n &&
                                       strncmp(o->alias, arg, n) == 0)
                                : n == 2 && o->short_name && arg[1] == o->short_name;
            if (hit && (k < 0 || !listed(c->uses[k].skip, o->name, strlen(o->name)))) {
                *use = k;
                return o;
            }
        }
    }
    return NULL;
}

static void init_group(const cli_group *g, void *grp)
{
    memset(grp, 0, g->size);
    if (g->init) g->init(grp);
}

static int operand(const cli_command *c, char **argv, int i, cli_parsed *out)
{
    const char *arg = argv[i];
    if (c->operands == CLI_OPERANDS_MANY) {
        /* Gathered at the front of argv, over slots already read. */
        argv[1 + out->n_operands++] = argv[i];
        out->operands = argv + 1;
        if (!out->data) out->data = arg;
        return CLI_OK;
    }
    if (c->operands == 0)
        return cli_usage_error(c->name, "unexpected argument '%s'%s", arg, c->stray ? c->stray : "");
    if (out->data)
        return cli_usage_error(c->name, "more than one DATA file ('%s', '%s')", out->data, arg);
    out->data = arg;
    return CLI_OK;
}

static char *target_of(const cli_command *c, int k, void *own, void *opts)
{
    const size_t slot = c->uses[k].group->slot;
    return slot == CLI_OWN ? own : (char *)opts + slot;
}

/* Every file the command line names, by role, through cli_check_files. */
static int check_files(const cli_command *c, void *own, void *opts)
{
    cli_file f[16];
    int n = 0, main_stdout = 1;
    const cli_parsed *p = opts;
    if (p->data) f[n++] = (cli_file){p->data, "DATA", CLI_FILE_IN};
    for (int k = 0; k < c->n_uses; k++) {
        const cli_group *g = c->uses[k].group;
        const char *grp = target_of(c, k, own, opts);
        for (int i = 0; i < g->n; i++) {
            const cli_option *o = &g->opt[i];
            if (!o->file || listed(c->uses[k].skip, o->name, strlen(o->name))) continue;
            const char *path = *(const char *const *)(const void *)(grp + o->off);
            if (!path) continue;
            if (o->file == CLI_FILE_OUT && strcmp(path, "-") != 0) main_stdout = 0;
            if (n < (int)(sizeof f / sizeof f[0])) f[n++] = (cli_file){path, o->name, (int)o->file};
        }
    }
    return cli_check_files(c->name, f, n, main_stdout);
}

int cli_parse(const cli_command *c, int argc, char **argv, void *own, void *opts)
{
    common_opts common = {0};
    cli_parsed *out = opts;
    for (int k = 0; k < c->n_uses; k++) init_group(c->uses[k].group, target_of(c, k, own, opts));
    memset(out, 0, sizeof *out);
    out->argc = argc;
    out->argv = argv;
    int i = 1;
    for (; i < argc; i++) {
        const char *arg = argv[i];
        if (strcmp(arg, "--") == 0) break;
        if (arg[0] != '-' || arg[1] == '\0') { /* DATA, or "-" for standard input */
            if (operand(c, argv, i, out) != CLI_OK) return CLI_USAGE;
            continue;
        }
        const char *eq = arg[1] == '-' ? strchr(arg, '=') : (arg[2] == '=' ? arg + 2 : NULL);
        const size_t n = eq ? (size_t)(eq - arg) : strlen(arg);
        int use;
        const cli_option *o = lookup(c, arg, n, &use);
        char name[64];
        snprintf(name, sizeof name, "%.*s", (int)n, arg);
        if (!o) return cli_usage_error(c->name, "unknown option '%s'", eq ? name : arg);
        const char *v = NULL;
        if (!o->metavar && eq) return cli_usage_error(c->name, "option '%s' takes no value", name);
        if (o->metavar && eq) {
            v = eq + 1;
        } else if (o->metavar) {
            if (i + 1 >= argc) return cli_usage_error(c->name, "option '%s' needs a value", name);
            v = argv[++i];
        }
        if (!store(c->name, o, name, v, use < 0 ? (char *)&common : target_of(c, use, own, opts)))
            return CLI_USAGE;
    }
    for (i++; i < argc; i++)
        if (operand(c, argv, i, out) != CLI_OK) return CLI_USAGE;
    out->quiet = common.quiet;
    if (c->needs && !out->data) return cli_usage_error(c->name, "missing DATA (%s)", c->needs);
    return check_files(c, own, opts);
}

size_t cli_own_size(const cli_command *c)
{
    for (int k = 0; k < c->n_uses; k++)
        if (c->uses[k].group->slot == CLI_OWN) return c->uses[k].group->size;
    return 0;
}

void cli_put_text(FILE *out, const char *text)
{
    static const char token[] = "{effects}";
    for (const char *p; (p = strstr(text, token)); text = p + sizeof token - 1) {
        fwrite(text, 1, (size_t)(p - text), out);
        for (int k = 0; k < BEM_EFFECT_COUNT; k++)
            fprintf(out, "%s%s", k ? ", " : "", bem_effect_info_of((bem_effect_id)k)->name);
    }
    fputs(text, out);
}

/* The default of option o as help shows it, from the group's initial
 * values in grp; "" when there is none to show. */
#define DEFAULT_MAX 128

static const char *default_text(const cli_option *o, const char *grp, char buf[DEFAULT_MAX])
{
    if (o->def) return o->def;
    buf[0] = '\0';
    switch (o->kind) {
    case CLI_CALL:
        if (o->show) o->show(grp, buf, DEFAULT_MAX);
        break;
    case CLI_INT: snprintf(buf, DEFAULT_MAX, "%d", *(const int *)(grp + o->off)); break;
    case CLI_LONG: snprintf(buf, DEFAULT_MAX, "%ld", *(const long *)(grp + o->off)); break;
    case CLI_U64:
        snprintf(buf, DEFAULT_MAX, "%llu", (unsigned long long)*(const uint64_t *)(grp + o->off));
        break;
    case CLI_REAL: snprintf(buf, DEFAULT_MAX, "%g", *(const double *)(grp + o->off)); break;
    case CLI_PAIR:
        snprintf(buf, DEFAULT_MAX, "%g,%g", *(const double *)(grp + o->off),
                 *(const double *)(grp + o->off2));
        break;
    default: break;
    }
    return buf;
}

/* "  -o, --output FILE  help..." with the help's further lines indented to
 * HELP_COLUMN and the default at the end, on a line of its own when the
 * last one is full. */
static void help_option(FILE *out, const cli_option *o, const char *grp)
{
    char left[64], def[DEFAULT_MAX], line[256];
    if (o->short_name)
        snprintf(left, sizeof left, "-%c, %s%s%s", o->short_name, o->name, o->metavar ? " " : "",
                 o->metavar ? o->metavar : "");
    else
        snprintf(left, sizeof left, "%s%s%s", o->name, o->metavar ? " " : "",
                 o->metavar ? o->metavar : "");
    const int used = 2 + (int)strlen(left);
    fprintf(out, "  %s%*s", left, used < HELP_COLUMN - 1 ? HELP_COLUMN - used : 2, "");
    size_t col = 0;
    for (const char *p = o->help; *p;) {
        const size_t len = strcspn(p, "\n");
        snprintf(line, sizeof line, "%.*s", (int)len, p);
        if (p != o->help) fprintf(out, "\n%*s", HELP_COLUMN, "");
        cli_put_text(out, line);
        col = (p == o->help ? (size_t)(used > HELP_COLUMN ? used + 2 : HELP_COLUMN)
                            : (size_t)HELP_COLUMN) + len;
        p += len + (p[len] == '\n');
    }
    if (o->alias) {
        fprintf(out, " (or %s)", o->alias);
        col += strlen(o->alias) + 6;
    }
    const char *d = grp ? default_text(o, grp, def) : "";
    if (*d) {
        if (col + strlen(d) + 12 > 90) fprintf(out, "\n%*s", HELP_COLUMN, "");
        else fputc(' ', out);
        fprintf(out, "[default: %s]", d);
    }
    fputc('\n', out);
}

static void help_group(FILE *out, const cli_group *g, const char *skip)
{
    char *grp = calloc(1, g->size);
    if (!grp) return;
    init_group(g, grp);
    fprintf(out, "\n%s:\n", g->title);
    for (int i = 0; i < g->n; i++)
        if (!listed(skip, g->opt[i].name, strlen(g->opt[i].name))) help_option(out, &g->opt[i], grp);
    free(grp);
}

void cli_help(const cli_command *c, FILE *out)
{
    cli_put_text(out, c->usage);
    for (int k = 0; k < c->n_uses; k++) help_group(out, c->uses[k].group, c->uses[k].skip);
    fputs("\nEvery command:\n", out);
    for (int i = 0; i < common_group.n; i++) help_option(out, &common_table[i], NULL);
}
