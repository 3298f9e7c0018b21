/* The shape of the c domains of the MSW mask and the mask's persistence: hand-made masks give
   their blocks' exact moments; patches of c's elongated along y (a rectangle, an ellipse, a
   stripe across the tray) give their analytic aspect ratio within the mask's pixel error, a
   disk gives 1, a configuration and its mirror image in the diagonal give reciprocal values; a
   frozen configuration persists wholly and a stripe shifted by whole pixels keeps the share its
   width predicts; the persistence's state survives a checkpoint. */
#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>

#include <cmocka.h>

#include "granseg/domains.h"
#include "granseg/measures.h"
#include "granseg/msw.h"
#include "test_analysis_fixtures.h"

static const double R = FX_RC;

static gs_domains measure(const gs_snapshot *s)
{
    gs_msw_def def = gs_msw_def_default();
    gs_msw_workspace *msw;
    gs_domains_workspace *ws;
    assert_int_equal(gs_msw_workspace_create(&msw), GS_OK);
    assert_int_equal(gs_domains_workspace_create(&ws), GS_OK);
    gs_msw_result r;
    assert_int_equal(gs_msw_compute(msw, &def, s, &r), GS_OK);
    gs_domains d;
    assert_int_equal(gs_domains_compute(ws, gs_msw_field(msw), &d), GS_OK);
    gs_domains_workspace_free(ws);
    gs_msw_workspace_free(msw);
    return d;
}

/* sqrt(I_yy / I_xx) of the union of such a patch's hexagonal cells: rows of width W = per_row
   2R stacked over H = rows sqrt(3) R, every other row shifted by R, so that (for an even number
   of rows) I_xx / A = W^2 / 12 + R^2 / 4 and I_yy / A = H^2 / 12; `grow` moves every edge out
   by that much (negative: in), which bounds what a mask whose edge lies within half a pixel
   of the cells' outline can give. */
static double patch_aspect(int per_row, int rows, double grow_x, double grow_y)
{
    double w = per_row * 2 * R + 2 * grow_x, h = rows * sqrt(3.0) * R + 2 * grow_y;
    return sqrt((h * h / 12) / (w * w / 12 + R * R / 4));
}

/* Blocks of pixels on a hand-made mask: an a x b block has I_xx / A = a^2 dx^2 / 12 and
   I_yy / A = b^2 dy^2 / 12 exactly, so its anisotropy is b dy / (a dx); a single pixel gives
   dy / dx; two blocks give the area-weighted geometric mean and the summed-moment ratio
   computed by hand. */
