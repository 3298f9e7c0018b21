/* The low-density region beside the end walls: a lattice filling the tray but for an empty
   strip of known width at one end measures that width within a pixel there and less than a
   pixel at the other end, the bulk fraction is the lattice's exact coverage of the middle half,
   the two walls are mirror images, a random fill gives under a pixel, and bad input is
   refused. */
#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

#include <cmocka.h>

#include "granseg/end_walls.h"
#include "test_analysis_fixtures.h"

static const double R = FX_RC;

/* Columns of touching c's along y, sqrt(3) R apart, every other one shifted by R, filling the
   tray from the wall x = lx (the first column's disks touch it) towards x = 0 while the disks
   keep at least `strip` from that wall (mirrored when `mirror`). Returns the width of the empty
   strip at x = 0, from the wall to the nearest disk's edge. */
static double fill_columns(gs_frame *f, double lx, double ly, double strip, int mirror)
{
    fx_begin(f, lx, ly);
    double x = lx - R, nearest = lx;
    for (int k = 0; x - R >= strip; k++, x -= sqrt(3.0) * R) {
        for (double y = R + (k & 1) * R; y <= ly - R; y += 2 * R)
            fx_add(f, mirror ? lx - x : x, y, GS_SPECIES_C);
        nearest = x - R;
    }
    return nearest;
}

/* Rows of touching c's along x, sqrt(3) R apart from y = R up, every other one shifted by R,
   from x = strip + R on. Returns the number of rows. */
static int fill_rows(gs_frame *f, double lx, double ly, double strip)
{
    fx_begin(f, lx, ly);
    int rows = 0;
    for (double y = R; y <= ly - R; y += sqrt(3.0) * R, rows++)
        for (double x = strip + R + (rows & 1) * R; x <= lx - R; x += 2 * R)
            fx_add(f, x, y, GS_SPECIES_C);
    return rows;
}

static gs_end_walls measure(const gs_snapshot *s, const gs_msw_def *def)
{
    gs_end_walls_workspace *ws;
    assert_int_equal(gs_end_walls_workspace_create(&ws), GS_OK);
    gs_end_walls e;
    assert_int_equal(gs_end_walls_compute(ws, def, s, &e), GS_OK);
    gs_end_walls_workspace_free(ws);
    return e;
}

/* The quarter tray (90 x 45 mm) filled but for strips of 0, 3, 7.5 and 12 mm at x = 0, at the
   default pixel and at half of it: the strip's width within a pixel at x = 0, and under a pixel
   at x = lx, where the lattice meets the wall. */
static void an_empty_strip_measures_its_width(void **state)
{
    (void)state;
    const double lx = 0.09, ly = 0.045, strips[4] = {0, 0.003, 0.0075, 0.012};
    const double pixels[2] = {R, R / 2};
    gs_frame f = {0};
    for (int p = 0; p < 2; p++)
        for (int k = 0; k < 4; k++) {
            gs_msw_def def = gs_msw_def_default();
            def.pixel = pixels[p];
            double width = fill_columns(&f, lx, ly, strips[k], 0);
            gs_end_walls e = measure(&f.snap, &def);
            printf("strip %.4g m, pixel %.3g m: left %.4g m, right %.4g m, bulk %.4f\n", width,
                   def.pixel, e.gap_left, e.gap_right, e.bulk);
            assert_int_equal(e.columns, (size_t)round(lx / def.pixel));
            assert_true(width >= strips[k] && width < strips[k] + sqrt(3.0) * R);
            assert_true(fabs(e.gap_left - width) < def.pixel);
            assert_true(e.gap_right >= 0 && e.gap_right < def.pixel);
        }
    gs_frame_free(&f);
}

/* The bulk is the exact coverage of the middle half: with rows along x, the middle 45 mm are 30
   lattice periods of every row, so it holds 30 disks of each, rows pi R^2 30 / (45 mm ly), to
   the primitive's rounding (1e-9) whatever the strip at x = 0. */
static void the_bulk_is_the_middle_half_s_exact_coverage(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    const double lx = 0.09, ly = 0.045;
    gs_frame f = {0};
    for (int k = 0; k < 3; k++) {
        int rows = fill_rows(&f, lx, ly, 0.004 * k);
        gs_end_walls e = measure(&f.snap, &def);
        double bulk = rows * M_PI * R * R * 30 / (0.5 * lx * ly);
        assert_true(fabs(e.bulk - bulk) < 1e-9);
        assert_true(e.gap_left > 0.004 * k && e.gap_left < 0.004 * k + def.pixel);
    }
    gs_frame_free(&f);
}

