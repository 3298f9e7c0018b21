/* The scene plan of every preset: what each figure computes is what its products need, and
   the plan's cost follows the collisions a run makes. */
#include <glob.h>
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

#include "granseg/plan.h"
#include "granseg/scene.h"

static gs_scene scene;

static void plan_of(const char *preset, gs_plan *plan)
{
    gs_status s = gs_scene_load(preset, NULL, 0, &scene);
    if (s)
        fail_msg("%s: %s", preset, gs_last_error());
    gs_plan_make(&scene, plan);
}

static void every_preset_loads_and_has_a_cost(void **state)
{
    (void)state;
    glob_t g;
    assert_int_equal(glob("presets/*.ini", 0, NULL, &g), 0);
    assert_true(g.gl_pathc >= 17); /* standard, demo and the 15 figures */
    size_t figures = 0;
    for (size_t i = 0; i < g.gl_pathc; i++) {
        const char *p = g.gl_pathv[i];
        gs_plan plan;
        plan_of(p, &plan);
        assert_true(gs_plan_cost(&plan) > 0);
        figures += strncmp(p, "presets/fig", 11) == 0;
    }
    assert_int_equal(figures, 15);
    globfree(&g);
}

static void fig03_computes_msw_every_0_0209_s_and_no_voronoi(void **state)
{
    (void)state;
    gs_plan p;
    plan_of("presets/fig03_msw_time.ini", &p);
    assert_int_equal(p.measures, GS_MEASURE_MSW);
    assert_true(fabs(p.interval[0] - 0.0209) < 1e-12);
    assert_false(p.qhull);
    assert_false(p.gl);
    assert_false(p.trajectory);
    assert_true(p.series);
    /* 200 s / 0.0209 s: 9569 intervals and t = 0 */
    assert_int_equal(p.n_eval[0], 9570);
}

static void fig04_computes_only_the_area_every_0_838_s(void **state)
{
    (void)state;
    gs_plan p;
    plan_of("presets/fig04_area_time.ini", &p);
    assert_int_equal(p.measures, GS_MEASURE_AVAILABLE_AREA);
    assert_true(fabs(p.interval[1] - 0.838) < 1e-12);
    assert_true(p.qhull);
    assert_false(p.gl);
}

static void fig13_has_no_drive_terms_but_noise(void **state)
{
    (void)state;
    gs_plan p;
    plan_of("presets/fig13_no_drive_cold_c.ini", &p);
    assert_false(p.drive[0]);
    assert_false(p.drive[1]);
    assert_true(p.noise[0]);
    assert_true(p.noise[1]);
    assert_true(p.gl);
    assert_int_equal(p.overlays, 0);
    assert_false(p.qhull);
}

static void fig10_drives_only_the_ps(void **state)
{
    (void)state;
    gs_plan p;
    plan_of("presets/fig10_driving_only.ini", &p);
    assert_false(p.drive[0]);
    assert_true(p.drive[1]);
    assert_int_equal(p.measures, GS_MEASURE_AVAILABLE_AREA);
}

static void fig01_renders_without_overlays_and_demo_with_domains(void **state)
{
    (void)state;
    gs_plan p;
    plan_of("presets/fig01_coarsening.ini", &p);
    assert_true(p.gl);
    assert_int_equal(p.overlays, 0);
    assert_false(p.qhull);
    assert_true(p.plot);
    plan_of("presets/demo.ini", &p);
    assert_true(p.gl);
    assert_int_equal(p.overlays, GS_NEED_DOMAINS);
    assert_false(p.qhull);
}

static void fig07_measures_45_steady_state_frames(void **state)
{
    (void)state;
    gs_plan p;
    plan_of("presets/fig07_voronoi_hist.ini", &p);
    assert_int_equal(p.measures, GS_MEASURE_VORONOI);
    assert_int_equal(p.n_eval[2], 45);
    assert_true(p.qhull);
}

