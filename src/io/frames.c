/* The frame table and the wingbeat-boundary table (frames.h, FORMAT.md):
 * read, checked with located messages, angles unwrapped per sequence. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "bemfit/core/array.h"
#include "bemfit/core/constants.h"
#include "bemfit/core/numbers.h"
#include "bemfit/core/quote.h"
#include "bemfit/io/csv.h"
#include "bemfit/io/frames.h"
#include "bemfit/kin/segment.h"

/* What a column of a frame table means. */
enum {
    F_EXTRA, F_INSECT, F_SEQUENCE, F_T_MS, F_FRAME, F_VAR, F_MASS, F_RHO, F_LENGTH, F_HINGE
};

typedef struct {
    int kind, index; /* F_VAR: the variable; F_HINGE: the axis */
    double scale;    /* file unit to the stored unit */
} fcol;

/* Per-sequence constants, in the order of bem_frame_seq's fields. */
#define N_CONST 6

typedef struct {
    bem_csv *csv;
    bem_frames *f;
    fcol *col;
    size_t ncol;
    double fps;
    size_t cap, seq_cap;
    size_t *name_off; /* insect, sequence offsets in f->names per sequence */
    long *const_col;  /* column of each constant, -1 when absent */
    size_t i_ins, i_seq, i_time;
} reader;

void bem_frames_column(bem_var v, char *buf, size_t size)
{
    snprintf(buf, size, "%s_%s", bem_var_name(v), v <= BEM_VAR_Z ? "mm" : "deg");
}

void bem_frames_free(bem_frames *f)
{
    if (!f) return;
    BEM_FREE(f->t_ms, f->q, f->seq, f->names);
    memset(f, 0, sizeof *f);
}

