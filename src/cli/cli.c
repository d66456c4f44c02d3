/* realpath (X/Open) for replacing the file a symbolic link names. */
#define _XOPEN_SOURCE 700

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bemfit/core/error.h"
#include "bemfit/core/numbers.h"
#include "bemfit/core/parallel.h"
#include "bemfit/engine/blade.h"
#include "bemfit/fit/design.h"
#include "bemfit/io/dataset.h"
#include "bemfit/io/shipped.h"
#include "bemfit/io/wing_table.h"
#include "bemfit/kin/wing.h"
#include "cli.h"

void cli_msg(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "bemfit %s: ", cmd);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

int cli_usage_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "bemfit %s: ", cmd);
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\nTry 'bemfit %s --help' for more information.\n", cmd);
    va_end(ap);
    return CLI_USAGE;
}

int cli_fail(const char *cmd, const bem_error *err)
{
    cli_msg(cmd, "%s", err->msg[0] ? err->msg : bem_strerror(err->code));
    return CLI_DATA;
}

void cli_warn(void *ctx, const char *msg)
{
    fprintf(stderr, "bemfit %s: warning: %s\n", (const char *)ctx, msg);
}

int cli_flag(cli_args *a, const char *name)
{
    if (strcmp(a->argv[a->i], name) != 0) return 0;
    a->i++;
    return 1;
}

int cli_value(cli_args *a, const char *name, const char **value)
{
    const char *arg = a->argv[a->i];
    size_t n = strlen(name);
    if (strncmp(arg, name, n) != 0) return 0;
    if (arg[n] == '=') {
        *value = arg + n + 1;
        a->i++;
        return 1;
    }
    if (arg[n] != '\0') return 0;
    if (a->i + 1 >= a->argc) {
        cli_usage_error(a->cmd, "option '%s' needs a value", name);
        a->bad = 1;
        a->i++;
        return 1;
    }
    *value = a->argv[a->i + 1];
    a->i += 2;
    return 1;
}

int cli_operand(cli_args *a, const char **data)
{
    const char *arg = a->argv[a->i];
    if (arg[0] == '-' && arg[1] != '\0') {
        cli_usage_error(a->cmd, "unknown option '%s'", arg);
        return 0;
    }
    if (*data) {
        cli_usage_error(a->cmd, "more than one DATA file ('%s', '%s')", *data, arg);
        return 0;
    }
    *data = arg;
    a->i++;
    return 1;
}

int cli_parse_int(const char *cmd, const char *opt, const char *s, long lo, long hi, long *out)
{
    long v;
    if (bem_parse_long(s, strlen(s), &v) != BEM_OK || v < lo || v > hi) {
        cli_usage_error(cmd, "%s: expected an integer in %ld..%ld, got '%s'", opt, lo, hi, s);
        return 0;
    }
    *out = v;
    return 1;
}

int cli_parse_double(const char *cmd, const char *opt, const char *s, double *out)
{
    if (bem_parse_double(s, strlen(s), out) != BEM_OK) {
        cli_usage_error(cmd, "%s: expected a number, got '%s'", opt, s);
        return 0;
    }
    return 1;
}

int cli_parse_pair(const char *cmd, const char *opt, const char *form, const char *s, double *a,
                   double *b)
{
    const char *comma = strchr(s, ',');
    char first[64];
    if (!comma || (size_t)(comma - s) >= sizeof first) {
        cli_usage_error(cmd, "%s: expected %s, got '%s'", opt, form, s);
        return 0;
    }
    memcpy(first, s, (size_t)(comma - s));
    first[comma - s] = '\0';
    return cli_parse_double(cmd, opt, first, a) && cli_parse_double(cmd, opt, comma + 1, b);
}

const char cli_model_opts_help[] =
    "Model options:\n"
    "  --wing FILE        wing shape table (default: built-in Eristalis shape)\n"
    "  --steps N          time steps per wingbeat [default: 100]\n"
    "  --elements N       blade elements per wing [default: 20]\n"
    "  --chord F          chord fraction of the quasi-steady reference point [default: 0.75]\n"
    "  --flat-plate       mid-span pitch at every element (ablation)\n"
    "  --no-body-motion   hinge held still: wing motion relative to the body only (ablation)\n"
    "  --kernel NAME      'fast', or 'reference': every element through the plain point\n"
    "                     kinematics of MODEL.md section 5, slow, for checks [default: fast]\n"
    "  --threads N        threads over wingbeats, 1..256; results do not depend on it\n"
    "                     [default: OMP_NUM_THREADS if set, else the number of online cores]\n";

