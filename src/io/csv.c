/* Comma-separated input (csv.h, FORMAT.md): plain or gzip, records one at a
 * time with located fields. */
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "bemfit/core/array.h"
#include "bemfit/core/error.h"
#include "bemfit/io/csv.h"
#include "bemfit/core/quote.h"
#include "matfile.h"

#define CHUNK 65536
#define RAW_CHUNK (1 << 17)
#define MAX_LINE ((size_t)256 << 20) /* longer lines are an error, not a memory blow-up */

typedef struct {
    size_t start; /* offset in fbuf */
    size_t len;
    long column;  /* 1-based byte column in the line */
} field;

/* How a file's bytes become text: not yet known, passed through, or
 * inflated member by member (a gzip file may hold several, RFC 1952 2.2). */
typedef enum { RAW_UNKNOWN, RAW_PLAIN, RAW_GZIP, RAW_GZIP_BETWEEN } raw_mode;

struct bem_csv {
    char *name;
    int fd;                   /* file input; -1 for memory input */
    raw_mode mode;
    z_stream zs;
    unsigned char *raw;       /* bytes read from fd, not yet inflated */
    int raw_eof;
    bem_mat *mat;             /* a MAT-file's variables as CSV text (matfile.h) */
    int stream;               /* standard input or a pipe, not a named regular file */
    const unsigned char *mem; /* memory input */
    size_t mem_size, mem_pos;
    unsigned char *buf;       /* raw input chunk */
    size_t buf_len, buf_pos;
    int eof;
    char *line;               /* current physical line, NUL terminated */
    size_t line_len, line_cap;
    long line_no;
    int first_line;
    char *fbuf;               /* unquoted field text */
    size_t fbuf_cap;
    field *fields;
    size_t nfields, fields_cap;
    char *header;             /* the first record's line, to skip its repeats */
    char *made;               /* the first "# bemfit VERSION ..." line after the version */
    long made_line;
};

const char *bem_csv_name(const bem_csv *c) { return c->name; }
size_t bem_csv_nfields(const bem_csv *c) { return c->nfields; }
long bem_csv_line(const bem_csv *c) { return c->line_no; }
long bem_csv_column(const bem_csv *c, size_t i) { return c->fields[i].column; }

const char *bem_csv_field(const bem_csv *c, size_t i, size_t *len)
{
    if (len) *len = c->fields[i].len;
    return c->fbuf + c->fields[i].start;
}

typedef struct {
    const char *s;
    size_t i;
} field_ref;

static int by_text_then_index(const void *a, const void *b)
{
    const field_ref *x = a, *y = b;
    int d = strcmp(x->s, y->s);
    return d ? d : (x->i > y->i) - (x->i < y->i);
}

size_t bem_csv_first_repeat(const bem_csv *c)
{
    const size_t n = c->nfields;
    if (n < 2) return n;
    field_ref *r = malloc(n * sizeof *r);
    if (!r) return SIZE_MAX;
    for (size_t i = 0; i < n; i++) r[i] = (field_ref){bem_csv_field(c, i, NULL), i};
    qsort(r, n, sizeof *r, by_text_then_index);
    size_t first = n;
    /* In a run of equal texts the second is the earliest repeat of that text. */
    for (size_t k = 1; k < n; k++)
        if (r[k].i < first && strcmp(r[k - 1].s, r[k].s) == 0 &&
            (k < 2 || strcmp(r[k - 2].s, r[k].s) != 0))
            first = r[k].i;
    free(r);
    return first;
}

void bem_csv_close(bem_csv *c)
{
    if (!c) return;
    if (c->mode == RAW_GZIP || c->mode == RAW_GZIP_BETWEEN) inflateEnd(&c->zs);
    if (c->fd >= 0) close(c->fd);
    bem_mat_close(c->mat);
    BEM_FREE(c->raw, c->header, c->made, c->name, c->buf, c->line, c->fbuf, c->fields, c);
}