static bem_status located(const reader *r, size_t i, bem_error *err, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static bem_status located(const reader *r, size_t i, bem_error *err, const char *fmt, ...)
{
    char what[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld:%ld: %s", bem_csv_name(r->csv),
                         bem_csv_line(r->csv), bem_csv_column(r->csv, i), what);
}

/* Column kind of name s. */
static fcol classify(const char *s)
{
    static const char *const named[] = {"insect", "sequence", "t_ms", "frame", NULL,
                                        "mass_mg", "rho_kgm3", "wing_length_mm", NULL};
    for (int k = F_INSECT; k <= F_LENGTH; k++)
        if (named[k - 1] && strcmp(s, named[k - 1]) == 0) return (fcol){k, 0, 1.0};
    for (int a = 0; a < 3; a++) {
        char name[16];
        snprintf(name, sizeof name, "hinge_%c_mm", "xyz"[a]);
        if (strcmp(s, name) == 0) return (fcol){F_HINGE, a, 1.0};
    }
    const char *us = strrchr(s, '_');
    const int v = us ? bem_var_lookup(s, (size_t)(us - s)) : -1;
    if (v < 0) return (fcol){F_EXTRA, 0, 0.0};
    if (v <= BEM_VAR_Z && strcmp(us, "_mm") == 0) return (fcol){F_VAR, v, 1e-3};
    if (v <= BEM_VAR_Z && strcmp(us, "_m") == 0) return (fcol){F_VAR, v, 1.0};
    if (v > BEM_VAR_Z && strcmp(us, "_deg") == 0) return (fcol){F_VAR, v, 1.0};
    return (fcol){-1, v, 0.0};
}

static bem_status read_header(reader *r, bem_error *err)
{
    int got;
    bem_status st = bem_csv_next(r->csv, &got, err);
    if (st != BEM_OK) return st;
    const char *name = bem_csv_name(r->csv);
    if (!got) return bem_error_set(err, BEM_ERR_FORMAT, "%s: empty file, expected a header row", name);
    r->ncol = bem_csv_nfields(r->csv);
    r->col = calloc(r->ncol, sizeof *r->col);
    if (!r->col) return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", name);
    int seen[F_HINGE + 3] = {0}, seen_var[BEM_NVAR] = {0};
    const size_t repeat = bem_csv_first_repeat(r->csv);
    if (repeat == SIZE_MAX) return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", name);
    for (size_t i = 0; i < r->ncol; i++) {
        const char *s = bem_csv_field(r->csv, i, NULL);
        char q[BEM_QUOTE_MAX];
        bem_quote(s, strlen(s), q);
        if (i == repeat) return located(r, i, err, "column '%s': duplicated column name", q);
        r->col[i] = classify(s);
        const fcol *c = &r->col[i];
        if (c->kind == F_INSECT) r->i_ins = i;
        if (c->kind == F_SEQUENCE) r->i_seq = i;
        if (c->kind == F_T_MS || c->kind == F_FRAME) r->i_time = i;
        if (c->kind >= F_MASS && c->kind <= F_LENGTH) r->const_col[c->kind - F_MASS] = (long)i;
        if (c->kind == F_HINGE) r->const_col[3 + c->index] = (long)i;
        if (c->kind < 0 && strcmp(strrchr(s, '_'), "_c0") == 0)
            return located(r, i, err,
                           "column '%s': a harmonic coefficient: this is a wingbeat table, not a "
                           "frame table (FORMAT.md); the other commands read it as it is",
                           q);
        if (c->kind < 0)
            return located(r, i, err,
                           "column '%s': expected %s_%s (the unit in the name)", q,
                           bem_var_name((bem_var)c->index),
                           c->index <= BEM_VAR_Z ? "mm or _m" : "deg");
        if (c->kind == F_VAR) {
            if (seen_var[c->index])
                return located(r, i, err, "column '%s': %s given twice (in two units?)", q,
                               bem_var_name((bem_var)c->index));
            seen_var[c->index] = 1;
        } else if (c->kind == F_HINGE) {
            seen[F_HINGE + c->index] = 1;
        } else {
            seen[c->kind] = 1;
        }
    }
    static const char *const required[] = {"insect", "sequence", "mass_mg", "rho_kgm3",
                                           "wing_length_mm"};
    static const int req_kind[] = {F_INSECT, F_SEQUENCE, F_MASS, F_RHO, F_LENGTH};
    const long line = bem_csv_line(r->csv);
    for (int k = 0; k < 5; k++)
        if (!seen[req_kind[k]])
            return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld: missing required column '%s'",
                                 name, line, required[k]);
    for (int v = 0; v < BEM_NVAR; v++)
        if (!seen_var[v]) {
            char col[32];
            bem_frames_column((bem_var)v, col, sizeof col);
            return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld: missing required column '%s'%s",
                                 name, line, col, v <= BEM_VAR_Z ? " (or in metres, _m)" : "");
        }
    if (seen[F_T_MS] && seen[F_FRAME])
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s:%ld: both 't_ms' and 'frame' given; expected one time column",
                             name, line);
    if (!seen[F_T_MS] && !seen[F_FRAME])
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s:%ld: missing the time column: expected 't_ms', or 'frame' "
                             "with --fps",
                             name, line);
    if (seen[F_FRAME] && !(r->fps > 0.0))
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s:%ld: the time column is 'frame': give the frame rate (--fps)",
                             name, line);
    const int n_hinge = seen[F_HINGE] + seen[F_HINGE + 1] + seen[F_HINGE + 2];
    if (n_hinge != 0 && n_hinge != 3)
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s:%ld: hinge columns come as a group: expected all of "
                             "hinge_x_mm, hinge_y_mm, hinge_z_mm or none, found %d",
                             name, line, n_hinge);
    r->f->has_hinge = n_hinge == 3;
    return BEM_OK;
}

static bem_status name_add(reader *r, const char *s, size_t *off, bem_error *err)
{
    bem_frames *f = r->f;
    const size_t n = strlen(s) + 1;
    if (!bem_grow(&f->names, &f->names_cap, f->names_len + n, 1, 4096))
        return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");

    memcpy(f->names + f->names_len, s, n);
    *off = f->names_len;
    f->names_len += n;
    return BEM_OK;
}

