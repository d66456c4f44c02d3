/* The whole of a file in memory, for the report checkers (pngstat, xmlcheck). */
#ifndef BEMFIT_TESTS_SLURP_H
#define BEMFIT_TESTS_SLURP_H

#include <stdio.h>
#include <stdlib.h>

/* The bytes of path, NUL terminated (so that text can be searched with the
 * string functions), and their count in *len; NULL with a message on
 * standard error when the file cannot be read. The caller frees. */
static unsigned char *slurp(const char *path, size_t *len)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        perror(path);
        return NULL;
    }
    size_t cap = 1 << 16, n = 0, got;
    unsigned char *buf = malloc(cap);
    while (buf && (got = fread(buf + n, 1, cap - n, fp)) > 0) {
        n += got;
        if (n == cap) {
            unsigned char *grown = realloc(buf, cap *= 2);
            if (!grown) free(buf);
            buf = grown;
        }
    }
    const int failed = ferror(fp);
    fclose(fp);
    if (!buf || failed) {
        fprintf(stderr, "%s: cannot read\n", path);
        free(buf);
        return NULL;
    }
    buf[n] = '\0';
    *len = n;
    return buf;
}

#endif
