/*
 * The model (bem_model): its text form, parsed and written in this one place
 * for every command, and the model force of MODEL.md §7.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "bemfit/core/numbers.h"
#include "bemfit/core/quote.h"
#include "bemfit/engine/effects.h"
#include "bemfit/fit/model.h"

const char *bem_estimator_name(bem_estimator e)
{
    static const char *const names[BEM_EST_COUNT] = {[BEM_EST_IVQD] = "ivqd", [BEM_EST_OLS] = "ols"};
    return (unsigned)e < BEM_EST_COUNT ? names[e] : "?";
}

int bem_estimator_lookup(const char *name)
{
    for (int e = 0; e < BEM_EST_COUNT; e++)
        if (strcmp(name, bem_estimator_name((bem_estimator)e)) == 0) return e;
    return -1;
}

void bem_model_force(const bem_sums *s, double c_pa, double c_d0, int with_added_mass,
                     double f[3])
{
    for (int ax = 0; ax < 3; ax++)
        f[ax] = bem_model_force_axis(c_pa, c_d0, bem_lr_sum(s->pa, ax), bem_lr_sum(s->d0, ax),
                                     with_added_mass, bem_lr_sum(s->am, ax));
}

double bem_coef_sd(const double cov[4], double g_pa, double g_d0)
{
    if (!cov) return 0.0;
    const double v = g_pa * g_pa * cov[0] + 2.0 * g_pa * g_d0 * cov[1] + g_d0 * g_d0 * cov[3];
    return v > 0.0 ? sqrt(v) : 0.0;
}

bem_status bem_model_add(bem_model *m, int index, int fixed, double strength, bem_error *err)
{
    for (int k = 0; k < m->n_terms; k++)
        if (m->term[k] == index)
            return bem_error_set(err, BEM_ERR_RANGE, "term %d is in the model twice", index);
    if (m->n_terms == BEM_MAX_REG)
        return bem_error_set(err, BEM_ERR_RANGE, "at most %d terms in a model", BEM_MAX_REG);
    m->term[m->n_terms] = index;
    m->fixed[m->n_terms] = fixed != 0;
    m->strength[m->n_terms] = fixed ? strength : 0.0;
    m->n_terms++;
    return BEM_OK;
}

/* One "+NAME[=VALUE]" of a model text, located in the text. */
typedef struct {
    size_t at, len;   /* the name: text[at..at+len) */
    int fixed;        /* '=' given */
    int catalogue;    /* the value was 'fixed': the catalogue's strength */
    double strength;
} spec_term;

typedef struct {
    int no_drag_offset, no_added_mass;
    int n;
    spec_term t[BEM_MAX_REG];
} spec_scan;

static size_t skip_blanks(const char *s, size_t i)
{
    while (s[i] == ' ' || s[i] == '\t') i++;
    return i;
}

static int is_name_char(char c, int first)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' ||
           (!first && c >= '0' && c <= '9');
}

static bem_status spec_error(bem_error *err, size_t at, const char *what)
{
    return bem_error_set(err, BEM_ERR_FORMAT, "%s (column %zu)", what, at + 1);
}

/* "fixed" or a number after '=' at text[*i]; *i moves past it. A number may
 * carry '+' only in its sign and exponent, where it cannot start a term. */
static bem_status scan_value(const char *text, size_t *i, spec_term *t, bem_error *err)
{
    size_t j = *i;
    if (!strncmp(text + j, "fixed", 5) && !is_name_char(text[j + 5], 0)) {
        t->catalogue = 1;
        *i = j + 5;
        return BEM_OK;
    }
    while (text[j] && (strchr("0123456789.eE", text[j]) ||
                       ((text[j] == '+' || text[j] == '-') &&
                        (j == *i || text[j - 1] == 'e' || text[j - 1] == 'E'))))
        j++;
    if (j == *i || bem_parse_double(text + *i, j - *i, &t->strength) != BEM_OK)
        return spec_error(err, *i, "expected 'fixed' or a strength (a number) after '='");
    *i = j;
    return BEM_OK;
}

