#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "granseg/image.h"
#include "granseg/png_writer.h"
#include "render/gl_private.h"
#include "test_render_util.h"

#define LX 0.04
#define LY 0.02
#define PPM 10000.0 /* 400 x 200 px */

static gs_image draw(const gs_render_def *d, const gs_frame *f)
{
    gs_renderer *r = NULL;
    gs_status s = gs_renderer_create(d, LX, LY, &r);
    if (s)
        fail_msg("renderer: %s", gs_last_error());
    gs_image img = {0};
    assert_int_equal(gs_renderer_draw(r, &f->snap, NULL, &img), GS_OK);
    gs_renderer_free(r);
    return img;
}

static void disk_centre_and_background_have_their_colours(void **state)
{
    (void)state;
    gs_render_def d = test_def(LX, LY, PPM);
    strcpy(d.c_colour, "#204060");
    gs_frame f;
    test_frame(&f, 2, LX, LY);
    test_put(&f, 0, 0.01, 0.01, 8e-4, GS_SPECIES_C);
    test_put(&f, 1, 0.03, 0.01, 5e-4, GS_SPECIES_P);
    gs_image img = draw(&d, &f);
    assert_int_equal(img.width, 400);
    assert_int_equal(img.height, 200);
    int x, y;
    test_to_px(&img, LX, LY, 0.01, 0.01, &x, &y);
    assert_int_equal(test_px(&img, x, y, 2), 0x20);
    assert_int_equal(test_px(&img, x, y, 1), 0x40);
    assert_int_equal(test_px(&img, x, y, 0), 0x60);
    test_to_px(&img, LX, LY, 0.03, 0.01, &x, &y);
    assert_int_equal(test_px(&img, x, y, 2), 0xff);
    assert_int_equal(test_px(&img, x, y, 1), 0x00);
    for (int c = 0; c < 4; c++) {
        assert_int_equal(test_px(&img, 2, 2, c), 0xff);
        assert_int_equal(test_px(&img, 200, 190, c), 0xff);
    }
    gs_image_free(&img);
    gs_frame_free(&f);
}

/* Luma (Rec. 709 weights on the stored 8-bit values) of pixel (x, y). */
static double luma(const gs_image *img, int x, int y)
{
    return 0.2126 * test_px(img, x, y, 2) + 0.7152 * test_px(img, x, y, 1) +
           0.0722 * test_px(img, x, y, 0);
}

/* The paper look's defaults make the two species and the tray stand apart at a glance: a frame
   of the default look, written as a PNG and decoded, has c's, p's and the tray at least 80 of
   255 apart in luma, pairwise (the c's tone on the tray and the p's on the c's alike). */
static void paper_look_species_stand_out_from_the_tray(void **state)
{
    (void)state;
    gs_render_def d = gs_render_def_default();
    d.width = 400;
    d.height = 200;
    d.layers = GS_LAYER_DISKS;
    gs_frame f;
    test_frame(&f, 2, LX, LY);
    test_put(&f, 0, 0.01, 0.01, 7.5e-4, GS_SPECIES_C);
    test_put(&f, 1, 0.03, 0.01, 5.4e-4, GS_SPECIES_P);
    gs_image img = draw(&d, &f), back = {0};
    char path[] = "/tmp/gs_paper_lookXXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    assert_int_equal(gs_png_write(path, &img, GS_PNG_SMALL), GS_OK);
    assert_int_equal(gs_png_read(path, &back), GS_OK);
    unlink(path);
    int x, y;
    test_to_px(&back, LX, LY, 0.01, 0.01, &x, &y);
    double c = luma(&back, x, y);
    test_to_px(&back, LX, LY, 0.03, 0.01, &x, &y);
    double p = luma(&back, x, y);
    double tray = luma(&back, 200, 20);
    print_message("luma: tray %.0f, c %.0f, p %.0f\n", tray, c, p);
    assert_true(fabs(tray - c) >= 80);
    assert_true(fabs(c - p) >= 80);
    assert_true(fabs(tray - p) >= 80);
    gs_image_free(&img);
    gs_image_free(&back);
    gs_frame_free(&f);
}

/* "small" writes a smaller file than "fast" for what the renderer draws (a crowd of antialiased
   disks), and both decode to the very pixels drawn. */
