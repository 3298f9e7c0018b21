#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "granseg/histogram.h"

static double gauss(double x, double m, double s)
{
    return exp(-0.5 * (x - m) * (x - m) / (s * s));
}

/* Full width at 3/4 maximum of a Gaussian: 2 s sqrt(2 ln(4/3)). */
#define FW34(s) (2 * (s)*sqrt(2 * log(4.0 / 3.0)))

static void one_gaussian_peak_and_its_width(void **state)
{
    (void)state;
    enum { N = 1001 };
    double x[N], y[N];
    for (int i = 0; i < N; i++) {
        x[i] = i / (double)(N - 1);
        y[i] = gauss(x[i], 0.8, 0.05);
    }
    gs_peak p[2];
    size_t n;
    assert_int_equal(gs_peaks_find(N, x, y, p, &n), GS_OK);
    assert_int_equal(n, 1);
    assert_true(fabs(p[0].position - 0.8) < 1e-12);
    assert_true(fabs(p[0].width - FW34(0.05)) < 1e-5);
}

static void two_peaks_and_a_shoulder_without_width(void **state)
{
    (void)state;
    enum { N = 1001 };
    double x[N], y[N];
    for (int i = 0; i < N; i++) {
        x[i] = i / (double)(N - 1);
        y[i] = gauss(x[i], 0.6, 0.03) + 0.8 * gauss(x[i], 0.9, 0.03);
    }
    gs_peak p[2];
    size_t n;
    assert_int_equal(gs_peaks_find(N, x, y, p, &n), GS_OK);
    assert_int_equal(n, 2);
    assert_true(fabs(p[0].position - 0.6) < 2e-3 && fabs(p[1].position - 0.9) < 2e-3);
    assert_true(fabs(p[0].width - FW34(0.03)) < 1e-3 && fabs(p[1].width - FW34(0.03)) < 1e-3);
    assert_true(fabs(p[1].height / p[0].height - 0.8) < 1e-3);
    /* Close peaks: the dip stays above 3/4 of the lower one, whose width is then "none". */
    for (int i = 0; i < N; i++)
        y[i] = gauss(x[i], 0.6, 0.04) + 0.8 * gauss(x[i], 0.69, 0.03);
    assert_int_equal(gs_peaks_find(N, x, y, p, &n), GS_OK);
    assert_int_equal(n, 2);
    assert_true(isnan(p[1].width));
    assert_true(isfinite(p[0].width));
}

static void histogram_is_normalised_and_written(void **state)
{
    (void)state;
    gs_histogram *h;
    assert_int_equal(gs_histogram_create(50, 0, 1, &h), GS_OK);
    double v[1000];
    for (int i = 0; i < 1000; i++)
        v[i] = 0.5 + 0.1 * sin(i * 1.7); /* in [0.4, 0.6] */
    assert_int_equal(gs_histogram_add(h, 1000, v), GS_OK);
    double extra[3] = {1.0, 1.5, -0.1}; /* the closed end, and two outside */
    assert_int_equal(gs_histogram_add(h, 3, extra), GS_OK);
    assert_int_equal(gs_histogram_total(h), 1001);
    assert_int_equal(gs_histogram_outside(h), 2);
    double integral = 0;
    for (size_t k = 0; k < gs_histogram_bins(h); k++)
        integral += gs_histogram_density(h, k) * 0.02;
    assert_true(fabs(integral - 1) < 1e-12);
    double bad = NAN;
    assert_int_equal(gs_histogram_add(h, 1, &bad), GS_ERR_INVALID);
    FILE *f = tmpfile();
    assert_non_null(f);
    assert_int_equal(gs_histogram_write_csv(h, "rho", f), GS_OK);
    rewind(f);
    char line[256];
    assert_non_null(fgets(line, sizeof line, f));
    assert_string_equal(line, "rho,density\n");
    int rows = 0;
    while (fgets(line, sizeof line, f))
        rows++;
    assert_int_equal(rows, 50);
    fclose(f);
    assert_int_equal(gs_histogram_create(0, 0, 1, &h), GS_ERR_INVALID);
    gs_histogram_free(h);
}

