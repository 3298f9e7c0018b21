/* Shrinking images for thumbnails: swscale's area filter keeps flat regions' colours and
   averages detail finer than a pixel, as a mean over each output pixel's area must. */
#include <gsl/gsl_errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include <cmocka.h>

#include "granseg/image_scale.h"

static void fill(gs_image *img, int x0, int y0, int x1, int y1, const uint8_t rgba[4])
{
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++)
            for (int c = 0; c < 4; c++)
                img->pixels[4 * ((size_t)y * (size_t)img->width + (size_t)x) + (size_t)c] = rgba[c];
}

static const uint8_t *pixel(const gs_image *img, int x, int y)
{
    return img->pixels + 4 * ((size_t)y * (size_t)img->width + (size_t)x);
}

/* Four 100 px blocks of different colours, halved: away from the block edges every pixel
   keeps its block's colour (within one level of rounding). */
static void flat_blocks_keep_their_colours(void **state)
{
    (void)state;
    static const uint8_t colours[4][4] = {
        {250, 10, 10, 255}, {10, 200, 30, 255}, {20, 40, 230, 255}, {128, 128, 128, 255}};
    gs_image src = {0}, dst = {0};
    assert_int_equal(gs_image_resize(&src, 200, 200), GS_OK);
    for (int b = 0; b < 4; b++)
        fill(&src, 100 * (b % 2), 100 * (b / 2), 100 * (b % 2) + 100, 100 * (b / 2) + 100,
             colours[b]);
    assert_int_equal(gs_image_scale(&src, 100, 100, &dst), GS_OK);
    assert_int_equal(dst.width, 100);
    assert_int_equal(dst.height, 100);
    for (int b = 0; b < 4; b++) {
        const uint8_t *p = pixel(&dst, 50 * (b % 2) + 25, 50 * (b / 2) + 25);
        for (int c = 0; c < 3; c++)
            assert_in_range(p[c], colours[b][c] - 1, colours[b][c] + 1);
    }
    gs_image_free(&src);
    gs_image_free(&dst);
}

/* A one-pixel black and white checkerboard shrunk four times is mid grey everywhere: the
   mean of the area, where sampling would give black or white or stripes (aliasing). */
static void detail_finer_than_a_pixel_is_averaged(void **state)
{
    (void)state;
    static const uint8_t black[4] = {0, 0, 0, 255}, white[4] = {255, 255, 255, 255};
    gs_image src = {0}, dst = {0};
    assert_int_equal(gs_image_resize(&src, 160, 80), GS_OK);
    for (int y = 0; y < 80; y++)
        for (int x = 0; x < 160; x++)
            fill(&src, x, y, x + 1, y + 1, (x + y) % 2 ? white : black);
    assert_int_equal(gs_image_scale(&src, 40, 20, &dst), GS_OK);
    long sum = 0;
    for (int y = 0; y < 20; y++)
        for (int x = 0; x < 40; x++) {
            const uint8_t *p = pixel(&dst, x, y);
            assert_in_range(p[0], 120, 135);
            sum += p[0];
        }
    assert_in_range(sum / (40 * 20), 125, 130);
    gs_image_free(&src);
    gs_image_free(&dst);
}

static void empty_or_aliased_images_are_refused(void **state)
{
    (void)state;
    gs_image empty = {0}, img = {0}, dst = {0};
    assert_int_equal(gs_image_scale(&empty, 10, 10, &dst), GS_ERR_INVALID);
    assert_int_equal(gs_image_resize(&img, 20, 20), GS_OK);
    assert_int_equal(gs_image_scale(&img, 10, 10, &img), GS_ERR_INVALID);
    assert_int_equal(gs_image_scale(&img, 0, 10, &dst), GS_ERR_INVALID);
    gs_image_free(&img);
    gs_image_free(&dst);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(flat_blocks_keep_their_colours),
        cmocka_unit_test(detail_finer_than_a_pixel_is_averaged),
        cmocka_unit_test(empty_or_aliased_images_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