static bem_csv *csv_alloc(const char *name, bem_error *err)
{
    bem_csv *c = calloc(1, sizeof *c);
    if (c) {
        c->fd = -1;
        c->name = bem_quote_name(name); /* only ever shown in messages */
        c->buf = malloc(CHUNK);
        c->line_cap = 256;
        c->line = malloc(c->line_cap);
        c->first_line = 1;
    }
    if (!c || !c->name || !c->buf || !c->line) {
        bem_csv_close(c);
        bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", name);
        return NULL;
    }
    return c;
}

bem_csv *bem_csv_open(const char *path, bem_error *err)
{
    const int is_stdin = strcmp(path, "-") == 0;
    const char *name = is_stdin ? "<stdin>" : path;
    int fd = is_stdin ? dup(STDIN_FILENO) : open(path, O_RDONLY);
    struct stat st;
    const int have_stat = fd >= 0 && fstat(fd, &st) == 0;
    const int dir = have_stat && S_ISDIR(st.st_mode);
    if (fd < 0 || dir) {
        const int e = errno;
        char *q = bem_quote_name(name);
        if (dir) bem_error_set(err, BEM_ERR_IO, "%s: is a directory, expected a file", q ? q : "?");
        else bem_error_set(err, BEM_ERR_IO, "%s: cannot open: %s", q ? q : "?", strerror(e));
        free(q);
        if (fd >= 0) close(fd);
        return NULL;
    }
    bem_csv *c = csv_alloc(name, err);
    if (!c) {
        close(fd);
        return NULL;
    }
    /* A MAT-file is told by its header; libmatio reads it by name, so a
     * regular file only (not standard input or a pipe). */
    c->stream = is_stdin || !have_stat || !S_ISREG(st.st_mode);
    unsigned char head[128];
    if (!is_stdin && have_stat && S_ISREG(st.st_mode) && pread(fd, head, sizeof head, 0) == (ssize_t)sizeof head &&
        bem_mat_magic(head, sizeof head)) {
        close(fd);
        c->mat = bem_mat_open(path, name, err);
        if (!c->mat) {
            bem_csv_close(c);
            return NULL;
        }
        return c;
    }
    c->fd = fd;
    c->raw = malloc(RAW_CHUNK);
    if (!c->raw) {
        bem_csv_close(c);
        bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", name);
        return NULL;
    }
    return c;
}

bem_csv *bem_csv_open_mem(const char *name, const void *data, size_t size, bem_error *err)
{
    bem_csv *c = csv_alloc(name, err);
    if (!c) return NULL;
    c->mem = data;
    c->mem_size = size;
    return c;
}

/* More raw bytes after the keep unread ones at zs.next_in; raw_eof at the
 * end of the file. */
static bem_status read_raw(bem_csv *c, bem_error *err)
{
    const size_t keep = c->zs.avail_in;
    if (keep) memmove(c->raw, c->zs.next_in, keep);
    ssize_t n;
    do n = read(c->fd, c->raw + keep, RAW_CHUNK - keep);
    while (n < 0 && errno == EINTR);
    if (n < 0)
        return bem_error_set(err, BEM_ERR_IO, "%s:%ld: read error (%s)", c->name, c->line_no + 1,
                             strerror(errno));
    if (n == 0) c->raw_eof = 1;
    c->zs.next_in = c->raw;
    c->zs.avail_in = (uInt)(keep + (size_t)n);
    return BEM_OK;
}

/* Text from a file: gzip is detected from its content, not from its name
 * (FORMAT.md). Members follow one another; anything else after the last one
 * is an error, as a fitting tool must not fit half a file (gzip(1) only
 * warns "trailing garbage ignored"). */
