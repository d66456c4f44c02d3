/* The element structure of a v5 MAT-file checked (matv5.h), after "MAT-File
 * Format" (The MathWorks, R2024a): a data element is an 8-byte tag (type,
 * byte count) and its data padded to 8 bytes, or a small element whose
 * count (at most 4) sits in the tag's upper half; a variable is a miMATRIX
 * element of sub-elements, or a miCOMPRESSED element whose zlib stream
 * inflates to one. The walk reads each tag, holds its count to the bytes
 * that enclose it and skips the data, so it costs one read of the file (and
 * one inflation of its compressed variables) and constant memory. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/types.h>

#include <zlib.h>

#include "bemfit/core/quote.h"
#include "matv5.h"

enum {
    MI_INT8 = 1,
    MI_INT32 = 5,
    MI_UINT32 = 6,
    MI_SINGLE = 7,
    MI_DOUBLE = 9,
    MI_INT64 = 12,
    MI_UINT64 = 13,
    MI_MATRIX = 14,
    MI_COMPRESSED = 15,
    MX_CELL = 1,
    MX_STRUCT = 2,
    MX_OBJECT = 3,
    MX_CHAR = 4,
    MX_SPARSE = 5,
    MX_DOUBLE = 6,
    MX_UINT64 = 15,
    MX_FUNCTION = 16,
    FLAG_COMPLEX = 0x0800,
    TAG_BYTES = 8,
    /* deflate expands by at most 1032:1 (zlib's technical details) */
    MAX_INFLATE_RATIO = 1032,
    MAX_DEPTH = 32, /* cells and structs nested deeper are refused */
    MAX_RANK = 64,
    NAME_MAX_SHOWN = 63 /* MATLAB's namelengthmax */
};

typedef struct {
    FILE *f;
    int big;                /* the file's numbers are big-endian */
    int inflating;          /* reading a miCOMPRESSED element's stream */
    z_stream z;
    uintmax_t zleft;        /* compressed bytes not yet given to inflate */
    unsigned char in[1 << 14];
    const char *why;        /* what is damaged or refused, or NULL */
    int unsupported;        /* why is a kind of array, not damage */
    char name[NAME_MAX_SHOWN + 1]; /* the variable's, once read */
} walk;

typedef struct {
    uint32_t type;
    uint32_t bytes;
    int small;              /* the data are in the tag's second word */
    unsigned char data[4];
} tag;

static uint32_t word(const walk *w, const unsigned char *p)
{
    return w->big ? (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3]
                  : (uint32_t)p[3] << 24 | (uint32_t)p[2] << 16 | (uint32_t)p[1] << 8 | p[0];
}

/* Exactly n bytes into p; 0 when the file or the stream ends first. */
static int get(walk *w, unsigned char *p, size_t n)
{
    if (!w->inflating) return fread(p, 1, n, w->f) == n;
    w->z.next_out = p;
    w->z.avail_out = (uInt)n;
    while (w->z.avail_out > 0) {
        if (w->z.avail_in == 0 && w->zleft > 0) {
            const size_t k = w->zleft < sizeof w->in ? (size_t)w->zleft : sizeof w->in;
            if (fread(w->in, 1, k, w->f) != k) return 0;
            w->zleft -= k;
            w->z.next_in = w->in;
            w->z.avail_in = (uInt)k;
        }
        const int r = inflate(&w->z, Z_NO_FLUSH);
        if (r == Z_STREAM_END) return w->z.avail_out == 0;
        if (r != Z_OK && !(r == Z_BUF_ERROR && (w->z.avail_in > 0 || w->zleft > 0))) return 0;
    }
    return 1;
}

static int skip(walk *w, uintmax_t n)
{
    unsigned char scratch[4096];
    if (!w->inflating) return n == 0 || fseeko(w->f, (off_t)n, SEEK_CUR) == 0;
    while (n > 0) {
        const size_t k = n < sizeof scratch ? (size_t)n : sizeof scratch;
        if (!get(w, scratch, k)) return 0;
        n -= k;
    }
    return 1;
}

static int damaged(walk *w, const char *why)
{
    if (!w->why) w->why = why;
    return 0;
}

