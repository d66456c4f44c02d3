/* Argument scanning (options.c). */
#ifndef BEMFIT_CLI_OPTIONS_H
#define BEMFIT_CLI_OPTIONS_H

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

#endif
