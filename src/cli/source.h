/* The data argument of a command (source.c): the file its readers open and
 * the name its messages give. A command that reads its data twice (the sums,
 * then the kinematics or the covariates of the same rows) needs a file that
 * can be read again, so standard input and pipes are copied to a temporary
 * file that lives until cli_source_close; messages name the data as the
 * user gave it, never the copy. */
#ifndef BEMFIT_CLI_SOURCE_H
#define BEMFIT_CLI_SOURCE_H

#include "bemfit/core/error.h"

typedef struct {
    const char *path; /* what the readers open: the argument, or the copy */
    const char *name; /* what messages say: the argument, "<stdin>" for "-" */
    char *copy;       /* the spooled copy (owned, removed on close), or NULL */
    char cmd[64];     /* the command the warnings name */
} cli_source;

/* DATA as the source of CMD, to be read once as it is: no copy, so
 * nothing to close. */
void cli_source_once(const char *cmd, const char *data, cli_source *src);
/* DATA as the source of CMD; twice: spool it unless it is a regular file.
 * Prints its own error; CLI_OK or CLI_DATA. */
int cli_source_open(const char *cmd, const char *data, int twice, cli_source *src);
/* Removes the copy, if any. */
void cli_source_close(cli_source *src);
/* MSG with the copy's path replaced by the data's name. */
void cli_source_rename(const cli_source *src, char *msg, size_t size);
/* Warning callback for the library; ctx is a cli_source. */
void cli_source_warn(void *ctx, const char *msg);
/* cli_fail of an error whose message may name the copy. */
int cli_source_fail(const cli_source *src, bem_error *err);

#endif
