#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "granseg/available_area.h"
#include "granseg/domains.h"
#include "granseg/end_walls.h"
#include "granseg/measures.h"
#include "granseg/params.h"
#include "granseg/voronoi.h"
#include "granseg/walls.h"
#include "test_analysis_fixtures.h"

static void columns_follow_the_named_measures(void **state)
{
    (void)state;
    gs_sample_def d = gs_sample_def_default();
    d.measures = GS_MEASURE_AVAILABLE_AREA | GS_MEASURE_TEMPERATURE;
    gs_measure_set *set;
    assert_int_equal(gs_measure_set_create(&d, NULL, &set), GS_OK);
    assert_int_equal(gs_measure_set_column_count(set), 7);
    assert_string_equal(gs_measure_set_column_name(set, 0), "available_area");
    assert_string_equal(gs_measure_set_column_name(set, 1), "temp_c");
    assert_string_equal(gs_measure_set_column_name(set, 6), "temp_p_y");
    assert_null(gs_measure_set_column_name(set, 7));
    gs_measure_set_free(set);
    d.measures =
        GS_MEASURE_MSW | GS_MEASURE_AVAILABLE_AREA | GS_MEASURE_VORONOI | GS_MEASURE_TEMPERATURE;
    assert_int_equal(gs_measure_set_create(&d, NULL, &set), GS_OK);
    assert_int_equal(gs_measure_set_column_count(set), 11);
    assert_string_equal(gs_measure_set_column_name(set, 0), "msw");
    assert_string_equal(gs_measure_set_column_name(set, 2), "rho_mean");
    gs_measure_set_free(set);
}

static void preset_keys_parse_into_the_defs(void **state)
{
    (void)state;
    gs_sample_def d = gs_sample_def_default();
    char why[256];
    const gs_param *p =
        gs_param_find(gs_sample_params, gs_sample_param_count, "sample", "measures");
    assert_non_null(p);
    assert_int_equal(gs_param_parse(p, &d, "msw, voronoi", why, sizeof why), GS_OK);
    assert_int_equal(d.measures, GS_MEASURE_MSW | GS_MEASURE_VORONOI);
    p = gs_param_find(gs_sample_params, gs_sample_param_count, "sample", "msw_interval");
    assert_int_equal(gs_param_parse(p, &d, "0.0209", why, sizeof why), GS_OK);
    assert_true(d.msw_interval == 0.0209);
    gs_msw_def m = gs_msw_def_default();
    p = gs_param_find(gs_msw_params, gs_msw_param_count, "msw", "threshold");
    assert_int_equal(gs_param_parse(p, &m, "1.5", why, sizeof why), GS_ERR_INVALID);
    assert_int_equal(gs_param_parse(p, &m, "0.3", why, sizeof why), GS_OK);
    assert_true(m.threshold == 0.3);
    assert_non_null(gs_param_find(gs_msw_params, gs_msw_param_count, "msw", "pixel"));
    assert_non_null(gs_param_find(gs_msw_params, gs_msw_param_count, "msw", "blur"));
    const char *keys[] = {"area_interval", "voronoi_interval", "temperature_interval"};
    for (int k = 0; k < 3; k++)
        assert_non_null(gs_param_find(gs_sample_params, gs_sample_param_count, "sample", keys[k]));
}

