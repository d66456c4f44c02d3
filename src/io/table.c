/* The wingbeat and sums tables read row by row, checked against FORMAT.md
 * (table.h); the column names are those of table_schema.h. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/array.h"
#include "bemfit/core/constants.h"
#include "bemfit/core/error.h"
#include "bemfit/core/numbers.h"
#include "bemfit/engine/blade.h"
#include "bemfit/io/csv.h"
#include "bemfit/io/table.h"
#include "bemfit/kin/harmonic.h"
#include "bemfit/kin/wingbeat.h"
#include "bemfit/core/quote.h"
#include "table_schema.h"

/* What a column of the header means. */
typedef enum {
    COL_EXTRA,
    COL_INSECT, COL_SEQUENCE, COL_WINGBEAT,
    COL_PERIOD, COL_MASS, COL_RHO, COL_LENGTH,
    COL_HINGE,      /* index = axis */
    COL_FORCE,      /* index = axis */
    COL_COM,        /* index = axis */
    COL_COEF,       /* var, index = offset in that variable's coefficients */
    COL_SUMS,       /* index = sums column */
    COL_SOURCE,     /* Fmeas_source of a sums table */
    COL_MADE        /* made_with of a sums table */
} col_kind;

typedef struct {
    col_kind kind;
    int var;
    int index;
    char *name;
} column;

struct bem_input {
    bem_csv *csv;
    bem_input_kind kind;
    bem_log_fn warn;
    void *warn_ctx;
    size_t ncol;
    column *cols;
    int order[BEM_NVAR];
    int offset[BEM_NVAR];   /* of each variable in coef */
    double *coef;           /* current row's coefficients */
    size_t ncoef;
    size_t *extra;          /* column indices of the extra columns */
    size_t nextra;
    const char **extra_val; /* current row */
    int has_hinge, has_force, has_com;
    int has_iv; /* sums table with the instrument columns */
    int stationary[6], n_stationary; /* body variables without columns, held at zero */
    int warned_period, warned_length, warned_radians, warned_range;
    char source_text[8];
    const bem_engine *wings; /* selects each row's wing shapes; NULL: the default */
};

/* ---- sums table layout (shared/golden/sums.csv) ---- */

enum { SUMS_LR_PA, SUMS_LR_D0, SUMS_LR_AM, SUMS_FMEAS, SUMS_PA, SUMS_D0, SUMS_AM, SUMS_SOURCE,
       SUMS_ATT, SUMS_IV_PA, SUMS_IV_D0 };

static const struct {
    const char *name;
    int what, side, axis;
} sums_cols[] = {
    {"SPa_X", SUMS_LR_PA, -1, 0},  {"SPa_Y", SUMS_LR_PA, -1, 1},  {"SPa_Z", SUMS_LR_PA, -1, 2},
    {"SD0_X", SUMS_LR_D0, -1, 0},  {"SD0_Y", SUMS_LR_D0, -1, 1},  {"SD0_Z", SUMS_LR_D0, -1, 2},
    {"SA_X", SUMS_LR_AM, -1, 0},   {"SA_Y", SUMS_LR_AM, -1, 1},   {"SA_Z", SUMS_LR_AM, -1, 2},
    {"Fmeas_X", SUMS_FMEAS, -1, 0}, {"Fmeas_Y", SUMS_FMEAS, -1, 1}, {"Fmeas_Z", SUMS_FMEAS, -1, 2},
    {"SPa_R_X", SUMS_PA, 0, 0},    {"SPa_R_Y", SUMS_PA, 0, 1},    {"SPa_R_Z", SUMS_PA, 0, 2},
    {"SPa_L_X", SUMS_PA, 1, 0},    {"SPa_L_Y", SUMS_PA, 1, 1},    {"SPa_L_Z", SUMS_PA, 1, 2},
    {"SD0_R_X", SUMS_D0, 0, 0},    {"SD0_R_Y", SUMS_D0, 0, 1},    {"SD0_R_Z", SUMS_D0, 0, 2},
    {"SD0_L_X", SUMS_D0, 1, 0},    {"SD0_L_Y", SUMS_D0, 1, 1},    {"SD0_L_Z", SUMS_D0, 1, 2},
    {"SA_R_X", SUMS_AM, 0, 0},     {"SA_R_Y", SUMS_AM, 0, 1},     {"SA_R_Z", SUMS_AM, 0, 2},
    {"SA_L_X", SUMS_AM, 1, 0},     {"SA_L_Y", SUMS_AM, 1, 1},     {"SA_L_Z", SUMS_AM, 1, 2},
    {"Fmeas_source", SUMS_SOURCE, -1, 0},
    {"yaw_mean_deg", SUMS_ATT, -1, 0}, {"pitch_mean_deg", SUMS_ATT, -1, 1},
    {"roll_mean_deg", SUMS_ATT, -1, 2},
    /* The instruments (docs/statistics.md §0): optional, all or none. */
    {"IPa_R_X", SUMS_IV_PA, 0, 0},  {"IPa_R_Y", SUMS_IV_PA, 0, 1},  {"IPa_R_Z", SUMS_IV_PA, 0, 2},
    {"IPa_L_X", SUMS_IV_PA, 1, 0},  {"IPa_L_Y", SUMS_IV_PA, 1, 1},  {"IPa_L_Z", SUMS_IV_PA, 1, 2},
    {"ID0_R_X", SUMS_IV_D0, 0, 0},  {"ID0_R_Y", SUMS_IV_D0, 0, 1},  {"ID0_R_Z", SUMS_IV_D0, 0, 2},
    {"ID0_L_X", SUMS_IV_D0, 1, 0},  {"ID0_L_Y", SUMS_IV_D0, 1, 1},  {"ID0_L_Z", SUMS_IV_D0, 1, 2},
};
#define N_SUMS_COLS (sizeof sums_cols / sizeof sums_cols[0])

