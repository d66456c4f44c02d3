/*
 * xmlcheck: is a file well-formed XML (XML 1.0, the subset an SVG writer
 * produces), and how many elements carry class="series"?
 *
 *   xmlcheck FILE [EXPECTED_SERIES]
 *
 * Checks: UTF-8 throughout; an optional declaration, comments and
 * processing instructions; exactly one root element; every start tag closed
 * in order; names well formed; attributes quoted, unique per element and
 * free of '<'; character and entity references valid (the five predefined
 * entities, decimal and hexadecimal character references); no '&' or '<'
 * loose in text; no text outside the root. Prints "FILE: N elements, S
 * series" and exits 0, or the first error with its line and exits 1; with
 * EXPECTED_SERIES, a different count of series is an error too.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "slurp.h"

typedef struct {
    const char *s, *end, *name;
    long line;
} parser;

static int fail(const parser *p, const char *what)
{
    fprintf(stderr, "%s:%ld: not well-formed: %s\n", p->name, p->line, what);
    return 0;
}

static int is_name_start(unsigned char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == ':' || c >= 0x80;
}

static int is_name_char(unsigned char c)
{
    return is_name_start(c) || (c >= '0' && c <= '9') || c == '-' || c == '.';
}

static void advance(parser *p, size_t n)
{
    for (size_t i = 0; i < n && p->s < p->end; i++, p->s++)
        if (*p->s == '\n') p->line++;
}

static void skip_space(parser *p)
{
    while (p->s < p->end && (*p->s == ' ' || *p->s == '\t' || *p->s == '\n' || *p->s == '\r'))
        advance(p, 1);
}

/* A name at p->s; its length, 0 if none. */
static size_t name_len(const parser *p)
{
    const char *q = p->s;
    if (q >= p->end || !is_name_start((unsigned char)*q)) return 0;
    while (q < p->end && is_name_char((unsigned char)*q)) q++;
    return (size_t)(q - p->s);
}

