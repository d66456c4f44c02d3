/* bemfit: blade-element models of insect flight, fitted and interrogated. */
#include <lapacke.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "commands.h"
#include "groups.h"

static const cli_command *const commands[] = {
    &cmd_harmonics_command,
    &cmd_fit_command,
    &cmd_sums_command,
    &cmd_predict_command,
    &cmd_diagnose_command,
    &cmd_compare_command,
    &cmd_terms_command,
    &cmd_subsample_command,
    &cmd_calibrate_command,
    &cmd_ablate_command,
    &cmd_chordscan_command,
    &cmd_converge_command,
    &cmd_hover_command,
    &cmd_polar_command,
    &cmd_plot_command,
    &cmd_report_command,
    &cmd_simulate_command,
    &cmd_power_command,
    &cmd_merge_command,
};
#define N_COMMANDS (sizeof commands / sizeof commands[0])

static const cli_command *find(const char *name)
{
    for (size_t i = 0; i < N_COMMANDS; i++)
        if (strcmp(commands[i]->name, name) == 0) return commands[i];
    return NULL;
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
        fprintf(out, "  %-10s %s\n", commands[i]->name, commands[i]->summary);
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

int cli_run(const cli_command *c, int argc, char **argv, const cli_merged *merged)
{
    cli_opts o = {0};
    char cmd[32];
    snprintf(cmd, sizeof cmd, "%s", c->name);
    const size_t own_size = cli_own_size(c);
    void *own = own_size ? calloc(1, own_size) : NULL;
    if (own_size && !own) {
        cli_msg(c->name, "out of memory");
        return CLI_DATA;
    }
    int rc = CLI_USAGE;
    if (cli_parse(c, argc, argv, own, &o) == CLI_OK) {
        o.merged = merged;
        /* --threads (model options) serves the subsampling's solves too. */
        o.sub.threads = o.mo.opt.threads;
        rc = c->run(cmd, &o, own);
    }
    cli_model_free(&o.model);
    free(own);
    return rc;
}

int main(int argc, char **argv)
{
    /* A closed pipe downstream (bemfit sums big.csv | head) ends the run
     * quietly with the conventional SIGPIPE status, which is the default
     * disposition; make sure an inherited "ignore" does not turn it into
     * write errors. */
    signal(SIGPIPE, SIG_DFL);
    /* A file-size limit (ulimit -f) would kill the run by SIGXFSZ in the
     * middle of a write, leaving temporaries behind; ignored, the write
     * fails with EFBIG, the output is discarded and the run exits 1. */
    signal(SIGXFSZ, SIG_IGN);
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
        const cli_command *c = find(argv[2]);
        if (!c) {
            fprintf(stderr, "bemfit help: unknown command '%s'\n", argv[2]);
            return CLI_USAGE;
        }
        cli_help(c, stdout);
        return cli_finish_stdout(c->name, CLI_OK);
    }
    const cli_command *c = find(arg);
    if (!c) {
        fprintf(stderr, "bemfit: unknown command '%s'\nTry 'bemfit --help'.\n", arg);
        return CLI_USAGE;
    }
    for (int i = 2; i < argc; i++) {
        if (strcmp(argv[i], "--") == 0) break;
        if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
            cli_help(c, stdout);
            return cli_finish_stdout(c->name, CLI_OK);
        }
    }
    /* Directory outputs move into place only when the command succeeded. */
    const int rc = cli_outdirs_finish(c->name, cli_run(c, argc - 1, argv + 1, NULL));
    return cli_finish_stdout(c->name, rc);
}
