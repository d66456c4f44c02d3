/* Self-contained SVG figures and their numbers as CSV (plot.h). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/plot/plot.h"

/* ---- geometry and type, px: panels of this size stay legible when a
 * three-panel figure is printed at the width of a journal page ---- */
#define PW 260.0       /* plot area, unless bem_plot_size says otherwise */
#define PH 190.0
#define ML 64.0        /* left margin: y tick labels and axis label */
#define MR 18.0
#define MR_BAR 100.0   /* right margin with a colour bar */
#define MT 30.0        /* panel title */
#define MB 52.0        /* x tick labels and axis label */
#define PAD 14.0
#define TITLE_H 34.0
#define LEG_ROW 23.0
#define FONT "Helvetica, Arial, 'Liberation Sans', 'DejaVu Sans', sans-serif"
#define FS_TITLE 17.0
#define FS_PANEL 14.0
#define FS_LABEL 13.5
#define FS_TICK 12.5
#define FS_LEGEND 13.0
#define C_TEXT "#222222"
#define C_AXIS "#555555"
#define C_GRID "#e6e6e6"

static const char *const palette[BEM_NCOLOURS] = {
    "#0072B2", "#D55E00", "#009E73", "#E69F00", "#CC79A7", "#56B4E9", "#555555", "#F0E442",
};

/* viridis (van der Walt & Smith 2015) at 9 equally spaced points, the
 * values of R's viridisLite::viridis(9); linear interpolation between
 * neighbours stays within a few units of the full 256-entry table. */
static const unsigned char viridis[9][3] = {
    {0x44, 0x01, 0x54}, {0x47, 0x2D, 0x7B}, {0x3B, 0x52, 0x8B}, {0x2C, 0x72, 0x8E}, {0x21, 0x90, 0x8C},
    {0x27, 0xAD, 0x81}, {0x5D, 0xC8, 0x63}, {0xAA, 0xDC, 0x32}, {0xFD, 0xE7, 0x25},
};

typedef enum { S_HEAT, S_BAND, S_BARS, S_HBARS, S_LINE, S_ERR, S_POINTS, S_NKIND } skind;
static const char *const kind_name[S_NKIND] = {"heat", "band", "bars", "hbar", "line",
                                               "errorbar", "points"};

typedef struct {
    skind kind;
    char *name;
    bem_style st;
    size_t n, nx, ny;
    double *x, *y, *lo, *hi, *z;
    char **labels; /* hbars: value labels (may be NULL) */
    char *zlabel;
    int zlog;
} series;

typedef struct {
    bem_ref kind;
    double v;
    char *label;
    bem_style st;
} refline;

typedef struct {
    char *title, *xlabel, *ylabel, *note;
    double lim[4];
    int xlog, ylog;
    size_t ncat;
    char **cat;
    series *s;
    size_t ns, cap;
    refline *r;
    size_t nr;
    int next_colour;
} panel;

struct bem_plot {
    char *id, *title;
    int rows, cols, np;
    double ml, pw, ph;
    panel *pn;
    bem_status status;
    bem_error err;
};

/* ---- sticky errors ---- */

static void fail(bem_plot *p, bem_status st, const char *what)
{
    if (p->status != BEM_OK) return;
    p->status = st;
    bem_error_set(&p->err, st, "plot %s: %s", p->id ? p->id : "?", what);
}

static char *dup(bem_plot *p, const char *s)
{
    if (!s) return NULL;
    char *d = strdup(s);
    if (!d) fail(p, BEM_ERR_NOMEM, "out of memory");
    return d;
}

static double *dupv(bem_plot *p, const double *v, size_t n)
{
    if (!v || n == 0) return NULL;
    double *d = malloc(n * sizeof *d);
    if (!d) {
        fail(p, BEM_ERR_NOMEM, "out of memory");
        return NULL;
    }
    memcpy(d, v, n * sizeof *d);
    return d;
}

bem_style bem_style_of(int colour)
{
    bem_style s = {0};
    s.colour = colour;
    return s;
}

