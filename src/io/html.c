#include "granseg/html.h"

#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "granseg/atomic_file.h"

/* The page is built in memory and written at the end only when its bytes differ from the file
   already there: writing a directory's pages again touches no file (nor the directory) whose
   page is unchanged. */
struct gs_html {
    char *path;
    char *text;
    size_t size;
    FILE *out;
};

/* The whole style: system fonts (nothing to fetch), a readable measure, images never wider than
   the page, tables with rules and right-aligned numbers. */
static const char style[] =
    "body{font-family:system-ui,sans-serif;max-width:72rem;margin:1.5rem auto;padding:0 1rem;"
    "color:#1d1d1f;background:#fff;line-height:1.45}\n"
    "h1{font-size:1.6rem;margin-bottom:.3rem}h2{font-size:1.25rem;margin-top:2rem}\n"
    "img,video{max-width:100%;height:auto;border:1px solid #ccc}\n"
    "figure{margin:1rem 0}figcaption{color:#444;font-size:.95rem}\n"
    "table{border-collapse:collapse;margin:.8rem 0;font-size:.92rem}\n"
    "caption{text-align:left;font-weight:600;padding:.3rem 0}\n"
    "th,td{border:1px solid #bbb;padding:.25rem .55rem;text-align:left;vertical-align:top}\n"
    "th{background:#eef1f5}td.n{text-align:right;font-variant-numeric:tabular-nums}\n"
    ".cards{display:flex;flex-wrap:wrap;gap:1rem}\n"
    ".card{width:21rem;border:1px solid #ccc;padding:.6rem;border-radius:4px}\n"
    ".card img{width:100%}\n"
    ".reproduced{color:#05610e;font-weight:600}.differs{color:#9a3b00;font-weight:600}\n"
    "code,pre{font-family:ui-monospace,monospace;font-size:.88rem}\n"
    "pre{background:#f6f7f9;padding:.6rem;overflow-x:auto}\n"
    "nav{font-size:.95rem;margin-bottom:.8rem}\n";

void gs_html_escape(FILE *out, const char *text)
{
    for (const char *c = text; *c; c++) {
        switch (*c) {
        case '&':
            fputs("&amp;", out);
            break;
        case '<':
            fputs("&lt;", out);
            break;
        case '>':
            fputs("&gt;", out);
            break;
        case '"':
            fputs("&quot;", out);
            break;
        case '\'':
            fputs("&#39;", out);
            break;
        default:
            fputc(*c, out);
        }
    }
}

void gs_html_encode_href(FILE *out, const char *href)
{
    for (const unsigned char *c = (const unsigned char *)href; *c; c++) {
        if ((*c >= 'A' && *c <= 'Z') || (*c >= 'a' && *c <= 'z') || (*c >= '0' && *c <= '9') ||
            strchr("-._~/#", *c))
            fputc(*c, out);
        else
            fprintf(out, "%%%02X", *c);
    }
}

gs_status gs_html_open(const char *path, const char *title, gs_html **out)
{
    *out = NULL;
    gs_html *page = calloc(1, sizeof *page);
    if (page && !(page->path = strdup(path)))
        free(page), page = NULL;
    if (page && !(page->out = open_memstream(&page->text, &page->size)))
        free(page->path), free(page), page = NULL;
    if (!page)
        return gs_error(GS_ERR_NOMEM, "cannot allocate the page %s", path);
    fputs("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
          "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>",
          page->out);
    gs_html_escape(page->out, title);
    fprintf(page->out, "</title>\n<style>\n%s</style>\n</head>\n<body>\n", style);
    *out = page;
    return GS_OK;
}

/* Whether `path` holds exactly these bytes. */
static int same_file(const char *path, const char *text, size_t size)
{
    FILE *in = fopen(path, "rb");
    if (!in)
        return 0;
    int same = 1;
    char buf[8192];
    size_t at = 0, got;
    while (same && (got = fread(buf, 1, sizeof buf, in)) > 0) {
        same = at + got <= size && memcmp(buf, text + at, got) == 0;
        at += got;
    }
    same = same && !ferror(in) && at == size;
    fclose(in);
    return same;
}

gs_status gs_html_close(gs_html *page)
{
    fputs("</body>\n</html>\n", page->out);
    gs_status s = GS_OK;
    if (fclose(page->out) != 0)
        s = gs_error(GS_ERR_NOMEM, "cannot build the page %s", page->path);
    else if (!same_file(page->path, page->text, page->size))
        s = gs_write_file_atomic(page->path, page->text, page->size);
    free(page->text);
    free(page->path);
    free(page);
    return s;
}

