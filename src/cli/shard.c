/* The items of a sharded run and their part file (shard.h): which items a
 * run computes, the identity of its inputs, the part written and the merged
 * records checked against the command that re-runs on them. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "bemfit/core/quote.h"
#include "messages.h"
#include "outfile.h"
#include "shard.h"

/* Size and CRC-32 of the file at path. 0 after the message. */
static int identify(const char *cmd, const char *path, bem_part_input *in)
{
    char q[BEM_QUOTE_MAX];
    bem_quote(path, strlen(path), q);
    if (strcmp(path, "-") == 0) {
        cli_msg(cmd, "--shard: an input is standard input, which merge cannot check is the same "
                     "for every part; give it as a file");
        return 0;
    }
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        cli_msg(cmd, "'%s': cannot open", q);
        return 0;
    }
    unsigned char buf[65536];
    uLong crc = crc32(0L, Z_NULL, 0);
    uint64_t size = 0;
    size_t got;
    while ((got = fread(buf, 1, sizeof buf, fp)) > 0) {
        crc = crc32(crc, buf, (uInt)got);
        size += got;
    }
    const int bad = ferror(fp);
    fclose(fp);
    if (bad) {
        cli_msg(cmd, "'%s': read error", q);
        return 0;
    }
    if (!(in->path = strdup(path))) {
        cli_msg(cmd, "out of memory");
        return 0;
    }
    in->size = size;
    in->crc = (uint32_t)crc;
    return 1;
}

/* The command line a part carries: argv[1..] without --shard and its value
 * (the options of the whole run, which every part shares). */
static int part_args(int argc, char **argv, bem_part *p)
{
    p->args = calloc((size_t)(argc > 1 ? argc : 1), sizeof *p->args);
    if (!p->args) return 0;
    int ended = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!ended && strcmp(a, "--shard") == 0) {
            i++;
            continue;
        }
        if (!ended && strncmp(a, "--shard=", 8) == 0) continue;
        if (strcmp(a, "--") == 0) ended = 1;
        if (!(p->args[p->n_args] = strdup(a))) return 0;
        p->n_args++;
    }
    return 1;
}

static int check_inputs(const char *cmd, const cli_merged *m, const bem_part_input *now, int n)
{
    const bem_part *ref = m->ref;
    char q[BEM_QUOTE_MAX];
    if (n != ref->n_inputs) {
        cli_msg(cmd, "%s:%ld: the parts name %d input files, this command line %d", m->first,
                ref->line[BEM_PART_L_INPUTS], ref->n_inputs, n);
        return 0;
    }
    for (int i = 0; i < n; i++) {
        const bem_part_input *a = &ref->inputs[i], *b = &now[i];
        if (a->size == b->size && a->crc == b->crc) continue;
        cli_msg(cmd, "%s:%ld: input '%s' is not the file the parts were made from (%llu bytes, "
                     "CRC-32 %08lx then; %llu bytes, %08lx now)",
                m->first, ref->line[BEM_PART_L_INPUTS] + i, bem_quote(b->path, strlen(b->path), q),
                (unsigned long long)a->size, (unsigned long)a->crc, (unsigned long long)b->size,
                (unsigned long)b->crc);
        return 0;
    }
    return 1;
}

int cli_items_begin(const char *cmd, const bem_shard *s, const cli_merged *m, int argc,
                    char **argv, size_t total, int n_cols, const char *columns, cli_items *it)
{
    memset(it, 0, sizeof *it);
    it->cmd = cmd;
    it->total = total;
    it->n_cols = n_cols;
    it->shard = *s;
    it->partial = s->n > 0;
    const char *const *paths;
    const int n_in = cli_input_files(&paths);
    bem_part *p = &it->part;
    if ((it->partial || m) && n_in && !(p->inputs = calloc((size_t)n_in, sizeof *p->inputs))) {
        cli_msg(cmd, "out of memory");
        return CLI_DATA;
    }
    for (; (it->partial || m) && p->n_inputs < n_in; p->n_inputs++)
        if (!identify(cmd, paths[p->n_inputs], &p->inputs[p->n_inputs])) return CLI_DATA;
    if (m) {
        if (strcmp(m->ref->columns, columns) != 0 || m->total != total) {
            cli_msg(cmd, "%s:%ld: the parts hold %zu items of '%s'; this bemfit makes %zu of '%s' "
                         "(parts of another version?)",
                    m->first, m->ref->line[BEM_PART_L_COLUMNS], m->total, m->ref->columns, total,
                    columns);
            return CLI_DATA;
        }
        if (!check_inputs(cmd, m, p->inputs, p->n_inputs)) return CLI_DATA;
        it->rec = m->rec;
        return CLI_OK;
    }
    bem_shard_range(total, s, &it->lo, &it->hi);
    it->first = it->lo;
    const size_t n = it->hi - it->lo;
    it->rec = calloc(n ? n * (size_t)n_cols : 1, sizeof *it->rec);
    it->owned = 1;
    if (!it->rec) {
        cli_msg(cmd, "out of memory for %zu records", n);
        return CLI_DATA;
    }
    if (!it->partial) return CLI_OK;
    p->shard = *s;
    p->total = total;
    p->n_cols = n_cols;
    p->lo = it->lo;
    p->hi = it->hi;
    if (!(p->command = strdup(cmd)) || !(p->columns = strdup(columns)) ||
        !part_args(argc, argv, p)) {
        cli_msg(cmd, "out of memory");
        return CLI_DATA;
    }
    return CLI_OK;
}

static int put_file(void *ctx, const char *p, size_t n) { return fwrite(p, 1, n, ctx) == n; }

int cli_items_write_part(cli_items *it)
{
    bem_error err = {0};
    it->part.rec = it->rec;
    const bem_status st = bem_part_write(&it->part, put_file, stdout, &err);
    it->part.rec = NULL; /* it->rec's */
    return st == BEM_OK ? CLI_OK : cli_fail(it->cmd, &err);
}

void cli_items_free(cli_items *it)
{
    if (it->owned) free(it->rec);
    bem_part_free(&it->part);
    memset(it, 0, sizeof *it);
}
