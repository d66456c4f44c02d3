/* The wing shape table read from a file or from memory, and wing sets: a
 * shape per insect and side, from one table or a directory (wing_table.h). */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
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

/* One shape of a table: an insect's (or every insect's, insect NULL) wing on
 * one side ('R', 'L') or both (0). */
typedef struct {
    char *insect;
    char side;
    long line;   /* its first row */
    bem_wing_shape shape;
} group;

typedef struct {
    group *g;
    size_t n, cap;
} groups;

static void groups_free(groups *gs)
{
    for (size_t k = 0; k < gs->n; k++) {
        free(gs->g[k].insect);
        bem_wing_shape_free(&gs->g[k].shape);
    }
    free(gs->g);
    memset(gs, 0, sizeof *gs);
}

/* The checks of a finished shape: its tip and bem_wing_shape_check. */
static bem_status shape_finish(bem_csv *c, const bem_wing_shape *shape, long last_line,
                               bem_error *err)
{
    if (shape->r_hat[shape->n - 1] != 1.0)
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s:%ld: column 'r_hat': the last station must be the wing tip, "
                             "r_hat = 1, got %g",
                             bem_csv_name(c), last_line, shape->r_hat[shape->n - 1]);
    if (!(bem_wing_shape_mean_chord(shape) > 0.0))
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s:%ld: column 'c_hat': every chord of the shape ending here is 0: "
                             "a wing without area has no blade-element forces",
                             bem_csv_name(c), last_line);
    return bem_wing_shape_check(shape, bem_csv_name(c), err);
}

/* Append one station from the current record to shape (grown by doubling,
 * capacity *cap), checked against the stations before it. */
static bem_status add_station(bem_csv *c, const size_t idx[3], bem_wing_shape *shape,
                              size_t *cap, bem_error *err)
{
    if (shape->n == *cap) {
        *cap = *cap ? 2 * *cap : 64;
        double *r = realloc(shape->r_hat, *cap * sizeof *r);
        if (r) shape->r_hat = r;
        double *ch = realloc(shape->c_hat, *cap * sizeof *ch);
        if (ch) shape->c_hat = ch;
        double *x = realloc(shape->xle_hat, *cap * sizeof *x);
        if (x) shape->xle_hat = x;
        if (!r || !ch || !x)
            return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", bem_csv_name(c));
    }
    double *dst[3] = {shape->r_hat, shape->c_hat, shape->xle_hat};
    for (int k = 0; k < 3; k++) {
        size_t len;
        const char *f = bem_csv_field(c, idx[k], &len);
        if (bem_parse_double(f, len, &dst[k][shape->n]) != BEM_OK)
            return station_error(c, idx[k], k, "a finite number", err);
    }
    /* The invariants of bem_wing_shape_check, tested here as well so that
     * the message can point at the offending line. */
    const size_t n = shape->n;
    if (n == 0 && shape->r_hat[0] != 0.0)
        return station_error(c, idx[0], 0, "0 at the first station (the hinge)", err);
    if (n > 0 && !(shape->r_hat[n] > shape->r_hat[n - 1])) {
        char what[96];
        snprintf(what, sizeof what, "a value above the previous station's %g (strictly "
                                    "ascending)", shape->r_hat[n - 1]);
        return station_error(c, idx[0], 0, what, err);
    }
    if (shape->r_hat[n] > 1.0) return station_error(c, idx[0], 0, "a span station in [0, 1]", err);
    if (!(shape->c_hat[n] >= 0.0 && shape->c_hat[n] <= BEM_WING_HAT_MAX))
        return station_error(c, idx[1], 1, "a chord c/R in [0, 10] (a fraction of the wing length)",
                             err);
    if (!(fabs(shape->xle_hat[n]) <= BEM_WING_HAT_MAX))
        return station_error(c, idx[2], 2, "a leading-edge offset x_LE/R in [-10, 10]", err);
    shape->n++;
    return BEM_OK;
}

