/* Captions: the figure grid's "(a)  t = 4.18 s" and the renderer's "t = 4.18 s" read alike,
   and the text is drawn in black, on a light plate when asked for. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "granseg/caption.h"

static void times_and_panels_read_alike(void **state)
{
    (void)state;
    char text[64];
    gs_caption_time(text, sizeof text, 4.18);
    assert_string_equal(text, "t = 4.18 s");
    gs_caption_time(text, sizeof text, 0.004);
    assert_string_equal(text, "t = 0.00 s");
    gs_caption_panel(text, sizeof text, 0, 4.18);
    assert_string_equal(text, "(a)  t = 4.18 s");
    gs_caption_panel(text, sizeof text, 25, 62.83);
    assert_string_equal(text, "(z)  t = 62.83 s");
    gs_caption_panel(text, sizeof text, 26, 1);
    assert_string_equal(text, "(27)  t = 1.00 s");
    gs_caption_panel(text, 6, 0, 4.18); /* cut to the buffer, terminated */
    assert_string_equal(text, "(a)  ");
}

/* Darkest and lightest pixel of a surface's region (B, G, R of an ARGB32 image). */
static void extremes(cairo_surface_t *s, int x0, int y0, int x1, int y1, int *dark, int *light)
{
    cairo_surface_flush(s);
    const uint8_t *p = cairo_image_surface_get_data(s);
    int stride = cairo_image_surface_get_stride(s);
    *dark = 255, *light = 0;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            const uint8_t *q = p + (size_t)y * (size_t)stride + 4 * (size_t)x;
            int v = (q[0] + q[1] + q[2]) / 3;
            *dark = v < *dark ? v : *dark;
            *light = v > *light ? v : *light;
        }
}

static void text_is_black_and_the_plate_light(void **state)
{
    (void)state;
    cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 200, 60);
    cairo_t *cr = cairo_create(s);
    cairo_set_source_rgb(cr, 0.5, 0.5, 0.5);
    cairo_paint(cr);
    gs_caption_show(cr, 10, 40, "t = 4.18 s", 20, 0);
    int dark, light;
    extremes(s, 0, 0, 200, 60, &dark, &light);
    assert_true(dark < 40);    /* black text */
    assert_true(light <= 130); /* nothing lighter than the grey without a plate */
    cairo_set_source_rgb(cr, 0.5, 0.5, 0.5);
    cairo_paint(cr);
    gs_caption_show(cr, 10, 40, "t = 4.18 s", 20, GS_CAPTION_PLATE | GS_CAPTION_BOLD);
    extremes(s, 0, 0, 200, 60, &dark, &light);
    assert_true(dark < 40);
    assert_true(light > 200); /* the plate: 0.75 white over the grey */
    assert_int_equal(cairo_status(cr), CAIRO_STATUS_SUCCESS);
    cairo_destroy(cr);
    cairo_surface_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(times_and_panels_read_alike),
        cmocka_unit_test(text_is_black_and_the_plate_light),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
