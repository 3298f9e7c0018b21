/* The walls measure: exact first-layer counts and enrichments of hand-built snapshots, 1 for
   uniform placement within its binomial error, the maximum for a full wall layer, per-particle
   radii, and bad input. */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

#include <cmocka.h>

#include "granseg/walls.h"
#include "test_analysis_fixtures.h"

static const double R = FX_RC;

/* Ten c's in a 20 x 10 mm box: at x = R (touching x = 0), x = 2R (the layer's edge, still in),
   x = lx - 1.5 R, and one in the corner (R, R); at y = ly - 2R and y = 1.2 R; four in the bulk,
   two of them just past the layer (x = 2.0001 R, y = ly - 2.0001 R). So 4 in the x layer, 3 in
   the y layer. p's in the layers do not count. The strips make 2R / (lx - 2R) = 1.5 / 18.5 of
   the centres' accessible length in x, 1.5 / 8.5 in y. */
static void a_hand_built_snapshot_gives_the_exact_enrichment(void **state)
{
    (void)state;
    const double lx = 0.02, ly = 0.01;
    gs_frame f = {0};
    fx_begin(&f, lx, ly);
    const double c[10][2] = {
        {R, 0.005},          {2 * R, 0.004},          {lx - 1.5 * R, 0.006}, {R, R},
        {0.008, ly - 2 * R}, {0.012, 1.2 * R},        {0.010, 0.005},        {0.015, 0.003},
        {2.0001 * R, 0.007}, {0.006, ly - 2.0001 * R}};
    for (int i = 0; i < 10; i++)
        fx_add(&f, c[i][0], c[i][1], GS_SPECIES_C);
    fx_add(&f, FX_RP, 0.005, GS_SPECIES_P);
    fx_add(&f, 0.01, FX_RP, GS_SPECIES_P);
    gs_walls w;
    assert_int_equal(gs_walls_compute(&f.snap, &w), GS_OK);
    assert_int_equal(w.n_c, 10);
    assert_int_equal(w.n_x, 4);
    assert_int_equal(w.n_y, 3);
    double want_x = 4.0 / (10 * 1.5e-3 / 0.0185), want_y = 3.0 / (10 * 1.5e-3 / 0.0085);
    printf("c_x_walls %.6f (4.933333), c_y_walls %.6f (1.700000)\n", w.x_walls, w.y_walls);
    assert_true(fabs(w.x_walls - want_x) < 1e-12 * want_x);
    assert_true(fabs(w.y_walls - want_y) < 1e-12 * want_y);
    assert_true(fabs(want_x - 4.9333333333333) < 1e-9 && fabs(want_y - 1.7) < 1e-9);
    gs_frame_free(&f);
}

/* Centres uniform over the region a c's centre can reach: each of 100 placements of 4000 c's
   has a binomial count in each layer, so the enrichment has mean 1 and standard deviation
   sqrt((1 - q) / (N q)) per placement (q = 2R / (L - 2R)): 0.084 in x, 0.057 in y on a
   45 x 22.5 mm box. The mean over the placements is 1 within 4 standard errors (0.033, 0.023),
   and the scatter between placements is the binomial one within 0.75 to 1.25 (where the sample
   standard deviation of 100 normal values falls with probability 0.9996, chi-square with 99
   degrees of freedom): a wrong strip width or a wrong accessible length moves the mean, a
   count that is not one per c changes the scatter. */
static void uniform_placement_gives_one_within_its_error(void **state)
{
    (void)state;
    const double lx = 0.045, ly = 0.0225;
    const int n = 4000, placements = 100;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 29);
    gs_frame f = {0};
    double sum[2] = {0, 0}, sum2[2] = {0, 0};
    for (int k = 0; k < placements; k++) {
        fx_begin(&f, lx, ly);
        for (int i = 0; i < n; i++)
            fx_add(&f, R + (lx - 2 * R) * gsl_rng_uniform(rng),
                   R + (ly - 2 * R) * gsl_rng_uniform(rng), GS_SPECIES_C);
        gs_walls w;
        assert_int_equal(gs_walls_compute(&f.snap, &w), GS_OK);
        const double e[2] = {w.x_walls, w.y_walls};
        for (int a = 0; a < 2; a++) {
            sum[a] += e[a];
            sum2[a] += e[a] * e[a];
        }
    }
    const double len[2] = {lx, ly};
    for (int a = 0; a < 2; a++) {
        double q = 2 * R / (len[a] - 2 * R), sd = sqrt((1 - q) / (n * q));
        double mean = sum[a] / placements;
        double scatter = sqrt((sum2[a] - placements * mean * mean) / (placements - 1));
        printf("%s walls: mean %.4f (1 +- %.4f), scatter %.4f (binomial %.4f)\n", a ? "y" : "x",
               mean, sd / sqrt(placements), scatter, sd);
        assert_true(fabs(mean - 1) < 4 * sd / sqrt(placements));
        assert_true(scatter > 0.75 * sd && scatter < 1.25 * sd);
    }
    gs_frame_free(&f);
    gsl_rng_free(rng);
}

