/* The step table of time-resolved forces, read and joined to its wingbeat
 * table, and the data set of per-step rows built from both (steps.h,
 * docs/time-resolved.md, MODEL.md §9). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
#include "bemfit/core/error.h"
#include "bemfit/core/numbers.h"
#include "bemfit/core/quote.h"
#include "bemfit/io/steps.h"

/* Named columns of a step table. */
enum { C_INSECT, C_SEQUENCE, C_WINGBEAT, C_STEP, C_TIME, C_F, C_FB = C_F + 3, C_FI = C_FB + 3,
       C_FBI = C_FI + 3, C_M = C_FBI + 3, C_COUNT = C_M + 3 };
static const char *const col_names[C_COUNT] = {
    "insect", "sequence", "wingbeat", "step", "t_ms",
    "Fx_mN", "Fy_mN", "Fz_mN", "Fxb_mN", "Fyb_mN", "Fzb_mN",
    "Fx_inertia_mN", "Fy_inertia_mN", "Fz_inertia_mN",
    "Fxb_inertia_mN", "Fyb_inertia_mN", "Fzb_inertia_mN",
    "Mx_uNm", "My_uNm", "Mz_uNm"};

/* A key of the wingbeat table, for the sorted index. */
typedef struct {
    const char *seq;
    long wb;
    size_t i;
} key;

typedef struct {
    bem_csv *csv;
    long col[C_COUNT]; /* field index of each named column, -1 when absent */
    const bem_step_keys *keys;
    key *order;        /* keys sorted by (sequence, wingbeat) */
} reader;

static int key_cmp(const char *seq_a, long wb_a, const char *seq_b, long wb_b)
{
    const int c = strcmp(seq_a, seq_b);
    if (c) return c;
    return (wb_a > wb_b) - (wb_a < wb_b);
}

static int order_cmp(const void *a, const void *b)
{
    const key *x = a, *y = b;
    return key_cmp(x->seq, x->wb, y->seq, y->wb);
}

/* The key (sequence, wingbeat) among the sorted keys, or SIZE_MAX. */
static size_t find_key(const reader *r, const char *seq, long wb)
{
    size_t lo = 0, hi = r->keys->n;
    while (lo < hi) {
        const size_t mid = lo + (hi - lo) / 2;
        const int c = key_cmp(seq, wb, r->order[mid].seq, r->order[mid].wb);
        if (c == 0) return r->order[mid].i;
        if (c < 0) hi = mid;
        else lo = mid + 1;
    }
    return SIZE_MAX;
}

static bem_status field_error(const reader *r, int c, bem_error *err, const char *expected)
{
    size_t len;
    const char *s = bem_csv_field(r->csv, (size_t)r->col[c], &len);
    char text[BEM_QUOTE_MAX];
    bem_quote(s, len, text);
    return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld:%ld: column '%s': expected %s, got \"%s\"",
                         bem_csv_name(r->csv), bem_csv_line(r->csv),
                         bem_csv_column(r->csv, (size_t)r->col[c]), col_names[c], expected, text);
}

static bem_status number(const reader *r, int c, double *v, bem_error *err)
{
    size_t len;
    const char *s = bem_csv_field(r->csv, (size_t)r->col[c], &len);
    bem_status st = bem_parse_double(s, len, v);
    if (st == BEM_ERR_RANGE) return field_error(r, c, err, "a finite number (this one overflows)");
    if (st != BEM_OK) return field_error(r, c, err, "a number");
    return BEM_OK;
}

/* How many of the three columns from c are present. */
static int group_count(const reader *r, int c)
{
    return (r->col[c] >= 0) + (r->col[c + 1] >= 0) + (r->col[c + 2] >= 0);
}

