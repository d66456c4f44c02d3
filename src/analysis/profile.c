/* The shape families of candidate terms: their grids, the expansion of user
 * terms with ${name=a:b:step} parameters, and the evaluation of every
 * member's regressor on a wingbeat (profile.h, docs/diagnose.md "Shapes"). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/analysis/chordscan.h"
#include "bemfit/analysis/profile.h"
#include "bemfit/core/array.h"
#include "bemfit/core/constants.h"
#include "bemfit/core/error.h"
#include "bemfit/core/quote.h"
#include "bemfit/engine/effects.h"
#include "bemfit/kin/wingbeat.h"

/* The grids of docs/diagnose.md "Shapes". */
static const double fling_x[] = {0.1, 0.2, 0.3, 0.5};     /* share of the downstroke */
static const double fling_d[] = {0.5, 1.0, 2.0};          /* decay length, mean chords */
static const double wagner_k[] = {0.25, 0.5, 1.0, 2.0, 4.0};
#define STALL_LO 30.0
#define STALL_HI 70.0
#define STALL_STEP 5.0
#define CHORD_LO 0.50
#define CHORD_HI 1.00
#define CHORD_STEP 0.01
#define N_OF(a) ((int)(sizeof a / sizeof a[0]))

static bem_family *family_new(bem_profile_spec *spec, const char *name, int first, int sign)
{
    bem_family *f = &spec->fam[spec->n_families++];
    memset(f, 0, sizeof *f);
    snprintf(f->name, sizeof f->name, "%s", name);
    f->first = first;
    f->sign_expected = sign;
    return f;
}

static void shaped(bem_term *t, bem_shape_kind kind, double p0, double p1, double p2)
{
    memset(t, 0, sizeof *t);
    t->shape.kind = kind;
    t->shape.p[0] = p0, t->shape.p[1] = p1, t->shape.p[2] = p2;
}

int bem_profile_builtin(bem_term *members, int max, int first_term, int with_chord, double f_q,
                        bem_profile_spec *spec)
{
    memset(spec, 0, sizeof *spec);
    spec->f_q = f_q;
    const int need = 2 * N_OF(fling_x) * N_OF(fling_d) + N_OF(wagner_k) +
                     (int)((STALL_HI - STALL_LO) / STALL_STEP + 1.5);
    if (need > max) return -1;
    int n = 0;
    bem_family *f = family_new(spec, "clapfling~", first_term, +1);
    f->n_params = 3;
    strcpy(f->param_name[0], "envelope"), strcpy(f->param_name[1], "x"), strcpy(f->param_name[2], "d");
    for (int e = 0; e < 2; e++)
        for (int i = 0; i < N_OF(fling_x); i++)
            for (int j = 0; j < N_OF(fling_d); j++) {
                shaped(&members[n], BEM_SHAPE_CLAPFLING, e, fling_x[i], fling_d[j]);
                snprintf(members[n].name, BEM_TERM_NAME_MAX, "clapfling~%s,x=%g,d=%g",
                         e ? "window" : "exp", fling_x[i], fling_d[j]);
                f->param[f->n][0] = e, f->param[f->n][1] = fling_x[i], f->param[f->n][2] = fling_d[j];
                f->n++, n++;
            }
    f = family_new(spec, "wagner~", first_term + n, +1);
    f->n_params = 1;
    strcpy(f->param_name[0], "k");
    for (int i = 0; i < N_OF(wagner_k); i++) {
        shaped(&members[n], BEM_SHAPE_WAGNER, wagner_k[i], 0, 0);
        snprintf(members[n].name, BEM_TERM_NAME_MAX, "wagner~k=%g", wagner_k[i]);
        f->param[f->n++][0] = wagner_k[i];
        n++;
    }
    f = family_new(spec, "stall~", first_term + n, -1);
    f->n_params = 1;
    strcpy(f->param_name[0], "alpha_s_deg");
    for (double a = STALL_LO; a <= STALL_HI + 1e-9; a += STALL_STEP) {
        shaped(&members[n], BEM_SHAPE_STALL, a * BEM_PI / 180.0, 0, 0);
        snprintf(members[n].name, BEM_TERM_NAME_MAX, "stall~alpha_s=%g", a);
        f->param[f->n++][0] = a;
        n++;
    }
    if (with_chord) {
        f = family_new(spec, "chord", -1, 0);
        f->chord = 1;
        f->n_params = 1;
        strcpy(f->param_name[0], "f_q");
        for (int i = 0; CHORD_LO + i * CHORD_STEP <= CHORD_HI + 1e-9; i++)
            f->param[f->n++][0] = CHORD_LO + i * CHORD_STEP;
    }
    return n;
}

