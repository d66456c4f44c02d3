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
#include "bemfit/core/error.h"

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
/* The first field of the current record, in order, whose text an earlier
 * field has: its index; nfields when all differ; SIZE_MAX when out of memory.
 * By a sorted index, so a header of 10^5 columns costs n log n, not n^2. */
size_t bem_csv_first_repeat(const bem_csv *c);
/* The name given at open ("-" is reported as "<stdin>"). */
const char *bem_csv_name(const bem_csv *c);
/* Records how the current line was made ("bemfit VERSION WHAT", from a
 * comment or a sums table's made_with column): every line of one input must
 * agree on WHAT, or the error names the first option that differs. Text
 * without the "bemfit VERSION " prefix is not provenance and is ignored. */
bem_status bem_csv_provenance(bem_csv *c, const char *made, bem_error *err);

#ifdef __cplusplus
}
#endif
#endif