static bem_status read_header(reader *r, bem_steps *out, bem_error *err)
{
    const char *name = bem_csv_name(r->csv);
    int got = 0;
    bem_status st = bem_csv_next(r->csv, &got, err);
    if (st != BEM_OK) return st;
    if (!got) return bem_error_set(err, BEM_ERR_FORMAT, "%s: empty step table: expected a header",
                                   name);
    const long line = bem_csv_line(r->csv);
    for (int c = 0; c < C_COUNT; c++) r->col[c] = -1;
    for (size_t i = 0; i < bem_csv_nfields(r->csv); i++) {
        const char *f = bem_csv_field(r->csv, i, NULL);
        for (int c = 0; c < C_COUNT; c++) {
            if (strcmp(f, col_names[c]) != 0) continue;
            if (r->col[c] >= 0)
                return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld:%ld: column '%s' given twice",
                                     name, line, bem_csv_column(r->csv, i), f);
            r->col[c] = (long)i;
        }
    }
    for (int c = C_INSECT; c <= C_WINGBEAT; c++)
        if (r->col[c] < 0)
            return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld: step table: missing required "
                                 "column '%s'", name, line, col_names[c]);
    if ((r->col[C_STEP] >= 0) == (r->col[C_TIME] >= 0))
        return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld: step table: expected exactly one of "
                             "the columns 'step' and 't_ms', found %s", name, line,
                             r->col[C_STEP] >= 0 ? "both" : "neither");
    const int groups[5] = {C_F, C_FB, C_FI, C_FBI, C_M};
    for (int g = 0; g < 5; g++) {
        const int k = group_count(r, groups[g]);
        if (k != 0 && k != 3)
            return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld: step table: columns come as a "
                                 "group: expected all of %s, %s, %s or none, found %d", name, line,
                                 col_names[groups[g]], col_names[groups[g] + 1],
                                 col_names[groups[g] + 2], k);
    }
    const int lab = group_count(r, C_F) == 3 || group_count(r, C_FI) == 3;
    const int body = group_count(r, C_FB) == 3 || group_count(r, C_FBI) == 3;
    if (lab && body)
        return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld: step table: lab-axis (Fx_mN, ...) and "
                             "body-axis (Fxb_mN, ...) columns mixed: give the force and its "
                             "inertial part in one of the two", name, line);
    if ((group_count(r, C_FI) == 3 && group_count(r, C_F) == 0) ||
        (group_count(r, C_FBI) == 3 && group_count(r, C_FB) == 0))
        return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld: step table: inertial force columns "
                             "without the measured force they are subtracted from", name, line);
    out->axes = lab ? BEM_STEPS_LAB : body ? BEM_STEPS_BODY : BEM_STEPS_FREE_FLIGHT;
    out->by_time = r->col[C_TIME] >= 0;
    out->has_moments = group_count(r, C_M) == 3;
    return BEM_OK;
}

static int grow(bem_steps *s, size_t *cap)
{
    if (s->n < *cap) return 1;
    const size_t c = *cap ? 2 * *cap : 1024;
    size_t *wb = realloc(s->wb, c * sizeof *wb);
    if (wb) s->wb = wb;
    double *ph = realloc(s->s, c * sizeof *ph);
    if (ph) s->s = ph;
    double(*f)[3] = realloc(s->force, c * sizeof *f);
    if (f) s->force = f;
    long *line = realloc(s->line, c * sizeof *line);
    if (line) s->line = line;
    double(*m)[3] = s->has_moments ? realloc(s->moment, c * sizeof *m) : NULL;
    if (m) s->moment = m;
    if (!wb || !ph || !f || !line || (s->has_moments && !m)) return 0;
    *cap = c;
    return 1;
}

