/* The part file of a sharded run (part.h, docs/FORMAT.md "Part file"):
 * its writer and its strict, located parser. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
#include "bemfit/core/numbers.h"
#include "bemfit/core/quote.h"
#include "bemfit/io/part.h"

#define STR_(x) #x
#define STR(x) STR_(x)

void bem_part_free(bem_part *p)
{
    if (!p) return;
    for (int i = 0; i < p->n_args; i++) free(p->args[i]);
    for (int i = 0; i < p->n_inputs; i++) free(p->inputs[i].path);
    BEM_FREE(p->command, p->args, p->inputs, p->columns, p->rec);
    memset(p, 0, sizeof *p);
}

/* ---- writing ---- */

typedef struct {
    bem_write_fn write;
    void *ctx;
    int ok;
} sink;

static void put(sink *s, const char *text, size_t n)
{
    if (s->ok && n && !s->write(s->ctx, text, n)) s->ok = 0;
}

static void puts_(sink *s, const char *text) { put(s, text, strlen(text)); }

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void putf(sink *s, const char *fmt, ...)
{
    char buf[256];
    va_list ap;
    va_start(ap, fmt);
    const int n = vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    put(s, buf, n < 0 ? 0 : (size_t)n < sizeof buf ? (size_t)n : sizeof buf - 1);
}

/* One line each: a newline inside would end the field early. */
static bem_status one_line(const char *what, const char *text, bem_error *err)
{
    if (!strchr(text, '\n') && !strchr(text, '\r')) return BEM_OK;
    char q[BEM_QUOTE_MAX];
    return bem_error_set(err, BEM_ERR_RANGE, "part file: %s %s holds a line break", what,
                         bem_quote(text, strlen(text), q));
}

bem_status bem_part_write(const bem_part *p, bem_write_fn write, void *ctx, bem_error *err)
{
    bem_status st = one_line("the command", p->command, err);
    for (int i = 0; st == BEM_OK && i < p->n_args; i++) st = one_line("argument", p->args[i], err);
    for (int i = 0; st == BEM_OK && i < p->n_inputs; i++)
        st = one_line("input", p->inputs[i].path, err);
    if (st == BEM_OK) st = one_line("columns", p->columns, err);
    if (st != BEM_OK) return st;
    size_t lo, hi;
    bem_shard_range(p->total, &p->shard, &lo, &hi);
    sink s = {write, ctx, 1};
    putf(&s, "%s %d\ncommand ", BEM_PART_MAGIC, BEM_PART_VERSION);
    puts_(&s, p->command);
    putf(&s, "\nshard %ld/%ld\nitems %zu\n", p->shard.k, p->shard.n, p->total);
    for (int i = 0; i < p->n_args; i++) {
        puts_(&s, "arg ");
        puts_(&s, p->args[i]);
        puts_(&s, "\n");
    }
    for (int i = 0; i < p->n_inputs; i++) {
        putf(&s, "input %llu %08lx ", (unsigned long long)p->inputs[i].size,
             (unsigned long)p->inputs[i].crc);
        puts_(&s, p->inputs[i].path);
        puts_(&s, "\n");
    }
    puts_(&s, "columns ");
    puts_(&s, p->columns);
    puts_(&s, "\n");
    for (size_t i = lo; i < hi && s.ok; i++) {
        putf(&s, "%zu", i);
        const double *r = p->rec + (i - lo) * (size_t)p->n_cols;
        for (int c = 0; c < p->n_cols; c++) {
            char num[BEM_NUMBER_MAX + 1];
            num[0] = ',';
            put(&s, num, 1 + bem_format_double(r[c], num + 1));
        }
        puts_(&s, "\n");
    }
    puts_(&s, "end\n");
    return s.ok ? BEM_OK : bem_error_set(err, BEM_ERR_IO, "part file: write failed");
}

/* ---- reading ---- */

typedef struct {
    const char *name;
    const char *p, *end;
    long line;
    const char *text; /* the current line, without its newline */
    size_t len;
} reader;

