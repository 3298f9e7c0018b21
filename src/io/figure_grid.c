#include <cairo.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granseg/caption.h"
#include "granseg/figure.h"
#include "granseg/png_writer.h"

struct gs_figure {
    size_t panels;
    int columns, pw, ph;
    gs_image *images;
    double *times;
    unsigned char *set;
};

gs_status gs_figure_create(size_t panels, int columns, int panel_w, int panel_h, gs_figure **out)
{
    *out = NULL;
    if (panels == 0 || columns <= 0 || panel_w <= 0 || panel_h <= 0)
        return gs_error(GS_ERR_INVALID, "figure of %zu panels, %d columns, %dx%d", panels, columns,
                        panel_w, panel_h);
    gs_figure *f = calloc(1, sizeof *f);
    if (!f)
        return gs_error(GS_ERR_NOMEM, "cannot allocate a figure of %zu panels", panels);
    f->panels = panels;
    f->columns = columns < (int)panels ? columns : (int)panels;
    f->pw = panel_w;
    f->ph = panel_h;
    f->images = calloc(panels, sizeof *f->images);
    f->times = calloc(panels, sizeof *f->times);
    f->set = calloc(panels, 1);
    if (!f->images || !f->times || !f->set) {
        gs_figure_free(f);
        return gs_error(GS_ERR_NOMEM, "cannot allocate a figure of %zu panels", panels);
    }
    *out = f;
    return GS_OK;
}

gs_status gs_figure_set_panel(gs_figure *f, size_t index, const gs_image *img, double time)
{
    if (index >= f->panels)
        return gs_error(GS_ERR_INVALID, "panel %zu of %zu", index, f->panels);
    if (img->width != f->pw || img->height != f->ph)
        return gs_error(GS_ERR_INVALID, "panel %dx%d in a figure of %dx%d panels", img->width,
                        img->height, f->pw, f->ph);
    /* the panel has the figure's positive panel size, so that only memory can fail */
    if (gs_image_copy(&f->images[index], img))
        return gs_error(GS_ERR_NOMEM, "cannot keep panel %zu of %zu (%d x %d px, %.0f MiB)",
                        index + 1, f->panels, f->pw, f->ph,
                        (double)f->pw * (double)f->ph * 4 / 1048576);
    f->times[index] = time;
    f->set[index] = 1;
    return GS_OK;
}

size_t gs_figure_filled(const gs_figure *f)
{
    size_t n = 0;
    for (size_t i = 0; i < f->panels; i++)
        n += f->set[i];
    return n;
}

gs_status gs_figure_compose(const gs_figure *f, gs_image *out)
{
    int rows = (int)((f->panels + (size_t)f->columns - 1) / (size_t)f->columns);
    int gap = f->pw / 60 + 4;
    int caption = f->ph / 16 + 12;
    int w = f->columns * f->pw + (f->columns + 1) * gap;
    int h = rows * (f->ph + caption) + (rows + 1) * gap;
    /* w and h are positive, so that only memory can fail */
    if (gs_image_resize(out, w, h))
        return gs_error(GS_ERR_NOMEM, "cannot allocate the figure of %d x %d px (%.0f MiB)", w, h,
                        (double)w * (double)h * 4 / 1048576);
    memset(out->pixels, 0xff, (size_t)w * (size_t)h * 4);
    cairo_surface_t *surf =
        cairo_image_surface_create_for_data(out->pixels, CAIRO_FORMAT_ARGB32, w, h, w * 4);
    cairo_t *cr = cairo_create(surf);
    for (size_t i = 0; i < f->panels; i++) {
        int col = (int)(i % (size_t)f->columns), row = (int)(i / (size_t)f->columns);
        int x = gap + col * (f->pw + gap), y = gap + row * (f->ph + caption + gap);
        if (f->set[i])
            for (int j = 0; j < f->ph; j++)
                memcpy(out->pixels + ((size_t)(y + j) * w + x) * 4,
                       f->images[i].pixels + (size_t)j * f->pw * 4, (size_t)f->pw * 4);
        char text[64];
        gs_caption_panel(text, sizeof text, i, f->times[i]);
        gs_caption_show(cr, x, y + f->ph + 0.8 * caption, f->set[i] ? text : "(missing)",
                        0.7 * caption, 0);
    }
    return gs_caption_finish(cr, surf);
}

gs_status gs_figure_write(const gs_figure *f, const char *path, int compression)
{
    gs_image img = {0};
    gs_status s = gs_figure_compose(f, &img);
    if (!s)
        s = gs_png_write(path, &img, compression);
    free(img.pixels);
    return s;
}

void gs_figure_free(gs_figure *f)
{
    if (!f)
        return;
    for (size_t i = 0; f->images && i < f->panels; i++)
        free(f->images[i].pixels);
    free(f->images);
    free(f->times);
    free(f->set);
    free(f);
}
