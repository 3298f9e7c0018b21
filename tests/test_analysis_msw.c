#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>

#include "granseg/msw.h"
#include "test_analysis_fixtures.h"

/* A stripe of `columns` hexagonal columns of touching c's running along y, starting at x0: its
 * coverage is the hexagonal packing fraction over a width of columns * sqrt(3) R_c. */
static void add_stripe(gs_frame *f, double x0, int columns)
{
    double r = FX_RC, w = sqrt(3.0) * r;
    for (int k = 0; k < columns; k++)
        for (double y = (k & 1) ? 2 * r : r; y < f->snap.ly - r * 0.99; y += 2 * r)
            fx_add(f, x0 + w * (k + 0.5), y, GS_SPECIES_C);
}

static gs_msw_result measure(const gs_snapshot *s, const gs_msw_def *def)
{
    gs_msw_workspace *ws;
    assert_int_equal(gs_msw_workspace_create(&ws), GS_OK);
    gs_msw_result r;
    assert_int_equal(gs_msw_compute(ws, def, s, &r), GS_OK);
    gs_msw_workspace_free(ws);
    return r;
}

static void stripes_of_known_width_give_that_width(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    const int columns[] = {4, 6, 10, 16};
    for (size_t c = 0; c < sizeof columns / sizeof columns[0]; c++) {
        double width = columns[c] * sqrt(3.0) * FX_RC;
        gs_frame f = {0};
        fx_begin(&f, 0.12, 0.03);
        /* Three stripes with gaps of 10 mm between them and to the walls. */
        double x = 0.01;
        for (int s = 0; s < 3; s++, x += width + 0.01)
            add_stripe(&f, x, columns[c]);
        f.snap.lx = x;
        gs_msw_result r = measure(&f.snap, &def);
        assert_true(fabs(r.msw - width) < def.pixel);
        /* Every row crosses each stripe once. */
        size_t rows = (size_t)round(0.03 / def.pixel);
        assert_int_equal(r.domains, 3 * rows);
        gs_frame_free(&f);
    }
}

static void a_single_large_disc_gives_its_mean_chord(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    gs_frame f = {0};
    fx_begin(&f, 0.04, 0.04);
    fx_add(&f, 0.02, 0.02, GS_SPECIES_C);
    f.radius[0] = 0.008;
    gs_msw_result r = measure(&f.snap, &def);
    /* Mean chord over the rows a disc spans: pi R / 2. */
    assert_true(fabs(r.msw - M_PI * 0.008 / 2) < def.pixel);
    assert_true(fabs((double)r.domains - 2 * 0.008 / def.pixel) <= 2);
    gs_frame_free(&f);
}

static void a_single_c_is_no_domain(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    gs_frame f = {0};
    fx_begin(&f, 0.03, 0.02);
    fx_add(&f, 0.0151, 0.0093, GS_SPECIES_C);
    gs_msw_result r = measure(&f.snap, &def);
    assert_int_equal(r.domains, 0);
    assert_true(r.msw == 0.0);
    gs_frame_free(&f);
}

static void coverage_is_exact_and_blur_keeps_it(void **state)
{
    (void)state;
    gs_frame f = {0};
    fx_random_mix(&f, 0.03, 0.02, 120, 0, 3);
    double disks = 120 * M_PI * FX_RC * FX_RC;
    gs_msw_workspace *ws;
    assert_int_equal(gs_msw_workspace_create(&ws), GS_OK);
    const double blurs[] = {0.0, 1.5e-3, 4e-3};
    for (size_t b = 0; b < 3; b++) {
        gs_msw_def def = gs_msw_def_default();
        def.blur = blurs[b];
        def.pixel = 4.1e-4; /* not a divisor of the disk size */
        gs_msw_result r;
        assert_int_equal(gs_msw_compute(ws, &def, &f.snap, &r), GS_OK);
        const gs_scalar_field *fl = gs_msw_field(ws);
        double sum = 0;
        for (size_t p = 0; p < fl->nx * fl->ny; p++) {
            assert_true(fl->values[p] >= -1e-15 && fl->values[p] <= 1 + 1e-12);
            sum += fl->values[p];
        }
        assert_true(fabs(sum * fl->dx * fl->dy - disks) < 1e-12 * disks);
    }
    gs_msw_workspace_free(ws);
    gs_frame_free(&f);
}

static void uniform_mixture_has_small_flat_msw(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    gs_msw_workspace *ws;
    assert_int_equal(gs_msw_workspace_create(&ws), GS_OK);
    /* Full tray at C = 0.401 (1600 c's, 4000 p's), five independent mixtures as "times". */
    double lo = INFINITY, hi = 0;
    const double *first_values = NULL;
    for (uint64_t seed = 1; seed <= 5; seed++) {
        gs_frame f = {0};
        fx_random_mix(&f, 0.18, 0.09, 1600, 4000, seed);
        gs_msw_result r;
        assert_int_equal(gs_msw_compute(ws, &def, &f.snap, &r), GS_OK);
        /* The workspace is reused: no new field after the first call. */
        if (!first_values)
            first_values = gs_msw_field(ws)->values;
        assert_ptr_equal(gs_msw_field(ws)->values, first_values);
        lo = fmin(lo, r.msw);
        hi = fmax(hi, r.msw);
        gs_frame_free(&f);
    }
    /* Small: under one c diameter. Flat: within a tenth of a pixel between mixtures. */
    assert_true(lo > 0 && hi < 2 * FX_RC);
    assert_true(hi - lo < 0.1 * def.pixel);
    gs_msw_workspace_free(ws);
}