/* The thread count when --threads is not given: OMP_NUM_THREADS (its first
 * entry, as OpenMP reads a nested list), else the online cores. */
static int default_threads(void)
{
    const char *env = getenv("OMP_NUM_THREADS");
    if (env && *env) {
        long n;
        size_t len = strcspn(env, ",");
        if (bem_parse_long(env, len, &n) == BEM_OK && n >= 1)
            return n > BEM_MAX_THREADS ? BEM_MAX_THREADS : (int)n;
    }
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    if (cores < 1) return 1;
    return cores > BEM_MAX_THREADS ? BEM_MAX_THREADS : (int)cores;
}

void cli_model_opts_init(cli_model_opts *m)
{
    bem_options_default(&m->opt);
    m->opt.threads = default_threads();
    m->wing = NULL;
    m->any = 0;
}

int cli_model_opts_parse(cli_args *a, cli_model_opts *m)
{
    const char *v = NULL;
    long n;
    int used = 1;
    if (cli_value(a, "--wing", &v)) {
        if (a->bad) return -1;
        m->wing = v;
    } else if (cli_value(a, "--steps", &v)) {
        if (a->bad || !cli_parse_int(a->cmd, "--steps", v, 1, 1000000, &n)) return -1;
        m->opt.n_t = (int)n;
    } else if (cli_value(a, "--elements", &v)) {
        if (a->bad || !cli_parse_int(a->cmd, "--elements", v, 1, 1000000, &n)) return -1;
        m->opt.n_e = (int)n;
    } else if (cli_value(a, "--chord", &v)) {
        if (a->bad || !cli_parse_double(a->cmd, "--chord", v, &m->opt.f_q)) return -1;
        if (m->opt.f_q < 0.0 || m->opt.f_q > 1.0) {
            cli_usage_error(a->cmd, "--chord: expected a chord fraction in [0, 1], got '%s'", v);
            return -1;
        }
    } else if (cli_flag(a, "--flat-plate")) {
        m->opt.flat_plate = 1;
    } else if (cli_flag(a, "--no-body-motion")) {
        m->opt.no_body_motion = 1;
    } else if (cli_value(a, "--kernel", &v)) {
        if (a->bad) return -1;
        if (strcmp(v, "fast") == 0) {
            m->opt.kernel = BEM_KERNEL_FAST;
        } else if (strcmp(v, "reference") == 0) {
            m->opt.kernel = BEM_KERNEL_REFERENCE;
        } else {
            cli_usage_error(a->cmd, "--kernel: expected 'fast' or 'reference', got '%s'", v);
            return -1;
        }
    } else if (cli_value(a, "--threads", &v)) {
        /* How, not what: it does not count as a model option in m->any. */
        if (a->bad || !cli_parse_int(a->cmd, "--threads", v, 1, BEM_MAX_THREADS, &n)) return -1;
        m->opt.threads = (int)n;
        return 1;
    } else {
        used = 0;
    }
    if (a->bad) return -1;
    if (used) m->any = 1;
    return used;
}

int cli_wing_shape(const char *cmd, const cli_model_opts *m, bem_wing_shape *shape)
{
    bem_error err = {0};
    bem_status st = m->wing ? bem_wing_shape_load(m->wing, shape, &err)
                            : bem_wing_shape_default(shape, &err);
    if (st != BEM_OK) cli_fail(cmd, &err);
    return st == BEM_OK;
}

bem_engine *cli_engine(const char *cmd, const cli_model_opts *m, bem_wing_shape *shape)
{
    if (!cli_wing_shape(cmd, m, shape)) return NULL;
    bem_error err = {0};
    bem_engine *e = bem_engine_new(&m->opt, shape, &err);
    if (!e) cli_fail(cmd, &err);
    return e;
}

