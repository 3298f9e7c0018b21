#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "render/colormap.h"
#include "test_render_util.h"

#define LX 0.04
#define LY 0.02
#define PPM 10000.0

static gs_image draw(const gs_render_def *d, const gs_frame *f, const gs_overlays *ov)
{
    gs_renderer *r = NULL;
    if (gs_renderer_create(d, LX, LY, &r))
        fail_msg("renderer: %s", gs_last_error());
    gs_image img = {0};
    assert_int_equal(gs_renderer_draw(r, &f->snap, ov, &img), GS_OK);
    gs_renderer_free(r);
    return img;
}

/* Two square cells side by side: [0, 0.02] x [0, 0.02] (rho 0.3) and [0.02, 0.04] x same
 * (rho 1.0), counter-clockwise. */
typedef struct two_cells {
    size_t offsets[3];
    double vx[8], vy[8];
    size_t particle[2];
    double rho[2];
    gs_voronoi_cells cells;
} two_cells;

static void make_cells(two_cells *t)
{
    const double xs[8] = {0, 0.02, 0.02, 0, 0.02, 0.04, 0.04, 0.02};
    const double ys[8] = {0, 0, 0.02, 0.02, 0, 0, 0.02, 0.02};
    memcpy(t->vx, xs, sizeof xs);
    memcpy(t->vy, ys, sizeof ys);
    t->offsets[0] = 0;
    t->offsets[1] = 4;
    t->offsets[2] = 8;
    t->particle[0] = 0;
    t->particle[1] = 1;
    t->rho[0] = 0.3;
    t->rho[1] = 1.0;
    t->cells = (gs_voronoi_cells){2, t->offsets, t->vx, t->vy, t->particle, t->rho};
}

static int expect(float c, float alpha, float bg)
{
    return (int)lrintf((alpha * lrintf(c * 255.0f) / 255.0f + (1 - alpha) * bg) * 255.0f);
}

static void voronoi_pixels_carry_their_cells_colour(void **state)
{
    (void)state;
    gs_render_def d = test_def(LX, LY, PPM);
    d.layers = GS_LAYER_VORONOI;
    d.voronoi_style = GS_STYLE_FILL;
    d.voronoi_alpha = 1.0;
    gs_frame f;
    test_frame(&f, 2, LX, LY);
    two_cells t;
    make_cells(&t);
    gs_overlays ov = {NULL, &t.cells};
    gs_image img = draw(&d, &f, &ov);
    for (int k = 0; k < 2; k++) {
        float rgb[3];
        gs_colormap_eval(d.colormap, (t.rho[k] - d.rho_min) / (d.rho_max - d.rho_min), rgb);
        const int xs[3] = {20, 100, 180};
        for (int i = 0; i < 3; i++) {
            int x = xs[i] + 200 * k, y = 30 + 60 * i;
            assert_int_equal(test_px(&img, x, y, 2), lrintf(rgb[0] * 255));
            assert_int_equal(test_px(&img, x, y, 1), lrintf(rgb[1] * 255));
            assert_int_equal(test_px(&img, x, y, 0), lrintf(rgb[2] * 255));
        }
    }
    gs_image_free(&img);

    /* Translucent fill over the white tray: the blend of the two. */
    d.voronoi_alpha = 0.5;
    img = draw(&d, &f, &ov);
    float rgb[3];
    gs_colormap_eval(d.colormap, (1.0 - d.rho_min) / (d.rho_max - d.rho_min), rgb);
    float a = lrintf(0.5f * 255) / 255.0f;
    assert_true(abs(test_px(&img, 300, 100, 2) - expect(rgb[0], a, 1.0f)) <= 1);
    assert_true(abs(test_px(&img, 300, 100, 0) - expect(rgb[2], a, 1.0f)) <= 1);
    gs_image_free(&img);
    gs_frame_free(&f);
}

static void voronoi_edges_lie_on_the_cell_boundary(void **state)
{
    (void)state;
    gs_render_def d = test_def(LX, LY, PPM);
    d.layers = GS_LAYER_VORONOI;
    d.voronoi_style = GS_STYLE_EDGES;
    gs_frame f;
    test_frame(&f, 2, LX, LY);
    two_cells t;
    make_cells(&t);
    gs_overlays ov = {NULL, &t.cells};
    gs_image img = draw(&d, &f, &ov);
    /* The shared edge x = 0.02 m is column 199 or 200; cell interiors stay white. */
    int dark = test_px(&img, 199, 100, 1) < 128 || test_px(&img, 200, 100, 1) < 128;
    assert_true(dark);
    assert_int_equal(test_px(&img, 100, 100, 1), 255);
    assert_int_equal(test_px(&img, 300, 100, 1), 255);
    gs_image_free(&img);
    gs_frame_free(&f);
}