static void pixel_blocks_give_their_exact_moments(void **state)
{
    (void)state;
    enum { NX = 12, NY = 9 };
    uint8_t mask[NX * NY] = {0};
    double values[NX * NY] = {0};
    gs_scalar_field field = {.nx = NX,
                             .ny = NY,
                             .dx = 1e-3,
                             .dy = 1e-3,
                             .values = values,
                             .mask = mask,
                             .threshold = 0.45};
    gs_domains_workspace *ws;
    assert_int_equal(gs_domains_workspace_create(&ws), GS_OK);
    gs_domains d;
    assert_int_equal(gs_domains_compute(ws, &field, &d), GS_OK);
    assert_true(isnan(d.anisotropy) && isnan(d.anisotropy_sum));
    /* one pixel: square, then 1 x 2 mm */
    mask[3 * NX + 5] = 1;
    assert_int_equal(gs_domains_compute(ws, &field, &d), GS_OK);
    assert_true(fabs(d.anisotropy - 1) < 1e-15 && fabs(d.anisotropy_sum - 1) < 1e-15);
    field.dy = 2e-3;
    assert_int_equal(gs_domains_compute(ws, &field, &d), GS_OK);
    assert_true(fabs(d.anisotropy - 2) < 1e-14 && fabs(d.anisotropy_sum - 2) < 1e-14);
    field.dy = 1e-3;
    mask[3 * NX + 5] = 0;
    /* a 2 x 6 block at columns 1-2, rows 1-6: 3 */
    for (int j = 1; j <= 6; j++)
        for (int i = 1; i <= 2; i++)
            mask[j * NX + i] = 1;
    assert_int_equal(gs_domains_compute(ws, &field, &d), GS_OK);
    assert_int_equal(d.count, 1);
    assert_true(fabs(d.anisotropy - 3) < 1e-14 && fabs(d.anisotropy_sum - 3) < 1e-14);
    /* and a 4 x 1 block at columns 6-9, row 8 (0.25): by hand, exp((12 ln 3 + 4 ln 0.25) / 16)
       and sqrt((36 + 1/3) / (4 + 16/3)) = sqrt(109 / 28) */
    for (int i = 6; i <= 9; i++)
        mask[8 * NX + i] = 1;
    assert_int_equal(gs_domains_compute(ws, &field, &d), GS_OK);
    assert_int_equal(d.count, 2);
    double geometric = exp((12 * log(3.0) + 4 * log(0.25)) / 16), summed = sqrt(109.0 / 28);
    printf("blocks 2 x 6 and 4 x 1: %.15f (%.15f), %.15f (%.15f)\n", d.anisotropy, geometric,
           d.anisotropy_sum, summed);
    assert_true(fabs(d.anisotropy - geometric) < 1e-14);
    assert_true(fabs(d.anisotropy_sum - summed) < 1e-14);
    gs_domains_workspace_free(ws);
}

/* A rectangle of 8 x 26 hexagonal rows (12 mm across x, 33.8 mm along y) in the quarter tray: its
   aspect ratio sqrt(I_yy / I_xx) = 2.79 within what an edge half a pixel out or in gives; the
   same patch turned (26 x 8 rows) gives a value below 1, and lies within its own bounds. */
static void a_rectangle_elongated_along_y_gives_its_aspect_ratio(void **state)
{
    (void)state;
    double half = gs_msw_def_default().pixel / 2;
    gs_frame f = {0};
    fx_begin(&f, 0.09, 0.045);
    assert_int_equal(fx_hex_patch(&f, 0.04, 0.005, 8, 26), 8 * 26);
    gs_domains d = measure(&f.snap);
    double exact = patch_aspect(8, 26, 0, 0), lo = patch_aspect(8, 26, half, -half),
           hi = patch_aspect(8, 26, -half, half);
    printf("rectangle 8 x 26: %.4f, sum %.4f (cells %.4f, %.4f ... %.4f)\n", d.anisotropy,
           d.anisotropy_sum, exact, lo, hi);
    assert_int_equal(d.count, 1);
    assert_true(d.anisotropy > lo && d.anisotropy < hi);
    assert_true(d.anisotropy == d.anisotropy_sum); /* one domain: the two agree */
    fx_begin(&f, 0.09, 0.045);
    assert_int_equal(fx_hex_patch(&f, 0.02, 0.015, 26, 8), 26 * 8);
    d = measure(&f.snap);
    lo = patch_aspect(26, 8, half, -half);
    hi = patch_aspect(26, 8, -half, half);
    printf("rectangle 26 x 8: %.4f (%.4f ... %.4f)\n", d.anisotropy, lo, hi);
    assert_true(d.anisotropy > lo && d.anisotropy < hi && hi < 1);
    gs_frame_free(&f);
}

/* The c's of a hexagonal lattice whose centres lie in an ellipse of semi-axes a along x and b
   along y: a domain of aspect ratio b / a (I_yy / I_xx = b^2 / a^2), within what its outline one
   pixel out or in gives (half a pixel for the mask's edge, half for the lattice's cells about
   the curve); the disk (a = b) gives 1 within the same error. */