static void small_png_is_smaller_than_fast_and_lossless(void **state)
{
    (void)state;
    gs_render_def d = gs_render_def_default();
    d.width = 400;
    d.height = 200;
    d.layers = GS_LAYER_DISKS;
    gs_frame f;
    test_frame(&f, 300, LX, LY);
    for (size_t i = 0; i < 300; i++)
        test_put(&f, i, 0.001 + 0.0019 * (double)(i % 20) + 3e-4 * (double)((i / 20) % 2),
                 0.001 + 0.00125 * (double)(i / 20), i % 3 ? 5.4e-4 : 7.5e-4, i % 3 != 0);
    gs_image img = draw(&d, &f);
    long bytes[2];
    for (int comp = GS_PNG_FAST; comp <= GS_PNG_SMALL; comp++) {
        char path[] = "/tmp/gs_png_sizeXXXXXX";
        int fd = mkstemp(path);
        assert_true(fd >= 0);
        close(fd);
        assert_int_equal(gs_png_write(path, &img, comp), GS_OK);
        FILE *fp = fopen(path, "rb");
        assert_non_null(fp);
        fseek(fp, 0, SEEK_END);
        bytes[comp] = ftell(fp);
        fclose(fp);
        gs_image back = {0};
        assert_int_equal(gs_png_read(path, &back), GS_OK);
        unlink(path);
        assert_int_equal(back.width, img.width);
        for (size_t k = 0; k < (size_t)img.width * img.height; k++)
            for (int c = 0; c < 3; c++)
                assert_int_equal(back.pixels[4 * k + c], img.pixels[4 * k + c]);
        gs_image_free(&back);
    }
    print_message("png: fast %ld bytes, small %ld bytes\n", bytes[GS_PNG_FAST],
                  bytes[GS_PNG_SMALL]);
    assert_true(bytes[GS_PNG_SMALL] < bytes[GS_PNG_FAST]);
    gs_image_free(&img);
    gs_frame_free(&f);
}

static void y_points_up_and_x_right(void **state)
{
    (void)state;
    gs_render_def d = test_def(LX, LY, PPM);
    gs_frame f;
    test_frame(&f, 1, LX, LY);
    test_put(&f, 0, 0.005, 0.015, 1e-3, GS_SPECIES_C); /* upper left */
    gs_image img = draw(&d, &f);
    assert_int_equal(test_px(&img, 50, 50, 1), 0);    /* 0.005 m right, 0.005 m below the top */
    assert_int_equal(test_px(&img, 50, 150, 1), 255); /* mirrored in y: empty */
    assert_int_equal(test_px(&img, 350, 50, 1), 255); /* mirrored in x: empty */
    gs_image_free(&img);
    gs_frame_free(&f);
}

/* Coverage, summed over pixels, of black disks on white: 1 - G/255. */
static double covered_pixels(const gs_image *img)
{
    double sum = 0;
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++)
            sum += 1.0 - test_px(img, x, y, 1) / 255.0;
    return sum;
}

static void covered_fraction_matches_analytic_area(void **state)
{
    (void)state;
    gs_render_def d = test_def(LX, LY, PPM);
    const double radii[] = {5.0, 6.5, 8.0, 10.0}; /* px, with off-grid centres */
    gs_frame f;
    test_frame(&f, 24, LX, LY);
    double area = 0;
    for (size_t i = 0; i < 24; i++) {
        double r = radii[i % 4];
        double x = (30.0 + 55.0 * (double)(i % 6) + 0.37 * (double)i) / PPM;
        double y = (30.0 + 45.0 * (double)(i / 6) + 0.21 * (double)i) / PPM;
        test_put(&f, i, x, y, r / PPM, GS_SPECIES_C);
        area += M_PI * r * r;
    }
    gs_image img = draw(&d, &f);
    double covered = covered_pixels(&img);
    assert_true(fabs(covered - area) < 0.01 * area);
    gs_image_free(&img);
    gs_frame_free(&f);
}

/* A disk wider than the driver's largest point sprite (255 px on llvmpipe) goes down the quad
 * path and keeps its area; small disks go as sprites, and both paths draw the same pixels to
 * within rounding (render.disk_primitive = quads draws the small disk as a quad). */
