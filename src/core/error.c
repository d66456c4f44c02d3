/* Status codes, their messages and the located error a caller owns (error.h). */
#include <stdarg.h>
#include <stdio.h>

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

