/* Plots: where the legend goes (a corner no curve crosses, else outside the box), the files a
   plot writes, and pages of panels with their curves' own styles. */
#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "granseg/image.h"
#include "granseg/plot.h"
#include "granseg/png_writer.h"
#include "granseg/status.h"

static const double unit_axes[4] = {0, 1, 0, 1};

/* Points along a line from (xa, ya) to (xb, yb), n of them. */
static void line_points(double *x, double *y, size_t n, double xa, double ya, double xb, double yb)
{
    for (size_t i = 0; i < n; i++) {
        double f = n > 1 ? (double)i / (double)(n - 1) : 0;
        x[i] = xa + f * (xb - xa);
        y[i] = ya + f * (yb - ya);
    }
}

static void the_first_free_corner_is_taken(void **state)
{
    (void)state;
    gs_plot_def def = gs_plot_def_default();
    double x[50], y[50];
    /* a curve along the top from the left: the top left is taken, the top right is free */
    line_points(x, y, 50, 0.0, 0.95, 0.5, 0.95);
    gs_plot_curve c = {.label = "C = 0.5", .n = 50, .x = x, .y = y, .line = 1};
    assert_int_equal(gs_plot_legend_place(&def, &c, 1, 1, 7, unit_axes), GS_LEGEND_TOP_RIGHT);
    /* along the whole top: a bottom corner */
    line_points(x, y, 50, 0.0, 0.95, 1.0, 0.95);
    assert_int_equal(gs_plot_legend_place(&def, &c, 1, 1, 7, unit_axes), GS_LEGEND_BOTTOM_LEFT);
    /* nothing in the top half: the preferred top left; with legend_right the top right */
    line_points(x, y, 50, 0.0, 0.1, 1.0, 0.2);
    assert_int_equal(gs_plot_legend_place(&def, &c, 1, 1, 7, unit_axes), GS_LEGEND_TOP_LEFT);
    def.legend_right = 1;
    assert_int_equal(gs_plot_legend_place(&def, &c, 1, 1, 7, unit_axes), GS_LEGEND_TOP_RIGHT);
}

/* Two points outside the top left corner joined by a line through it: the line counts. */
static void a_line_between_points_counts(void **state)
{
    (void)state;
    gs_plot_def def = gs_plot_def_default();
    double x[2] = {0.0, 0.3}, y[2] = {0.9, 1.0};
    gs_plot_curve c = {.label = "a", .n = 2, .x = x, .y = y, .line = 1};
    assert_int_not_equal(gs_plot_legend_place(&def, &c, 1, 1, 1, unit_axes), GS_LEGEND_TOP_LEFT);
    /* as symbols only, nothing is drawn between them: the corner is free */
    c.line = 0;
    c.points = 1;
    assert_int_equal(gs_plot_legend_place(&def, &c, 1, 1, 1, unit_axes), GS_LEGEND_TOP_LEFT);
}

/* Error bars reach into a corner that their points stay out of. */
static void error_bars_count(void **state)
{
    (void)state;
    gs_plot_def def = gs_plot_def_default();
    double x[1] = {0.05}, y[1] = {0.5}, e[1] = {0.45};
    gs_plot_curve c = {.label = "a", .n = 1, .x = x, .y = y, .err = e, .points = 1};
    gs_legend_place p = gs_plot_legend_place(&def, &c, 1, 1, 1, unit_axes);
    assert_int_not_equal(p, GS_LEGEND_TOP_LEFT);
    assert_int_not_equal(p, GS_LEGEND_BOTTOM_LEFT);
}

/* Eight noisy curves filling the box (as figure 4's): no free corner, the legend goes
   outside, and the plot is still written at its size. */
