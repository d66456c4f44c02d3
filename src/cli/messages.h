/* Messages of the command line (messages.c): everything but results goes to
 * standard error as "bemfit CMD: ...", and the exit codes say what failed. */
#ifndef BEMFIT_CLI_MESSAGES_H
#define BEMFIT_CLI_MESSAGES_H

#include "bemfit/core/error.h"

/* Exit codes (README "Exit codes"). */
enum { CLI_OK = 0, CLI_DATA = 1, CLI_USAGE = 2 };

/* "bemfit CMD: message" on stderr. */
void cli_msg(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* A usage error: message, then "try 'bemfit CMD --help'"; returns CLI_USAGE. */
int cli_usage_error(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* A library error: its message; returns CLI_DATA. */
int cli_fail(const char *cmd, const bem_error *err);
/* The name messages give the data argument DATA: "<stdin>" for "-", as
 * the library's readers name standard input, else DATA as given. */
const char *cli_data_name(const char *data);
/* Warning callback for the library; ctx is the command name. */
void cli_warn(void *ctx, const char *msg);
/* At exit: flush stdout and report a write error (full disk) as CLI_DATA. */
int cli_finish_stdout(const char *cmd, int rc);

#endif