/* The same lattice mirrored (x -> lx - x): the gaps trade places to rounding (1e-9 m), as the
   columns, the blur and the reading from each wall are mirror images. */
static void the_two_walls_are_mirror_images(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    gs_frame f = {0};
    fill_columns(&f, 0.09, 0.045, 0.006, 0);
    gs_end_walls a = measure(&f.snap, &def);
    fill_columns(&f, 0.09, 0.045, 0.006, 1);
    gs_end_walls b = measure(&f.snap, &def);
    assert_true(fabs(a.gap_left - b.gap_right) < 1e-9 && fabs(a.gap_right - b.gap_left) < 1e-9);
    assert_true(fabs(a.bulk - b.bulk) < 1e-9);
    gs_frame_free(&f);
}

/* Uniform random mixtures of c's and p's on the quarter tray (400 c's with 1000 and 1300 p's, C =
   0.40 and 0.47): no depleted region, so, as for the lattice that meets the wall, a gap under one
   pixel. What remains is the wall's own exclusion of centres (a disk's centre stays a radius from
   it), which the first column and the blur resolve to less than a pixel. */
static void a_random_fill_gives_under_a_pixel(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    gs_frame f = {0};
    const size_t nc[2] = {400, 400}, np[2] = {1000, 1300};
    for (int k = 0; k < 2; k++)
        for (uint64_t seed = 1; seed <= 3; seed++) {
            fx_random_mix(&f, 0.09, 0.045, nc[k], np[k], seed);
            gs_end_walls e = measure(&f.snap, &def);
            printf("mixture %zu + %zu, seed %d: left %.4g m, right %.4g m, bulk %.4f\n", nc[k],
                   np[k], (int)seed, e.gap_left, e.gap_right, e.bulk);
            assert_true(e.gap_left > 0 && e.gap_left < def.pixel);
            assert_true(e.gap_right > 0 && e.gap_right < def.pixel);
        }
    gs_frame_free(&f);
}

/* No disk in the middle half: no bulk, no gaps (NaN), not an error. */
static void an_empty_bulk_has_no_gap(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    gs_frame f = {0};
    fx_begin(&f, 0.09, 0.045);
    fx_add(&f, 0.005, 0.02, GS_SPECIES_P);
    gs_end_walls e = measure(&f.snap, &def);
    assert_true(e.bulk == 0 && isnan(e.gap_left) && isnan(e.gap_right));
    gs_frame_free(&f);
}

static void bad_input_is_rejected(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    gs_end_walls_workspace *ws;
    assert_int_equal(gs_end_walls_workspace_create(&ws), GS_OK);
    assert_null(gs_end_walls_profile(ws));
    gs_frame f = {0};
    fx_random_mix(&f, 0.03, 0.02, 20, 20, 1);
    gs_end_walls e;
    f.x[25] = NAN;
    assert_int_equal(gs_end_walls_compute(ws, &def, &f.snap, &e), GS_ERR_INVALID);
    f.x[25] = 0.01;
    def.pixel = 0;
    assert_int_equal(gs_end_walls_compute(ws, &def, &f.snap, &e), GS_ERR_INVALID);
    def = gs_msw_def_default();
    f.radius[3] = -1;
    assert_int_equal(gs_end_walls_compute(ws, &def, &f.snap, &e), GS_ERR_INVALID);
    f.radius[3] = R;
    assert_int_equal(gs_end_walls_compute(ws, &def, &f.snap, &e), GS_OK);
    assert_non_null(gs_end_walls_profile(ws));
    assert_int_equal(gs_end_walls_compute(NULL, &def, &f.snap, &e), GS_ERR_INVALID);
    gs_end_walls_workspace_free(ws);
    gs_frame_free(&f);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(an_empty_strip_measures_its_width),
        cmocka_unit_test(the_bulk_is_the_middle_half_s_exact_coverage),
        cmocka_unit_test(the_two_walls_are_mirror_images),
        cmocka_unit_test(a_random_fill_gives_under_a_pixel),
        cmocka_unit_test(an_empty_bulk_has_no_gap),
        cmocka_unit_test(bad_input_is_rejected),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