size_t bem_sums_ncolumns(void) { return N_SUMS_COLS; }
const char *bem_sums_column(size_t i) { return sums_cols[i].name; }
const char *bem_sums_source(const bem_sums *s) { return s->fmeas_from_file ? "file" : "acc"; }

double bem_sums_value(const bem_sums *s, const bem_sums *iv, size_t i)
{
    int sd = sums_cols[i].side, ax = sums_cols[i].axis;
    switch (sums_cols[i].what) {
    case SUMS_LR_PA: return s->pa[0][ax] + s->pa[1][ax];
    case SUMS_LR_D0: return s->d0[0][ax] + s->d0[1][ax];
    case SUMS_LR_AM: return s->am[0][ax] + s->am[1][ax];
    case SUMS_FMEAS: return s->fmeas[ax];
    case SUMS_PA: return s->pa[sd][ax];
    case SUMS_D0: return s->d0[sd][ax];
    case SUMS_AM: return s->am[sd][ax];
    case SUMS_ATT: return s->att_mean[ax];
    case SUMS_IV_PA: return iv->pa[sd][ax];
    case SUMS_IV_D0: return iv->d0[sd][ax];
    default: return (double)NAN;
    }
}

/* ---- header ---- */

static int sums_index(const char *s)
{
    for (size_t j = 0; j < N_SUMS_COLS; j++)
        if (strcmp(sums_cols[j].name, s) == 0) return (int)j;
    return -1;
}

#define COEF_INVALID (-1000)
#define COEF_ORDER_TOO_HIGH (-2000)

/* Parse the coefficient name of "<var>_<coef>" (FORMAT.md): c0 -> 0, ak -> 2k-1,
 * bk -> 2k, pj -> 2K+j (resolved once the order K is known; here -(j)),
 * returning COEF_INVALID when it is not a valid coefficient and
 * COEF_ORDER_TOO_HIGH when k > BEM_MAX_ORDER. *k receives the harmonic. */
static int coef_code(const char *s, int *k)
{
    *k = 0;
    if (strcmp(s, "c0") == 0) return 0;
    if ((s[0] == 'a' || s[0] == 'b') && s[1] >= '1' && s[1] <= '9') {
        long v = 0;
        for (const char *p = s + 1; *p; p++) {
            if (*p < '0' || *p > '9') return COEF_INVALID;
            if (v <= BEM_MAX_ORDER) v = 10 * v + (*p - '0');
        }
        if (v > BEM_MAX_ORDER) return COEF_ORDER_TOO_HIGH;
        *k = (int)v;
        return s[0] == 'a' ? 1 : 2;
    }
    if (s[0] == 'p' && s[1] >= '1' && s[1] <= '3' && s[2] == '\0') return -(s[1] - '0');
    return COEF_INVALID;
}

