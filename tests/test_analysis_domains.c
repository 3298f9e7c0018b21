/* The c domains of the MSW mask: separated hexagonal patches give their number and their
   area within half a pixel along their outlines, a crystal filling the box is one domain
   of the whole box, a patch cut by a wall is one domain, a random mixture gives many domains
   of a few c's each, corner-touching mask pixels join, and bad input is refused. */
#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

#include <cmocka.h>

#include "granseg/domains.h"
#include "granseg/msw.h"
#include "test_analysis_fixtures.h"

static const double R = FX_RC;

/* The area of a c's Wigner-Seitz cell in a hexagonal crystal of touching c's, 2 sqrt(3) R^2:
   the packed domain's mean coverage is the packing fraction over exactly this area per c. */
static double cell_area(void)
{
    return 2 * sqrt(3.0) * R * R;
}

/* The outline of such a patch of cells: 2 (per_row 2R + rows sqrt(3) R). */
static double patch_perimeter(int per_row, int rows)
{
    return 2 * (per_row * 2 * R + rows * sqrt(3.0) * R);
}

static gs_domains measure(const gs_snapshot *s, const gs_msw_def *def)
{
    gs_msw_workspace *msw;
    gs_domains_workspace *ws;
    assert_int_equal(gs_msw_workspace_create(&msw), GS_OK);
    assert_int_equal(gs_domains_workspace_create(&ws), GS_OK);
    gs_msw_result r;
    assert_int_equal(gs_msw_compute(msw, def, s, &r), GS_OK);
    gs_domains d;
    assert_int_equal(gs_domains_compute(ws, gs_msw_field(msw), &d), GS_OK);
    gs_domains_workspace_free(ws);
    gs_msw_workspace_free(msw);
    return d;
}

/* Three patches of 4 x 4, 6 x 6 and 10 x 10 c's, 10 mm or more apart and from the walls: three
   domains, whose total and largest areas are the cells' areas n 2 sqrt(3) R^2 within half a
   pixel along their outlines (a pixel is in the mask or not by its centre, so the mask's edge
   lies within half a pixel of the field's), and the largest share 100 / 152 within the error
   those bands carry. */
static void separated_patches_give_their_number_and_area(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    gs_frame f = {0};
    fx_begin(&f, 0.09, 0.045);
    const int side[3] = {4, 6, 10};
    const double at[3][2] = {{0.012, 0.012}, {0.035, 0.02}, {0.06, 0.012}};
    double area = 0, band = 0;
    for (int k = 0; k < 3; k++) {
        assert_int_equal(fx_hex_patch(&f, at[k][0], at[k][1], side[k], side[k]), side[k] * side[k]);
        area += side[k] * side[k] * cell_area();
        band += patch_perimeter(side[k], side[k]) * def.pixel / 2;
    }
    gs_domains d = measure(&f.snap, &def);
    double largest = 100 * cell_area(), largest_band = patch_perimeter(10, 10) * def.pixel / 2;
    printf("3 patches: %zu domains, area %.4g m^2 (cells %.4g +- %.2g), largest %.4g (%.4g +- "
           "%.2g), share %.4f (%.4f)\n",
           d.count, d.area_total, area, band, d.area_largest, largest, largest_band,
           d.largest_fraction, largest / area);
    assert_int_equal(d.count, 3);
    assert_true(fabs(d.area_total - area) < band);
    assert_true(fabs(d.area_largest - largest) < largest_band);
    assert_true(fabs(d.area_mean - area / 3) < band / 3);
    assert_true(fabs(d.largest_fraction - largest / area) <
                largest_band / area + largest * band / (area * area));
    assert_true(fabs(d.largest_fraction - d.area_largest / d.area_total) < 1e-12);
    gs_frame_free(&f);
}

/* A crystal filling the box: one domain, the whole box (the blur mirrors at the walls, so the
   plateau reaches them), the largest share 1. */