static void an_ellipse_gives_its_axis_ratio_and_a_disk_one(void **state)
{
    (void)state;
    double p = gs_msw_def_default().pixel;
    const double axes[3][2] = {{5e-3, 15e-3}, {6e-3, 12e-3}, {10e-3, 10e-3}};
    gs_frame f = {0};
    for (int k = 0; k < 3; k++) {
        double a = axes[k][0], b = axes[k][1], cx = 0.045, cy = 0.0225;
        fx_begin(&f, 0.09, 0.045);
        for (int j = -40; j <= 40; j++)
            for (int i = -40; i <= 40; i++) {
                double x = cx + 2 * R * (i + 0.5 * (j & 1)), y = cy + sqrt(3.0) * R * j;
                double u = (x - cx) / a, v = (y - cy) / b;
                if (u * u + v * v <= 1)
                    fx_add(&f, x, y, GS_SPECIES_C);
            }
        gs_domains d = measure(&f.snap);
        double lo = (b - p) / (a + p), hi = (b + p) / (a - p);
        printf("ellipse %.0f x %.0f mm: %.4f (b / a %.4f, %.4f ... %.4f), %zu domain\n", a * 1e3,
               b * 1e3, d.anisotropy, b / a, lo, hi, d.count);
        assert_int_equal(d.count, 1);
        assert_true(d.anisotropy > lo && d.anisotropy < hi);
    }
    gs_frame_free(&f);
}

/* Stripes across the tray: 3 stripes of 6 c's per row, 26 rows from y = R to Ly - R (the
   walls' own stripe of the tray): each one domain from wall to wall (the blur mirrors at the
   walls, so the mask reaches them) whose aspect ratio is sqrt((Ly^2 / 12) / (W^2 / 12 +
   R^2 / 4)) within half a pixel at its x edges, and so is their mean: 3.5 to 4.1 for stripes
   9 mm wide across 34 mm, well above the 1.5 that claim R3 asks of stripes. */
static void stripes_across_the_tray_are_elongated_along_y(void **state)
{
    (void)state;
    double half = gs_msw_def_default().pixel / 2, h = sqrt(3.0) * R, ly = 2 * R + 25 * h;
    gs_frame f = {0};
    fx_begin(&f, 0.09, ly);
    for (int k = 0; k < 3; k++)
        assert_int_equal(fx_hex_patch(&f, 0.01 + 0.028 * k, R, 6, 26), 6 * 26);
    gs_domains d = measure(&f.snap);
    /* the rows span ly rather than 26 h: the cells' aspect with that height */
    double grow_y = (ly - 26 * h) / 2;
    double lo = patch_aspect(6, 26, half, grow_y), hi = patch_aspect(6, 26, -half, grow_y);
    printf("3 stripes across the tray: %zu domains, %.4f, sum %.4f (cells %.4f, %.4f ... %.4f)\n",
           d.count, d.anisotropy, d.anisotropy_sum, patch_aspect(6, 26, 0, grow_y), lo, hi);
    assert_int_equal(d.count, 3);
    assert_true(d.anisotropy > lo && d.anisotropy < hi);
    assert_true(d.anisotropy_sum > lo && d.anisotropy_sum < hi);
    assert_true(lo > 1.5);
    gs_frame_free(&f);
}

/* A configuration and its mirror image in the diagonal (x <-> y, lx <-> ly, on a grid of square
   pixels) give reciprocal anisotropies, so isotropic ensembles centre on 1: over five random
   mixtures at C = 0.401, which the geometric mean keeps, where the arithmetic mean of a
   ratio r and 1/r would be (r + 1/r) / 2 > 1. */