static bem_status header_error(bem_input *in, size_t i, bem_error *err, const char *what)
{
    char name[BEM_QUOTE_MAX];
    bem_quote(in->cols[i].name, strlen(in->cols[i].name), name);
    return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld:%ld: column '%s': %s",
                         bem_csv_name(in->csv), bem_csv_line(in->csv),
                         bem_csv_column(in->csv, i), name, what);
}

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void warnf(bem_input *in, const char *fmt, ...)
{
    if (!in->warn) return;
    char msg[BEM_ERROR_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    in->warn(in->warn_ctx, msg);
}

/* Column i is "<prefix>_<valid coefficient>" with an unknown prefix of n
 * bytes. FORMAT.md carries unknown columns through, but one that differs from
 * a variable by a typo or a missing side letter (phiRR_a1, phir_a1,
 * omega0_c0) is almost certainly a lost coefficient: name the close ones. */
static void warn_close_variable(bem_input *in, size_t i, size_t n)
{
    const char *s = in->cols[i].name;
    size_t dist[BEM_NVAR], best = SIZE_MAX;
    for (int v = 0; v < BEM_NVAR; v++) {
        const char *known = bem_var_name((bem_var)v);
        const size_t limit = strlen(known) <= 2 ? 1 : 2;
        /* Ignoring case: phir is phiR typed in lower case. */
        dist[v] = bem_edit_distance(s, n, known, 1);
        if (dist[v] > limit) dist[v] = SIZE_MAX;
        if (dist[v] < best) best = dist[v];
    }
    if (best == SIZE_MAX) return;
    int count = 0, seen = 0;
    for (int v = 0; v < BEM_NVAR; v++) count += dist[v] == best;
    char list[256];
    size_t len = 0;
    for (int v = 0; v < BEM_NVAR && len < sizeof list; v++) {
        if (dist[v] != best) continue;
        seen++;
        const char *sep = seen == 1 ? "" : seen == count ? " or " : ", ";
        int w = snprintf(list + len, sizeof list - len, "%s'%s'", sep, bem_var_name((bem_var)v));
        if (w > 0) len += (size_t)w;
    }
    char name[BEM_QUOTE_MAX], prefix[BEM_QUOTE_MAX];
    warnf(in, "%s:%ld:%ld: column '%s': '%s' is not a harmonic variable; did you mean %s? "
              "(the column is carried through unused)",
          bem_csv_name(in->csv), bem_csv_line(in->csv), bem_csv_column(in->csv, i),
          bem_quote(s, strlen(s), name), bem_quote(s, n, prefix), list);
}

/* The header's names, checked for emptiness and repeats, and the table's kind. */
static bem_status read_names(bem_input *in, bem_error *err)
{
    int got;
    bem_status st = bem_csv_next(in->csv, &got, err);
    if (st != BEM_OK) return st;
    const char *name = bem_csv_name(in->csv);
    if (!got)
        return bem_error_set(err, BEM_ERR_FORMAT, "%s: empty file, expected a header row",
                             name);
    in->ncol = bem_csv_nfields(in->csv);
    in->cols = calloc(in->ncol, sizeof *in->cols);
    in->extra = malloc(in->ncol * sizeof *in->extra);
    in->extra_val = malloc(in->ncol * sizeof *in->extra_val);
    if (!in->cols || !in->extra || !in->extra_val)
        return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", name);
    int n_coef_cols = 0, has_sums = 0;
    for (size_t i = 0; i < in->ncol; i++) {
        in->cols[i].name = strdup(bem_csv_field(in->csv, i, NULL));
        if (!in->cols[i].name) return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", name);
    }
    const size_t repeat = bem_csv_first_repeat(in->csv);
    if (repeat == SIZE_MAX) return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", name);
    for (size_t i = 0; i < in->ncol; i++) {
        const char *s = in->cols[i].name;
        if (*s == '\0') return header_error(in, i, err, "empty column name in the header");
        if (i == repeat) return header_error(in, i, err, "duplicated column name");
        if (strcmp(s, "SPa_R_X") == 0) has_sums = 1;
        const char *us = strchr(s, '_');
        /* yaw_mean_deg and friends of a sums table start like a variable. */
        if (us && sums_index(s) < 0 && bem_var_lookup(s, (size_t)(us - s)) >= 0) n_coef_cols++;
    }
    in->kind = has_sums && n_coef_cols == 0 ? BEM_INPUT_SUMS : BEM_INPUT_WINGBEATS;
    return BEM_OK;
}

/* Column kind of the schema's named column k (table_schema.h). */
static void named_kind(column *col, int k)
{
    if (k <= BEM_TCOL_WINGBEAT) {
        col->kind = (col_kind)(COL_INSECT + k);
    } else if (k < BEM_TCOL_HINGE) {
        col->kind = (col_kind)(COL_PERIOD + k - BEM_TCOL_PERIOD);
    } else if (k < BEM_TCOL_FORCE) {
        col->kind = COL_HINGE;
        col->index = k - BEM_TCOL_HINGE;
    } else if (k < BEM_TCOL_COM) {
        col->kind = COL_FORCE;
        col->index = k - BEM_TCOL_FORCE;
    } else {
        col->kind = COL_COM;
        col->index = k - BEM_TCOL_COM;
    }
}

/* Column i, "<var>_<coef>" or an extra column. */
static bem_status classify_coef(bem_input *in, size_t i, bem_error *err)
{
    column *col = &in->cols[i];
    const char *s = col->name;
    const char *us = strchr(s, '_');
    int v = us ? bem_var_lookup(s, (size_t)(us - s)) : -1, k;
    if (v < 0) {
        if (us && coef_code(us + 1, &k) != COEF_INVALID) warn_close_variable(in, i, (size_t)(us - s));
        return BEM_OK;
    }
    int code = coef_code(us + 1, &k);
    if (code == COEF_INVALID)
        return header_error(in, i, err,
                            "not a coefficient of a harmonic variable (expected "
                            "_c0, _aK, _bK with K >= 1, or _p1.._p3)");
    if (code == COEF_ORDER_TOO_HIGH) {
        char what[64];
        snprintf(what, sizeof what, "harmonic order above the limit of %d", BEM_MAX_ORDER);
        return header_error(in, i, err, what);
    }
    col->kind = COL_COEF;
    col->var = v;
    col->index = code == 0 ? 0 : code > 0 ? 2 * k - (code == 1) : code;
    if (k > in->order[v]) in->order[v] = k;
    if (code == 0 && in->order[v] < 0) in->order[v] = 0;
    return BEM_OK;
}

static bem_status classify_columns(bem_input *in, bem_error *err)
{
    for (int v = 0; v < BEM_NVAR; v++) in->order[v] = -1;
    for (size_t i = 0; i < in->ncol; i++) {
        column *col = &in->cols[i];
        const int k = bem_tcol_lookup(col->name);
        col->kind = COL_EXTRA;
        if (k >= 0 && k <= BEM_TCOL_WINGBEAT) {
            named_kind(col, k);
        } else if (in->kind == BEM_INPUT_SUMS) {
            if (strcmp(col->name, BEM_SUMS_MADE_WITH) == 0) col->kind = COL_MADE;
            for (size_t j = 0; j < N_SUMS_COLS; j++)
                if (strcmp(sums_cols[j].name, col->name) == 0) {
                    col->kind = sums_cols[j].what == SUMS_SOURCE ? COL_SOURCE : COL_SUMS;
                    col->index = (int)j;
                }
        } else if (k >= 0) {
            named_kind(col, k);
        } else {
            bem_status st = classify_coef(in, i, err);
            if (st != BEM_OK) return st;
        }
        if (col->kind == COL_EXTRA) in->extra[in->nextra++] = i;
    }
    return BEM_OK;
}

/* A missing id column, with the likely reason when the header is one field
 * holding another separator: a semicolon or tab file (often with decimal
 * commas, from a spreadsheet in a European locale) reads as one column. */
static bem_status missing_id(const bem_input *in, const char *col, bem_error *err)
{
    const char *name = bem_csv_name(in->csv);
    const long line = bem_csv_line(in->csv);
    static const struct { char c; const char *what; } sep[] = {{';', "semicolons"},
                                                              {'\t', "tabs"}, {'|', "bars"}};
    for (size_t k = 0; in->ncol == 1 && k < sizeof sep / sizeof sep[0]; k++) {
        size_t n = 0;
        for (const char *p = in->cols[0].name; *p; p++) n += *p == sep[k].c;
        if (n)
            return bem_error_set(err, BEM_ERR_FORMAT,
                                 "%s:%ld: missing required column '%s': the header is one "
                                 "field with %zu %s; fields must be separated by commas, "
                                 "with decimal points (FORMAT.md)",
                                 name, line, col, n, sep[k].what);
    }
    return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld: missing required column '%s'", name, line,
                         col);
}

