/* Status codes, their messages and the located error a caller owns (error.h). */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "bemfit/core/error.h"

const char *bem_strerror(bem_status code)
{
    switch (code) {
    case BEM_OK: return "success";
    case BEM_ERR_NOMEM: return "out of memory";
    case BEM_ERR_IO: return "input/output error";
    case BEM_ERR_FORMAT: return "format error";
    case BEM_ERR_RANGE: return "value out of range";
    case BEM_ERR_NUMERIC: return "numerical failure";
    case BEM_ERR_RANK: return "rank-deficient problem";
    }
    return "unknown error";
}

bem_status bem_error_set(bem_error *err, bem_status code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        err->code = code;
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
    }
    return code;
}

/* s after the first *at characters of buf (cap bytes), cut where buf ends,
 * as one snprintf of the whole would cut it. */
static void append(char *buf, size_t cap, size_t *at, const char *s)
{
    if (*at + 1 >= cap) return;
    size_t n = strlen(s);
    if (n > cap - 1 - *at) n = cap - 1 - *at;
    memcpy(buf + *at, s, n);
    *at += n;
    buf[*at] = '\0';
}

bem_status bem_error_prefix(bem_error *err, bem_status code, const char *fmt, ...)
{
    if (err) {
        char why[BEM_ERROR_MSG_MAX];
        memcpy(why, err->msg, sizeof why);
        va_list ap;
        va_start(ap, fmt);
        const int len = vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
        if (len >= 0) {
            size_t at = (size_t)len;
            append(err->msg, sizeof err->msg, &at, ": ");
            append(err->msg, sizeof err->msg, &at, why);
        }
        err->code = code;
    }
    return code;
}