/* An array that no column can be, refused before libmatio reads it. */
static int refused(walk *w, const char *why)
{
    if (!w->why) w->unsupported = 1;
    return damaged(w, why);
}

/* The next element's tag, its bytes (with padding) taken from *left. */
static int next_tag(walk *w, tag *t, uintmax_t *left)
{
    unsigned char b[TAG_BYTES];
    if (*left < TAG_BYTES) return damaged(w, "an element's tag runs past the end of its variable");
    if (!get(w, b, TAG_BYTES)) return damaged(w, "the data end inside an element's tag");
    *left -= TAG_BYTES;
    const uint32_t first = word(w, b);
    t->small = first >> 16 != 0;
    if (t->small) {
        t->type = first & 0xffff;
        t->bytes = first >> 16;
        memcpy(t->data, b + 4, sizeof t->data);
        return t->bytes <= 4 || damaged(w, "a small element of more than 4 bytes");
    }
    t->type = first;
    t->bytes = word(w, b + 4);
    if (t->bytes > *left)
        return damaged(w, "an element declares more bytes than its variable holds");
    return 1;
}

/* The data of t, padded to 8 bytes, its first cap bytes copied to p (p may
 * be NULL when cap is 0), the rest skipped. */
static int take_data(walk *w, const tag *t, uintmax_t *left, unsigned char *p, size_t cap)
{
    const size_t copy = cap < t->bytes ? cap : t->bytes;
    if (t->small) {
        if (copy > 0) memcpy(p, t->data, copy);
        return 1;
    }
    uintmax_t pad = (TAG_BYTES - t->bytes % TAG_BYTES) % TAG_BYTES;
    if (pad > *left - t->bytes) pad = *left - t->bytes; /* the last may go unpadded */
    *left -= t->bytes + pad;
    if ((copy > 0 && !get(w, p, copy)) || !skip(w, t->bytes - copy + pad))
        return damaged(w, "the data end inside an element");
    return 1;
}

/* The rest of an element, which nothing here reads. */
static int rest(walk *w, uintmax_t left)
{
    return skip(w, left) || damaged(w, "the data end inside an array");
}

static int matrix(walk *w, uintmax_t left, int depth);

/* count miMATRIX elements, each at least a tag, as cells and fields are. */
static int elements(walk *w, uintmax_t count, uintmax_t *left, int depth)
{
    if (count > *left / TAG_BYTES)
        return damaged(w, "more cells or fields declared than the array holds");
    for (uintmax_t i = 0; i < count; i++) {
        tag t;
        if (!next_tag(w, &t, left)) return 0;
        if (t.type != MI_MATRIX || t.small) return damaged(w, "a cell or field that is not an array");
        *left -= t.bytes;
        if (t.bytes > 0 && !matrix(w, t.bytes, depth + 1)) return 0;
    }
    return 1;
}

/* A struct's (or object's) field names, then its numel * fields arrays. */
static int fields(walk *w, uintmax_t numel, uintmax_t *left, int depth)
{
    tag t;
    unsigned char b[4];
    if (!next_tag(w, &t, left)) return 0;
    if (t.type != MI_INT32 || t.bytes != 4) return damaged(w, "a struct without its field name length");
    if (!take_data(w, &t, left, b, 4)) return 0;
    const uint32_t len = word(w, b);
    if (!next_tag(w, &t, left)) return 0;
    if (t.type != MI_INT8 || (len == 0 && t.bytes > 0))
        return damaged(w, "a struct without its field names");
    if (!take_data(w, &t, left, NULL, 0)) return 0;
    const uintmax_t nfields = len ? t.bytes / len : 0;
    if (nfields > 0 && numel > UINTMAX_MAX / nfields)
        return damaged(w, "more cells or fields declared than the array holds");
    return elements(w, numel * nfields, left, depth);
}

/* A char or numeric array's real part and, when complex, its imaginary
 * part: no element is stored in less than a byte. */
static int parts(walk *w, uintmax_t numel, int complex, uintmax_t *left)
{
    if (numel == 0 && *left < TAG_BYTES) return 1;
    for (int k = 0; k < 1 + complex; k++) {
        tag t;
        if (!next_tag(w, &t, left) || !take_data(w, &t, left, NULL, 0)) return 0;
        if (numel > t.bytes) return damaged(w, "an array declares more elements than its data hold");
    }
    return 1;
}

