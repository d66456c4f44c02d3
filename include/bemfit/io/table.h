/*
 * Reading data files (FORMAT.md): the wingbeat table, and the sums table
 * that `bemfit sums` writes and `bemfit fit` reads back.
 *
 * A bem_input streams rows: memory does not grow with the number of rows.
 * Every pointer in a bem_row, and every extra-column value, is owned by the
 * input and valid until the next call of bem_input_next or bem_input_close.
 */
#ifndef BEMFIT_TABLE_H
#define BEMFIT_TABLE_H

#include <stddef.h>
#include "bemfit/engine/blade.h"
#include "bemfit/core/error.h"
#include "bemfit/kin/wingbeat.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Warnings go through a callback; the library itself never prints. */
typedef void (*bem_log_fn)(void *ctx, const char *msg);

typedef enum {
    BEM_INPUT_WINGBEATS, /* harmonic coefficients, one row per wingbeat */
    BEM_INPUT_SUMS       /* blade-element sums, as written by `bemfit sums` */
} bem_input_kind;

typedef struct bem_input bem_input;

typedef struct {
    const char *insect;
    const char *sequence;
    long wingbeat;
    long line;          /* line of the row in its file, for messages */
    bem_wingbeat wb;    /* BEM_INPUT_WINGBEATS */
    bem_sums sums;      /* BEM_INPUT_SUMS */
    bem_sums iv;        /* BEM_INPUT_SUMS with instrument columns: their Sigma_Pa, Sigma_D0 */
} bem_row;

/* Open path ("-" for stdin), read its header and decide its kind: a header
 * with the sums columns (SPa_R_X, ...) and no harmonic columns is a sums
 * table. warn may be NULL. */
bem_input *bem_input_open(const char *path, bem_log_fn warn, void *warn_ctx, bem_error *err);
/* The same on text in memory, which must outlive the input. */
bem_input *bem_input_open_mem(const char *name, const char *text, size_t len, bem_log_fn warn,
                              void *warn_ctx, bem_error *err);
void bem_input_close(bem_input *in);
/* From now on, give each wingbeat row the wing shapes that its insect
 * selects in e (bem_engine_select, into row.wb.shape); a row whose insect
 * selects none is a located error naming it. Without this call every row
 * has the default shapes {0, 0}. e must outlive the reading. */
void bem_input_select_wings(bem_input *in, const bem_engine *e);

bem_input_kind bem_input_kind_of(const bem_input *in);
const char *bem_input_name(const bem_input *in);
/* The line last read (the header's, before any row), for messages. */
long bem_input_line(const bem_input *in);

/* Next row; *got = 0 at the end. Values are checked against FORMAT.md. */
bem_status bem_input_next(bem_input *in, bem_row *row, int *got, bem_error *err);

/* Columns that bemfit does not use, carried through to per-wingbeat outputs. */
size_t bem_input_extra_count(const bem_input *in);
const char *bem_input_extra_name(const bem_input *in, size_t i);
const char *bem_input_extra_value(const bem_input *in, size_t i); /* current row */

/* Highest harmonic order K a table may carry: harmonics above N_t/2 alias at
 * any practical number of time steps, and the limit keeps a typo such as
 * phiR_a40000 from costing minutes per row. */
#define BEM_MAX_ORDER 1000

/* The order K that the header gives variable v (-1 before a header is read
 * or for sums tables). */
int bem_input_order(const bem_input *in, bem_var v);

/* Column names of the sums table, in the order `bemfit sums` writes them
 * after insect, sequence, wingbeat: the LR totals, F_meas, each wing's sums,
 * Fmeas_source and the mean attitude (layout of shared/golden/sums.csv). */
size_t bem_sums_ncolumns(void);
const char *bem_sums_column(size_t i);
/* Value of sums column i for s; Fmeas_source (text) is not a value: for it
 * the function returns NAN and bem_sums_source gives the text. */
double bem_sums_value(const bem_sums *s, const bem_sums *iv, size_t i);
/* 1 when the sums table's header has the instrument columns (FORMAT.md). */
int bem_input_has_iv(const bem_input *in);
const char *bem_sums_source(const bem_sums *s);
/* The column, after the sums (and moments), that records how each row was
 * made: "bemfit VERSION sums: OPTIONS" (FORMAT.md). Rows that disagree on
 * OPTIONS are an error (bem_csv_provenance). */
#define BEM_SUMS_MADE_WITH "made_with"

#ifdef __cplusplus
}
#endif
#endif
