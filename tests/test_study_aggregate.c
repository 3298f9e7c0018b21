/* Aggregation of a batch, with numbers: members whose series are exact exponentials give their
   limits, each value's mean and error bar (half the difference of its two runs), and the
   figure as PNG, PDF and CSV; histogram members give their mean histogram and peak. */
#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "granseg/aggregate.h"
#include "granseg/csv.h"
#include "granseg/png_writer.h"

/* Under LeakSanitizer: PLplot loads its cairo driver with libltdl and draws text through
 * fontconfig, both of which keep process-lifetime caches they never free; only stacks through
 * those libraries are suppressed, everything of ours is still checked. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void)
{
    return "leak:libfontconfig.so\nleak:libltdl.so\nleak:libplplot.so\n";
}

static char dir[64];
static char *sets[] = {"sweep.system.n_p=300:400:100", "system.lx=0.045", "system.ly=0.0225",
                       "system.n_c=100", "system.n_p=300"};
enum { N_SETS = 5 };

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/granseg-test-agg-XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : -1;
}

/* A finished member: params.ini from the member's own scene, a series with y(t), .done. */
static void fake_member(const gs_member *m, double y_inf, double y0, double tau, int finished)
{
    char path[256];
    snprintf(path, sizeof path, "%s/%s", dir, m->dir);
    mkdir(path, 0755);
    char *all[N_SETS + GS_SWEEP_MAX_SETS];
    size_t k = 0;
    for (size_t i = 0; i < N_SETS; i++)
        all[k++] = sets[i];
    for (size_t i = 0; i < m->n_sets; i++)
        all[k++] = (char *)m->sets[i];
    static gs_scene sc;
    assert_int_equal(gs_scene_load("presets/fig05_msw_vs_c.ini", all, k, &sc), GS_OK);
    snprintf(path, sizeof path, "%s/%s/params.ini", dir, m->dir);
    assert_int_equal(gs_scene_write_params(&sc, path), GS_OK);
    snprintf(path, sizeof path, "%s/%s/series.csv", dir, m->dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "t,collisions,pressure,msw\n");
    for (int i = 0; i <= 100; i++) {
        double t = 0.1 * i;
        /* every other row has no msw, as when the measure is not due */
        if (i % 2)
            fprintf(f, "%.17g,%d,1,\n", t, i);
        else
            fprintf(f, "%.17g,%d,1,%.17g\n", t, i, y_inf + (y0 - y_inf) * exp(-t / tau));
    }
    fclose(f);
    if (finished) {
        snprintf(path, sizeof path, "%s/%s/.done", dir, m->dir);
        f = fopen(path, "w");
        fclose(f);
    }
}

/* A whole small text file, NUL-terminated (the caller frees it). */
static char *read_text(const char *path)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char *text = calloc(1, 1 << 16);
    assert_non_null(text);
    size_t got = fread(text, 1, (1 << 16) - 1, f);
    fclose(f);
    assert_true(got > 0);
    return text;
}

/* The compacity of the tests' tray (0.045 x 0.0225 m, 100 c's) with n_p p's:
   (100 pi Rc^2 + n_p pi Rp^2) / (Lx Ly). */
static double tray_compacity(double n_p)
{
    double rc = 7.5e-4, rp = 5.4e-4;
    return (100 * M_PI * rc * rc + n_p * M_PI * rp * rp) / (0.045 * 0.0225);
}

static const double *column(const gs_csv_table *t, const char *name)
{
    const double *c = gs_csv_table_column(t, name);
    assert_non_null(c);
    return c;
}