static void a_full_box_puts_the_legend_outside(void **state)
{
    (void)state;
    enum { N = 400, CURVES = 8 };
    static double x[N], y[CURVES][N];
    static char labels[CURVES][16];
    gs_plot_curve c[CURVES];
    unsigned s = 1;
    for (int k = 0; k < CURVES; k++) {
        for (int i = 0; i < N; i++) {
            s = s * 1103515245u + 12345u;
            x[i] = i * 0.5;
            y[k][i] = 0.54 + 0.02 * k + 0.01 * ((s >> 16) % 1000) / 1000.0;
        }
        snprintf(labels[k], sizeof labels[k], "C = 0.%d", 40 + 4 * k);
        c[k] = (gs_plot_curve){.label = labels[k], .n = N, .x = x, .y = y[k], .line = 1};
    }
    gs_plot_def def = gs_plot_def_default();
    const double axes[4] = {0, 200, 0.53, 0.70};
    assert_int_equal(gs_plot_legend_place(&def, c, CURVES, CURVES, 8, axes), GS_LEGEND_OUTSIDE);
    char dir[] = "/tmp/gs_plot_test_XXXXXX", stem[64], path[80];
    assert_non_null(mkdtemp(dir));
    snprintf(stem, sizeof stem, "%s/p", dir);
    def.x_label = "t [s]";
    def.y_label = "area";
    assert_int_equal(gs_plot_write(&def, c, CURVES, stem), GS_OK);
    gs_image img = {0};
    snprintf(path, sizeof path, "%s.png", stem);
    assert_int_equal(gs_png_read(path, &img), GS_OK);
    assert_int_equal(img.width, 800);
    assert_int_equal(img.height, 560);
    gs_image_free(&img);
    static const char *const ext[] = {"png", "pdf", "csv"};
    for (int i = 0; i < 3; i++) {
        snprintf(path, sizeof path, "%s.%s", stem, ext[i]);
        assert_int_equal(access(path, R_OK), 0);
        unlink(path);
    }
    rmdir(dir);
}

/* Logarithmic axes: points at 1, 10, 100 and 1000 on both axes sit at equal pixel steps (on
   linear axes the first three would crowd into the first tenth); a point at 0 is left out
   without failing; the CSV keeps the values themselves. */
static void log_axes_space_decades_evenly(void **state)
{
    (void)state;
    double x[5] = {0, 1, 10, 100, 1000}, y[5] = {1, 1, 10, 100, 1000};
    gs_plot_curve c = {.label = "", .n = 5, .x = x, .y = y, .points = 1};
    gs_plot_def def = gs_plot_def_default();
    def.log_x = def.log_y = 1;
    char dir[] = "/tmp/gs_plot_test_XXXXXX", stem[64], path[80];
    assert_non_null(mkdtemp(dir));
    snprintf(stem, sizeof stem, "%s/log", dir);
    assert_int_equal(gs_plot_write(&def, &c, 1, stem), GS_OK);
    gs_image img = {0};
    snprintf(path, sizeof path, "%s.png", stem);
    assert_int_equal(gs_png_read(path, &img), GS_OK);
    /* the first curve's colour, RGB (0, 114, 178), in gs_image's BGRA order: the columns and
       rows holding it, in runs */
    double cx[8], cy[8];
    int nx = 0, ny = 0;
    for (int pass = 0; pass < 2; pass++) {
        int outer = pass ? img.height : img.width, inner = pass ? img.width : img.height;
        int run_start = -1;
        for (int a = 0; a <= outer; a++) {
            int hit = 0;
            for (int b = 0; a < outer && b < inner && !hit; b++) {
                int px = pass ? b : a, py = pass ? a : b;
                const uint8_t *p = img.pixels + 4 * ((size_t)py * (size_t)img.width + (size_t)px);
                hit = abs(p[0] - 178) < 40 && abs(p[1] - 114) < 40 && abs(p[2] - 0) < 40;
            }
            if (hit && run_start < 0)
                run_start = a;
            if (!hit && run_start >= 0) {
                double centre = 0.5 * (run_start + a - 1);
                if (pass == 0 && nx < 8)
                    cx[nx++] = centre;
                if (pass == 1 && ny < 8)
                    cy[ny++] = centre;
                run_start = -1;
            }
        }
    }
    gs_image_free(&img);
    assert_int_equal(nx, 4);
    assert_int_equal(ny, 4);
    for (int i = 1; i < 3; i++) {
        assert_true(fabs((cx[i + 1] - cx[i]) - (cx[1] - cx[0])) < 3);
        assert_true(fabs((cy[i + 1] - cy[i]) - (cy[1] - cy[0])) < 3);
    }
    assert_true(cx[1] - cx[0] > 100);
    snprintf(path, sizeof path, "%s.csv", stem);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char text[512] = {0};
    assert_true(fread(text, 1, sizeof text - 1, f) > 0);
    fclose(f);
    assert_non_null(strstr(text, ",1000,1000,"));
    static const char *const ext[] = {"png", "pdf", "csv"};
    for (int i = 0; i < 3; i++) {
        snprintf(path, sizeof path, "%s.%s", stem, ext[i]);
        unlink(path);
    }
    rmdir(dir);
}

