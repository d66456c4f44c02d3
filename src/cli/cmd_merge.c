/* bemfit merge: the parts of a sharded run (shard.h, io/part.h) joined into
 * what the whole run prints, and sums tables of separate batches joined
 * after checking that they were made alike. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
#include "bemfit/core/quote.h"
#include "bemfit/io/csv.h"
#include "bemfit/io/part.h"
#include "bemfit/io/table.h"
#include "commands.h"
#include "groups.h"
#include "shard.h"

static const char usage[] =
    "Usage: bemfit merge PART...\n"
    "       bemfit merge --sums SUMS...\n"
    "\n"
    "Join the part files of a sharded run ('bemfit CMD ... --shard K/N' for K = 1..N, in\n"
    "any order) into exactly what 'bemfit CMD ...' without --shard prints: the command\n"
    "line the parts carry is run again on their records (power, calibrate, subsample;\n"
    "its input files must be where the parts were made, unchanged: their size and CRC-32\n"
    "are checked). Every part must be of the same run, and each of the N once; otherwise\n"
    "the error names the file and nothing is written.\n"
    "\n"
    "With --sums, join tables of 'bemfit sums' (of batches of one data set, in the order\n"
    "given) into one table, after checking that every file has the same columns and every\n"
    "row the same made_with (the same model options).\n";

typedef struct {
    int sums;
} merge_own;

static const cli_option merge_table[] = {
    {"--sums", 0, NULL, "the files are sums tables, not parts", CLI_FLAG,
     .off = offsetof(merge_own, sums)},
};
static const cli_group merge_group = CLI_OWN_GROUP(merge_table, merge_own, NULL);
static const cli_use uses[] = {{&merge_group, NULL}, {&cli_output_group, "--json --svg"}};
const cli_command cmd_merge_command = {
    "merge", cmd_merge, "join the parts of a sharded run (--shard K/N), or sums tables", usage,
    CLI_USES(uses), CLI_OPERANDS_MANY, NULL, "the part files of a run, or sums tables"};

/* The commands that shard: merge re-runs them on the records (shard.h). */
static const cli_command *const shardable[] = {
    &cmd_power_command,
    &cmd_subsample_command,
    &cmd_calibrate_command,
};

/* ---- parts ---- */

/* "FILE:LINE:1: WHAT 'A' differs from FIRST's 'B'" : 0. */
static int differs(const char *file, long line, const char *what, const char *a, const char *b,
                   const char *first)
{
    char qa[BEM_QUOTE_MAX], qb[BEM_QUOTE_MAX];
    cli_msg("merge", "%s:%ld:1: %s '%s' differs from %s's '%s': not a part of the same run", file,
            line, what, bem_quote(a, strlen(a), qa), first, bem_quote(b, strlen(b), qb));
    return 0;
}

/* Part q (file f) is of the run of part p (file f0). */
static int same_run(const bem_part *p, const char *f0, const bem_part *q, const char *f)
{
    char a[64], b[64];
    if (strcmp(q->command, p->command) != 0)
        return differs(f, q->line[BEM_PART_L_COMMAND], "the command", q->command, p->command, f0);
    snprintf(a, sizeof a, "%ld", q->shard.n);
    snprintf(b, sizeof b, "%ld", p->shard.n);
    if (q->shard.n != p->shard.n)
        return differs(f, q->line[BEM_PART_L_SHARD], "the number of parts", a, b, f0);
    snprintf(a, sizeof a, "%zu", q->total);
    snprintf(b, sizeof b, "%zu", p->total);
    if (q->total != p->total)
        return differs(f, q->line[BEM_PART_L_ITEMS], "the number of items", a, b, f0);
    for (int i = 0; i < q->n_args || i < p->n_args; i++) {
        const char *x = i < q->n_args ? q->args[i] : "(none)";
        const char *y = i < p->n_args ? p->args[i] : "(none)";
        if (i >= q->n_args || i >= p->n_args || strcmp(x, y) != 0) {
            snprintf(a, sizeof a, "argument %d", i + 1);
            return differs(f, q->line[BEM_PART_L_ARGS] + (i < q->n_args ? i : q->n_args), a, x,
                           y, f0);
        }
    }
    for (int i = 0; i < q->n_inputs || i < p->n_inputs; i++) {
        const bem_part_input *x = i < q->n_inputs ? &q->inputs[i] : NULL;
        const bem_part_input *y = i < p->n_inputs ? &p->inputs[i] : NULL;
        if (x && y && x->size == y->size && x->crc == y->crc && strcmp(x->path, y->path) == 0)
            continue;
        char ta[300], tb[300];
        snprintf(ta, sizeof ta, "%s (%llu bytes, %08lx)", x ? x->path : "(none)",
                 x ? (unsigned long long)x->size : 0ull, x ? (unsigned long)x->crc : 0ul);
        snprintf(tb, sizeof tb, "%s (%llu bytes, %08lx)", y ? y->path : "(none)",
                 y ? (unsigned long long)y->size : 0ull, y ? (unsigned long)y->crc : 0ul);
        return differs(f, q->line[BEM_PART_L_INPUTS] + (x ? i : q->n_inputs), "the input", ta, tb,
                       f0);
    }
    if (strcmp(q->columns, p->columns) != 0)
        return differs(f, q->line[BEM_PART_L_COLUMNS], "the columns", q->columns, p->columns, f0);
    return 1;
}

