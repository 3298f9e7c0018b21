#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include <cmocka.h>

#include "granseg/voronoi.h"
#include "test_analysis_fixtures.h"

static double wall_distance(const gs_snapshot *s, size_t i)
{
    return fmin(fmin(s->x[i], s->lx - s->x[i]), fmin(s->y[i], s->ly - s->y[i]));
}

static void hexagonal_packing_has_rho_one_inside(void **state)
{
    (void)state;
    gs_frame f = {0};
    fx_hex_box(&f, 20, 14);
    /* Leave a margin so the convex hull is the outer ring only. */
    gs_voronoi *v;
    assert_int_equal(gs_voronoi_create(&v), GS_OK);
    gs_voronoi_stats st;
    const gs_voronoi_cells *cells;
    assert_int_equal(gs_voronoi_density(v, &f.snap, &st, &cells), GS_OK);
    size_t interior = 0;
    for (size_t k = 0; k < cells->n_cells; k++) {
        size_t i = cells->particle[k];
        if (wall_distance(&f.snap, i) > 3 * FX_RC) {
            assert_true(fabs(cells->rho[k] - 1.0) < 1e-12);
            interior++;
        }
        /* Next to the staggered row ends a cell reaches the wall past a missing neighbour:
         * 9/8 of a hexagon, so rho = 8/9. */
        if (fabs(cells->rho[k] - 1.0) > 1e-12)
            assert_true(fabs(cells->rho[k] - 8.0 / 9.0) < 1e-12);
    }
    assert_true(interior >= 14 * 8);
    /* Hull c's (the outer ring and the staggered ends) are left out. */
    assert_true(st.cells < f.snap.n && st.cells > f.snap.n / 2);
    assert_true(st.rho_mean > 0.99 && st.rho_mean < 1.0);
    gs_voronoi_free(v);
    gs_frame_free(&f);
}

static void square_lattice_has_rho_sqrt3_over_2(void **state)
{
    (void)state;
    gs_frame f = {0};
    fx_begin(&f, 0.02, 0.015);
    for (int j = 0; j < 9; j++)
        for (int i = 0; i < 12; i++)
            fx_add(&f, 0.0015 + 2 * FX_RC * i, 0.0015 + 2 * FX_RC * j, GS_SPECIES_C);
    gs_voronoi *v;
    assert_int_equal(gs_voronoi_create(&v), GS_OK);
    gs_voronoi_stats st;
    const gs_voronoi_cells *cells;
    assert_int_equal(gs_voronoi_density(v, &f.snap, &st, &cells), GS_OK);
    /* Interior of a 12 x 9 lattice: 10 x 7 cells, all squares of side 2 R. */
    assert_int_equal(st.cells, 10 * 7);
    for (size_t k = 0; k < cells->n_cells; k++) {
        assert_true(fabs(cells->rho[k] - 2 * sqrt(3.0) / 4) < 1e-12);
        size_t m = cells->offsets[k + 1] - cells->offsets[k];
        assert_true(m >= 4);
    }
    gs_voronoi_free(v);
    gs_frame_free(&f);
}

static void cells_tile_the_box(void **state)
{
    (void)state;
    gs_frame f = {0};
    fx_random_mix(&f, 0.04, 0.03, 150, 300, 7);
    gs_voronoi *v;
    assert_int_equal(gs_voronoi_create(&v), GS_OK);
    assert_int_equal(gs_voronoi_of_c(v, &f.snap, 0), GS_OK);
    double sum = 0;
    for (size_t i = 0; i < gs_voronoi_site_count(v); i++) {
        const double *px, *py;
        size_t m = gs_voronoi_cell(v, i, &px, &py);
        assert_true(m >= 3);
        for (size_t k = 0; k < m; k++)
            assert_true(px[k] >= 0 && px[k] <= 0.04 && py[k] >= 0 && py[k] <= 0.03);
        sum += gs_voronoi_cell_area(v, i);
    }
    assert_true(fabs(sum - 0.04 * 0.03) < 1e-12 * 0.04 * 0.03 * 150);
    gs_voronoi_free(v);
    gs_frame_free(&f);
}

