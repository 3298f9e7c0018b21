#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>

#include "granseg/temperature.h"
#include "test_analysis_fixtures.h"

static void energies_split_into_drift_and_fluctuation(void **state)
{
    (void)state;
    gs_frame f = {0};
    fx_begin(&f, 0.02, 0.01);
    /* c's: drift (0.1, 0) plus +-0.02 in x and +-0.01 in y. */
    const double dvx[4] = {0.02, -0.02, 0.02, -0.02}, dvy[4] = {0.01, 0.01, -0.01, -0.01};
    for (int i = 0; i < 4; i++) {
        fx_add(&f, 0.002 + 0.003 * i, 0.005, GS_SPECIES_C);
        f.vx[i] = 0.1 + dvx[i];
        f.vy[i] = dvy[i];
    }
    fx_add(&f, 0.015, 0.005, GS_SPECIES_P);
    f.vx[4] = 0.3;
    f.vy[4] = -0.4;
    gs_temperature t[2];
    assert_int_equal(gs_temperature_compute(&f.snap, t), GS_OK);
    double m = FX_MC;
    assert_int_equal(t[GS_SPECIES_C].count, 4);
    assert_true(fabs(t[0].mean_vx - 0.1) < 1e-15 && fabs(t[0].mean_vy) < 1e-15);
    assert_true(fabs(t[0].fluct_x - 0.5 * m * 0.02 * 0.02) < 1e-12 * m);
    assert_true(fabs(t[0].fluct_y - 0.5 * m * 0.01 * 0.01) < 1e-12 * m);
    assert_true(fabs(t[0].fluct - (t[0].fluct_x + t[0].fluct_y)) < 1e-15 * m);
    /* Koenig: mean KE = drift KE + fluctuation KE. */
    assert_true(fabs(t[0].ke - (0.5 * m * 0.01 + t[0].fluct)) < 1e-12 * m);
    /* One p: all its energy is drift, none fluctuation. */
    assert_true(fabs(t[1].ke - 0.5 * FX_MP * 0.25) < 1e-15);
    assert_true(t[1].fluct == 0.0);
    gs_frame_free(&f);
}

static void missing_species_gives_nan_and_bad_input_fails(void **state)
{
    (void)state;
    gs_frame f = {0};
    fx_begin(&f, 0.02, 0.01);
    fx_add(&f, 0.01, 0.005, GS_SPECIES_C);
    f.vx[0] = 1;
    gs_temperature t[2];
    assert_int_equal(gs_temperature_compute(&f.snap, t), GS_OK);
    assert_int_equal(t[GS_SPECIES_P].count, 0);
    assert_true(isnan(t[GS_SPECIES_P].ke) && isnan(t[GS_SPECIES_P].fluct_x));
    f.vy[0] = NAN;
    assert_int_equal(gs_temperature_compute(&f.snap, t), GS_ERR_INVALID);
    f.vy[0] = 0;
    f.mass[0] = 0;
    assert_int_equal(gs_temperature_compute(&f.snap, t), GS_ERR_INVALID);
    f.mass[0] = FX_MC;
    f.radius[0] = -1;
    assert_int_equal(gs_temperature_compute(&f.snap, t), GS_ERR_INVALID);
    assert_int_equal(gs_temperature_compute(NULL, t), GS_ERR_INVALID);
    gs_frame_free(&f);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(energies_split_into_drift_and_fluctuation),
        cmocka_unit_test(missing_species_gives_nan_and_bad_input_fails),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
