/* The simulation against analytic results of the model (src/sim/README.md). */
#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

#include <cmocka.h>
#include <gsl/gsl_multifit.h>

#include "granseg/sim.h"
#include "support/sim_fixtures.h"

static gs_sim_def noiseless(void)
{
    gs_sim_def d = gs_sim_def_default();
    for (int s = 0; s < GS_SPECIES_COUNT; s++)
        d.species[s].sigma_x = d.species[s].sigma_y = 0;
    return d;
}

/* x(t) - mean = a cos wt + b sin wt over whole periods; amplitude and lag behind the tray's
   displacement -A cos wt. */
static void fit_oscillation_at(int species, double *amplitude, double *lag, double *expected_amp,
                               double *expected_lag, int integrator, double update_fraction)
{
    gs_sim_def d = noiseless();
    d.integrator = integrator;
    d.update_fraction = update_fraction;
    double w = 2 * M_PI * d.tray_frequency;
    double tau = d.species[species].mass / d.species[species].gamma;
    double U = d.tray_amplitude * w;
    /* start on the settled velocity v_p(0) so that no transient has to die out */
    double vp0 = U * (0 - w * tau) / (1 + w * w * tau * tau);
    gs_sim *sim = lone_particle(&d, species, 0.09, 0.045, vp0, 0, 1);
    assert_non_null(sim);
    int periods = 4, per = 200, m = periods * per;
    double T = 1 / d.tray_frequency;
    /* least squares x = c0 + c1 t + a cos wt + b sin wt: the trend absorbs any slow drift */
    gsl_matrix *X = gsl_matrix_alloc((size_t)m, 4), *cov = gsl_matrix_alloc(4, 4);
    gsl_vector *y = gsl_vector_alloc((size_t)m), *coef = gsl_vector_alloc(4);
    for (int k = 0; k < m; k++) {
        double t = (k + 0.5) * T / per;
        assert_int_equal(gs_sim_advance(sim, t), GS_OK);
        gs_snapshot snap;
        gs_sim_snapshot(sim, &snap);
        gsl_matrix_set(X, (size_t)k, 0, 1);
        gsl_matrix_set(X, (size_t)k, 1, t);
        gsl_matrix_set(X, (size_t)k, 2, cos(w * t));
        gsl_matrix_set(X, (size_t)k, 3, sin(w * t));
        gsl_vector_set(y, (size_t)k, snap.x[0] - 0.09);
    }
    double chisq;
    gsl_multifit_linear_workspace *ws = gsl_multifit_linear_alloc((size_t)m, 4);
    gsl_multifit_linear(X, y, coef, cov, &chisq, ws);
    double a = gsl_vector_get(coef, 2), b = gsl_vector_get(coef, 3);
    gsl_multifit_linear_free(ws);
    gsl_matrix_free(X);
    gsl_matrix_free(cov);
    gsl_vector_free(y);
    gsl_vector_free(coef);
    *amplitude = sqrt(a * a + b * b);
    *lag = atan2(-b, -a);
    *expected_amp = d.tray_amplitude / sqrt(1 + w * w * tau * tau);
    *expected_lag = atan(w * tau);
    gs_sim_free(sim);
}

static void fit_oscillation(int species, double *amplitude, double *lag, double *expected_amp,
                            double *expected_lag, int integrator)
{
    fit_oscillation_at(species, amplitude, lag, expected_amp, expected_lag, integrator,
                       gs_sim_def_default().update_fraction);
}

static void lone_particles_oscillate_with_the_predicted_amplitude_and_lag(void **state)
{
    (void)state;
    int ok = 1;
    for (int integrator = 0; integrator < GS_INTEGRATOR_COUNT; integrator++)
        for (int s = 0; s < GS_SPECIES_COUNT; s++) {
            double amp, lag, eamp, elag;
            fit_oscillation(s, &amp, &lag, &eamp, &elag, integrator);
            printf("species %d integrator %d: amplitude %.4e (expected %.4e), lag %.4f (%.4f)\n", s,
                   integrator, amp, eamp, lag, elag);
            /* the paper's Euler step with the tray velocity of the interval's start lags by about
               w h / 2 per step: a real, small error of that scheme, bounded here */
            double lag_tol = integrator == GS_INTEGRATOR_PAPER ? 0.05 : 0.002;
            ok = ok && fabs(amp / eamp - 1) < 0.01 && fabs(lag - elag) < lag_tol;
        }
    assert_true(ok);
    /* the paper's numbers */
    double amp, lag, eamp, elag;
    fit_oscillation(GS_SPECIES_C, &amp, &lag, &eamp, &elag, GS_INTEGRATOR_EXACT);
    assert_true(fabs(amp - 6.00e-6) < 0.01 * 6.00e-6);
    fit_oscillation(GS_SPECIES_P, &amp, &lag, &eamp, &elag, GS_INTEGRATOR_EXACT);
    assert_true(fabs(amp - 4.30e-4) < 0.01 * 4.30e-4);
}