/* Temporaries of outputs in progress. A signal that ends the run (Ctrl-C,
 * kill, a closed pipe downstream) removes them before the default action;
 * SIGKILL cannot be caught, and then a stray temporary is left, never a
 * half-written target. */
#define MAX_PENDING 4
static char *volatile pending[MAX_PENDING];

static void on_fatal_signal(int sig)
{
    for (int i = 0; i < MAX_PENDING; i++)
        if (pending[i]) unlink(pending[i]);
    signal(sig, SIG_DFL);
    raise(sig);
}

static void pending_add(char *tmp)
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
    for (int i = 0; i < MAX_PENDING; i++)
        if (!pending[i]) {
            pending[i] = tmp;
            return;
        }
}

static void pending_remove(const char *tmp)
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

int cli_out_open(const char *cmd, const char *path, cli_out *o)
{
    memset(o, 0, sizeof *o);
    if (strcmp(path, "-") == 0) {
        o->fp = stdout;
        return 1;
    }
    struct stat st;
    const int exists = stat(path, &st) == 0;
    if (exists && S_ISDIR(st.st_mode)) {
        cli_msg(cmd, "%s: is a directory, expected an output file name", path);
        return 0;
    }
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
            cli_msg(cmd, "%s: cannot write: %s", path, strerror(errno));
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
        cli_msg(cmd, "%s: cannot create output file: %s", path, strerror(errno));
        goto fail;
    }
    pending_add(o->tmp);
    /* mkstemp makes the file 0600; give the result the mode a new file would
     * get, or keep that of the file it replaces. */
    mode_t mask = umask(0);
    umask(mask);
    if (fchmod(fd, exists ? st.st_mode & 07777 : 0666 & ~mask) != 0 ||
        !(o->fp = fdopen(fd, "w"))) {
        cli_msg(cmd, "%s: cannot write: %s", path, strerror(errno));
        close(fd);
        pending_remove(o->tmp);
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
        cli_msg(cmd, "%s: write error: %s", o->path, strerror(saved));
        ok = 0;
    }
    if (ok && o->tmp && rename(o->tmp, o->path) != 0) {
        cli_msg(cmd, "%s: cannot replace the file: %s", o->path, strerror(errno));
        ok = 0;
    }
    if (o->tmp) {
        if (!ok) unlink(o->tmp);
        pending_remove(o->tmp);
    }
    free(o->path);
    free(o->tmp);
    o->path = o->tmp = NULL;
    o->fp = NULL;
    return ok;
}

void cli_csv_num(FILE *fp, double v)
{
    /* %.17g reads back to the same double; integers print without noise.
     * bem_format_double writes exactly that, without printf's cost. */
    char buf[BEM_NUMBER_MAX];
    fwrite(buf, 1, bem_format_double(v, buf), fp);
}

void cli_csv_text(FILE *fp, const char *s)
{
    if (!strpbrk(s, ",\"\r\n") && s[0] != ' ' && s[0] != '#') {
        fputs(s, fp);
        return;
    }
    fputc('"', fp);
    for (; *s; s++) {
        if (*s == '"') fputc('"', fp);
        fputc(*s, fp);
    }
    fputc('"', fp);
}

static void json_key(cli_json *j, const char *key)
{
    if (!j->first[j->depth]) fputc(',', j->fp);
    j->first[j->depth] = 0;
    fputc('\n', j->fp);
    for (int d = 0; d < j->depth; d++) fputs("  ", j->fp);
    if (key) {
        cli_json_str(j, NULL, key);
        fputs(": ", j->fp);
        j->first[j->depth] = 0;
    }
}

void cli_json_begin(cli_json *j, FILE *fp)
{
    j->fp = fp;
    j->depth = 1;
    j->first[1] = 1;
    fputc('{', fp);
}

void cli_json_end(cli_json *j)
{
    fputs("\n}\n", j->fp);
}

static void json_open(cli_json *j, const char *key, int ch)
{
    json_key(j, key);
    fputc(ch, j->fp);
    j->depth++;
    j->first[j->depth] = 1;
    j->closer[j->depth] = ch == '{' ? '}' : ']';
}