static void late_values_give_mean_and_half_difference(void **state)
{
    (void)state;
    gs_sweep sw;
    gs_member *m;
    size_t n;
    assert_int_equal(gs_sweep_load("presets/fig05_msw_vs_c.ini", sets, N_SETS, &sw), GS_OK);
    assert_int_equal(gs_sweep_expand(&sw, "presets/fig05_msw_vs_c.ini", sets, N_SETS, &m, &n),
                     GS_OK);
    assert_int_equal(n, 4); /* n_p 300, 400 x two runs */
    fake_member(&m[0], 2.0e-3, 1.0e-3, 2.0, 1);
    fake_member(&m[1], 3.0e-3, 1.0e-3, 1.5, 1);
    fake_member(&m[2], 5.0e-3, 1.0e-3, 3.0, 1);
    fake_member(&m[3], 9.0e-3, 1.0e-3, 3.0, 0); /* unfinished: left out */
    gs_aggregate_target opt = {.preset = "presets/fig05_msw_vs_c.ini", .out_dir = dir, .quiet = 1};
    if (gs_aggregate_write(&opt, &sw, m, n))
        fail_msg("%s", gs_last_error());
    char path[256];
    snprintf(path, sizeof path, "%s/aggregate.csv", dir);
    gs_csv_table t = {0};
    assert_int_equal(gs_csv_read(path, &t), GS_OK);
    assert_int_equal(t.n_rows, 2);
    const double *x = column(&t, "x"), *mean = column(&t, "mean"), *err = column(&t, "err");
    const double *runs = column(&t, "runs");
    assert_true(fabs(x[0] - tray_compacity(300)) < 1e-12);
    assert_true(fabs(x[1] - tray_compacity(400)) < 1e-12);
    assert_true(fabs(mean[0] - 2.5e-3) < 1e-9);
    assert_true(fabs(err[0] - 0.5e-3) < 1e-9);
    assert_true(fabs(runs[0] - 2) < 1e-12);
    assert_true(fabs(mean[1] - 5.0e-3) < 1e-9); /* one finished run: its value, no bar */
    assert_true(fabs(err[1]) < 1e-12);
    assert_true(fabs(runs[1] - 1) < 1e-12);
    gs_csv_table_free(&t);
    snprintf(path, sizeof path, "%s/members.csv", dir);
    assert_int_equal(gs_csv_read(path, &t), GS_OK);
    assert_int_equal(t.n_rows, 3);
    assert_true(fabs(column(&t, "tau")[1] - 1.5) < 1e-6);
    assert_true(fabs(column(&t, "fitted")[2] - 1) < 1e-12);
    gs_csv_table_free(&t);
    /* the figure: a PNG of the plot's size, a PDF, and its data */
    gs_image img = {0};
    snprintf(path, sizeof path, "%s/figure_msw.png", dir);
    assert_int_equal(gs_png_read(path, &img), GS_OK);
    assert_int_equal(img.width, 800);
    assert_int_equal(img.height, 560);
    gs_image_free(&img);
    snprintf(path, sizeof path, "%s/figure_msw.pdf", dir);
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    char magic[5] = {0};
    assert_int_equal(fread(magic, 1, 4, f), 4);
    fclose(f);
    assert_string_equal(magic, "%PDF");
    snprintf(path, sizeof path, "%s/figure_msw.csv", dir);
    assert_int_equal(gs_csv_read(path, &t), GS_OK); /* one unnamed curve: an empty label */
    assert_int_equal(t.n_rows, 2);
    assert_true(fabs(column(&t, "y")[0] - 2.5e-3) < 1e-9);
    assert_true(fabs(column(&t, "err")[0] - 0.5e-3) < 1e-9);
    gs_csv_table_free(&t);
    free(m);
}

/* A late aggregate of `measure = a/b` is the ratio of the two columns' late values: msw /
   pressure (pressure 0.5 in every row) gives twice the msw limits; its figure is
   figure_msw_over_pressure; a missing column is named. */