static void empty_box_full_box_and_one_row(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    gs_frame f = {0};
    fx_begin(&f, 0.02, 0.01);
    gs_msw_result r = measure(&f.snap, &def);
    assert_int_equal(r.domains, 0);
    assert_true(r.msw == 0.0);
    /* A crystal filling the box: every row is one domain the width of the box. */
    fx_hex_box(&f, 24, 12);
    r = measure(&f.snap, &def);
    assert_true(fabs(r.msw - f.snap.lx) < 1e-15);
    assert_int_equal(r.domains, (size_t)round(f.snap.ly / def.pixel));
    /* Nothing reaches a threshold above the packing fraction. */
    def.threshold = 0.95;
    r = measure(&f.snap, &def);
    assert_int_equal(r.domains, 0);
    /* One pixel row: a line of 8 touching c's in a box one diameter high. */
    def = gs_msw_def_default();
    def.pixel = 2 * FX_RC;
    fx_begin(&f, 0.03, 2 * FX_RC);
    for (int k = 0; k < 8; k++)
        fx_add(&f, 0.01 + 2 * FX_RC * (k + 0.5), FX_RC, GS_SPECIES_C);
    gs_msw_workspace *ws;
    assert_int_equal(gs_msw_workspace_create(&ws), GS_OK);
    assert_int_equal(gs_msw_compute(ws, &def, &f.snap, &r), GS_OK);
    assert_int_equal(gs_msw_field(ws)->ny, 1);
    assert_int_equal(r.domains, 1);
    assert_true(fabs(r.msw - 16 * FX_RC) <= def.pixel);
    gs_msw_workspace_free(ws);
    gs_frame_free(&f);
}

static void field_and_mask_agree_with_threshold(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    gs_frame f = {0};
    fx_begin(&f, 0.05, 0.02);
    add_stripe(&f, 0.015, 8);
    gs_msw_workspace *ws;
    assert_int_equal(gs_msw_workspace_create(&ws), GS_OK);
    assert_null(gs_msw_field(ws));
    gs_msw_result r;
    assert_int_equal(gs_msw_compute(ws, &def, &f.snap, &r), GS_OK);
    const gs_scalar_field *fl = gs_msw_field(ws);
    assert_non_null(fl);
    assert_true(fl->threshold == def.threshold);
    size_t on = 0;
    for (size_t p = 0; p < fl->nx * fl->ny; p++) {
        assert_int_equal(fl->mask[p], fl->values[p] > def.threshold);
        on += fl->mask[p];
    }
    assert_true(fabs((double)on * fl->dx - r.width_sum) < 1e-12);
    gs_msw_workspace_free(ws);
    gs_frame_free(&f);
}

static void bad_input_is_rejected(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    gs_msw_workspace *ws;
    assert_int_equal(gs_msw_workspace_create(&ws), GS_OK);
    gs_frame f = {0};
    fx_begin(&f, 0.02, 0.01);
    fx_add(&f, 0.01, 0.005, GS_SPECIES_C);
    gs_msw_result r;
    f.x[0] = NAN;
    assert_int_equal(gs_msw_compute(ws, &def, &f.snap, &r), GS_ERR_INVALID);
    f.x[0] = 0.01;
    f.radius[0] = 0;
    assert_int_equal(gs_msw_compute(ws, &def, &f.snap, &r), GS_ERR_INVALID);
    f.radius[0] = FX_RC;
    def.pixel = 0;
    assert_int_equal(gs_msw_compute(ws, &def, &f.snap, &r), GS_ERR_INVALID);
    def = gs_msw_def_default();
    def.threshold = 1.5;
    assert_int_equal(gs_msw_compute(ws, &def, &f.snap, &r), GS_ERR_INVALID);
    def = gs_msw_def_default();
    def.blur = NAN;
    assert_int_equal(gs_msw_compute(ws, &def, &f.snap, &r), GS_ERR_INVALID);
    def = gs_msw_def_default();
    f.snap.ly = -1;
    assert_int_equal(gs_msw_compute(ws, &def, &f.snap, &r), GS_ERR_INVALID);
    assert_int_equal(gs_msw_compute(NULL, &def, &f.snap, &r), GS_ERR_INVALID);
    assert_int_equal(gs_msw_compute(ws, &def, NULL, &r), GS_ERR_INVALID);
    /* A failed call leaves no stale field behind. */
    assert_null(gs_msw_field(ws));
    gs_msw_workspace_free(ws);
    gs_frame_free(&f);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(stripes_of_known_width_give_that_width),
        cmocka_unit_test(a_single_large_disc_gives_its_mean_chord),
        cmocka_unit_test(a_single_c_is_no_domain),
        cmocka_unit_test(coverage_is_exact_and_blur_keeps_it),
        cmocka_unit_test(uniform_mixture_has_small_flat_msw),
        cmocka_unit_test(empty_box_full_box_and_one_row),
        cmocka_unit_test(field_and_mask_agree_with_threshold),
        cmocka_unit_test(bad_input_is_rejected),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
