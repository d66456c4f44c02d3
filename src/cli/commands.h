/* The subcommands of bemfit: each lives in its own cmd_*.c file and is
 * listed once, in the dispatch table of main.c. */
#ifndef BEMFIT_COMMANDS_H
#define BEMFIT_COMMANDS_H

int cmd_fit(int argc, char **argv);
int cmd_sums(int argc, char **argv);
int cmd_predict(int argc, char **argv);
int cmd_diagnose(int argc, char **argv);
int cmd_compare(int argc, char **argv);
int cmd_terms(int argc, char **argv);
int cmd_subsample(int argc, char **argv);
int cmd_ablate(int argc, char **argv);
int cmd_chordscan(int argc, char **argv);
int cmd_converge(int argc, char **argv);
int cmd_hover(int argc, char **argv);
int cmd_polar(int argc, char **argv);
int cmd_plot(int argc, char **argv);
int cmd_report(int argc, char **argv);
int cmd_simulate(int argc, char **argv);
int cmd_power(int argc, char **argv);

extern const char cmd_fit_usage[];
extern const char cmd_sums_usage[];
extern const char cmd_predict_usage[];
extern const char cmd_diagnose_usage[];
extern const char cmd_compare_usage[];
extern const char cmd_terms_usage[];
extern const char cmd_subsample_usage[];
extern const char cmd_ablate_usage[];
extern const char cmd_chordscan_usage[];
extern const char cmd_converge_usage[];
extern const char cmd_hover_usage[];
extern const char cmd_polar_usage[];
extern const char cmd_plot_usage[];
extern const char cmd_report_usage[];
extern const char cmd_simulate_usage[];
extern const char cmd_power_usage[];

#endif