int bem_profile_is_family(const char *term_spec)
{
    return strstr(term_spec, "${") != NULL;
}

typedef struct {
    char name[16];
    double lo, hi, step;
    int n;
} grid_param;

/* The grid parameters of spec: the first ${name=a:b:step} of each name
 * defines it, a later ${name} refers to it. */
static bem_status grid_params(const char *spec, const char *shown,
                              grid_param gp[BEM_FAMILY_PARAMS], int *n_params, bem_error *err)
{
    int np = 0;
    *n_params = 0;
    for (const char *p = strstr(spec, "${"); p; p = strstr(p + 2, "${")) {
        const char *close = strchr(p, '}');
        const size_t col = (size_t)(p - spec) + 1;
        if (!close)
            return bem_error_set(err, BEM_ERR_FORMAT, "term '%s': column %zu: '${' without '}'", shown, col);
        char body[96];
        const size_t blen = (size_t)(close - p - 2);
        if (blen >= sizeof body)
            return bem_error_set(err, BEM_ERR_FORMAT, "term '%s': column %zu: a ${...} of over %zu characters",
                                 shown, col, sizeof body - 1);
        memcpy(body, p + 2, blen);
        body[blen] = '\0';
        char name[16];
        double lo, hi, step;
        int used = 0;
        if (sscanf(body, "%15[A-Za-z0-9_]=%lf:%lf:%lf%n", name, &lo, &hi, &step, &used) == 4 &&
            used == (int)blen) {
            for (int k = 0; k < np; k++)
                if (!strcmp(gp[k].name, name))
                    return bem_error_set(err, BEM_ERR_FORMAT,
                                         "term '%s': column %zu: parameter '%s' defined twice", shown, col,
                                         name);
            /* Finite bounds, so that the count of points is a number (inf - inf is not). */
            if (!isfinite(lo) || !isfinite(hi) || !(step > 0) || !(hi >= lo) ||
                !((hi - lo) / step <= BEM_FAMILY_MAX))
                return bem_error_set(err, BEM_ERR_FORMAT,
                                     "term '%s': column %zu: expected ${name=a:b:step} with finite a <= b, "
                                     "step > 0 and at most %d points",
                                     shown, col, BEM_FAMILY_MAX);
            if (np == BEM_FAMILY_PARAMS)
                return bem_error_set(err, BEM_ERR_FORMAT, "term '%s': at most %d parameters", shown,
                                     BEM_FAMILY_PARAMS);
            snprintf(gp[np].name, sizeof gp[np].name, "%s", name);
            gp[np].lo = lo, gp[np].hi = hi, gp[np].step = step;
            gp[np].n = (int)floor((hi - lo) / step + 1e-9) + 1;
            np++;
        } else if (sscanf(body, "%15[A-Za-z0-9_]%n", name, &used) != 1 || used != (int)blen) {
            return bem_error_set(err, BEM_ERR_FORMAT,
                                 "term '%s': column %zu: expected ${name=a:b:step} or ${name}", shown, col);
        }
    }
    *n_params = np;
    return BEM_OK;
}

enum { MEMBER_TEXT_MAX = 4096 };

/* The member's text for the values v: each ${...} of spec replaced by its
 * value in parentheses, from[i] the argument's column of character i; one
 * that does not fit is an error, never a cut expression. */
static bem_status member_text(const char *spec, const char *shown, const grid_param *gp, int np,
                              const double *v, char text[MEMBER_TEXT_MAX],
                              size_t from[MEMBER_TEXT_MAX], size_t *text_len, bem_error *err)
{
    size_t len = 0;
    bem_status st = BEM_OK;
    for (const char *p = spec; *p && st == BEM_OK;) {
        if (len + 32 >= MEMBER_TEXT_MAX) {
            st = bem_error_set(err, BEM_ERR_RANGE, "term '%s': over %zu characters with the values in",
                               shown, (size_t)MEMBER_TEXT_MAX - 32);
        } else if (p[0] == '$' && p[1] == '{') {
            const char *close = strchr(p, '}');
            int k = 0;
            for (; k < np; k++) {
                size_t l = strlen(gp[k].name);
                if (!strncmp(p + 2, gp[k].name, l) && (p[2 + l] == '=' || p[2 + l] == '}')) break;
            }
            if (k == np)
                st = bem_error_set(err, BEM_ERR_FORMAT, "term '%s': column %zu: unknown parameter", shown,
                                   (size_t)(p - spec) + 1);
            else {
                const size_t w = (size_t)snprintf(text + len, MEMBER_TEXT_MAX - len, "(%.17g)", v[k]);
                for (size_t q = 0; q < w; q++) from[len + q] = (size_t)(p - spec) + 1;
                len += w;
            }
            p = close + 1;
        } else {
            from[len] = (size_t)(p - spec) + 1;
            text[len++] = *p++;
        }
    }
    text[len] = '\0';
    *text_len = len;
    return st;
}