/* The syntax of a model text, names unresolved. */
static bem_status scan_spec(const char *text, spec_scan *sc, bem_error *err)
{
    memset(sc, 0, sizeof *sc);
    size_t i = skip_blanks(text, 0);
    if (strncmp(text + i, "base", 4) != 0) return spec_error(err, i, "a model starts with 'base'");
    for (i += 4; text[i] == '-'; i += 3) {
        if (!strncmp(text + i, "-d0", 3)) sc->no_drag_offset = 1;
        else if (!strncmp(text + i, "-am", 3)) sc->no_added_mass = 1;
        else return spec_error(err, i, "expected 'base', 'base-d0' or 'base-am'");
    }
    for (i = skip_blanks(text, i); text[i];) {
        if (text[i] != '+') return spec_error(err, i, "expected '+' and a term, or the end");
        i = skip_blanks(text, i + 1);
        if (!is_name_char(text[i], 1)) return spec_error(err, i, "expected a term name after '+'");
        if (sc->n == BEM_MAX_REG) return spec_error(err, i, "too many terms");
        spec_term *t = &sc->t[sc->n++];
        t->at = i;
        while (is_name_char(text[i], 0)) i++;
        t->len = i - t->at;
        if (t->len >= BEM_TERM_NAME_MAX) return spec_error(err, t->at, "term name too long");
        i = skip_blanks(text, i);
        if (text[i] == '=') {
            t->fixed = 1;
            i = skip_blanks(text, i + 1);
            bem_status st = scan_value(text, &i, t, err);
            if (st != BEM_OK) return st;
            i = skip_blanks(text, i);
        }
    }
    return BEM_OK;
}

bem_status bem_model_names_of(const char *text, bem_model_names *out, bem_error *err)
{
    spec_scan sc;
    memset(out, 0, sizeof *out);
    bem_status st = scan_spec(text, &sc, err);
    if (st != BEM_OK) return st;
    for (int k = 0; k < sc.n; k++) {
        memcpy(out->name[k], text + sc.t[k].at, sc.t[k].len);
        out->name[k][sc.t[k].len] = '\0';
    }
    out->n = sc.n;
    return BEM_OK;
}

static bem_status unknown_name(const char *text, const spec_term *t, const char *const *names,
                               int n_names, bem_error *err)
{
    int best = -1;
    size_t best_d = (size_t)-1;
    for (int k = 0; k < n_names; k++) {
        const size_t d = bem_edit_distance(text + t->at, t->len, names[k], 0);
        if (d < best_d) best = k, best_d = d;
    }
    if (best < 0)
        return bem_error_set(err, BEM_ERR_FORMAT, "unknown term '%.*s': no terms are defined "
                             "(column %zu)", (int)t->len, text + t->at, t->at + 1);
    return bem_error_set(err, BEM_ERR_FORMAT, "unknown term '%.*s' (did you mean '%s'?) (column %zu)",
                         (int)t->len, text + t->at, names[best], t->at + 1);
}

bem_status bem_model_parse(const char *text, const char *const *names, int n_names, bem_model *m,
                           bem_error *err)
{
    spec_scan sc;
    memset(m, 0, sizeof *m);
    bem_status st = scan_spec(text, &sc, err);
    if (st != BEM_OK) return st;
    m->no_drag_offset = sc.no_drag_offset;
    m->no_added_mass = sc.no_added_mass;
    for (int q = 0; q < sc.n; q++) {
        spec_term *t = &sc.t[q];
        int k = 0;
        while (k < n_names && (strncmp(names[k], text + t->at, t->len) || names[k][t->len])) k++;
        if (k == n_names) return unknown_name(text, t, names, n_names, err);
        for (int r = 0; r < m->n_terms; r++)
            if (m->term[r] == k)
                return bem_error_set(err, BEM_ERR_FORMAT, "term '%s' is named twice (column %zu)",
                                     names[k], t->at + 1);
        if (t->catalogue) {
            const int effect = bem_effect_lookup(names[k]);
            if (effect < 0)
                return bem_error_set(err, BEM_ERR_FORMAT,
                                     "'%s' has no documented strength to fix: give one, "
                                     "%s=STRENGTH (column %zu)", names[k], names[k], t->at + 1);
            t->strength = bem_effect_info_of((bem_effect_id)effect)->realistic;
        }
        st = bem_model_add(m, k, t->fixed, t->strength, err);
        if (st != BEM_OK) return st;
    }
    return BEM_OK;
}

/* Append to buf as snprintf would, counting past the end. */
#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static void put(char *buf, size_t size, size_t *len, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    const int n = *len < size ? vsnprintf(buf + *len, size - *len, fmt, ap) : vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (n > 0) *len += (size_t)n;
}

size_t bem_model_format(const bem_model *m, const char *const *names, char *buf, size_t size)
{
    size_t len = 0;
    if (size) buf[0] = '\0';
    put(buf, size, &len, "base%s%s", m->no_drag_offset ? "-d0" : "", m->no_added_mass ? "-am" : "");
    for (int k = 0; k < m->n_terms; k++) {
        char v[BEM_NUMBER_MAX] = "";
        if (m->fixed[k]) bem_format_double(m->strength[k], v);
        put(buf, size, &len, "+%s%s%s", names[m->term[k]], m->fixed[k] ? "=" : "", v);
    }
    return len;
}
