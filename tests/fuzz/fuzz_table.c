/*
 * libFuzzer harness for the CSV/gzip reader and the wingbeat and sums table
 * parser (csv.c, table.c). Besides the sanitizers it checks the contracts a
 * caller relies on: a failure always comes with a one-line message, a field
 * is a NUL-terminated string of the stated length, and every number a row
 * delivers is finite (FORMAT.md: nan, inf and overflow are errors).
 *
 * Input starting with the gzip magic goes through a file, as gzip is only
 * detected on file input; the rest through bem_csv_open_mem and
 * bem_input_open_mem. Built by tests/fuzz/run.sh, replayed by ctest.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/core/numbers.h"
#include "bemfit/engine/blade.h"
#include "bemfit/io/csv.h"
#include "bemfit/io/table.h"
#include "bemfit/kin/harmonic.h"
#include "bemfit/kin/wingbeat.h"

#define FUZZ_HARNESS "fuzz_table"
#include "fuzz.h"

static void check_message(const bem_error *err)
{
    require(err->code != BEM_OK, "a failure without a status");
    require(err->msg[0] != '\0', "a failure without a message");
    for (const unsigned char *p = (const unsigned char *)err->msg; *p; p++)
        require(*p >= 0x20 && *p != 0x7f, "a control character in a message");
}

static void on_warning(void *ctx, const char *msg)
{
    (void)ctx;
    require(msg[0] != '\0' && strchr(msg, '\n') == NULL, "an empty or multi-line warning");
}

static void read_csv(bem_csv *c)
{
    bem_error err = {0};
    int got;
    bem_status st;
    while ((st = bem_csv_next(c, &got, &err)) == BEM_OK && got) {
        require(bem_csv_nfields(c) >= 1, "a record without fields");
        for (size_t i = 0; i < bem_csv_nfields(c); i++) {
            size_t len;
            const char *f = bem_csv_field(c, i, &len);
            require(strlen(f) == len, "a field whose length is not its strlen");
            require(bem_csv_column(c, i) >= 1, "a column number below 1");
            double v;
            long n;
            if (bem_parse_double(f, len, &v) == BEM_OK) require(isfinite(v), "a non-finite number");
            (void)bem_parse_long(f, len, &n);
        }
    }
    if (st != BEM_OK) check_message(&err);
    bem_csv_close(c);
}

static void read_table(bem_input *in)
{
    bem_error err = {0};
    bem_row row;
    int got;
    bem_status st;
    while ((st = bem_input_next(in, &row, &got, &err)) == BEM_OK && got) {
        require(row.insect && row.sequence && row.insect[0] && row.sequence[0], "an empty id");
        for (size_t i = 0; i < bem_input_extra_count(in); i++)
            (void)strlen(bem_input_extra_value(in, i));
        if (bem_input_kind_of(in) == BEM_INPUT_SUMS) {
            const bem_sums *s = &row.sums;
            for (int a = 0; a < 3; a++) {
                for (int w = 0; w < 2; w++)
                    require(isfinite(s->pa[w][a]) && isfinite(s->d0[w][a]) && isfinite(s->am[w][a]),
                            "a non-finite sum");
                require(isfinite(s->fmeas[a]) && isfinite(s->att_mean[a]), "a non-finite sum");
            }
            continue;
        }
        const bem_wingbeat *wb = &row.wb;
        require(wb->period > 0 && wb->mass > 0 && wb->rho > 0 && wb->length > 0,
                "a parameter that is not > 0");
        require(isfinite(wb->period) && isfinite(wb->mass) && isfinite(wb->rho) &&
                    isfinite(wb->length),
                "a non-finite parameter");
        for (int v = 0; v < BEM_NVAR; v++) {
            const bem_series *q = &wb->q[v];
            require(q->order == bem_input_order(in, (bem_var)v), "a series of the wrong order");
            require(q->order >= 0 && q->order <= BEM_MAX_ORDER, "an order out of range");
            for (int k = 0; k < bem_series_ncoef(q->order); k++)
                require(isfinite(q->coef[k]), "a non-finite coefficient");
        }
        for (int a = 0; a < 3; a++)
            require(isfinite(wb->hinge[a]) && isfinite(wb->force[a]),
                    "a non-finite hinge or force");
    }
    if (st != BEM_OK) check_message(&err);
    bem_input_close(in);
}

/* The bytes as a file, for the gzip path: /dev/fd/N names it without a
 * directory to clean up. */
static void through_file(const uint8_t *data, size_t size)
{
    FILE *fp = tmpfile();
    if (!fp) return;
    if (fwrite(data, 1, size, fp) == size && fflush(fp) == 0) {
        char path[64];
        snprintf(path, sizeof path, "/dev/fd/%d", fileno(fp));
        bem_error err = {0};
        bem_csv *c = bem_csv_open(path, &err);
        if (c) read_csv(c);
        else check_message(&err);
        bem_input *in = bem_input_open(path, on_warning, NULL, &err);
        if (in) read_table(in);
        else check_message(&err);
    }
    fclose(fp);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size >= 2 && data[0] == 0x1f && data[1] == 0x8b) {
        through_file(data, size);
        return 0;
    }
    bem_error err = {0};
    bem_csv *c = bem_csv_open_mem("fuzz.csv", data, size, &err);
    if (c) read_csv(c);
    else check_message(&err);
    bem_input *in =
        bem_input_open_mem("fuzz.csv", (const char *)data, size, on_warning, NULL, &err);
    if (in) read_table(in);
    else check_message(&err);
    return 0;
}