static void wide_disks_fall_back_to_quads_and_both_paths_agree(void **state)
{
    (void)state;
    const double ppm = 20000.0; /* 800 x 400 px */
    gs_render_def d = test_def(LX, LY, ppm);
    gs_renderer *r = NULL, *rq = NULL;
    if (gs_renderer_create(&d, LX, LY, &r))
        fail_msg("renderer: %s", gs_last_error());
    gs_render_def dq = d;
    dq.disk_primitive = GS_DISK_QUADS;
    if (gs_renderer_create(&dq, LX, LY, &rq))
        fail_msg("renderer: %s", gs_last_error());
    gs_frame f;
    test_frame(&f, 1, LX, LY);
    const double radii[] = {150.0, 8.3}; /* px: a 301 px square, then a 17.6 px one */
    for (int k = 0; k < 2; k++) {
        double rad = radii[k];
        test_put(&f, 0, 0.5 * LX + 0.3 / ppm, 0.5 * LY + 0.6 / ppm, rad / ppm, GS_SPECIES_C);
        gs_image img = {0};
        assert_int_equal(gs_renderer_draw(r, &f.snap, NULL, &img), GS_OK);
        assert_int_equal(gs_renderer_disks_as_points(r), k == 1);
        double area = M_PI * rad * rad;
        assert_true(fabs(covered_pixels(&img) - area) < 0.01 * area);
        if (k == 1) {
            gs_image quads = {0};
            assert_int_equal(gs_renderer_draw(rq, &f.snap, NULL, &quads), GS_OK);
            assert_int_equal(gs_renderer_disks_as_points(rq), 0);
            int worst = 0;
            for (size_t i = 0; i < (size_t)img.width * (size_t)img.height * 4; i++)
                worst = abs(img.pixels[i] - quads.pixels[i]) > worst
                            ? abs(img.pixels[i] - quads.pixels[i])
                            : worst;
            assert_true(worst <= 2);
            gs_image_free(&quads);
        }
        gs_image_free(&img);
    }
    gs_renderer_free(r);
    gs_renderer_free(rq);
    gs_frame_free(&f);
}

/* Along a row through the centre, the 50% crossing of the rim ramp lies within 1 px of the
 * exact radius, and the ramp itself is at most 2 px wide (no jagged or blurred rim). */
static void rim_ramp_lies_within_one_pixel_of_the_radius(void **state)
{
    (void)state;
    gs_render_def d = test_def(LX, LY, PPM);
    const double radius_px = 7.3;
    const double cx = 200.0, cy = 100.0; /* pixel corner: the row y = 99.5 px passes near it */
    gs_frame f;
    test_frame(&f, 1, LX, LY);
    test_put(&f, 0, cx / PPM, cy / PPM, radius_px / PPM, GS_SPECIES_C);
    gs_image img = draw(&d, &f);
    int row = 99; /* pixel centres at y = 100.5 px from the top = 99.5 px from the bottom */
    double dy = 0.5;
    double crossing = -1;
    int ramp = 0;
    for (int x = 200; x < 220; x++) {
        double cov = 1.0 - test_px(&img, x, row, 1) / 255.0;
        if (cov > 0.02 && cov < 0.98)
            ramp++;
        double cov_next = 1.0 - test_px(&img, x + 1, row, 1) / 255.0;
        if (cov >= 0.5 && cov_next < 0.5) {
            double t = (cov - 0.5) / (cov - cov_next);
            double xc = x + 0.5 + t - cx;
            crossing = sqrt(xc * xc + dy * dy);
        }
    }
    assert_true(crossing > 0);
    assert_true(fabs(crossing - radius_px) < 1.0);
    assert_true(ramp <= 2);
    gs_image_free(&img);
    gs_frame_free(&f);
}

static void crop_fills_the_frame_with_the_region(void **state)
{
    (void)state;
    gs_render_def d = test_def(LX, LY, PPM);
    d.width = 200;
    d.height = 0; /* from the crop's aspect */
    d.crop.count = 4;
    d.crop.values[0] = 0.02;
    d.crop.values[1] = 0.0;
    d.crop.values[2] = 0.04;
    d.crop.values[3] = 0.01;
    gs_frame f;
    test_frame(&f, 2, LX, LY);
    test_put(&f, 0, 0.03, 0.005, 5e-4, GS_SPECIES_C); /* centre of the crop */
    test_put(&f, 1, 0.01, 0.015, 5e-3, GS_SPECIES_C); /* outside it */
    gs_image img = draw(&d, &f);
    assert_int_equal(img.width, 200);
    assert_int_equal(img.height, 100);
    assert_int_equal(test_px(&img, 100, 50, 1), 0);
    assert_int_equal(test_px(&img, 10, 10, 1), 255);
    gs_image_free(&img);
    gs_frame_free(&f);
}

