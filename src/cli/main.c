/* bemfit: blade-element models of insect flight, fitted and interrogated. */
#include <lapacke.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <zlib.h>

#include "cli.h"
#include "commands.h"

static const cli_command commands[] = {
    {"fit", cmd_fit, "fit C_Pa and C_D0 to a data set (MODEL.md section 7)", cmd_fit_usage, 1},
    {"sums", cmd_sums, "per-wingbeat blade-element sums (the design matrix) as CSV", cmd_sums_usage, 1},
    {"predict", cmd_predict, "force time histories of the hover wingbeat, or per-wingbeat forces",
     cmd_predict_usage, 1},
    {"diagnose", cmd_diagnose, "where the model fails, against what, and which missing effect",
     cmd_diagnose_usage, 1},
    {"compare", cmd_compare, "models side by side: watch the error fall as terms are added",
     cmd_compare_usage, 1},
    {"terms", cmd_terms, "the term catalogue and the variables of user-defined terms",
     cmd_terms_usage, 0},
    {"subsample", cmd_subsample, "robustness: refit on random subsamples of the flight sequences",
     cmd_subsample_usage, 1},
    {"ablate", cmd_ablate, "the ablation table (the paper's table 1)", cmd_ablate_usage, 1},
    {"chordscan", cmd_chordscan, "scan the chordwise reference point, 0 to 100 % (fig. 7)",
     cmd_chordscan_usage, 1},
    {"converge", cmd_converge, "discretisation: mean |F| against elements and steps (fig. S2)",
     cmd_converge_usage, 1},
    {"hover", cmd_hover, "hover time histories with uncertainty bands, spanwise forces (figs 10-11)",
     cmd_hover_usage, 1},
    {"polar", cmd_polar, "fitted C_L, C_D and force direction against alpha (figs 6, 12)",
     cmd_polar_usage, 1},
    {"plot", cmd_plot, "figures of the data and the fit as SVG + CSV (figs 3, 4, 8, 9)",
     cmd_plot_usage, 1},
    {"report", cmd_report, "every analysis on one self-contained HTML page", cmd_report_usage, 1},
    {"simulate", cmd_simulate, "synthetic free-flight data with a known truth and hidden effects",
     cmd_simulate_usage, 1},
    {"power", cmd_power, "power analysis: chance of detecting an effect of a given size",
     cmd_power_usage, 1},
};
#define N_COMMANDS (sizeof commands / sizeof commands[0])

const cli_command *cli_find(const char *name)
{
    for (size_t i = 0; i < N_COMMANDS; i++)
        if (strcmp(commands[i].name, name) == 0) return &commands[i];
    return NULL;
}

void cli_print_help(const cli_command *c, FILE *out)
{
    fputs(c->usage, out);
    if (c->model_opts) {
        fputc('\n', out);
        fputs(cli_model_opts_help, out);
    }
}

static void print_usage(FILE *out)
{
    fprintf(out,
            "Usage: bemfit COMMAND [OPTIONS] [DATA]\n"
            "\n"
            "Fit and interrogate the blade-element model of insect flight of Walker & Taylor\n"
            "(2021, J. R. Soc. Interface 18:20210103). DATA is a wingbeat table or a sums\n"
            "table (plain or gzip); '-' reads standard input.\n"
            "\n"
            "Commands:\n");
    for (size_t i = 0; i < N_COMMANDS; i++)
        fprintf(out, "  %-10s %s\n", commands[i].name, commands[i].summary);
    fprintf(out,
            "  %-10s %s\n"
            "\n"
            "Options:\n"
            "  -h, --help     this help; 'bemfit help COMMAND' or 'bemfit COMMAND --help' for a command\n"
            "  --version      version, with the zlib and LAPACK versions in use\n"
            "\n"
            "Exit status: 0 success, 1 data or numerical error, 2 usage error.\n",
            "help", "help on a command");
}

static void print_version(void)
{
    int major, minor, patch;
    LAPACK_ilaver(&major, &minor, &patch);
    printf("bemfit %s (zlib %s, LAPACK %d.%d.%d)\n", BEMFIT_VERSION, zlibVersion(), major, minor,
           patch);
}

int main(int argc, char **argv)
{
    /* A closed pipe downstream (bemfit sums big.csv | head) ends the run
     * quietly with the conventional SIGPIPE status, which is the default
     * disposition; make sure an inherited "ignore" does not turn it into
     * write errors. */
    signal(SIGPIPE, SIG_DFL);
    if (argc < 2) {
        print_usage(stderr);
        return CLI_USAGE;
    }
    const char *arg = argv[1];
    if (strcmp(arg, "-h") == 0 || strcmp(arg, "--help") == 0) {
        print_usage(stdout);
        return cli_finish_stdout("help", CLI_OK);
    }
    if (strcmp(arg, "--version") == 0) {
        print_version();
        return cli_finish_stdout("version", CLI_OK);
    }
    if (strcmp(arg, "help") == 0) {
        if (argc < 3) {
            print_usage(stdout);
            return cli_finish_stdout("help", CLI_OK);
        }
        const cli_command *c = cli_find(argv[2]);
        if (!c) {
            fprintf(stderr, "bemfit help: unknown command '%s'\n", argv[2]);
            return CLI_USAGE;
        }
        cli_print_help(c, stdout);
        return cli_finish_stdout(c->name, CLI_OK);
    }
    const cli_command *c = cli_find(arg);
    if (!c) {
        fprintf(stderr, "bemfit: unknown command '%s'\nTry 'bemfit --help'.\n", arg);
        return CLI_USAGE;
    }
    for (int i = 2; i < argc; i++) {
        if (strcmp(argv[i], "--") == 0) break;
        if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
            cli_print_help(c, stdout);
            return cli_finish_stdout(c->name, CLI_OK);
        }
    }
    return cli_finish_stdout(c->name, c->run(argc - 1, argv + 1));
}