static bem_status grow(reader *r, bem_error *err)
{
    bem_frames *f = r->f;
    if (f->n < r->cap) return BEM_OK;
    const size_t cap = r->cap ? 2 * r->cap : 4096;
    double *t = realloc(f->t_ms, cap * sizeof *t);
    if (t) f->t_ms = t;
    double *q = t ? realloc(f->q, cap * BEM_NVAR * sizeof *q) : NULL;
    if (!q) return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", bem_csv_name(r->csv));
    f->q = q;
    r->cap = cap;
    return BEM_OK;
}

/* A new sequence starts at the current row with the ids in fields i_ins, i_seq. */
static bem_status new_sequence(reader *r, size_t i_ins, size_t i_seq, bem_error *err)
{
    bem_frames *f = r->f;
    const char *seq = bem_csv_field(r->csv, i_seq, NULL);
    for (size_t k = 0; k < f->n_seq; k++)
        if (strcmp(f->names + r->name_off[2 * k + 1], seq) == 0) {
            char q[BEM_QUOTE_MAX];
            return located(r, i_seq, err,
                           "sequence '%s' appears again after other sequences (its frames "
                           "start at line %ld); expected the frames of a sequence together",
                           bem_quote(seq, strlen(seq), q), f->seq[k].line);
        }
    if (f->n_seq == r->seq_cap) {
        const size_t cap = r->seq_cap ? 2 * r->seq_cap : 64;
        bem_frame_seq *p = realloc(f->seq, cap * sizeof *p);
        if (p) f->seq = p;
        size_t *o = p ? realloc(r->name_off, 2 * cap * sizeof *o) : NULL;
        if (!o) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
        r->name_off = o;
        r->seq_cap = cap;
    }
    bem_frame_seq *s = &f->seq[f->n_seq];
    memset(s, 0, sizeof *s);
    s->first = f->n;
    s->line = bem_csv_line(r->csv);
    bem_status st = name_add(r, bem_csv_field(r->csv, i_ins, NULL), &r->name_off[2 * f->n_seq], err);
    if (st == BEM_OK)
        st = name_add(r, seq, &r->name_off[2 * f->n_seq + 1], err);
    if (st == BEM_OK) f->n_seq++;
    return st;
}

/* The number in field i, or NaN when missing (empty or "nan"): *missing. */
static bem_status value_at(const reader *r, size_t i, double *v, int allow_missing, bem_error *err)
{
    size_t len;
    const char *s = bem_csv_field(r->csv, i, &len);
    if (allow_missing && (len == 0 || strcasecmp(s, "nan") == 0)) {
        *v = NAN;
        return BEM_OK;
    }
    const bem_status st = bem_parse_double(s, len, v);
    if (st == BEM_OK) return BEM_OK;
    char q[BEM_QUOTE_MAX];
    return located(r, i, err, "expected %s, got %s%s%s",
                   st == BEM_ERR_RANGE ? "a finite number (this one overflows)"
                   : allow_missing     ? "a number (or empty or nan for a missing value)"
                                       : "a number",
                   len ? "\"" : "", len ? bem_quote(s, len, q) : "an empty field", len ? "\"" : "");
}

