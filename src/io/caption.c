/* One rule for how pictures are captioned: the figure grid writes "(a)  t = 4.18 s" under its
   panels and the renderer writes the same time over its frames. */
#include "granseg/caption.h"

#include <stdio.h>

void gs_caption_time(char *out, size_t size, double time)
{
    snprintf(out, size, "t = %.2f s", time);
}

void gs_caption_panel(char *out, size_t size, size_t index, double time)
{
    char t[400]; /* room for any double at two decimals */
    gs_caption_time(t, sizeof t, time);
    if (index < 26)
        snprintf(out, size, "(%c)  %s", (char)('a' + index), t);
    else
        snprintf(out, size, "(%zu)  %s", index + 1, t);
}

void gs_caption_show(cairo_t *cr, double x, double y, const char *text, double size, unsigned style)
{
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                           style & GS_CAPTION_BOLD ? CAIRO_FONT_WEIGHT_BOLD
                                                   : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, size);
    if (style & GS_CAPTION_PLATE) {
        cairo_text_extents_t e;
        cairo_text_extents(cr, text, &e);
        double pad = 0.25 * size;
        cairo_set_source_rgba(cr, 1, 1, 1, 0.75);
        cairo_rectangle(cr, x - pad, y + e.y_bearing - pad, e.x_advance + 2 * pad,
                        e.height + 2 * pad);
        cairo_fill(cr);
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, x, y);
    cairo_show_text(cr, text);
}

gs_status gs_caption_finish(cairo_t *cr, cairo_surface_t *surf)
{
    cairo_status_t st = cairo_status(cr);
    cairo_destroy(cr);
    cairo_surface_flush(surf);
    cairo_surface_destroy(surf);
    if (st != CAIRO_STATUS_SUCCESS)
        return gs_error(GS_ERR_UNAVAILABLE, "cairo: %s", cairo_status_to_string(st));
    return GS_OK;
}