static void a_ratio_measure_divides_the_late_values(void **state)
{
    (void)state;
    gs_sweep sw;
    gs_member *m;
    size_t n;
    char *rs[N_SETS + 2];
    for (size_t i = 0; i < N_SETS; i++)
        rs[i] = sets[i];
    rs[N_SETS] = "sweep.measure=msw/pressure";
    rs[N_SETS + 1] = "sweep.runs=1";
    assert_int_equal(gs_sweep_load("presets/fig05_msw_vs_c.ini", rs, N_SETS + 2, &sw), GS_OK);
    assert_int_equal(gs_sweep_expand(&sw, "presets/fig05_msw_vs_c.ini", rs, N_SETS + 2, &m, &n),
                     GS_OK);
    assert_int_equal(n, 2);
    fake_member(&m[0], 2.0e-3, 1.0e-3, 2.0, 1);
    fake_member(&m[1], 4.0e-3, 1.0e-3, 2.0, 1);
    char path[256];
    for (size_t i = 0; i < n; i++) { /* halve every pressure: the ratio doubles */
        snprintf(path, sizeof path, "%s/%s/series.csv", dir, m[i].dir);
        char cmd[400];
        snprintf(cmd, sizeof cmd, "sed -i 's/^\\([^,]*,[^,]*\\),1,/\\1,0.5,/' '%s'", path);
        assert_int_equal(system(cmd), 0);
    }
    gs_aggregate_target opt = {.preset = "presets/fig05_msw_vs_c.ini", .out_dir = dir, .quiet = 1};
    if (gs_aggregate_write(&opt, &sw, m, n))
        fail_msg("%s", gs_last_error());
    gs_csv_table t = {0};
    snprintf(path, sizeof path, "%s/aggregate.csv", dir);
    assert_int_equal(gs_csv_read(path, &t), GS_OK);
    assert_true(fabs(column(&t, "mean")[0] - 4.0e-3) < 1e-9);
    assert_true(fabs(column(&t, "mean")[1] - 8.0e-3) < 1e-9);
    gs_csv_table_free(&t);
    snprintf(path, sizeof path, "%s/figure_msw_over_pressure.csv", dir);
    assert_int_equal(gs_csv_read(path, &t), GS_OK);
    assert_true(fabs(column(&t, "y")[1] - 8.0e-3) < 1e-9);
    gs_csv_table_free(&t);
    snprintf(sw.measure, sizeof sw.measure, "msw/temp_c");
    assert_int_not_equal(gs_aggregate_write(&opt, &sw, m, n), GS_OK);
    assert_non_null(strstr(gs_last_error(), "no column 'temp_c'"));
    free(m);
}

/* `fit = sigmoid, sqrt`: late values that follow a sigmoid in C give back its midpoint and
   width, and fit the square root worse; a curve of too few points is reported as not fitted
   without failing the figure. */