/* The next line; 0 at the end of the buffer. */
static int next_line(reader *r)
{
    if (r->p >= r->end) return 0;
    const char *nl = memchr(r->p, '\n', (size_t)(r->end - r->p));
    r->text = r->p;
    r->len = nl ? (size_t)(nl - r->p) : (size_t)(r->end - r->p);
    r->p = nl ? nl + 1 : r->end;
    r->line++;
    return 1;
}

static bem_status bad(const reader *r, size_t col, const char *expected, bem_error *err)
{
    char q[BEM_QUOTE_MAX];
    const size_t len = r->len > col ? r->len - col : 0;
    return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld:%zu: expected %s, got %s%s%s", r->name,
                         r->line, col + 1, expected, len ? "\"" : "an empty line",
                         bem_quote(r->text + col, len, q), len ? "\"" : "");
}

static bem_status eof(const reader *r, const char *expected, bem_error *err)
{
    return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld: expected %s, got the end of the file "
                                              "(a truncated part?)",
                         r->name, r->line + 1, expected);
}

/* The line is "KEY VALUE": 1 with *value, *vlen. A value holds neither a
 * NUL nor a carriage return, which no command line or file name the writer
 * takes can hold (it would not write the same value back). */
static int keyed(const reader *r, const char *key, const char **value, size_t *vlen)
{
    const size_t k = strlen(key);
    if (r->len <= k || memcmp(r->text, key, k) != 0 || r->text[k] != ' ') return 0;
    *value = r->text + k + 1;
    *vlen = r->len - k - 1;
    return !memchr(*value, '\0', *vlen) && !memchr(*value, '\r', *vlen);
}