/* The optional text column `name` of the current record: its index, or nf. */
static size_t find_column(bem_csv *c, size_t nf, const char *name, bem_status *st, bem_error *err)
{
    size_t at = nf;
    for (size_t i = 0; i < nf && *st == BEM_OK; i++)
        if (strcmp(bem_csv_field(c, i, NULL), name) == 0) {
            if (at != nf)
                *st = bem_error_set(err, BEM_ERR_FORMAT,
                                    "%s:%ld:%ld: column '%s': duplicated column name",
                                    bem_csv_name(c), bem_csv_line(c), bem_csv_column(c, i), name);
            at = i;
        }
    return at;
}

/* Every shape of the table: one per run of rows with the same insect and
 * side (FORMAT.md "Wing shape table"). *has_insect: the table has an
 * `insect` column. The groups are checked each on its own; how they fit
 * together (both sides, no repeats) is checked by the caller. */
static bem_status load_groups(bem_csv *c, groups *gs, int *has_insect, bem_error *err)
{
    size_t idx[3], nf = 0, cap = 0, i_ins = 0, i_side = 0;
    long last_line = 0;
    int got;
    memset(gs, 0, sizeof *gs);
    bem_status st = bem_csv_next(c, &got, err);
    if (st == BEM_OK && !got)
        st = bem_error_set(err, BEM_ERR_FORMAT, "%s: empty file, expected a header row",
                           bem_csv_name(c));
    if (st == BEM_OK) {
        nf = bem_csv_nfields(c);
        for (int k = 0; k < 3 && st == BEM_OK; k++) {
            idx[k] = find_column(c, nf, shape_names[k], &st, err);
            if (st == BEM_OK && idx[k] == nf)
                st = bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld: missing required column '%s'",
                                   bem_csv_name(c), bem_csv_line(c), shape_names[k]);
        }
        i_ins = find_column(c, nf, "insect", &st, err);
        i_side = find_column(c, nf, "side", &st, err);
        *has_insect = i_ins != nf;
    }
    group *cur = NULL;
    while (st == BEM_OK) {
        st = bem_csv_next(c, &got, err);
        if (st != BEM_OK || !got) break;
        if (bem_csv_nfields(c) != nf) {
            st = bem_error_set(err, BEM_ERR_FORMAT,
                               "%s:%ld: expected %zu fields as in the header, got %zu",
                               bem_csv_name(c), bem_csv_line(c), nf, bem_csv_nfields(c));
            break;
        }
        size_t ilen = 0, slen = 0;
        const char *ins = i_ins < nf ? bem_csv_field(c, i_ins, &ilen) : "";
        const char *side = i_side < nf ? bem_csv_field(c, i_side, &slen) : "";
        char sd = 0;
        if (slen == 1 && (side[0] == 'R' || side[0] == 'L')) {
            sd = side[0];
        } else if (slen) {
            char text[BEM_QUOTE_MAX];
            st = bem_error_set(err, BEM_ERR_FORMAT,
                               "%s:%ld:%ld: column 'side': expected R, L or empty (both wings), "
                               "got \"%s\"",
                               bem_csv_name(c), bem_csv_line(c), bem_csv_column(c, i_side),
                               bem_quote(side, slen, text));
            break;
        }
        if (i_ins < nf && ilen == 0) {
            st = bem_error_set(err, BEM_ERR_FORMAT,
                               "%s:%ld:%ld: column 'insect': expected an insect id, got an "
                               "empty field",
                               bem_csv_name(c), bem_csv_line(c), bem_csv_column(c, i_ins));
            break;
        }
        if (!cur || cur->side != sd || strlen(cur->insect) != ilen ||
            memcmp(cur->insect, ins, ilen) != 0) {
            if (cur && (st = shape_finish(c, &cur->shape, last_line, err)) != BEM_OK) break;
            if (!bem_grow(&gs->g, &gs->cap, gs->n + 1, sizeof *gs->g, 8)) {
                st = bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", bem_csv_name(c));
                break;
            }

            cur = &gs->g[gs->n];
            memset(cur, 0, sizeof *cur);
            cur->side = sd;
            cur->line = bem_csv_line(c);
            if (!(cur->insect = malloc(ilen + 1))) {
                st = bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", bem_csv_name(c));
                break;
            }
            memcpy(cur->insect, ins, ilen);
            cur->insect[ilen] = '\0';
            gs->n++;
            cap = 0;
        }
        if ((st = add_station(c, idx, &cur->shape, &cap, err)) != BEM_OK) break;
        last_line = bem_csv_line(c);
    }
    if (st == BEM_OK && gs->n == 0)
        st = bem_error_set(err, BEM_ERR_FORMAT, "%s: no stations after the header",
                           bem_csv_name(c));
    else if (st == BEM_OK)
        st = shape_finish(c, &cur->shape, last_line, err);
    if (st != BEM_OK) groups_free(gs);
    return st;
}

