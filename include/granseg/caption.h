/// Captions of pictures: how a frame's time and a figure panel's name read, the cairo text that
/// the figure grid's captions and the renderer's labels are drawn with, and how that drawing
/// ends.
#ifndef GRANSEG_CAPTION_H
#define GRANSEG_CAPTION_H

#include <cairo.h>
#include <stddef.h>

#include "granseg/status.h"

/// "t = 4.18 s": a simulated time [s] to two decimals.
void gs_caption_time(char *out, size_t size, double time);

/// "(a)  t = 4.18 s": panel `index` of a figure ("(a)" .. "(z)" for 0 .. 25, then "(27)", ...)
/// and its time.
void gs_caption_panel(char *out, size_t size, size_t index, double time);

/// Styles of gs_caption_show.
enum { GS_CAPTION_BOLD = 1u << 0, GS_CAPTION_PLATE = 1u << 1 };

/// Draws `text` in black sans-serif, `size` px high, its baseline starting at (x, y); with
/// GS_CAPTION_PLATE on a translucent white plate, so that it reads over disks of any colour.
/// Leaves the font and size selected in `cr`.
void gs_caption_show(cairo_t *cr, double x, double y, const char *text, double size,
                     unsigned style);

/// Ends drawing on an image's pixels through `surf`: destroys `cr`, flushes what was drawn into
/// the pixels and destroys `surf`. Returns GS_ERR_UNAVAILABLE, naming cairo's error, when any
/// drawing through `cr` failed.
gs_status gs_caption_finish(cairo_t *cr, cairo_surface_t *surf);

#endif