static char *dup_n(const char *s, size_t n)
{
    char *d = malloc(n + 1);
    if (d) {
        memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

/* A whole unsigned decimal in s[0..n) no larger than max. */
static int whole(const char *s, size_t n, unsigned long long max, unsigned long long *out)
{
    if (n == 0 || n > 20) return 0;
    unsigned long long v = 0;
    for (size_t i = 0; i < n; i++) {
        if (s[i] < '0' || s[i] > '9') return 0;
        const unsigned d = (unsigned)(s[i] - '0');
        if (v > (max - d) / 10) return 0;
        v = 10 * v + d;
    }
    *out = v;
    return 1;
}

static int hex32(const char *s, size_t n, uint32_t *out)
{
    if (n != 8) return 0;
    uint32_t v = 0;
    for (size_t i = 0; i < n; i++) {
        const char c = s[i];
        const int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
        if (d < 0) return 0;
        v = v << 4 | (uint32_t)d;
    }
    *out = v;
    return 1;
}

/* A record's number: FORMAT.md's numbers, and nan and inf as the writer's
 * bem_format_double writes them. */
static int number(const char *s, size_t n, double *out)
{
    static const struct {
        const char *text;
        double v;
    } special[] = {{"nan", NAN}, {"-nan", -NAN}, {"inf", INFINITY}, {"-inf", -INFINITY}};
    for (size_t i = 0; i < sizeof special / sizeof special[0]; i++)
        if (strlen(special[i].text) == n && memcmp(s, special[i].text, n) == 0) {
            *out = special[i].v;
            return 1;
        }
    /* bem_parse_double may look at s[n]: a field at the buffer's end has none. */
    char field[BEM_NUMBER_MAX * 2];
    if (n >= sizeof field) return 0;
    memcpy(field, s, n);
    field[n] = '\0';
    return bem_parse_double(field, n, out) == BEM_OK;
}

static bem_status need(reader *r, const char *key, const char *expected, const char **v,
                       size_t *vlen, bem_error *err)
{
    if (!next_line(r)) return eof(r, expected, err);
    return keyed(r, key, v, vlen) ? BEM_OK : bad(r, 0, expected, err);
}

static bem_status parse_shard(reader *r, const char *v, size_t n, bem_part *p, bem_error *err)
{
    const char *slash = memchr(v, '/', n);
    unsigned long long k, total;
    if (!slash || !whole(v, (size_t)(slash - v), BEM_SHARD_MAX, &k) ||
        !whole(slash + 1, n - (size_t)(slash - v) - 1, BEM_SHARD_MAX, &total) || k < 1 ||
        k > total)
        return bad(r, 6, "K/N with 1 <= K <= N", err);
    p->shard.k = (long)k;
    p->shard.n = (long)total;
    return BEM_OK;
}

static bem_status parse_input(reader *r, const char *v, size_t n, bem_part_input *in,
                              bem_error *err)
{
    const char *sp = memchr(v, ' ', n);
    unsigned long long size;
    if (!sp || !whole(v, (size_t)(sp - v), UINT64_MAX, &size) ||
        (size_t)(v + n - sp) < 11 || !hex32(sp + 1, 8, &in->crc) || sp[9] != ' ')
        return bad(r, 6, "'input SIZE CRC32 PATH' (CRC-32 as 8 hex digits)", err);
    in->size = size;
    in->path = dup_n(sp + 10, (size_t)(v + n - sp - 10));
    return in->path ? BEM_OK : bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", r->name);
}

static bem_status parse_columns(reader *r, const char *v, size_t n, bem_part *p, bem_error *err)
{
    int cols = 1;
    for (size_t i = 0; i < n; i++) cols += v[i] == ',';
    if (n == 0 || cols > BEM_PART_MAX_COLS)
        return bad(r, 8, "1 to " STR(BEM_PART_MAX_COLS) " comma-separated column names", err);
    p->n_cols = cols;
    p->columns = dup_n(v, n);
    return p->columns ? BEM_OK : bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", r->name);
}

/* Item i's line: "i,v1,...,vn". */
static bem_status parse_record(reader *r, size_t i, double *rec, int n_cols, bem_error *err)
{
    const char *s = r->text, *end = r->text + r->len;
    const char *comma = memchr(s, ',', r->len);
    unsigned long long idx;
    if (!comma || !whole(s, (size_t)(comma - s), SIZE_MAX, &idx) || idx != i) {
        char what[64];
        snprintf(what, sizeof what, "item %zu (its index, then its numbers)", i);
        return bad(r, 0, what, err);
    }
    for (int c = 0; c < n_cols; c++) {
        const char *f = comma + 1;
        comma = memchr(f, ',', (size_t)(end - f));
        const char *fe = comma ? comma : end;
        if ((c < n_cols - 1) != (comma != NULL) || !number(f, (size_t)(fe - f), &rec[c])) {
            char what[64];
            snprintf(what, sizeof what, "number %d of %d, the last of the line", c + 1, n_cols);
            if (c < n_cols - 1) snprintf(what, sizeof what, "number %d of %d", c + 1, n_cols);
            return bad(r, (size_t)(f - s), what, err);
        }
    }
    return BEM_OK;
}

static bem_status parse_header(reader *r, bem_part *p, bem_error *err)
{
    const char *v;
    size_t n;
    unsigned long long u = 0;
    char magic[32];
    snprintf(magic, sizeof magic, "%s %d", BEM_PART_MAGIC, BEM_PART_VERSION);
    if (!next_line(r)) return eof(r, "the first line '" BEM_PART_MAGIC " 1'", err);
    if (r->len != strlen(magic) || memcmp(r->text, magic, r->len) != 0)
        return bad(r, 0, "the first line of a part file of this bemfit, '" BEM_PART_MAGIC " 1' "
                         "(written by 'bemfit CMD --shard K/N')", err);
    bem_status st = need(r, "command", "'command NAME'", &v, &n, err);
    p->line[BEM_PART_L_COMMAND] = r->line;
    if (st == BEM_OK && !(p->command = dup_n(v, n)))
        st = bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", r->name);
    if (st == BEM_OK) st = need(r, "shard", "'shard K/N'", &v, &n, err);
    p->line[BEM_PART_L_SHARD] = r->line;
    if (st == BEM_OK) st = parse_shard(r, v, n, p, err);
    if (st == BEM_OK) st = need(r, "items", "'items TOTAL'", &v, &n, err);
    p->line[BEM_PART_L_ITEMS] = r->line;
    if (st == BEM_OK && !whole(v, n, BEM_PART_MAX_ITEMS, &u))
        st = bad(r, 6, "the run's item count, 0.." "10^8", err);
    if (st != BEM_OK) return st;
    p->total = (size_t)u;
    size_t cap_a = 0, cap_i = 0;
    p->line[BEM_PART_L_ARGS] = p->line[BEM_PART_L_INPUTS] = r->line + 1;
    for (;;) {
        if (!next_line(r)) return eof(r, "'arg', 'input' or 'columns'", err);
        if (keyed(r, "arg", &v, &n) && p->n_inputs == 0) {
            if (!bem_grow(&p->args, &cap_a, (size_t)p->n_args + 1, sizeof *p->args, 8) ||
                !(p->args[p->n_args] = dup_n(v, n)))
                return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", r->name);
            p->n_args++;
            p->line[BEM_PART_L_INPUTS] = r->line + 1;
        } else if (keyed(r, "input", &v, &n)) {
            if (!bem_grow(&p->inputs, &cap_i, (size_t)p->n_inputs + 1, sizeof *p->inputs, 4))
                return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", r->name);
            memset(&p->inputs[p->n_inputs], 0, sizeof *p->inputs);
            st = parse_input(r, v, n, &p->inputs[p->n_inputs], err);
            p->n_inputs++;
            if (st != BEM_OK) return st;
        } else if (keyed(r, "columns", &v, &n)) {
            p->line[BEM_PART_L_COLUMNS] = r->line;
            return parse_columns(r, v, n, p, err);
        } else {
            return bad(r, 0, p->n_inputs ? "'input' or 'columns'" : "'arg', 'input' or 'columns'",
                       err);
        }
    }
}

bem_status bem_part_parse(const char *name, const char *buf, size_t len, bem_part *p,
                          bem_error *err)
{
    memset(p, 0, sizeof *p);
    reader r = {name, buf, buf + len, 0, NULL, 0};
    bem_status st = parse_header(&r, p, err);
    if (st != BEM_OK) return st;
    bem_shard_range(p->total, &p->shard, &p->lo, &p->hi);
    size_t cap = 0;
    for (size_t i = p->lo; i < p->hi; i++) {
        char what[64];
        snprintf(what, sizeof what, "item %zu", i);
        if (!next_line(&r)) return eof(&r, what, err);
        const size_t need_n = (i - p->lo + 1) * (size_t)p->n_cols;
        if (!bem_grow(&p->rec, &cap, need_n, sizeof *p->rec, 256))
            return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", name);
        st = parse_record(&r, i, p->rec + (i - p->lo) * (size_t)p->n_cols, p->n_cols, err);
        if (st != BEM_OK) return st;
    }
    if (!next_line(&r)) return eof(&r, "'end'", err);
    if (r.len != 3 || memcmp(r.text, "end", 3) != 0) return bad(&r, 0, "'end'", err);
    if (next_line(&r)) return bad(&r, 0, "nothing after 'end'", err);
    return BEM_OK;
}

bem_status bem_part_load(const char *path, bem_part *p, bem_error *err)
{
    memset(p, 0, sizeof *p);
    FILE *fp = fopen(path, "rb");
    if (!fp) return bem_error_set(err, BEM_ERR_IO, "%s: cannot open", path);
    char *buf = NULL;
    size_t n = 0, cap = 0;
    bem_status st = BEM_OK;
    for (;;) {
        if (!bem_grow(&buf, &cap, n + 65536, 1, 65536)) {
            st = bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", path);
            break;
        }
        const size_t got = fread(buf + n, 1, cap - n, fp);
        n += got;
        if (got == 0) break;
    }
    if (st == BEM_OK && ferror(fp)) st = bem_error_set(err, BEM_ERR_IO, "%s: read error", path);
    fclose(fp);
    if (st == BEM_OK) st = bem_part_parse(path, buf, n, p, err);
    free(buf);
    return st;
}