static void sigmoid_fit_finds_the_midpoint_of_the_rise(void **state)
{
    (void)state;
    char *fsets[] = {"sweep.system.n_p=300:600:50",
                     "sweep.runs=1",
                     "sweep.fit=sigmoid, sqrt",
                     "system.lx=0.045",
                     "system.ly=0.0225",
                     "system.n_c=100",
                     "system.n_p=300"};
    gs_sweep sw;
    gs_member *m;
    size_t n;
    assert_int_equal(gs_sweep_load("presets/fig05_msw_vs_c.ini", fsets, 7, &sw), GS_OK);
    assert_true(sw.fit_sigmoid);
    assert_int_equal(gs_sweep_expand(&sw, "presets/fig05_msw_vs_c.ini", fsets, 7, &m, &n), GS_OK);
    assert_int_equal(n, 7);
    double c_of_450 = tray_compacity(450);
    double step = tray_compacity(350) - tray_compacity(300), width = 0.6 * step;
    for (size_t i = 0; i < n; i++) {
        double c = tray_compacity(300 + 50 * (double)i);
        double late = 1.5e-3 + 3.0e-3 / (1 + exp(-(c - c_of_450) / width));
        fake_member(&m[i], late, 1.0e-3, 1.0, 1);
    }
    gs_aggregate_target opt = {.preset = "presets/fig05_msw_vs_c.ini", .out_dir = dir, .quiet = 1};
    if (gs_aggregate_write(&opt, &sw, m, n))
        fail_msg("%s", gs_last_error());
    char path[256];
    snprintf(path, sizeof path, "%s/fit_sigmoid.csv", dir);
    gs_csv_table t = {0};
    assert_int_equal(gs_csv_read(path, &t), GS_OK);
    assert_int_equal(t.n_rows, 1);
    assert_true(fabs(column(&t, "converged")[0] - 1) < 1e-12);
    assert_true(fabs(column(&t, "x_mid")[0] - c_of_450) < 1e-3 * step);
    assert_true(fabs(column(&t, "width")[0] - width) < 1e-2 * width);
    assert_true(fabs(column(&t, "low")[0] - 1.5e-3) < 1e-7);
    assert_true(fabs(column(&t, "high")[0] - 4.5e-3) < 1e-7);
    double sigmoid_rms = column(&t, "rms")[0];
    gs_csv_table_free(&t);
    /* Reis and Mullin's kinked square root fits a sigmoid worse, but does fit */
    snprintf(path, sizeof path, "%s/fit_sqrt.csv", dir);
    assert_int_equal(gs_csv_read(path, &t), GS_OK);
    assert_true(fabs(column(&t, "converged")[0] - 1) < 1e-12);
    assert_true(column(&t, "rms")[0] > 10 * sigmoid_rms);
    assert_true(column(&t, "x_t")[0] > 0.2 && column(&t, "x_t")[0] < c_of_450);
    gs_csv_table_free(&t);
    /* the figure's fit is labelled with the midpoint and its uncertainty */
    snprintf(path, sizeof path, "%s/figure_msw.csv", dir);
    char *text = read_text(path);
    assert_non_null(strstr(text, "\nsigmoid midpoint C = 0."));
    assert_non_null(strstr(text, " +- 0.0"));
    free(text);

    /* late values that jump once between two grid points, flat with noise on either side
       (a run's numbers): a step of any width between them fits, so the midpoint's
       uncertainty exceeds the grid and the label says that the grid does not place it */
    static const double step_late[7] = {0.53353, 0.53530, 0.53715, 0.53686,
                                        0.53286, 0.55612, 0.55547};
    for (size_t i = 0; i < n; i++)
        fake_member(&m[i], step_late[i], 0.5, 1.0, 1);
    if (gs_aggregate_write(&opt, &sw, m, n))
        fail_msg("%s", gs_last_error());
    snprintf(path, sizeof path, "%s/fit_sigmoid.csv", dir);
    assert_int_equal(gs_csv_read(path, &t), GS_OK);
    double span = tray_compacity(600) - tray_compacity(300);
    assert_true(fabs(column(&t, "converged")[0] - 1) < 1e-12);
    assert_false(column(&t, "x_mid_err")[0] <= span);
    gs_csv_table_free(&t);
    snprintf(path, sizeof path, "%s/figure_msw.csv", dir);
    text = read_text(path);
    assert_non_null(strstr(text, ": not placed (rms "));
    assert_null(strstr(text, " +- "));
    free(text);
    snprintf(path, sizeof path, "%s/fit_sigmoid.csv", dir);
    free(m);

    /* two values only: the figure is still made, the fit is a row with converged = 0 */
    fsets[0] = "sweep.system.n_p=300:350:50";
    assert_int_equal(gs_sweep_load("presets/fig05_msw_vs_c.ini", fsets, 7, &sw), GS_OK);
    assert_int_equal(gs_sweep_expand(&sw, "presets/fig05_msw_vs_c.ini", fsets, 7, &m, &n), GS_OK);
    assert_int_equal(gs_aggregate_write(&opt, &sw, m, n), GS_OK);
    assert_int_equal(gs_csv_read(path, &t), GS_OK);
    assert_true(fabs(column(&t, "converged")[0]) < 1e-12);
    assert_true(fabs(column(&t, "points")[0] - 2) < 1e-12);
    gs_csv_table_free(&t);
    snprintf(path, sizeof path, "%s/figure_msw.png", dir);
    assert_int_equal(access(path, R_OK), 0);
    free(m);

    char *bad[] = {"sweep.fit=sigmoid, cubic"};
    assert_int_equal(gs_sweep_load("presets/fig05_msw_vs_c.ini", bad, 1, &sw), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "fit"));
    assert_non_null(strstr(gs_last_error(), "cubic"));
}