static void a_mirror_image_in_the_diagonal_gives_the_reciprocal(void **state)
{
    (void)state;
    gs_frame f = {0}, g = {0};
    for (uint64_t seed = 1; seed <= 5; seed++) {
        fx_random_mix(&f, 0.09, 0.045, 400, 1000, seed);
        fx_begin(&g, f.snap.ly, f.snap.lx);
        for (size_t k = 0; k < f.snap.n; k++)
            fx_add(&g, f.y[k], f.x[k], f.species[k]);
        gs_domains a = measure(&f.snap), b = measure(&g.snap);
        printf("mixture %d: %zu domains, %.4f and mirrored %.4f, product %.15f\n", (int)seed,
               a.count, a.anisotropy, b.anisotropy, a.anisotropy * b.anisotropy);
        assert_true(a.count > 20 && a.count == b.count);
        assert_true(fabs(a.anisotropy * b.anisotropy - 1) < 1e-12);
        assert_true(fabs(a.anisotropy_sum * b.anisotropy_sum - 1) < 1e-12);
    }
    gs_frame_free(&f);
    gs_frame_free(&g);
}

/* A measure set with mask_persistence alone, evaluated every sample. */
static gs_measure_set *persistence_set(void)
{
    gs_sample_def d = gs_sample_def_default();
    d.measures = GS_MEASURE_MASK_PERSISTENCE;
    d.msw_interval = 0;
    gs_measure_set *set;
    assert_int_equal(gs_measure_set_create(&d, NULL, &set), GS_OK);
    assert_int_equal(gs_measure_set_column_count(set), 2);
    assert_string_equal(gs_measure_set_column_name(set, 0), "mask_persistence_c");
    assert_string_equal(gs_measure_set_column_name(set, 1), "mask_persistence_dt");
    return set;
}

/* gs_mask_persistence on hand-made masks: 7 of 10 current pixels set before give 0.7, whatever
   the previous mask holds elsewhere; an empty current mask gives NaN, an empty previous one 0. */
static void persistence_counts_the_kept_pixels(void **state)
{
    (void)state;
    uint8_t prev[20] = {0}, cur[20] = {0};
    for (int k = 0; k < 10; k++)
        cur[k] = 1;
    for (int k = 3; k < 20; k++)
        prev[k] = 1;
    double p;
    assert_int_equal(gs_mask_persistence(prev, cur, 20, &p), GS_OK);
    assert_true(fabs(p - 0.7) < 1e-15);
    assert_int_equal(gs_mask_persistence(cur, cur, 20, &p), GS_OK);
    assert_true(p == 1);
    uint8_t none[20] = {0};
    assert_int_equal(gs_mask_persistence(prev, none, 20, &p), GS_OK);
    assert_true(isnan(p));
    assert_int_equal(gs_mask_persistence(none, cur, 20, &p), GS_OK);
    assert_true(p == 0);
    assert_int_equal(gs_mask_persistence(NULL, cur, 20, &p), GS_ERR_INVALID);
    assert_int_equal(gs_mask_persistence(prev, cur, 20, NULL), GS_ERR_INVALID);
}

/* A frozen configuration: empty at the first evaluation, then persistence 1 and the time
   between the evaluations. A stripe across the tray shifted along x by k whole pixels keeps
   1 - k dx / MSW of its mask (each row's run loses k pixels; MSW is the mean run, one run a
   row), exactly, and within what W +- one pixel gives of the stripe's width W. */
