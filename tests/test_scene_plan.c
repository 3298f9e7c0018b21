/* The scene plan of every preset, and the sweep expansion: what each figure computes is what
   its products need, and a [sweep] expands into the members the paper's figures are made of. */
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

#include "granseg/batch.h"
#include "granseg/paper.h"
#include "granseg/plan.h"

static gs_scene scene;

static void plan_of(const char *preset, gs_plan *plan)
{
    gs_status s = gs_scene_load(preset, NULL, 0, &scene);
    if (s)
        fail_msg("%s: %s", preset, gs_last_error());
    gs_plan_make(&scene, plan);
}

static void every_preset_loads_and_expands(void **state)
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
        gs_sweep sw;
        if (gs_sweep_load(p, NULL, 0, &sw))
            fail_msg("%s: %s", p, gs_last_error());
        gs_member *m = NULL;
        size_t n = 0;
        if (gs_sweep_expand(&sw, p, NULL, 0, &m, &n))
            fail_msg("%s: %s", p, gs_last_error());
        assert_true(n >= 1);
        free(m);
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

static void expand(const char *preset, char **sets, size_t n_sets, gs_sweep *sw, gs_member **m,
                   size_t *n)
{
    if (gs_sweep_load(preset, sets, n_sets, sw) || gs_sweep_expand(sw, preset, sets, n_sets, m, n))
        fail_msg("%s: %s", preset, gs_last_error());
}

static void range_sweep_with_two_runs_gives_sixteen_members(void **state)
{
    (void)state;
    gs_sweep sw;
    gs_member *m;
    size_t n;
    expand("presets/fig05_msw_vs_c.ini", NULL, 0, &sw, &m, &n);
    assert_int_equal(n, 16);
    assert_int_equal(sw.runs, 2);
    assert_int_equal(sw.aggregate, GS_AGGREGATE_LATE);
    assert_string_equal(m[0].sets[0], "system.n_p=4000");
    assert_string_equal(m[0].sets[1], "run.seed=1");
    assert_string_equal(m[1].sets[0], "system.n_p=4000");
    assert_string_equal(m[1].sets[1], "run.seed=2");
    assert_string_equal(m[15].sets[0], "system.n_p=9600"); /* the stop is included */
    assert_int_equal(m[15].group, 7);
    assert_string_equal(m[15].dir, "m015");
    free(m);
}

static void command_line_overrides_a_sweep_key(void **state)
{
    (void)state;
    char *sets[] = {"sweep.system.n_p=300:500:200", "system.lx=0.045", "system.ly=0.0225",
                    "system.n_c=100", "system.n_p=300"};
    gs_sweep sw;
    gs_member *m;
    size_t n;
    expand("presets/fig05_msw_vs_c.ini", sets, 5, &sw, &m, &n);
    assert_int_equal(n, 4);
    assert_string_equal(m[0].sets[0], "system.n_p=300");
    assert_string_equal(m[2].sets[0], "system.n_p=500");
    free(m);
}

static void product_of_keys_varies_the_first_slowest_and_scales_sigma(void **state)
{
    (void)state;
    gs_sweep sw;
    gs_member *m;
    size_t n;
    expand("presets/fig09_low_noise.ini", NULL, 0, &sw, &m, &n);
    assert_int_equal(n, 8 * 2 * 2);
    assert_string_equal(m[0].sets[0], "system.n_p=1000");
    /* scale.sigma = 0.1 multiplies the resolved sigmas: 8.1819e-8 * 0.1 */
    assert_string_equal(m[0].sets[1], "c.sigma_x=8.1819e-09");
    assert_string_equal(m[0].sets[4], "p.sigma_y=1e-08");
    assert_string_equal(m[2].sets[0], "system.n_p=1000");
    assert_string_equal(m[2].sets[1], "c.sigma_x=8.1819e-08");
    assert_string_equal(m[4].sets[0], "system.n_p=1200");
    free(m);
}

