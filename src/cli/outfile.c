/* Outputs that never leave a half-written file: temporaries renamed into
 * place, removed on failure or on a fatal signal; the check that an output
 * would not replace an input. */
/* realpath (X/Open) for replacing the file a symbolic link names. */
#define _XOPEN_SOURCE 700

#include <errno.h>
#include <stdarg.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "bemfit/core/quote.h"
#include "messages.h"
#include "options.h"
#include "outfile.h"

/* Temporaries of outputs in progress, and the run's own (cli_temp_track).
 * A signal that ends the run (Ctrl-C, kill, a closed pipe downstream)
 * removes them before the default action; SIGKILL cannot be caught, and
 * then a stray temporary is left, never a half-written target. */
#define MAX_PENDING 8
static char *volatile pending[MAX_PENDING];

/* Directory outputs staged beside their target (cli_outdir): the files
 * written into the stage so far, removed with it on failure or a signal. */
#define MAX_STAGED 4
typedef struct {
    char *dir;     /* as the command names it */
    char *stage;   /* DIR.tmpXXXXXX beside it */
    int fresh;     /* DIR did not exist: the stage becomes it */
    char **files;  /* full paths in the stage */
    size_t n, cap;
} staged_dir;
static staged_dir staged[MAX_STAGED];
static volatile int n_staged;

static void on_fatal_signal(int sig)
{
    for (int i = 0; i < MAX_PENDING; i++)
        if (pending[i]) unlink(pending[i]);
    for (int k = 0; k < n_staged; k++) {
        for (size_t i = 0; i < staged[k].n; i++) unlink(staged[k].files[i]);
        if (staged[k].stage) rmdir(staged[k].stage);
    }
    signal(sig, SIG_DFL);
    raise(sig);
}

/* "NAME: what" with the file name escaped (a newline or ESC in a name must
 * not break the one-line message or the terminal). */
#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
static void file_msg(const char *cmd, const char *path, const char *fmt, ...)
{
    char what[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    char *q = bem_quote_name(path);
    cli_msg(cmd, "%s: %s", q ? q : path, what);
    free(q);
}

static void install_handlers(void)
{
    static int installed;
    if (!installed) {
        installed = 1;
        const int sigs[] = {SIGINT, SIGTERM, SIGHUP, SIGPIPE};
        for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++) {
            struct sigaction old, sa;
            memset(&sa, 0, sizeof sa);
            sa.sa_handler = on_fatal_signal;
            sigemptyset(&sa.sa_mask);
            /* A signal ignored by whoever started us (nohup, `&`) stays ignored. */
            if (sigaction(sigs[i], NULL, &old) == 0 && old.sa_handler != SIG_IGN)
                sigaction(sigs[i], &sa, NULL);
        }
    }
}

void cli_temp_track(char *tmp)
{
    install_handlers();
    for (int i = 0; i < MAX_PENDING; i++)
        if (!pending[i]) {
            pending[i] = tmp;
            return;
        }
}

void cli_temp_forget(const char *tmp)
{
    for (int i = 0; i < MAX_PENDING; i++)
        if (pending[i] == tmp) pending[i] = NULL;
}

int cli_same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    if (!a || !b || strcmp(a, "-") == 0 || strcmp(b, "-") == 0) return 0;
    return stat(a, &sa) == 0 && stat(b, &sb) == 0 && S_ISREG(sa.st_mode) &&
           sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

int cli_regular_file(const char *path)
{
    struct stat st;
    return strcmp(path, "-") != 0 && stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* Where a path's file is or would be: the file itself when it exists (links
 * followed), else its directory and its last component. */
typedef struct {
    dev_t dev;
    ino_t ino;
    int exists;
    const char *base;
    size_t base_len;
} file_key;