/* Required columns and groups. */
static bem_status check_required(bem_input *in, bem_error *err)
{
    const char *name = bem_csv_name(in->csv);
    int seen_id[3] = {0}, seen_param[4] = {0}, n_hinge = 0, n_force = 0, n_com = 0;
    int seen_c0[BEM_NVAR] = {0}, seen_var[BEM_NVAR] = {0};
    int seen_sums[N_SUMS_COLS] = {0};
    for (size_t i = 0; i < in->ncol; i++) {
        const column *col = &in->cols[i];
        if (col->kind >= COL_INSECT && col->kind <= COL_WINGBEAT) seen_id[col->kind - COL_INSECT] = 1;
        if (col->kind >= COL_PERIOD && col->kind <= COL_LENGTH) seen_param[col->kind - COL_PERIOD] = 1;
        if (col->kind == COL_HINGE) n_hinge++;
        if (col->kind == COL_FORCE) n_force++;
        if (col->kind == COL_COM) n_com++;
        if (col->kind == COL_COEF) seen_var[col->var] = 1;
        if (col->kind == COL_COEF && col->index == 0) seen_c0[col->var] = 1;
        if (col->kind == COL_SUMS || col->kind == COL_SOURCE) seen_sums[col->index] = 1;
    }
    for (int k = 0; k < 3; k++)
        if (!seen_id[k])
            return missing_id(in, bem_tcol_name[BEM_TCOL_INSECT + k], err);
    if (in->kind == BEM_INPUT_SUMS) {
        int n_iv = 0, first_missing = -1;
        for (size_t j = 0; j < N_SUMS_COLS; j++) {
            int w = sums_cols[j].what;
            if (w == SUMS_IV_PA || w == SUMS_IV_D0) {
                n_iv += seen_sums[j];
                if (!seen_sums[j] && first_missing < 0) first_missing = (int)j;
                continue;
            }
            if (!seen_sums[j] && w != SUMS_LR_PA && w != SUMS_LR_D0 && w != SUMS_LR_AM &&
                w != SUMS_SOURCE)
                return bem_error_set(err, BEM_ERR_FORMAT,
                                     "%s:%ld: sums table: missing required column '%s'", name,
                                     bem_csv_line(in->csv), sums_cols[j].name);
        }
        if (n_iv && first_missing >= 0)
            return bem_error_set(err, BEM_ERR_FORMAT,
                                 "%s:%ld: sums table: instrument column '%s' missing (give all "
                                 "12 or none)", name, bem_csv_line(in->csv),
                                 sums_cols[first_missing].name);
        in->has_iv = n_iv > 0;
        return BEM_OK;
    }
    for (int k = 0; k < 4; k++)
        if (!seen_param[k])
            return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld: missing required column '%s'",
                                 name, bem_csv_line(in->csv), bem_tcol_name[BEM_TCOL_PERIOD + k]);
    /* A body variable without any column is held at zero: a stationary
     * body, as a robotic wing has (FORMAT.md). */
    for (int v = 0; v < BEM_NVAR; v++)
        if (!seen_c0[v] && (seen_var[v] || v > BEM_VAR_ROLL))
            return bem_error_set(err, BEM_ERR_FORMAT,
                                 "%s:%ld: missing required column '%s_c0' (every harmonic "
                                 "variable needs c0)",
                                 name, bem_csv_line(in->csv), bem_var_name((bem_var)v));
    if (n_hinge != 0 && n_hinge != 3)
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s:%ld: hinge columns come as a group: expected all of "
                             "hinge_x_mm, hinge_y_mm, hinge_z_mm or none, found %d",
                             name, bem_csv_line(in->csv), n_hinge);
    if (n_force != 0 && n_force != 3)
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s:%ld: force columns come as a group: expected all of Fx_mN, "
                             "Fy_mN, Fz_mN or none, found %d",
                             name, bem_csv_line(in->csv), n_force);
    if (n_com != 0 && n_com != 3)
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s:%ld: centre-of-mass columns come as a group: expected all of "
                             "com_x_mm, com_y_mm, com_z_mm or none, found %d",
                             name, bem_csv_line(in->csv), n_com);
    for (int v = BEM_VAR_X; v <= BEM_VAR_ROLL; v++)
        if (!seen_var[v]) in->stationary[in->n_stationary++] = v;
    in->has_hinge = n_hinge == 3;
    in->has_force = n_force == 3;
    in->has_com = n_com == 3;
    return BEM_OK;
}

