/* MAT-files as CSV text (matfile.h): the variables read whole through
 * libmatio, then formatted a row at a time as csv.c asks for bytes. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <matio.h>

#include "bemfit/core/array.h"
#include "bemfit/core/numbers.h"
#include "bemfit/core/quote.h"
#include "matfile.h"
#include "matv5.h"

typedef struct {
    char *name;
    double *num;  /* numbers, or NULL */
    char **text;  /* text, or NULL */
    size_t n;     /* 1: repeated on every row */
} column;

struct bem_mat {
    column *col;
    size_t ncol, nrow;
    size_t row;          /* next row to format; (size_t)-1 before the header */
    char *line;          /* the formatted line not yet handed out */
    size_t line_len, line_pos, line_cap;
    int nomem;           /* a line could not be formatted */
};

int bem_mat_failed(const bem_mat *m) { return m->nomem; }

int bem_mat_magic(const unsigned char *head, size_t n)
{
    /* The 128-byte header of MAT-file format: descriptive text from
     * "MATLAB", version 0x0100 (v5, v7) or 0x0200 (v7.3, HDF5 after a
     * 512-byte user block) and the endian indicator "IM" or "MI". */
    return n >= 128 && memcmp(head, "MATLAB", 6) == 0 &&
           ((head[126] == 'I' && head[127] == 'M') || (head[126] == 'M' && head[127] == 'I'));
}

void bem_mat_close(bem_mat *m)
{
    if (!m) return;
    for (size_t k = 0; k < m->ncol; k++) {
        column *c = &m->col[k];
        free(c->name);
        free(c->num);
        for (size_t i = 0; c->text && i < c->n; i++) free(c->text[i]);
        free(c->text);
    }
    BEM_FREE(m->col, m->line, m);
}

/* libmatio reports through a process-wide logger, by default to stderr; the
 * library never prints, so its messages are dropped (the failure is
 * reported through bem_error). */
static void quiet_log(int level, char *msg)
{
    (void)level;
    (void)msg;
}

static double element(const matvar_t *v, size_t i)
{
    switch (v->class_type) {
    case MAT_C_DOUBLE: return ((const double *)v->data)[i];
    case MAT_C_SINGLE: return (double)((const float *)v->data)[i];
    case MAT_C_INT8: return ((const int8_t *)v->data)[i];
    case MAT_C_UINT8: return ((const uint8_t *)v->data)[i];
    case MAT_C_INT16: return ((const int16_t *)v->data)[i];
    case MAT_C_UINT16: return ((const uint16_t *)v->data)[i];
    case MAT_C_INT32: return ((const int32_t *)v->data)[i];
    case MAT_C_UINT32: return ((const uint32_t *)v->data)[i];
    case MAT_C_INT64: return (double)((const int64_t *)v->data)[i];
    case MAT_C_UINT64: return (double)((const uint64_t *)v->data)[i];
    default: return (double)NAN;
    }
}

/* Row r of a char matrix (column major, one byte or two per character),
 * trailing blanks removed (MATLAB pads the rows of char matrices). */
static char *char_row(const matvar_t *v, size_t r)
{
    const size_t rows = v->dims[0], cols = v->rank >= 2 ? v->dims[1] : 1;
    char *s = malloc(cols + 1);
    if (!s) return NULL;
    for (size_t j = 0; j < cols; j++) {
        const size_t i = j * rows + r;
        unsigned ch = v->data_size == 2 ? ((const uint16_t *)v->data)[i]
                                        : ((const unsigned char *)v->data)[i];
        s[j] = (char)(ch < 128 ? ch : '?');
    }
    size_t n = cols;
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\0')) n--;
    s[n] = '\0';
    return s;
}

/* The data libmatio read holds numel elements: a damaged file can claim
 * dimensions that its data does not fill. */
static int data_holds(const matvar_t *v, size_t numel)
{
    return v->data && v->data_size > 0 && numel <= v->nbytes / (size_t)v->data_size;
}

