/*
 * Quoting of user text (file names, fields, option values) for one-line
 * messages: bounded, with control bytes escaped.
 */
#ifndef BEMFIT_CORE_QUOTE_H
#define BEMFIT_CORE_QUOTE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Text of the input fit for a one-line message: the first 40 bytes of
 * s[0..len), control bytes written as \xNN, "..." when cut (at a UTF-8
 * character boundary). out must hold BEM_QUOTE_MAX bytes; returns out. */
#define BEM_QUOTE_MAX 200
const char *bem_quote(const char *s, size_t len, char *out);

#ifdef __cplusplus
}
#endif
#endif