/* One data row into entry s->n. */
static bem_status read_row(const reader *r, int n_t, bem_steps *s, bem_error *err)
{
    const char *name = bem_csv_name(r->csv);
    const long line = bem_csv_line(r->csv);
    for (int c = C_INSECT; c <= C_WINGBEAT; c++) {
        size_t len;
        bem_csv_field(r->csv, (size_t)r->col[c], &len);
        if (len == 0) return field_error(r, c, err, c == C_WINGBEAT ? "an integer wingbeat index"
                                                                     : "an id");
    }
    size_t len;
    const char *ws = bem_csv_field(r->csv, (size_t)r->col[C_WINGBEAT], &len);
    long wbn;
    if (bem_parse_long(ws, len, &wbn) != BEM_OK)
        return field_error(r, C_WINGBEAT, err, "an integer wingbeat index");
    const char *seq = bem_csv_field(r->csv, (size_t)r->col[C_SEQUENCE], NULL);
    const char *ins = bem_csv_field(r->csv, (size_t)r->col[C_INSECT], NULL);
    const size_t k = find_key(r, seq, wbn);
    if (k == SIZE_MAX) {
        char qs[BEM_QUOTE_MAX];
        bem_quote(seq, strlen(seq), qs);
        return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld:%ld: sequence \"%s\", wingbeat %ld: "
                             "expected a wingbeat of the wingbeat table, found none", name, line,
                             bem_csv_column(r->csv, (size_t)r->col[C_SEQUENCE]), qs, wbn);
    }
    if (strcmp(ins, r->keys->insect[k]) != 0) {
        char qi[BEM_QUOTE_MAX], qt[BEM_QUOTE_MAX];
        bem_quote(ins, strlen(ins), qi);
        bem_quote(r->keys->insect[k], strlen(r->keys->insect[k]), qt);
        return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld:%ld: column 'insect': expected \"%s\" "
                             "as in the wingbeat table for this sequence and wingbeat, got \"%s\"",
                             name, line, bem_csv_column(r->csv, (size_t)r->col[C_INSECT]), qt, qi);
    }
    double ph;
    if (r->col[C_STEP] >= 0) {
        const char *f = bem_csv_field(r->csv, (size_t)r->col[C_STEP], &len);
        long step;
        if (bem_parse_long(f, len, &step) != BEM_OK || step < 0 || step >= n_t) {
            char want[96];
            snprintf(want, sizeof want, "a step in 0..%d (N_t = %d; --steps sets it)", n_t - 1,
                     n_t);
            return field_error(r, C_STEP, err, want);
        }
        ph = (double)step / n_t;
    } else {
        double t;
        bem_status st = number(r, C_TIME, &t, err);
        if (st != BEM_OK) return st;
        const double T = r->keys->period[k] * 1e3;
        if (!(t >= 0.0 && t < T)) {
            char want[96];
            snprintf(want, sizeof want, "a time within the wingbeat, 0 <= t_ms < %.17g", T);
            return field_error(r, C_TIME, err, want);
        }
        ph = t / T;
    }
    double f[3] = {0.0, 0.0, 0.0};
    const int fc = s->axes == BEM_STEPS_LAB ? C_F : C_FB, ic = fc == C_F ? C_FI : C_FBI;
    for (int a = 0; s->axes != BEM_STEPS_FREE_FLIGHT && a < 3; a++) {
        double v, in = 0.0;
        bem_status st = number(r, fc + a, &v, err);
        if (st == BEM_OK && r->col[ic] >= 0) st = number(r, ic + a, &in, err);
        if (st != BEM_OK) return st;
        f[a] = v - in;
    }
    for (int a = 0; s->has_moments && a < 3; a++) {
        bem_status st = number(r, C_M + a, &s->moment[s->n][a], err);
        if (st != BEM_OK) return st;
    }
    s->wb[s->n] = k;
    s->s[s->n] = ph;
    memcpy(s->force[s->n], f, sizeof f);
    s->line[s->n] = line;
    s->n++;
    return BEM_OK;
}

bem_status bem_steps_read(bem_csv *csv, const bem_step_keys *keys, int n_t, bem_steps *out,
                          bem_error *err)
{
    memset(out, 0, sizeof *out);
    reader r = {csv, {0}, keys, malloc((keys->n ? keys->n : 1) * sizeof(key))};
    if (!r.order) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
    for (size_t i = 0; i < keys->n; i++) r.order[i] = (key){keys->sequence[i], keys->wingbeat[i], i};
    qsort(r.order, keys->n, sizeof *r.order, order_cmp);
    bem_status st = read_header(&r, out, err);
    size_t cap = 0, ncol = st == BEM_OK ? bem_csv_nfields(csv) : 0;
    while (st == BEM_OK) {
        int got = 0;
        if ((st = bem_csv_next(csv, &got, err)) != BEM_OK || !got) break;
        if (bem_csv_nfields(csv) != ncol) {
            st = bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld: expected %zu fields as in the "
                               "header, got %zu", bem_csv_name(csv), bem_csv_line(csv), ncol,
                               bem_csv_nfields(csv));
            break;
        }
        if (!grow(out, &cap)) {
            st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory reading the step table");
            break;
        }
        st = read_row(&r, n_t, out, err);
    }
    if (st == BEM_OK && out->n == 0)
        st = bem_error_set(err, BEM_ERR_FORMAT, "%s: the step table has no rows",
                           bem_csv_name(csv));
    free(r.order);
    if (st != BEM_OK) bem_steps_free(out);
    return st;
}

void bem_steps_free(bem_steps *s)
{
    if (!s) return;
    BEM_FREE(s->wb, s->s, s->force, s->moment, s->line);
    memset(s, 0, sizeof *s);
}
