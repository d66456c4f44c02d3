/* The numbers of a figure as CSV (bem_plot_csv): one row per point drawn. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bemfit/core/numbers.h"
#include "plot_internal.h"

/* ---- CSV ---- */

/* A number as every bemfit output writes it (core/numbers); no value for a
 * gap. */
static void csv_num(sbuf *b, double v)
{
    if (!isfinite(v)) return;
    char t[BEM_NUMBER_MAX];
    bem_format_double(v, t);
    bem_pl_sb_put(b, t);
}

static void csv_text(sbuf *b, const char *text)
{
    char buf[512];
    if (!text) return;
    const char *s = bem_pl_plain(text, buf, sizeof buf);
    if (!strpbrk(s, ",\"\r\n") && s[0] != '#') {
        bem_pl_sb_put(b, s);
        return;
    }
    bem_pl_sb_put(b, "\"");
    for (; *s; s++) {
        if (*s == '"') bem_pl_sb_put(b, "\"");
        char c[2] = {*s, 0};
        bem_pl_sb_put(b, c);
    }
    bem_pl_sb_put(b, "\"");
}

/* The frame column of an animation (bem_plot_animate): the row's frame, or
 * empty for what is shown always; nothing for a still figure. */
static void csv_frame(sbuf *b, const bem_plot *p, const series *s)
{
    if (!p->frames) return;
    bem_pl_sb_put(b, ",");
    if (s && s->st.frame > 0) bem_pl_sb_printf(b, "%d", s->st.frame);
}

/* One row; NAN fields are left empty. */
static void csv_row(sbuf *b, const bem_plot *p, int pi, const panel *q, const series *s,
                    const char *kind, const double v[6])
{
    bem_pl_sb_printf(b, "%d,", pi + 1);
    csv_text(b, q->title);
    bem_pl_sb_put(b, ",");
    csv_text(b, s ? s->name : "");
    bem_pl_sb_printf(b, ",%s", kind);
    for (int k = 0; k < 6; k++) {
        bem_pl_sb_put(b, ",");
        if (!isnan(v[k])) csv_num(b, v[k]);
    }
    csv_frame(b, p, s);
    bem_pl_sb_put(b, "\n");
}

static void comment_line(sbuf *b, const char *what, const char *text)
{
    char buf[512];
    const char *s = text ? bem_pl_plain(text, buf, sizeof buf) : NULL;
    bem_pl_sb_printf(b, "# %s", what);
    for (; s && *s; s++)
        if (*s != '\n' && *s != '\r') {
            char c[2] = {*s, 0};
            bem_pl_sb_put(b, c);
        }
    bem_pl_sb_put(b, "\n");
}

bem_status bem_plot_csv(const bem_plot *p, char **out, size_t *len, bem_error *err)
{
    if (bem_plot_status(p, err) != BEM_OK) return p->status;
    sbuf b = {0};
    const double N = (double)NAN;
    bem_pl_sb_printf(&b, "# figure %s: ", p->id);
    comment_line(&b, "", p->title);
    for (int i = 0; i < p->np; i++) {
        const panel *q = &p->pn[i];
        char what[64];
        snprintf(what, sizeof what, "panel %d: ", i + 1);
        comment_line(&b, what, q->title);
        comment_line(&b, "  x: ", q->xlabel);
        comment_line(&b, "  y: ", q->ylabel);
        /* The drawn ranges, so that scripts can redraw at the same scale. */
        frame f;
        bem_pl_label note, lab[BEM_PL_MAX_REFS];
        bem_pl_layout(q, 0.0, 0.0, p->pw, p->ph, &f, &note, lab);
        if (!q->ncat) {
            bem_pl_sb_put(&b, "#   axes: x ");
            csv_num(&b, f.ax.lo);
            bem_pl_sb_put(&b, " to ");
            csv_num(&b, f.ax.hi);
            bem_pl_sb_put(&b, ", y ");
            csv_num(&b, f.ay.lo);
            bem_pl_sb_put(&b, " to ");
            csv_num(&b, f.ay.hi);
            bem_pl_sb_printf(&b, ", plot area %.0f x %.0f px\n", p->pw, p->ph);
        }
    }
    bem_pl_sb_put(&b, p->frames ? "panel,panel_title,series,kind,x,x2,y,y_lo,y_hi,z,frame\n"
                                : "panel,panel_title,series,kind,x,x2,y,y_lo,y_hi,z\n");
    for (int i = 0; i < p->np; i++) {
        const panel *q = &p->pn[i];
        for (size_t k = 0; k < q->ns; k++) {
            const series *s = &q->s[k];
            const char *kn = bem_pl_kind_name[s->kind];
            for (size_t j = 0; j < s->n; j++) {
                double v[6] = {N, N, N, N, N, N};
                switch (s->kind) {
                case S_LINE:
                case S_POINTS:
                case S_ERR:
                case S_ARROW:
                    v[0] = s->x[j];
                    v[2] = s->y[j];
                    /* error bars: y_lo, y_hi; arrows: the vector as x2, z */
                    if (s->kind == S_ERR) v[3] = s->lo[j], v[4] = s->hi[j];
                    if (s->kind == S_ARROW) v[1] = s->lo[j], v[5] = s->hi[j];
                    break;
                case S_BAND:
                    v[0] = s->x[j];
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
                    bem_pl_sb_printf(&b, "%d,", i + 1);
                    csv_text(&b, q->title);
                    bem_pl_sb_put(&b, ",");
                    csv_text(&b, s->name);
                    bem_pl_sb_put(&b, ",hbar,");
                    csv_num(&b, v[0]);
                    bem_pl_sb_put(&b, ",,");
                    csv_text(&b, j < q->ncat ? q->cat[j] : "");
                    bem_pl_sb_put(&b, ",,,");
                    csv_frame(&b, p, s);
                    bem_pl_sb_put(&b, "\n");
                } else {
                    csv_row(&b, p, i, q, s, kn, v);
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
            csv_row(&b, p, i, q, &lab,
                    r->kind == BEM_REF_X ? "ref_x" : r->kind == BEM_REF_Y ? "ref_y" : "ref_diagonal",
                    v);
        }
    }
    return bem_pl_sb_finish(&b, p->id, out, len, err);
}
