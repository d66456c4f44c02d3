/* Output files written atomically (outfile.c). */
#ifndef BEMFIT_CLI_OUTFILE_H
#define BEMFIT_CLI_OUTFILE_H

#include <stdio.h>

#include "bemfit/core/error.h"
#include "bemfit/io/table_write.h"

/* Output that never leaves a half-written file: a path other than "-" is
 * written to a temporary file in the same directory and renamed on
 * cli_out_close(ok = 1); with ok = 0, or when a signal ends the run, the
 * temporary is removed. Devices and FIFOs (/dev/stdout) are written
 * directly. cli_out_close reports write errors (a full disk) and returns 0.
 * cli_out_open refuses a write-protected file (as cp does for a user) and
 * an input of the run (cli_check_files). */
typedef struct {
    FILE *fp;
    char *path;
    char *tmp;
} cli_out;

int cli_out_open(const char *cmd, const char *path, cli_out *o);
int cli_out_close(const char *cmd, cli_out *o, int ok);
/* 1 when a and b name the same existing regular file, so that an output
 * would replace an input ("-" and NULL never match). */
int cli_same_file(const char *a, const char *b);

/* A table a library function writes through a bem_write_fn (produce(ctx,
 * write, write_ctx, err)), to path ("-": standard output) atomically, gzip
 * (level 1) when path ends in .gz. 0 after printing the error (a write
 * error names what, the library's message everything else). */
typedef bem_status (*cli_produce_fn)(const void *ctx, bem_write_fn write, void *write_ctx,
                                     bem_error *err);
int cli_write_produced(const char *cmd, const char *path, cli_produce_fn produce, const void *ctx);

/* A file a command names on its command line, and what it is to the run
 * (options.h, cli_file_role; DATA is an input). */
typedef struct {
    const char *path;
    const char *what; /* "DATA", "--wing", ... */
    int role;         /* cli_file_role */
} cli_file;

/* Before any work: standard input named at most once; standard output for
 * at most one result (main_stdout: the main result goes there); no output
 * that is an input (symbolic and hard links, ./ and ../ included); no two
 * outputs to one file. CLI_OK, or CLI_USAGE after the usage error. The
 * inputs are remembered, so that cli_out_open also refuses to replace one
 * under any name (a file a command writes into a directory). */
int cli_check_files(const char *cmd, const cli_file *f, int n, int main_stdout);

/* The inputs cli_check_files remembered, in command-line order (DATA
 * first): their number, and *paths. */
int cli_input_files(const char *const **paths);

/* A directory output (plot --svg DIR, report -o DIR, diagnose --csv DIR):
 * staged in DIR.tmpXXXXXX beside DIR, into which every cli_out_open of a
 * DIR/NAME then writes, its target checked at that moment (a directory in
 * the way, an input, a write-protected file). cli_outdirs_finish, when the
 * command is done, moves the files into DIR if it succeeded (rc 0), or
 * removes the stage, so that a run that fails half-way leaves DIR as it was.
 * 1, or 0 after printing the error. */
int cli_outdir(const char *cmd, const char *dir);
/* The command's exit status rc, or 1 if moving the files in failed. */
int cli_outdirs_finish(const char *cmd, int rc);

/* 1 when path is a regular file that can be read twice (not "-", a FIFO,
 * a process substitution or a device). */
int cli_regular_file(const char *path);
/* A temporary file of the run, removed by a signal that ends it until
 * cli_temp_forget; otherwise removing it is the caller's. */
void cli_temp_track(char *path);
void cli_temp_forget(const char *path);

#endif