static bem_status read_row(reader *r, bem_error *err)
{
    bem_frames *f = r->f;
    const size_t nf = bem_csv_nfields(r->csv);
    if (nf != r->ncol)
        return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld: expected %zu fields as in the header, got %zu",
                             bem_csv_name(r->csv), bem_csv_line(r->csv), r->ncol, nf);
    const size_t i_ins = r->i_ins, i_seq = r->i_seq;
    for (size_t i = 0; i < 2; i++) {
        const size_t k = i ? i_seq : i_ins;
        size_t len;
        bem_csv_field(r->csv, k, &len);
        if (len == 0) return located(r, k, err, "expected an id, got an empty field");
    }
    const char *seq = bem_csv_field(r->csv, i_seq, NULL), *ins = bem_csv_field(r->csv, i_ins, NULL);
    int fresh = f->n_seq == 0 || strcmp(f->names + r->name_off[2 * f->n_seq - 1], seq) != 0;
    bem_status st = BEM_OK;
    if (fresh) st = new_sequence(r, i_ins, i_seq, err);
    if (st != BEM_OK) return st;
    bem_frame_seq *s = &f->seq[f->n_seq - 1];
    if (!fresh && strcmp(f->names + r->name_off[2 * f->n_seq - 2], ins) != 0) {
        char q[BEM_QUOTE_MAX], p[BEM_QUOTE_MAX], o[BEM_QUOTE_MAX];
        const char *own = f->names + r->name_off[2 * f->n_seq - 2];
        return located(r, i_ins, err, "sequence '%s' belongs to insect '%s' (line %ld), not '%s'",
                       bem_quote(seq, strlen(seq), q), bem_quote(own, strlen(own), o), s->line,
                       bem_quote(ins, strlen(ins), p));
    }
    if ((st = grow(r, err)) != BEM_OK) return st;
    const size_t j = f->n;
    double *q = &f->q[j * BEM_NVAR];
    double t = 0.0, cst[N_CONST] = {0, 0, 0, 0, 0, 0};
    int missing = 0;
    for (size_t i = 0; i < r->ncol && st == BEM_OK; i++) {
        const fcol *c = &r->col[i];
        double v;
        switch (c->kind) {
        case F_T_MS:
        case F_FRAME:
            st = value_at(r, i, &v, 0, err);
            t = c->kind == F_T_MS ? v : v / r->fps * 1e3;
            break;
        case F_VAR:
            st = value_at(r, i, &v, 1, err);
            if (st == BEM_OK && c->index >= BEM_VAR_YAW && fabs(v) > BEM_FRAMES_ANGLE_MAX_DEG) {
                char name[32];
                bem_frames_column((bem_var)c->index, name, sizeof name);
                st = located(r, i, err, "column '%s': expected an angle within +-%g deg, got %g",
                             name, BEM_FRAMES_ANGLE_MAX_DEG, v);
            }
            q[c->index] = v * c->scale;
            missing |= isnan(v);
            break;
        case F_MASS:
        case F_RHO:
        case F_LENGTH:
            st = value_at(r, i, &v, 0, err);
            if (st == BEM_OK && !(v > 0.0)) st = located(r, i, err, "expected a number > 0");
            cst[c->kind - F_MASS] = v;
            break;
        case F_HINGE:
            st = value_at(r, i, &v, 0, err);
            cst[3 + c->index] = v;
            break;
        default: break;
        }
    }
    if (st != BEM_OK) return st;
    double *have[N_CONST] = {&s->mass_mg, &s->rho_kgm3, &s->wing_length_mm,
                             &s->hinge_mm[0], &s->hinge_mm[1], &s->hinge_mm[2]};
    static const char *const cname[N_CONST] = {"mass_mg", "rho_kgm3", "wing_length_mm",
                                               "hinge_x_mm", "hinge_y_mm", "hinge_z_mm"};
    for (int k = 0; k < N_CONST; k++) {
        if (s->n == 0) {
            *have[k] = cst[k];
        } else if (cst[k] != *have[k] && r->const_col[k] >= 0) {
            char q1[BEM_QUOTE_MAX];
            return located(r, (size_t)r->const_col[k], err,
                           "%s changes within sequence '%s' (%g at line %ld, now %g); expected "
                           "one value per sequence",
                           cname[k], bem_quote(seq, strlen(seq), q1), *have[k], s->line, cst[k]);
        }
    }
    if (s->n > 0) {
        const double prev = f->t_ms[j - 1];
        char qs[BEM_QUOTE_MAX];
        bem_quote(seq, strlen(seq), qs);
        if (t == prev)
            return located(r, r->i_time, err, "duplicate time %g ms in sequence '%s' (the frame before "
                                             "has the same time)", t, qs);
        if (t < prev)
            return located(r, r->i_time, err,
                           "frames out of time order in sequence '%s': %g ms after %g ms; expected "
                           "increasing times",
                           qs, t, prev);
    }
    f->t_ms[j] = t;
    f->n_missing += (size_t)missing;
    f->n++;
    s->n++;
    return BEM_OK;
}