/* Each shard 1..N once: into[k - 1] is the index of shard k's part. */
static int complete(const bem_part *p, char **files, int n, int *into)
{
    const long N = p[0].shard.n;
    for (long k = 0; k < N; k++) into[k] = -1;
    for (int i = 0; i < n; i++) {
        const long k = p[i].shard.k;
        if (into[k - 1] >= 0) {
            cli_msg("merge", "%s:%ld:1: shard %ld/%ld again: %s is that shard already", files[i],
                    p[i].line[BEM_PART_L_SHARD], k, N, files[into[k - 1]]);
            return 0;
        }
        into[k - 1] = i;
    }
    for (long k = 0; k < N; k++)
        if (into[k] < 0) {
            cli_msg("merge", "shard %ld/%ld is missing: %d of the %ld parts of the run of %s given",
                    k + 1, N, n, N, files[0]);
            return 0;
        }
    return 1;
}

static int merge_parts(char **files, int n)
{
    bem_part *p = calloc((size_t)n, sizeof *p);
    int *into = NULL;
    double *rec = NULL;
    char **argv = NULL;
    int rc = CLI_DATA;
    if (!p) return cli_fail("merge", &(bem_error){BEM_ERR_NOMEM, "out of memory"});
    bem_error err = {0};
    for (int i = 0; i < n; i++)
        if (bem_part_load(files[i], &p[i], &err) != BEM_OK) {
            cli_fail("merge", &err);
            goto done;
        }
    for (int i = 1; i < n; i++)
        if (!same_run(&p[0], files[0], &p[i], files[i])) goto done;
    int k = 0;
    while (k < (int)(sizeof shardable / sizeof shardable[0]) &&
           strcmp(shardable[k]->name, p[0].command) != 0)
        k++;
    if (k == (int)(sizeof shardable / sizeof shardable[0])) {
        char q[BEM_QUOTE_MAX];
        cli_msg("merge", "%s:%ld:1: command '%s' does not shard", files[0],
                p[0].line[BEM_PART_L_COMMAND], bem_quote(p[0].command, strlen(p[0].command), q));
        goto done;
    }
    const size_t nc = (size_t)p[0].n_cols, total = p[0].total;
    into = malloc((size_t)p[0].shard.n * sizeof *into);
    rec = malloc((total ? total : 1) * nc * sizeof *rec);
    argv = malloc(((size_t)p[0].n_args + 2) * sizeof *argv);
    if (!into || !rec || !argv) {
        cli_msg("merge", "out of memory");
        goto done;
    }
    if (!complete(p, files, n, into)) goto done;
    for (int i = 0; i < n; i++)
        if (p[i].hi > p[i].lo)
            memcpy(rec + p[i].lo * nc, p[i].rec, (p[i].hi - p[i].lo) * nc * sizeof *rec);
    argv[0] = p[0].command;
    for (int i = 0; i < p[0].n_args; i++) argv[1 + i] = p[0].args[i];
    argv[1 + p[0].n_args] = NULL;
    const cli_merged m = {files[0], &p[0], total, rec};
    rc = cli_run(shardable[k], p[0].n_args + 1, argv, &m);
done:
    for (int i = 0; i < n; i++) bem_part_free(&p[i]);
    BEM_FREE(p, into, rec, argv);
    return rc;
}

/* ---- sums tables ---- */

/* The WHAT of "bemfit VERSION WHAT" (the version may differ, FORMAT.md). */
static const char *made_what(const char *made)
{
    if (strncmp(made, "bemfit ", 7) != 0) return made;
    const char *sp = strchr(made + 7, ' ');
    return sp ? sp + 1 : made;
}

/* The first option of made_with that differs: "chord=0.5" against "chord=0.75". */
static int made_differs(const char *file, long line, const char *x, const char *y,
                        const char *first)
{
    for (;;) {
        const size_t nx = strcspn(x, " "), ny = strcspn(y, " ");
        if (nx != ny || strncmp(x, y, nx) != 0 || !x[nx] || !y[ny]) {
            char a[BEM_QUOTE_MAX], b[BEM_QUOTE_MAX];
            cli_msg("merge", "%s:%ld: made with other options than %s: '%s' here, '%s' there; "
                             "sums made differently cannot be merged",
                    file, line, first, bem_quote(x, nx, a), bem_quote(y, ny, b));
            return 0;
        }
        x += nx + 1;
        y += ny + 1;
    }
}

typedef struct {
    char **name; /* the first file's header */
    size_t n;
    size_t made; /* the made_with column */
    char *what;  /* the first row's made_with */
    long what_line;
} sums_ref;

