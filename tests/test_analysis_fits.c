#include <gsl/gsl_errno.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>

#include "granseg/fits.h"

static void exponential_recovers_the_limit_within_its_error(void **state)
{
    (void)state;
    /* 50 noisy realisations of an available-area-like series sampled every 0.838 s: the
     * z-scores of y_inf must look like a unit normal (rms near 1, none beyond 4). */
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 12345);
    enum { N = 240, RUNS = 50 };
    double t[N], y[N], z2 = 0, zmax = 0;
    for (int run = 0; run < RUNS; run++) {
        for (int i = 0; i < N; i++) {
            t[i] = 0.838 * i;
            y[i] = 0.62 + (0.48 - 0.62) * exp(-t[i] / 25.0) + gsl_ran_gaussian(rng, 0.004);
        }
        if (run == 0) /* a NaN where a measure was not due is skipped */
            y[7] = NAN;
        gs_fit_exp f;
        assert_int_equal(gs_fit_exponential(N, t, y, &f), GS_OK);
        assert_true(f.converged);
        assert_int_equal(f.points, run == 0 ? N - 1 : N);
        assert_true(f.y_inf_err > 1e-4 && f.y_inf_err < 1e-3);
        double z = (f.y_inf - 0.62) / f.y_inf_err;
        z2 += z * z;
        zmax = fmax(zmax, fabs(z));
        assert_true(fabs(f.tau - 25.0) < 4 * f.tau_err);
        assert_true(fabs(f.rms - 0.004) < 0.001);
    }
    double zrms = sqrt(z2 / RUNS);
    assert_true(zrms > 0.7 && zrms < 1.3);
    assert_true(zmax < 4);
    gsl_rng_free(rng);
}

static void exponential_without_a_limit_says_so(void **state)
{
    (void)state;
    double t[50], y[50];
    for (int i = 0; i < 50; i++) {
        t[i] = i;
        y[i] = 0.01 * i; /* growing without bound */
    }
    gs_fit_exp f;
    assert_int_equal(gs_fit_exponential(50, t, y, &f), GS_ERR_NUMERIC);
    assert_false(f.converged);
    assert_int_equal(gs_fit_exponential(3, t, y, &f), GS_ERR_INVALID);
    assert_int_equal(gs_fit_exponential(50, NULL, y, &f), GS_ERR_INVALID);
}

static void sigmoid_and_square_root_are_told_apart(void **state)
{
    (void)state;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 99);
    enum { N = 24 };
    double c[N], y[N];
    for (int i = 0; i < N; i++) {
        c[i] = 0.40 + 0.34 * i / (N - 1);
        y[i] = 0.002 + 0.010 / (1 + exp(-(c[i] - 0.58) / 0.025)) + gsl_ran_gaussian(rng, 1e-4);
    }
    gs_fit_sigmoid s;
    assert_int_equal(gs_fit_sigmoid_compute(N, c, y, &s), GS_OK);
    assert_true(s.converged);
    assert_true(fabs(s.c_mid - 0.58) < 4 * s.c_mid_err && s.c_mid_err < 0.005);
    assert_true(fabs(s.width - 0.025) < 4 * s.width_err);
    assert_true(fabs(s.low - 0.002) < 4 * s.low_err && fabs(s.high - 0.012) < 4 * s.high_err);
    gs_fit_sqrt q;
    assert_int_equal(gs_fit_reis_mullin(N, c, y, &q), GS_OK);
    /* The sigmoid data are fitted much better by the sigmoid. */
    assert_true(s.rss < 0.25 * q.rss);

    /* Square-root data: the Reis-Mullin fit finds its threshold and constants. */
    for (int i = 0; i < N; i++)
        y[i] = 0.003 + (c[i] > 0.55 ? 0.02 * sqrt(c[i] - 0.55) : 0) + gsl_ran_gaussian(rng, 5e-5);
    assert_int_equal(gs_fit_reis_mullin(N, c, y, &q), GS_OK);
    assert_true(fabs(q.c_t - 0.55) < 0.01);
    assert_true(fabs(q.b - 0.003) < 1e-4 && fabs(q.d - 0.02) < 1e-3);
    assert_true(q.rms < 1e-4);
    assert_int_equal(gs_fit_reis_mullin(2, c, y, &q), GS_ERR_INVALID);
    assert_int_equal(gs_fit_sigmoid_compute(4, c, y, &s), GS_ERR_INVALID);
    gsl_rng_free(rng);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(exponential_recovers_the_limit_within_its_error),
        cmocka_unit_test(exponential_without_a_limit_says_so),
        cmocka_unit_test(sigmoid_and_square_root_are_told_apart),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