/* A member's message names a column of its text (of len characters, from
 * as member_text gives it): say it in the argument's columns instead, a
 * value standing at its ${...}. */
static void member_error_columns(const char *spec, const char *shown, const size_t *from, size_t len,
                                 bem_status st, bem_error *err)
{
    const char *c = strstr(err->msg, ": column ");
    size_t col;
    if (c && sscanf(c, ": column %zu", &col) == 1 && col >= 1 && col <= len + 1) {
        char rest[BEM_ERROR_MSG_MAX];
        const char *r = strchr(c + 2, ':');
        snprintf(rest, sizeof rest, "%s", r ? r + 2 : "");
        bem_error_set(err, st, "term '%s': column %zu: %s", shown,
                      col <= len ? from[col - 1] : strlen(spec) + 1, rest);
    }
}

bem_status bem_profile_expand(const char *spec, bem_term *members, int max, int *n_members,
                              int first_term, bem_family *fam, bem_error *err)
{
    grid_param gp[BEM_FAMILY_PARAMS];
    int np = 0;
    *n_members = 0;
    memset(fam, 0, sizeof *fam);
    const char *eq = strchr(spec, '=');
    size_t nlen = eq ? (size_t)(eq - spec) : 0;
    while (nlen && spec[nlen - 1] == ' ') nlen--;
    const char *nm = spec;
    while (nlen && *nm == ' ') nm++, nlen--;
    /* User text goes into messages quoted, so that a control byte in the
     * argument cannot break the one-line message. */
    char shown[BEM_QUOTE_MAX];
    bem_quote(nm, nlen, shown);
    if (!eq || !nlen || nlen >= BEM_TERM_NAME_MAX)
        return bem_error_set(err, BEM_ERR_FORMAT, "term with ${...}: expected 'NAME = EXPR @ DIRECTION'");
    bem_status pst = grid_params(spec, shown, gp, &np, err);
    if (pst != BEM_OK) return pst;
    int total = 1;
    for (int k = 0; k < np; k++) total *= gp[k].n;
    if (!np || total > BEM_FAMILY_MAX || total > max)
        return bem_error_set(err, BEM_ERR_RANGE, "term '%s': %d grid points, at most %d", shown, total,
                             max < BEM_FAMILY_MAX ? max : BEM_FAMILY_MAX);
    snprintf(fam->name, sizeof fam->name, "%.*s", (int)nlen, nm);
    fam->first = first_term;
    fam->n_params = np;
    for (int k = 0; k < np; k++) memcpy(fam->param_name[k], gp[k].name, sizeof gp[k].name);
    for (int g = 0; g < total; g++) {
        double v[BEM_FAMILY_PARAMS];
        for (int k = 0, r = g; k < np; k++) {
            v[k] = gp[k].lo + (r % gp[k].n) * gp[k].step;
            r /= gp[k].n;
            fam->param[g][k] = v[k];
        }
        char text[MEMBER_TEXT_MAX];
        size_t from[MEMBER_TEXT_MAX]; /* the argument's column of each character of text */
        size_t len = 0;
        bem_status st = member_text(spec, shown, gp, np, v, text, from, &len, err);
        if (st == BEM_OK) st = bem_term_parse(text, &members[g], err);
        if (st != BEM_OK && err) member_error_columns(spec, shown, from, len, st, err);
        if (st != BEM_OK) {
            for (int q = 0; q < g; q++) bem_term_clear(&members[q]);
            fam->n = 0;
            return st;
        }
        size_t at = (size_t)snprintf(members[g].name, BEM_TERM_NAME_MAX, "%s~", fam->name);
        for (int k = 0; k < np && at < BEM_TERM_NAME_MAX; k++)
            at += (size_t)snprintf(members[g].name + at, BEM_TERM_NAME_MAX - at, "%s%s=%g", k ? "," : "",
                                   gp[k].name, v[k]);
        fam->n++;
    }
    *n_members = total;
    return BEM_OK;
}