static void cell_of_a_wall_c_is_clipped_at_the_wall(void **state)
{
    (void)state;
    /* Three c's in a row along x in a narrow box: the middle cell is the strip between the
     * bisectors, cut by the walls y = 0 and y = ly. */
    double x[3] = {0.002, 0.005, 0.010}, y[3] = {0.001, 0.002, 0.0015};
    gs_voronoi *v;
    assert_int_equal(gs_voronoi_create(&v), GS_OK);
    assert_int_equal(gs_voronoi_power(v, 3, x, y, NULL, 0.012, 0.003), GS_OK);
    double total = 0;
    for (size_t i = 0; i < 3; i++)
        total += gs_voronoi_cell_area(v, i);
    assert_true(fabs(total - 0.012 * 0.003) < 1e-18);
    /* Cell 0 is the part of the box nearer (2, 1) mm than (5, 2) mm: a trapezoid between
     * x = 0 and their bisector, cut by the walls y = 0 and y = 3 mm. */
    double a0 = gs_voronoi_cell_area(v, 0);
    /* The bisector is 3 (x - 3.5) + (y - 1.5) = 0 [mm]. */
    double xb0 = (3.5 + 1.5 / 3) * 1e-3, xb3 = (3.5 - 1.5 / 3) * 1e-3;
    assert_true(fabs(a0 - 0.5 * (xb0 + xb3) * 0.003) < 1e-18);
    gs_voronoi_free(v);
}

static void power_diagram_shifts_the_bisector_by_the_weights(void **state)
{
    (void)state;
    /* Two sites on y = 0.5, distance d = 0.4: the power bisector sits at x where
     * (x - x0)^2 - w0 = (x - x1)^2 - w1. */
    double x[2] = {0.3, 0.7}, y[2] = {0.5, 0.5}, w[2] = {0.04, 0.01};
    gs_voronoi *v;
    assert_int_equal(gs_voronoi_create(&v), GS_OK);
    assert_int_equal(gs_voronoi_power(v, 2, x, y, w, 1.0, 1.0), GS_OK);
    double xb = (0.7 * 0.7 - 0.3 * 0.3 - (0.01 - 0.04)) / (2 * 0.4);
    assert_true(fabs(gs_voronoi_cell_area(v, 0) - xb) < 1e-14);
    assert_true(fabs(gs_voronoi_cell_area(v, 1) - (1 - xb)) < 1e-14);
    gs_voronoi_free(v);
}

/* The diagram of sites (x, y, w) built in halves on two threads has the cells of the diagram
 * built in one piece; returns the pieces the halves run used. */
static int halves_match_one_piece(size_t n, const double *x, const double *y, const double *w,
                                  double lx, double ly)
{
    gs_voronoi *one, *two;
    assert_int_equal(gs_voronoi_create(&one), GS_OK);
    assert_int_equal(gs_voronoi_create(&two), GS_OK);
    gs_voronoi_set_threads(one, 1);
    assert_int_equal(gs_voronoi_power(one, n, x, y, w, lx, ly), GS_OK);
    assert_int_equal(gs_voronoi_part_count(one), 1);
    /* Twice: the second call finds the helper thread started. Setting the threads each time
     * forgets the timings, so that a busy machine cannot make the second call one piece. */
    for (int k = 0; k < 2; k++) {
        gs_voronoi_set_threads(two, 2);
        assert_int_equal(gs_voronoi_power(two, n, x, y, w, lx, ly), GS_OK);
    }
    double total = 0;
    for (size_t i = 0; i < n; i++) {
        double a = gs_voronoi_cell_area(one, i), b = gs_voronoi_cell_area(two, i);
        assert_true(fabs(a - b) <= 1e-12 * fmax(a, 1e-12 * lx * ly));
        total += b;
    }
    assert_true(fabs(total - lx * ly) < 1e-12 * lx * ly);
    int parts = gs_voronoi_part_count(two);
    gs_voronoi_free(one);
    gs_voronoi_free(two);
    return parts;
}

