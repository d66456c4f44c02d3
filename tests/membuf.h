/* An in-memory sink for the library's writers (bem_write_fn,
 * io/table_write.h): the bytes written, kept NUL-terminated, so that a test
 * can read back what was written without a file. */
#ifndef BEMFIT_TEST_MEMBUF_H
#define BEMFIT_TEST_MEMBUF_H

#include <stdlib.h>
#include <string.h>

typedef struct {
    char *p;
    size_t len, cap;
} membuf;

/* Appends n bytes of p to the membuf ctx; 0 when out of memory. */
static int membuf_write(void *ctx, const char *p, size_t n)
{
    membuf *m = ctx;
    if (m->len + n + 1 > m->cap) {
        m->cap = 2 * (m->len + n + 1);
        char *q = realloc(m->p, m->cap);
        if (!q) return 0;
        m->p = q;
    }
    memcpy(m->p + m->len, p, n);
    m->len += n;
    m->p[m->len] = '\0';
    return 1;
}

#endif
