/* What the analyses of one wingbeat with given or fitted coefficients
 * (hover, polar) share (single.c): their option groups and the run of the
 * wingbeat with its uncertainty. */
#ifndef BEMFIT_CLI_SINGLE_H
#define BEMFIT_CLI_SINGLE_H

#include "bemfit/analysis/hover.h"
#include "bemfit/engine/blade.h"
#include "bemfit/io/wbset.h"
#include "groups.h"

/* The groups, after the command's own. */
#define CLI_SINGLE_USES(own)                                                                    \
    {own, NULL}, {&cli_coef_group, NULL}, {&cli_subsample_group, NULL},                          \
        {&cli_wingbeat_group, NULL}, {&cli_output_group, "--json"}, {&cli_model_group, NULL}

/* The own option of such a command: one more output file (or NULL). */
typedef struct {
    const char *file;
} cli_single_own;

/* Defines cmd_NAME_command (cmd_NAME its function): the own option OPT FILE
 * with its help, then the CLI_SINGLE_USES groups; DATA optional. */
#define CLI_SINGLE_COMMAND(NAME, opt, help, summary, usage)                                     \
    static const cli_option NAME##_table[] = {{opt, 0, "FILE", help, CLI_TEXT,                   \
                                               .off = offsetof(cli_single_own, file),            \
                                               .file = CLI_FILE_OUT_EXTRA}};                     \
    static const cli_group NAME##_group = CLI_OWN_GROUP(NAME##_table, cli_single_own, NULL);     \
    static const cli_use NAME##_uses[] = {CLI_SINGLE_USES(&NAME##_group)};                       \
    const cli_command cmd_##NAME##_command = {#NAME, cmd_##NAME, summary, usage,                 \
                                              CLI_USES(NAME##_uses), 1, NULL, NULL}


typedef struct {
    cli_coef co;          /* resolved: fitted to DATA, or as given */
    bem_wingbeat_set one; /* the wingbeat */
    bem_wing_shape shape;
    bem_engine *eng;
    bem_hover_detail d;   /* the wingbeat in detail */
} cli_single;

/* Resolve the coefficients, load the wingbeat, build the engine and run
 * bem_hover_detail_run with what (BEM_HOVER_SPAN, ...). Prints its errors;
 * CLI_OK or CLI_DATA. Free s with cli_single_free whatever the result. */
int cli_single_run(const char *cmd, const cli_opts *o, int what, cli_single *s);
void cli_single_free(cli_single *s);

#endif
