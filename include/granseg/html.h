/// Static HTML pages: a page written whole or not at all (gs_write_file_atomic), its text escaped,
/// its links relative and percent-encoded, and nothing fetched from the network: the style sheet is
/// inline, the fonts are the reader's own. The page composer (granseg/report.h) decides what a
/// page says; this module only writes correct markup.
#ifndef GRANSEG_HTML_H
#define GRANSEG_HTML_H

#include <stddef.h>
#include <stdio.h>

#include "granseg/status.h"

typedef struct gs_html gs_html;

/// Starts the page at `path` (built in memory; gs_html_close writes it): the doctype, <head>
/// with `title` and the inline style, and <body>.
gs_status gs_html_open(const char *path, const char *title, gs_html **out);

/// Ends <body> and writes the page atomically, unless `path` holds its bytes already (then
/// nothing is touched); GS_ERR_IO names the file when a write failed.
/// Frees `page`.
gs_status gs_html_close(gs_html *page);

/// Drops the unfinished page, writing nothing, and frees it (NULL is accepted).
void gs_html_abort(gs_html *page);

/// Markup, written as it is.
void gs_html_raw(gs_html *page, const char *markup);

/// Text, escaped (&, <, >, " and ').
void gs_html_text(gs_html *page, const char *text);

/// printf-formatted text, escaped.
void gs_html_textf(gs_html *page, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/// <hN>text</hN>, with `id` as its anchor when not NULL.
void gs_html_heading(gs_html *page, int level, const char *id, const char *text);

/// <p>text</p>.
void gs_html_paragraph(gs_html *page, const char *text);

/// <a href="href">text</a>; `href` is a relative path, percent-encoded here.
void gs_html_link(gs_html *page, const char *href, const char *text);

/// A figure: the image `src` (a relative path) with its alt text, at most `width` CSS pixels
/// wide (0: the page's width), linked to `link` when not NULL, and a caption when not NULL.
void gs_html_image(gs_html *page, const char *src, const char *alt, int width, const char *link,
                   const char *caption);

/// A <video> with controls: the movie `src` of MIME type `type` ("video/mp4", "video/webm"),
/// its first frame loaded as the poster would be (preload="auto"), `alt` as its label.
void gs_html_video(gs_html *page, const char *src, const char *type, const char *alt);

/// <table> with a <caption> (may be NULL) and one header row of `n` cells.
void gs_html_table_open(gs_html *page, const char *caption, const char *const *headers, size_t n);

/// One row of `n` text cells; a cell of `links` (may be NULL, or NULL entries) is a link.
void gs_html_table_row(gs_html *page, const char *const *cells, const char *const *links, size_t n);

void gs_html_table_close(gs_html *page);

/// Writes `text` escaped to `out` (for callers that build markup in memory).
void gs_html_escape(FILE *out, const char *text);

/// Writes relative path `href` percent-encoded (every byte but A-Z a-z 0-9 - . _ ~ / #) to `out`.
void gs_html_encode_href(FILE *out, const char *href);

#endif