bem_plot *bem_plot_new(const char *id, const char *title, int rows, int cols)
{
    if (rows < 1 || cols < 1 || rows * cols > 64) return NULL;
    for (const char *c = id; *c; c++)
        if (!((*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') ||
              *c == '-' || *c == '_'))
            return NULL;
    bem_plot *p = calloc(1, sizeof *p);
    if (!p) return NULL;
    p->rows = rows;
    p->cols = cols;
    p->np = rows * cols;
    p->ml = ML;
    p->pw = PW;
    p->ph = PH;
    p->pn = calloc((size_t)p->np, sizeof *p->pn);
    p->id = strdup(id);
    p->title = title ? strdup(title) : NULL;
    if (!p->pn || !p->id || (title && !p->title)) {
        bem_plot_free(p);
        return NULL;
    }
    for (int i = 0; i < p->np; i++)
        for (int k = 0; k < 4; k++) p->pn[i].lim[k] = (double)NAN;
    return p;
}

static void series_free(series *s)
{
    free(s->name);
    free(s->x);
    free(s->y);
    free(s->lo);
    free(s->hi);
    free(s->z);
    free(s->zlabel);
    if (s->labels)
        for (size_t i = 0; i < s->n; i++) free(s->labels[i]);
    free(s->labels);
}

void bem_plot_free(bem_plot *p)
{
    if (!p) return;
    for (int i = 0; p->pn && i < p->np; i++) {
        panel *q = &p->pn[i];
        free(q->title);
        free(q->xlabel);
        free(q->ylabel);
        free(q->note);
        for (size_t k = 0; k < q->ncat; k++) free(q->cat[k]);
        free(q->cat);
        for (size_t k = 0; k < q->ns; k++) series_free(&q->s[k]);
        free(q->s);
        for (size_t k = 0; k < q->nr; k++) free(q->r[k].label);
        free(q->r);
    }
    free(p->pn);
    free(p->id);
    free(p->title);
    free(p);
}

static panel *get_panel(bem_plot *p, int i)
{
    if (!p || p->status != BEM_OK) return NULL;
    if (i < 0 || i >= p->np) {
        fail(p, BEM_ERR_RANGE, "panel index out of range");
        return NULL;
    }
    return &p->pn[i];
}

static void set_str(bem_plot *p, char **dst, const char *s)
{
    free(*dst);
    *dst = dup(p, s);
}

void bem_plot_panel(bem_plot *p, int i, const char *title, const char *xlabel, const char *ylabel)
{
    panel *q = get_panel(p, i);
    if (!q) return;
    set_str(p, &q->title, title);
    set_str(p, &q->xlabel, xlabel);
    set_str(p, &q->ylabel, ylabel);
}

void bem_plot_limits(bem_plot *p, int i, double xlo, double xhi, double ylo, double yhi)
{
    panel *q = get_panel(p, i);
    if (!q) return;
    q->lim[0] = xlo;
    q->lim[1] = xhi;
    q->lim[2] = ylo;
    q->lim[3] = yhi;
}

void bem_plot_log(bem_plot *p, int i, int xlog, int ylog)
{
    panel *q = get_panel(p, i);
    if (!q) return;
    q->xlog = xlog;
    q->ylog = ylog;
}

void bem_plot_note(bem_plot *p, int i, const char *text)
{
    panel *q = get_panel(p, i);
    if (q) set_str(p, &q->note, text);
}

void bem_plot_left_margin(bem_plot *p, double px)
{
    if (p && px > 0.0) p->ml = px;
}

void bem_plot_size(bem_plot *p, double width, double height)
{
    if (p && width >= 60.0 && height >= 60.0) {
        p->pw = width;
        p->ph = height;
    }
}

static series *add_series(bem_plot *p, int i, skind kind, const char *name, const bem_style *st)
{
    panel *q = get_panel(p, i);
    if (!q) return NULL;
    if (q->ns == q->cap) {
        size_t cap = q->cap ? 2 * q->cap : 8;
        series *s = realloc(q->s, cap * sizeof *s);
        if (!s) {
            fail(p, BEM_ERR_NOMEM, "out of memory");
            return NULL;
        }
        q->s = s;
        q->cap = cap;
    }
    series *s = &q->s[q->ns++];
    memset(s, 0, sizeof *s);
    s->kind = kind;
    s->st = st ? *st : bem_style_of(BEM_C_AUTO);
    if (s->st.colour < 0 || s->st.colour >= BEM_NCOLOURS)
        s->st.colour = q->next_colour++ % BEM_NCOLOURS;
    s->name = dup(p, name ? name : "");
    return s;
}

void bem_plot_line(bem_plot *p, int i, const char *name, size_t n, const double *x,
                   const double *y, const bem_style *st)
{
    series *s = add_series(p, i, S_LINE, name, st);
    if (!s) return;
    s->n = n;
    s->x = dupv(p, x, n);
    s->y = dupv(p, y, n);
}

void bem_plot_points(bem_plot *p, int i, const char *name, size_t n, const double *x,
                     const double *y, const bem_style *st)
{
    series *s = add_series(p, i, S_POINTS, name, st);
    if (!s) return;
    s->n = n;
    s->x = dupv(p, x, n);
    s->y = dupv(p, y, n);
}

void bem_plot_band(bem_plot *p, int i, const char *name, size_t n, const double *x,
                   const double *lo, const double *hi, const bem_style *st)
{
    series *s = add_series(p, i, S_BAND, name, st);
    if (!s) return;
    s->n = n;
    s->x = dupv(p, x, n);
    s->lo = dupv(p, lo, n);
    s->hi = dupv(p, hi, n);
}

void bem_plot_bars(bem_plot *p, int i, const char *name, size_t n, const double *edges,
                   const double *h, const bem_style *st)
{
    series *s = add_series(p, i, S_BARS, name, st);
    if (!s) return;
    s->n = n;
    s->x = dupv(p, edges, n + 1);
    s->y = dupv(p, h, n);
}

void bem_plot_hbars(bem_plot *p, int i, const char *name, size_t n,
                    const char *const *categories, const double *value,
                    const char *const *value_labels, const bem_style *st)
{
    series *s = add_series(p, i, S_HBARS, name, st);
    panel *q = get_panel(p, i);
    if (!s || !q) return;
    s->n = n;
    s->x = dupv(p, value, n);
    if (value_labels) {
        s->labels = calloc(n, sizeof *s->labels);
        if (!s->labels) fail(p, BEM_ERR_NOMEM, "out of memory");
        for (size_t k = 0; s->labels && k < n; k++) s->labels[k] = dup(p, value_labels[k]);
    }
    if (q->ncat < n) {
        char **c = realloc(q->cat, n * sizeof *c);
        if (!c) {
            fail(p, BEM_ERR_NOMEM, "out of memory");
            return;
        }
        q->cat = c;
        for (size_t k = q->ncat; k < n; k++) q->cat[k] = dup(p, categories[k]);
        q->ncat = n;
    }
}

void bem_plot_errorbars(bem_plot *p, int i, const char *name, size_t n, const double *x,
                        const double *y, const double *lo, const double *hi, const bem_style *st)
{
    series *s = add_series(p, i, S_ERR, name, st);
    if (!s) return;
    s->n = n;
    s->x = dupv(p, x, n);
    s->y = dupv(p, y, n);
    s->lo = dupv(p, lo, n);
    s->hi = dupv(p, hi, n);
}

void bem_plot_heatmap(bem_plot *p, int i, const char *name, size_t nx, size_t ny,
                      const double *xedges, const double *yedges, const double *z,
                      const char *zlabel, int zlog)
{
    series *s = add_series(p, i, S_HEAT, name, NULL);
    if (!s) return;
    s->zlog = zlog;
    s->st.no_legend = 1;
    s->nx = nx;
    s->ny = ny;
    s->n = nx * ny;
    s->x = dupv(p, xedges, nx + 1);
    s->y = dupv(p, yedges, ny + 1);
    s->z = dupv(p, z, nx * ny);
    s->zlabel = dup(p, zlabel ? zlabel : "");
}

void bem_plot_ref(bem_plot *p, int i, bem_ref kind, double value, const char *label,
                  const bem_style *st)
{
    panel *q = get_panel(p, i);
    if (!q) return;
    refline *r = realloc(q->r, (q->nr + 1) * sizeof *r);
    if (!r) {
        fail(p, BEM_ERR_NOMEM, "out of memory");
        return;
    }
    q->r = r;
    refline *x = &q->r[q->nr++];
    x->kind = kind;
    x->v = value;
    x->label = dup(p, label);
    if (st) {
        x->st = *st;
    } else {
        x->st = bem_style_of(BEM_C_GREY);
        x->st.dash = BEM_DASH_DASHED;
        x->st.width = 1.2;
    }
    if (x->st.colour < 0 || x->st.colour >= BEM_NCOLOURS) x->st.colour = BEM_C_GREY;
}

bem_status bem_plot_status(const bem_plot *p, bem_error *err)
{
    if (!p) return bem_error_set(err, BEM_ERR_NOMEM, "plot: out of memory");
    if (p->status != BEM_OK && err) *err = p->err;
    return p->status;
}

const char *bem_plot_id(const bem_plot *p) { return p->id; }

size_t bem_plot_series_count(const bem_plot *p)
{
    size_t n = 0;
    for (int i = 0; i < p->np; i++) n += p->pn[i].ns;
    return n;
}

/* ---- output buffer ---- */

typedef struct {
    char *s;
    size_t len, cap;
    int oom;
} sbuf;

static void sb_grow(sbuf *b, size_t need)
{
    if (b->oom || b->len + need + 1 <= b->cap) return;
    size_t cap = b->cap ? b->cap : 4096;
    while (cap < b->len + need + 1) cap *= 2;
    char *s = realloc(b->s, cap);
    if (!s) {
        b->oom = 1;
        return;
    }
    b->s = s;
    b->cap = cap;
}

static void sb_printf(sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void sb_printf(sbuf *b, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    char tmp[512];
    int n = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    if (n < 0) return;
    sb_grow(b, (size_t)n);
    if (b->oom) return;
    if ((size_t)n < sizeof tmp) {
        memcpy(b->s + b->len, tmp, (size_t)n + 1);
    } else {
        va_start(ap, fmt);
        vsnprintf(b->s + b->len, (size_t)n + 1, fmt, ap);
        va_end(ap);
    }
    b->len += (size_t)n;
}

static void sb_put(sbuf *b, const char *s)
{
    size_t n = strlen(s);
    sb_grow(b, n);
    if (b->oom) return;
    memcpy(b->s + b->len, s, n + 1);
    b->len += n;
}

/* Text content or attribute value, XML-escaped. */
static void sb_esc(sbuf *b, const char *s)
{
    for (; s && *s; s++) {
        switch (*s) {
        case '&': sb_put(b, "&amp;"); break;
        case '<': sb_put(b, "&lt;"); break;
        case '>': sb_put(b, "&gt;"); break;
        case '"': sb_put(b, "&quot;"); break;
        case '\'': sb_put(b, "&#39;"); break;
        default:
            /* Control characters are not allowed in XML 1.0. */
            if ((unsigned char)*s >= 0x20 || *s == '\t' || *s == '\n') {
                char c[2] = {*s, 0};
                sb_put(b, c);
            }
        }
    }
}

/* Labels may carry TeX-like sub- and superscripts, "C_{Pa}", "m s^{-2}":
 * rendered as shifted, smaller <tspan>s (dy in px, which every SVG viewer
 * honours, unlike baseline-shift), and stripped to "C_Pa", "m s^-2" in plain
 * contexts (attributes, CSV). */
static int markup_at(const char *s, char *kind, const char **end)
{
    if ((s[0] != '_' && s[0] != '^') || s[1] != '{') return 0;
    const char *e = strchr(s + 2, '}');
    if (!e) return 0;
    *kind = s[0];
    *end = e;
    return 1;
}

static void sb_rich(sbuf *b, const char *s, double size)
{
    double shift = 0.0;
    int open = 0;
    while (s && *s) {
        char kind;
        const char *end;
        if (markup_at(s, &kind, &end)) {
            if (open) sb_put(b, "</tspan>");
            const double dy = (kind == '_' ? 0.28 : -0.38) * size;
            sb_printf(b, "<tspan font-size=\"%.1f\" dy=\"%.1f\">", 0.74 * size, dy - shift);
            shift = dy;
            char run[128];
            size_t n = (size_t)(end - s - 2) < sizeof run - 1 ? (size_t)(end - s - 2) : sizeof run - 1;
            memcpy(run, s + 2, n);
            run[n] = 0;
            sb_esc(b, run);
            sb_put(b, "</tspan>");
            open = 0;
            s = end + 1;
            continue;
        }
        if (shift != 0.0) {
            sb_printf(b, "<tspan dy=\"%.1f\">", -shift);
            shift = 0.0;
            open = 1;
        }
        const char *next = s + 1;
        while (*next && !((*next == '_' || *next == '^') && next[1] == '{')) next++;
        char run[256];
        size_t n = (size_t)(next - s) < sizeof run - 1 ? (size_t)(next - s) : sizeof run - 1;
        memcpy(run, s, n);
        run[n] = 0;
        sb_esc(b, run);
        s = next;
    }
    if (open) sb_put(b, "</tspan>");
}

/* s without its markup braces, into buf. */
static const char *plain(const char *s, char *buf, size_t size)
{
    size_t k = 0;
    for (; s && *s && k + 1 < size; s++) {
        char kind;
        const char *end;
        if (markup_at(s, &kind, &end)) {
            buf[k++] = kind;
            for (const char *c = s + 2; c < end && k + 1 < size; c++) buf[k++] = *c;
            s = end;
            continue;
        }
        buf[k++] = *s;
    }
    buf[k] = 0;
    return buf;
}

static bem_status sb_finish(sbuf *b, const char *id, char **out, size_t *len, bem_error *err)
{
    if (b->oom || !b->s) {
        free(b->s);
        return bem_error_set(err, BEM_ERR_NOMEM, "plot %s: out of memory", id);
    }
    *out = b->s;
    if (len) *len = b->len;
    return BEM_OK;
}

/* Approximate advance width of UTF-8 text: sans-serif averages ~0.55 em. */
static double text_width(const char *s, double size)
{
    char buf[512];
    size_t n = 0;
    for (s = plain(s, buf, sizeof buf); *s; s++)
        if (((unsigned char)*s & 0xC0) != 0x80) n++;
    return (double)n * size * 0.56;
}

/* ---- axes ---- */

typedef struct {
    double lo, hi;
    int log;
    double tick[64];
    int nt;
    double minor[64]; /* log axes: unlabelled 2 and 5 of each decade */
    int nm;
    int dec; /* decimals of the tick labels (linear axes) */
    int cat; /* categorical: ticks are category indices */
} axis;

static double nice_step(double raw)
{
    const double mag = pow(10.0, floor(log10(raw))), f = raw / mag;
    return (f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0) * mag;
}

/* Nice limits and ticks for data lo..hi; fixed limits (not NAN) are kept. */
static void axis_make(double lo, double hi, double flo, double fhi, int log_scale, axis *a)
{
    memset(a, 0, sizeof *a);
    a->log = log_scale;
    if (!isfinite(lo) || !isfinite(hi)) {
        lo = log_scale ? 1.0 : 0.0;
        hi = log_scale ? 10.0 : 1.0;
    }
    if (!isnan(flo)) lo = flo;
    if (!isnan(fhi)) hi = fhi;
    if (log_scale) {
        if (!(lo > 0.0)) lo = hi > 0.0 ? hi / 10.0 : 1.0;
        if (!(hi > lo)) hi = lo * 10.0;
        double l = isnan(flo) ? floor(log10(lo) + 1e-9) : log10(lo);
        double h = isnan(fhi) ? ceil(log10(hi) - 1e-9) : log10(hi);
        if (h <= l) h = l + 1.0;
        a->lo = pow(10.0, l);
        a->hi = pow(10.0, h);
        /* Up to two decades every 1, 2 and 5 is labelled; beyond, only the
         * decades, with 2 and 5 as minor ticks, so that labels never crowd. */
        const int decades = (int)ceil(h - l - 1e-9);
        static const double sub[3] = {1.0, 2.0, 5.0};
        for (int d = (int)floor(l); d <= (int)ceil(h); d++)
            for (int k = 0; k < 3; k++) {
                const double v = sub[k] * pow(10.0, d);
                if (v < a->lo * (1 - 1e-9) || v > a->hi * (1 + 1e-9)) continue;
                if (k == 0 || decades <= 2) {
                    if (a->nt < 64) a->tick[a->nt++] = v;
                } else if (a->nm < 64) {
                    a->minor[a->nm++] = v;
                }
            }
        return;
    }
    if (hi - lo <= 1e-12 * (fabs(lo) + fabs(hi)) || hi <= lo) {
        const double c = 0.5 * (lo + hi), w = fabs(c) > 0.0 ? 0.1 * fabs(c) : 1.0;
        lo = c - w;
        hi = c + w;
    }
    const double step = nice_step((hi - lo) / 5.0);
    a->lo = isnan(flo) ? floor(lo / step + 1e-9) * step : lo;
    a->hi = isnan(fhi) ? ceil(hi / step - 1e-9) * step : hi;
    for (double v = ceil(a->lo / step - 1e-9) * step; v <= a->hi + 1e-9 * step && a->nt < 64;
         v += step)
        a->tick[a->nt++] = fabs(v) < 1e-9 * step ? 0.0 : v;
    const double e = floor(log10(step) + 1e-9);
    a->dec = e < 0 ? (int)-e : 0;
}

static double axis_frac(const axis *a, double v)
{
    if (a->log) return (log10(v) - log10(a->lo)) / (log10(a->hi) - log10(a->lo));
    return (v - a->lo) / (a->hi - a->lo);
}

/* Tick label with a typographic minus. */
static void tick_label(const axis *a, double v, char *buf, size_t n)
{
    char t[48];
    if (a->log) snprintf(t, sizeof t, "%g", v);
    else snprintf(t, sizeof t, "%.*f", a->dec, v);
    if (t[0] == '-') snprintf(buf, n, "\xe2\x88\x92%s", t + 1);
    else snprintf(buf, n, "%s", t);
}

/* Data range of a panel: x then y. */
static void panel_range(const panel *q, double r[4], int *pad_x, int *bars0)
{
    r[0] = r[2] = INFINITY;
    r[1] = r[3] = -INFINITY;
    *pad_x = 0;
    *bars0 = 0;
#define XR(v)                                                                  \
    do {                                                                       \
        double v_ = (v);                                                       \
        if (isfinite(v_) && (!q->xlog || v_ > 0)) {                            \
            r[0] = fmin(r[0], v_);                                             \
            r[1] = fmax(r[1], v_);                                             \
        }                                                                      \
    } while (0)
#define YR(v)                                                                  \
    do {                                                                       \
        double v_ = (v);                                                       \
        if (isfinite(v_) && (!q->ylog || v_ > 0)) {                            \
            r[2] = fmin(r[2], v_);                                             \
            r[3] = fmax(r[3], v_);                                             \
        }                                                                      \
    } while (0)
    for (size_t k = 0; k < q->ns; k++) {
        const series *s = &q->s[k];
        switch (s->kind) {
        case S_LINE:
        case S_POINTS:
        case S_ERR:
            for (size_t i = 0; i < s->n; i++) {
                if (!isfinite(s->y[i])) continue;
                XR(s->x[i]);
                YR(s->y[i]);
                if (s->kind == S_ERR) {
                    YR(s->lo[i]);
                    YR(s->hi[i]);
                }
            }
            if (s->kind != S_LINE) *pad_x = 1;
            break;
        case S_BAND:
            for (size_t i = 0; i < s->n; i++) {
                XR(s->x[i]);
                YR(s->lo[i]);
                YR(s->hi[i]);
            }
            break;
        case S_BARS:
            for (size_t i = 0; i <= s->n; i++) XR(s->x[i]);
            for (size_t i = 0; i < s->n; i++) YR(s->y[i]);
            YR(0.0);
            *bars0 = 1;
            break;
        case S_HBARS:
            for (size_t i = 0; i < s->n; i++) XR(s->x[i]);
            XR(0.0);
            break;
        case S_HEAT:
            for (size_t i = 0; i <= s->nx; i++) XR(s->x[i]);
            for (size_t i = 0; i <= s->ny; i++) YR(s->y[i]);
            break;
        default:
            break;
        }
    }
    for (size_t k = 0; k < q->nr; k++) {
        if (q->r[k].kind == BEM_REF_X) XR(q->r[k].v);
        if (q->r[k].kind == BEM_REF_Y) YR(q->r[k].v);
    }
#undef XR
#undef YR
}

typedef struct {
    double x0, y0; /* top-left of the plot area */
    double w, h;   /* its size */
    axis ax, ay;
} frame;

static double FX(const frame *f, double v) { return f->x0 + axis_frac(&f->ax, v) * f->w; }
static double FY(const frame *f, double v)
{
    if (f->ay.cat) return f->y0 + (v - f->ay.lo) / (f->ay.hi - f->ay.lo) * f->h;
    return f->y0 + f->h - axis_frac(&f->ay, v) * f->h;
}

static void frame_make(const panel *q, double x0, double y0, double w, double h, frame *f)
{
    double r[4];
    int pad_x, bars0;
    panel_range(q, r, &pad_x, &bars0);
    f->x0 = x0;
    f->y0 = y0;
    f->w = w;
    f->h = h;
    if (!q->xlog && pad_x && isfinite(r[0]) && r[1] > r[0]) {
        const double d = 0.03 * (r[1] - r[0]);
        r[0] = r[0] >= 0.0 && r[0] - d < 0.0 ? 0.0 : r[0] - d;
        r[1] = r[1] <= 0.0 && r[1] + d > 0.0 ? 0.0 : r[1] + d;
    }
    /* A margin round the data, which does not cross zero: counts and
     * magnitudes keep their axis at 0. */
    if (!q->ylog && isfinite(r[2]) && r[3] > r[2]) {
        const double d = 0.04 * (r[3] - r[2]);
        if (!(bars0 && r[2] >= 0.0)) r[2] = r[2] >= 0.0 && r[2] - d < 0.0 ? 0.0 : r[2] - d;
        r[3] = r[3] <= 0.0 && r[3] + d > 0.0 ? 0.0 : r[3] + d;
    }
    axis_make(r[0], r[1], q->lim[0], q->lim[1], q->xlog, &f->ax);
    if (q->ncat) {
        memset(&f->ay, 0, sizeof f->ay);
        f->ay.cat = 1;
        f->ay.lo = -0.5;
        f->ay.hi = (double)q->ncat - 0.5;
        for (size_t k = 0; k < q->ncat && k < 64; k++) f->ay.tick[f->ay.nt++] = (double)k;
    } else {
        axis_make(r[2], r[3], q->lim[2], q->lim[3], q->ylog, &f->ay);
    }
}

static int has_heat(const panel *q)
{
    for (size_t k = 0; k < q->ns; k++)
        if (q->s[k].kind == S_HEAT) return 1;
    return 0;
}

/* ---- SVG pieces ---- */

static const char *dash_attr(bem_dash d)
{
    return d == BEM_DASH_DASHED ? " stroke-dasharray=\"7 4\""
           : d == BEM_DASH_DOTTED ? " stroke-dasharray=\"1.5 3.5\" stroke-linecap=\"round\""
                                  : "";
}

static double width_of(const bem_style *s) { return s->width > 0.0 ? s->width : 2.0; }
static double size_of(const bem_style *s) { return s->size > 0.0 ? s->size : 3.0; }

static void text_at(sbuf *b, double x, double y, double size, const char *anchor,
                    const char *extra, const char *s)
{
    sb_printf(b, "<text x=\"%.1f\" y=\"%.1f\" font-size=\"%.1f\" text-anchor=\"%s\"%s>", x, y,
              size, anchor, extra ? extra : "");
    sb_rich(b, s, size);
    sb_put(b, "</text>\n");
}

static void marker(sbuf *b, bem_marker m, double x, double y, double r, const char *col)
{
    if (m == BEM_MARK_SQUARE)
        sb_printf(b, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"%s\"/>",
                  x - r, y - r, 2 * r, 2 * r, col);
    else if (m == BEM_MARK_DIAMOND)
        sb_printf(b, "<path d=\"M%.2f %.2fL%.2f %.2fL%.2f %.2fL%.2f %.2fZ\" fill=\"%s\"/>", x,
                  y - 1.3 * r, x + 1.3 * r, y, x, y + 1.3 * r, x - 1.3 * r, y, col);
    else
        sb_printf(b, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"%.2f\" fill=\"%s\"/>", x, y, r, col);
}

static void viridis_at(double t, int rgb[3])
{
    if (!(t >= 0.0)) t = 0.0;
    if (t > 1.0) t = 1.0;
    const double u = t * 8.0;
    int k = (int)floor(u);
    if (k > 7) k = 7;
    const double w = u - k;
    for (int c = 0; c < 3; c++)
        rgb[c] = (int)lround((1.0 - w) * viridis[k][c] + w * viridis[k + 1][c]);
}

static int finite2(double a, double b) { return isfinite(a) && isfinite(b); }

/* Position of z on the colour scale of a heat map, 0..1. */
static double heat_frac(const series *s, double z, double zmax)
{
    if (!s->zlog) return z / zmax;
    const double top = log10(fmax(zmax, 10.0));
    return z >= 1.0 ? log10(z) / top : 0.0;
}

/* A polyline broken at non-finite points; log axes skip values <= 0. */
static void path_line(sbuf *b, const frame *f, const series *s)
{
    int pen = 0;
    sb_printf(b, "<path fill=\"none\" stroke=\"%s\" stroke-width=\"%.2f\" stroke-linejoin=\"round\"%s d=\"",
              palette[s->st.colour], width_of(&s->st), dash_attr(s->st.dash));
    for (size_t i = 0; i < s->n; i++) {
        const int ok = finite2(s->x[i], s->y[i]) && (!f->ax.log || s->x[i] > 0) &&
                       (!f->ay.log || s->y[i] > 0);
        if (!ok) {
            pen = 0;
            continue;
        }
        sb_printf(b, "%s%.2f %.2f", pen ? "L" : "M", FX(f, s->x[i]), FY(f, s->y[i]));
        pen = 1;
    }
    sb_put(b, "\"/>\n");
}

static void draw_series(sbuf *b, const frame *f, const series *s, const char *clip)
{
    const char *col = palette[s->st.colour];
    char name[256];
    sb_printf(b, "<g class=\"series\" data-series=\"");
    sb_esc(b, plain(s->name, name, sizeof name));
    sb_printf(b, "\" data-kind=\"%s\" clip-path=\"url(#%s)\">\n", kind_name[s->kind], clip);
    switch (s->kind) {
    case S_LINE:
        path_line(b, f, s);
        break;
    case S_POINTS:
        sb_printf(b, "<g fill-opacity=\"0.85\">");
        for (size_t i = 0; i < s->n; i++)
            if (finite2(s->x[i], s->y[i]))
                marker(b, s->st.marker, FX(f, s->x[i]), FY(f, s->y[i]), size_of(&s->st), col);
        sb_put(b, "</g>\n");
        break;
    case S_ERR:
        for (size_t i = 0; i < s->n; i++) {
            if (!finite2(s->x[i], s->y[i])) continue;
            const double x = FX(f, s->x[i]);
            if (finite2(s->lo[i], s->hi[i]))
                sb_printf(b, "<path d=\"M%.2f %.2fV%.2fM%.2f %.2fh8M%.2f %.2fh8\" stroke=\"%s\" "
                             "stroke-width=\"1.4\" fill=\"none\"/>",
                          x, FY(f, s->lo[i]), FY(f, s->hi[i]), x - 4, FY(f, s->lo[i]), x - 4,
                          FY(f, s->hi[i]), col);
            marker(b, s->st.marker, x, FY(f, s->y[i]), size_of(&s->st), col);
        }
        sb_put(b, "\n");
        break;
    case S_BAND: {
        sb_printf(b, "<path fill=\"%s\" fill-opacity=\"%.2f\" stroke=\"none\" d=\"", col,
                  s->st.opacity > 0 ? s->st.opacity : 0.22);
        int first = 1;
        for (size_t i = 0; i < s->n; i++)
            if (finite2(s->x[i], s->hi[i])) {
                sb_printf(b, "%s%.2f %.2f", first ? "M" : "L", FX(f, s->x[i]), FY(f, s->hi[i]));
                first = 0;
            }
        for (size_t i = s->n; i-- > 0;)
            if (finite2(s->x[i], s->lo[i])) sb_printf(b, "L%.2f %.2f", FX(f, s->x[i]), FY(f, s->lo[i]));
        sb_put(b, first ? "\"/>\n" : "Z\"/>\n");
        break;
    }
    case S_BARS:
        sb_printf(b, "<g fill=\"%s\" fill-opacity=\"%.2f\" stroke=\"#ffffff\" stroke-width=\"0.6\">",
                  col, s->st.opacity > 0 ? s->st.opacity : 0.85);
        for (size_t i = 0; i < s->n; i++) {
            if (!(s->y[i] > 0.0) || !finite2(s->x[i], s->x[i + 1])) continue;
            const double xa = FX(f, s->x[i]), xb = FX(f, s->x[i + 1]);
            const double ya = FY(f, s->y[i]), yb = FY(f, f->ay.log ? f->ay.lo : 0.0);
            sb_printf(b, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\"/>", xa, ya,
                      xb - xa, yb - ya);
        }
        sb_put(b, "</g>\n");
        break;
    case S_HBARS:
        for (size_t i = 0; i < s->n; i++) {
            if (!isfinite(s->x[i])) continue;
            const double xa = FX(f, fmin(0.0, s->x[i])), xb = FX(f, fmax(0.0, s->x[i]));
            const double yc = FY(f, (double)i), h = 0.62 * f->h / (f->ay.hi - f->ay.lo);
            sb_printf(b, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"%s\" "
                         "fill-opacity=\"%.2f\"/>",
                      xa, yc - h / 2, xb - xa, h, col, s->st.opacity > 0 ? s->st.opacity : 0.85);
            if (s->labels && s->labels[i]) {
                const int right = s->x[i] >= 0.0;
                const double tx = right ? xb + 5 : xa - 5;
                text_at(b, tx, yc + 4, FS_TICK, right ? "start" : "end",
                        " fill=\"" C_TEXT "\"", s->labels[i]);
            }
        }
        break;
    case S_HEAT: {
        double zmax = 0.0;
        for (size_t i = 0; i < s->n; i++)
            if (isfinite(s->z[i])) zmax = fmax(zmax, s->z[i]);
        for (size_t j = 0; j < s->ny; j++)
            for (size_t i = 0; i < s->nx; i++) {
                const double z = s->z[j * s->nx + i];
                if (!(z > 0.0)) continue;
                int rgb[3];
                viridis_at(heat_frac(s, z, zmax), rgb);
                const double xa = FX(f, s->x[i]), xb = FX(f, s->x[i + 1]);
                const double ya = FY(f, s->y[j + 1]), yb = FY(f, s->y[j]);
                /* A hair of overlap hides anti-aliasing seams between cells. */
                sb_printf(b, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" "
                             "fill=\"#%02x%02x%02x\"/>",
                          xa, ya, xb - xa + 0.3, yb - ya + 0.3, rgb[0], rgb[1], rgb[2]);
            }
        sb_put(b, "\n");
        break;
    }
    default:
        break;
    }
    sb_put(b, "</g>\n");
}

/* A vertical reference line is labelled above the plot area, clear of the
 * data and of the note in its corner, unless that would run into the panel
 * title; title_end is where the title ends. */
static void draw_ref(sbuf *b, const frame *f, const refline *r, const char *clip, double title_end)
{
    const char *col = palette[r->st.colour];
    double xa, ya, xb, yb, tx, ty;
    const char *anchor = "end";
    if (r->kind == BEM_REF_X) {
        xa = xb = FX(f, r->v);
        ya = f->y0;
        yb = f->y0 + f->h;
        const double lw = r->label ? text_width(r->label, FS_TICK) : 0.0;
        tx = xa;
        ty = f->y0 - 4;
        anchor = "middle";
        if (xa - 0.5 * lw < title_end + 8 || xa + 0.5 * lw > f->x0 + f->w + 10) {
            tx = xa - 4;
            ty = f->y0 + 36;
            anchor = "end";
            if (xa - f->x0 < 0.4 * f->w) {
                tx = xa + 4;
                anchor = "start";
            }
        }
    } else if (r->kind == BEM_REF_Y) {
        xa = f->x0;
        xb = f->x0 + f->w;
        ya = yb = FY(f, r->v);
        tx = xb - 4;
        ty = ya - 5;
    } else {
        const double lo = fmax(f->ax.lo, f->ay.lo), hi = fmin(f->ax.hi, f->ay.hi);
        xa = FX(f, lo);
        ya = FY(f, lo);
        xb = FX(f, hi);
        yb = FY(f, hi);
        tx = xb - 6;
        ty = yb + 16;
    }
    sb_printf(b, "<g class=\"ref\" clip-path=\"url(#%s)\"><path d=\"M%.2f %.2fL%.2f %.2f\" "
                 "stroke=\"%s\" stroke-width=\"%.2f\" fill=\"none\"%s/></g>\n",
              clip, xa, ya, xb, yb, col, r->st.width > 0 ? r->st.width : 1.2,
              dash_attr(r->st.dash));
    if (r->label && r->label[0])
        text_at(b, tx, ty, FS_TICK, anchor,
                " fill=\"" C_AXIS "\" paint-order=\"stroke\" stroke=\"#ffffff\" stroke-width=\"3\"",
                r->label);
}

/* Grid lines at the major ticks, under the data. */
static void draw_grid(sbuf *b, const frame *f)
{
    sb_put(b, "<g class=\"grid\" stroke=\"" C_GRID "\" stroke-width=\"1\">");
    for (int i = 0; i < f->ax.nm; i++)
        sb_printf(b, "<path d=\"M%.2f %.2fV%.2f\" stroke-opacity=\"0.5\"/>", FX(f, f->ax.minor[i]),
                  f->y0, f->y0 + f->h);
    for (int i = 0; i < f->ay.nm; i++)
        sb_printf(b, "<path d=\"M%.2f %.2fH%.2f\" stroke-opacity=\"0.5\"/>", f->x0,
                  FY(f, f->ay.minor[i]), f->x0 + f->w);
    for (int i = 0; i < f->ax.nt; i++)
        sb_printf(b, "<path d=\"M%.2f %.2fV%.2f\"/>", FX(f, f->ax.tick[i]), f->y0, f->y0 + f->h);
    if (!f->ay.cat)
        for (int i = 0; i < f->ay.nt; i++)
            sb_printf(b, "<path d=\"M%.2f %.2fH%.2f\"/>", f->x0, FY(f, f->ay.tick[i]),
                      f->x0 + f->w);
    sb_put(b, "</g>\n");
}

static void draw_frame(sbuf *b, const panel *q, const frame *f, double ml)
{
    char lab[96];
    const double x0 = f->x0, y0 = f->y0;
    sb_printf(b, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"none\" "
                 "stroke=\"" C_AXIS "\" stroke-width=\"1\"/>\n",
              x0, y0, f->w, f->h);
    sb_put(b, "<g class=\"ticks\" stroke=\"" C_AXIS "\" stroke-width=\"1\">");
    for (int i = 0; i < f->ax.nt; i++)
        sb_printf(b, "<path d=\"M%.2f %.2fv5\"/>", FX(f, f->ax.tick[i]), y0 + f->h);
    for (int i = 0; i < f->ay.nt; i++)
        sb_printf(b, "<path d=\"M%.2f %.2fh-5\"/>", x0, FY(f, f->ay.tick[i]));
    for (int i = 0; i < f->ax.nm; i++)
        sb_printf(b, "<path d=\"M%.2f %.2fv3\"/>", FX(f, f->ax.minor[i]), y0 + f->h);
    for (int i = 0; i < f->ay.nm; i++)
        sb_printf(b, "<path d=\"M%.2f %.2fh-3\"/>", x0, FY(f, f->ay.minor[i]));
    sb_put(b, "</g>\n<g fill=\"" C_TEXT "\">\n");
    for (int i = 0; i < f->ax.nt; i++) {
        tick_label(&f->ax, f->ax.tick[i], lab, sizeof lab);
        text_at(b, FX(f, f->ax.tick[i]), y0 + f->h + 19, FS_TICK, "middle", NULL, lab);
    }
    for (int i = 0; i < f->ay.nt; i++) {
        if (f->ay.cat) snprintf(lab, sizeof lab, "%s", q->cat[i] ? q->cat[i] : "");
        else tick_label(&f->ay, f->ay.tick[i], lab, sizeof lab);
        text_at(b, x0 - 8, FY(f, f->ay.tick[i]) + 4, FS_TICK, "end", NULL, lab);
    }
    if (q->xlabel)
        text_at(b, x0 + f->w / 2, y0 + f->h + 42, FS_LABEL, "middle", NULL, q->xlabel);
    if (q->ylabel && !f->ay.cat) {
        char attr[96];
        const double lx = x0 - ml + 16, ly = y0 + f->h / 2;
        snprintf(attr, sizeof attr, " transform=\"rotate(-90 %.1f %.1f)\"", lx, ly);
        text_at(b, lx, ly, FS_LABEL, "middle", attr, q->ylabel);
    }
    if (q->title)
        text_at(b, x0, y0 - 10, FS_PANEL, "start", " font-weight=\"bold\"", q->title);
    if (q->note)
        text_at(b, x0 + 8, y0 + 18, FS_TICK, "start",
                " paint-order=\"stroke\" stroke=\"#ffffff\" stroke-width=\"4\" stroke-linejoin=\"round\"",
                q->note);
    sb_put(b, "</g>\n");
}

static void draw_colourbar(sbuf *b, const bem_plot *p, const frame *f, const series *s)
{
    double zmax = 0.0;
    for (size_t i = 0; i < s->n; i++)
        if (isfinite(s->z[i])) zmax = fmax(zmax, s->z[i]);
    const double x = f->x0 + f->w + 14, w = 12;
    sb_printf(b, "<g class=\"colourbar\"><rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" "
                 "fill=\"url(#%s-viridis)\" stroke=\"" C_AXIS "\" stroke-width=\"0.8\"/>\n",
              x, f->y0, w, f->h, p->id);
    axis a;
    if (s->zlog) {
        const double top = fmax(zmax, 10.0);
        axis_make(1.0, top, 1.0, top, 1, &a);
    } else {
        axis_make(0.0, zmax > 0 ? zmax : 1.0, 0.0, zmax > 0 ? zmax : 1.0, 0, &a);
    }
    char lab[64];
    for (int i = 0; i < a.nt; i++) {
        const double y = f->y0 + f->h - (s->zlog ? heat_frac(s, a.tick[i], zmax)
                                                 : a.tick[i] / a.hi) * f->h;
        sb_printf(b, "<path d=\"M%.2f %.2fh4\" stroke=\"" C_AXIS "\"/>", x + w, y);
        tick_label(&a, a.tick[i], lab, sizeof lab);
        text_at(b, x + w + 7, y + 4, FS_TICK, "start", " fill=\"" C_TEXT "\"", lab);
    }
    if (s->zlabel && s->zlabel[0]) {
        char attr[96];
        const double lx = x + w + 52, ly = f->y0 + f->h / 2;
        snprintf(attr, sizeof attr, " transform=\"rotate(90 %.1f %.1f)\" fill=\"" C_TEXT "\"", lx, ly);
        text_at(b, lx, ly, FS_LABEL, "middle", attr, s->zlabel);
    }
    sb_put(b, "</g>\n");
}

/* ---- legend ---- */

typedef struct {
    const series *s;
    double w;
} legend_entry;

static size_t legend_collect(const bem_plot *p, legend_entry *e, size_t max)
{
    size_t n = 0;
    for (int i = 0; i < p->np; i++)
        for (size_t k = 0; k < p->pn[i].ns; k++) {
            const series *s = &p->pn[i].s[k];
            if (s->st.no_legend || !s->name || !s->name[0]) continue;
            int seen = 0;
            for (size_t j = 0; j < n && !seen; j++) seen = strcmp(e[j].s->name, s->name) == 0;
            if (seen || n == max) continue;
            e[n].s = s;
            e[n].w = 30 + text_width(s->name, FS_LEGEND) + 20;
            n++;
        }
    return n;
}

/* Rows of the legend laid out within width; returns the number of rows. */
static int legend_rows(const legend_entry *e, size_t n, double width, int *row_of)
{
    int rows = n ? 1 : 0;
    double x = 0.0;
    for (size_t i = 0; i < n; i++) {
        if (x > 0.0 && x + e[i].w > width) {
            rows++;
            x = 0.0;
        }
        row_of[i] = rows - 1;
        x += e[i].w;
    }
    return rows;
}

static void legend_swatch(sbuf *b, const series *s, double x, double y)
{
    const char *col = palette[s->st.colour];
    switch (s->kind) {
    case S_BAND:
    case S_BARS:
    case S_HBARS:
        sb_printf(b, "<rect x=\"%.1f\" y=\"%.1f\" width=\"22\" height=\"11\" fill=\"%s\" "
                     "fill-opacity=\"%.2f\"/>",
                  x, y - 5.5, col,
                  s->kind == S_BAND ? (s->st.opacity > 0 ? s->st.opacity : 0.22) * 1.6 : 0.85);
        break;
    case S_POINTS:
    case S_ERR:
        marker(b, s->st.marker, x + 11, y, size_of(&s->st) + 0.5, col);
        break;
    default:
        sb_printf(b, "<path d=\"M%.1f %.1fh22\" stroke=\"%s\" stroke-width=\"%.2f\"%s/>", x, y,
                  col, width_of(&s->st), dash_attr(s->st.dash));
    }
}

/* ---- the figure ---- */

bem_status bem_plot_svg(const bem_plot *p, int standalone, char **out, size_t *len,
                        bem_error *err)
{
    if (bem_plot_status(p, err) != BEM_OK) return p->status;
    int bar = 0;
    for (int i = 0; i < p->np; i++) bar |= has_heat(&p->pn[i]);
    /* The left margin grows to the widest y tick label of any panel, so
     * that labels such as 0.0295 never run into the axis title. */
    double ml = p->ml;
    for (int i = 0; i < p->np; i++) {
        frame t;
        char lab[96];
        frame_make(&p->pn[i], 0.0, 0.0, p->pw, p->ph, &t);
        for (int k = 0; k < t.ay.nt; k++) {
            if (t.ay.cat) snprintf(lab, sizeof lab, "%s", p->pn[i].cat[k] ? p->pn[i].cat[k] : "");
            else tick_label(&t.ay, t.ay.tick[k], lab, sizeof lab);
            ml = fmax(ml, text_width(lab, FS_TICK) + (t.ay.cat ? 16.0 : 34.0));
        }
    }
    const double cw = ml + p->pw + (bar ? MR_BAR : MR), ch = MT + p->ph + MB;
    const double width = 2 * PAD + p->cols * cw;
    legend_entry le[64];
    int row_of[64];
    const size_t nl = legend_collect(p, le, 64);
    const int lrows = legend_rows(le, nl, width - 2 * PAD, row_of);
    const double top = PAD + (p->title ? TITLE_H : 0.0) + lrows * LEG_ROW + (lrows ? 6.0 : 0.0);
    const double height = top + p->rows * ch + PAD / 2;

    sbuf b = {0};
    if (standalone) sb_put(&b, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    sb_printf(&b, "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"%s\" class=\"bemfit-figure\" "
                  "width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" font-family=\"%s\" "
                  "role=\"img\" aria-labelledby=\"%s-title\">\n",
              p->id, width, height, width, height, FONT, p->id);
    sb_printf(&b, "<title id=\"%s-title\">", p->id);
    char plain_title[512];
    sb_esc(&b, plain(p->title ? p->title : p->id, plain_title, sizeof plain_title));
    sb_put(&b, "</title>\n<defs>\n");
    if (bar) {
        sb_printf(&b, "<linearGradient id=\"%s-viridis\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">", p->id);
        for (int k = 0; k < 9; k++)
            sb_printf(&b, "<stop offset=\"%.4f\" stop-color=\"#%02x%02x%02x\"/>", k / 8.0,
                      viridis[k][0], viridis[k][1], viridis[k][2]);
        sb_put(&b, "</linearGradient>\n");
    }
    frame fr[64];
    for (int i = 0; i < p->np; i++) {
        const double x0 = PAD + (i % p->cols) * cw + ml, y0 = top + (i / p->cols) * ch + MT;
        frame_make(&p->pn[i], x0, y0, p->pw, p->ph, &fr[i]);
        sb_printf(&b, "<clipPath id=\"%s-c%d\"><rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" "
                      "height=\"%.2f\"/></clipPath>\n",
                  p->id, i, x0, y0, p->pw, p->ph);
    }
    sb_put(&b, "</defs>\n");
    sb_printf(&b, "<rect width=\"%.0f\" height=\"%.0f\" fill=\"#ffffff\"/>\n", width, height);
    if (p->title)
        text_at(&b, PAD, PAD + 20, FS_TITLE, "start", " font-weight=\"bold\" fill=\"" C_TEXT "\"",
                p->title);
    if (nl) {
        double rw[64] = {0};
        for (size_t i = 0; i < nl; i++) rw[row_of[i]] += le[i].w;
        double x = 0.0;
        int row = -1;
        sb_put(&b, "<g class=\"legend\" fill=\"" C_TEXT "\">\n");
        for (size_t i = 0; i < nl; i++) {
            if (row_of[i] != row) {
                row = row_of[i];
                x = PAD + 0.5 * (width - 2 * PAD - rw[row]);
            }
            const double y = PAD + (p->title ? TITLE_H : 0.0) + row * LEG_ROW + 8;
            legend_swatch(&b, le[i].s, x, y);
            text_at(&b, x + 30, y + 4.5, FS_LEGEND, "start", NULL, le[i].s->name);
            x += le[i].w;
        }
        sb_put(&b, "</g>\n");
    }
    for (int i = 0; i < p->np; i++) {
        const panel *q = &p->pn[i];
        const frame *f = &fr[i];
        char clip[96];
        snprintf(clip, sizeof clip, "%s-c%d", p->id, i);
        sb_printf(&b, "<g class=\"panel\" data-panel=\"%d\">\n", i + 1);
        draw_grid(&b, f);
        for (int layer = 0; layer < S_NKIND; layer++) {
            if (layer == S_LINE)
                for (size_t k = 0; k < q->nr; k++)
                    draw_ref(&b, f, &q->r[k], clip,
                             f->x0 + (q->title ? text_width(q->title, FS_PANEL) : 0.0));
            for (size_t k = 0; k < q->ns; k++)
                if ((int)q->s[k].kind == layer) draw_series(&b, f, &q->s[k], clip);
        }
        draw_frame(&b, q, f, ml);
        for (size_t k = 0; k < q->ns; k++)
            if (q->s[k].kind == S_HEAT) {
                draw_colourbar(&b, p, f, &q->s[k]);
                break;
            }
        sb_put(&b, "</g>\n");
    }
    sb_put(&b, "</svg>\n");
    return sb_finish(&b, p->id, out, len, err);
}

/* ---- CSV ---- */

/* Shortest of %.15g..%.17g that reads back to the same double. */
static void csv_num(sbuf *b, double v)
{
    if (!isfinite(v)) return;
    char t[40];
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(t, sizeof t, "%.*g", prec, v);
        if (strtod(t, NULL) == v) break;
    }
    sb_put(b, t);
}

static void csv_text(sbuf *b, const char *text)
{
    char buf[512];
    if (!text) return;
    const char *s = plain(text, buf, sizeof buf);
    if (!strpbrk(s, ",\"\r\n") && s[0] != '#') {
        sb_put(b, s);
        return;
    }
    sb_put(b, "\"");
    for (; *s; s++) {
        if (*s == '"') sb_put(b, "\"");
        char c[2] = {*s, 0};
        sb_put(b, c);
    }
    sb_put(b, "\"");
}

/* One row; NAN fields are left empty. */
static void csv_row(sbuf *b, int pi, const panel *q, const series *s, const char *kind,
                    const double v[6])
{
    sb_printf(b, "%d,", pi + 1);
    csv_text(b, q->title);
    sb_put(b, ",");
    csv_text(b, s ? s->name : "");
    sb_printf(b, ",%s", kind);
    for (int k = 0; k < 6; k++) {
        sb_put(b, ",");
        if (!isnan(v[k])) csv_num(b, v[k]);
    }
    sb_put(b, "\n");
}

static void comment_line(sbuf *b, const char *what, const char *text)
{
    char buf[512];
    const char *s = text ? plain(text, buf, sizeof buf) : NULL;
    sb_printf(b, "# %s", what);
    for (; s && *s; s++)
        if (*s != '\n' && *s != '\r') {
            char c[2] = {*s, 0};
            sb_put(b, c);
        }
    sb_put(b, "\n");
}

bem_status bem_plot_csv(const bem_plot *p, char **out, size_t *len, bem_error *err)
{
    if (bem_plot_status(p, err) != BEM_OK) return p->status;
    sbuf b = {0};
    const double N = (double)NAN;
    sb_printf(&b, "# figure %s: ", p->id);
    comment_line(&b, "", p->title);
    for (int i = 0; i < p->np; i++) {
        const panel *q = &p->pn[i];
        char what[64];
        snprintf(what, sizeof what, "panel %d: ", i + 1);
        comment_line(&b, what, q->title);
        comment_line(&b, "  x: ", q->xlabel);
        comment_line(&b, "  y: ", q->ylabel);
    }
    sb_put(&b, "panel,panel_title,series,kind,x,x2,y,y_lo,y_hi,z\n");
    for (int i = 0; i < p->np; i++) {
        const panel *q = &p->pn[i];
        for (size_t k = 0; k < q->ns; k++) {
            const series *s = &q->s[k];
            const char *kn = kind_name[s->kind];
            for (size_t j = 0; j < s->n; j++) {
                double v[6] = {N, N, N, N, N, N};
                switch (s->kind) {
                case S_LINE:
                case S_POINTS:
                    v[0] = s->x[j];
                    v[2] = s->y[j];
                    break;
                case S_BAND:
                    v[0] = s->x[j];
                    v[3] = s->lo[j];
                    v[4] = s->hi[j];
                    break;
                case S_ERR:
                    v[0] = s->x[j];
                    v[2] = s->y[j];
                    v[3] = s->lo[j];
                    v[4] = s->hi[j];
                    break;
                case S_BARS:
                    v[0] = s->x[j];
                    v[1] = s->x[j + 1];
                    v[2] = s->y[j];
                    break;
                case S_HBARS:
                    v[0] = s->x[j];
                    break;
                case S_HEAT: {
                    const size_t ix = j % s->nx, iy = j / s->nx;
                    v[0] = s->x[ix];
                    v[1] = s->x[ix + 1];
                    v[3] = s->y[iy];
                    v[4] = s->y[iy + 1];
                    v[5] = s->z[j];
                    break;
                }
                default:
                    break;
                }
                if (s->kind == S_HBARS) {
                    /* The category name stands in the y column. */
                    sb_printf(&b, "%d,", i + 1);
                    csv_text(&b, q->title);
                    sb_put(&b, ",");
                    csv_text(&b, s->name);
                    sb_put(&b, ",hbar,");
                    csv_num(&b, v[0]);
                    sb_put(&b, ",,");
                    csv_text(&b, j < q->ncat ? q->cat[j] : "");
                    sb_put(&b, ",,,\n");
                } else {
                    csv_row(&b, i, q, s, kn, v);
                }
            }
        }
        for (size_t k = 0; k < q->nr; k++) {
            const refline *r = &q->r[k];
            double v[6] = {N, N, N, N, N, N};
            if (r->kind == BEM_REF_X) v[0] = r->v;
            else if (r->kind == BEM_REF_Y) v[2] = r->v;
            series lab = {0};
            lab.name = r->label;
            csv_row(&b, i, q, &lab,
                    r->kind == BEM_REF_X ? "ref_x" : r->kind == BEM_REF_Y ? "ref_y" : "ref_diagonal",
                    v);
        }
    }
    return sb_finish(&b, p->id, out, len, err);
}

/* ---- histograms ---- */

static int cmp_d(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The range of the finite values of one or two arrays. */
static int robust_range(size_t n, const double *x, const double *y, size_t stride, double *lo,
                        double *hi)
{
    double *v = malloc((y ? 2 : 1) * (n ? n : 1) * sizeof *v);
    if (!v) return -1;
    size_t m = 0;
    for (size_t i = 0; i < n; i++) {
        if (isfinite(x[i * stride])) v[m++] = x[i * stride];
        if (y && isfinite(y[i * stride])) v[m++] = y[i * stride];
    }
    if (m == 0) {
        free(v);
        return 0;
    }
    qsort(v, m, sizeof *v, cmp_d);
    const size_t a = (size_t)floor(0.005 * (double)(m - 1)), b = (size_t)ceil(0.995 * (double)(m - 1));
    *lo = v[0];
    *hi = v[m - 1];
    /* The 0.5 and 99.5 percentiles instead, when a few outliers would
     * otherwise stretch the axis to more than twice the bulk's width. */
    if (*hi - *lo > 2.0 * (v[b] - v[a]) && v[b] > v[a]) {
        *lo = v[a];
        *hi = v[b];
    }
    free(v);
    return 1;
}

/* Edges at multiples of a 1-2-5 width covering lo..hi in about `bins` bins. */
static size_t nice_edges(double lo, double hi, size_t bins, double *e0, double *w)
{
    if (!(hi > lo)) {
        const double d = fabs(lo) > 0.0 ? 0.05 * fabs(lo) : 0.5;
        lo -= d;
        hi += d;
    }
    *w = nice_step((hi - lo) / (double)bins);
    *e0 = floor(lo / *w) * *w;
    size_t n = (size_t)ceil((hi - *e0) / *w - 1e-9);
    return n ? n : 1;
}

static size_t auto_bins(size_t n, size_t lo, size_t hi)
{
    size_t b = (size_t)lround(2.0 * cbrt((double)n));
    return b < lo ? lo : b > hi ? hi : b;
}

void bem_hist_free(bem_hist *h)
{
    if (!h) return;
    free(h->edges);
    free(h->count);
    memset(h, 0, sizeof *h);
}

bem_status bem_hist_make(size_t n, const double *x, size_t stride, double lo, double hi,
                         size_t bins, bem_hist *h, bem_error *err)
{
    memset(h, 0, sizeof *h);
    if (isnan(lo) || isnan(hi)) {
        double a = 0.0, b = 1.0;
        int r = robust_range(n, x, NULL, stride, &a, &b);
        if (r < 0) return bem_error_set(err, BEM_ERR_NOMEM, "histogram: out of memory");
        if (isnan(lo)) lo = a;
        if (isnan(hi)) hi = b;
    }
    if (!bins) bins = auto_bins(n, 10, 60);
    double e0, w;
    const size_t nb = nice_edges(lo, hi, bins, &e0, &w);
    h->n = nb;
    h->edges = malloc((nb + 1) * sizeof *h->edges);
    h->count = calloc(nb, sizeof *h->count);
    if (!h->edges || !h->count) {
        bem_hist_free(h);
        return bem_error_set(err, BEM_ERR_NOMEM, "histogram: out of memory");
    }
    for (size_t k = 0; k <= nb; k++) h->edges[k] = e0 + (double)k * w;
    for (size_t i = 0; i < n; i++) {
        const double v = x[i * stride];
        if (!isfinite(v)) continue;
        const double u = (v - e0) / w;
        if (u < 0.0 || u > (double)nb) {
            h->outside++;
            continue;
        }
        size_t k = (size_t)u;
        if (k >= nb) k = nb - 1;
        h->count[k] += 1.0;
    }
    return BEM_OK;
}

void bem_hist2_free(bem_hist2 *h)
{
    if (!h) return;
    free(h->xedges);
    free(h->yedges);
    free(h->z);
    memset(h, 0, sizeof *h);
}

bem_status bem_hist2_make(size_t n, const double *x, const double *y, size_t stride,
                          size_t bins, bem_hist2 *h, bem_error *err)
{
    memset(h, 0, sizeof *h);
    double lo = 0.0, hi = 1.0;
    if (robust_range(n, x, y, stride, &lo, &hi) < 0)
        return bem_error_set(err, BEM_ERR_NOMEM, "histogram: out of memory");
    /* Finer than in one dimension: the cells of a 2-D histogram hold the
     * same data spread over a plane. */
    if (!bins) {
        const size_t b = (size_t)lround(3.0 * cbrt((double)n));
        bins = b < 15 ? 15 : b > 60 ? 60 : b;
    }
    double e0, w;
    const size_t nb = nice_edges(lo, hi, bins, &e0, &w);
    h->nx = h->ny = nb;
    h->xedges = malloc((nb + 1) * sizeof *h->xedges);
    h->yedges = malloc((nb + 1) * sizeof *h->yedges);
    h->z = calloc(nb * nb, sizeof *h->z);
    if (!h->xedges || !h->yedges || !h->z) {
        bem_hist2_free(h);
        return bem_error_set(err, BEM_ERR_NOMEM, "histogram: out of memory");
    }
    for (size_t k = 0; k <= nb; k++) h->xedges[k] = h->yedges[k] = e0 + (double)k * w;
    for (size_t i = 0; i < n; i++) {
        const double u = (x[i * stride] - e0) / w, v = (y[i * stride] - e0) / w;
        if (!(u >= 0.0 && u <= (double)nb && v >= 0.0 && v <= (double)nb)) continue;
        size_t a = (size_t)u, c = (size_t)v;
        if (a >= nb) a = nb - 1;
        if (c >= nb) c = nb - 1;
        h->z[c * nb + a] += 1.0;
    }
    return BEM_OK;
}