static int key_of(const char *path, file_key *k)
{
    struct stat st;
    memset(k, 0, sizeof *k);
    if (stat(path, &st) == 0) {
        k->dev = st.st_dev, k->ino = st.st_ino, k->exists = 1;
        return 1;
    }
    const char *slash = strrchr(path, '/');
    k->base = slash ? slash + 1 : path;
    k->base_len = strlen(k->base);
    char dir[4096];
    const size_t n = slash ? (size_t)(slash - path) : 0;
    if (n >= sizeof dir) return 0;
    if (slash) memcpy(dir, path, n);
    snprintf(dir + n, sizeof dir - n, "%s", slash ? (n ? "" : "/") : ".");
    if (stat(dir, &st) != 0) return 0;
    k->dev = st.st_dev, k->ino = st.st_ino;
    return 1;
}

static int same_key(const file_key *a, const file_key *b)
{
    return a->exists == b->exists && a->dev == b->dev && a->ino == b->ino &&
           (a->exists || (a->base_len == b->base_len && memcmp(a->base, b->base, a->base_len) == 0));
}

/* The inputs of the run, for cli_out_open. */
#define MAX_INPUTS 8
static const char *inputs[MAX_INPUTS];

static int is_input(const char *path, const char **which)
{
    for (int i = 0; i < MAX_INPUTS && inputs[i]; i++)
        if (cli_same_file(path, inputs[i])) {
            *which = inputs[i];
            return 1;
        }
    return 0;
}

int cli_input_files(const char *const **paths)
{
    int n = 0;
    while (n < MAX_INPUTS && inputs[n]) n++;
    *paths = inputs;
    return n;
}

int cli_check_files(const char *cmd, const cli_file *f, int n, int main_stdout)
{
    const cli_file *in_stdin = NULL, *out_stdout = NULL;
    int n_in = 0;
    memset(inputs, 0, sizeof inputs); /* merge parses a second command line */
    for (int i = 0; i < n; i++) {
        const cli_file *a = &f[i];
        const int in = a->role == CLI_FILE_IN, dash = strcmp(a->path, "-") == 0;
        if (in && n_in < MAX_INPUTS) inputs[n_in++] = a->path;
        if (dash && in) {
            if (in_stdin)
                return cli_usage_error(cmd, "%s and %s both read standard input, which can be "
                                            "read only once: give one of them a file",
                                       in_stdin->what, a->what);
            in_stdin = a;
        }
        if (dash && a->role == CLI_FILE_OUT_EXTRA) {
            if (main_stdout || out_stdout)
                return cli_usage_error(cmd, "%s -: standard output already carries %s; give "
                                            "%s a file",
                                       a->what, out_stdout ? out_stdout->what : "the results",
                                       a->what);
            out_stdout = a;
        }
        if (dash || in || a->role == CLI_DIR_OUT) continue;
        for (int j = 0; j < n; j++) {
            const cli_file *b = &f[j];
            if (j == i || strcmp(b->path, "-") == 0 || b->role == CLI_DIR_OUT) continue;
            if (b->role == CLI_FILE_IN && cli_same_file(a->path, b->path)) {
                char qa[BEM_QUOTE_MAX];
                return cli_usage_error(cmd, "%s '%s' is an input file (%s); it would be replaced", a->what,
                                       bem_quote(a->path, strlen(a->path), qa), b->what);
            }
            file_key ka, kb;
            if (j > i && b->role != CLI_FILE_IN && key_of(a->path, &ka) && key_of(b->path, &kb) &&
                same_key(&ka, &kb)) {
                char qa[BEM_QUOTE_MAX];
                return cli_usage_error(cmd, "%s and %s name the same file '%s': one would replace "
                                            "the other",
                                       a->what, b->what, bem_quote(a->path, strlen(a->path), qa));
            }
        }
    }
    return CLI_OK;
}

/* What refuses path as an output: a directory, an input of the run, a
 * write-protected file. 1 when it may be written; *st, *exists: its stat. */