static void intervals_schedule_and_mask_the_measures(void **state)
{
    (void)state;
    gs_sample_def d = gs_sample_def_default();
    d.measures = GS_MEASURE_MSW | GS_MEASURE_AVAILABLE_AREA;
    gs_measure_set *set;
    assert_int_equal(gs_measure_set_create(&d, NULL, &set), GS_OK);
    /* 0.0209 s and 0.838 s: the next times walk over both grids. */
    assert_true(fabs(gs_measure_set_next_time(set, 0.0) - 0.0209) < 1e-15);
    assert_true(fabs(gs_measure_set_next_time(set, 0.0209) - 0.0418) < 1e-15);
    double t = 0;
    int area_times = 0;
    for (int k = 0; k < 100; k++) {
        double next = gs_measure_set_next_time(set, t);
        assert_true(next > t);
        t = next;
        if (fabs(t - 0.838 * round(t / 0.838)) < 1e-9)
            area_times++;
    }
    assert_int_equal(area_times, 2); /* 0.838 and 1.676 lie within 100 steps (2.09 s) */
    gs_frame f = {0};
    fx_random_mix(&f, 0.03, 0.02, 60, 120, 5);
    double row[2];
    f.snap.time = 0;
    assert_int_equal(gs_measure_set_evaluate(set, &f.snap, row), GS_OK);
    assert_true(isfinite(row[0]) && isfinite(row[1]));
    f.snap.time = 0.0209;
    assert_int_equal(gs_measure_set_evaluate(set, &f.snap, row), GS_OK);
    assert_true(isfinite(row[0]) && isnan(row[1]));
    f.snap.time = 0.838;
    assert_int_equal(gs_measure_set_evaluate(set, &f.snap, row), GS_OK);
    assert_true(isfinite(row[1]));
    /* Not computed what nobody asked for. */
    assert_null(gs_measure_set_voronoi(set));
    assert_non_null(gs_measure_set_msw_field(set));
    assert_int_equal(gs_measure_set_write_histogram(set, stdout), GS_ERR_INVALID);
    gs_measure_set_free(set);
    d.measures = 0;
    assert_int_equal(gs_measure_set_create(&d, NULL, &set), GS_OK);
    assert_true(isinf(gs_measure_set_next_time(set, 0)));
    gs_measure_set_free(set);
    gs_frame_free(&f);
}

static void values_equal_the_direct_computations(void **state)
{
    (void)state;
    gs_sample_def d = gs_sample_def_default();
    d.measures =
        GS_MEASURE_MSW | GS_MEASURE_AVAILABLE_AREA | GS_MEASURE_VORONOI | GS_MEASURE_TEMPERATURE;
    d.msw_interval = d.area_interval = d.voronoi_interval = d.temperature_interval = 0;
    gs_measure_set *set;
    assert_int_equal(gs_measure_set_create(&d, NULL, &set), GS_OK);
    gs_frame f = {0};
    fx_random_mix(&f, 0.045, 0.03, 150, 300, 11);
    for (size_t i = 0; i < f.snap.n; i++)
        f.vx[i] = 0.01 * (double)(i % 7) - 0.03;
    double row[11];
    assert_int_equal(gs_measure_set_evaluate(set, &f.snap, row), GS_OK);
    gs_voronoi *v;
    assert_int_equal(gs_voronoi_create(&v), GS_OK);
    double area;
    assert_int_equal(gs_available_area_compute(v, &f.snap, FX_RP, &area), GS_OK);
    assert_true(row[1] == area);
    /* The set reused the area's diagram for rho; a fresh diagram gives the same numbers. */
    gs_voronoi_stats st;
    gs_voronoi_free(v);
    assert_int_equal(gs_voronoi_create(&v), GS_OK);
    assert_int_equal(gs_voronoi_density(v, &f.snap, &st, NULL), GS_OK);
    assert_true(fabs(row[2] - st.rho_mean) < 1e-14 && row[4] == (double)st.cells);
    /* Mean cell 0.045 * 0.03 / 150 = 9e-6 m^2 against 2 sqrt(3) R^2 = 1.95e-6 m^2. */
    assert_true(row[2] > 0.15 && row[2] < 0.35);
    const gs_voronoi_cells *cells = gs_measure_set_voronoi(set);
    assert_non_null(cells);
    assert_int_equal(cells->n_cells, st.cells);
    for (int k = 5; k < 11; k++)
        assert_true(isfinite(row[k]));
    FILE *fp = tmpfile();
    assert_non_null(fp);
    assert_int_equal(gs_measure_set_write_histogram(set, fp), GS_OK);
    rewind(fp);
    char line[128];
    assert_non_null(fgets(line, sizeof line, fp));
    assert_string_equal(line, "rho,density\n");
    fclose(fp);
    gs_voronoi_free(v);
    gs_measure_set_free(set);
    gs_frame_free(&f);
}

/* The temperature columns, with velocities whose answer is known by hand: two c's of mass m
   at (1, 0.5) and (3, -0.5) m/s drift at (2, 0) and fluctuate by (+-1, +-0.5), so temp_c =
   m (1 + 0.25) / 2 per particle, temp_c_x = m / 2, temp_c_y = m / 8; a single p has no
   fluctuation at all, whatever its speed. The drift's energy (2 m per c) is in none of them. */