static void a_frozen_mask_persists_and_a_shifted_stripe_keeps_its_overlap(void **state)
{
    (void)state;
    double h = sqrt(3.0) * R;
    gs_frame f = {0};
    fx_begin(&f, 0.09, 2 * R + 25 * h);
    assert_int_equal(fx_hex_patch(&f, 0.03, R, 10, 26), 10 * 26);
    gs_measure_set *set = persistence_set();
    double row[2];
    f.snap.time = 1.0;
    assert_int_equal(gs_measure_set_evaluate(set, &f.snap, row), GS_OK);
    assert_true(isnan(row[0]) && isnan(row[1]));
    f.snap.time = 1.5;
    assert_int_equal(gs_measure_set_evaluate(set, &f.snap, row), GS_OK);
    assert_true(row[0] == 1 && fabs(row[1] - 0.5) < 1e-15);
    gs_measure_set_free(set);

    gs_msw_def def = gs_msw_def_default();
    gs_msw_workspace *msw;
    assert_int_equal(gs_msw_workspace_create(&msw), GS_OK);
    gs_msw_result r;
    assert_int_equal(gs_msw_compute(msw, &def, &f.snap, &r), GS_OK);
    const gs_scalar_field *field = gs_msw_field(msw);
    double dx = field->dx, w = 10 * 2 * R;
    assert_int_equal(r.domains, field->ny); /* one run a row */
    for (int k = 1; k <= 4; k++) {
        set = persistence_set();
        f.snap.time = 0;
        assert_int_equal(gs_measure_set_evaluate(set, &f.snap, row), GS_OK);
        gs_frame g = {0};
        fx_begin(&g, f.snap.lx, f.snap.ly);
        for (size_t q = 0; q < f.snap.n; q++)
            fx_add(&g, f.x[q] + k * dx, f.y[q], GS_SPECIES_C);
        g.snap.time = 0.838;
        assert_int_equal(gs_measure_set_evaluate(set, &g.snap, row), GS_OK);
        double exact = 1 - k * dx / r.msw, lo = 1 - k * dx / (w - dx), hi = 1 - k * dx / (w + dx);
        printf("stripe of %.1f mm shifted by %d pixels: %.6f (1 - k dx / MSW %.6f; %.4f ... "
               "%.4f)\n",
               w * 1e3, k, row[0], exact, lo, hi);
        assert_true(fabs(row[0] - exact) < 1e-12);
        assert_true(row[0] > lo && row[0] < hi);
        assert_true(fabs(row[1] - 0.838) < 1e-15);
        gs_measure_set_free(set);
        gs_frame_free(&g);
    }
    gs_msw_workspace_free(msw);
    gs_frame_free(&f);
}

/* The previous mask is state: a set saved after one evaluation and restored into a fresh set
   gives the next row's bytes; restored from a truncated or damaged state it is refused; a set
   without the measure keeps the 56 bytes of the schedules alone. */
static void the_previous_mask_survives_a_checkpoint(void **state)
{
    (void)state;
    gs_frame f = {0}, g = {0};
    fx_random_mix(&f, 0.09, 0.045, 400, 1400, 7);
    fx_random_mix(&g, 0.09, 0.045, 400, 1400, 8);
    gs_measure_set *a = persistence_set(), *b = persistence_set(), *c = persistence_set();
    double ra[2], rb[2];
    f.snap.time = 2.0;
    assert_int_equal(gs_measure_set_evaluate(a, &f.snap, ra), GS_OK);
    char *buf = NULL;
    size_t size = 0;
    FILE *out = open_memstream(&buf, &size);
    assert_int_equal(gs_measure_set_save(a, out), GS_OK);
    fclose(out);
    size_t nx = (size_t)lround(0.09 / gs_msw_def_default().pixel),
           ny = (size_t)lround(0.045 / gs_msw_def_default().pixel);
    assert_int_equal(size, 56 + 32 + nx * ny);
    FILE *in = fmemopen(buf, size, "rb");
    assert_int_equal(gs_measure_set_load(b, in), GS_OK);
    fclose(in);
    g.snap.time = 2.838;
    assert_int_equal(gs_measure_set_evaluate(a, &g.snap, ra), GS_OK);
    assert_int_equal(gs_measure_set_evaluate(b, &g.snap, rb), GS_OK);
    printf("two mixtures: persistence %.4f over %.3f s, restored %.4f\n", ra[0], ra[1], rb[0]);
    assert_true(ra[0] > 0 && ra[0] < 1);
    assert_memory_equal(ra, rb, sizeof ra);
    in = fmemopen(buf, size - 1, "rb");
    assert_int_equal(gs_measure_set_load(c, in), GS_ERR_PARSE);
    fclose(in);
    buf[size - 1] = 2;
    in = fmemopen(buf, size, "rb");
    assert_int_equal(gs_measure_set_load(c, in), GS_ERR_PARSE);
    fclose(in);
    free(buf);
    gs_sample_def d = gs_sample_def_default();
    d.measures = GS_MEASURE_DOMAINS;
    gs_measure_set *plain;
    assert_int_equal(gs_measure_set_create(&d, NULL, &plain), GS_OK);
    out = open_memstream(&buf, &size);
    assert_int_equal(gs_measure_set_save(plain, out), GS_OK);
    fclose(out);
    assert_int_equal(size, 56);
    free(buf);
    gs_measure_set_free(plain);
    gs_measure_set_free(a);
    gs_measure_set_free(b);
    gs_measure_set_free(c);
    gs_frame_free(&f);
    gs_frame_free(&g);
}