void cli_json_object(cli_json *j, const char *key) { json_open(j, key, '{'); }
void cli_json_array(cli_json *j, const char *key) { json_open(j, key, '['); }

void cli_json_close(cli_json *j)
{
    int was_empty = j->first[j->depth];
    char closer = j->closer[j->depth];
    j->depth--;
    if (!was_empty) {
        fputc('\n', j->fp);
        for (int d = 0; d < j->depth; d++) fputs("  ", j->fp);
    }
    fputc(closer, j->fp);
}

void cli_json_num(cli_json *j, const char *key, double v)
{
    json_key(j, key);
    char buf[BEM_NUMBER_MAX];
    if (isfinite(v)) fwrite(buf, 1, bem_format_double(v, buf), j->fp);
    else fputs("null", j->fp);
}

void cli_json_int(cli_json *j, const char *key, long v)
{
    json_key(j, key);
    fprintf(j->fp, "%ld", v);
}

void cli_json_bool(cli_json *j, const char *key, int v)
{
    json_key(j, key);
    fputs(v ? "true" : "false", j->fp);
}

void cli_json_str(cli_json *j, const char *key, const char *v)
{
    if (key) json_key(j, key);
    fputc('"', j->fp);
    for (const unsigned char *p = (const unsigned char *)v; *p; p++) {
        if (*p == '"' || *p == '\\') fprintf(j->fp, "\\%c", *p);
        else if (*p < 0x20) fprintf(j->fp, "\\u%04x", *p);
        else fputc(*p, j->fp);
    }
    fputc('"', j->fp);
}

int cli_finish_stdout(const char *cmd, int rc)
{
    /* fclose too: on some file systems (NFS) a write error shows only there. */
    errno = 0;
    int bad = fflush(stdout) != 0 || ferror(stdout);
    int e = errno;
    if (fclose(stdout) != 0 && !bad) {
        bad = 1;
        e = errno;
    }
    if (!bad || e == EPIPE) return rc;
    cli_msg(cmd, "error writing to standard output%s%s", e ? ": " : "", e ? strerror(e) : "");
    return CLI_DATA;
}

void cli_write_wingbeat_forces(FILE *fp, const bem_dataset *ds, const bem_design *d,
                               const bem_design_model *m, const bem_design_fit *fit)
{
    static const char *const lab[3] = {"X", "Y", "Z"}, *const body[3] = {"xb", "yb", "zb"};
    static const char *const kinds[3] = {"measured", "model", "residual"};
    fputs("insect,sequence,wingbeat", fp);
    for (int f = 0; f < 2; f++)
        for (int k = 0; k < 3; k++)
            for (int ax = 0; ax < 3; ax++)
                fprintf(fp, ",%s_%s_mN", kinds[k], f == 0 ? lab[ax] : body[ax]);
    for (size_t j = 0; j < ds->n_extra; j++) {
        fputc(',', fp);
        cli_csv_text(fp, ds->extra_name[j]);
    }
    fputc('\n', fp);
    for (size_t i = 0; i < ds->n; i++) {
        const bem_sums *s = &ds->sums[i];
        double v[2][3][3];
        bem_design_predict(d, m, fit, i, v[0][1]);
        for (int ax = 0; ax < 3; ax++) {
            v[0][0][ax] = s->fmeas[ax];
            v[0][2][ax] = s->fmeas[ax] - v[0][1][ax];
        }
        for (int k = 0; k < 3; k++) bem_lab_to_body(s->att_mean, v[0][k], v[1][k]);
        cli_csv_text(fp, ds->insect[i]);
        fputc(',', fp);
        cli_csv_text(fp, ds->sequence[i]);
        fprintf(fp, ",%ld", ds->wingbeat[i]);
        for (int f = 0; f < 2; f++)
            for (int k = 0; k < 3; k++)
                for (int ax = 0; ax < 3; ax++) {
                    fputc(',', fp);
                    cli_csv_num(fp, v[f][k][ax]);
                }
        for (size_t j = 0; j < ds->n_extra; j++) {
            fputc(',', fp);
            cli_csv_text(fp, ds->extra[i * ds->n_extra + j]);
        }
        fputc('\n', fp);
    }
}