static bem_status load_csv(bem_csv *c, bem_wing_shape *shape, bem_error *err)
{
    groups gs;
    int has_insect = 0;
    bem_status st = load_groups(c, &gs, &has_insect, err);
    if (st == BEM_OK && (has_insect || gs.n > 1 || gs.g[0].side))
        st = bem_error_set(err, BEM_ERR_FORMAT,
                           "%s: a table of several wing shapes (per insect or side); one shape "
                           "for every wing is expected here",
                           bem_csv_name(c));
    if (st == BEM_OK) {
        *shape = gs.g[0].shape;
        memset(&gs.g[0].shape, 0, sizeof gs.g[0].shape);
    }
    groups_free(&gs);
    bem_csv_close(c);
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

/* ---- wing sets: a shape per insect and side (FORMAT.md) ---- */

void bem_wing_set_free(bem_wing_set *ws)
{
    for (size_t k = 0; k < ws->n_shapes; k++) bem_wing_shape_free(&ws->shapes[k]);
    for (size_t k = 0; k < ws->n_names; k++) free(ws->names[k]);
    BEM_FREE(ws->shapes, ws->names, ws->side);
    memset(ws, 0, sizeof *ws);
}

static int same_shape(const bem_wing_shape *a, const bem_wing_shape *b)
{
    return a->n == b->n && memcmp(a->r_hat, b->r_hat, a->n * sizeof *a->r_hat) == 0 &&
           memcmp(a->c_hat, b->c_hat, a->n * sizeof *a->c_hat) == 0 &&
           memcmp(a->xle_hat, b->xle_hat, a->n * sizeof *a->xle_hat) == 0;
}

/* Take *shape into the set (its arrays move; *shape is left zeroed) and
 * return its index, k >= 1; a shape equal to one the set holds is freed and
 * that one's index returned, so the engine discretises each distinct shape
 * once. 0 when out of memory. */
static int set_take_shape(bem_wing_set *ws, bem_wing_shape *shape)
{
    for (size_t k = 1; k < ws->n_shapes; k++)
        if (same_shape(&ws->shapes[k], shape)) {
            bem_wing_shape_free(shape);
            return (int)k;
        }
    if (ws->n_shapes == 0) ws->n_shapes = 1; /* slot 0, the default, stays empty */
    bem_wing_shape *s = realloc(ws->shapes, (ws->n_shapes + 1) * sizeof *s);
    if (!s) return 0;
    ws->shapes = s;
    if (ws->n_shapes == 1) memset(&s[0], 0, sizeof s[0]);
    s[ws->n_shapes] = *shape;
    memset(shape, 0, sizeof *shape);
    return (int)ws->n_shapes++;
}

static bem_status set_add_name(bem_wing_set *ws, const char *name, const int side[2],
                               const char *where, bem_error *err)
{
    char **nm = realloc(ws->names, (ws->n_names + 1) * sizeof *nm);
    if (nm) ws->names = nm;
    int(*sd)[2] = realloc(ws->side, (ws->n_names + 1) * sizeof *sd);
    if (sd) ws->side = sd;
    char *copy = nm && sd ? malloc(strlen(name) + 1) : NULL;
    if (!copy) return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", where);
    strcpy(copy, name);
    ws->names[ws->n_names] = copy;
    ws->side[ws->n_names][0] = side[0];
    ws->side[ws->n_names][1] = side[1];
    ws->n_names++;
    return BEM_OK;
}

/* The insect of group g: its own, or name_all for a table without one. */
static const char *group_insect(const group *g, const char *name_all)
{
    return name_all ? name_all : g->insect;
}

/* How an insect's groups fit together: one group for both wings, or one R
 * and one L, each once and not mixed; every insect new to the set. */
static bem_status check_groups(const bem_wing_set *ws, const char *where, const groups *gs,
                               const char *name_all, bem_error *err)
{
    for (size_t k = 0; k < gs->n; k++) {
        const group *g = &gs->g[k];
        const char *ins = group_insect(g, name_all);
        char q[BEM_QUOTE_MAX];
        bem_quote(ins, strlen(ins), q);
        int partner = 0;
        for (size_t j = 0; j < gs->n; j++) {
            const group *h = &gs->g[j];
            if (j == k || strcmp(group_insect(h, name_all), ins) != 0) continue;
            if (j < k && h->side == g->side)
                return bem_error_set(err, BEM_ERR_FORMAT,
                                     "%s:%ld: insect '%s'%s%s: a second run of rows for this "
                                     "shape, the first on line %ld (give its stations together)",
                                     where, g->line, q, g->side ? " side " : "",
                                     g->side == 'R' ? "R" : g->side == 'L' ? "L" : "", h->line);
            if (j < k && (!h->side || !g->side))
                return bem_error_set(err, BEM_ERR_FORMAT,
                                     "%s:%ld: insect '%s': rows for both wings (empty side) and "
                                     "for one side (line %ld); give one or the other",
                                     where, g->line, q, h->line);
            if (h->side && g->side && h->side != g->side) partner = 1;
        }
        if (g->side && !partner)
            return bem_error_set(err, BEM_ERR_FORMAT,
                                 "%s:%ld: insect '%s': a %s wing (side %c) but no %s wing",
                                 where, g->line, q, g->side == 'R' ? "right" : "left", g->side,
                                 g->side == 'R' ? "left" : "right");
        for (size_t j = 0; j < ws->n_names; j++)
            if (strcmp(ws->names[j], ins) == 0)
                return bem_error_set(err, BEM_ERR_FORMAT,
                                     "%s:%ld: insect '%s': a second wing shape for it", where,
                                     g->line, q);
    }
    return BEM_OK;
}

/* The groups of one table into the set. name_all: the insect of a table
 * without an `insect` column (a --wing-dir file), or NULL: such a table is
 * the default shape. */
static bem_status set_add_groups(bem_wing_set *ws, const char *where, groups *gs,
                                 int has_insect, const char *name_all, bem_error *err)
{
    if (!has_insect && !name_all) {
        if (gs->n > 1 || gs->g[0].side)
            return bem_error_set(err, BEM_ERR_FORMAT,
                                 "%s:%ld: column 'side' needs an 'insect' column: the shape of "
                                 "each side is given per insect",
                                 where, gs->g[0].line);
        return bem_wing_set_default(ws, &gs->g[0].shape, where, err);
    }
    if (has_insect && name_all)
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s: column 'insect' in a --wing-dir file; the file's name is its "
                             "insect",
                             where);
    bem_status st = check_groups(ws, where, gs, name_all, err);
    for (size_t k = 0; k < gs->n && st == BEM_OK; k++) {
        group *g = &gs->g[k];
        if (g->side == 'L') continue; /* taken with its R */
        const char *ins = group_insect(g, name_all);
        int side[2];
        side[0] = side[1] = set_take_shape(ws, &g->shape);
        if (g->side == 'R')
            for (size_t j = 0; j < gs->n; j++)
                if (gs->g[j].side == 'L' && strcmp(group_insect(&gs->g[j], name_all), ins) == 0)
                    side[1] = set_take_shape(ws, &gs->g[j].shape);
        st = side[0] && side[1] ? set_add_name(ws, ins, side, where, err)
                                : bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", where);
    }
    return st;
}