static bem_status fill_file(bem_csv *c, bem_error *err)
{
    for (;;) {
        /* Two bytes decide whether a gzip member starts here. */
        if ((c->mode == RAW_UNKNOWN || c->mode == RAW_GZIP_BETWEEN) && c->zs.avail_in < 2 &&
            !c->raw_eof) {
            bem_status st = read_raw(c, err);
            if (st != BEM_OK) return st;
            continue;
        }
        const int magic = c->zs.avail_in >= 2 && c->zs.next_in[0] == 0x1f && c->zs.next_in[1] == 0x8b;
        if (c->mode == RAW_UNKNOWN) {
            if (!magic) {
                c->mode = RAW_PLAIN;
                continue;
            }
            if (inflateInit2(&c->zs, 15 + 16) != Z_OK)
                return bem_error_set(err, BEM_ERR_NOMEM, "%s: cannot start decompression", c->name);
            c->mode = RAW_GZIP;
        }
        if (c->mode == RAW_PLAIN) {
            if (c->zs.avail_in == 0 && !c->raw_eof) {
                bem_status st = read_raw(c, err);
                if (st != BEM_OK) return st;
            }
            size_t n = c->zs.avail_in < CHUNK ? c->zs.avail_in : CHUNK;
            memcpy(c->buf, c->zs.next_in, n);
            c->zs.next_in += n;
            c->zs.avail_in -= (uInt)n;
            c->buf_len = n;
            return BEM_OK;
        }
        if (c->mode == RAW_GZIP_BETWEEN) {
            if (c->zs.avail_in == 0) return BEM_OK; /* the end, after a whole member */
            if (!magic)
                return bem_error_set(err, BEM_ERR_FORMAT,
                                     "%s:%ld: data after the end of the gzip stream that is not "
                                     "another gzip member (a file appended to a compressed one?)",
                                     c->name, c->line_no + 1);
            inflateReset(&c->zs);
            c->mode = RAW_GZIP;
        }
        if (c->zs.avail_in == 0) {
            if (c->raw_eof)
                return bem_error_set(err, BEM_ERR_FORMAT,
                                     "%s:%ld: truncated gzip data (the file ends inside the "
                                     "compressed stream)",
                                     c->name, c->line_no + 1);
            bem_status st = read_raw(c, err);
            if (st != BEM_OK) return st;
            continue;
        }
        c->zs.next_out = c->buf;
        c->zs.avail_out = CHUNK;
        const int ret = inflate(&c->zs, Z_NO_FLUSH);
        if (ret == Z_STREAM_END) c->mode = RAW_GZIP_BETWEEN;
        else if (ret != Z_OK && ret != Z_BUF_ERROR)
            return bem_error_set(err, ret == Z_MEM_ERROR ? BEM_ERR_NOMEM : BEM_ERR_FORMAT,
                                 "%s:%ld: corrupt gzip data (%s)", c->name, c->line_no + 1,
                                 c->zs.msg ? c->zs.msg : "inflate failed");
        c->buf_len = CHUNK - c->zs.avail_out;
        if (c->buf_len > 0) return BEM_OK;
    }
}

static bem_status fill(bem_csv *c, bem_error *err)
{
    c->buf_pos = 0;
    c->buf_len = 0;
    if (c->mat) {
        c->buf_len = bem_mat_read(c->mat, c->buf, CHUNK);
        if (bem_mat_failed(c->mat))
            return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", c->name);
    } else if (c->mem) {
        size_t n = c->mem_size - c->mem_pos;
        if (n > CHUNK) n = CHUNK;
        memcpy(c->buf, c->mem + c->mem_pos, n);
        c->mem_pos += n;
        c->buf_len = n;
    } else if (c->fd >= 0) {
        bem_status st = fill_file(c, err);
        if (st != BEM_OK) return st;
    }
    if (c->buf_len == 0) c->eof = 1;
    return BEM_OK;
}