static bem_status read_header(bem_input *in, bem_error *err)
{
    bem_status st = read_names(in, err);
    if (st == BEM_OK) st = classify_columns(in, err);
    if (st == BEM_OK) st = check_required(in, err);
    if (st != BEM_OK || in->kind == BEM_INPUT_SUMS) return st;
    const char *name = bem_csv_name(in->csv);
    if (!in->has_hinge)
        warnf(in, "%s: no hinge_x_mm, hinge_y_mm, hinge_z_mm columns: the wing hinge is taken "
                  "at the body centroid (0, 0, 0)",
              name);

    if (in->n_stationary) {
        char list[64] = "";
        for (int j = 0; j < in->n_stationary; j++) {
            const size_t len = strlen(list);
            snprintf(list + len, sizeof list - len, "%s%s", j ? ", " : "",
                     bem_var_name((bem_var)in->stationary[j]));
            in->order[in->stationary[j]] = 0;
        }
        warnf(in, "%s: no columns for %s: held at zero (a body at rest, as a robotic wing has)",
              name, list);
    }
    /* Coefficient layout; polynomial codes -j become 2K + j. */
    size_t off = 0;
    for (int v = 0; v < BEM_NVAR; v++) {
        in->offset[v] = (int)off;
        off += (size_t)bem_series_ncoef(in->order[v]);
    }
    for (size_t i = 0; i < in->ncol; i++)
        if (in->cols[i].kind == COL_COEF && in->cols[i].index < 0)
            in->cols[i].index = 2 * in->order[in->cols[i].var] - in->cols[i].index;
    in->ncoef = off;
    in->coef = calloc(off, sizeof *in->coef);
    if (!in->coef) return bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", name);
    return BEM_OK;
}