static int is_char(const matvar_t *v)
{
    return v && v->class_type == MAT_C_CHAR && v->rank == 2 &&
           (v->data_size == 1 || v->data_size == 2) &&
           (v->dims[1] == 0 || v->dims[0] <= SIZE_MAX / v->dims[1]) &&
           data_holds(v, v->dims[0] * v->dims[1]);
}

/* Elements v declares, or SIZE_MAX when their count overflows. */
static size_t declared(const matvar_t *v)
{
    size_t n = 1;
    for (int d = 0; d < v->rank; d++) {
        if (v->dims[d] && n > SIZE_MAX / v->dims[d]) return SIZE_MAX;
        n *= v->dims[d];
    }
    return n;
}

/* Variable v as column c; NULL on success, else what is wrong with it. */
static const char *take(matvar_t *v, column *c)
{
    const size_t numel = v->rank == 2 ? declared(v) : 0;
    if (v->rank != 2) return "an array of more than two dimensions";
    if (v->isComplex) return "complex";
    if (v->class_type == MAT_C_CHAR) {
        if (!is_char(v)) return "text of an unknown encoding";
        c->n = v->dims[0];
        c->text = calloc(c->n ? c->n : 1, sizeof *c->text);
        for (size_t r = 0; c->text && r < c->n; r++)
            if (!(c->text[r] = char_row(v, r))) return "too large (out of memory)";
        return c->text ? NULL : "too large (out of memory)";
    }
    if (v->class_type == MAT_C_CELL) {
        if (v->dims[0] != 1 && v->dims[1] != 1) return "a cell matrix, expected a cell vector";
        c->n = numel;
        c->text = calloc(c->n ? c->n : 1, sizeof *c->text);
        if (!c->text) return "too large (out of memory)";
        for (size_t i = 0; i < c->n; i++) {
            matvar_t *e = Mat_VarGetCell(v, (int)i);
            if (!is_char(e) || e->dims[0] > 1)
                return "a cell array with an element that is not one line of text (or a "
                       "truncated file)";
            c->text[i] = e->dims[0] == 1 ? char_row(e, 0) : calloc(1, 1);
            if (!c->text[i]) return "too large (out of memory)";
        }
        return NULL;
    }
    if (v->class_type < MAT_C_DOUBLE || v->class_type > MAT_C_UINT64 || !v->data)
        return v->class_type == MAT_C_STRUCT   ? "a struct, expected a vector"
               : v->class_type == MAT_C_SPARSE ? "sparse, expected a full vector"
                                               : "not numbers or text";
    if (v->dims[0] != 1 && v->dims[1] != 1) return "a matrix, expected a vector";
    if (!data_holds(v, numel)) return "shorter than its dimensions (a damaged file)";
    c->n = numel;
    c->num = malloc((numel ? numel : 1) * sizeof *c->num);
    if (!c->num) return "too large (out of memory)";
    for (size_t i = 0; i < numel; i++) c->num[i] = element(v, i);
    return NULL;
}

