/* Argument scanning shared by every command: flags, "--name V" and
 * "--name=V" values, the DATA operand, and numbers with their ranges. */
#include <string.h>

#include "bemfit/core/numbers.h"
#include "messages.h"
#include "options.h"

int cli_flag(cli_args *a, const char *name)
{
    if (strcmp(a->argv[a->i], name) != 0) return 0;
    a->i++;
    return 1;
}

int cli_value(cli_args *a, const char *name, const char **value)
{
    const char *arg = a->argv[a->i];
    size_t n = strlen(name);
    if (strncmp(arg, name, n) != 0) return 0;
    if (arg[n] == '=') {
        *value = arg + n + 1;
        a->i++;
        return 1;
    }
    if (arg[n] != '\0') return 0;
    if (a->i + 1 >= a->argc) {
        cli_usage_error(a->cmd, "option '%s' needs a value", name);
        a->bad = 1;
        a->i++;
        return 1;
    }
    *value = a->argv[a->i + 1];
    a->i += 2;
    return 1;
}

int cli_operand(cli_args *a, const char **data)
{
    const char *arg = a->argv[a->i];
    if (arg[0] == '-' && arg[1] != '\0') {
        cli_usage_error(a->cmd, "unknown option '%s'", arg);
        return 0;
    }
    if (*data) {
        cli_usage_error(a->cmd, "more than one DATA file ('%s', '%s')", *data, arg);
        return 0;
    }
    *data = arg;
    a->i++;
    return 1;
}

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

int cli_parse_pair(const char *cmd, const char *opt, const char *form, const char *s, double *a,
                   double *b)
{
    const char *comma = strchr(s, ',');
    char first[64];
    if (!comma || (size_t)(comma - s) >= sizeof first) {
        cli_usage_error(cmd, "%s: expected %s, got '%s'", opt, form, s);
        return 0;
    }
    memcpy(first, s, (size_t)(comma - s));
    first[comma - s] = '\0';
    return cli_parse_double(cmd, opt, first, a) && cli_parse_double(cmd, opt, comma + 1, b);
}
