/* Progress on standard error (progress.h): a line per stage, a counter in
 * place on a terminal, and rate-limited counter lines when standard error is
 * a file or a pipe, so that a long run under nohup or a batch system shows
 * it is alive. */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#include "progress.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

void cli_progress_init(cli_progress *p, const char *cmd, int quiet)
{
    *p = (cli_progress){.cmd = cmd, .stage = "", .tty = isatty(2), .quiet = quiet,
                        .every = CLI_PROGRESS_EVERY};
    const char *e = getenv("BEMFIT_PROGRESS_SECONDS");
    char *end;
    const double v = e ? strtod(e, &end) : 0.0;
    if (e && end != e && *end == '\0' && v >= 0.0) p->every = v;
}

void cli_progress_begin(cli_progress *p, const char *stage, size_t total)
{
    p->stage = stage;
    p->total = total;
    p->dirty = 0;
    p->lines = 0;
    p->start = p->last = now();
}

void cli_progress_stage(cli_progress *p, const char *stage, size_t total)
{
    cli_progress_begin(p, stage, total);
    if (p->quiet) return;
    fprintf(stderr, "bemfit %s: %s\n", p->cmd, stage);
    fflush(stderr);
}

static void counter(const cli_progress *p, size_t done)
{
    fprintf(stderr, "bemfit %s: %s: %zu", p->cmd, p->stage, done);
    if (p->total) fprintf(stderr, " of %zu", p->total);
    fprintf(stderr, " %s", p->unit ? p->unit : "wingbeats");
}

void cli_progress_cb(void *ctx, size_t done)
{
    cli_progress *p = ctx;
    if (p->quiet) return;
    if (p->tty) {
        fputs("\r\033[K", stderr);
        counter(p, done);
        fflush(stderr);
        p->dirty = 1;
        return;
    }
    const double t = now();
    if (t - p->last < p->every) return;
    p->last = t;
    p->lines++;
    counter(p, done);
    fprintf(stderr, " (%.0f s)\n", t - p->start);
    fflush(stderr);
}

void cli_progress_done(cli_progress *p)
{
    if (p->dirty) fputs("\r\033[K", stderr);
    /* A stage that ran long, counted or not, says that it ended. */
    const double t = now() - p->start;
    if (!p->quiet && !p->tty && p->stage && *p->stage && (p->lines || t >= p->every))
        fprintf(stderr, "bemfit %s: %s: done in %.0f s\n", p->cmd, p->stage, t);
    fflush(stderr);
    p->dirty = 0;
    p->lines = 0;
    p->total = 0;
    p->stage = ""; /* a second done says nothing */
}
