/* What the user reads on standard error: messages prefixed "bemfit CMD:",
 * usage errors with their --help hint, library errors and warnings, and the
 * final check that standard output reached its destination. */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "messages.h"

void cli_msg(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "bemfit %s: ", cmd);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

int cli_usage_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "bemfit %s: ", cmd);
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\nTry 'bemfit %s --help' for more information.\n", cmd);
    va_end(ap);
    return CLI_USAGE;
}

int cli_fail(const char *cmd, const bem_error *err)
{
    cli_msg(cmd, "%s", err->msg[0] ? err->msg : bem_strerror(err->code));
    return CLI_DATA;
}

const char *cli_data_name(const char *data) { return strcmp(data, "-") ? data : "<stdin>"; }

void cli_warn(void *ctx, const char *msg)
{
    fprintf(stderr, "bemfit %s: warning: %s\n", (const char *)ctx, msg);
}

int cli_finish_stdout(const char *cmd, int rc)
{
    /* fclose too: on some file systems (NFS) a write error shows only there. */
    errno = 0;
    int bad = fflush(stdout) != 0 || ferror(stdout);
    int e = errno;
    if (fclose(stdout) != 0 && !bad) {
        bad = 1;
        e = errno;
    }
    if (!bad || e == EPIPE) return rc;
    cli_msg(cmd, "error writing to standard output%s%s", e ? ": " : "", e ? strerror(e) : "");
    return CLI_DATA;
}