/* A sparse array's row indices, column starts and values (and imaginary
 * parts), which libmatio reads one after another whatever encloses them:
 * indices of another type would shift it off the elements' boundaries. */
static int sparse(walk *w, int complex, uintmax_t *left)
{
    for (int k = 0; k < 3 + complex; k++) {
        tag t;
        if (!next_tag(w, &t, left)) return 0;
        const int number = (t.type >= MI_INT8 && t.type <= MI_SINGLE) || t.type == MI_DOUBLE ||
                           t.type == MI_INT64 || t.type == MI_UINT64;
        if (k < 2 && t.type != MI_INT32 && t.type != MI_UINT32) /* MATLAB's, libmatio's */
            return damaged(w, "a sparse array whose indices are not 32-bit integers");
        if (!number) return damaged(w, "a sparse array whose values are not numbers");
        if (!take_data(w, &t, left, NULL, 0)) return 0;
    }
    return 1;
}

/* One miMATRIX element's content of left bytes: array flags, dimensions,
 * name, then what its class holds. */
static int matrix(walk *w, uintmax_t left, int depth)
{
    if (depth > MAX_DEPTH) return damaged(w, "cells or structs nested more than 32 deep");
    tag t;
    unsigned char b[4 * MAX_RANK];
    if (!next_tag(w, &t, &left)) return 0;
    if (t.type != MI_UINT32 || t.bytes != 8) return damaged(w, "an array without its flags");
    if (!take_data(w, &t, &left, b, 8)) return 0;
    const uint32_t flags = word(w, b), klass = flags & 0xff;
    /* Arrays whose elements are stored one by one; a sparse or opaque
     * array's dimensions say nothing of its bytes. */
    const int dense = klass == MX_CELL || klass == MX_STRUCT || klass == MX_OBJECT ||
                      klass == MX_CHAR || (klass >= MX_DOUBLE && klass <= MX_UINT64);

    if (!next_tag(w, &t, &left)) return 0;
    if (t.type != MI_INT32 || t.small || t.bytes < 8 || t.bytes % 4 != 0 || t.bytes > sizeof b)
        return damaged(w, "an array without its dimensions (2 to 64 of them)");
    if (!take_data(w, &t, &left, b, sizeof b)) return 0;
    uintmax_t numel = 1;
    for (uint32_t k = 0; k < t.bytes / 4; k++) {
        const uint32_t d = word(w, b + 4 * k);
        if (d > INT32_MAX) return damaged(w, "a negative dimension");
        if (!dense) continue;
        /* No dimension outgrows its array's bytes, not even one of an
         * empty array (a thousand empty rows of text in a few bytes). */
        if (d > left) return damaged(w, "a dimension larger than its array's bytes");
        if (d > 0 && numel > UINTMAX_MAX / d)
            return damaged(w, "an array declares more elements than its data hold");
        numel *= d;
    }

    if (!next_tag(w, &t, &left)) return 0;
    if (t.type != MI_INT8) return damaged(w, "an array without its name");
    unsigned char nm[NAME_MAX_SHOWN];
    if (!take_data(w, &t, &left, nm, sizeof nm)) return 0;
    if (depth == 0) {
        const size_t n = t.bytes < sizeof nm ? t.bytes : sizeof nm;
        memcpy(w->name, nm, n);
        w->name[n] = '\0';
    }

    /* libmatio allocates a pointer for each element of a function handle
     * as its dimensions say, and does not free what it read into them; no
     * column is one, so the file is refused before libmatio reads it. */
    if (klass == MX_FUNCTION) return refused(w, "a function handle, not numbers or text");
    int ok = 1;
    if (klass == MX_CELL) {
        ok = elements(w, numel, &left, depth);
    } else if (klass == MX_STRUCT || klass == MX_OBJECT) {
        if (klass == MX_OBJECT)
            ok = next_tag(w, &t, &left) && take_data(w, &t, &left, NULL, 0);
        ok = ok && fields(w, numel, &left, depth);
    } else if (dense) {
        ok = parts(w, numel, (flags & FLAG_COMPLEX) != 0, &left);
    } else if (klass == MX_SPARSE) {
        ok = sparse(w, (flags & FLAG_COMPLEX) != 0, &left);
    } else {
        /* opaque classes: their sub-elements fit */
        while (ok && left >= TAG_BYTES) ok = next_tag(w, &t, &left) && take_data(w, &t, &left, NULL, 0);
    }
    return ok && rest(w, left);
}