bem_status bem_wing_set_default(bem_wing_set *ws, bem_wing_shape *shape, const char *where,
                                bem_error *err)
{
    if (ws->n_shapes && ws->shapes[0].n)
        return bem_error_set(err, BEM_ERR_FORMAT, "%s: a second default wing shape", where);
    if (ws->n_shapes == 0) {
        if (!(ws->shapes = calloc(1, sizeof *ws->shapes)))
            return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", where);
        ws->n_shapes = 1;
    }
    ws->shapes[0] = *shape;
    memset(shape, 0, sizeof *shape);
    return BEM_OK;
}

/* One table (c, closed here) into the set. */
static bem_status set_load_csv(bem_wing_set *ws, bem_csv *c, const char *name_all, bem_error *err)
{
    groups gs;
    int has_insect = 0;
    bem_status st = load_groups(c, &gs, &has_insect, err);
    if (st == BEM_OK) {
        st = set_add_groups(ws, bem_csv_name(c), &gs, has_insect, name_all, err);
        groups_free(&gs);
    }
    bem_csv_close(c);
    return st;
}

bem_status bem_wing_set_load(bem_wing_set *ws, const char *path, bem_error *err)
{
    bem_csv *c = bem_csv_open(path, err);
    return c ? set_load_csv(ws, c, NULL, err) : err ? err->code : BEM_ERR_IO;
}