/* Units that look wrong, as the wingbeat table warns of periods in seconds
 * and stroke amplitudes in radians: one line each, the first sequence that
 * shows it. */
static void plausibility(reader *r, int time_is_ms, bem_log_fn warn, void *warn_ctx)
{
    const bem_frames *f = r->f;
    if (!warn) return;
    char msg[BEM_ERROR_MSG_MAX];
    const char *name = bem_csv_name(r->csv);
    for (size_t k = 0; time_is_ms && k < f->n_seq; k++) {
        const bem_frame_seq *s = &f->seq[k];
        if (s->n < 3) continue;
        double dt[64];
        size_t m = 0;
        for (size_t j = s->first + 1; j < s->first + s->n && m < 64; j++)
            dt[m++] = f->t_ms[j] - f->t_ms[j - 1];
        qsort(dt, m, sizeof *dt, bem_cmp_double);
        /* No camera films insects at a megahertz: frames 1 us apart are
         * times in seconds. */
        if (dt[m / 2] < 1e-3) {
            snprintf(msg, sizeof msg,
                     "%s:%ld: frames %g ms apart in sequence '%s' look like seconds, not "
                     "milliseconds (multiply t_ms by 1000?)",
                     name, s->line, dt[m / 2], s->sequence);
            warn(warn_ctx, msg);
        }
        break;
    }
    for (size_t k = 0; k < f->n_seq; k++) {
        const bem_frame_seq *s = &f->seq[k];
        double lo = INFINITY, hi = -INFINITY;
        for (size_t j = s->first; j < s->first + s->n; j++) {
            const double v = f->q[j * BEM_NVAR + BEM_VAR_PHI_R];
            if (isnan(v)) continue;
            lo = fmin(lo, v);
            hi = fmax(hi, v);
        }
        if (!(hi > lo)) continue;
        /* A full stroke of a flapping wing is tens of degrees; in radians
         * it would be below 2 pi. */
        if (hi - lo < 7.0) {
            snprintf(msg, sizeof msg,
                     "%s:%ld: the stroke angle phiR_deg spans %.3g deg in sequence '%s', which "
                     "looks like radians; angles must be in degrees (multiply by %.6g?)",
                     name, s->line, hi - lo, s->sequence, 1.0 / BEM_DEG);
            warn(warn_ctx, msg);
        }
        break;
    }
}

static bem_status load(bem_csv *csv, double fps, bem_log_fn warn, void *warn_ctx, bem_frames *f,
                       bem_error *err)
{
    memset(f, 0, sizeof *f);
    if (!csv) return err ? err->code : BEM_ERR_IO;
    long const_col[N_CONST];
    reader r = {csv, f, NULL, 0, fps, 0, 0, NULL, const_col, 0, 0, 0};
    for (int k = 0; k < N_CONST; k++) const_col[k] = -1;
    bem_status st = read_header(&r, err);
    while (st == BEM_OK) {
        int got;
        st = bem_csv_next(csv, &got, err);
        if (st != BEM_OK || !got) break;
        st = read_row(&r, err);
    }
    if (st == BEM_OK && f->n == 0)
        st = bem_error_set(err, BEM_ERR_FORMAT, "%s: no frames after the header", bem_csv_name(csv));
    if (st == BEM_OK) {
        for (size_t k = 0; k < f->n_seq; k++) {
            f->seq[k].insect = f->names + r.name_off[2 * k];
            f->seq[k].sequence = f->names + r.name_off[2 * k + 1];
            for (int v = BEM_VAR_YAW; v < BEM_NVAR; v++)
                f->n_unwrapped += bem_unwrap_deg(&f->q[f->seq[k].first * BEM_NVAR + (size_t)v],
                                                 f->seq[k].n, BEM_NVAR);
        }
        int time_is_ms = 0;
        for (size_t i = 0; i < r.ncol; i++) time_is_ms |= r.col[i].kind == F_T_MS;
        plausibility(&r, time_is_ms, warn, warn_ctx);
    }
    free(r.col);
    free(r.name_off);
    bem_csv_close(csv);
    if (st != BEM_OK) bem_frames_free(f);
    return st;
}

