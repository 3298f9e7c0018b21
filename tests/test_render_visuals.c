#include <gsl/gsl_errno.h>
#include <math.h>
#include <png.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "granseg/figure.h"
#include "granseg/png_writer.h"
#include "test_render_util.h"

#define LX 0.04
#define LY 0.02

static char dir[256];

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/gs_test_visuals_XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd);
}

static void scene(gs_frame *f, double t)
{
    test_frame(f, 40, LX, LY);
    f->snap.time = t;
    for (size_t i = 0; i < 40; i++)
        test_put(f, i, 0.002 + 0.0009 * (double)i + 1e-4 * t, 0.004 + 0.0003 * (double)i, 5e-4,
                 (int)(i % 2));
}

static unsigned char *slurp(const char *path, size_t *n)
{
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return NULL;
    fseek(fp, 0, SEEK_END);
    *n = (size_t)ftell(fp);
    rewind(fp);
    unsigned char *b = malloc(*n);
    if (fread(b, 1, *n, fp) != *n) {
        free(b);
        b = NULL;
    }
    fclose(fp);
    return b;
}

static void png_reads_back_with_libpng_as_written(void **state)
{
    (void)state;
    gs_image img = {0};
    assert_int_equal(gs_image_resize(&img, 7, 5), GS_OK);
    for (int i = 0; i < 35; i++) {
        img.pixels[4 * i] = (uint8_t)(i * 7);       /* B */
        img.pixels[4 * i + 1] = (uint8_t)(255 - i); /* G */
        img.pixels[4 * i + 2] = (uint8_t)(i * 3);   /* R */
        img.pixels[4 * i + 3] = 255;
    }
    char path[300];
    snprintf(path, sizeof path, "%s/a.png", dir);
    for (int comp = GS_PNG_FAST; comp <= GS_PNG_SMALL; comp++) {
        assert_int_equal(gs_png_write(path, &img, comp), GS_OK);
        char tmp[320];
        snprintf(tmp, sizeof tmp, "%s.tmp", path);
        assert_int_not_equal(access(tmp, F_OK), 0);
        /* libpng directly, not our reader: RGB, top row first. */
        png_image pi;
        memset(&pi, 0, sizeof pi);
        pi.version = PNG_IMAGE_VERSION;
        assert_true(png_image_begin_read_from_file(&pi, path));
        assert_int_equal(pi.width, 7);
        assert_int_equal(pi.height, 5);
        pi.format = PNG_FORMAT_RGB;
        unsigned char buf[7 * 5 * 3];
        assert_true(png_image_finish_read(&pi, NULL, buf, 0, NULL));
        for (int i = 0; i < 35; i++) {
            assert_int_equal(buf[3 * i], i * 3);
            assert_int_equal(buf[3 * i + 1], 255 - i);
            assert_int_equal(buf[3 * i + 2], i * 7);
        }
    }
    gs_image back = {0};
    assert_int_equal(gs_png_read(path, &back), GS_OK);
    assert_memory_equal(back.pixels, img.pixels, 35 * 4);
    gs_image_free(&back);
    gs_image_free(&img);
}

static void unwritable_png_is_an_error_and_leaves_nothing(void **state)
{
    (void)state;
    gs_image img = {0};
    assert_int_equal(gs_image_resize(&img, 4, 4), GS_OK);
    memset(img.pixels, 255, 64);
    assert_int_equal(gs_png_write("/nonexistent-dir/x.png", &img, GS_PNG_FAST), GS_ERR_IO);
    gs_image_free(&img);
}

static gs_output_def outputs(unsigned products)
{
    gs_output_def o = gs_output_def_default();
    o.products = products;
    return o;
}

static void next_time_walks_the_interval_and_the_listed_times(void **state)
{
    (void)state;
    gs_render_def r = test_def(LX, LY, 5000.0);
    r.frame_interval = 0.25;
    r.frame_times.count = 2;
    r.frame_times.values[0] = 0.1;
    r.frame_times.values[1] = 0.6;
    gs_video_def v = gs_video_def_default();
    gs_output_def o = outputs(GS_PRODUCT_FRAMES);
    char out[300];
    snprintf(out, sizeof out, "%s/sched", dir);
    gs_visuals *vis = NULL;
    assert_int_equal(gs_visuals_create(&r, &v, &o, LX, LY, out, &vis), GS_OK);
    const double want[] = {0.0, 0.1, 0.25, 0.5, 0.6, 0.75, 1.0};
    double t = -INFINITY;
    for (size_t i = 0; i < sizeof want / sizeof want[0]; i++) {
        t = gs_visuals_next_time(vis, t);
        assert_true(fabs(t - want[i]) < 1e-12);
    }
    assert_int_equal(gs_visuals_needs(vis), 0);
    assert_int_equal(gs_visuals_finish(vis), GS_OK);
    gs_visuals_free(vis);
}

