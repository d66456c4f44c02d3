/* Progress on standard error (progress.c): every long command reports
 * through this one module, so that none is silent for minutes. */
#ifndef BEMFIT_CLI_PROGRESS_H
#define BEMFIT_CLI_PROGRESS_H

#include <stddef.h>

/* A line when a stage starts; under it, on a terminal, a counter rewritten
 * in place; elsewhere (a log file, a pipe) a line at most every
 * CLI_PROGRESS_EVERY seconds (the environment's BEMFIT_PROGRESS_SECONDS, if
 * set), and one when a stage that printed one, or ran that long, ends.
 * quiet (-q) silences all of it. */
#define CLI_PROGRESS_EVERY 10.0

typedef struct {
    const char *cmd;
    const char *stage;
    size_t total; /* of the counter, or 0 when unknown */
    int tty, quiet;
    int dirty;    /* a counter is on the terminal */
    int lines;    /* counter lines printed in this stage (not a terminal) */
    double start, last, every;
    const char *unit; /* what is counted ("wingbeats" when NULL) */
} cli_progress;

/* Ready to report for cmd: tty from standard error, nothing printed yet. */
void cli_progress_init(cli_progress *p, const char *cmd, int quiet);
void cli_progress_stage(cli_progress *p, const char *stage, size_t total);
/* A stage without its opening line (reading the data, which every command
 * does): lines only if it runs longer than CLI_PROGRESS_EVERY. */
void cli_progress_begin(cli_progress *p, const char *stage, size_t total);
void cli_progress_cb(void *ctx, size_t done); /* a bem_progress_fn; ctx: cli_progress */
void cli_progress_done(cli_progress *p);

#endif