/* Series curves: a measure evaluated in every other row (NaN in the rest) is plotted from its
   evaluated rows only, so that each curve is one connected line. */
static void series_curves_keep_only_evaluated_rows(void **state)
{
    (void)state;
    gs_sweep sw;
    gs_member *m;
    size_t n;
    const char *preset = "presets/fig03_msw_time.ini";
    if (gs_sweep_load(preset, sets, N_SETS, &sw))
        fail_msg("%s", gs_last_error());
    assert_int_equal(gs_sweep_expand(&sw, preset, sets, N_SETS, &m, &n), GS_OK);
    assert_int_equal(n, 2); /* n_p 300, 400, one run each */
    fake_member(&m[0], 2.0e-3, 1.0e-3, 2.0, 1);
    fake_member(&m[1], 3.0e-3, 1.0e-3, 1.5, 1);
    gs_aggregate_target opt = {.preset = preset, .out_dir = dir, .quiet = 1};
    if (gs_aggregate_write(&opt, &sw, m, n))
        fail_msg("%s", gs_last_error());
    char path[256];
    snprintf(path, sizeof path, "%s/figure_msw.csv", dir);
    /* curve,x,y,err with the curves' labels ("C = ...") in the first column */
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[512];
    assert_non_null(fgets(line, sizeof line, f));
    assert_string_equal(line, "curve,x,y,err\n");
    size_t rows = 0;
    double y1 = NAN;
    while (fgets(line, sizeof line, f)) {
        const char *c = strchr(line, ',');
        assert_non_null(c);
        double x, y;
        assert_int_equal(sscanf(c + 1, "%lf,%lf", &x, &y), 2);
        assert_true(isfinite(y));
        assert_true(fabs(x - 0.2 * (double)(rows % 51)) < 1e-12);
        if (rows == 1)
            y1 = y;
        rows++;
    }
    fclose(f);
    assert_int_equal(rows, 2 * 51); /* rows 0, 2, ..., 100 of each member */
    /* the first curve's values are its exponential at those times */
    assert_true(fabs(y1 - (2.0e-3 - 1.0e-3 * exp(-0.2 / 2.0))) < 1e-12);
    free(m);
}

static void nothing_finished_is_an_error(void **state)
{
    (void)state;
    gs_sweep sw;
    gs_member *m;
    size_t n;
    char *s2[] = {"sweep.system.n_p=500", "system.lx=0.045", "system.ly=0.0225", "system.n_c=100",
                  "system.n_p=300"};
    assert_int_equal(gs_sweep_load("presets/fig05_msw_vs_c.ini", s2, 5, &sw), GS_OK);
    assert_int_equal(gs_sweep_expand(&sw, "presets/fig05_msw_vs_c.ini", s2, 5, &m, &n), GS_OK);
    char sub[128];
    snprintf(sub, sizeof sub, "%s/none", dir);
    gs_aggregate_target opt = {.preset = "presets/fig05_msw_vs_c.ini", .out_dir = sub, .quiet = 1};
    assert_int_equal(gs_aggregate_write(&opt, &sw, m, n), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "finished"));
    free(m);
}