/* A lone particle never collides, so the sweep scheme steps it exactly when `exact` does and
   by the same exact step: its response is as close to A/sqrt(1+w^2 tau^2) as exact's at every
   interval (to rounding), and at the paper's interval within 1 % of it. Positions sampled
   between sweeps fly straight, so both carry the same error growing as (interval x w)^2 at
   coarse intervals. */
static void sweep_lone_response_is_as_close_to_the_analytic_amplitude_as_exact(void **state)
{
    (void)state;
    const double fractions[] = {0.01, 0.05, 0.2};
    for (int f = 0; f < 3; f++)
        for (int s = 0; s < GS_SPECIES_COUNT; s++) {
            double amp[2], lag[2], eamp, elag;
            fit_oscillation_at(s, &amp[0], &lag[0], &eamp, &elag, GS_INTEGRATOR_EXACT,
                               fractions[f]);
            fit_oscillation_at(s, &amp[1], &lag[1], &eamp, &elag, GS_INTEGRATOR_SWEEP,
                               fractions[f]);
            double err_exact = fabs(amp[0] / eamp - 1), err_sweep = fabs(amp[1] / eamp - 1);
            printf("species %d, update_fraction %g: amplitude / analytic - 1: exact %.3e, "
                   "sweep %.3e\n",
                   s, fractions[f], amp[0] / eamp - 1, amp[1] / eamp - 1);
            assert_true(err_sweep <= err_exact + 1e-9);
            assert_true(fabs(lag[1] - lag[0]) < 1e-9);
            if (fractions[f] <= 0.01)
                assert_true(err_sweep < 0.01);
        }
}

/* The symmetric scheme holds a lone particle's velocity at the epoch's middle, where sweep holds
   it at the start: their positions at the sweeps are the same exact mean path, and between
   sweeps strang's straight flight is the chord through them at the middle velocity, sweep's the
   tangent at the start. So strang's sampled amplitude and lag are closer to the analytic ones
   than sweep's at coarse intervals (about half as far), and at the paper's interval its
   amplitude is within 1 % like every scheme's. */
static void strang_lone_response_is_closer_to_the_analytic_amplitude_than_sweep(void **state)
{
    (void)state;
    const double fractions[] = {0.01, 0.05, 0.2};
    for (int f = 0; f < 3; f++)
        for (int s = 0; s < GS_SPECIES_COUNT; s++) {
            double amp[2], lag[2], eamp, elag;
            fit_oscillation_at(s, &amp[0], &lag[0], &eamp, &elag, GS_INTEGRATOR_SWEEP,
                               fractions[f]);
            fit_oscillation_at(s, &amp[1], &lag[1], &eamp, &elag, GS_INTEGRATOR_STRANG,
                               fractions[f]);
            double err_sweep = fabs(amp[0] / eamp - 1), err_strang = fabs(amp[1] / eamp - 1);
            printf("species %d, update_fraction %g: amplitude / analytic - 1: sweep %.3e, strang "
                   "%.3e; lag - analytic: sweep %.2e, strang %.2e\n",
                   s, fractions[f], amp[0] / eamp - 1, amp[1] / eamp - 1, lag[0] - elag,
                   lag[1] - elag);
            if (fractions[f] <= 0.05)
                assert_true(fabs(lag[1] - elag) < 0.002);
            if (fractions[f] <= 0.01) {
                assert_true(err_strang < 0.01);
            } else {
                assert_true(err_strang < 0.75 * err_sweep);
                assert_true(fabs(lag[1] - elag) < 0.5 * fabs(lag[0] - elag));
            }
        }
}

/* Fits the sampled x velocity of a noiseless lone particle started on the mean path to
   a cos wt + b sin wt over whole periods, and returns the complex error of (a, b) against the
   analytic v_p = U (sin wt - w tau cos wt) / (1 + w^2 tau^2): its modulus relative to |v_p| and
   its phase [rad, positive: ahead of v_p]. */