/* Pixels of one colour (RGB, within 30 per channel) in columns x0..x1 and rows y0..y1. */
static size_t count_colour(const gs_image *img, int x0, int x1, int y0, int y1, int r, int g, int b)
{
    size_t n = 0;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            const uint8_t *p = img->pixels + 4 * ((size_t)y * (size_t)img->width + (size_t)x);
            n += abs(p[2] - r) < 30 && abs(p[1] - g) < 30 && abs(p[0] - b) < 30;
        }
    return n;
}

/* Explicit error-bar ends bound the range, count for the legend's corner and go into the CSV
   as lo and hi columns. */
static void explicit_bar_ends_are_drawn_and_kept(void **state)
{
    (void)state;
    double x[2] = {0.05, 0.5}, y[2] = {0.5, 0.5}, lo[2] = {0.45, 0.0}, hi[2] = {0.95, 0.6};
    gs_plot_curve c = {.label = "a", .n = 2, .x = x, .y = y, .lo = lo, .hi = hi, .points = 1};
    gs_plot_def def = gs_plot_def_default();
    /* the first bar reaches the top left corner, the points stay out of it */
    assert_int_not_equal(gs_plot_legend_place(&def, &c, 1, 1, 1, unit_axes), GS_LEGEND_TOP_LEFT);
    char dir[] = "/tmp/gs_plot_test_XXXXXX", stem[64], path[80];
    assert_non_null(mkdtemp(dir));
    snprintf(stem, sizeof stem, "%s/ends", dir);
    assert_int_equal(gs_plot_write(&def, &c, 1, stem), GS_OK);
    snprintf(path, sizeof path, "%s.csv", stem);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char text[512] = {0};
    assert_true(fread(text, 1, sizeof text - 1, f) > 0);
    fclose(f);
    assert_non_null(strstr(text, "curve,x,y,err,lo,hi\na,0.050000000000000003,0.5,,0.45"));
    assert_non_null(strstr(text, "\na,0.5,0.5,,0,0.59999999999999998\n"));
    static const char *const ext[] = {"png", "pdf", "csv"};
    for (int i = 0; i < 3; i++) {
        snprintf(path, sizeof path, "%s.%s", stem, ext[i]);
        assert_int_equal(access(path, R_OK), 0);
        unlink(path);
    }
    rmdir(dir);
}

/* A page of three panels, two per row: one PNG of two rows of panels, nothing beside it; the
   curves' own colours and their bars' colour are drawn in their panel only, and a panel
   without curves shows its message. */