static void halves_give_the_whole_diagram(void **state)
{
    (void)state;
    /* The benchmark's mixture (1600 c's in the full tray), plain and with random weights. */
    gs_frame f = {0};
    fx_random_mix(&f, 0.18, 0.09, 1600, 0, 3);
    size_t n = f.snap.n;
    double *w = malloc(n * sizeof *w);
    uint64_t seed = 7;
    for (size_t i = 0; i < n; i++) {
        double a = FX_RC * (1 + 0.3 * fx_uniform(&seed));
        w[i] = a * a;
    }
    assert_int_equal(halves_match_one_piece(n, f.x, f.y, NULL, 0.18, 0.09), 2);
    assert_int_equal(halves_match_one_piece(n, f.x, f.y, w, 0.18, 0.09), 2);
    /* A hexagonal crystal filling a tall box: the split runs across y, through lattice rows. */
    gs_frame g = {0};
    fx_hex_box(&g, 30, 60);
    assert_int_equal(halves_match_one_piece(g.snap.n, g.x, g.y, NULL, g.snap.lx, g.snap.ly), 2);
    /* A hole 24 mm wide at the middle: cells at its rim reach sites across it, beyond the
     * halo, so the check fails and the diagram is built again in one piece. */
    gs_frame h = {0};
    fx_begin(&h, 0.18, 0.09);
    for (size_t i = 0; i < n; i++)
        if (hypot(f.x[i] - 0.094, f.y[i] - 0.045) > 0.012)
            fx_add(&h, f.x[i], f.y[i], GS_SPECIES_C);
    assert_int_equal(halves_match_one_piece(h.snap.n, h.x, h.y, NULL, 0.18, 0.09), 1);
    free(w);
    gs_frame_free(&f);
    gs_frame_free(&g);
    gs_frame_free(&h);
}

static void bad_input_is_rejected(void **state)
{
    (void)state;
    gs_voronoi *v;
    assert_int_equal(gs_voronoi_create(&v), GS_OK);
    gs_frame f = {0};
    fx_begin(&f, 0.01, 0.01);
    gs_voronoi_stats st;
    assert_int_equal(gs_voronoi_density(v, &f.snap, &st, NULL), GS_ERR_INVALID); /* no c's */
    fx_add(&f, 0.002, 0.002, GS_SPECIES_C);
    fx_add(&f, 0.005, 0.004, GS_SPECIES_C);
    fx_add(&f, 0.008, 0.002, GS_SPECIES_C);
    fx_add(&f, 0.005, 0.008, GS_SPECIES_C);
    assert_int_equal(gs_voronoi_density(v, &f.snap, &st, NULL), GS_OK);
    assert_int_equal(st.cells, 1);
    f.x[1] = NAN;
    assert_int_equal(gs_voronoi_density(v, &f.snap, &st, NULL), GS_ERR_INVALID);
    f.x[1] = 0.005;
    f.radius[2] = 0;
    assert_int_equal(gs_voronoi_density(v, &f.snap, &st, NULL), GS_ERR_INVALID);
    f.radius[2] = -1e-3;
    assert_int_equal(gs_voronoi_density(v, &f.snap, &st, NULL), GS_ERR_INVALID);
    f.radius[2] = FX_RC;
    f.snap.lx = NAN;
    assert_int_equal(gs_voronoi_density(v, &f.snap, &st, NULL), GS_ERR_INVALID);
    double x = 0.5, y = 0.5;
    assert_int_equal(gs_voronoi_power(v, 0, &x, &y, NULL, 1, 1), GS_ERR_INVALID);
    assert_int_equal(gs_voronoi_power(NULL, 1, &x, &y, NULL, 1, 1), GS_ERR_INVALID);
    double w = -1;
    assert_int_equal(gs_voronoi_power(v, 1, &x, &y, &w, 1, 1), GS_ERR_INVALID);
    gs_voronoi_free(v);
    gs_frame_free(&f);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(hexagonal_packing_has_rho_one_inside),
        cmocka_unit_test(square_lattice_has_rho_sqrt3_over_2),
        cmocka_unit_test(cells_tile_the_box),
        cmocka_unit_test(cell_of_a_wall_c_is_clipped_at_the_wall),
        cmocka_unit_test(power_diagram_shifts_the_bisector_by_the_weights),
        cmocka_unit_test(halves_give_the_whole_diagram),
        cmocka_unit_test(bad_input_is_rejected),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
