/*
 * Comma-separated input (FORMAT.md): plain or gzip (detected from content),
 * "-" for standard input, '#' comment lines and blank lines skipped, a
 * UTF-8 byte-order mark and CRLF line ends accepted, standard double quotes.
 *
 * A bem_csv yields one record at a time. Field pointers stay valid until the
 * next call of bem_csv_next. Open with bem_csv_open, release with
 * bem_csv_close (accepts NULL).
 */
#ifndef BEMFIT_CSV_H
#define BEMFIT_CSV_H

#include <stddef.h>
#include "bemfit/error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct bem_csv bem_csv;

bem_csv *bem_csv_open(const char *path, bem_error *err);
/* Read from memory (for tests and fuzzing); the bytes are not copied and must
 * outlive the reader. `name` is used in messages. */
bem_csv *bem_csv_open_mem(const char *name, const void *data, size_t size, bem_error *err);
void bem_csv_close(bem_csv *c);

/* Advance to the next record. *got is 1 when a record was read, 0 at the end
 * of the input. */
bem_status bem_csv_next(bem_csv *c, int *got, bem_error *err);

size_t bem_csv_nfields(const bem_csv *c);
/* Field i of the current record, unquoted, surrounding blanks removed, NUL
 * terminated; *len (may be NULL) receives its length. */
const char *bem_csv_field(const bem_csv *c, size_t i, size_t *len);
/* 1-based line of the current record and 1-based byte column of field i. */
long bem_csv_line(const bem_csv *c);
long bem_csv_column(const bem_csv *c, size_t i);
/* The name given at open ("-" is reported as "<stdin>"). */
const char *bem_csv_name(const bem_csv *c);

/* Text of the input fit for a one-line message: the first 40 bytes of
 * s[0..len), control bytes written as \xNN, "..." when cut (at a UTF-8
 * character boundary). out must hold BEM_CSV_QUOTE_MAX bytes; returns out. */
#define BEM_CSV_QUOTE_MAX 200
const char *bem_csv_quote(const char *s, size_t len, char *out);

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

#ifdef __cplusplus
}
#endif
#endif