struct bem_profile_eval {
    int n;
    const bem_term *members; /* the caller's, n of them */
    bem_engine *eng;         /* all members in one pass (bem_engine_columns) */
    double *col_scratch;     /* for two sweeps' terms (bem_engine_columns_iv) */
    bem_engine *chord_eng;  /* NULL without the chord family */
    size_t n_chord;
    double chord_f[BEM_FAMILY_MAX];
    double *scratch;
    bem_wingbeat frozen;    /* bem_profile_eval_pair's copy, its series in coef */
    double *coef;
    size_t coef_cap;
};

void bem_profile_eval_free(bem_profile_eval *pe)
{
    if (!pe) return;
    bem_engine_free(pe->eng);
    bem_engine_free(pe->chord_eng);
    BEM_FREE(pe->scratch, pe->col_scratch, pe->coef, pe);
}

bem_profile_eval *bem_profile_eval_new(const bem_options *o, const bem_wing_shape *shape,
                                       const bem_term *members, int n, const bem_family *chord,
                                       bem_error *err)
{
    bem_profile_eval *pe = calloc(1, sizeof *pe);
    bem_options one = *o;
    one.threads = 1;
    if (!pe) goto nomem;
    pe->n = n;
    pe->members = members;
    if (n > 0) {
        pe->eng = bem_engine_new(&one, shape, err);
        if (!pe->eng) goto fail;
        pe->col_scratch = malloc(2 * BEM_COLUMNS_SCRATCH(n) * sizeof *pe->col_scratch);
        if (!pe->col_scratch) goto nomem;
    }
    if (chord) {
        pe->n_chord = (size_t)chord->n;
        for (int g = 0; g < chord->n; g++) pe->chord_f[g] = chord->param[g][0];
        pe->chord_eng = bem_engine_new(&one, shape, err);
        pe->scratch = malloc(BEM_CHORD_SUMS_SCRATCH(pe->n_chord) * sizeof *pe->scratch);
        if (!pe->chord_eng) goto fail;
        if (!pe->scratch) goto nomem;
    }
    return pe;
nomem:
    bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
fail:
    bem_profile_eval_free(pe);
    return NULL;
}

bem_status bem_profile_eval_wingbeat(bem_profile_eval *pe, const bem_wingbeat *wb, double *cols,
                                     double *chord_sums, bem_error *err)
{
    if (pe->eng) {
        bem_status st = bem_engine_columns(pe->eng, wb, pe->members, pe->n, pe->col_scratch, cols, err);
        if (st != BEM_OK) return st;
    }
    if (pe->chord_eng)
        return bem_chord_sums(pe->chord_eng, wb, pe->n_chord, pe->chord_f, pe->scratch, chord_sums, err);
    return BEM_OK;
}

/* wb's frozen-translation copy into pe->frozen; its storage grows to the
 * longest wingbeat seen, then is reused. */
static bem_status freeze_copy(bem_profile_eval *pe, const bem_wingbeat *wb, bem_error *err)
{
    const size_t nc = bem_wingbeat_ncoef(wb);
    if (nc > pe->coef_cap) {
        double *c = realloc(pe->coef, nc * sizeof *c);
        if (!c) return bem_error_set(err, BEM_ERR_NOMEM, "out of memory");
        pe->coef = c, pe->coef_cap = nc;
    }
    bem_wingbeat_frozen(&pe->frozen, pe->coef, wb);
    return BEM_OK;
}

bem_status bem_profile_eval_pair(bem_profile_eval *pe, const bem_wingbeat *wb, double *cols,
                                 double *chord_sums, double *cols_iv, double *chord_iv,
                                 bem_error *err)
{
    bem_status st = BEM_OK;
    if (pe->eng) {
        int which;
        st = bem_engine_columns_iv(pe->eng, wb, pe->members, pe->n, pe->col_scratch, cols, cols_iv,
                                   &which, err);
    }
    if (st != BEM_OK || !pe->chord_eng) return st;
    st = bem_chord_sums(pe->chord_eng, wb, pe->n_chord, pe->chord_f, pe->scratch, chord_sums, err);
    if (st == BEM_OK) st = freeze_copy(pe, wb, err);
    if (st == BEM_OK)
        st = bem_chord_sums(pe->chord_eng, &pe->frozen, pe->n_chord, pe->chord_f, pe->scratch,
                            chord_iv, err);
    return st;
}