static void no_series_product_means_no_measures(void **state)
{
    (void)state;
    char *sets[] = {"output.products=movie", "render.layers=disks"};
    assert_int_equal(gs_scene_load("presets/fig03_msw_time.ini", sets, 2, &scene), GS_OK);
    gs_plan p;
    gs_plan_make(&scene, &p);
    assert_int_equal(p.measures, 0);
    assert_false(p.series);
    assert_false(p.qhull);
    assert_true(p.gl);
}

/* The plan's collision estimate against collisions counted by full-size standard runs
   (figure 5's seed-2 members, 200 s): 1.15e8 at N_p = 4000 (C = 0.401) and 1.44e9 at
   N_p = 9600 (C = 0.717). A dense member makes 12.5 times the collisions with twice the
   particles: an estimate linear in the particle count would put the dense members' collisions
   6 times too low. */
static void collision_estimate_follows_the_density(void **state)
{
    (void)state;
    const double n_p[2] = {4000, 9600}, counted[2] = {1.15e8, 1.44e9};
    gs_plan p[2];
    for (int k = 0; k < 2; k++) {
        char set[64];
        snprintf(set, sizeof set, "system.n_p=%.0f", n_p[k]);
        /* the runs' method, whatever the preset's default */
        char *sets[] = {set, "method.integrator=exact", "method.update_fraction=0.01"};
        if (gs_scene_load("presets/fig05_msw_vs_c.ini", sets, 3, &scene))
            fail_msg("%s", gs_last_error());
        gs_plan_make(&scene, &p[k]);
        double ratio = p[k].n_collisions / counted[k];
        if (ratio < 0.85 || ratio > 1.15)
            fail_msg("N_p = %.0f: %.3g collisions estimated, %.3g counted", n_p[k],
                     p[k].n_collisions, counted[k]);
    }
    /* no motion at all (no noise, no drive, no initial velocity): no collisions */
    char *still[] = {"c.sigma_x=0", "c.sigma_y=0",      "p.sigma_x=0",
                     "p.sigma_y=0", "tray.amplitude=0", "tray.end_wall_amplitude=0"};
    if (gs_scene_load("presets/standard.ini", still, 6, &scene))
        fail_msg("%s", gs_last_error());
    gs_plan q;
    gs_plan_make(&scene, &q);
    assert_true(q.n_collisions == 0);
    assert_true(gs_plan_cost(&q) > 0);
}

/* A member's estimate at one setting, with the member's own values as overrides. */
static double cost_at(const char *preset, const char *const *member, size_t n_member,
                      double duration, const char *integrator, double fraction)
{
    char *sets[16];
    char d[64], i[64], f[64];
    snprintf(d, sizeof d, "run.duration=%g", duration);
    snprintf(i, sizeof i, "method.integrator=%s", integrator);
    snprintf(f, sizeof f, "method.update_fraction=%g", fraction);
    size_t n = 0;
    for (size_t k = 0; k < n_member; k++)
        sets[n++] = (char *)member[k];
    sets[n++] = d;
    sets[n++] = i;
    sets[n++] = f;
    if (gs_scene_load(preset, sets, n, &scene))
        fail_msg("%s: %s", preset, gs_last_error());
    gs_plan p;
    gs_plan_make(&scene, &p);
    return gs_plan_cost(&p);
}

/* The integrator's share of the cost, against CPU times measured one run at a time
   (src/scene/README.md, "The integrator's cost"): five members that span the figure set, each
   at `exact` 0.01 and at `strang` 0.05 for the same simulated time. `strang` draws nothing at
   collisions and sweeps 5 times less often, and runs for 0.28 (figure 15, where the sweeps are
   nearly all the work) to 0.52 (figure 5 at C = 0.67, collisions nearly all) of `exact`'s
   CPU time. An estimate blind to the integrator, charging every collision and every particle
   second the same, puts figure 5's C = 0.40 member at 0.62 and the five together at 0.55
   against 0.39. Each ratio must be within 25 % of the measured one. */