static bem_input *input_from(bem_csv *csv, bem_log_fn warn, void *warn_ctx, bem_error *err)
{
    if (!csv) return NULL;
    bem_input *in = calloc(1, sizeof *in);
    if (!in) {
        bem_csv_close(csv);
        bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
        return NULL;
    }
    in->warn = warn;
    in->warn_ctx = warn_ctx;
    in->csv = csv;
    if (read_header(in, err) != BEM_OK) {
        bem_input_close(in);
        return NULL;
    }
    return in;
}

bem_input *bem_input_open(const char *path, bem_log_fn warn, void *warn_ctx, bem_error *err)
{
    return input_from(bem_csv_open(path, err), warn, warn_ctx, err);
}

bem_input *bem_input_open_mem(const char *name, const char *text, size_t len, bem_log_fn warn,
                              void *warn_ctx, bem_error *err)
{
    return input_from(bem_csv_open_mem(name, text, len, err), warn, warn_ctx, err);
}

void bem_input_close(bem_input *in)
{
    if (!in) return;
    bem_csv_close(in->csv);
    for (size_t i = 0; in->cols && i < in->ncol; i++) free(in->cols[i].name);
    BEM_FREE(in->cols, in->extra, in->extra_val, in->coef, in);
}

bem_input_kind bem_input_kind_of(const bem_input *in) { return in->kind; }
int bem_input_has_iv(const bem_input *in) { return in->has_iv; }
const char *bem_input_name(const bem_input *in) { return bem_csv_name(in->csv); }
long bem_input_line(const bem_input *in) { return bem_csv_line(in->csv); }
size_t bem_input_extra_count(const bem_input *in) { return in->nextra; }
const char *bem_input_extra_name(const bem_input *in, size_t i) { return in->cols[in->extra[i]].name; }
const char *bem_input_extra_value(const bem_input *in, size_t i) { return in->extra_val[i]; }
int bem_input_order(const bem_input *in, bem_var v) { return in->order[v]; }

/* ---- rows ---- */

static bem_status field_error(bem_input *in, size_t i, bem_error *err, const char *expected)
{
    size_t len;
    const char *s = bem_csv_field(in->csv, i, &len);
    if (len == 0)
        return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld:%ld: column '%s': expected %s, got an "
                                                  "empty field",
                             bem_csv_name(in->csv), bem_csv_line(in->csv),
                             bem_csv_column(in->csv, i), in->cols[i].name, expected);
    char text[BEM_QUOTE_MAX];
    bem_quote(s, len, text);
    return bem_error_set(err, BEM_ERR_FORMAT, "%s:%ld:%ld: column '%s': expected %s, got \"%s\"",
                         bem_csv_name(in->csv), bem_csv_line(in->csv), bem_csv_column(in->csv, i),
                         in->cols[i].name, expected, text);
}

static bem_status number_at(bem_input *in, size_t i, double *v, bem_error *err)
{
    size_t len;
    const char *s = bem_csv_field(in->csv, i, &len);
    bem_status st = bem_parse_double(s, len, v);
    if (st == BEM_ERR_RANGE) return field_error(in, i, err, "a finite number (this one overflows)");
    if (st != BEM_OK) return field_error(in, i, err, "a number");
    return BEM_OK;
}

static bem_status positive_at(bem_input *in, size_t i, double *v, bem_error *err)
{
    bem_status st = number_at(in, i, v, err);
    if (st == BEM_OK && !(*v > 0.0)) return field_error(in, i, err, "a number > 0");
    return st;
}