bem_mat *bem_mat_open(const char *path, const char *name, bem_error *err)
{
    if (bem_matv5_check(path, name, err) != BEM_OK) return NULL;
    Mat_LogInitFunc("bemfit", quiet_log);
    mat_t *mat = Mat_Open(path, MAT_ACC_RDONLY);
    if (!mat) {
        bem_error_set(err, BEM_ERR_FORMAT, "%s: a MAT-file header, but not a MAT-file libmatio "
                                           "can read (damaged or truncated?)",
                      name);
        return NULL;
    }
    bem_mat *m = calloc(1, sizeof *m);
    size_t cap = 0;
    int ok = m != NULL;
    if (!ok) bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", name);
    /* One pass in the file's order: reading by name rescans the file for
     * each variable, quadratic in the number of columns (and slow on v7.3). */
    matvar_t *v;
    while (ok && (v = Mat_VarReadNext(mat)) != NULL) {
        if (m->ncol == cap) {
            cap = cap ? 2 * cap : 32;
            column *p = realloc(m->col, cap * sizeof *p);
            if (!p) {
                ok = 0;
                bem_error_set(err, BEM_ERR_NOMEM, "%s: out of memory", name);
                Mat_VarFree(v);
                break;
            }
            m->col = p;
        }
        column *c = &m->col[m->ncol++];
        memset(c, 0, sizeof *c);
        c->name = strdup(v->name ? v->name : "");
        const char *why = c->name ? take(v, c) : "too large (out of memory)";
        if (why) {
            char q[BEM_QUOTE_MAX];
            ok = 0;
            bem_error_set(err, BEM_ERR_FORMAT, "%s: variable '%s': %s", name,
                          bem_quote(c->name ? c->name : "", c->name ? strlen(c->name) : 0, q), why);
        }
        Mat_VarFree(v);
    }
    if (ok && m->ncol == 0) {
        ok = 0;
        bem_error_set(err, BEM_ERR_FORMAT, "%s: a MAT-file without variables, expected one per "
                                           "column", name);
    }
    /* Equal lengths; one element is a constant column. */
    for (size_t k = 0; ok && k < m->ncol; k++)
        if (m->col[k].n != 1 && m->col[k].n > m->nrow) m->nrow = m->col[k].n;
    if (ok && m->nrow == 0) m->nrow = 1;
    for (size_t k = 0; ok && k < m->ncol; k++) {
        const column *c = &m->col[k];
        if (c->n == m->nrow || c->n == 1) continue;
        char q[BEM_QUOTE_MAX];
        ok = 0;
        bem_error_set(err, BEM_ERR_FORMAT,
                      "%s: variable '%s' has %zu elements, others %zu; expected columns of "
                      "equal length (or of one element, repeated)",
                      name, bem_quote(c->name, strlen(c->name), q), c->n, m->nrow);
    }
    Mat_Close(mat);
    if (!ok) {
        bem_mat_close(m);
        return NULL;
    }
    m->row = (size_t)-1;
    return m;
}

static int put(bem_mat *m, const char *s, size_t n)
{
    if (!bem_grow(&m->line, &m->line_cap, m->line_len + n + 1, 1, 4096)) return 0;

    memcpy(m->line + m->line_len, s, n);
    m->line_len += n;
    return 1;
}

/* Text as a CSV field: quoted when it holds a comma, a quote or blanks at
 * its ends, which the reader would otherwise split or trim. */
static int put_text(bem_mat *m, const char *s)
{
    const size_t n = strlen(s);
    if (!strpbrk(s, ",\"") && !(n && (s[0] == ' ' || s[n - 1] == ' '))) return put(m, s, n);
    int ok = put(m, "\"", 1);
    for (const char *p = s; ok && *p; p++) ok = *p == '"' ? put(m, "\"\"", 2) : put(m, p, 1);
    return ok && put(m, "\"", 1);
}

/* The next line into m->line: the header, then row m->row. 0 at the end or
 * out of memory. */
static int next_line(bem_mat *m)
{
    m->line_len = m->line_pos = 0;
    if (m->row != (size_t)-1 && m->row >= m->nrow) return 0;
    int ok = 1;
    for (size_t k = 0; ok && k < m->ncol; k++) {
        const column *c = &m->col[k];
        if (k) ok = put(m, ",", 1);
        if (!ok) break;
        if (m->row == (size_t)-1) {
            ok = put_text(m, c->name);
            continue;
        }
        const size_t i = c->n == 1 ? 0 : m->row;
        if (c->text) {
            ok = put_text(m, c->text[i]);
        } else if (isnan(c->num[i])) {
            ok = put(m, "nan", 3); /* a missing value where the table allows one */
        } else {
            char b[BEM_NUMBER_MAX];
            ok = put(m, b, bem_format_double(c->num[i], b));
        }
    }
    ok = ok && put(m, "\n", 1);
    m->row++;
    if (!ok) m->nomem = 1;
    return ok;
}

size_t bem_mat_read(bem_mat *m, unsigned char *buf, size_t cap)
{
    size_t n = 0;
    while (n < cap) {
        if (m->line_pos == m->line_len && !next_line(m)) break;
        size_t take = m->line_len - m->line_pos;
        if (take > cap - n) take = cap - n;
        memcpy(buf + n, m->line + m->line_pos, take);
        m->line_pos += take;
        n += take;
    }
    return n;
}
