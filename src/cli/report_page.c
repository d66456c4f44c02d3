/* The HTML pieces of `bemfit report`'s page (report.h): its style sheet,
 * escaping, inlined figures, numbers, sections, notes and cards. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "report.h"

const char report_css[] =
    ":root{--ink:#1c2430;--muted:#5a6577;--line:#e2e6ed;--accent:#0072B2;--bg:#f3f5f8}\n"
    "*{box-sizing:border-box}\n"
    "body{margin:0;background:var(--bg);color:var(--ink);font:15px/1.55 -apple-system,"
    "'Segoe UI',Helvetica,Arial,'Liberation Sans',sans-serif}\n"
    "header{background:linear-gradient(115deg,#09324d 0%,#0b5f8f 60%,#0a7bb5 100%);color:#fff;"
    "padding:30px 0 64px}\n"
    ".wrap{max-width:1240px;margin:0 auto;padding:0 28px}\n"
    "header h1{margin:0 0 4px;font-size:27px;font-weight:650;letter-spacing:-.01em}\n"
    "header p{margin:0;opacity:.88;font-size:14.5px}\n"
    "header code{background:rgba(255,255,255,.14);padding:1px 6px;border-radius:4px}\n"
    ".cards{display:grid;grid-template-columns:repeat(4,1fr);gap:14px;margin:-44px 0 22px}\n"
    ".card{background:#fff;border-radius:10px;padding:13px 16px 12px;"
    "box-shadow:0 1px 2px rgba(16,24,40,.06),0 2px 8px rgba(16,24,40,.06)}\n"
    ".card .k{font-size:12.5px;color:var(--muted);font-weight:600}\n"
    ".card .v{font-size:23px;font-weight:650;font-variant-numeric:tabular-nums;margin:2px 0 1px;"
    "white-space:nowrap}\n"
    ".card .v small{font-size:15px;font-weight:500;color:var(--muted)}\n"
    ".card .r{font-size:12.5px;color:var(--muted)}\n"
    ".card.wide{grid-column:span 2}\n"
    ".axes{display:flex;gap:18px}\n"
    ".axes div{flex:1}\n"
    ".bar{height:6px;background:var(--line);border-radius:3px;margin-top:5px;overflow:hidden}\n"
    ".bar i{display:block;height:100%;background:var(--accent)}\n"
    "nav{font-size:13.5px;margin:0 0 18px;color:var(--muted)}\n"
    "nav a{color:var(--accent);text-decoration:none;margin-right:14px;white-space:nowrap}\n"
    "section{background:#fff;border-radius:10px;padding:20px 26px 14px;margin:0 0 20px;"
    "box-shadow:0 1px 2px rgba(16,24,40,.06),0 2px 8px rgba(16,24,40,.05)}\n"
    "h2{font-size:19px;margin:0 0 2px;letter-spacing:-.005em}\n"
    "h2 .n{color:var(--accent);margin-right:6px}\n"
    "p.lead{color:var(--muted);margin:0 0 12px;max-width:980px}\n"
    "figure{margin:14px 0 18px}\n"
    "figure svg{max-width:100%;height:auto;display:block}\n"
    "figcaption{font-size:13.5px;color:var(--muted);margin-top:4px;max-width:1060px}\n"
    "figcaption b{color:var(--ink)}\n"
    "table{border-collapse:collapse;font-variant-numeric:tabular-nums;font-size:13.5px;"
    "margin:6px 0 14px}\n"
    "th,td{padding:5px 11px;text-align:right;border-bottom:1px solid var(--line);"
    "white-space:nowrap}\n"
    "thead th{white-space:normal;vertical-align:bottom}\n"
    ".tw{overflow-x:auto;max-width:100%}\n"
    "@media (max-width:1000px){.cards{grid-template-columns:repeat(2,1fr)}"
    ".card .v{white-space:normal}th,td{padding:5px 7px}}\n"
    "th:first-child,td:first-child{text-align:left}\n"
    "thead th{color:var(--muted);font-weight:600;border-bottom:2px solid var(--line)}\n"
    "tr.best td{background:#eef6fb}\n"
    "td.na{color:#9aa3b2;text-align:left}\n"
    ".note{font-size:13.5px;background:#fff8e6;border-left:3px solid #E69F00;padding:8px 12px;"
    "margin:10px 0;border-radius:0 6px 6px 0}\n"
    ".eq{font-family:'DejaVu Serif',Georgia,serif;font-size:15.5px;margin:6px 0 10px}\n"
    "footer{color:var(--muted);font-size:12.5px;padding:6px 0 40px}\n"
    "footer code{font-size:12px}\n";

void esc(FILE *fp, const char *s)
{
    for (; s && *s; s++) {
        switch (*s) {
        case '&': fputs("&amp;", fp); break;
        case '<': fputs("&lt;", fp); break;
        case '>': fputs("&gt;", fp); break;
        case '"': fputs("&quot;", fp); break;
        default: fputc(*s, fp);
        }
    }
}

void figure(report_page *pg, bem_plot *p, const char *caption)
{
    char *svg = NULL;
    bem_error err = {0};
    if (!p) {
        cli_msg(pg->cmd, "out of memory for a figure");
        pg->ok = 0;
        return;
    }
    if (bem_plot_svg(p, 0, &svg, NULL, &err) != BEM_OK) {
        cli_fail(pg->cmd, &err);
        pg->ok = 0;
        bem_plot_free(p);
        return;
    }
    pg->fig++;
    fprintf(pg->fp, "<figure id=\"fig-%s\">\n%s<figcaption><b>Figure %d.</b> %s "
                    "<a href=\"%s.svg\">SVG</a> \xc2\xb7 <a href=\"%s.csv\">data</a></figcaption>\n"
                    "</figure>\n",
            bem_plot_id(p), svg, pg->fig, caption, bem_plot_id(p), bem_plot_id(p));
    free(svg);
    if (!cli_write_figure(pg->cmd, pg->dir, p)) pg->ok = 0;
}

const char *fx(char buf[48], double v, int prec, const char *unit)
{
    if (!isfinite(v)) snprintf(buf, 48, "\xe2\x80\x93");
    else snprintf(buf, 48, "%.*f%s", prec, v, unit);
    return buf;
}

void section(report_page *pg, const char *id, int n, const char *title, const char *lead)
{
    fprintf(pg->fp, "<section id=\"%s\">\n<h2><span class=\"n\">%d</span>%s</h2>\n", id, n, title);
    if (lead) fprintf(pg->fp, "<p class=\"lead\">%s</p>\n", lead);
}

void unavailable(report_page *pg, const char *what)
{
    fprintf(pg->fp, "<p class=\"note\">%s</p>\n", what);
}

void card(FILE *fp, const char *key, const char *value, const char *ref, int wide)
{
    fprintf(fp, "<div class=\"card%s\"><div class=\"k\">%s</div><div class=\"v\">%s</div>"
                "<div class=\"r\">%s</div></div>\n",
            wide ? " wide" : "", key, value, ref ? ref : "");
}