static int target_ok(const char *cmd, const char *path, struct stat *st, int *exists)
{
    *exists = stat(path, st) == 0;
    if (*exists && S_ISDIR(st->st_mode)) {
        file_msg(cmd, path, "is a directory, expected an output file name");
        return 0;
    }
    const char *input;
    if (*exists && is_input(path, &input)) {
        file_msg(cmd, path, "is the input '%s' of this run; not replaced", input);
        return 0;
    }
    /* cp refuses a file its user may not write; the rename below would
     * replace it anyway (even root should not silently undo a chmod a-w). */
    if (*exists && S_ISREG(st->st_mode) &&
        ((st->st_mode & (S_IWUSR | S_IWGRP | S_IWOTH)) == 0 || access(path, W_OK) != 0)) {
        file_msg(cmd, path, "write-protected file, not replaced");
        return 0;
    }
    return 1;
}

/* The staged directory path is a file of ("DIR/NAME", NAME without '/'), or NULL. */
static staged_dir *stage_of(const char *path)
{
    for (int k = 0; k < n_staged; k++) {
        const size_t n = strlen(staged[k].dir);
        if (strncmp(path, staged[k].dir, n) == 0 && path[n] == '/' && path[n + 1] &&
            !strchr(path + n + 1, '/'))
            return &staged[k];
    }
    return NULL;
}

static int open_file(const char *cmd, const char *path, cli_out *o);

/* DIR/NAME of a staged directory: the target checked now, so that a
 * refusal comes before anything moves; the file written into the stage. */
static int open_staged(const char *cmd, staged_dir *sd, const char *path, cli_out *o)
{
    struct stat st;
    int exists;
    if (!target_ok(cmd, path, &st, &exists)) return 0;
    const char *name = path + strlen(sd->dir) + 1;
    const size_t n = strlen(sd->stage) + strlen(name) + 2;
    char *in_stage = malloc(n);
    if (in_stage && sd->n == sd->cap) {
        const size_t cap = sd->cap ? 2 * sd->cap : 16;
        char **f = realloc(sd->files, cap * sizeof *f);
        if (f) {
            sd->files = f;
            sd->cap = cap;
        } else {
            free(in_stage);
            in_stage = NULL;
        }
    }
    if (!in_stage) {
        cli_msg(cmd, "out of memory");
        return 0;
    }
    snprintf(in_stage, n, "%s/%s", sd->stage, name);
    if (!open_file(cmd, in_stage, o)) {
        free(in_stage);
        return 0;
    }
    size_t k = 0;
    while (k < sd->n && strcmp(sd->files[k], in_stage) != 0) k++;
    if (k == sd->n) sd->files[sd->n++] = in_stage;
    else free(in_stage);
    return 1;
}

int cli_out_open(const char *cmd, const char *path, cli_out *o)
{
    memset(o, 0, sizeof *o);
    if (strcmp(path, "-") == 0) {
        o->fp = stdout;
        return 1;
    }
    staged_dir *sd = stage_of(path);
    return sd ? open_staged(cmd, sd, path, o) : open_file(cmd, path, o);
}

static int open_file(const char *cmd, const char *path, cli_out *o)
{
    struct stat st;
    int exists;
    if (!target_ok(cmd, path, &st, &exists)) return 0;
    o->path = strdup(path);
    if (!o->path) {
        cli_msg(cmd, "out of memory");
        return 0;
    }
    if (exists && !S_ISREG(st.st_mode)) {
        /* A device, FIFO or /dev/stdout: there is no file to replace, and a
         * rename would put a regular file in place of the device node. */
        o->fp = fopen(path, "w");
        if (!o->fp) {
            file_msg(cmd, path, "cannot write: %s", strerror(errno));
            free(o->path);
            o->path = NULL;
            return 0;
        }
        return 1;
    }
    /* Replace the file a symbolic link points to, not the link. */
    char *real = exists ? realpath(path, NULL) : NULL;
    const char *target = real ? real : path;
    size_t n = strlen(target);
    o->tmp = malloc(n + 16);
    if (!o->tmp) {
        free(real);
        free(o->path);
        o->path = NULL;
        cli_msg(cmd, "out of memory");
        return 0;
    }
    /* Temporary beside the target, so that rename is atomic (same file system). */
    snprintf(o->tmp, n + 16, "%s.tmpXXXXXX", target);
    if (real) {
        free(o->path);
        o->path = real;
    }
    int fd = mkstemp(o->tmp);
    if (fd < 0) {
        file_msg(cmd, path, "cannot create output file: %s", strerror(errno));
        goto fail;
    }
    cli_temp_track(o->tmp);
    /* mkstemp makes the file 0600; give the result the mode a new file would
     * get, or keep that of the file it replaces. */
    mode_t mask = umask(0);
    umask(mask);
    if (fchmod(fd, exists ? st.st_mode & 07777 : 0666 & ~mask) != 0 ||
        !(o->fp = fdopen(fd, "w"))) {
        file_msg(cmd, path, "cannot write: %s", strerror(errno));
        close(fd);
        cli_temp_forget(o->tmp);
        unlink(o->tmp);
        goto fail;
    }
    return 1;
fail:
    free(o->path);
    free(o->tmp);
    o->path = o->tmp = NULL;
    return 0;
}

