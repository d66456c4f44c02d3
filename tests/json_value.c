/* A strict JSON reader for the test tools (json_value.h): recursive descent
 * with a depth limit, numbers by the RFC's grammar, strings with every
 * escape; duplicate keys are an error, since an output with two values of one
 * key says two things. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "json_value.h"

#define MAX_DEPTH 64

typedef struct {
    const char *s;
    size_t len, pos;
    char *why;
    size_t why_size;
    int failed;
} reader;

static int fail(reader *r, const char *what)
{
    if (!r->failed) snprintf(r->why, r->why_size, "byte %zu: %s", r->pos, what);
    r->failed = 1;
    return 0;
}

static void skip_ws(reader *r)
{
    while (r->pos < r->len && strchr(" \t\r\n", r->s[r->pos]) && r->s[r->pos]) r->pos++;
}

static int peek(const reader *r) { return r->pos < r->len ? (unsigned char)r->s[r->pos] : -1; }

static void free_members(json_value *v)
{
    if (v->kind == JSON_STRING) free(v->string);
    for (size_t k = 0; k < v->n; k++) {
        free_members(&v->item[k]);
        if (v->key) free(v->key[k]);
    }
    free(v->item);
    free(v->key);
}

static int literal(reader *r, const char *word)
{
    size_t n = strlen(word);
    if (r->len - r->pos < n || memcmp(r->s + r->pos, word, n)) return fail(r, "a JSON value");
    r->pos += n;
    return 1;
}

static int hex4(reader *r, unsigned *out)
{
    *out = 0;
    for (int k = 0; k < 4; k++) {
        int c = peek(r), d;
        if (c >= '0' && c <= '9') d = c - '0';
        else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
        else if (c >= 'A' && c <= 'F') d = c - 'A' + 10;
        else return fail(r, "four hex digits after \\u");
        *out = *out * 16 + (unsigned)d;
        r->pos++;
    }
    return 1;
}

static size_t put_utf8(char *o, unsigned cp)
{
    if (cp < 0x80) return o[0] = (char)cp, 1;
    if (cp < 0x800) return o[0] = (char)(0xC0 | cp >> 6), o[1] = (char)(0x80 | (cp & 0x3F)), 2;
    if (cp < 0x10000) {
        o[0] = (char)(0xE0 | cp >> 12);
        o[1] = (char)(0x80 | (cp >> 6 & 0x3F));
        o[2] = (char)(0x80 | (cp & 0x3F));
        return 3;
    }
    o[0] = (char)(0xF0 | cp >> 18);
    o[1] = (char)(0x80 | (cp >> 12 & 0x3F));
    o[2] = (char)(0x80 | (cp >> 6 & 0x3F));
    o[3] = (char)(0x80 | (cp & 0x3F));
    return 4;
}

/* A string after its opening quote; the decoded text is never longer. */
static char *string(reader *r)
{
    r->pos++;
    char *out = malloc(r->len - r->pos + 1);
    if (!out) return fail(r, "memory"), NULL;
    size_t n = 0;
    for (;;) {
        int c = peek(r);
        if (c < 0) break;
        r->pos++;
        if (c == '"') {
            out[n] = 0;
            return out;
        }
        if (c < 0x20) {
            r->pos--;
            break;
        }
        if (c != '\\') {
            out[n++] = (char)c;
            continue;
        }
        c = peek(r);
        r->pos++;
        const char *esc = strchr("\"\\/bfnrt", c > 0 ? c : 'x');
        if (esc && c > 0) {
            out[n++] = "\"\\/\b\f\n\r\t"[esc - "\"\\/bfnrt"];
            continue;
        }
        if (c != 'u') {
            r->pos--;
            fail(r, "an escape: \\\" \\\\ \\/ \\b \\f \\n \\r \\t or \\uXXXX");
            free(out);
            return NULL;
        }
        unsigned cp, lo;
        if (!hex4(r, &cp)) break;
        if (cp >= 0xD800 && cp < 0xDC00) { /* a surrogate pair */
            if (r->len - r->pos < 2 || r->s[r->pos] != '\\' || r->s[r->pos + 1] != 'u') break;
            r->pos += 2;
            if (!hex4(r, &lo) || lo < 0xDC00 || lo > 0xDFFF) break;
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
        } else if (cp >= 0xDC00 && cp < 0xE000) {
            break;
        }
        n += put_utf8(out + n, cp); /* \uXXXX is 6 bytes, its UTF-8 at most 4 */
    }
    fail(r, "a closed string without control characters or a broken \\u escape");
    free(out);
    return NULL;
}

