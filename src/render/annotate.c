#include <cairo.h>
#include <math.h>
#include <stdio.h>

#include "granseg/caption.h"
#include "render/colormap.h"
#include "render/renderer_private.h"

static double text_width(cairo_t *cr, const char *text)
{
    cairo_text_extents_t e;
    cairo_text_extents(cr, text, &e);
    return e.x_advance;
}

static void scale_bar(const gs_renderer *r, cairo_t *cr, double size)
{
    double len = r->def.scale_bar_mm * 1e-3 * r->px_per_m;
    if (!(len >= 2.0) || len > 0.5 * r->width)
        return;
    double x = size, y = r->height - size;
    char text[32];
    snprintf(text, sizeof text, "%g mm", r->def.scale_bar_mm);
    gs_caption_show(cr, x, y - 0.6 * size, text, 0.8 * size, GS_CAPTION_PLATE);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.75);
    cairo_rectangle(cr, x - 2, y - 2, len + 4, 0.3 * size + 4);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_rectangle(cr, x, y, len, 0.3 * size);
    cairo_fill(cr);
}

static void colour_bar(const gs_renderer *r, cairo_t *cr, double size, double lo, double hi,
                       const char *title)
{
    double w = fmax(0.15 * r->width, 4 * size), h = 0.6 * size;
    double x = r->width - w - size, y = size;
    gs_caption_show(cr, x, y + 0.5 * size, title, 0.8 * size, GS_CAPTION_PLATE);
    y += 0.9 * size;
    cairo_pattern_t *p = cairo_pattern_create_linear(x, 0, x + w, 0);
    for (int i = 0; i <= 16; i++) {
        float rgb[3];
        gs_colormap_eval(r->def.colormap, i / 16.0, rgb);
        cairo_pattern_add_color_stop_rgb(p, i / 16.0, rgb[0], rgb[1], rgb[2]);
    }
    cairo_rectangle(cr, x, y, w, h);
    cairo_set_source(cr, p);
    cairo_fill(cr);
    cairo_pattern_destroy(p);
    char a[32], b[32];
    snprintf(a, sizeof a, "%g", lo);
    snprintf(b, sizeof b, "%g", hi);
    double ty = y + h + 1.0 * size;
    gs_caption_show(cr, x, ty, a, 0.7 * size, GS_CAPTION_PLATE);
    gs_caption_show(cr, x + w - text_width(cr, b), ty, b, 0.7 * size, GS_CAPTION_PLATE);
}

static void swatches(const gs_renderer *r, cairo_t *cr, double size)
{
    float rgb[2][3];
    for (int s = 0; s < 2; s++) {
        if (r->def.colour_by == GS_COLOUR_SPECIES)
            gs_colormap_eval(r->def.colormap, s ? 0.1 : 0.8, rgb[s]);
        else
            for (int i = 0; i < 3; i++)
                rgb[s][i] = s ? r->p_rgb[i] : r->c_rgb[i];
    }
    const char *names[2] = {"c", "p"};
    double x = r->width - 3.5 * size, y = size;
    cairo_set_source_rgba(cr, 1, 1, 1, 0.75);
    cairo_rectangle(cr, x - 0.4 * size, y - 0.4 * size, 3.0 * size, 2.6 * size);
    cairo_fill(cr);
    for (int s = 0; s < 2; s++) {
        double cy = y + 0.5 * size + s * 1.2 * size;
        cairo_arc(cr, x + 0.4 * size, cy, 0.4 * size, 0, 2 * M_PI);
        cairo_set_source_rgb(cr, rgb[s][0], rgb[s][1], rgb[s][2]);
        cairo_fill_preserve(cr);
        cairo_set_source_rgb(cr, 0, 0, 0);
        cairo_set_line_width(cr, 1);
        cairo_stroke(cr);
        gs_caption_show(cr, x + 1.2 * size, cy + 0.3 * size, names[s], 0.8 * size, 0);
    }
}

gs_status gs_annotate(const gs_renderer *r, double time, gs_image *img)
{
    /* gs_image is cairo's ARGB32 layout and every pixel is opaque, so premultiplication is
     * the identity and cairo can draw on the frame in place. */
    cairo_surface_t *surf = cairo_image_surface_create_for_data(
        img->pixels, CAIRO_FORMAT_ARGB32, img->width, img->height, img->width * 4);
    if (cairo_surface_status(surf) != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(surf);
        return gs_error(GS_ERR_UNAVAILABLE, "cairo surface %dx%d", img->width, img->height);
    }
    cairo_t *cr = cairo_create(surf);
    double size = fmax(10.0, img->height / 28.0);
    double x = size;
    if (r->def.panel_letter[0]) {
        gs_caption_show(cr, x, 1.5 * size, r->def.panel_letter, 1.2 * size,
                        GS_CAPTION_PLATE | GS_CAPTION_BOLD);
        x += text_width(cr, r->def.panel_letter) + size;
    }
    char label[64];
    gs_caption_time(label, sizeof label, time);
    gs_caption_show(cr, x, 1.5 * size, label, size, GS_CAPTION_PLATE);
    scale_bar(r, cr, size);
    const gs_render_def *d = &r->def;
    if (d->colour_by == GS_COLOUR_SPEED)
        colour_bar(r, cr, size, d->colour_min, d->colour_max, "speed [m/s]");
    else if (d->colour_by == GS_COLOUR_RHO ||
             ((d->layers & GS_LAYER_VORONOI) && (d->voronoi_style & GS_STYLE_FILL)))
        colour_bar(r, cr, size, d->rho_min, d->rho_max, "rho");
    else if (d->layers & GS_LAYER_DISKS)
        swatches(r, cr, size);
    return gs_caption_finish(cr, surf);
}