static bem_status parse_sums_row(bem_input *in, bem_row *row, bem_error *err)
{
    bem_sums *s = &row->sums;
    memset(s, 0, sizeof *s);
    memset(&row->iv, 0, sizeof row->iv);
    for (size_t i = 0; i < in->ncol; i++) {
        const column *col = &in->cols[i];
        if (col->kind == COL_MADE) {
            bem_status st = bem_csv_provenance(in->csv, bem_csv_field(in->csv, i, NULL), err);
            if (st != BEM_OK) return st;
            continue;
        }
        if (col->kind == COL_SOURCE) {
            size_t len;
            const char *t = bem_csv_field(in->csv, i, &len);
            if (strcmp(t, "file") == 0) s->fmeas_from_file = 1;
            else if (strcmp(t, "acc") != 0) return field_error(in, i, err, "\"acc\" or \"file\"");
            continue;
        }
        if (col->kind != COL_SUMS) continue;
        int j = col->index, sd = sums_cols[j].side, ax = sums_cols[j].axis;
        double v;
        bem_status st = number_at(in, i, &v, err);
        if (st != BEM_OK) return st;
        switch (sums_cols[j].what) {
        case SUMS_FMEAS: s->fmeas[ax] = v; break;
        case SUMS_PA: s->pa[sd][ax] = v; break;
        case SUMS_D0: s->d0[sd][ax] = v; break;
        case SUMS_AM: s->am[sd][ax] = v; break;
        case SUMS_ATT: s->att_mean[ax] = v; break;
        case SUMS_IV_PA: row->iv.pa[sd][ax] = v; break;
        case SUMS_IV_D0: row->iv.d0[sd][ax] = v; break;
        default: break; /* LR totals follow from the wings */
        }
    }
    return BEM_OK;
}

static void plausibility(bem_input *in, const bem_row *row)
{
    const char *name = bem_csv_name(in->csv);
    const bem_wingbeat *wb = &row->wb;
    if (!in->warned_period && wb->period < 0.5e-3) {
        in->warned_period = 1;
        warnf(in, "%s:%ld: period_ms = %g looks like seconds, not milliseconds (multiply by 1000?)",
              name, row->line, wb->period * 1e3);
    }
    if (!in->warned_length && wb->length < 0.2e-3) {
        in->warned_length = 1;
        warnf(in, "%s:%ld: wing_length_mm = %g looks like metres, not millimetres (multiply by "
                  "1000?)",
              name, row->line, wb->length * 1e3);
    }
    /* Documented ranges (FORMAT.md): any insect, in air or a robotic wing in
     * oil, lies inside them; a value outside is a unit or a typing error that
     * would otherwise fit silently to nonsense. One warning per input. */
    const struct { const char *col; double v, lo, hi; const char *unit; } range[] = {
        {"mass_mg", wb->mass * 1e6, 0.01, 1e5, "mg"},
        {"rho_kgm3", wb->rho, 0.01, 2000.0, "kg/m^3"},
        /* Too small: the unit warnings above say it better. */
        {"wing_length_mm", wb->length * 1e3, 0.0, 1000.0, "mm"},
        {"period_ms", wb->period * 1e3, 0.0, 1e4, "ms"},
        {"|Fx_mN, Fy_mN, Fz_mN|", wb->has_force ? 1e3 * fmax(fabs(wb->force[0]),
                                     fmax(fabs(wb->force[1]), fabs(wb->force[2]))) : 0.0,
         0.0, 1e5, "mN"},
    };
    for (size_t k = 0; !in->warned_range && k < sizeof range / sizeof range[0]; k++)
        if (!(range[k].v >= range[k].lo && range[k].v <= range[k].hi)) {
            in->warned_range = 1;
            warnf(in, "%s:%ld: %s = %g is outside the plausible range %g to %g %s (FORMAT.md)",
                  name, row->line, range[k].col, range[k].v, range[k].lo, range[k].hi,
                  range[k].unit);
        }
    if (!in->warned_radians) {
        const bem_series *phi = &wb->q[BEM_VAR_PHI_R];
        double amp = 0.0;
        for (int k = 1; k <= phi->order; k++) amp += hypot(phi->coef[2 * k - 1], phi->coef[2 * k]);
        /* A still wing (amplitude 0) is odd, but not a sign of radians. */
        if (phi->order >= 1 && amp > 0.0 && amp < 3.5) {
            in->warned_radians = 1;
            warnf(in, "%s:%ld: the stroke amplitude of phiR is %.3g deg, which looks like "
                      "radians; angles must be in degrees (multiply by %.6g?)",
                  name, row->line, amp, 1.0 / BEM_DEG);
        }
    }
}