bem_status bem_frames_load(const char *path, double fps, bem_log_fn warn, void *warn_ctx,
                           bem_frames *f, bem_error *err)
{
    return load(bem_csv_open(path, err), fps, warn, warn_ctx, f, err);
}

bem_status bem_frames_load_mem(const char *name, const char *text, size_t len, double fps,
                               bem_log_fn warn, void *warn_ctx, bem_frames *f, bem_error *err)
{
    return load(bem_csv_open_mem(name, text, len, err), fps, warn, warn_ctx, f, err);
}

/* ---- known wingbeat boundaries ---- */

void bem_bounds_free(bem_bounds *b)
{
    if (!b) return;
    for (size_t k = 0; b->sequence && k < b->n_seq; k++) free(b->sequence[k]);
    BEM_FREE(b->sequence, b->first, b->n, b->t_start_ms, b->period_ms);
    memset(b, 0, sizeof *b);
}

long bem_bounds_find(const bem_bounds *b, const char *id)
{
    for (size_t k = 0; k < b->n_seq; k++)
        if (strcmp(b->sequence[k], id) == 0) return (long)k;
    return -1;
}

typedef struct {
    char *id;
    double t, period;
    long line;
} bound_row;

static int cmp_bound(const void *a, const void *b)
{
    const bound_row *x = a, *y = b;
    const int c = strcmp(x->id, y->id);
    if (c) return c;
    return (x->line > y->line) - (x->line < y->line); /* file order within a sequence */
}

static bem_status bounds_read(bem_csv *csv, bound_row **rows, size_t *n, bem_error *err)
{
    const char *name = bem_csv_name(csv);
    int got;
    bem_status st = bem_csv_next(csv, &got, err);
    if (st != BEM_OK) return st;
    if (!got) return bem_error_set(err, BEM_ERR_FORMAT, "%s: empty file, expected a header row", name);
    const size_t ncol = bem_csv_nfields(csv);
    long i_seq = -1, i_per = -1, i_t = -1;
    for (size_t i = 0; i < ncol; i++) {
        const char *s = bem_csv_field(csv, i, NULL);
        if (strcmp(s, "sequence") == 0) i_seq = (long)i;
        if (strcmp(s, "period_ms") == 0) i_per = (long)i;
        if (strcmp(s, "t_start_ms") == 0) i_t = (long)i;
    }
    if (i_seq < 0 || i_per < 0)
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s:%ld: missing required column '%s' (wingbeat boundaries: "
                             "sequence, period_ms and optionally t_start_ms)",
                             name, bem_csv_line(csv), i_seq < 0 ? "sequence" : "period_ms");
    size_t cap = 0;
    for (;;) {
        if ((st = bem_csv_next(csv, &got, err)) != BEM_OK || !got) return st;
        if (bem_csv_nfields(csv) != ncol)
            return bem_error_set(err, BEM_ERR_FORMAT,
                                 "%s:%ld: expected %zu fields as in the header, got %zu", name,
                                 bem_csv_line(csv), ncol, bem_csv_nfields(csv));
        if (*n == cap) {
            cap = cap ? 2 * cap : 1024;
            bound_row *p = realloc(*rows, cap * sizeof *p);
            if (!p) return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", name);
            *rows = p;
        }
        bound_row *r = &(*rows)[*n];
        size_t len;
        const char *id = bem_csv_field(csv, (size_t)i_seq, &len);
        if (len == 0)
            return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld:%ld: column 'sequence': expected an id, got an empty field",
                                 name, bem_csv_line(csv), bem_csv_column(csv, (size_t)i_seq));
        const long cols[2] = {i_per, i_t};
        double v[2] = {0.0, NAN};
        for (int k = 0; k < 2; k++) {
            if (cols[k] < 0) continue;
            const char *s = bem_csv_field(csv, (size_t)cols[k], &len);
            if (bem_parse_double(s, len, &v[k]) != BEM_OK || (k == 0 && !(v[k] > 0.0))) {
                char q[BEM_QUOTE_MAX];
                return bem_error_set(err, BEM_ERR_FORMAT,
                                     "%s:%ld:%ld: column '%s': expected a number%s, got \"%s\"",
                                     name, bem_csv_line(csv), bem_csv_column(csv, (size_t)cols[k]),
                                     k ? "t_start_ms" : "period_ms", k ? "" : " > 0",
                                     bem_quote(s, len, q));
            }
        }
        r->id = strdup(id);
        if (!r->id) return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", name);
        r->period = v[0];
        r->t = v[1];
        r->line = bem_csv_line(csv);
        (*n)++;
    }
}