static void temperature_columns_are_fluctuations_per_particle(void **state)
{
    (void)state;
    gs_sample_def d = gs_sample_def_default();
    d.measures = GS_MEASURE_TEMPERATURE;
    d.temperature_interval = 0;
    gs_measure_set *set;
    assert_int_equal(gs_measure_set_create(&d, NULL, &set), GS_OK);
    const char *names[] = {"temp_c", "temp_p", "temp_c_x", "temp_c_y", "temp_p_x", "temp_p_y"};
    assert_int_equal(gs_measure_set_column_count(set), 6);
    for (size_t k = 0; k < 6; k++)
        assert_string_equal(gs_measure_set_column_name(set, k), names[k]);
    gs_frame f = {0};
    fx_begin(&f, 0.02, 0.01);
    fx_add(&f, 0.004, 0.005, GS_SPECIES_C);
    fx_add(&f, 0.010, 0.005, GS_SPECIES_C);
    fx_add(&f, 0.016, 0.005, GS_SPECIES_P);
    f.vx[0] = 1, f.vy[0] = 0.5, f.vx[1] = 3, f.vy[1] = -0.5, f.vx[2] = 4, f.vy[2] = 3;
    double row[6], m = FX_MC;
    assert_int_equal(gs_measure_set_evaluate(set, &f.snap, row), GS_OK);
    assert_true(fabs(row[0] - 0.625 * m) < 1e-15 * m);
    assert_true(row[1] == 0.0);
    assert_true(fabs(row[2] - 0.5 * m) < 1e-15 * m);
    assert_true(fabs(row[3] - 0.125 * m) < 1e-15 * m);
    assert_true(row[4] == 0.0 && row[5] == 0.0);
    gs_measure_set_free(set);
    gs_frame_free(&f);
}

/* The walls measure: named "walls" in a preset, its two columns last, due at every row
   whatever the other measures' intervals (it has no interval key), equal to gs_walls_compute;
   its set saves the same 56-byte state as one without it, the layout a checkpoint written
   before the measure holds. */
static void walls_columns_come_every_row_and_keep_the_saved_state(void **state)
{
    (void)state;
    gs_sample_def d = gs_sample_def_default();
    char why[256];
    const gs_param *p =
        gs_param_find(gs_sample_params, gs_sample_param_count, "sample", "measures");
    assert_int_equal(gs_param_parse(p, &d, "msw, walls", why, sizeof why), GS_OK);
    assert_int_equal(d.measures, GS_MEASURE_MSW | GS_MEASURE_WALLS);
    assert_null(gs_param_find(gs_sample_params, gs_sample_param_count, "sample", "walls_interval"));
    gs_measure_set *set;
    assert_int_equal(gs_measure_set_create(&d, NULL, &set), GS_OK);
    assert_int_equal(gs_measure_set_column_count(set), 3);
    assert_string_equal(gs_measure_set_column_name(set, 1), "c_x_walls");
    assert_string_equal(gs_measure_set_column_name(set, 2), "c_y_walls");
    gs_frame f = {0};
    fx_random_mix(&f, 0.03, 0.02, 60, 120, 7);
    gs_walls w;
    assert_int_equal(gs_walls_compute(&f.snap, &w), GS_OK);
    assert_true(w.n_x > 0 && w.n_y > 0);
    double row[3];
    const double times[3] = {0, 0.01, 0.0209};
    for (int k = 0; k < 3; k++) {
        f.snap.time = times[k];
        assert_int_equal(gs_measure_set_evaluate(set, &f.snap, row), GS_OK);
        /* msw only on its 0.0209 s grid, walls at every row */
        assert_true(!!isnan(row[0]) == (k == 1));
        assert_true(row[1] == w.x_walls && row[2] == w.y_walls);
    }
    char *buf = NULL;
    size_t size = 0;
    FILE *out = open_memstream(&buf, &size);
    assert_int_equal(gs_measure_set_save(set, out), GS_OK);
    fclose(out);
    assert_int_equal(size, 56);
    FILE *in = fmemopen(buf, size, "rb");
    assert_int_equal(gs_measure_set_load(set, in), GS_OK);
    assert_int_equal(fgetc(in), EOF);
    fclose(in);
    free(buf);
    gs_measure_set_free(set);
    gs_frame_free(&f);
}