static void colour_by_rho_takes_each_disks_cell_value(void **state)
{
    (void)state;
    gs_render_def d = test_def(LX, LY, PPM);
    d.colour_by = GS_COLOUR_RHO;
    gs_frame f;
    test_frame(&f, 3, LX, LY);
    test_put(&f, 0, 0.01, 0.01, 1e-3, GS_SPECIES_C);
    test_put(&f, 1, 0.03, 0.01, 1e-3, GS_SPECIES_C);
    test_put(&f, 2, 0.02, 0.018, 1e-3, GS_SPECIES_P);
    two_cells t;
    make_cells(&t);
    gs_overlays ov = {NULL, &t.cells};
    gs_image img = draw(&d, &f, &ov);
    float lo[3], hi[3];
    gs_colormap_eval(d.colormap, 0.0, lo);
    gs_colormap_eval(d.colormap, 1.0, hi);
    assert_int_equal(test_px(&img, 100, 100, 2), lrintf(lo[0] * 255));
    assert_int_equal(test_px(&img, 300, 100, 2), lrintf(hi[0] * 255));
    assert_int_equal(test_px(&img, 200, 20, 2), 0xff); /* p keeps its paper colour (red) */
    assert_int_equal(test_px(&img, 200, 20, 1), 0x00);
    gs_image_free(&img);
    gs_frame_free(&f);
}

/* A 4 x 2 field over the tray whose left half is a domain. */
typedef struct half_field {
    double values[8];
    uint8_t mask[8];
    gs_scalar_field field;
} half_field;

static void make_field(half_field *h)
{
    for (int j = 0; j < 2; j++)
        for (int i = 0; i < 4; i++) {
            h->values[j * 4 + i] = i < 2 ? 0.8 : 0.1;
            h->mask[j * 4 + i] = i < 2;
        }
    h->field = (gs_scalar_field){4, 2, 0, 0, 0.01, 0.01, h->values, h->mask, 0.45};
}

static void domain_tint_covers_the_thresholded_region_only(void **state)
{
    (void)state;
    gs_render_def d = test_def(LX, LY, PPM);
    d.layers = GS_LAYER_DOMAINS;
    d.domain_style = GS_STYLE_FILL;
    d.domain_alpha = 1.0;
    strcpy(d.domain_colour, "#d0402a");
    gs_frame f;
    test_frame(&f, 0, LX, LY);
    half_field h;
    make_field(&h);
    gs_overlays ov = {&h.field, NULL};
    gs_image img = draw(&d, &f, &ov);
    assert_int_equal(test_px(&img, 50, 100, 2), 0xd0);
    assert_int_equal(test_px(&img, 50, 100, 1), 0x40);
    assert_int_equal(test_px(&img, 50, 100, 0), 0x2a);
    assert_int_equal(test_px(&img, 150, 20, 2), 0xd0);
    for (int c = 0; c < 3; c++)
        assert_int_equal(test_px(&img, 300, 100, c), 0xff);
    gs_image_free(&img);

    /* The mask alone draws the same region. */
    h.field.values = NULL;
    img = draw(&d, &f, &ov);
    assert_int_equal(test_px(&img, 50, 100, 1), 0x40);
    assert_int_equal(test_px(&img, 300, 100, 1), 0xff);
    gs_image_free(&img);
    gs_frame_free(&f);
}

static void domain_contour_marks_the_level_set(void **state)
{
    (void)state;
    gs_render_def d = test_def(LX, LY, PPM);
    d.layers = GS_LAYER_DOMAINS;
    d.domain_style = GS_STYLE_EDGES;
    gs_frame f;
    test_frame(&f, 0, LX, LY);
    half_field h;
    make_field(&h);
    gs_overlays ov = {&h.field, NULL};
    gs_image img = draw(&d, &f, &ov);
    /* Values interpolate linearly from 0.8 (x = 0.015) to 0.1 (x = 0.025): the level 0.45 is
     * at x = 0.02 m, column 200. */
    int hit = 0;
    for (int x = 197; x <= 203; x++)
        hit |= test_px(&img, x, 100, 1) < 200;
    assert_true(hit);
    assert_int_equal(test_px(&img, 100, 100, 1), 255);
    assert_int_equal(test_px(&img, 300, 100, 1), 255);
    gs_image_free(&img);
    gs_frame_free(&f);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(voronoi_pixels_carry_their_cells_colour),
        cmocka_unit_test(voronoi_edges_lie_on_the_cell_boundary),
        cmocka_unit_test(colour_by_rho_takes_each_disks_cell_value),
        cmocka_unit_test(domain_tint_covers_the_thresholded_region_only),
        cmocka_unit_test(domain_contour_marks_the_level_set),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