static int number(reader *r, double *out)
{
    const size_t start = r->pos;
    if (peek(r) == '-') r->pos++;
    if (peek(r) == '0') {
        r->pos++;
    } else if (peek(r) >= '1' && peek(r) <= '9') {
        while (peek(r) >= '0' && peek(r) <= '9') r->pos++;
    } else {
        return fail(r, "a JSON value");
    }
    if (peek(r) == '.') {
        r->pos++;
        if (!(peek(r) >= '0' && peek(r) <= '9')) return fail(r, "a digit after the point");
        while (peek(r) >= '0' && peek(r) <= '9') r->pos++;
    }
    if (peek(r) == 'e' || peek(r) == 'E') {
        r->pos++;
        if (peek(r) == '+' || peek(r) == '-') r->pos++;
        if (!(peek(r) >= '0' && peek(r) <= '9')) return fail(r, "a digit in the exponent");
        while (peek(r) >= '0' && peek(r) <= '9') r->pos++;
    }
    char buf[512];
    const size_t n = r->pos - start;
    if (n >= sizeof buf) return fail(r, "a number shorter than 512 characters");
    memcpy(buf, r->s + start, n);
    buf[n] = 0;
    *out = strtod(buf, NULL);
    return 1;
}

static int value(reader *r, json_value *v, int depth);

static int grow(reader *r, json_value *v, size_t *cap, int keyed)
{
    if (v->n < *cap) return 1;
    size_t c = *cap ? 2 * *cap : 4;
    json_value *it = realloc(v->item, c * sizeof *it);
    if (!it) return fail(r, "memory");
    v->item = it;
    if (keyed) {
        char **k = realloc(v->key, c * sizeof *k);
        if (!k) return fail(r, "memory");
        v->key = k;
    }
    *cap = c;
    return 1;
}

static int container(reader *r, json_value *v, int depth, int keyed)
{
    v->kind = keyed ? JSON_OBJECT : JSON_ARRAY;
    const int close = keyed ? '}' : ']';
    size_t cap = 0;
    r->pos++;
    skip_ws(r);
    if (peek(r) == close) return r->pos++, 1;
    for (;;) {
        skip_ws(r);
        if (!grow(r, v, &cap, keyed)) return 0;
        json_value *it = &v->item[v->n];
        memset(it, 0, sizeof *it);
        if (keyed) {
            if (peek(r) != '"') return fail(r, "a key in double quotes");
            char *k = string(r);
            if (!k) return 0;
            for (size_t q = 0; q < v->n; q++)
                if (!strcmp(v->key[q], k)) {
                    free(k);
                    return fail(r, "a key not already in the object");
                }
            v->key[v->n] = k;
            skip_ws(r);
            if (peek(r) != ':') {
                v->n++;
                return fail(r, "':' after the key");
            }
            r->pos++;
            skip_ws(r);
        }
        v->n++;
        if (!value(r, it, depth + 1)) return 0;
        skip_ws(r);
        if (peek(r) == close) return r->pos++, 1;
        if (peek(r) != ',') return fail(r, keyed ? "',' or '}'" : "',' or ']'");
        r->pos++;
    }
}

static int value(reader *r, json_value *v, int depth)
{
    if (depth > MAX_DEPTH) return fail(r, "nesting at most 64 deep");
    skip_ws(r);
    switch (peek(r)) {
    case '{': return container(r, v, depth, 1);
    case '[': return container(r, v, depth, 0);
    case '"':
        v->kind = JSON_STRING;
        return (v->string = string(r)) != NULL;
    case 't': v->kind = JSON_BOOL, v->boolean = 1; return literal(r, "true");
    case 'f': v->kind = JSON_BOOL; return literal(r, "false");
    case 'n': v->kind = JSON_NULL; return literal(r, "null");
    default: v->kind = JSON_NUMBER; return number(r, &v->number);
    }
}

json_value *json_parse(const char *text, size_t len, char *why, size_t why_size)
{
    reader r = {text, len, 0, why, why_size, 0};
    json_value *v = calloc(1, sizeof *v);
    if (!v) return snprintf(why, why_size, "out of memory"), NULL;
    if (value(&r, v, 0)) {
        skip_ws(&r);
        if (r.pos == len) return v;
        fail(&r, "the end after the one JSON value");
    }
    json_free(v);
    return NULL;
}

json_value *json_read_file(const char *path, char *why, size_t why_size)
{
    FILE *fp = strcmp(path, "-") ? fopen(path, "rb") : stdin;
    if (!fp) return snprintf(why, why_size, "%s", strerror(errno)), NULL;
    size_t n = 0, cap = 1 << 16;
    char *buf = malloc(cap);
    for (size_t got; buf && (got = fread(buf + n, 1, cap - n, fp)) > 0;) {
        n += got;
        if (n == cap) {
            char *b = realloc(buf, cap *= 2);
            if (!b) free(buf);
            buf = b;
        }
    }
    if (fp != stdin) fclose(fp);
    if (!buf) return snprintf(why, why_size, "out of memory"), NULL;
    json_value *v = json_parse(buf, n, why, why_size);
    free(buf);
    return v;
}

void json_free(json_value *v)
{
    if (!v) return;
    free_members(v);
    free(v);
}

const json_value *json_get(const json_value *v, const char *key)
{
    if (!v || v->kind != JSON_OBJECT) return NULL;
    for (size_t k = 0; k < v->n; k++)
        if (!strcmp(v->key[k], key)) return &v->item[k];
    return NULL;
}