void gs_html_abort(gs_html *page)
{
    if (!page)
        return;
    fclose(page->out);
    free(page->text);
    free(page->path);
    free(page);
}

void gs_html_raw(gs_html *page, const char *markup)
{
    fputs(markup, page->out);
}

void gs_html_text(gs_html *page, const char *text)
{
    gs_html_escape(page->out, text);
}

void gs_html_textf(gs_html *page, const char *fmt, ...)
{
    char *text = NULL;
    va_list ap;
    va_start(ap, fmt);
    int n = vasprintf(&text, fmt, ap);
    va_end(ap);
    if (n >= 0) {
        gs_html_escape(page->out, text);
        free(text);
    }
}

void gs_html_heading(gs_html *page, int level, const char *id, const char *text)
{
    fprintf(page->out, "<h%d", level);
    if (id) {
        fputs(" id=\"", page->out);
        gs_html_escape(page->out, id);
        fputc('"', page->out);
    }
    fputc('>', page->out);
    gs_html_escape(page->out, text);
    fprintf(page->out, "</h%d>\n", level);
}

void gs_html_paragraph(gs_html *page, const char *text)
{
    fputs("<p>", page->out);
    gs_html_escape(page->out, text);
    fputs("</p>\n", page->out);
}

void gs_html_link(gs_html *page, const char *href, const char *text)
{
    fputs("<a href=\"", page->out);
    gs_html_encode_href(page->out, href);
    fputs("\">", page->out);
    gs_html_escape(page->out, text);
    fputs("</a>", page->out);
}

void gs_html_image(gs_html *page, const char *src, const char *alt, int width, const char *link,
                   const char *caption)
{
    fputs("<figure>", page->out);
    if (link) {
        fputs("<a href=\"", page->out);
        gs_html_encode_href(page->out, link);
        fputs("\">", page->out);
    }
    fputs("<img src=\"", page->out);
    gs_html_encode_href(page->out, src);
    fputs("\" alt=\"", page->out);
    gs_html_escape(page->out, alt);
    fputc('"', page->out);
    if (width > 0)
        fprintf(page->out, " style=\"width:%dpx\"", width);
    fputc('>', page->out);
    if (link)
        fputs("</a>", page->out);
    if (caption) {
        fputs("<figcaption>", page->out);
        gs_html_escape(page->out, caption);
        fputs("</figcaption>", page->out);
    }
    fputs("</figure>\n", page->out);
}

void gs_html_video(gs_html *page, const char *src, const char *type, const char *alt)
{
    fputs("<figure><video controls preload=\"auto\" muted aria-label=\"", page->out);
    gs_html_escape(page->out, alt);
    fputs("\"><source src=\"", page->out);
    gs_html_encode_href(page->out, src);
    fputs("\" type=\"", page->out);
    gs_html_escape(page->out, type);
    fputs("\"></video><figcaption>", page->out);
    gs_html_escape(page->out, alt);
    fputs(" (", page->out);
    gs_html_link(page, src, src);
    fputs(")</figcaption></figure>\n", page->out);
}

void gs_html_table_open(gs_html *page, const char *caption, const char *const *headers, size_t n)
{
    fputs("<table>\n", page->out);
    if (caption) {
        fputs("<caption>", page->out);
        gs_html_escape(page->out, caption);
        fputs("</caption>\n", page->out);
    }
    fputs("<thead><tr>", page->out);
    for (size_t i = 0; i < n; i++) {
        fputs("<th scope=\"col\">", page->out);
        gs_html_escape(page->out, headers[i]);
        fputs("</th>", page->out);
    }
    fputs("</tr></thead>\n<tbody>\n", page->out);
}

/* A cell that reads as a number ("0.621", "-1.5e-3", "+2 %") is right-aligned. */
static int is_number(const char *s)
{
    char *end;
    if (!*s)
        return 0;
    strtod(s, &end);
    return end != s && (*end == '\0' || strcmp(end, " %") == 0 || strcmp(end, " s") == 0);
}

void gs_html_table_row(gs_html *page, const char *const *cells, const char *const *links, size_t n)
{
    fputs("<tr>", page->out);
    for (size_t i = 0; i < n; i++) {
        const char *cell = cells[i] ? cells[i] : "";
        fputs(is_number(cell) ? "<td class=\"n\">" : "<td>", page->out);
        if (links && links[i])
            gs_html_link(page, links[i], cell);
        else
            gs_html_escape(page->out, cell);
        fputs("</td>", page->out);
    }
    fputs("</tr>\n", page->out);
}

void gs_html_table_close(gs_html *page)
{
    fputs("</tbody>\n</table>\n", page->out);
}