static void a_page_of_panels_fills_its_grid(void **state)
{
    (void)state;
    enum { N = 20 };
    double x[N], y[N], lo[N], hi[N];
    const char *text[N] = {"first"};
    for (int i = 0; i < N; i++) {
        x[i] = 1 + i;
        y[i] = 10 + i;
        lo[i] = y[i] - 3;
        hi[i] = y[i] + 3;
    }
    gs_plot_curve left = {.n = N, .x = x, .y = y, .line = 1};
    gs_plot_curve right[2] = {{.n = N,
                               .x = x,
                               .y = y,
                               .lo = lo,
                               .hi = hi,
                               .points = 1,
                               .colour = GS_PLOT_RGB(200, 30, 30),
                               .bar_colour = GS_PLOT_RGB(0, 160, 0),
                               .bars_under = 1,
                               .text = text},
                              {.label = "front",
                               .n = 2,
                               .x = x,
                               .y = y,
                               .points = 1,
                               .line = 1,
                               .symbol = GS_SYMBOL_CIRCLE,
                               .colour = GS_PLOT_RGB(230, 120, 20),
                               .width = 2}};
    gs_plot_panel panels[3] = {
        {.def = gs_plot_def_default(), .curves = &left, .n_curves = 1},
        {.def = gs_plot_def_default(), .curves = right, .n_curves = 2},
        {.def = gs_plot_def_default(), .message = "no successful setting"},
    };
    panels[1].def.log_x = panels[1].def.log_y = 1;
    panels[1].def.x_range[0] = -0.5;
    panels[1].def.x_range[1] = 2;
    char dir[] = "/tmp/gs_plot_test_XXXXXX", path[80];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/page.png", dir);
    assert_int_equal(gs_plot_write_panels(panels, 3, 2, 320, 240, path), GS_OK);
    gs_image img = {0};
    assert_int_equal(gs_png_read(path, &img), GS_OK);
    assert_int_equal(img.width, 640);
    assert_int_equal(img.height, 480);
    assert_true(count_colour(&img, 320, 640, 0, 240, 200, 30, 30) > 20);
    assert_true(count_colour(&img, 320, 640, 0, 240, 0, 160, 0) > 20);
    assert_true(count_colour(&img, 320, 640, 0, 240, 230, 120, 20) > 20);
    assert_int_equal(count_colour(&img, 0, 320, 0, 240, 200, 30, 30), 0);
    assert_int_equal(count_colour(&img, 0, 640, 240, 480, 200, 30, 30), 0);
    /* the message: text in the lower left panel, the lower right panel blank (all white) */
    size_t pixels = 320 * 240;
    assert_true(count_colour(&img, 0, 320, 240, 480, 255, 255, 255) < pixels - 100);
    assert_int_equal(count_colour(&img, 320, 640, 240, 480, 255, 255, 255), pixels);
    gs_image_free(&img);
    snprintf(path, sizeof path, "%s/page.pdf", dir);
    assert_int_not_equal(access(path, F_OK), 0);
    snprintf(path, sizeof path, "%s/page.png", dir);
    unlink(path);
    assert_int_equal(rmdir(dir), 0); /* nothing else was written */
    assert_int_equal(gs_plot_write_panels(panels, 0, 2, 320, 240, path), GS_ERR_INVALID);
    assert_int_equal(gs_plot_write_panels(panels, 3, 2, 8, 240, path), GS_ERR_INVALID);
}

/* A legend too wide for the page, outside a box the curve fills: the box keeps room to draw
   in, so the axes' numbers and labels are there (dark pixels left of the box, where PLplot
   drew nothing when the box had no width left) and the legend beside it. */
static void a_legend_wider_than_the_page_keeps_the_axes(void **state)
{
    (void)state;
    enum { N = 60 };
    double x[N], y[N];
    for (int i = 0; i < N; i++) {
        x[i] = i;
        y[i] = (i % 2) ? 1.0 : 0.0; /* zigzag across the whole box: no corner free */
    }
    /* 95 characters, mostly digits (the widest): the longest label a fit's legend holds */
    const char *label = "sigmoid midpoint C = 0.521 +- 884677874052442240.000 (rms 0.0015) "
                        "0123456789012345678901234567";
    gs_plot_curve c = {.label = label, .n = N, .x = x, .y = y, .line = 1};
    gs_plot_def def = gs_plot_def_default();
    def.x_label = "compacity C [1]";
    def.y_label = "late area";
    const double axes[4] = {-2, 61, -0.1, 1.1};
    assert_int_equal(gs_plot_legend_place(&def, &c, 1, 1, strlen(label), axes), GS_LEGEND_OUTSIDE);
    char dir[] = "/tmp/gs_plot_test_XXXXXX", stem[64], path[80];
    assert_non_null(mkdtemp(dir));
    snprintf(stem, sizeof stem, "%s/wide", dir);
    assert_int_equal(gs_plot_write(&def, &c, 1, stem), GS_OK);
    gs_image img = {0};
    snprintf(path, sizeof path, "%s.png", stem);
    assert_int_equal(gs_png_read(path, &img), GS_OK);
    int margin = img.width / 10;
    size_t left = (size_t)margin * (size_t)img.height;
    assert_true(count_colour(&img, 0, margin, 0, img.height, 0, 0, 0) > 100);
    assert_true(count_colour(&img, 0, margin, 0, img.height, 255, 255, 255) < left);
    /* the legend's frame and text in the right quarter, beyond the box, and all of it on the
       page: the last 5 columns are blank */
    size_t right = (size_t)(img.width - img.width * 3 / 4) * (size_t)img.height;
    assert_true(count_colour(&img, img.width * 3 / 4, img.width, 0, img.height, 255, 255, 255) <
                right - 200);
    assert_int_equal(count_colour(&img, img.width - 5, img.width, 0, img.height, 255, 255, 255),
                     5 * (size_t)img.height);
    gs_image_free(&img);
    static const char *const ext[] = {"png", "pdf", "svg", "csv"};
    for (int i = 0; i < 4; i++) {
        snprintf(path, sizeof path, "%s.%s", stem, ext[i]);
        unlink(path);
    }
    assert_int_equal(rmdir(dir), 0);
}