static void a_crystal_filling_the_box_is_one_domain(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    gs_frame f = {0};
    fx_hex_box(&f, 40, 30);
    gs_domains d = measure(&f.snap, &def);
    double box = f.snap.lx * f.snap.ly;
    printf("crystal: %zu domain, area %.6g of the box's %.6g\n", d.count, d.area_total, box);
    assert_int_equal(d.count, 1);
    assert_true(fabs(d.area_total - box) < 1e-12 * box);
    assert_true(d.largest_fraction == 1.0 && d.area_mean == d.area_total);
    gs_frame_free(&f);
}

/* Patches cut by the walls: one across x = 0, one across the corner (lx, ly). The grid does not
   wrap, so each is one domain, of the area of its cells in the box within half a pixel along
   the outlines (two outlines of at most 2 (10 2R + 8 sqrt(3) R) each). */
static void a_patch_cut_by_a_wall_counts_once(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    gs_frame f = {0};
    fx_begin(&f, 0.06, 0.03);
    int a = fx_hex_patch(&f, -0.004, 0.01, 10, 8);
    int b = fx_hex_patch(&f, 0.052, 0.024, 10, 8);
    assert_true(a > 40 && a < 80 && b > 10 && b < 40);
    gs_domains d = measure(&f.snap, &def);
    double area = (a + b) * cell_area(), band = patch_perimeter(10, 8) * def.pixel;
    printf("cut patches: %zu domains, area %.4g m^2 (cells %.4g +- %.2g)\n", d.count, d.area_total,
           area, band);
    assert_int_equal(d.count, 2);
    assert_true(fabs(d.area_total - area) < band);
    /* a lone patch cut by the wall x = 0 alone: one domain too */
    fx_begin(&f, 0.06, 0.03);
    fx_hex_patch(&f, -0.004, 0.01, 10, 8);
    assert_int_equal(measure(&f.snap, &def).count, 1);
    gs_frame_free(&f);
}

/* Random mixtures of the full tray at C = 0.401 (1600 c's, 4000 p's) against the same c's in one
   crystal: the mixtures' c's touch only by chance, so their domains are many and small, a few
   c cells each (at least one domain per 16 c's), none holding a tenth of the domain area; the
   crystal is one domain of 1600 cells. That is the contrast between low and high C that the measure
   is for. */
static void a_random_mixture_gives_many_small_domains(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    gs_frame f = {0};
    for (uint64_t seed = 1; seed <= 5; seed++) {
        fx_random_mix(&f, 0.18, 0.09, 1600, 4000, seed);
        gs_domains d = measure(&f.snap, &def);
        printf("mixture %d: %zu domains, mean %.3g m^2 = %.2f c cells, largest share %.3f\n",
               (int)seed, d.count, d.area_mean, d.area_mean / cell_area(), d.largest_fraction);
        assert_true(d.count >= 100);
        assert_true(d.area_mean < 4 * cell_area());
        assert_true(d.largest_fraction < 0.1);
    }
    fx_begin(&f, 0.18, 0.09);
    assert_int_equal(fx_hex_patch(&f, 0.05, 0.02, 40, 40), 1600);
    gs_domains d = measure(&f.snap, &def);
    assert_int_equal(d.count, 1);
    assert_true(fabs(d.area_mean - 1600 * cell_area()) < patch_perimeter(40, 40) * def.pixel / 2);
    gs_frame_free(&f);
}

/* A lone c is no domain (its blurred peak, 0.39, is under the threshold, as for the MSW); two
   touching c's are one, and so is a touching triangle of three. */
