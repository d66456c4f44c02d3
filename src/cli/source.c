/* The data argument of a command (source.h). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "messages.h"
#include "outfile.h"
#include "source.h"

/* Standard input, a FIFO or a process substitution copied to a temporary
 * file: NULL after printing why not. */
static char *spool(const char *cmd, const char *data)
{
    const char *dir = getenv("TMPDIR");
    char *path = malloc(4096);
    if (!path) {
        cli_msg(cmd, "out of memory");
        return NULL;
    }
    const char *where = dir && *dir ? dir : "/tmp";
    snprintf(path, 4096, "%s/bemfit-stdin-XXXXXX", where);
    int fd = mkstemp(path);
    if (fd < 0) {
        cli_msg(cmd, "cannot create a temporary file in %s%s to copy %s into: %s", where,
                dir && *dir ? " (TMPDIR)" : "", cli_data_name(data), strerror(errno));
        free(path);
        return NULL;
    }
    cli_temp_track(path); /* Ctrl-C while a long analysis runs must not leave it */
    FILE *fp = fdopen(fd, "wb");
    const int is_stdin = strcmp(data, "-") == 0;
    FILE *in = is_stdin ? stdin : fopen(data, "rb");
    char buf[65536];
    size_t n;
    int ok = fp != NULL && in != NULL;
    while (ok && (n = fread(buf, 1, sizeof buf, in)) > 0) ok = fwrite(buf, 1, n, fp) == n;
    if (in && ferror(in)) ok = 0;
    if (in && !is_stdin) fclose(in);
    if (fp ? fclose(fp) != 0 : close(fd) != 0) ok = 0;
    if (!ok) {
        cli_msg(cmd, "cannot copy %s to %s: %s", cli_data_name(data), path, strerror(errno));
        cli_temp_forget(path);
        unlink(path);
        free(path);
        return NULL;
    }
    return path;
}

void cli_source_once(const char *cmd, const char *data, cli_source *src)
{
    memset(src, 0, sizeof *src);
    snprintf(src->cmd, sizeof src->cmd, "%s", cmd);
    src->path = data;
    src->name = cli_data_name(data);
}

int cli_source_open(const char *cmd, const char *data, int twice, cli_source *src)
{
    cli_source_once(cmd, data, src);
    if (twice && !cli_regular_file(data)) {
        if (!(src->copy = spool(cmd, data))) return CLI_DATA;
        src->path = src->copy;
    }
    return CLI_OK;
}

void cli_source_close(cli_source *src)
{
    if (src->copy) {
        cli_temp_forget(src->copy);
        unlink(src->copy);
        free(src->copy);
    }
    memset(src, 0, sizeof *src);
}

void cli_source_rename(const cli_source *src, char *msg, size_t size)
{
    if (!src->copy) return;
    const size_t lp = strlen(src->copy), ln = strlen(src->name);
    char out[BEM_ERROR_MSG_MAX];
    size_t o = 0;
    for (const char *m = msg; *m && o + 1 < sizeof out;) {
        if (strncmp(m, src->copy, lp) == 0 && o + ln < sizeof out) {
            memcpy(out + o, src->name, ln);
            o += ln, m += lp;
        } else {
            out[o++] = *m++;
        }
    }
    out[o] = '\0';
    snprintf(msg, size, "%s", out);
}

void cli_source_warn(void *ctx, const char *msg)
{
    cli_source *src = ctx;
    char buf[BEM_ERROR_MSG_MAX];
    snprintf(buf, sizeof buf, "%s", msg);
    cli_source_rename(src, buf, sizeof buf);
    cli_warn(src->cmd, buf);
}

int cli_source_fail(const cli_source *src, bem_error *err)
{
    cli_source_rename(src, err->msg, sizeof err->msg);
    return cli_fail(src->cmd, err);
}