/* Read the next physical line into c->line without its line end. *got = 0 at EOF. */
static bem_status read_line(bem_csv *c, int *got, bem_error *err)
{
    c->line_len = 0;
    *got = 0;
    for (;;) {
        if (c->buf_pos == c->buf_len) {
            if (c->eof) break;
            bem_status st = fill(c, err);
            if (st != BEM_OK) return st;
            if (c->eof) break;
        }
        const unsigned char *start = c->buf + c->buf_pos;
        size_t avail = c->buf_len - c->buf_pos;
        const unsigned char *nl = memchr(start, '\n', avail);
        size_t take = nl ? (size_t)(nl - start) : avail;
        if (c->line_len + take + 1 > c->line_cap) {
            size_t cap = c->line_cap;
            while (cap < c->line_len + take + 1) cap *= 2;
            if (cap > MAX_LINE)
                return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld: line longer than %zu MiB",
                                     c->name, c->line_no + 1, MAX_LINE >> 20);
            char *p = realloc(c->line, cap);
            if (!p) return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", c->name);
            c->line = p;
            c->line_cap = cap;
        }
        memcpy(c->line + c->line_len, start, take);
        c->line_len += take;
        *got = 1;
        if (nl) {
            c->buf_pos += take + 1;
            break;
        }
        c->buf_pos += take;
    }
    if (!*got) return BEM_OK;
    c->line_no++;
    c->line[c->line_len] = '\0';
    if (c->line_len > 0 && c->line[c->line_len - 1] == '\r') c->line[--c->line_len] = '\0';
    if (c->line_no == 1 && strncmp(c->line, "MATLAB ", 7) == 0 && strstr(c->line, "MAT-file"))
        return bem_error_set(err, BEM_ERR_FORMAT,
                             c->stream ? "%s: a MAT-file, which is read from a named file only "
                                         "(libmatio cannot read a stream); give its name"
                                       : "%s: starts as a MAT-file, but its 128-byte header is "
                                         "incomplete (damaged or truncated?)",
                             c->name);
    if (memchr(c->line, '\0', c->line_len))
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s:%ld: binary data (NUL byte), expected comma-separated text",
                             c->name, c->line_no);
    /* Old Mac spreadsheets end lines with a bare CR: the whole file would be
     * one line, and its messages unreadable. */
    const char *cr = memchr(c->line, '\r', c->line_len);
    if (cr)
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s:%ld:%ld: carriage return inside a line (classic Mac line "
                             "ends?); expected LF or CRLF line ends",
                             c->name, c->line_no, (long)(cr - c->line) + 1);
    return BEM_OK;
}

static int is_blank(int ch) { return ch == ' ' || ch == '\t'; }

static bem_status add_field(bem_csv *c, size_t start, size_t len, long column, bem_error *err)
{
    if (!bem_grow(&c->fields, &c->fields_cap, c->nfields + 1, sizeof *c->fields, 64))
        return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", c->name);

    c->fields[c->nfields++] = (field){start, len, column};
    return BEM_OK;
}

/* Split c->line into fields. Quoted fields may contain commas and doubled
 * quotes; blanks around a field (outside quotes) are dropped. */