/* Every c in one wall layer gives the largest value, the inverse strip share (L - 2R) / (2R):
   12.33 at the end walls of a 20 mm box and 7.33 at its 12.5 mm side walls. */
static void every_c_in_one_wall_layer_gives_the_maximum(void **state)
{
    (void)state;
    const double lx = 0.02, ly = 0.0125;
    gs_frame f = {0};
    fx_begin(&f, lx, ly);
    for (int i = 0; i < 7; i++) /* touching x = 0, in a column along y, away from the y layers */
        fx_add(&f, R, 3 * R + 1.3 * R * i, GS_SPECIES_C);
    gs_walls w;
    assert_int_equal(gs_walls_compute(&f.snap, &w), GS_OK);
    assert_int_equal(w.n_x, 7);
    assert_int_equal(w.n_y, 0);
    assert_true(fabs(w.x_walls - 0.0185 / 1.5e-3) < 1e-12 * w.x_walls);
    assert_true(w.y_walls == 0);
    fx_begin(&f, lx, ly);
    for (int i = 0; i < 8; i++) /* both side walls, half at each, away from the x layers */
        fx_add(&f, 4 * R + 2 * R * i, i % 2 ? ly - R : 1.5 * R, GS_SPECIES_C);
    assert_int_equal(gs_walls_compute(&f.snap, &w), GS_OK);
    assert_int_equal(w.n_y, 8);
    assert_true(fabs(w.y_walls - 0.011 / 1.5e-3) < 1e-12 * w.y_walls);
    printf("maxima: x %.4f, y %.4f\n", 0.0185 / 1.5e-3, w.y_walls);
    gs_frame_free(&f);
}

/* With radii of their own each c has its own layer (2 R_i) and its own share; the expected
   count is their sum. A c of 1.2 R at x = 2.3 R is in its layer (2.4 R), one of 0.8 R at
   x = 1.7 R is not (1.6 R). */
static void each_c_has_the_layer_of_its_own_radius(void **state)
{
    (void)state;
    const double lx = 0.02, ly = 0.01;
    gs_frame f = {0};
    fx_begin(&f, lx, ly);
    fx_add(&f, 2.3 * R, 0.005, GS_SPECIES_C);
    f.radius[0] = 1.2 * R;
    fx_add(&f, 1.7 * R, 0.004, GS_SPECIES_C);
    f.radius[1] = 0.8 * R;
    fx_add(&f, 0.01, 0.005, GS_SPECIES_C);
    gs_walls w;
    assert_int_equal(gs_walls_compute(&f.snap, &w), GS_OK);
    assert_int_equal(w.n_x, 1);
    double expected = 2.4 * R / (lx - 2.4 * R) + 1.6 * R / (lx - 1.6 * R) + 2 * R / (lx - 2 * R);
    assert_true(fabs(w.expected_x - expected) < 1e-15);
    assert_true(fabs(w.x_walls - 1 / expected) < 1e-12 / expected);
    gs_frame_free(&f);
}

static void no_c_gives_nan_and_bad_input_fails(void **state)
{
    (void)state;
    gs_frame f = {0};
    fx_begin(&f, 0.02, 0.01);
    fx_add(&f, 0.01, 0.005, GS_SPECIES_P);
    gs_walls w;
    assert_int_equal(gs_walls_compute(&f.snap, &w), GS_OK);
    assert_int_equal(w.n_c, 0);
    assert_true(isnan(w.x_walls) && isnan(w.y_walls));
    fx_add(&f, 0.01, 0.005, GS_SPECIES_C);
    f.x[1] = NAN;
    assert_int_equal(gs_walls_compute(&f.snap, &w), GS_ERR_INVALID);
    f.x[1] = 0.01;
    f.radius[1] = 0;
    assert_int_equal(gs_walls_compute(&f.snap, &w), GS_ERR_INVALID);
    f.radius[1] = 0.006; /* wider than the 10 mm box */
    assert_int_equal(gs_walls_compute(&f.snap, &w), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "does not fit"));
    assert_int_equal(gs_walls_compute(NULL, &w), GS_ERR_INVALID);
    gs_frame_free(&f);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(a_hand_built_snapshot_gives_the_exact_enrichment),
        cmocka_unit_test(uniform_placement_gives_one_within_its_error),
        cmocka_unit_test(every_c_in_one_wall_layer_gives_the_maximum),
        cmocka_unit_test(each_c_has_the_layer_of_its_own_radius),
        cmocka_unit_test(no_c_gives_nan_and_bad_input_fails),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