int cli_out_close(const char *cmd, cli_out *o, int ok)
{
    if (o->fp == stdout || !o->fp) return ok;
    /* A write error is reported even after another error, so that a failed
     * run always says what happened to its output. */
    int werr = fflush(o->fp) != 0 || ferror(o->fp);
    int saved = errno;
    /* The data must be on disk before the name points at it, or a crash
     * soon after the rename can leave an empty file in place of the old one. */
    if (!werr && ok && o->tmp && fsync(fileno(o->fp)) != 0 && errno != EINVAL) {
        werr = 1;
        saved = errno;
    }
    if (fclose(o->fp) != 0 && !werr) {
        werr = 1;
        saved = errno;
    }
    if (werr) {
        file_msg(cmd, o->path, "write error: %s", strerror(saved));
        ok = 0;
    }
    if (ok && o->tmp && rename(o->tmp, o->path) != 0) {
        file_msg(cmd, o->path, "cannot replace the file: %s", strerror(errno));
        ok = 0;
    }
    if (o->tmp) {
        if (!ok) unlink(o->tmp);
        cli_temp_forget(o->tmp);
    }
    free(o->path);
    free(o->tmp);
    o->path = o->tmp = NULL;
    o->fp = NULL;
    return ok;
}

typedef struct {
    FILE *fp;
    gzFile gz;
} sink;

/* Plain or gzip output of n bytes; 0 on a write error. */
static int put_bytes(void *ctx, const char *p, size_t n)
{
    const sink *s = ctx;
    while (n > 0) {
        const unsigned part = n > (1u << 30) ? 1u << 30 : (unsigned)n;
        if (s->gz ? gzwrite(s->gz, p, part) != (int)part : fwrite(p, 1, part, s->fp) != part)
            return 0;
        p += part;
        n -= part;
    }
    return 1;
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && strcmp(s + n - m, suffix) == 0;
}

int cli_write_produced(const char *cmd, const char *path, cli_produce_fn produce, const void *ctx)
{
    cli_out o;
    if (!cli_out_open(cmd, path, &o)) return 0;
    sink s = {o.fp, NULL};
    int ok = 1;
    if (strcmp(path, "-") != 0 && ends_with(path, ".gz")) {
        /* gzip through a duplicate of the temporary's descriptor: gzclose
         * flushes and closes it, and cli_out_close then renames the file.
         * Level 1: a third of the time of the default level for 10 % more
         * bytes on these tables. */
        fflush(o.fp);
        const int fd = dup(fileno(o.fp));
        s.gz = fd >= 0 ? gzdopen(fd, "wb1") : NULL;
        if (!s.gz) {
            if (fd >= 0) close(fd);
            cli_msg(cmd, "%s: cannot start gzip output", path);
            ok = 0;
        }
    }
    if (ok) {
        bem_error err = {0};
        const bem_status st = produce(ctx, put_bytes, &s, &err);
        const int gz_failed = s.gz && gzclose(s.gz) != Z_OK;
        if (st == BEM_ERR_IO || (st == BEM_OK && gz_failed)) {
            cli_msg(cmd, "%s: write error", strcmp(path, "-") ? path : "standard output");
            ok = 0;
        } else if (st != BEM_OK) {
            cli_fail(cmd, &err);
            ok = 0;
        }
    }
    return cli_out_close(cmd, &o, ok);
}