/* scale.restitution multiplies the five coefficients and stops each at 1 (0.9 x 1.5 would be
   1.35); scale.drive takes the tray and the end walls together, 0 the undriven system */
static void restitution_scale_caps_at_one_and_drive_scale_stops_both_walls(void **state)
{
    (void)state;
    char *sets[] = {"sweep.scale.restitution=1.5", "sweep.scale.drive=0"};
    gs_sweep sw;
    gs_member *m;
    size_t n;
    expand("presets/standard.ini", sets, 2, &sw, &m, &n);
    assert_int_equal(n, 1);
    assert_int_equal(m[0].n_sets, 7);
    assert_string_equal(m[0].sets[0], "restitution.cc=1");
    assert_string_equal(m[0].sets[1], "restitution.cp=0.3");
    assert_string_equal(m[0].sets[2], "restitution.pp=0.15");
    assert_string_equal(m[0].sets[3], "restitution.cw=1");
    assert_string_equal(m[0].sets[4], "restitution.pw=0.3");
    assert_string_equal(m[0].sets[5], "tray.amplitude=0");
    assert_string_equal(m[0].sets[6], "tray.end_wall_amplitude=0");
    free(m);
    char *half[] = {"sweep.scale.drive=0.5"};
    expand("presets/standard.ini", half, 1, &sw, &m, &n);
    assert_string_equal(m[0].sets[0], "tray.amplitude=0.00087");
    assert_string_equal(m[0].sets[1], "tray.end_wall_amplitude=8.7e-05");
    free(m);
    char *negative[] = {"sweep.scale.drive=-1"};
    assert_int_equal(gs_sweep_load("presets/standard.ini", negative, 1, &sw), GS_OK);
    assert_int_not_equal(gs_sweep_expand(&sw, "presets/standard.ini", negative, 1, &m, &n), GS_OK);
    assert_non_null(strstr(gs_last_error(), "negative"));
}

static void linked_keys_and_lists(void **state)
{
    (void)state;
    char *sets[] = {"sweep.c.sigma_x+c.sigma_y=1e-8, 2e-8", "sweep.system.n_p=4800"};
    gs_sweep sw;
    gs_member *m;
    size_t n;
    expand("presets/standard.ini", sets, 2, &sw, &m, &n);
    assert_int_equal(n, 2);
    assert_int_equal(m[0].n_sets, 3);
    assert_string_equal(m[0].sets[0], "c.sigma_x=1e-8");
    assert_string_equal(m[0].sets[1], "c.sigma_y=1e-8");
    assert_string_equal(m[1].sets[1], "c.sigma_y=2e-8");
    assert_string_equal(m[1].sets[2], "system.n_p=4800");
    free(m);
}

static void bad_sweeps_name_the_key(void **state)
{
    (void)state;
    gs_sweep sw;
    char *a[] = {"sweep.system.n_p=500:300:100"};
    assert_int_not_equal(gs_sweep_load("presets/standard.ini", a, 1, &sw), GS_OK);
    assert_non_null(strstr(gs_last_error(), "system.n_p"));
    char *b[] = {"sweep.bogus=3"};
    assert_int_not_equal(gs_sweep_load("presets/standard.ini", b, 1, &sw), GS_OK);
    assert_non_null(strstr(gs_last_error(), "bogus"));
    char *c[] = {"sweep.runs=0"};
    assert_int_not_equal(gs_sweep_load("presets/standard.ini", c, 1, &sw), GS_OK);
    /* a value that loads as a sweep but not as a scene is caught before anything runs */
    char *d[] = {"sweep.c.mass=-1"};
    gs_member *m = NULL;
    size_t n = 0;
    assert_int_equal(gs_sweep_load("presets/standard.ini", d, 1, &sw), GS_OK);
    assert_int_not_equal(gs_sweep_expand(&sw, "presets/standard.ini", d, 1, &m, &n), GS_OK);
    assert_non_null(strstr(gs_last_error(), "mass"));
    assert_null(m);
}

