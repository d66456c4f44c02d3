/* The wing shape table read from a file or from memory (wing_table.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/core/numbers.h"
#include "bemfit/io/csv.h"
#include "bemfit/io/wing_table.h"
#include "bemfit/kin/wing.h"
#include "bemfit/core/quote.h"

static const char *const shape_names[3] = {"r_hat", "c_hat", "xle_hat"};

/* "FILE:LINE:COLUMN: column 'NAME': expected ..., got "..."" for field i of
 * the current record, which holds shape column k. */
static bem_status station_error(bem_csv *c, size_t i, int k, const char *expected,
                                bem_error *err)
{
    size_t len;
    const char *f = bem_csv_field(c, i, &len);
    char text[BEM_QUOTE_MAX];
    bem_quote(f, len, text);
    return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld:%ld: column '%s': expected %s, got %s%s%s",
                         bem_csv_name(c), bem_csv_line(c), bem_csv_column(c, i), shape_names[k],
                         expected, len ? "\"" : "an empty field", text, len ? "\"" : "");
}

static bem_status load_csv(bem_csv *c, bem_wing_shape *shape, bem_error *err)
{
    const char *const *names = shape_names;
    size_t idx[3], cap = 0, nf = 0;
    long last_line = 0;
    int got;
    bem_status st = bem_csv_next(c, &got, err);
    if (st == BEM_OK && !got)
        st = bem_error_set(err, BEM_ERR_FORMAT, "%s: empty file, expected a header row",
                           bem_csv_name(c));
    if (st == BEM_OK) {
        nf = bem_csv_nfields(c);
        for (int k = 0; k < 3 && st == BEM_OK; k++) {
            idx[k] = nf;
            for (size_t i = 0; i < nf && st == BEM_OK; i++)
                if (strcmp(bem_csv_field(c, i, NULL), names[k]) == 0) {
                    if (idx[k] != nf)
                        st = bem_error_set(err, BEM_ERR_FORMAT,
                                           "%s:%ld:%ld: column '%s': duplicated column name",
                                           bem_csv_name(c), bem_csv_line(c),
                                           bem_csv_column(c, i), names[k]);
                    idx[k] = i;
                }
            if (st == BEM_OK && idx[k] == nf)
                st = bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld: missing required column '%s'",
                                   bem_csv_name(c), bem_csv_line(c), names[k]);
        }
    }
    while (st == BEM_OK) {
        st = bem_csv_next(c, &got, err);
        if (st != BEM_OK || !got) break;
        if (bem_csv_nfields(c) != nf) {
            st = bem_error_set(err, BEM_ERR_FORMAT,
                               "%s:%ld: expected %zu fields as in the header, got %zu",
                               bem_csv_name(c), bem_csv_line(c), nf, bem_csv_nfields(c));
            break;
        }
        if (shape->n == cap) {
            cap = cap ? 2 * cap : 64;
            double *r = realloc(shape->r_hat, cap * sizeof *r);
            if (r) shape->r_hat = r;
            double *ch = realloc(shape->c_hat, cap * sizeof *ch);
            if (ch) shape->c_hat = ch;
            double *x = realloc(shape->xle_hat, cap * sizeof *x);
            if (x) shape->xle_hat = x;
            if (!r || !ch || !x) {
                st = bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", bem_csv_name(c));
                break;
            }
        }
        double *dst[3] = {shape->r_hat, shape->c_hat, shape->xle_hat};
        for (int k = 0; k < 3 && st == BEM_OK; k++) {
            size_t len;
            const char *f = bem_csv_field(c, idx[k], &len);
            if (bem_parse_double(f, len, &dst[k][shape->n]) != BEM_OK)
                st = station_error(c, idx[k], k, "a finite number", err);
        }
        /* The invariants of bem_wing_shape_check, tested here as well so that
         * the message can point at the offending line. */
        const size_t n = shape->n;
        if (st == BEM_OK && n == 0 && shape->r_hat[0] != 0.0)
            st = station_error(c, idx[0], 0, "0 at the first station (the hinge)", err);
        if (st == BEM_OK && n > 0 && !(shape->r_hat[n] > shape->r_hat[n - 1])) {
            char what[96];
            snprintf(what, sizeof what, "a value above the previous station's %g (strictly "
                                        "ascending)", shape->r_hat[n - 1]);
            st = station_error(c, idx[0], 0, what, err);
        }
        if (st == BEM_OK && shape->r_hat[n] > 1.0)
            st = station_error(c, idx[0], 0, "a span station in [0, 1]", err);
        if (st == BEM_OK && !(shape->c_hat[n] >= 0.0))
            st = station_error(c, idx[1], 1, "a chord >= 0", err);
        if (st == BEM_OK) {
            shape->n++;
            last_line = bem_csv_line(c);
        }
    }
    if (st == BEM_OK && shape->n == 0)
        st = bem_error_set(err, BEM_ERR_FORMAT, "%s: no stations after the header",
                           bem_csv_name(c));
    else if (st == BEM_OK && shape->r_hat[shape->n - 1] != 1.0)
        st = bem_error_set(err, BEM_ERR_FORMAT,
                           "%s:%ld: column 'r_hat': the last station must be the wing tip, "
                           "r_hat = 1, got %g",
                           bem_csv_name(c), last_line, shape->r_hat[shape->n - 1]);
    if (st == BEM_OK) st = bem_wing_shape_check(shape, bem_csv_name(c), err);
    bem_csv_close(c);
    if (st != BEM_OK) bem_wing_shape_free(shape);
    return st;
}

bem_status bem_wing_shape_load(const char *path, bem_wing_shape *shape, bem_error *err)
{
    memset(shape, 0, sizeof *shape);
    bem_csv *c = bem_csv_open(path, err);
    return c ? load_csv(c, shape, err) : err ? err->code : BEM_ERR_IO;
}

bem_status bem_wing_shape_load_mem(const char *name, const char *text, size_t len,
                                   bem_wing_shape *shape, bem_error *err)
{
    memset(shape, 0, sizeof *shape);
    bem_csv *c = bem_csv_open_mem(name, text, len, err);
    return c ? load_csv(c, shape, err) : err ? err->code : BEM_ERR_IO;
}