static void histograms_average_runs_and_find_the_peak(void **state)
{
    (void)state;
    char *s3[] = {"sweep.system.compacity=0.45",
                  "sweep.runs=2",
                  "system.lx=0.045",
                  "system.ly=0.0225",
                  "system.n_c=100",
                  "system.n_p=300"};
    gs_sweep sw;
    gs_member *m;
    size_t n;
    assert_int_equal(gs_sweep_load("presets/fig07_voronoi_hist.ini", s3, 6, &sw), GS_OK);
    assert_int_equal(gs_sweep_expand(&sw, "presets/fig07_voronoi_hist.ini", s3, 6, &m, &n), GS_OK);
    assert_int_equal(n, 2);
    char sub[128];
    snprintf(sub, sizeof sub, "%s/hist", dir);
    mkdir(sub, 0755);
    const double centre[2] = {0.605, 0.705}; /* bin centres */
    for (size_t i = 0; i < n; i++) {
        char path[256];
        snprintf(path, sizeof path, "%s/%s", sub, m[i].dir);
        mkdir(path, 0755);
        static gs_scene sc;
        char *all[8] = {s3[2], s3[3], s3[4], s3[5], (char *)m[i].sets[0], (char *)m[i].sets[1]};
        assert_int_equal(gs_scene_load("presets/fig07_voronoi_hist.ini", all, 6, &sc), GS_OK);
        snprintf(path, sizeof path, "%s/%s/params.ini", sub, m[i].dir);
        assert_int_equal(gs_scene_write_params(&sc, path), GS_OK);
        snprintf(path, sizeof path, "%s/%s/voronoi_hist.csv", sub, m[i].dir);
        FILE *f = fopen(path, "w");
        fprintf(f, "rho,density\n");
        for (int b = 0; b < 100; b++) {
            /* a narrow high peak of isolated c's at 0.045 (as at C = 0.74) and a broad one
               of the clustered c's at the run's centre */
            double r = 0.005 + 0.01 * b, d = (r - centre[i]) / 0.05, e = (r - 0.045) / 0.02;
            fprintf(f, "%.17g,%.17g\n", r, 1.2 * exp(-0.5 * e * e) + exp(-0.5 * d * d));
        }
        fclose(f);
        snprintf(path, sizeof path, "%s/%s/.done", sub, m[i].dir);
        fclose(fopen(path, "w"));
    }
    gs_aggregate_target opt = {
        .preset = "presets/fig07_voronoi_hist.ini", .out_dir = sub, .quiet = 1};
    if (gs_aggregate_write(&opt, &sw, m, n))
        fail_msg("%s", gs_last_error());
    char path[256];
    snprintf(path, sizeof path, "%s/peaks.csv", sub);
    gs_csv_table t = {0};
    assert_int_equal(gs_csv_read(path, &t), GS_OK);
    assert_int_equal(t.n_rows, 1);
    /* the highest peak is the isolated c's in both runs; it is also the leftmost */
    assert_true(fabs(column(&t, "position")[0] - 0.045) < 1e-9);
    assert_true(fabs(column(&t, "position_err")[0]) < 1e-12);
    assert_true(fabs(column(&t, "left_position")[0] - 0.045) < 1e-9);
    /* full width at 3/4 height of a Gaussian of sd s: 2 sqrt(2 ln(4/3)) s, 0.0303 for 0.02 */
    assert_true(fabs(column(&t, "left_width")[0] - 0.0303) < 0.011);
    /* the rightmost at 0.605 and 0.705: mean 0.655 +- 0.05, width 0.0759 for sd 0.05 */
    assert_true(fabs(column(&t, "right_position")[0] - 0.655) < 1e-9);
    assert_true(fabs(column(&t, "right_position_err")[0] - 0.05) < 1e-9);
    assert_true(fabs(column(&t, "right_width")[0] - 0.0759) < 0.011);
    assert_true(fabs(column(&t, "x")[0] - 0.45) < 2e-3);
    gs_csv_table_free(&t);
    snprintf(path, sizeof path, "%s/figure_peaks.png", sub);
    assert_int_equal(access(path, R_OK), 0);
    snprintf(path, sizeof path, "%s/figure_histogram.pdf", sub);
    assert_int_equal(access(path, R_OK), 0);
    free(m);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(late_values_give_mean_and_half_difference),
        cmocka_unit_test(a_ratio_measure_divides_the_late_values),
        cmocka_unit_test(sigmoid_fit_finds_the_midpoint_of_the_rise),
        cmocka_unit_test(series_curves_keep_only_evaluated_rows),
        cmocka_unit_test(nothing_finished_is_an_error),
        cmocka_unit_test(histograms_average_runs_and_find_the_peak),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