bem_status bem_wing_set_load_mem(bem_wing_set *ws, const char *name, const char *text,
                                 size_t len, bem_error *err)
{
    bem_csv *c = bem_csv_open_mem(name, text, len, err);
    return c ? set_load_csv(ws, c, NULL, err) : err ? err->code : BEM_ERR_IO;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

bem_status bem_wing_set_load_dir(bem_wing_set *ws, const char *dir, bem_error *err)
{
    DIR *d = opendir(dir);
    if (!d) return bem_error_set(err, BEM_ERR_IO, "%s: %s", dir, strerror(errno));
    char **files = NULL;
    size_t n = 0, cap = 0;
    bem_status st = BEM_OK;
    for (struct dirent *de; st == BEM_OK && (de = readdir(d));) {
        const size_t len = strlen(de->d_name);
        if (len <= 4 || strcmp(de->d_name + len - 4, ".csv") != 0 || de->d_name[0] == '.')
            continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 16;
            char **f = realloc(files, cap * sizeof *f);
            if (!f) st = bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", dir);
            else files = f;
        }
        if (st == BEM_OK && !(files[n] = malloc(len + 1)))
            st = bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", dir);
        if (st == BEM_OK) strcpy(files[n++], de->d_name);
    }
    closedir(d);
    if (st == BEM_OK && n == 0)
        st = bem_error_set(err, BEM_ERR_FORMAT, "%s: no INSECT.csv wing tables in it", dir);
    if (st == BEM_OK) qsort(files, n, sizeof *files, cmp_str); /* the same order on any system */
    for (size_t k = 0; k < n && st == BEM_OK; k++) {
        const size_t len = strlen(dir) + strlen(files[k]) + 2;
        char *path = malloc(len);
        if (!path) {
            st = bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", dir);
            break;
        }
        snprintf(path, len, "%s/%s", dir, files[k]);
        files[k][strlen(files[k]) - 4] = '\0'; /* the insect */
        bem_csv *c = bem_csv_open(path, err);
        st = c ? set_load_csv(ws, c, files[k], err) : err ? err->code : BEM_ERR_IO;
        free(path);
    }
    for (size_t k = 0; k < n; k++) free(files[k]);
    free(files);
    return st;
}

bem_engine *bem_wing_set_engine(const bem_options *o, const bem_wing_set *ws, bem_error *err)
{
    if (ws->n_shapes == 0) {
        bem_error_set(err, BEM_ERR_RANGE, "wing shapes: none given");
        return NULL;
    }
    const bem_wing_shape **p = malloc(ws->n_shapes * sizeof *p);
    if (!p) {
        bem_error_set(err, BEM_ERR_NOMEM, "out of memory for %zu wing shapes", ws->n_shapes);
        return NULL;
    }
    for (size_t k = 0; k < ws->n_shapes; k++) p[k] = ws->shapes[k].n ? &ws->shapes[k] : NULL;
    bem_engine *e = bem_engine_new_shapes(o, ws->n_shapes, p, err);
    free(p);
    if (e && bem_engine_name_shapes(e, ws->n_names, (const char *const *)ws->names,
                                    (const int(*)[2])ws->side, err) != BEM_OK) {
        bem_engine_free(e);
        return NULL;
    }
    return e;
}