/* A reference after '&', up to and including ';'. */
static int reference(parser *p)
{
    const char *semi = memchr(p->s, ';', (size_t)(p->end - p->s));
    if (!semi || semi - p->s > 12) return fail(p, "'&' not starting a reference");
    const size_t n = (size_t)(semi - p->s);
    static const char *const ent[] = {"amp", "lt", "gt", "quot", "apos"};
    int ok = 0;
    for (size_t k = 0; k < 5 && !ok; k++) ok = strlen(ent[k]) == n && memcmp(p->s, ent[k], n) == 0;
    if (!ok && n >= 2 && p->s[0] == '#') {
        const int hex = p->s[1] == 'x';
        ok = n > (size_t)(1 + hex);
        for (size_t i = 1 + (size_t)hex; i < n && ok; i++) {
            const char c = p->s[i];
            ok = (c >= '0' && c <= '9') || (hex && ((c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F')));
        }
    }
    if (!ok) return fail(p, "unknown entity or bad character reference");
    advance(p, n + 1);
    return 1;
}

static int utf8_valid(const parser *p)
{
    const unsigned char *s = (const unsigned char *)p->s, *e = (const unsigned char *)p->end;
    while (s < e) {
        int n = *s < 0x80 ? 0 : (*s & 0xE0) == 0xC0 ? 1 : (*s & 0xF0) == 0xE0 ? 2 : (*s & 0xF8) == 0xF0 ? 3 : -1;
        if (n < 0 || e - s <= n - 1) return 0;
        if (*s < 0x20 && *s != '\t' && *s != '\n' && *s != '\r') return 0;
        for (int k = 1; k <= n; k++)
            if ((s[k] & 0xC0) != 0x80) return 0;
        s += n + 1;
    }
    return 1;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: xmlcheck FILE [EXPECTED_SERIES]\n");
        return 2;
    }
    size_t len;
    char *buf = (char *)slurp(argv[1], &len);
    if (!buf) return 1;
    parser p = {buf, buf + len, argv[1], 1};
    if (!utf8_valid(&p)) {
        fail(&p, "not UTF-8, or a control character");
        return 1;
    }
    enum { MAXD = 256 };
    const char *stack[MAXD];
    size_t slen[MAXD];
    int depth = 0, roots = 0, ok = 1;
    long elements = 0, series = 0;
    if (len >= 5 && memcmp(p.s, "<?xml", 5) == 0) {
        const char *e = strstr(p.s, "?>");
        if (!e) {
            fail(&p, "unterminated XML declaration");
            return 1;
        }
        advance(&p, (size_t)(e + 2 - p.s));
    }
    while (ok && p.s < p.end) {
        if (*p.s != '<') {
            if (depth == 0) {
                skip_space(&p);
                if (p.s < p.end && *p.s != '<') ok = fail(&p, "text outside the root element");
                continue;
            }
            if (*p.s == '&') {
                advance(&p, 1);
                ok = reference(&p);
            } else {
                if (*p.s == '>' && p.s - buf >= 2 && p.s[-1] == ']' && p.s[-2] == ']')
                    ok = fail(&p, "']]>' in text");
                advance(&p, 1);
            }
            continue;
        }
        if (p.end - p.s >= 4 && memcmp(p.s, "<!--", 4) == 0) {
            const char *e = strstr(p.s + 4, "-->");
            if (!e) ok = fail(&p, "unterminated comment");
            else advance(&p, (size_t)(e + 3 - p.s));
            continue;
        }
        if (p.end - p.s >= 2 && p.s[1] == '?') {
            const char *e = strstr(p.s, "?>");
            if (!e) ok = fail(&p, "unterminated processing instruction");
            else advance(&p, (size_t)(e + 2 - p.s));
            continue;
        }
        if (p.end - p.s >= 2 && p.s[1] == '/') {
            advance(&p, 2);
            const size_t n = name_len(&p);
            if (!n || depth == 0 || n != slen[depth - 1] || memcmp(p.s, stack[depth - 1], n) != 0) {
                ok = fail(&p, "end tag does not match the open element");
                continue;
            }
            advance(&p, n);
            skip_space(&p);
            if (p.s >= p.end || *p.s != '>') ok = fail(&p, "bad end tag");
            advance(&p, 1);
            depth--;
            continue;
        }
        advance(&p, 1);
        const size_t n = name_len(&p);
        if (!n) {
            ok = fail(&p, "'<' not starting a tag");
            continue;
        }
        if (depth == 0 && roots++) {
            ok = fail(&p, "more than one root element");
            continue;
        }
        const char *name = p.s;
        advance(&p, n);
        elements++;
        const char *attr[64];
        size_t alen[64];
        int na = 0;
        for (;;) {
            const int had_space = p.s < p.end && (*p.s == ' ' || *p.s == '\n' || *p.s == '\t' || *p.s == '\r');
            skip_space(&p);
            if (p.s >= p.end) {
                ok = fail(&p, "unterminated start tag");
                break;
            }
            if (*p.s == '>' || (*p.s == '/' && p.s + 1 < p.end && p.s[1] == '>')) break;
            const size_t an = name_len(&p);
            if (!an || !had_space) {
                ok = fail(&p, "bad attribute");
                break;
            }
            for (int k = 0; k < na && ok; k++)
                if (alen[k] == an && memcmp(attr[k], p.s, an) == 0) ok = fail(&p, "duplicate attribute");
            if (!ok) break;
            if (na < 64) {
                attr[na] = p.s;
                alen[na++] = an;
            }
            const int is_class = an == 5 && memcmp(p.s, "class", 5) == 0;
            advance(&p, an);
            skip_space(&p);
            if (p.s >= p.end || *p.s != '=') {
                ok = fail(&p, "attribute without '='");
                break;
            }
            advance(&p, 1);
            skip_space(&p);
            if (p.s >= p.end || (*p.s != '"' && *p.s != '\'')) {
                ok = fail(&p, "unquoted attribute value");
                break;
            }
            const char q = *p.s;
            advance(&p, 1);
            const char *v = p.s;
            while (ok && p.s < p.end && *p.s != q) {
                if (*p.s == '<') ok = fail(&p, "'<' in an attribute value");
                else if (*p.s == '&') {
                    advance(&p, 1);
                    ok = reference(&p);
                } else advance(&p, 1);
            }
            if (!ok) break;
            if (p.s >= p.end) {
                ok = fail(&p, "unterminated attribute value");
                break;
            }
            if (is_class && p.s - v == 6 && memcmp(v, "series", 6) == 0) series++;
            advance(&p, 1);
        }
        if (!ok) continue;
        if (*p.s == '/') {
            advance(&p, 2);
        } else {
            advance(&p, 1);
            if (depth == MAXD) {
                ok = fail(&p, "nesting too deep");
                continue;
            }
            stack[depth] = name;
            slen[depth++] = n;
        }
    }
    if (ok && depth) ok = fail(&p, "unclosed element at the end");
    if (ok && !roots) ok = fail(&p, "no root element");
    free(buf);
    if (!ok) return 1;
    printf("%s: %ld elements, %ld series\n", argv[1], elements, series);
    if (argc > 2 && series != atol(argv[2])) {
        fprintf(stderr, "%s: %ld series, expected %s\n", argv[1], series, argv[2]);
        return 1;
    }
    return 0;
}
