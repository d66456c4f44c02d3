/* The subcommands of bemfit: each lives in its own cmd_*.c file and is
 * listed once, in the dispatch table of main.c. */
#ifndef BEMFIT_COMMANDS_H
#define BEMFIT_COMMANDS_H

int cmd_fit(int argc, char **argv);
int cmd_sums(int argc, char **argv);
int cmd_predict(int argc, char **argv);

extern const char cmd_fit_usage[];
extern const char cmd_sums_usage[];
extern const char cmd_predict_usage[];

#endif
