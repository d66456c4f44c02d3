/*
 * The option parser of every command (options.c), table-driven: an option
 * group is a table of options over one struct (the model options, the
 * subsampling, the one-wingbeat selection, ...), each entry giving the
 * option's names, its argument, its help and where and how its value is
 * stored. A command lists the groups it takes (its own options are a group
 * too); cli_parse reads argv through them and cli_help prints the help from
 * the same tables, defaults included: a default is the value the group's
 * init function puts in the field, so help and parsing cannot drift.
 *
 * Every command accepts -q/--quiet and -h/--help; "--opt=value" and
 * "--opt value" are the same; "--" ends the options; "-" is an operand
 * (standard input). Usage errors are one located line on stderr, then
 * "Try 'bemfit CMD --help' for more information.", and exit status 2.
 */
#ifndef BEMFIT_CLI_OPTIONS_H
#define BEMFIT_CLI_OPTIONS_H

#include <stddef.h>
#include <stdio.h>

/* How an option's value is stored in its field. */
typedef enum {
    CLI_FLAG,  /* int, set to 1; no value */
    CLI_UNSET, /* int, set to 0; no value */
    CLI_TEXT,  /* const char *, the argument itself */
    CLI_INT,   /* int in lo..hi */
    CLI_LONG,  /* long in lo..hi */
    CLI_U64,   /* uint64_t in lo..hi */
    CLI_REAL,  /* double in lo..hi (ends open as .open says); expect names the range */
    CLI_PAIR,  /* "A,B": two doubles, at off and off2; expect is the form, e.g. "CPA,CD0" */
    CLI_CALL   /* call(): anything else */
} cli_kind;

enum { CLI_OPEN_LO = 1, CLI_OPEN_HI = 2 };

/* What a CLI_TEXT option's file is to the run, so that cli_parse checks
 * every command's files alike before any work: standard input at most once,
 * standard output for one result only, no output in place of an input, no
 * two outputs to one file. */
typedef enum {
    CLI_NOT_FILE,
    CLI_FILE_IN,        /* read ("-": standard input) */
    CLI_FILE_OUT,       /* the main result (-o FILE; "-" or none: standard output) */
    CLI_FILE_OUT_EXTRA, /* another output file, beside the main result */
    CLI_DIR_OUT         /* a directory the command writes files into */
} cli_file_role;

/* A custom option: value is the argument (NULL for a flag), opt the name as
 * given. 1 when stored, 0 after printing a usage error. */
typedef int (*cli_option_fn)(const char *cmd, const char *opt, const char *value, void *group);

typedef struct {
    const char *name;    /* "--steps" */
    char short_name;     /* 'o' for -o, or 0 */
    const char *metavar; /* "N"; NULL: a flag, takes no value */
    const char *help;    /* lines separated by '\n'; "{effects}" lists the catalogue */
    cli_kind kind;
    size_t off, off2;    /* the field(s) in the group's struct */
    double lo, hi;       /* range of CLI_INT, CLI_LONG, CLI_U64, CLI_REAL */
    int open;            /* CLI_OPEN_LO | CLI_OPEN_HI: the range excludes that end */
    const char *expect;  /* CLI_REAL: "a chord fraction in [0, 1]"; CLI_PAIR: "CPA,CD0" */
    cli_option_fn call;  /* CLI_CALL */
    size_t given;        /* CLI_GIVEN(T, field): an int set to 1 when given; 0: none */
    const char *def;     /* the default as help prints it; NULL: from the field; "": none */
    const char *alias;   /* another long name with the same meaning, or NULL */
    /* CLI_CALL: writes the default from the group's initial values, or NULL */
    void (*show)(const void *group, char *buf, size_t size);
    cli_file_role file;  /* CLI_TEXT naming a file: its role */
} cli_option;

#define CLI_GIVEN(type, field) (offsetof(type, field) + 1)

typedef struct {
    const char *title; /* the help's heading, e.g. "Subsampling options" */
    const cli_option *opt;
    int n;
    size_t size;             /* of the struct the options fill */
    void (*init)(void *grp); /* its defaults; NULL: all zero */
    size_t slot;             /* where that struct is in the caller's opts, or CLI_OWN */
} cli_group;

#define CLI_OWN ((size_t)-1) /* the command's own options: the struct own of cli_parse */
#define CLI_GROUP(title, table, type, init, slot)                                               \
    {title, table, (int)(sizeof table / sizeof table[0]), sizeof(type), init, slot}
#define CLI_OWN_GROUP(table, type, init) CLI_GROUP("Options", table, type, init, CLI_OWN)

/* A group as a command takes it; skip lists options of the group the
 * command does not take ("--term --no-drag-offset"), or is NULL. */
typedef struct {
    const cli_group *group;
    const char *skip;
} cli_use;

struct cli_opts; /* every shared group's struct, groups.h */

/* A command of the dispatch table (main.c). usage: the synopsis and the
 * description; the help appends the options of every group in uses. run
 * gets the options cli_parse read: the shared groups' in *o, its own group's
 * (the use with slot CLI_OWN; NULL when it has none) in *own; cmd is a copy
 * of name, writable because it is the library's warning context (void *). */
typedef struct {
    const char *name;
    int (*run)(char *cmd, struct cli_opts *o, void *own);
    const char *summary;
    const char *usage;
    const cli_use *uses;
    int n_uses;
    int operands;         /* how many DATA operands it takes: 0, 1 or CLI_OPERANDS_MANY */
    const char *stray;    /* operands == 0: what to say of one, e.g. " (the wingbeat is ...)" */
    const char *needs;    /* DATA is required: what it is, for "missing DATA (...)"; or NULL */
} cli_command;

#define CLI_OPERANDS_MANY (-1) /* any number: cli_parsed's operands */
#define CLI_USES(uses) uses, (int)(sizeof uses / sizeof uses[0])

/* What cli_parse finds besides the groups' fields; the opts struct of
 * cli_parse begins with one. */
typedef struct {
    const char *data; /* the DATA operand, or NULL (the first of many) */
    int quiet;        /* -q, --quiet */
    int argc;         /* the command line cli_parse read, argv[0] the command */
    char **argv;
    char **operands;  /* CLI_OPERANDS_MANY: all of them, in order (within argv) */
    int n_operands;
} cli_parsed;

/* Initialise every group of c to its defaults (the command's own in *own,
 * the shared ones at their slots in *opts, which begins with a cli_parsed),
 * then read argv[1..argc-1]. CLI_OK, or CLI_USAGE after printing the error. */
int cli_parse(const cli_command *c, int argc, char **argv, void *own, void *opts);
/* The size of c's own group's struct (cli_parse's own), 0 when it has none. */
size_t cli_own_size(const cli_command *c);
/* The command's help: usage, then every group's options with defaults. */
void cli_help(const cli_command *c, FILE *out);
/* Text with "{effects}" replaced by the catalogue's names, comma-separated. */
void cli_put_text(FILE *out, const char *text);

/* A constant's text, for a default named in a command's description. */
#define CLI_STR_(x) #x
#define CLI_STR(x) CLI_STR_(x)

/* Numbers of custom options, reported as "OPT: expected ..., got 'S'". */
int cli_parse_int(const char *cmd, const char *opt, const char *s, long lo, long hi, long *out);
int cli_parse_double(const char *cmd, const char *opt, const char *s, double *out);

#endif