/* A miCOMPRESSED element of bytes: the array its stream inflates to. */
static int compressed(walk *w, uint32_t bytes)
{
    memset(&w->z, 0, sizeof w->z);
    if (inflateInit(&w->z) != Z_OK) return damaged(w, "zlib cannot start (out of memory)");
    w->inflating = 1;
    w->zleft = bytes;
    uintmax_t most = (uintmax_t)bytes * MAX_INFLATE_RATIO + TAG_BYTES;
    tag t;
    int ok = next_tag(w, &t, &most);
    if (ok && (t.type != MI_MATRIX || t.small))
        ok = damaged(w, "compressed data that are not an array");
    if (ok && t.bytes == 0)
        ok = damaged(w, "a compressed variable of 0 bytes (no flags, dimensions or name)");
    ok = ok && matrix(w, t.bytes, 0);
    inflateEnd(&w->z);
    w->inflating = 0;
    return ok;
}

bem_status bem_matv5_check(const char *path, const char *name, bem_error *err)
{
    FILE *f = fopen(path, "rb");
    if (!f) return bem_error_set(err, BEM_ERR_IO, "%s: cannot open", name);
    walk w = {.f = f};
    unsigned char head[128];
    off_t size = -1, at = sizeof head;
    if (fread(head, 1, sizeof head, f) == sizeof head && fseeko(f, 0, SEEK_END) == 0)
        size = ftello(f);
    w.big = head[126] == 'M';
    const unsigned version = w.big ? (unsigned)head[124] << 8 | head[125]
                                   : (unsigned)head[125] << 8 | head[124];
    if (size >= 0 && version != 0x0100) size = 0; /* v7.3: HDF5 checks its own */
    size_t var = 0;
    while (size >= at && !w.why) {
        unsigned char b[TAG_BYTES];
        if (fseeko(f, at, SEEK_SET) != 0) break;
        const size_t got = fread(b, 1, sizeof b, f);
        if (got == 0) break;
        var++;
        w.name[0] = '\0';
        if (got < sizeof b) {
            damaged(&w, "the file ends inside a variable's tag");
            break;
        }
        const uint32_t type = word(&w, b), bytes = word(&w, b + 4);
        if (type >> 16 != 0) { /* a small element: nothing to read */
            at += TAG_BYTES;
            continue;
        }
        if ((uintmax_t)bytes > (uintmax_t)(size - at - TAG_BYTES))
            damaged(&w, "a variable declares more bytes than the file holds");
        else if (type == MI_MATRIX && bytes == 0)
            /* A variable has at least flags, dimensions and a name; libmatio
             * reads them from the bytes after an empty one, whatever they are. */
            damaged(&w, "a variable of 0 bytes (no flags, dimensions or name)");
        else if (type == MI_MATRIX)
            matrix(&w, bytes, 0);
        else if (type == MI_COMPRESSED)
            compressed(&w, bytes);
        if (!w.why) at += TAG_BYTES + (off_t)bytes;
    }
    const int read_error = ferror(f);
    fclose(f);
    if (size < 0 || read_error) return bem_error_set(err, BEM_ERR_IO, "%s: cannot read", name);
    if (!w.why) return BEM_OK;
    char q[BEM_QUOTE_MAX];
    const char *tail = w.unsupported ? "" : " (a damaged or truncated MAT-file)";
    if (w.name[0])
        return bem_error_set(err, BEM_ERR_FORMAT, "%s: variable %zu ('%s', at byte %jd): %s%s",
                             name, var, bem_quote(w.name, strlen(w.name), q), (intmax_t)at, w.why,
                             tail);
    return bem_error_set(err, BEM_ERR_FORMAT, "%s: variable %zu (at byte %jd): %s%s", name, var,
                         (intmax_t)at, w.why, tail);
}