static void a_lone_c_is_none_and_a_touching_pair_is_one(void **state)
{
    (void)state;
    gs_msw_def def = gs_msw_def_default();
    const double x[3] = {0.015, 0.015 + 2 * R, 0.015 + R};
    const double y[3] = {0.015, 0.015, 0.015 + sqrt(3.0) * R};
    gs_frame f = {0};
    for (int n = 1; n <= 3; n++) {
        fx_begin(&f, 0.03, 0.03);
        for (int k = 0; k < n; k++)
            fx_add(&f, x[k], y[k], GS_SPECIES_C);
        assert_int_equal(measure(&f.snap, &def).count, n == 1 ? 0 : 1);
    }
    gs_frame_free(&f);
}

/* On a hand-made mask: pixels that meet at a corner are one domain (8-connectivity), pixels
   with a pixel between them are two; no mask pixel is no domain, with NaN area and share. */
static void corner_neighbours_join_and_an_empty_mask_has_none(void **state)
{
    (void)state;
    uint8_t mask[5 * 4] = {0};
    double values[5 * 4] = {0};
    gs_scalar_field field = {.nx = 5,
                             .ny = 4,
                             .dx = 1e-3,
                             .dy = 2e-3,
                             .values = values,
                             .mask = mask,
                             .threshold = 0.45};
    gs_domains_workspace *ws;
    assert_int_equal(gs_domains_workspace_create(&ws), GS_OK);
    gs_domains d;
    assert_int_equal(gs_domains_compute(ws, &field, &d), GS_OK);
    assert_int_equal(d.count, 0);
    assert_true(d.area_total == 0 && isnan(d.area_mean) && isnan(d.largest_fraction));
    /* a diagonal chain (0,0) (1,1) (2,2) (3,3) and a lone pixel at (4,0) */
    for (int k = 0; k < 4; k++)
        mask[k * 5 + k] = 1;
    mask[4] = 1;
    assert_int_equal(gs_domains_compute(ws, &field, &d), GS_OK);
    assert_int_equal(d.count, 2);
    assert_true(fabs(d.area_total - 5 * 2e-6) < 1e-18);
    assert_true(fabs(d.area_largest - 4 * 2e-6) < 1e-18 && fabs(d.largest_fraction - 0.8) < 1e-15);
    /* (4,0) and (2,2) are two pixels apart: joining them takes (3,1) */
    mask[5 + 3] = 1;
    assert_int_equal(gs_domains_compute(ws, &field, &d), GS_OK);
    assert_int_equal(d.count, 1);
    assert_true(d.largest_fraction == 1.0);
    gs_domains_workspace_free(ws);
}

static void bad_input_is_rejected(void **state)
{
    (void)state;
    gs_domains_workspace *ws;
    assert_int_equal(gs_domains_workspace_create(&ws), GS_OK);
    gs_domains d;
    double values[4] = {0};
    uint8_t mask[4] = {0};
    gs_scalar_field field = {.nx = 2, .ny = 2, .dx = 1e-3, .dy = 1e-3, .values = values};
    assert_int_equal(gs_domains_compute(ws, &field, &d), GS_ERR_INVALID);
    field.mask = mask;
    field.dx = 0;
    assert_int_equal(gs_domains_compute(ws, &field, &d), GS_ERR_INVALID);
    field.dx = NAN;
    assert_int_equal(gs_domains_compute(ws, &field, &d), GS_ERR_INVALID);
    assert_int_equal(gs_domains_compute(ws, NULL, &d), GS_ERR_INVALID);
    assert_int_equal(gs_domains_workspace_create(NULL), GS_ERR_INVALID);
    gs_domains_workspace_free(ws);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(separated_patches_give_their_number_and_area),
        cmocka_unit_test(a_crystal_filling_the_box_is_one_domain),
        cmocka_unit_test(a_patch_cut_by_a_wall_counts_once),
        cmocka_unit_test(a_random_mixture_gives_many_small_domains),
        cmocka_unit_test(a_lone_c_is_none_and_a_touching_pair_is_one),
        cmocka_unit_test(corner_neighbours_join_and_an_empty_mask_has_none),
        cmocka_unit_test(bad_input_is_rejected),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
