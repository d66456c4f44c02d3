/*
 * Shared pieces of the bemfit command line: argument parsing, messages,
 * exit codes, safe output files and CSV/JSON formatting. Only the front end
 * prints; the library reports through bem_error and callbacks.
 */
#ifndef BEMFIT_CLI_H
#define BEMFIT_CLI_H

#include <stdio.h>

#include "bemfit/core/error.h"
#include "bemfit/engine/blade.h"
#include "bemfit/engine/terms.h"
#include "bemfit/fit/design.h"
#include "bemfit/io/dataset.h"
#include "bemfit/kin/wing.h"

/* Exit codes (README "Exit codes"). */
enum { CLI_OK = 0, CLI_DATA = 1, CLI_USAGE = 2 };

typedef struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
    const char *usage; /* full help text */
    int model_opts;    /* the command takes the shared model options */
} cli_command;

const cli_command *cli_find(const char *name);
void cli_print_help(const cli_command *c, FILE *out);

/* "bemfit CMD: message" on stderr. */
void cli_msg(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* A usage error: message, then "try 'bemfit CMD --help'"; returns CLI_USAGE. */
int cli_usage_error(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* A library error: its message; returns CLI_DATA. */
int cli_fail(const char *cmd, const bem_error *err);
/* Warning callback for the library; ctx is the command name. */
void cli_warn(void *ctx, const char *msg);

/* Argument scanning. cli_flag matches "--name"; cli_value matches "--name V"
 * and "--name=V" and stores V; both advance *i past what they consumed. A
 * missing value is reported and sets *bad. */
typedef struct {
    int argc;
    char **argv;
    int i;
    const char *cmd;
    int bad;
} cli_args;

int cli_flag(cli_args *a, const char *name);
int cli_value(cli_args *a, const char *name, const char **value);
/* The argument at a->i when no option matched it: an unknown option is a
 * usage error, else it is the single DATA operand. 1 when consumed, 0 after
 * printing the usage error. */
int cli_operand(cli_args *a, const char **data);
int cli_parse_int(const char *cmd, const char *opt, const char *s, long lo, long hi, long *out);
int cli_parse_double(const char *cmd, const char *opt, const char *s, double *out);
/* Two numbers "A,B"; form describes them for the message, e.g.
 * "CPA,CD0 (e.g. 2.7,0.15)". */
int cli_parse_pair(const char *cmd, const char *opt, const char *form, const char *s, double *a,
                   double *b);
#define CLI_COEF_FORM "CPA,CD0 (e.g. 2.7,0.15)"
#define CLI_SD_FORM "SD_PA,SD_D0 (e.g. 0.04,0.07)"

/* Options shared by every command that evaluates the blade-element model. */
typedef struct {
    bem_options opt;
    const char *wing; /* NULL: built-in Eristalis shape */
    int any;          /* 1 once any of them was given */
} cli_model_opts;

void cli_model_opts_init(cli_model_opts *m);
/* Try to consume one model option at a->i; 1 if consumed, 0 if not, -1 on a bad value. */
int cli_model_opts_parse(cli_args *a, cli_model_opts *m);
extern const char cli_model_opts_help[];
/* Load the wing of --wing, or the built-in one; 0 after printing the error. */
int cli_wing_shape(const char *cmd, const cli_model_opts *m, bem_wing_shape *shape);
/* Load the wing and build an engine; NULL after printing the error. */
bem_engine *cli_engine(const char *cmd, const cli_model_opts *m, bem_wing_shape *shape);

/* Output that never leaves a half-written file: a path other than "-" is
 * written to a temporary file in the same directory and renamed on
 * cli_out_close(ok = 1); with ok = 0, or when a signal ends the run, the
 * temporary is removed. Devices and FIFOs (/dev/stdout) are written
 * directly. cli_out_close reports write errors (a full disk) and returns 0. */
typedef struct {
    FILE *fp;
    char *path;
    char *tmp;
} cli_out;

int cli_out_open(const char *cmd, const char *path, cli_out *o);
int cli_out_close(const char *cmd, cli_out *o, int ok);
/* 1 when a and b name the same existing regular file, so that an output
 * would replace an input ("-" and NULL never match). */
int cli_same_file(const char *a, const char *b);

/* CSV output: numbers that read back exactly, text quoted when needed. */
void cli_csv_num(FILE *fp, double v);
void cli_csv_text(FILE *fp, const char *s);

/* Minimal JSON writer with correct escaping; NaN and infinities become null. */
typedef struct {
    FILE *fp;
    int depth;
    int first[32];
    char closer[32];
} cli_json;

void cli_json_begin(cli_json *j, FILE *fp);
void cli_json_end(cli_json *j);
void cli_json_object(cli_json *j, const char *key); /* key NULL inside arrays */
void cli_json_array(cli_json *j, const char *key);
void cli_json_close(cli_json *j);
void cli_json_num(cli_json *j, const char *key, double v);
void cli_json_int(cli_json *j, const char *key, long v);
void cli_json_bool(cli_json *j, const char *key, int v);
void cli_json_str(cli_json *j, const char *key, const char *v);

/* Per-wingbeat forces of a data set for a model and its coefficients (fitted
 * or given): ids, measured, model and residual force in lab and body axes
 * (mN), then the carried-through columns. */
void cli_write_wingbeat_forces(FILE *fp, const bem_dataset *ds, const bem_design *d,
                               const bem_design_model *m, const bem_design_fit *fit);

/* Terms given on the command line (--term), and the catalogue. */
typedef struct {
    bem_term t[BEM_MAX_EXTRA];
    const char *names[BEM_MAX_EXTRA];
    int n;
} cli_terms;

/* Parse and add one --term; 0 after printing a usage error. */
int cli_terms_add(const char *cmd, cli_terms *ts, const char *spec);
/* Add every catalogue effect that is not there yet. */
void cli_terms_add_catalogue(cli_terms *ts);
void cli_terms_free(cli_terms *ts);

/* Load DATA with an engine carrying the terms, and the design over it
 * (*terms_buf to be freed by the caller). Prints errors; CLI_OK or CLI_DATA. */
int cli_load_design(const char *cmd, const char *data, const cli_model_opts *mo,
                    const cli_terms *ts, int quiet, bem_dataset *ds, bem_design *d,
                    double **terms_buf);

/* At exit: flush stdout and report a write error (full disk) as CLI_DATA. */
int cli_finish_stdout(const char *cmd, int rc);

#endif