/* domains and end_walls: named in a preset, their columns after walls' in the documented
   order; domains on msw's schedule (0.0209 s) whether or not msw is named, from the very field
   msw computes (the same numbers either way, and equal to gs_domains_compute on it), end_walls
   at every row and equal to gs_end_walls_compute. The saved state keeps its 56 bytes and a set
   restored from it is due at the same times as the one that saved it. */
static void domains_follow_msw_and_end_walls_every_row(void **state)
{
    (void)state;
    gs_sample_def d = gs_sample_def_default();
    char why[256];
    const gs_param *p =
        gs_param_find(gs_sample_params, gs_sample_param_count, "sample", "measures");
    assert_int_equal(gs_param_parse(p, &d, "end_walls, domains", why, sizeof why), GS_OK);
    assert_int_equal(d.measures, GS_MEASURE_DOMAINS | GS_MEASURE_END_WALLS);
    gs_measure_set *alone, *with_msw;
    assert_int_equal(gs_measure_set_create(&d, NULL, &alone), GS_OK);
    const char *names[6] = {"domains_c",    "domain_area_c", "largest_domain_fraction",
                            "end_gap_left", "end_gap_right", "bulk_area_fraction"};
    assert_int_equal(gs_measure_set_column_count(alone), 6);
    for (int k = 0; k < 6; k++)
        assert_string_equal(gs_measure_set_column_name(alone, (size_t)k), names[k]);
    assert_true(fabs(gs_measure_set_next_time(alone, 0.0) - 0.0209) < 1e-15);
    d.measures |= GS_MEASURE_MSW | GS_MEASURE_WALLS;
    assert_int_equal(gs_measure_set_create(&d, NULL, &with_msw), GS_OK);
    assert_int_equal(gs_measure_set_column_count(with_msw), 9);
    assert_string_equal(gs_measure_set_column_name(with_msw, 3), "domains_c");
    assert_string_equal(gs_measure_set_column_name(with_msw, 6), "end_gap_left");

    gs_frame f = {0};
    fx_random_mix(&f, 0.045, 0.03, 150, 300, 3);
    gs_msw_def def = gs_msw_def_default();
    gs_msw_workspace *msw;
    gs_domains_workspace *dws;
    gs_end_walls_workspace *ews;
    assert_int_equal(gs_msw_workspace_create(&msw), GS_OK);
    assert_int_equal(gs_domains_workspace_create(&dws), GS_OK);
    assert_int_equal(gs_end_walls_workspace_create(&ews), GS_OK);
    gs_msw_result mr;
    gs_domains dm;
    gs_end_walls ew;
    assert_int_equal(gs_msw_compute(msw, &def, &f.snap, &mr), GS_OK);
    assert_int_equal(gs_domains_compute(dws, gs_msw_field(msw), &dm), GS_OK);
    assert_int_equal(gs_end_walls_compute(ews, &def, &f.snap, &ew), GS_OK);
    assert_true(dm.count > 0);
    double a[6], b[9];
    const double times[3] = {0, 0.01, 0.0209};
    for (int k = 0; k < 3; k++) {
        f.snap.time = times[k];
        assert_int_equal(gs_measure_set_evaluate(alone, &f.snap, a), GS_OK);
        assert_int_equal(gs_measure_set_evaluate(with_msw, &f.snap, b), GS_OK);
        int on_grid = k != 1;
        assert_true((!isnan(a[0])) == on_grid && (!isnan(b[0])) == on_grid);
        if (on_grid) {
            assert_true(a[0] == (double)dm.count && a[1] == dm.area_mean &&
                        a[2] == dm.largest_fraction);
            assert_true(b[0] == mr.msw);
            assert_memory_equal(a, b + 3, 3 * sizeof *a);
            assert_non_null(gs_measure_set_msw_field(alone));
        }
        assert_true(a[3] == ew.gap_left && a[4] == ew.gap_right && a[5] == ew.bulk);
        assert_memory_equal(a + 3, b + 6, 3 * sizeof *a);
    }
    /* the state after t = 0.0209 restores into a fresh set: due next at 0.0418, not before */
    char *buf = NULL;
    size_t size = 0;
    FILE *out = open_memstream(&buf, &size);
    assert_int_equal(gs_measure_set_save(alone, out), GS_OK);
    fclose(out);
    assert_int_equal(size, 56);
    gs_measure_set *restored;
    d.measures = GS_MEASURE_DOMAINS | GS_MEASURE_END_WALLS;
    assert_int_equal(gs_measure_set_create(&d, NULL, &restored), GS_OK);
    FILE *in = fmemopen(buf, size, "rb");
    assert_int_equal(gs_measure_set_load(restored, in), GS_OK);
    fclose(in);
    /* a state saved for other measures is refused */
    in = fmemopen(buf, size, "rb");
    assert_int_equal(gs_measure_set_load(with_msw, in), GS_ERR_PARSE);
    fclose(in);
    free(buf);
    const double later[3] = {0.03, 0.0418, 0.05};
    for (int k = 0; k < 3; k++) {
        f.snap.time = later[k];
        assert_int_equal(gs_measure_set_evaluate(alone, &f.snap, a), GS_OK);
        double c[6];
        assert_int_equal(gs_measure_set_evaluate(restored, &f.snap, c), GS_OK);
        assert_true((!isnan(c[0])) == (k == 1) && (!isnan(a[0])) == (k == 1));
        assert_memory_equal(a + 3, c + 3, 3 * sizeof *a);
    }
    gs_measure_set_free(restored);
    gs_domains_workspace_free(dws);
    gs_end_walls_workspace_free(ews);
    gs_msw_workspace_free(msw);
    gs_measure_set_free(alone);
    gs_measure_set_free(with_msw);
    gs_frame_free(&f);
}

