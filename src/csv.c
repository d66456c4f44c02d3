#include <errno.h>
#include <fcntl.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "bemfit/csv.h"

#define CHUNK 65536
#define MAX_LINE ((size_t)256 << 20) /* longer lines are an error, not a memory blow-up */

typedef struct {
    size_t start; /* offset in fbuf */
    size_t len;
    long column;  /* 1-based byte column in the line */
} field;

struct bem_csv {
    char *name;
    gzFile gz;                /* file input; NULL for memory input */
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

void bem_csv_close(bem_csv *c)
{
    if (!c) return;
    if (c->gz) gzclose(c->gz);
    free(c->name);
    free(c->buf);
    free(c->line);
    free(c->fbuf);
    free(c->fields);
    free(c);
}

static bem_csv *csv_alloc(const char *name, bem_error *err)
{
    bem_csv *c = calloc(1, sizeof *c);
    if (c) {
        c->name = strdup(name);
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
    if (fd < 0) {
        bem_error_set(err, BEM_ERR_IO, "%s: cannot open: %s", name, strerror(errno));
        return NULL;
    }
    struct stat st;
    if (fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
        close(fd);
        bem_error_set(err, BEM_ERR_IO, "%s: is a directory, expected a file", name);
        return NULL;
    }
    bem_csv *c = csv_alloc(name, err);
    if (!c) {
        close(fd);
        return NULL;
    }
    /* gzdopen reads gzip and passes plain text through unchanged, which is
     * exactly "detected from content, not from the name". */
    c->gz = gzdopen(fd, "rb");
    if (!c->gz) {
        close(fd);
        bem_csv_close(c);
        bem_error_set(err, BEM_ERR_NOMEM, "%s: cannot start decompression", name);
        return NULL;
    }
    gzbuffer(c->gz, 1 << 17);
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

static bem_status fill(bem_csv *c, bem_error *err)
{
    c->buf_pos = 0;
    c->buf_len = 0;
    if (c->mem) {
        size_t n = c->mem_size - c->mem_pos;
        if (n > CHUNK) n = CHUNK;
        memcpy(c->buf, c->mem + c->mem_pos, n);
        c->mem_pos += n;
        c->buf_len = n;
    } else if (c->gz) {
        int n = gzread(c->gz, c->buf, CHUNK);
        int code;
        const char *msg = gzerror(c->gz, &code);
        if (n < 0) {
            if (code == Z_ERRNO) msg = strerror(errno);
            /* zlib prefixes its own name for the descriptor, "<fd:3>: ". */
            const char *colon = msg[0] == '<' ? strstr(msg, ">: ") : NULL;
            if (colon) msg = colon + 3;
            return bem_error_set(err, code == Z_ERRNO ? BEM_ERR_IO : BEM_ERR_FORMAT,
                                 "%s:%ld: %s (%s)", c->name, c->line_no + 1,
                                 code == Z_ERRNO ? "read error" : "corrupt gzip data", msg);
        }
        /* gzread returns what it has when the file ends inside a gzip
         * stream and reports that only as Z_BUF_ERROR (zlib.h, gzread). */
        if (code == Z_BUF_ERROR)
            return bem_error_set(err, BEM_ERR_FORMAT,
                                 "%s:%ld: truncated gzip data (the file ends inside the "
                                 "compressed stream)",
                                 c->name, c->line_no + 1);
        c->buf_len = (size_t)n;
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
    if (c->nfields == c->fields_cap) {
        size_t cap = c->fields_cap ? 2 * c->fields_cap : 64;
        field *p = realloc(c->fields, cap * sizeof *p);
        if (!p) return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", c->name);
        c->fields = p;
        c->fields_cap = cap;
    }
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
                char got[BEM_CSV_QUOTE_MAX];
                return bem_error_set(err, BEM_ERR_FORMAT,
                                     "%s:%ld:%ld: expected ',' after a quoted field, got '%s'",
                                     c->name, c->line_no, col0 + (long)i,
                                     bem_csv_quote(text + i, 1, got));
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
        if (*p == '\0' || *p == '#') continue;
        st = split(c, text, err);
        if (st != BEM_OK) return st;
        *got = 1;
        return BEM_OK;
    }
}

/* ---- decimal to double, correctly rounded ----
 *
 * Most numbers in a data file have at most 19 significant digits and a
 * small decimal exponent; for them the value m 10^e (m < 2^64) is rounded
 * here exactly, without strtod's multiple-precision arithmetic:
 *   - m <= 2^53, |e| <= 22: m and 10^|e| are exact doubles, so one IEEE
 *     multiplication or division is the correctly rounded result (Clinger
 *     1990, "How to read floating point numbers accurately");
 *   - 0 <= e <= 19: m 10^e is an exact 128-bit integer, rounded once;
 *   - -27 <= e < 0: m 10^e = m / 5^|e| 2^-|e| with 5^|e| < 2^63, a 128-bit
 *     division whose quotient carries 55+ bits and whose remainder is the
 *     sticky bit, rounded once.
 * Everything else (more digits, larger exponents) goes to strtod. The test
 * suite checks the result bitwise against strtod. */

static const double exact_pow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                       1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                       1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

#if defined(__SIZEOF_INT128__)
__extension__ typedef unsigned __int128 u128;

/* 2^e for a normal result, from its bits. */
static double pow2(int e)
{
    uint64_t bits = (uint64_t)(1023 + e) << 52;
    double d;
    memcpy(&d, &bits, sizeof d);
    return d;
}

static int bit_length(u128 x)
{
    uint64_t hi = (uint64_t)(x >> 64), lo = (uint64_t)x;
    return hi ? 128 - __builtin_clzll(hi) : lo ? 64 - __builtin_clzll(lo) : 0;
}

/* q 2^e2 rounded to nearest, ties to even; `sticky` says that the exact
 * value is a little more than q (nonzero bits below q's last). q > 0 and,
 * when sticky, q has at least 55 bits, so the rounding bit lies within q. */
static double round_u128(u128 q, int sticky, int e2)
{
    const int nb = bit_length(q);
    if (nb <= 53) return (double)(uint64_t)q * pow2(e2);
    const int sh = nb - 53;
    uint64_t m = (uint64_t)(q >> sh);
    const u128 rem = q & (((u128)1 << sh) - 1), half = (u128)1 << (sh - 1);
    if (rem > half || (rem == half && (sticky || (m & 1)))) m++;
    return (double)m * pow2(e2 + sh);
}
#endif

/* The correctly rounded m 10^e if one of the fast cases applies. */
static int decimal_fast(uint64_t m, long e, double *out)
{
#if FLT_EVAL_METHOD == 0
    if (m <= (UINT64_C(1) << 53) && e >= -22 && e <= 22) {
        *out = e < 0 ? (double)m / exact_pow10[-e] : (double)m * exact_pow10[e];
        return 1;
    }
#endif
#if defined(__SIZEOF_INT128__)
    if (e >= 0 && e <= 19) {
        u128 p = 1;
        for (long k = 0; k < e; k++) p *= 10;
        *out = round_u128((u128)m * p, 0, 0);
        return 1;
    }
    if (e < 0 && e >= -27) {
        const int k = (int)-e;
        uint64_t d = 1;
        for (int j = 0; j < k; j++) d *= 5;
        int sh = 56 - bit_length(m) + bit_length(d);
        if (sh < 0) sh = 0;
        const u128 num = (u128)m << sh;
        const u128 q = num / d;
        *out = round_u128(q, num % d != 0, -sh - k);
        return 1;
    }
#endif
    return 0;
}

static int is_digit(char ch) { return ch >= '0' && ch <= '9'; }

bem_status bem_parse_double(const char *s, size_t len, double *out)
{
    /* Check the grammar first: strtod would also take "nan", "inf", hex
     * floats and leading blanks, none of which FORMAT.md allows. */
    size_t i = 0;
    int neg = 0;
    if (i < len && (s[i] == '+' || s[i] == '-')) neg = s[i++] == '-';
    const size_t int0 = i;
    while (i < len && is_digit(s[i])) i++;
    const size_t int1 = i;
    size_t frac0 = i, frac1 = i;
    if (i < len && s[i] == '.') {
        frac0 = ++i;
        while (i < len && is_digit(s[i])) i++;
        frac1 = i;
    }
    if (int1 == int0 && frac1 == frac0) return BEM_ERR_FORMAT;
    long e10 = 0;
    if (i < len && (s[i] == 'e' || s[i] == 'E')) {
        size_t e = ++i;
        int eneg = 0;
        if (i < len && (s[i] == '+' || s[i] == '-')) eneg = s[i++] == '-', e++;
        for (; i < len && is_digit(s[i]); i++)
            if (e10 < 100000) e10 = 10 * e10 + (s[i] - '0');
        if (i == e) return BEM_ERR_FORMAT;
        if (eneg) e10 = -e10;
    }
    if (i != len) return BEM_ERR_FORMAT;

    /* The value is m 10^e10 with m the first 19 significant digits, exactly
     * so when the digits after them are zeros. */
    uint64_t m = 0;
    int nsig = 0, exact = 1;
    const size_t from[2] = {int0, frac0}, to[2] = {int1, frac1};
    for (int part = 0; part < 2; part++) {
        size_t p = from[part];
        if (nsig == 0) {
            for (; p < to[part] && s[p] == '0'; p++) e10 -= part; /* leading zeros */
            if (p == to[part]) continue;
        }
        size_t take = to[part] - p;
        if (take > (size_t)(19 - nsig)) take = (size_t)(19 - nsig);
        for (size_t k = 0; k < take; k++) m = 10 * m + (uint64_t)(s[p + k] - '0');
        nsig += (int)take;
        p += take;
        e10 += part ? -(long)take : (long)(to[part] - p);
        for (; p < to[part]; p++)
            if (s[p] != '0') exact = 0; /* a 20th significant digit: strtod's job */
    }
    if (exact && m == 0) {
        *out = neg ? -0.0 : 0.0;
        return BEM_OK;
    }
    double v;
    if (exact && decimal_fast(m, e10, &v)) {
        *out = neg ? -v : v;
        return BEM_OK;
    }
    char tmp[128], *end;
    const char *src = s;
    if (s[len] != '\0') { /* strtod needs a terminated string */
        if (len >= sizeof tmp) return BEM_ERR_FORMAT;
        memcpy(tmp, s, len);
        tmp[len] = '\0';
        src = tmp;
    }
    errno = 0;
    v = strtod(src, &end);
    if (!isfinite(v)) return BEM_ERR_RANGE;
    *out = v;
    return BEM_OK;
}

/* ---- double to decimal, "%.17g" ----
 *
 * |v| = m 2^e2 is scaled to the 17-digit integer D = round(|v| 10^(16-E)),
 * E = floor(log10 |v|), exactly in 128-bit arithmetic: m 5^p 2^(e2+p) for
 * p = 16 - E >= 0 (5^p < 2^75 for p <= 32), or m 2^(e2-q) / 5^q for q = -p
 * <= 27, the remainder deciding the rounding (to nearest, ties to even, as
 * printf rounds the exact binary value). The digits are then laid out by the
 * rules of %g: exponent form when E < -4 or E >= 17, trailing zeros dropped.
 * The test suite checks the text bitwise against snprintf. */

#if defined(__SIZEOF_INT128__)
/* round(|v| 10^p), or 0 when the scaling does not fit 128 bits. */
static uint64_t scaled_digits(uint64_t m, int e2, int p)
{
    u128 num, den = 1;
    if (p >= 0) {
        if (p > 32) return 0;
        num = m;
        for (int k = 0; k < p; k++) num *= 5;
        const int s = e2 + p;
        if (s >= 0) return bit_length(num) + s > 64 ? 0 : (uint64_t)(num << s);
        if (s <= -127) return 0;
        /* A division by 2^-s: a shift, and the bits shifted out decide. */
        u128 q = num >> -s;
        const u128 rem = num & ((((u128)1) << -s) - 1), half = ((u128)1) << (-s - 1);
        if (rem > half || (rem == half && (q & 1))) q++;
        return (uint64_t)q;
    } else {
        if (p < -27) return 0;
        uint64_t d = 1;
        for (int k = 0; k < -p; k++) d *= 5;
        const int s = e2 + p;
        num = m;
        den = d;
        if (s >= 0) {
            if (s > 127 - 53) return 0;
            num <<= s;
        } else {
            if (bit_length(den) - s > 127) return 0;
            den <<= -s;
        }
    }
    if (num >> 127 || den >> 127) return 0; /* 2 rem must not overflow */
    u128 q = num / den, rem = num - q * den;
    if (2 * rem > den || (2 * rem == den && (q & 1))) q++;
    return (uint64_t)q;
}
#endif

/* The 17 digits of dig (nd of them up to the last nonzero one) as %.17g lays
 * out a value of decimal exponent e10. */
static size_t layout_g17(const char dig[17], int nd, int e10, int neg, char *out)
{
    size_t o = 0;
    if (neg) out[o++] = '-';
    if (e10 < -4 || e10 >= 17) {
        out[o++] = dig[0];
        if (nd > 1) {
            out[o++] = '.';
            for (int i = 1; i < nd; i++) out[o++] = dig[i];
        }
        int ae = e10 < 0 ? -e10 : e10;
        out[o++] = 'e';
        out[o++] = e10 < 0 ? '-' : '+';
        if (ae >= 100) {
            out[o++] = (char)('0' + ae / 100);
            ae %= 100;
        }
        out[o++] = (char)('0' + ae / 10);
        out[o++] = (char)('0' + ae % 10);
    } else if (e10 >= 0) {
        for (int i = 0; i <= e10; i++) out[o++] = dig[i];
        if (nd > e10 + 1) {
            out[o++] = '.';
            for (int i = e10 + 1; i < nd; i++) out[o++] = dig[i];
        }
    } else {
        out[o++] = '0';
        out[o++] = '.';
        for (int i = 0; i < -e10 - 1; i++) out[o++] = '0';
        for (int i = 0; i < nd; i++) out[o++] = dig[i];
    }
    out[o] = '\0';
    return o;
}

size_t bem_format_double(double v, char out[BEM_NUMBER_MAX])
{
#if defined(__SIZEOF_INT128__)
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    const int be = (int)((bits >> 52) & 0x7ff);
    if (be != 0 && be != 0x7ff) { /* normal: not zero, subnormal, inf or nan */
        const uint64_t m = (bits & ((UINT64_C(1) << 52) - 1)) | (UINT64_C(1) << 52);
        const int e2 = be - 1075, k = be - 1023; /* |v| in [2^k, 2^(k+1)) */
        /* floor(k log10 2) is E or E - 1 (k log10 2 is never within 1e-4
         * of an integer here except at k = 0, so the product is safe). */
        const double kl = k * 0.30102999566398119521;
        int e10 = (int)kl;
        if (kl < e10) e10--;
        uint64_t d = scaled_digits(m, e2, 16 - e10);
        const uint64_t lo = UINT64_C(10000000000000000), hi = 10 * lo;
        if (d >= hi) d = scaled_digits(m, e2, 16 - ++e10);
        if (d == hi) { /* rounded up to the next power of ten */
            d = lo;
            e10++;
        }
        if (d >= lo && d < hi) {
            /* Two independent halves, two digits at a time: a short chain. */
            static const char pairs[] = "00010203040506070809101112131415161718192021222324"
                                        "25262728293031323334353637383940414243444546474849"
                                        "50515253545556575859606162636465666768697071727374"
                                        "75767778798081828384858687888990919293949596979899";
            char dig[17];
            uint32_t h = (uint32_t)(d / 100000000), l = (uint32_t)(d % 100000000);
            for (int i = 15; i >= 9; i -= 2, l /= 100) memcpy(dig + i, pairs + 2 * (l % 100), 2);
            for (int i = 7; i >= 1; i -= 2, h /= 100) memcpy(dig + i, pairs + 2 * (h % 100), 2);
            dig[0] = (char)('0' + h);
            int nd = 17;
            while (nd > 1 && dig[nd - 1] == '0') nd--;
            return layout_g17(dig, nd, e10, (int)(bits >> 63), out);
        }
    }
#endif
    return (size_t)snprintf(out, BEM_NUMBER_MAX, "%.17g", v);
}

bem_status bem_parse_long(const char *s, size_t len, long *out)
{
    size_t i = 0;
    int neg = 0;
    if (i < len && (s[i] == '+' || s[i] == '-')) neg = s[i++] == '-';
    if (i == len) return BEM_ERR_FORMAT;
    long v = 0;
    for (; i < len; i++) {
        if (s[i] < '0' || s[i] > '9') return BEM_ERR_FORMAT;
        int d = s[i] - '0';
        if (v > (LONG_MAX - d) / 10) return BEM_ERR_RANGE;
        v = 10 * v + d;
    }
    *out = neg ? -v : v;
    return BEM_OK;
}

const char *bem_csv_quote(const char *s, size_t len, char *out)
{
    size_t o = 0, i = 0;
    for (; i < len && i < 40; i++) {
        unsigned char ch = (unsigned char)s[i];
        if (ch < 0x20 || ch == 0x7f) o += (size_t)snprintf(out + o, 5, "\\x%02x", ch);
        else out[o++] = (char)ch;
    }
    if (i < len) {
        /* Drop a multi-byte character the cut went through. */
        size_t k = o;
        while (k > 0 && ((unsigned char)out[k - 1] & 0xC0) == 0x80) k--;
        if (k > 0 && (unsigned char)out[k - 1] >= 0xC0) {
            unsigned char lead = (unsigned char)out[k - 1];
            size_t need = lead >= 0xF0 ? 4 : lead >= 0xE0 ? 3 : 2;
            if (o - (k - 1) < need) o = k - 1;
        }
        memcpy(out + o, "...", 3);
        o += 3;
    }
    out[o] = '\0';
    return out;
}
