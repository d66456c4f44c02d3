/* The subcommands of bemfit: each lives in its own cmd_*.c file, which
 * defines its entry of the dispatch table (name, summary, help, option
 * groups); main.c lists them once, parses a command's options from its
 * groups and runs it on the result (cli_command.run). */
#ifndef BEMFIT_COMMANDS_H
#define BEMFIT_COMMANDS_H

#include "options.h"
#include "shard.h"

int cmd_fit(char *cmd, struct cli_opts *o, void *own);
int cmd_sums(char *cmd, struct cli_opts *o, void *own);
int cmd_predict(char *cmd, struct cli_opts *o, void *own);
int cmd_diagnose(char *cmd, struct cli_opts *o, void *own);
int cmd_compare(char *cmd, struct cli_opts *o, void *own);
int cmd_terms(char *cmd, struct cli_opts *o, void *own);
int cmd_subsample(char *cmd, struct cli_opts *o, void *own);
int cmd_ablate(char *cmd, struct cli_opts *o, void *own);
int cmd_chordscan(char *cmd, struct cli_opts *o, void *own);
int cmd_converge(char *cmd, struct cli_opts *o, void *own);
int cmd_hover(char *cmd, struct cli_opts *o, void *own);
int cmd_polar(char *cmd, struct cli_opts *o, void *own);
int cmd_plot(char *cmd, struct cli_opts *o, void *own);
int cmd_report(char *cmd, struct cli_opts *o, void *own);
int cmd_simulate(char *cmd, struct cli_opts *o, void *own);
int cmd_power(char *cmd, struct cli_opts *o, void *own);
int cmd_harmonics(char *cmd, struct cli_opts *o, void *own);
int cmd_calibrate(char *cmd, struct cli_opts *o, void *own);
int cmd_merge(char *cmd, struct cli_opts *o, void *own);

/* Parse c's options from its groups (argv[0] is the command), run it on
 * them with merged (NULL, or the records of a sharded run that merge
 * re-runs it on, shard.h), then free what parsing allocated. main.c. */
int cli_run(const cli_command *c, int argc, char **argv, const cli_merged *merged);

extern const cli_command cmd_fit_command;
extern const cli_command cmd_harmonics_command;
extern const cli_command cmd_sums_command;
extern const cli_command cmd_predict_command;
extern const cli_command cmd_diagnose_command;
extern const cli_command cmd_compare_command;
extern const cli_command cmd_terms_command;
extern const cli_command cmd_subsample_command;
extern const cli_command cmd_ablate_command;
extern const cli_command cmd_chordscan_command;
extern const cli_command cmd_converge_command;
extern const cli_command cmd_hover_command;
extern const cli_command cmd_polar_command;
extern const cli_command cmd_plot_command;
extern const cli_command cmd_report_command;
extern const cli_command cmd_simulate_command;
extern const cli_command cmd_power_command;
extern const cli_command cmd_calibrate_command;
extern const cli_command cmd_merge_command;

#endif