bem_status bem_bounds_load(const char *path, bem_bounds *b, bem_error *err)
{
    memset(b, 0, sizeof *b);
    bem_csv *csv = bem_csv_open(path, err);
    if (!csv) return err ? err->code : BEM_ERR_IO;
    bound_row *rows = NULL;
    size_t n = 0;
    bem_status st = bounds_read(csv, &rows, &n, err);
    if (st == BEM_OK && n == 0)
        st = bem_error_set(err, BEM_ERR_FORMAT, "%s: no wingbeats after the header", bem_csv_name(csv));
    if (st == BEM_OK) {
        qsort(rows, n, sizeof *rows, cmp_bound);
        size_t n_seq = 0;
        for (size_t i = 0; i < n; i++) n_seq += i == 0 || strcmp(rows[i].id, rows[i - 1].id) != 0;
        b->sequence = calloc(n_seq, sizeof *b->sequence);
        b->first = malloc(n_seq * sizeof *b->first);
        b->n = calloc(n_seq, sizeof *b->n);
        b->t_start_ms = malloc(n * sizeof *b->t_start_ms);
        b->period_ms = malloc(n * sizeof *b->period_ms);
        if (!b->sequence || !b->first || !b->n || !b->t_start_ms || !b->period_ms)
            st = bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
        for (size_t i = 0; st == BEM_OK && i < n; i++) {
            const int fresh = i == 0 || strcmp(rows[i].id, b->sequence[b->n_seq - 1]) != 0;
            if (fresh) {
                b->first[b->n_seq] = i;
                b->sequence[b->n_seq++] = rows[i].id;
                rows[i].id = NULL;
            }
            const size_t k = b->n_seq - 1;
            /* Without t_start_ms, wingbeats follow each other from t = 0, so
             * the starts are the running sum of the periods, in the order
             * the simulator's frames accumulate them. */
            double t = rows[i].t;
            if (isnan(t)) t = fresh ? 0.0 : b->t_start_ms[i - 1] + b->period_ms[i - 1];
            if (!fresh && !(t >= b->t_start_ms[i - 1] + b->period_ms[i - 1] * (1.0 - 1e-9))) {
                st = bem_error_set(err, BEM_ERR_FORMAT,
                                   "%s:%ld: wingbeat of sequence '%s' starts at %g ms, before the "
                                   "end of the one before (line %ld, %g ms); expected wingbeats "
                                   "in time order",
                                   bem_csv_name(csv), rows[i].line, b->sequence[k], t,
                                   rows[i - 1].line, b->t_start_ms[i - 1] + b->period_ms[i - 1]);
                break;
            }
            b->t_start_ms[i] = t;
            b->period_ms[i] = rows[i].period;
            b->n[k]++;
        }
        b->n_wb = n;
    }
    for (size_t i = 0; i < n; i++) free(rows[i].id);
    free(rows);
    bem_csv_close(csv);
    if (st != BEM_OK) bem_bounds_free(b);
    return st;
}