/* An operation PLplot refuses (here characters far too large for any viewport) makes it skip
   part of the drawing and carry on: the plot fails instead, naming the file and PLplot's
   reason, and leaves no PNG, PDF or SVG that would look whole, not even one an earlier run
   wrote under the name (the CSV of the values is whole). */
static void an_operation_plplot_aborts_fails_the_plot(void **state)
{
    (void)state;
    double x[3] = {1, 2, 3}, y[3] = {1, 2, 3};
    gs_plot_curve c = {.label = "a", .n = 3, .x = x, .y = y, .points = 1};
    gs_plot_def def = gs_plot_def_default();
    def.char_scale = 1e3;
    char dir[] = "/tmp/gs_plot_test_XXXXXX", stem[64], path[80];
    assert_non_null(mkdtemp(dir));
    snprintf(stem, sizeof stem, "%s/refused", dir);
    /* a drawing an earlier run left under the name goes too */
    snprintf(path, sizeof path, "%s.pdf", stem);
    FILE *old = fopen(path, "w");
    assert_non_null(old);
    fputs("%PDF-1.5 an earlier plot\n%%EOF\n", old);
    fclose(old);
    assert_int_equal(gs_plot_write(&def, &c, 1, stem), GS_ERR_IO);
    snprintf(path, sizeof path, "%s.png", stem);
    assert_non_null(strstr(gs_last_error(), path));
    assert_non_null(strstr(gs_last_error(), "PLplot: plvpor"));
    assert_int_not_equal(access(path, F_OK), 0);
    snprintf(path, sizeof path, "%s.pdf", stem);
    assert_int_not_equal(access(path, F_OK), 0);
    snprintf(path, sizeof path, "%s.svg", stem);
    assert_int_not_equal(access(path, F_OK), 0);
    snprintf(path, sizeof path, "%s.csv", stem);
    assert_int_equal(unlink(path), 0);
    assert_int_equal(rmdir(dir), 0); /* no temporary left beside it */
    /* the next plot draws as before */
    def.char_scale = gs_plot_def_default().char_scale;
    strcpy(dir, "/tmp/gs_plot_test_XXXXXX");
    assert_non_null(mkdtemp(dir));
    snprintf(stem, sizeof stem, "%s/after", dir);
    assert_int_equal(gs_plot_write(&def, &c, 1, stem), GS_OK);
    static const char *const ext[] = {"png", "pdf", "svg", "csv"};
    for (int i = 0; i < 4; i++) {
        snprintf(path, sizeof path, "%s.%s", stem, ext[i]);
        assert_int_equal(unlink(path), 0);
    }
    assert_int_equal(rmdir(dir), 0);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(the_first_free_corner_is_taken),
        cmocka_unit_test(a_line_between_points_counts),
        cmocka_unit_test(error_bars_count),
        cmocka_unit_test(a_full_box_puts_the_legend_outside),
        cmocka_unit_test(log_axes_space_decades_evenly),
        cmocka_unit_test(explicit_bar_ends_are_drawn_and_kept),
        cmocka_unit_test(a_page_of_panels_fills_its_grid),
        cmocka_unit_test(a_legend_wider_than_the_page_keeps_the_axes),
        cmocka_unit_test(an_operation_plplot_aborts_fails_the_plot),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