static bem_status split(bem_csv *c, const char *text, bem_error *err)
{
    size_t n = strlen(text);
    if (n + 1 > c->fbuf_cap) {
        char *p = realloc(c->fbuf, n + 1);
        if (!p) return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", c->name);
        c->fbuf = p;
        c->fbuf_cap = n + 1;
    }
    const long col0 = (long)(text - c->line) + 1;
    size_t i = 0, out = 0;
    c->nfields = 0;
    for (;;) {
        while (i < n && is_blank(text[i])) i++;
        size_t start = out;
        long column = col0 + (long)i;
        if (i < n && text[i] == '"') {
            i++;
            for (;;) {
                if (i >= n)
                    return bem_error_set(err, BEM_ERR_FORMAT,
                                         "%s:%ld:%ld: unterminated quoted field", c->name,
                                         c->line_no, column);
                if (text[i] == '"') {
                    if (i + 1 < n && text[i + 1] == '"') {
                        c->fbuf[out++] = '"';
                        i += 2;
                        continue;
                    }
                    i++;
                    break;
                }
                c->fbuf[out++] = text[i++];
            }
            while (i < n && is_blank(text[i])) i++;
            if (i < n && text[i] != ',') {
                char got[BEM_QUOTE_MAX];
                return bem_error_set(err, BEM_ERR_FORMAT,
                                     "%s:%ld:%ld: expected ',' after a quoted field, got '%s'",
                                     c->name, c->line_no, col0 + (long)i,
                                     bem_quote(text + i, 1, got));
            }
        } else {
            while (i < n && text[i] != ',') {
                if (text[i] == '"')
                    return bem_error_set(err, BEM_ERR_FORMAT,
                                         "%s:%ld:%ld: stray '\"' inside an unquoted field",
                                         c->name, c->line_no, col0 + (long)i);
                c->fbuf[out++] = text[i++];
            }
            while (out > start && is_blank(c->fbuf[out - 1])) out--;
        }
        bem_status st = add_field(c, start, out - start, column, err);
        if (st != BEM_OK) return st;
        c->fbuf[out++] = '\0';
        if (i >= n) break;
        i++; /* the comma */
    }
    return BEM_OK;
}

/* "bemfit VERSION WHAT" records how the table was made (the sums writer's
 * model options, FORMAT.md). Tables concatenated into one input must agree
 * on WHAT, or their rows mean different things; the version may differ. */
bem_status bem_csv_provenance(bem_csv *c, const char *made, bem_error *err)
{
    static const char tag[] = "bemfit ";
    const char *line = made;
    if (strncmp(line, tag, sizeof tag - 1) != 0) return BEM_OK;
    const char *what = strchr(line + sizeof tag - 1, ' ');
    if (!what) return BEM_OK;
    what++;
    if (!c->made) {
        if (!(c->made = strdup(what)))
            return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", c->name);
        c->made_line = c->line_no;
        return BEM_OK;
    }
    if (strcmp(what, c->made) == 0) return BEM_OK;
    /* Name the first word that differs ("chord=0.5" against "chord=0.75"). */
    const char *x = what, *y = c->made;
    for (;;) {
        const size_t nx = strcspn(x, " "), ny = strcspn(y, " ");
        if (nx != ny || strncmp(x, y, nx) != 0 || !x[nx] || !y[ny]) {
            char a[BEM_QUOTE_MAX], b[BEM_QUOTE_MAX];
            return bem_error_set(err, BEM_ERR_FORMAT,
                                 "%s:%ld: made with other options than the rows before it: '%s' "
                                 "here, '%s' at line %ld; rows made differently cannot be mixed",
                                 c->name, c->line_no, bem_quote(x, nx, a), bem_quote(y, ny, b),
                                 c->made_line);
        }
        x += nx + 1;
        y += ny + 1;
    }
}

bem_status bem_csv_next(bem_csv *c, int *got, bem_error *err)
{
    for (;;) {
        int have;
        bem_status st = read_line(c, &have, err);
        if (st != BEM_OK) return st;
        if (!have) {
            *got = 0;
            return BEM_OK;
        }
        const char *text = c->line;
        if (c->first_line) {
            c->first_line = 0;
            if ((unsigned char)text[0] == 0xEF && (unsigned char)text[1] == 0xBB &&
                (unsigned char)text[2] == 0xBF)
                text += 3;
        }
        const char *p = text;
        while (is_blank(*p)) p++;
        if (*p == '#') {
            p++;
            while (is_blank(*p)) p++;
            st = bem_csv_provenance(c, p, err);
            if (st != BEM_OK) return st;
            continue;
        }
        if (*p == '\0') continue;
        /* `cat a.csv b.csv` repeats the header: the same line again is not a
         * record, in a table of any kind. */
        if (c->header && strcmp(text, c->header) == 0) continue;
        if (!c->header && !(c->header = strdup(text)))
            return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", c->name);
        st = split(c, text, err);
        if (st != BEM_OK) return st;
        *got = 1;
        return BEM_OK;
    }
}