static void colour_by_speed_uses_the_colour_map_ends(void **state)
{
    (void)state;
    gs_render_def d = test_def(LX, LY, PPM);
    d.colour_by = GS_COLOUR_SPEED;
    d.colour_min = 0.0;
    d.colour_max = 1.0;
    gs_frame f;
    test_frame(&f, 2, LX, LY);
    test_put(&f, 0, 0.01, 0.01, 1e-3, GS_SPECIES_C);
    test_put(&f, 1, 0.03, 0.01, 1e-3, GS_SPECIES_P);
    f.vx[1] = 3.0; /* clamped to the top of the map */
    gs_image img = draw(&d, &f);
    int x, y;
    test_to_px(&img, LX, LY, 0.01, 0.01, &x, &y);
    /* viridis(0) = #440154, viridis(1) = #fde725 */
    assert_int_equal(test_px(&img, x, y, 2), 0x44);
    assert_int_equal(test_px(&img, x, y, 0), 0x54);
    test_to_px(&img, LX, LY, 0.03, 0.01, &x, &y);
    assert_int_equal(test_px(&img, x, y, 2), 0xfd);
    assert_int_equal(test_px(&img, x, y, 1), 0xe7);
    gs_image_free(&img);
    gs_frame_free(&f);
}

static void supersampled_frame_keeps_the_covered_area(void **state)
{
    (void)state;
    gs_render_def d = test_def(LX, LY, PPM);
    d.supersample = 3;
    gs_frame f;
    test_frame(&f, 1, LX, LY);
    test_put(&f, 0, 0.0201, 0.0103, 9e-4, GS_SPECIES_C);
    gs_image img = draw(&d, &f);
    assert_int_equal(img.width, 400);
    double area = M_PI * 9.0 * 9.0;
    assert_true(fabs(covered_pixels(&img) - area) < 0.01 * area);
    gs_image_free(&img);
    gs_frame_free(&f);
}

static void same_input_draws_the_same_bytes(void **state)
{
    (void)state;
    gs_render_def d = test_def(LX, LY, PPM);
    d.layers |= GS_LAYER_LABELS;
    gs_frame f;
    test_frame(&f, 50, LX, LY);
    for (size_t i = 0; i < 50; i++)
        test_put(&f, i, 0.001 + 0.00077 * (double)i, 0.002 + 0.00031 * (double)i, 4e-4,
                 (int)(i % 2));
    gs_image a = draw(&d, &f), b = draw(&d, &f);
    assert_int_equal(a.width * a.height, b.width * b.height);
    assert_memory_equal(a.pixels, b.pixels, (size_t)a.width * a.height * 4);
    gs_image_free(&a);
    gs_image_free(&b);
    gs_frame_free(&f);
}

static void shader_error_names_the_file_and_line(void **state)
{
    (void)state;
    gs_render_def d = test_def(LX, LY, PPM);
    gs_renderer *r = NULL;
    assert_int_equal(gs_renderer_create(&d, LX, LY, &r), GS_OK); /* a current context */
    GLuint sh = 0;
    const char *bad = "#version 450 core\nout vec4 c;\nvoid main() {\n  c = vec4(oops);\n}\n";
    assert_int_not_equal(gs_gl_shader_compile(GL_FRAGMENT_SHADER, "broken.frag", bad, &sh), GS_OK);
    assert_non_null(strstr(gs_last_error(), "shaders/broken.frag:4:"));
    gs_renderer_free(r);
}

static void bad_crop_and_colour_are_errors(void **state)
{
    (void)state;
    gs_render_def d = test_def(LX, LY, PPM);
    gs_renderer *r = NULL;
    d.crop.count = 3;
    assert_int_equal(gs_renderer_create(&d, LX, LY, &r), GS_ERR_INVALID);
    d.crop.count = 0;
    strcpy(d.background, "#12345");
    assert_int_equal(gs_renderer_create(&d, LX, LY, &r), GS_ERR_INVALID);
    assert_null(r);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(disk_centre_and_background_have_their_colours),
        cmocka_unit_test(paper_look_species_stand_out_from_the_tray),
        cmocka_unit_test(small_png_is_smaller_than_fast_and_lossless),
        cmocka_unit_test(y_points_up_and_x_right),
        cmocka_unit_test(covered_fraction_matches_analytic_area),
        cmocka_unit_test(wide_disks_fall_back_to_quads_and_both_paths_agree),
        cmocka_unit_test(rim_ramp_lies_within_one_pixel_of_the_radius),
        cmocka_unit_test(crop_fills_the_frame_with_the_region),
        cmocka_unit_test(colour_by_speed_uses_the_colour_map_ends),
        cmocka_unit_test(supersampled_frame_keeps_the_covered_area),
        cmocka_unit_test(same_input_draws_the_same_bytes),
        cmocka_unit_test(shader_error_names_the_file_and_line),
        cmocka_unit_test(bad_crop_and_colour_are_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
