/*
 * Numbers as bemfit reads and writes them (FORMAT.md): strict decimal
 * parsing, correctly rounded, and output that reads back to the same double.
 */
#ifndef BEMFIT_CORE_NUMBERS_H
#define BEMFIT_CORE_NUMBERS_H

#include <stddef.h>
#include "bemfit/core/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Strict decimal number (FORMAT.md: plain or exponent notation; no nan, inf,
 * hex or trailing text). BEM_ERR_FORMAT or BEM_ERR_RANGE (overflow). */
bem_status bem_parse_double(const char *s, size_t len, double *out);
/* Whole decimal integer that fits a long. */
bem_status bem_parse_long(const char *s, size_t len, long *out);

/* v formatted exactly as printf's "%.17g" (which reads back to the same
 * double), NUL terminated, into out; returns the length. Several times faster
 * than printf for the magnitudes of bemfit's outputs (1e-16 to 1e44), and
 * printf itself elsewhere. */
#define BEM_NUMBER_MAX 32
size_t bem_format_double(double v, char out[BEM_NUMBER_MAX]);
/* The wingbeat table's rule (cJSON's): "%.15g" when that reads back to v,
 * else "%.17g"; "0" for either zero. As exact, and short for the many round
 * numbers of a generated table. */
size_t bem_format_double_short(double v, char out[BEM_NUMBER_MAX]);

#ifdef __cplusplus
}
#endif
#endif
