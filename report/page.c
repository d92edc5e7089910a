/* page.c — the two documents of a report written side by side: index.html (one file,
 * inline CSS, every PNG embedded as a base64 data: URI, nothing fetched from anywhere) and
 * report.md (the same headings, paragraphs and tables, PNGs referenced as files of DIR). */
#include "internal.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

static void html_add(rp_ctx *c, const char *s, size_t n)
{
    if (c->html_len + n + 1 > c->html_cap) {
        size_t cap = c->html_cap ? c->html_cap : 1 << 16;
        while (cap < c->html_len + n + 1)
            cap *= 2;
        char *p = realloc(c->html, cap);
        if (!p) {
            c->html_oom = 1; /* rp_page_close reports it */
            return;
        }
        c->html = p;
        c->html_cap = cap;
    }
    memcpy(c->html + c->html_len, s, n);
    c->html_len += n;
    c->html[c->html_len] = 0;
}

static void html_str(rp_ctx *c, const char *s)
{
    html_add(c, s, strlen(s));
}

static void html_esc(rp_ctx *c, const char *s)
{
    for (; *s; s++) {
        if (*s == '<')
            html_str(c, "&lt;");
        else if (*s == '>')
            html_str(c, "&gt;");
        else if (*s == '&')
            html_str(c, "&amp;");
        else if (*s == '"')
            html_str(c, "&quot;");
        else
            html_add(c, s, 1);
    }
}

int rp_page_open(rp_ctx *c, gn_err *e)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/report.md", c->r->out_dir);
    if (!(c->md = fopen(path, "w")))
        return gn_err_set(e, GN_EIO, "%s: cannot create", path);
    html_str(c, "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
                "<title>gonio report</title>\n<style>\n"
                "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;"
                "color:#222}\n"
                "table{border-collapse:collapse;margin:1em 0}\n"
                "td,th{border:1px solid #bbb;padding:4px 8px;text-align:right}\n"
                "th{background:#eee}td:first-child,th:first-child,td:nth-child(2),th:nth-child(2){text-align:left}\n"
                "img{max-width:100%;border:1px solid #ddd;margin:0.5em 0}\n"
                "</style></head><body>\n");
    return 0;
}

void rp_heading(rp_ctx *c, int level, const char *text)
{
    char tag[16];
    snprintf(tag, sizeof tag, "<h%d>", level);
    html_str(c, tag);
    html_esc(c, text);
    snprintf(tag, sizeof tag, "</h%d>\n", level);
    html_str(c, tag);
    fprintf(c->md, "\n%.*s %s\n\n", level, "######", text);
}

void rp_para(rp_ctx *c, const char *fmt, ...)
{
    char buf[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    html_str(c, "<p>");
    html_esc(c, buf);
    html_str(c, "</p>\n");
    fprintf(c->md, "%s\n\n", buf);
}

void rp_table(rp_ctx *c, int ncols, int nrows, const char *const *cells)
{
    html_str(c, "<table>\n");
    for (int r = 0; r <= nrows; r++) {
        html_str(c, "<tr>");
        fputs("|", c->md);
        for (int k = 0; k < ncols; k++) {
            html_str(c, r == 0 ? "<th>" : "<td>");
            html_esc(c, cells[r * ncols + k]);
            html_str(c, r == 0 ? "</th>" : "</td>");
            fprintf(c->md, " %s |", cells[r * ncols + k]);
        }
        html_str(c, "</tr>\n");
        fputs("\n", c->md);
        if (r == 0) {
            fputs("|", c->md);
            for (int k = 0; k < ncols; k++)
                fputs(k < 2 ? "---|" : "---:|", c->md);
            fputs("\n", c->md);
        }
    }
    html_str(c, "</table>\n");
    fputs("\n", c->md);
}

int rp_image(rp_ctx *c, const char *name, const char *alt, gn_err *e)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", c->r->out_dir, name);
    FILE *f = fopen(path, "rb");
    if (!f)
        return gn_err_set(e, GN_EIO, "%s: cannot read back", path);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *buf = n > 0 ? malloc((size_t)n) : NULL;
    size_t got = buf ? fread(buf, 1, (size_t)n, f) : 0;
    fclose(f);
    char *b64 = buf && got == (size_t)n ? rp_base64(buf, got) : NULL;
    free(buf);
    if (!b64)
        return gn_err_set(e, GN_EIO, "%s: cannot read back", path);
    html_str(c, "<div><img alt=\"");
    html_esc(c, alt);
    html_str(c, "\" src=\"data:image/png;base64,");
    html_str(c, b64);
    html_str(c, "\"></div>\n");
    free(b64);
    fprintf(c->md, "![%s](%s)\n\n", alt, name);
    return 0;
}

int rp_page_close(rp_ctx *c, gn_err *e)
{
    html_str(c, "</body></html>\n");
    int rc = 0;
    if (c->md && fclose(c->md) != 0)
        rc = gn_err_set(e, GN_EIO, "%s/report.md: write failed", c->r->out_dir);
    c->md = NULL;
    char path[4200];
    snprintf(path, sizeof path, "%s/index.html", c->r->out_dir);
    if (!c->html || c->html_oom)
        return rc ? rc : gn_err_set(e, GN_ENOMEM, "%s: out of memory", path);
    FILE *f = fopen(path, "w");
    if (!f)
        return rc ? rc : gn_err_set(e, GN_EIO, "%s: cannot create", path);
    if ((fwrite(c->html, 1, c->html_len, f) != c->html_len) | (fclose(f) != 0))
        rc = rc ? rc : gn_err_set(e, GN_EIO, "%s: write failed", path);
    return rc;
}