int cli_outdir(const char *cmd, const char *dir)
{
    for (int k = 0; k < n_staged; k++)
        if (strcmp(staged[k].dir, dir) == 0) return 1;
    struct stat st;
    const int exists = stat(dir, &st) == 0;
    if (exists && !S_ISDIR(st.st_mode)) {
        file_msg(cmd, dir, "exists and is not a directory");
        return 0;
    }
    if (n_staged == MAX_STAGED) {
        file_msg(cmd, dir, "too many output directories in one run");
        return 0;
    }
    staged_dir *sd = &staged[n_staged];
    memset(sd, 0, sizeof *sd);
    const size_t n = strlen(dir) + 16;
    sd->dir = strdup(dir);
    sd->stage = malloc(n);
    if (!sd->dir || !sd->stage) {
        free(sd->dir);
        free(sd->stage);
        cli_msg(cmd, "out of memory");
        return 0;
    }
    /* Beside the target, so that the moves are renames on one file system;
     * without a trailing slash, so that DIR/ stages as DIR. */
    snprintf(sd->stage, n, "%s", dir);
    for (size_t len = strlen(sd->stage); len > 1 && sd->stage[len - 1] == '/'; len--)
        sd->stage[len - 1] = '\0';
    strcat(sd->stage, ".tmpXXXXXX");
    install_handlers();
    if (!mkdtemp(sd->stage)) {
        file_msg(cmd, dir, "cannot create the directory: %s", strerror(errno));
        free(sd->dir);
        free(sd->stage);
        return 0;
    }
    /* mkdtemp makes it 0700; a new directory gets the mode mkdir would give. */
    mode_t mask = umask(0);
    umask(mask);
    chmod(sd->stage, exists ? st.st_mode & 07777 : 0777 & ~mask);
    sd->fresh = !exists;
    n_staged++;
    return 1;
}

/* Remove a stage and what is in it. */
static void discard(staged_dir *sd)
{
    for (size_t i = 0; i < sd->n; i++) unlink(sd->files[i]);
    rmdir(sd->stage);
}

int cli_outdirs_finish(const char *cmd, int rc)
{
    for (int k = 0; k < n_staged; k++) {
        staged_dir *sd = &staged[k];
        struct stat st;
        if (rc == 0 && sd->fresh && stat(sd->dir, &st) != 0) {
            /* DIR did not exist: the complete stage becomes it in one rename. */
            if (rename(sd->stage, sd->dir) != 0) {
                file_msg(cmd, sd->dir, "cannot create the directory: %s", strerror(errno));
                rc = 1;
                discard(sd);
            }
        } else if (rc == 0) {
            /* Every target was checked when its file was opened; the moves
             * are renames within one file system. */
            const size_t skip = strlen(sd->stage) + 1;
            for (size_t i = 0; i < sd->n && rc == 0; i++) {
                const size_t n = strlen(sd->dir) + strlen(sd->files[i]) + 2;
                char *to = malloc(n);
                if (!to) {
                    cli_msg(cmd, "out of memory");
                    rc = 1;
                    break;
                }
                snprintf(to, n, "%s/%s", sd->dir, sd->files[i] + skip);
                if (rename(sd->files[i], to) != 0) {
                    file_msg(cmd, to, "cannot replace the file: %s", strerror(errno));
                    rc = 1;
                }
                free(to);
            }
            discard(sd);
        } else {
            discard(sd);
        }
        for (size_t i = 0; i < sd->n; i++) free(sd->files[i]);
        free(sd->files);
        free(sd->dir);
        free(sd->stage);
    }
    n_staged = 0;
    return rc;
}