static void slurm_scripts_hold_the_array_and_the_collect_step(void **state)
{
    (void)state;
    char dir[] = "/tmp/granseg-test-slurm-XXXXXX";
    assert_non_null(mkdtemp(dir));
    char *sets[] = {"sweep.system.n_p=4000:4800:800"};
    gs_sweep sw;
    gs_member *m;
    size_t n;
    expand("presets/fig05_msw_vs_c.ini", sets, 1, &sw, &m, &n);
    char store[600];
    snprintf(store, sizeof store, "%s/runs", dir);
    gs_batch_options opt = {.preset = "presets/fig05_msw_vs_c.ini",
                            .sets = sets,
                            .n_sets = 1,
                            .out_dir = dir,
                            .store = store,
                            .exe = "/usr/bin/granseg",
                            .quiet = 1};
    /* one task per distinct simulation: here every member is one (two seeds of two N_p) */
    const char *presets[] = {"presets/fig05_msw_vs_c.ini"};
    static gs_paper paper;
    if (gs_paper_load(presets, 1, sets, 1, &paper))
        fail_msg("%s", gs_last_error());
    assert_int_equal(n, 4);
    assert_int_equal(paper.n_sims, 4);
    assert_int_equal(gs_batch_write_slurm(&opt, paper.n_sims, 0), GS_OK);
    gs_paper_free(&paper);
    char path[512], text[4096];
    snprintf(path, sizeof path, "%s/batch.sbatch", dir);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    size_t len = fread(text, 1, sizeof text - 1, f);
    text[len] = 0;
    fclose(f);
    assert_non_null(strstr(text, "#SBATCH --array=0-3"));
    assert_non_null(strstr(text, "--sim \"$SLURM_ARRAY_TASK_ID\""));
    assert_non_null(strstr(text, "/runs' --out '")); /* the store, absolute */
    assert_non_null(strstr(text, "'sweep.system.n_p=4000:4800:800'"));
    assert_non_null(strstr(text, "/presets/fig05_msw_vs_c.ini'")); /* made absolute */
    snprintf(path, sizeof path, "%s/aggregate.sbatch", dir);
    f = fopen(path, "r");
    assert_non_null(f);
    len = fread(text, 1, sizeof text - 1, f);
    text[len] = 0;
    fclose(f);
    assert_non_null(strstr(text, "--collect"));
    snprintf(path, sizeof path, "rm -rf '%s'", dir);
    assert_int_equal(system(path), 0);
    free(m);
}

/* The plan's collision estimate against collisions counted by full-size standard runs
   (figure 5's seed-2 members, 200 s): 1.15e8 at N_p = 4000 (C = 0.401) and 1.44e9 at
   N_p = 9600 (C = 0.717). A dense member makes 12.5 times the collisions with twice the
   particles, and costs 3.3 times the CPU: an estimate linear in the particle count would
   put the dense members 1.5 times too low. */