static void no_image_product_makes_no_renderer_and_no_files(void **state)
{
    (void)state;
    gs_render_def r = gs_render_def_default();
    r.layers |= GS_LAYER_VORONOI | GS_LAYER_DOMAINS;
    gs_video_def v = gs_video_def_default();
    gs_output_def o = outputs(GS_PRODUCT_SERIES | GS_PRODUCT_TRAJECTORY);
    char out[300];
    snprintf(out, sizeof out, "%s/none", dir);
    gs_visuals *vis = NULL;
    assert_int_equal(gs_visuals_create(&r, &v, &o, LX, LY, out, &vis), GS_OK);
    assert_true(isinf(gs_visuals_next_time(vis, 0.0)));
    assert_int_equal(gs_visuals_needs(vis), 0);
    gs_frame f;
    scene(&f, 0.0);
    assert_int_equal(gs_visuals_frame(vis, &f.snap, NULL), GS_OK);
    assert_int_equal(gs_visuals_finish(vis), GS_OK);
    gs_visuals_free(vis);
    assert_int_not_equal(access(out, F_OK), 0);
    gs_frame_free(&f);
}

static void overlays_are_asked_for_only_when_drawn(void **state)
{
    (void)state;
    gs_render_def r = test_def(LX, LY, 5000.0);
    r.layers = GS_LAYER_DISKS | GS_LAYER_DOMAINS;
    gs_video_def v = gs_video_def_default();
    gs_output_def o = outputs(GS_PRODUCT_FRAMES);
    char out[300];
    snprintf(out, sizeof out, "%s/needs", dir);
    gs_visuals *vis = NULL;
    assert_int_equal(gs_visuals_create(&r, &v, &o, LX, LY, out, &vis), GS_OK);
    assert_int_equal(gs_visuals_needs(vis), GS_NEED_DOMAINS);
    gs_visuals_free(vis);
    r.layers = GS_LAYER_DISKS;
    r.colour_by = GS_COLOUR_RHO;
    assert_int_equal(gs_visuals_create(&r, &v, &o, LX, LY, out, &vis), GS_OK);
    assert_int_equal(gs_visuals_needs(vis), GS_NEED_VORONOI);
    gs_visuals_free(vis);
}

/* frames + movie + figure from one run; odd width rounded up for the video; same input gives
 * the same PNG bytes. */
static void products_are_written_from_one_run(void **state)
{
    (void)state;
    gs_render_def r = test_def(LX, LY, 5000.0);
    r.width = 201; /* odd: rounded to 202 for the movie */
    r.height = 0;
    r.layers = GS_LAYER_DISKS | GS_LAYER_LABELS;
    r.frame_interval = 0.5;
    gs_video_def v = gs_video_def_default();
    gs_output_def o = outputs(GS_PRODUCT_FRAMES | GS_PRODUCT_MOVIE | GS_PRODUCT_FIGURE);
    o.figure_columns = 2;
    o.figure_times.count = 3;
    o.figure_times.values[0] = 0.25;
    o.figure_times.values[1] = 1.0;
    o.figure_times.values[2] = 1.75;
    for (int run = 0; run < 2; run++) {
        char out[300];
        snprintf(out, sizeof out, "%s/run%d", dir, run);
        gs_visuals *vis = NULL;
        assert_int_equal(gs_visuals_create(&r, &v, &o, LX, LY, out, &vis), GS_OK);
        double t = -1;
        int calls = 0;
        while ((t = gs_visuals_next_time(vis, t)) <= 2.0) {
            gs_frame f;
            scene(&f, t);
            assert_int_equal(gs_visuals_frame(vis, &f.snap, NULL), GS_OK);
            gs_frame_free(&f);
            calls++;
        }
        assert_int_equal(calls, 7); /* 0, .25, .5, 1, 1.5, 1.75, 2 */
        assert_int_equal(gs_visuals_finish(vis), GS_OK);
        gs_visuals_free(vis);
    }
    /* Frames at 0, 0.5, 1, 1.5, 2 only: 0.25 and 1.75 were figure-only times. */
    char path[400];
    for (int k = 0; k < 6; k++) {
        snprintf(path, sizeof path, "%s/run0/frames/frame_%06d.png", dir, k);
        assert_int_equal(access(path, F_OK) == 0, k < 5);
    }
    gs_image img = {0};
    snprintf(path, sizeof path, "%s/run0/frames/frame_000002.png", dir);
    assert_int_equal(gs_png_read(path, &img), GS_OK);
    assert_int_equal(img.width, 202);
    assert_int_equal(img.height, 102); /* 201 x 100.5 rounded up to even */
    snprintf(path, sizeof path, "%s/run0/figure.png", dir);
    assert_int_equal(gs_png_read(path, &img), GS_OK);
    assert_true(img.width > 2 * 202 && img.height > 2 * 100);
    gs_image_free(&img);
    snprintf(path, sizeof path, "%s/run0/movie.mp4", dir);
    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    assert_true(st.st_size > 0);

    const char *same[] = {"frames/frame_000003.png", "figure.png"};
    for (int i = 0; i < 2; i++) {
        char a[400], b[400];
        snprintf(a, sizeof a, "%s/run0/%s", dir, same[i]);
        snprintf(b, sizeof b, "%s/run1/%s", dir, same[i]);
        size_t na = 0, nb = 0;
        unsigned char *x = slurp(a, &na), *y = slurp(b, &nb);
        assert_non_null(x);
        assert_non_null(y);
        assert_int_equal(na, nb);
        assert_memory_equal(x, y, na);
        free(x);
        free(y);
    }
}