/* A checkpoint holds the counts: a restored histogram continues exactly, and one of other bins
   is refused without being touched. */
static void saved_counts_restore_exactly_and_other_bins_are_refused(void **state)
{
    (void)state;
    gs_histogram *a, *b, *c;
    assert_int_equal(gs_histogram_create(10, 0.0, 1.0, &a), GS_OK);
    assert_int_equal(gs_histogram_create(10, 0.0, 1.0, &b), GS_OK);
    assert_int_equal(gs_histogram_create(20, 0.0, 1.0, &c), GS_OK);
    const double v[] = {0.05, 0.31, 0.33, 0.99, 1.0, 1.5, -0.2};
    assert_int_equal(gs_histogram_add(a, 7, v), GS_OK);
    FILE *f = tmpfile();
    assert_non_null(f);
    assert_int_equal(gs_histogram_save(a, f), GS_OK);
    rewind(f);
    assert_int_equal(gs_histogram_load(c, f), GS_ERR_PARSE);
    assert_int_equal(gs_histogram_total(c), 0);
    rewind(f);
    assert_int_equal(gs_histogram_load(b, f), GS_OK);
    fclose(f);
    assert_int_equal(gs_histogram_total(b), 5);
    assert_int_equal(gs_histogram_outside(b), 2);
    const double more[] = {0.5, 0.55};
    assert_int_equal(gs_histogram_add(a, 2, more), GS_OK);
    assert_int_equal(gs_histogram_add(b, 2, more), GS_OK);
    for (size_t k = 0; k < 10; k++)
        assert_true(gs_histogram_density(a, k) == gs_histogram_density(b, k));
    gs_histogram_free(a);
    gs_histogram_free(b);
    gs_histogram_free(c);
}

/* Saved counts that no run can reach are refused, the histogram untouched: a bin that is not
   a whole count, or bins that do not add up to the total. */
static void impossible_saved_counts_are_refused(void **state)
{
    (void)state;
    gs_histogram *a, *b;
    assert_int_equal(gs_histogram_create(10, 0.0, 1.0, &a), GS_OK);
    assert_int_equal(gs_histogram_create(10, 0.0, 1.0, &b), GS_OK);
    const double v[] = {0.05, 0.31, 0.33, 0.99};
    assert_int_equal(gs_histogram_add(a, 4, v), GS_OK);
    const struct {
        long at; /* the head (n, total, outside), the range, then the bins */
        double value;
        const char *what;
    } edits[] = {{40, -1.0, "bin 0 holds -1"},
                 {40, 0.5, "bin 0 holds 0.5"},
                 {40 + 9 * 8, NAN, "bin 9 holds nan"},
                 {40 + 5 * 8, 3.0, "the bins hold 7 values, the total says 4"}};
    for (size_t k = 0; k < sizeof edits / sizeof edits[0]; k++) {
        FILE *f = tmpfile();
        assert_non_null(f);
        assert_int_equal(gs_histogram_save(a, f), GS_OK);
        assert_int_equal(fseek(f, edits[k].at, SEEK_SET), 0);
        assert_int_equal(fwrite(&edits[k].value, sizeof(double), 1, f), 1);
        rewind(f);
        assert_int_equal(gs_histogram_load(b, f), GS_ERR_PARSE);
        assert_non_null(strstr(gs_last_error(), edits[k].what));
        assert_int_equal(gs_histogram_total(b), 0);
        fclose(f);
    }
    gs_histogram_free(a);
    gs_histogram_free(b);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(one_gaussian_peak_and_its_width),
        cmocka_unit_test(two_peaks_and_a_shoulder_without_width),
        cmocka_unit_test(histogram_is_normalised_and_written),
        cmocka_unit_test(saved_counts_restore_exactly_and_other_bins_are_refused),
        cmocka_unit_test(impossible_saved_counts_are_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