static void velocity_response_error(int species, int integrator, double update_fraction,
                                    double *modulus, double *phase, double *wh)
{
    gs_sim_def d = noiseless();
    d.integrator = integrator;
    d.update_fraction = update_fraction;
    double w = 2 * M_PI * d.tray_frequency;
    double tau = d.species[species].mass / d.species[species].gamma;
    double gain = d.tray_amplitude * w / (1 + w * w * tau * tau);
    gs_sim *sim = lone_particle(&d, species, 0.09, 0.045, -gain * w * tau, 0, 1);
    assert_non_null(sim);
    *wh = w * gs_sim_def_sweep_interval(&d);
    /* a prime number of samples per period: at no interval do they sit at the same places in
       every epoch (12.5 per epoch, say, would put their mean 0.02 of an epoch early) */
    int periods = 4, per = 1009;
    double T = 1 / d.tray_frequency, a = 0, b = 0;
    for (int k = 0; k < periods * per; k++) {
        double t = (k + 0.5) * T / per;
        assert_int_equal(gs_sim_advance(sim, t), GS_OK);
        gs_snapshot snap;
        gs_sim_snapshot(sim, &snap);
        a += snap.vx[0] * cos(w * t) * 2 / (periods * per);
        b += snap.vx[0] * sin(w * t) * 2 / (periods * per);
    }
    gs_sim_free(sim);
    double ea = -gain * w * tau, eb = gain;
    *modulus = hypot(a - ea, b - eb) / hypot(ea, eb);
    *phase = atan2(-a, b) - atan2(-ea, eb);
}