static void cost_follows_the_integrator_as_measured(void **state)
{
    (void)state;
    static const char *const f05_dilute[] = {"system.n_p=4000"};
    static const char *const f05_dense[] = {"system.n_p=8800"};
    static const char *const f09_dense[] = {"system.n_p=2400", "c.sigma_x=8.1819e-09",
                                            "c.sigma_y=8.1819e-09", "p.sigma_x=1e-08",
                                            "p.sigma_y=1e-08"};
    static const char *const f11_weakest[] = {"c.sigma_x=2.5e-08", "c.sigma_y=2.5e-08",
                                              "p.sigma_x=2.5e-08", "p.sigma_y=2.5e-08"};
    static const char *const f15_series[] = {"output.products=series"};
    static const struct {
        const char *preset;
        const char *const *member;
        size_t n_member;
        double duration, cpu_exact, cpu_strang; /* measured user + system CPU s */
    } runs[] = {
        {"presets/fig05_msw_vs_c.ini", f05_dilute, 1, 25, 61.4, 22.0},
        {"presets/fig05_msw_vs_c.ini", f05_dense, 1, 10, 78.1, 40.8},
        {"presets/fig09_low_noise.ini", f09_dense, 5, 40, 69.7, 31.4},
        {"presets/fig11_noise_scan.ini", f11_weakest, 4, 50, 59.1, 19.2},
        {"presets/fig15_temperature.ini", f15_series, 1, 1.2, 84.8, 23.7},
    };
    double plan_exact = 0, plan_strang = 0, cpu_exact = 0, cpu_strang = 0;
    for (size_t k = 0; k < sizeof runs / sizeof runs[0]; k++) {
        double e = cost_at(runs[k].preset, runs[k].member, runs[k].n_member, runs[k].duration,
                           "exact", 0.01);
        double s = cost_at(runs[k].preset, runs[k].member, runs[k].n_member, runs[k].duration,
                           "strang", 0.05);
        double planned = s / e, measured = runs[k].cpu_strang / runs[k].cpu_exact;
        if (fabs(planned / measured - 1) > 0.25)
            fail_msg("%s %s: strang/exact planned %.3f, measured %.3f", runs[k].preset,
                     runs[k].member[0], planned, measured);
        plan_exact += e;
        plan_strang += s;
        cpu_exact += runs[k].cpu_exact;
        cpu_strang += runs[k].cpu_strang;
    }
    double planned = plan_strang / plan_exact, measured = cpu_strang / cpu_exact;
    if (fabs(planned / measured - 1) > 0.1)
        fail_msg("the five: strang/exact planned %.3f, measured %.3f", planned, measured);
    /* figure 5's dense member costs 3.2 times the dilute one per simulated second at exact
       (7.81 against 2.46 CPU s per s) */
    double dense = cost_at(runs[1].preset, runs[1].member, 1, 1, "exact", 0.01);
    double dilute = cost_at(runs[0].preset, runs[0].member, 1, 1, "exact", 0.01);
    assert_true(dense / dilute > 2.7 && dense / dilute < 3.7);
    /* `sweep` steps as `strang` does and costs the same; `paper` steps as `exact` does */
    assert_true(cost_at(runs[1].preset, runs[1].member, 1, 1, "sweep", 0.05) ==
                cost_at(runs[1].preset, runs[1].member, 1, 1, "strang", 0.05));
    assert_true(cost_at(runs[1].preset, runs[1].member, 1, 1, "paper", 0.01) ==
                cost_at(runs[1].preset, runs[1].member, 1, 1, "exact", 0.01));
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_preset_loads_and_has_a_cost),
        cmocka_unit_test(fig03_computes_msw_every_0_0209_s_and_no_voronoi),
        cmocka_unit_test(fig04_computes_only_the_area_every_0_838_s),
        cmocka_unit_test(fig13_has_no_drive_terms_but_noise),
        cmocka_unit_test(fig10_drives_only_the_ps),
        cmocka_unit_test(fig01_renders_without_overlays_and_demo_with_domains),
        cmocka_unit_test(fig07_measures_45_steady_state_frames),
        cmocka_unit_test(no_series_product_means_no_measures),
        cmocka_unit_test(collision_estimate_follows_the_density),
        cmocka_unit_test(cost_follows_the_integrator_as_measured),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