/* domain_shape in a measure set: its columns after end_walls', on msw's schedule, equal to
   gs_domains_compute's anisotropies of the very field msw computes. */
static void domain_shape_follows_msw(void **state)
{
    (void)state;
    gs_sample_def d = gs_sample_def_default();
    char why[256];
    const gs_param *p =
        gs_param_find(gs_sample_params, gs_sample_param_count, "sample", "measures");
    assert_int_equal(gs_param_parse(p, &d, "mask_persistence, domain_shape, end_walls, domains",
                                    why, sizeof why),
                     GS_OK);
    assert_int_equal(d.measures, GS_MEASURE_DOMAINS | GS_MEASURE_END_WALLS |
                                     GS_MEASURE_DOMAIN_SHAPE | GS_MEASURE_MASK_PERSISTENCE);
    gs_measure_set *set;
    assert_int_equal(gs_measure_set_create(&d, NULL, &set), GS_OK);
    const char *names[10] = {
        "domains_c",           "domain_area_c",           "largest_domain_fraction",
        "end_gap_left",        "end_gap_right",           "bulk_area_fraction",
        "domain_anisotropy_c", "domain_anisotropy_sum_c", "mask_persistence_c",
        "mask_persistence_dt"};
    assert_int_equal(gs_measure_set_column_count(set), 10);
    for (int k = 0; k < 10; k++)
        assert_string_equal(gs_measure_set_column_name(set, (size_t)k), names[k]);
    gs_frame f = {0};
    fx_random_mix(&f, 0.045, 0.03, 150, 300, 3);
    gs_domains dm = measure(&f.snap);
    double row[10];
    const double times[3] = {0, 0.01, 0.0209};
    for (int k = 0; k < 3; k++) {
        f.snap.time = times[k];
        assert_int_equal(gs_measure_set_evaluate(set, &f.snap, row), GS_OK);
        int on_grid = k != 1;
        assert_true((!isnan(row[6])) == on_grid && (!isnan(row[0])) == on_grid);
        if (on_grid)
            assert_true(row[6] == dm.anisotropy && row[7] == dm.anisotropy_sum);
        assert_true((!isnan(row[8])) == (k == 2) && (!isnan(row[9])) == (k == 2));
    }
    assert_true(row[8] == 1 && fabs(row[9] - 0.0209) < 1e-15);
    gs_measure_set_free(set);
    gs_frame_free(&f);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(pixel_blocks_give_their_exact_moments),
        cmocka_unit_test(a_rectangle_elongated_along_y_gives_its_aspect_ratio),
        cmocka_unit_test(an_ellipse_gives_its_axis_ratio_and_a_disk_one),
        cmocka_unit_test(stripes_across_the_tray_are_elongated_along_y),
        cmocka_unit_test(a_mirror_image_in_the_diagonal_gives_the_reciprocal),
        cmocka_unit_test(persistence_counts_the_kept_pixels),
        cmocka_unit_test(a_frozen_mask_persists_and_a_shifted_stripe_keeps_its_overlap),
        cmocka_unit_test(the_previous_mask_survives_a_checkpoint),
        cmocka_unit_test(domain_shape_follows_msw),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