/* The slope of log err against log h, least squares. */
static double log_slope(const double *h, const double *err, int n)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int k = 0; k < n; k++) {
        double x = log(h[k]), y = log(err[k]);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

/* The order of the splitting, where it is exact to compute: the velocity a lone particle holds
   over an epoch's flight against the true one along it. sweep holds the state of the epoch's
   start, so its sampled velocity is the true one half an interval late: a phase error w h / 2,
   first order. strang holds the state of the epoch's middle, so the first-order terms cancel
   over the epoch and only the hold's attenuation, 1 - sin(w h / 2) / (w h / 2) = (w h)^2 / 24,
   remains: second order. Measured over update_fraction 0.025 to 0.2 (w h = 0.08 to 0.63 for
   the c, 0.05 to 0.39 for the p), against both analytic errors and as the slope of log error
   against log h. */
static void strang_velocity_error_is_second_order_where_sweep_is_first(void **state)
{
    (void)state;
    const double fractions[] = {0.025, 0.05, 0.1, 0.2};
    enum { N = 4 };
    for (int s = 0; s < GS_SPECIES_COUNT; s++) {
        double err[2][N], phase[2][N], wh[N];
        for (int f = 0; f < N; f++) {
            velocity_response_error(s, GS_INTEGRATOR_SWEEP, fractions[f], &err[0][f], &phase[0][f],
                                    &wh[f]);
            velocity_response_error(s, GS_INTEGRATOR_STRANG, fractions[f], &err[1][f], &phase[1][f],
                                    &wh[f]);
            double hold = 1 - sin(wh[f] / 2) / (wh[f] / 2);
            printf("species %d, update_fraction %g (w h %.3f): velocity error sweep %.3e "
                   "(phase %+.3e; w h / 2 = %.3e), strang %.3e (phase %+.1e; hold %.3e)\n",
                   s, fractions[f], wh[f], err[0][f], phase[0][f], wh[f] / 2, err[1][f],
                   phase[1][f], hold);
            assert_true(fabs(phase[0][f] / (wh[f] / 2) - 1) < 0.02);
            assert_true(fabs(phase[1][f]) < 0.01 * wh[f] / 2);
            if (fractions[f] >= 0.05)
                assert_true(fabs(err[1][f] / hold - 1) < 0.15);
            assert_true(err[1][f] < 0.1 * err[0][f]);
        }
        double order_sweep = log_slope(wh, err[0], N), order_strang = log_slope(wh, err[1], N);
        printf("  order (slope of log error against log h): sweep %.3f, strang %.3f\n", order_sweep,
               order_strang);
        assert_true(fabs(order_sweep - 1) < 0.05);
        assert_true(fabs(order_strang - 2) < 0.2);
    }
}

/* <v_x^2> of a noiseless driven p in a tray 0.8 mm longer than its diameter, from 1 s (the
   transient of tau = 0.052 s is gone) to 5 s, sampled at a prime number of instants per period.
   Its free oscillation (4.3e-4 m either way) is wider than the gap, so it strikes each end wall
   once a period (r_pw = 0.2, the walls moving in collisions): a settled orbit with two
   collisions per period. *walls: wall collisions per simulated second. */
static double bouncing_p_mean_square(int integrator, double update_fraction, double *walls)
{
    gs_sim_def d = noiseless();
    d.integrator = integrator;
    d.update_fraction = update_fraction;
    d.lx = 2 * d.species[GS_SPECIES_P].radius + 8e-4;
    d.ly = 0.01;
    gs_sim *sim = lone_particle(&d, GS_SPECIES_P, d.lx / 2, d.ly / 2, 0, 0, 1);
    assert_non_null(sim);
    double T = 1 / d.tray_frequency, sum = 0;
    long n = 0, first = 0;
    for (long k = 0;; k++) {
        double t = 1.0 + (k + 0.5) * T / 1009;
        if (t > 5.0)
            break;
        assert_int_equal(gs_sim_advance(sim, t), GS_OK);
        gs_sim_stats st = gs_sim_stats_get(sim);
        if (k == 0)
            first = (long)st.wall_collisions;
        gs_snapshot snap;
        gs_sim_snapshot(sim, &snap);
        sum += snap.vx[0] * snap.vx[0];
        n++;
        *walls = (double)((long)st.wall_collisions - first) / (t - 1.0);
    }
    gs_sim_free(sim);
    return sum / (double)n;
}

/* The order where collisions take part: the p above, driven against the moving end walls. Its
   velocity at each impact is the one held over the flight, so sweep's, lagging the drive by half
   an interval, strikes the wall late in the drive's phase at every impact: an error of first
   order in <v_x^2> (-0.17 % at update_fraction 0.0025 to -17 % at 0.2, halving with the
   interval). strang's held velocity is the epoch's middle state, whose error changes sign across
   the epoch; what is left is 35 to 170 times smaller than sweep's up to update_fraction 0.05,
   within 0.1 % there, and 15 and 34 times smaller at 0.1 and 0.2 (it does not follow one power
   of h: where the impacts fall in their epochs changes with the interval, and from 0.1 on the
   orbit gains impacts). Both converge to one limit
   (update_fraction 0.0005, h = 1.3e-5 s, the reference). */
static void strang_wall_impacts_converge_where_sweep_errs_at_first_order(void **state)
{
    (void)state;
    double w_sweep, w_strang;
    double ref_sweep = bouncing_p_mean_square(GS_INTEGRATOR_SWEEP, 0.0005, &w_sweep);
    double ref = bouncing_p_mean_square(GS_INTEGRATOR_STRANG, 0.0005, &w_strang);
    printf("update_fraction 0.0005: <v_x^2> sweep %.6e, strang %.6e (%.1f and %.1f wall "
           "collisions / s)\n",
           ref_sweep, ref, w_sweep, w_strang);
    assert_true(fabs(ref_sweep / ref - 1) < 1e-4);
    assert_true(fabs(w_strang - 24) < 0.5);
    const double fractions[] = {0.0025, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2};
    enum { N = 7 };
    double h[N], err[2][N];
    for (int f = 0; f < N; f++) {
        h[f] = fractions[f];
        err[0][f] = fabs(bouncing_p_mean_square(GS_INTEGRATOR_SWEEP, h[f], &w_sweep) / ref - 1);
        err[1][f] = fabs(bouncing_p_mean_square(GS_INTEGRATOR_STRANG, h[f], &w_strang) / ref - 1);
        printf("update_fraction %g: |<v_x^2> / reference - 1| sweep %.3e, strang %.3e (%.1f, "
               "%.1f wall collisions / s)\n",
               h[f], err[0][f], err[1][f], w_sweep, w_strang);
        assert_true(err[1][f] < err[0][f] / 10);
        if (h[f] <= 0.05)
            assert_true(err[1][f] < 1e-3 && err[1][f] < err[0][f] / 30);
    }
    /* sweep's error: first order over 0.0025 to 0.1 */
    double order_sweep = log_slope(h, err[0], N - 1);
    printf("  sweep's order (slope of log error against log h, 0.0025 to 0.1): %.3f\n",
           order_sweep);
    assert_true(fabs(order_sweep - 1) < 0.1);
}

/* Mean square displacement per component of a free p (tray still, nothing to collide with in a
   10 m tray) over windows of 20 sweep intervals, sampled just after the sweeps, against the
   Ornstein-Uhlenbeck particle's 2 D (T - tau (1 - e^{-T/tau})), D = s^2 tau: 4 runs of 2500
   windows, each from the tray's centre. Returns measured / expected and its standard error. */
static double free_diffusion_ratio(int integrator, double update_fraction, double *error)
{
    double sum = 0, sq = 0, expected = 0;
    long count = 0;
    for (uint64_t seed = 1; seed <= 4; seed++) {
        gs_sim_def d = gs_sim_def_default();
        d.integrator = integrator;
        d.update_fraction = update_fraction;
        d.tray_amplitude = 0;
        d.lx = d.ly = 10;
        gs_sim *sim = lone_particle(&d, GS_SPECIES_P, 5, 5, 0, 0, seed);
        assert_non_null(sim);
        double h = gs_sim_def_sweep_interval(&d), tau = gs_sim_def_tau(&d, GS_SPECIES_P);
        double T = 20 * h, D = gs_sim_def_bath_variance(&d, GS_SPECIES_P, 0) * tau;
        expected = 2 * D * (T - tau * -expm1(-T / tau));
        gs_snapshot snap;
        assert_int_equal(gs_sim_advance(sim, 1e-6 * h), GS_OK);
        gs_sim_snapshot(sim, &snap);
        double x = snap.x[0], y = snap.y[0];
        for (long w = 1; w <= 2500; w++) {
            assert_int_equal(gs_sim_advance(sim, ((double)w * 20 + 1e-6) * h), GS_OK);
            gs_sim_snapshot(sim, &snap);
            double m =
                0.5 * ((snap.x[0] - x) * (snap.x[0] - x) + (snap.y[0] - y) * (snap.y[0] - y));
            sum += m;
            sq += m * m;
            count++;
            x = snap.x[0];
            y = snap.y[0];
        }
        assert_int_equal(gs_sim_stats_get(sim).wall_collisions, 0);
        gs_sim_free(sim);
    }
    double mean = sum / (double)count;
    *error = sqrt((sq / (double)count - mean * mean) / (double)(count - 1)) / expected;
    return mean / expected;
}

/* strang's flights carry the offset from the drive q = sqrt(tanh(x) / x) times as far as the
   straight flight, x = h / (2 tau), so that a free particle spreads at the exact rate at any
   interval (the held offsets are a chain of correlation e^{-h/tau}: spread c^2 s^2 coth(x) / h
   per unit time for flights of c per epoch, 2 s^2 tau for c = q h). */
static void strang_free_particles_diffuse_at_the_exact_rate_at_any_interval(void **state)
{
    (void)state;
    const double fractions[] = {0.05, 1, 10};
    for (int f = 0; f < 3; f++) {
        double e_sweep, e_strang;
        double r_sweep = free_diffusion_ratio(GS_INTEGRATOR_SWEEP, fractions[f], &e_sweep);
        double r_strang = free_diffusion_ratio(GS_INTEGRATOR_STRANG, fractions[f], &e_strang);
        printf("update_fraction %g: mean square displacement / exact: sweep %.4f +- %.4f, "
               "strang %.4f +- %.4f\n",
               fractions[f], r_sweep, e_sweep, r_strang, e_strang);
        assert_true(e_strang < 0.015);
        assert_true(fabs(r_strang - 1) < 0.04);
    }
}

static void noiseless_stopping_distance_is_v0_m_over_gamma(void **state)
{
    (void)state;
    gs_sim_def d = noiseless();
    d.tray_amplitude = 0;
    double v0 = 1e-3, x0 = 0.02;
    gs_sim *sim = lone_particle(&d, GS_SPECIES_C, x0, 0.045, v0, 0, 1);
    assert_non_null(sim);
    double tau = d.species[GS_SPECIES_C].mass / d.species[GS_SPECIES_C].gamma;
    assert_int_equal(gs_sim_advance(sim, 40 * tau), GS_OK);
    gs_snapshot snap;
    gs_sim_snapshot(sim, &snap);
    double expected = x0 + v0 * tau;
    printf("stopped at %.12e, expected %.12e (relative %.2e)\n", snap.x[0], expected,
           fabs(snap.x[0] / expected - 1));
    assert_true(fabs(snap.x[0] / expected - 1) < 1e-6);
    gs_sim_free(sim);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(lone_particles_oscillate_with_the_predicted_amplitude_and_lag),
        cmocka_unit_test(sweep_lone_response_is_as_close_to_the_analytic_amplitude_as_exact),
        cmocka_unit_test(strang_lone_response_is_closer_to_the_analytic_amplitude_than_sweep),
        cmocka_unit_test(strang_velocity_error_is_second_order_where_sweep_is_first),
        cmocka_unit_test(strang_wall_impacts_converge_where_sweep_errs_at_first_order),
        cmocka_unit_test(strang_free_particles_diffuse_at_the_exact_rate_at_any_interval),
        cmocka_unit_test(noiseless_stopping_distance_is_v0_m_over_gamma),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