static void put_record(FILE *fp, const bem_csv *c)
{
    for (size_t i = 0; i < bem_csv_nfields(c); i++) {
        if (i) fputc(',', fp);
        cli_csv_text(fp, bem_csv_field(c, i, NULL));
    }
    fputc('\n', fp);
}

static int sums_header(const bem_csv *c, const char *file, sums_ref *ref, const char *first)
{
    const size_t n = bem_csv_nfields(c);
    if (!ref->name) {
        ref->name = calloc(n, sizeof *ref->name);
        ref->n = n;
        ref->made = n;
        for (size_t i = 0; ref->name && i < n; i++) {
            ref->name[i] = strdup(bem_csv_field(c, i, NULL));
            if (!ref->name[i]) return 0;
            if (strcmp(ref->name[i], BEM_SUMS_MADE_WITH) == 0) ref->made = i;
        }
        if (!ref->name) return 0;
        if (ref->made == n) {
            cli_msg("merge", "%s:%ld: no %s column: not a table of 'bemfit sums'", file,
                    bem_csv_line(c), BEM_SUMS_MADE_WITH);
            return 0;
        }
        return 1;
    }
    for (size_t i = 0; i < n || i < ref->n; i++)
        if (i >= n || i >= ref->n || strcmp(bem_csv_field(c, i, NULL), ref->name[i]) != 0) {
            char a[BEM_QUOTE_MAX], b[BEM_QUOTE_MAX];
            const char *x = i < n ? bem_csv_field(c, i, NULL) : "";
            const char *y = i < ref->n ? ref->name[i] : "";
            cli_msg("merge", "%s:%ld:%ld: column %zu is '%s', in %s '%s': the columns differ",
                    file, bem_csv_line(c), i < n ? bem_csv_column(c, i) : 1L, i + 1,
                    bem_quote(x, strlen(x), a), first, bem_quote(y, strlen(y), b));
            return 0;
        }
    return 1;
}

/* One table, checked against the first, into out. */
static int sums_file(const char *file, const char *first, sums_ref *ref, FILE *out)
{
    bem_error err = {0};
    bem_csv *c = bem_csv_open(file, &err);
    if (!c) return cli_fail("merge", &err), 0;
    int got, ok = bem_csv_next(c, &got, &err) == BEM_OK;
    if (ok && !got) {
        cli_msg("merge", "%s: empty: no header", file);
        ok = 0;
    } else if (ok) {
        const int is_first = !ref->name;
        ok = sums_header(c, file, ref, first);
        if (ok && is_first) put_record(out, c);
    }
    while (ok) {
        if (bem_csv_next(c, &got, &err) != BEM_OK) {
            ok = 0;
            break;
        }
        if (!got) break;
        if (bem_csv_nfields(c) <= ref->made) {
            cli_msg("merge", "%s:%ld: %zu fields, the header has %zu", file, bem_csv_line(c),
                    bem_csv_nfields(c), ref->n);
            ok = 0;
            break;
        }
        const char *what = made_what(bem_csv_field(c, ref->made, NULL));
        if (!ref->what) {
            ref->what = strdup(what);
            ref->what_line = bem_csv_line(c);
            if (!ref->what) ok = 0;
        } else if (strcmp(what, ref->what) != 0) {
            char where[64];
            snprintf(where, sizeof where, "line %ld of ", ref->what_line);
            char *first_at = malloc(strlen(where) + strlen(first) + 1);
            if (first_at) {
                strcpy(first_at, where);
                strcat(first_at, first);
            }
            made_differs(file, bem_csv_line(c), what, ref->what, first_at ? first_at : first);
            free(first_at);
            ok = 0;
            break;
        }
        put_record(out, c);
    }
    if (!ok && err.msg[0]) cli_fail("merge", &err);
    bem_csv_close(c);
    return ok;
}

static int merge_sums(char **files, int n, const char *output)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&buf, &len);
    if (!mem) {
        cli_msg("merge", "out of memory");
        return CLI_DATA;
    }
    sums_ref ref = {0};
    int ok = 1;
    for (int i = 0; ok && i < n; i++) ok = sums_file(files[i], files[0], &ref, mem);
    if (fclose(mem) != 0) ok = 0;
    for (size_t i = 0; ref.name && i < ref.n; i++) free(ref.name[i]);
    free(ref.name);
    free(ref.what);
    /* Written only when every table passed: no partial output. */
    cli_out out;
    if (ok && (ok = cli_out_open("merge", output, &out))) {
        fwrite(buf, 1, len, out.fp);
        ok = cli_out_close("merge", &out, 1);
    }
    free(buf);
    return ok ? CLI_OK : CLI_DATA;
}

int cmd_merge(char *cmd, cli_opts *o, void *arg)
{
    const merge_own *own = arg;
    if (own->sums) return merge_sums(o->p.operands, o->p.n_operands, o->out.output);
    if (strcmp(o->out.output, "-") != 0)
        return cli_usage_error(cmd, "--output is for --sums: the parts' command line says "
                                    "where the results go");
    return merge_parts(o->p.operands, o->p.n_operands);
}