static bem_status parse_wingbeat_row(bem_input *in, bem_row *row, bem_error *err)
{
    bem_wingbeat *wb = &row->wb;
    memset(wb, 0, sizeof *wb);
    memset(in->coef, 0, in->ncoef * sizeof *in->coef);
    double force[3] = {0};
    int n_force = 0;
    for (size_t i = 0; i < in->ncol; i++) {
        const column *col = &in->cols[i];
        size_t len;
        double v;
        bem_status st = BEM_OK;
        bem_csv_field(in->csv, i, &len);
        switch (col->kind) {
        case COL_PERIOD: st = positive_at(in, i, &v, err); wb->period = v * 1e-3; break;
        case COL_MASS: st = positive_at(in, i, &v, err); wb->mass = v * 1e-6; break;
        case COL_RHO: st = positive_at(in, i, &v, err); wb->rho = v; break;
        case COL_LENGTH: st = positive_at(in, i, &v, err); wb->length = v * 1e-3; break;
        case COL_HINGE: st = number_at(in, i, &v, err); wb->hinge[col->index] = v * 1e-3; break;
        case COL_COM: st = number_at(in, i, &v, err); wb->com[col->index] = v * 1e-3; break;
        case COL_FORCE:
            if (len == 0) break;
            st = number_at(in, i, &v, err);
            force[col->index] = v * 1e-3;
            n_force++;
            break;
        case COL_COEF:
            if (len == 0 && col->index != 0) break; /* a missing aK, bK, pJ is zero */
            st = number_at(in, i, &v, err);
            in->coef[in->offset[col->var] + col->index] = v;
            break;
        default: break;
        }
        if (st != BEM_OK) return st;
    }
    if (n_force != 0 && n_force != 3) {
        size_t i = 0;
        while (in->cols[i].kind != COL_FORCE || bem_csv_field(in->csv, i, NULL)[0] != '\0') i++;
        return field_error(in, i, err,
                           "a number: Fx_mN, Fy_mN, Fz_mN must be all given or all empty");
    }
    if (n_force == 3) {
        wb->has_force = 1;
        memcpy(wb->force, force, sizeof force);
    }
    wb->has_com = in->has_com;
    for (int v = 0; v < BEM_NVAR; v++) {
        wb->q[v].order = in->order[v];
        wb->q[v].coef = in->coef + in->offset[v];
    }
    plausibility(in, row);
    return BEM_OK;
}

bem_status bem_input_next(bem_input *in, bem_row *row, int *got, bem_error *err)
{
    /* A repeated header (cat a.csv b.csv) is skipped by the reader (csv.h). */
    bem_status st = bem_csv_next(in->csv, got, err);
    if (st != BEM_OK || !*got) return st;
    bem_csv *c = in->csv;
    size_t nf = bem_csv_nfields(c);
    if (nf != in->ncol)
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s:%ld: expected %zu fields as in the header, got %zu",
                             bem_csv_name(c), bem_csv_line(c), in->ncol, nf);
    row->line = bem_csv_line(c);
    row->insect = row->sequence = NULL;
    size_t ne = 0;
    for (size_t i = 0; i < in->ncol; i++) {
        const column *col = &in->cols[i];
        size_t len;
        const char *s = bem_csv_field(c, i, &len);
        if (col->kind == COL_EXTRA) in->extra_val[ne++] = s;
        if (col->kind == COL_INSECT || col->kind == COL_SEQUENCE) {
            if (len == 0) return field_error(in, i, err, "an id");
            if (col->kind == COL_INSECT) row->insect = s;
            else row->sequence = s;
        }
        if (col->kind == COL_WINGBEAT && bem_parse_long(s, len, &row->wingbeat) != BEM_OK)
            return field_error(in, i, err, "an integer wingbeat index");
    }
    if (in->kind == BEM_INPUT_SUMS) return parse_sums_row(in, row, err);
    st = parse_wingbeat_row(in, row, err);
    if (st == BEM_OK && in->wings && !bem_engine_select(in->wings, row->insect, row->wb.shape)) {
        size_t i = 0;
        while (in->cols[i].kind != COL_INSECT) i++;
        char q[BEM_QUOTE_MAX];
        return bem_error_set(err, BEM_ERR_FORMAT,
                             "%s:%ld:%ld: insect '%s' has no wing shape, and no default shape "
                             "was given",
                             bem_csv_name(c), row->line, bem_csv_column(c, i),
                             bem_quote(row->insect, strlen(row->insect), q));
    }
    return st;
}

void bem_input_select_wings(bem_input *in, const bem_engine *e) { in->wings = e; }