static void figure_places_panels_in_a_grid(void **state)
{
    (void)state;
    gs_figure *fig = NULL;
    assert_int_equal(gs_figure_create(6, 3, 40, 20, &fig), GS_OK);
    gs_image panel = {0};
    assert_int_equal(gs_image_resize(&panel, 40, 20), GS_OK);
    for (size_t k = 0; k < 6; k++) {
        for (int i = 0; i < 40 * 20; i++) {
            panel.pixels[4 * i] = panel.pixels[4 * i + 1] = (uint8_t)(10 * k);
            panel.pixels[4 * i + 2] = 0;
            panel.pixels[4 * i + 3] = 255;
        }
        assert_int_equal(gs_figure_set_panel(fig, k, &panel, (double)k), GS_OK);
    }
    assert_int_equal(gs_figure_set_panel(fig, 6, &panel, 0), GS_ERR_INVALID);
    gs_image out = {0};
    assert_int_equal(gs_figure_compose(fig, &out), GS_OK);
    assert_true(out.width >= 120 && out.height >= 40);
    /* The centre of each panel carries that panel's colour, in reading order. */
    int gap = 40 / 60 + 4, caption = 20 / 16 + 12;
    for (int k = 0; k < 6; k++) {
        int x = gap + (k % 3) * (40 + gap) + 20, y = gap + (k / 3) * (20 + caption + gap) + 10;
        assert_int_equal(test_px(&out, x, y, 0), 10 * k);
        assert_int_equal(test_px(&out, x, y, 2), 0);
    }
    gs_image_free(&out);
    gs_image_free(&panel);
    gs_figure_free(fig);
}

static void movie_without_a_schedule_is_an_error(void **state)
{
    (void)state;
    gs_render_def r = test_def(LX, LY, 5000.0);
    r.frame_interval = 0;
    gs_video_def v = gs_video_def_default();
    gs_output_def o = outputs(GS_PRODUCT_MOVIE);
    gs_visuals *vis = NULL;
    assert_int_equal(gs_visuals_create(&r, &v, &o, LX, LY, dir, &vis), GS_ERR_INVALID);
    assert_null(vis);
    assert_non_null(strstr(gs_last_error(), "frame_interval"));
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(png_reads_back_with_libpng_as_written),
        cmocka_unit_test(unwritable_png_is_an_error_and_leaves_nothing),
        cmocka_unit_test(next_time_walks_the_interval_and_the_listed_times),
        cmocka_unit_test(no_image_product_makes_no_renderer_and_no_files),
        cmocka_unit_test(overlays_are_asked_for_only_when_drawn),
        cmocka_unit_test(products_are_written_from_one_run),
        cmocka_unit_test(figure_places_panels_in_a_grid),
        cmocka_unit_test(movie_without_a_schedule_is_an_error),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