static void bad_definitions_and_snapshots_are_rejected(void **state)
{
    (void)state;
    gs_sample_def d = gs_sample_def_default();
    gs_measure_set *set;
    d.msw_interval = -1;
    assert_int_equal(gs_measure_set_create(&d, NULL, &set), GS_ERR_INVALID);
    d = gs_sample_def_default();
    gs_msw_def m = gs_msw_def_default();
    m.pixel = 0;
    assert_int_equal(gs_measure_set_create(&d, &m, &set), GS_ERR_INVALID);
    /* the measures of the MSW mask check its definition too */
    d.measures = GS_MEASURE_DOMAIN_SHAPE;
    assert_int_equal(gs_measure_set_create(&d, &m, &set), GS_ERR_INVALID);
    d.measures = GS_MEASURE_MASK_PERSISTENCE;
    assert_int_equal(gs_measure_set_create(&d, &m, &set), GS_ERR_INVALID);
    d.measures = 1u << GS_MEASURE_COUNT;
    assert_int_equal(gs_measure_set_create(&d, NULL, &set), GS_ERR_INVALID);
    d = gs_sample_def_default();
    d.measures |= GS_MEASURE_VORONOI;
    assert_int_equal(gs_measure_set_create(&d, NULL, &set), GS_OK);
    gs_frame f = {0};
    fx_random_mix(&f, 0.03, 0.02, 40, 40, 2);
    f.y[3] = NAN;
    double row[5];
    assert_int_equal(gs_measure_set_evaluate(set, &f.snap, row), GS_ERR_INVALID);
    /* No c's: no error, the measures that need c's give NaN or their empty-box value. */
    fx_begin(&f, 0.03, 0.02);
    fx_add(&f, 0.01, 0.01, GS_SPECIES_P);
    f.snap.time = 0.838 * 3;
    assert_int_equal(gs_measure_set_evaluate(set, &f.snap, row), GS_OK);
    assert_true(row[0] == 0.0 && row[1] == 1.0 && isnan(row[2]));
    gs_measure_set_free(set);
    gs_frame_free(&f);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(columns_follow_the_named_measures),
        cmocka_unit_test(preset_keys_parse_into_the_defs),
        cmocka_unit_test(intervals_schedule_and_mask_the_measures),
        cmocka_unit_test(values_equal_the_direct_computations),
        cmocka_unit_test(temperature_columns_are_fluctuations_per_particle),
        cmocka_unit_test(walls_columns_come_every_row_and_keep_the_saved_state),
        cmocka_unit_test(domains_follow_msw_and_end_walls_every_row),
        cmocka_unit_test(bad_definitions_and_snapshots_are_rejected),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