static void collision_estimate_follows_the_density(void **state)
{
    (void)state;
    const double n_p[2] = {4000, 9600}, counted[2] = {1.15e8, 1.44e9};
    gs_plan p[2];
    for (int k = 0; k < 2; k++) {
        char set[64];
        snprintf(set, sizeof set, "system.n_p=%.0f", n_p[k]);
        char *sets[] = {set};
        if (gs_scene_load("presets/fig05_msw_vs_c.ini", sets, 1, &scene))
            fail_msg("%s", gs_last_error());
        gs_plan_make(&scene, &p[k]);
        double ratio = p[k].n_collisions / counted[k];
        if (ratio < 0.85 || ratio > 1.15)
            fail_msg("N_p = %.0f: %.3g collisions estimated, %.3g counted", n_p[k],
                     p[k].n_collisions, counted[k]);
    }
    /* measured: 1556 CPU s against 471 */
    double cost_ratio = gs_plan_cost(&p[1]) / gs_plan_cost(&p[0]);
    assert_true(cost_ratio > 2.8 && cost_ratio < 3.8);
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

/* The batch's ETA: each unfinished member's plan cost times the finished members' measured
   ratio, less what a running one has had, shared among the workers. */
static void batch_eta_scales_each_members_estimate(void **state)
{
    (void)state;
    double m[4];
    for (int i = 0; i < 4; i++)
        m[i] = 100.0 * (i + 1);
    gs_member_state st[4] = {GS_MEMBER_FINISHED, GS_MEMBER_RUNNING, GS_MEMBER_PENDING,
                             GS_MEMBER_PENDING};
    double elapsed[4] = {0, 50, 0, 0};
    /* left: 1.5 x 200 - 50, 1.5 x 300, 1.5 x 400 = 1300 s for two workers */
    assert_true(fabs(gs_batch_eta(m, st, elapsed, 4, 2, 1.5) - 650) < 1e-9);
    assert_true(fabs(gs_batch_eta(m, st, elapsed, 4, 4, 1.5) - 325) < 1e-9);
    /* the last member alone on many workers: its own rest, not a share of it */
    gs_member_state last[4] = {GS_MEMBER_FINISHED, GS_MEMBER_FINISHED, GS_MEMBER_FINISHED,
                               GS_MEMBER_RUNNING};
    double e2[4] = {0, 0, 0, 100};
    assert_true(fabs(gs_batch_eta(m, last, e2, 4, 8, 1.0) - 300) < 1e-9);
    /* a member past its estimate has nothing left, not a negative rest */
    e2[3] = 900;
    assert_true(gs_batch_eta(m, last, e2, 4, 2, 1.0) == 0);
    /* the members carry their estimates, and a denser member's is larger */
    gs_sweep sw;
    gs_member *mm = NULL;
    size_t n = 0;
    if (gs_sweep_load("presets/fig05_msw_vs_c.ini", NULL, 0, &sw) ||
        gs_sweep_expand(&sw, "presets/fig05_msw_vs_c.ini", NULL, 0, &mm, &n))
        fail_msg("%s", gs_last_error());
    assert_int_equal(n, 16);
    for (size_t i = 2; i < n; i += 2) {
        assert_true(mm[i].compacity > mm[i - 2].compacity);
        assert_true(mm[i].cost > mm[i - 2].cost);
    }
    assert_true(fabs(mm[0].compacity - 0.4007) < 1e-4);
    free(mm);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_preset_loads_and_expands),
        cmocka_unit_test(fig03_computes_msw_every_0_0209_s_and_no_voronoi),
        cmocka_unit_test(fig04_computes_only_the_area_every_0_838_s),
        cmocka_unit_test(fig13_has_no_drive_terms_but_noise),
        cmocka_unit_test(fig10_drives_only_the_ps),
        cmocka_unit_test(fig01_renders_without_overlays_and_demo_with_domains),
        cmocka_unit_test(fig07_measures_45_steady_state_frames),
        cmocka_unit_test(no_series_product_means_no_measures),
        cmocka_unit_test(range_sweep_with_two_runs_gives_sixteen_members),
        cmocka_unit_test(command_line_overrides_a_sweep_key),
        cmocka_unit_test(product_of_keys_varies_the_first_slowest_and_scales_sigma),
        cmocka_unit_test(restitution_scale_caps_at_one_and_drive_scale_stops_both_walls),
        cmocka_unit_test(linked_keys_and_lists),
        cmocka_unit_test(collision_estimate_follows_the_density),
        cmocka_unit_test(batch_eta_scales_each_members_estimate),
        cmocka_unit_test(bad_sweeps_name_the_key),
        cmocka_unit_test(slurm_scripts_hold_the_array_and_the_collect_step),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
