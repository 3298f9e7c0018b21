/* Sweeps: a [sweep] expands into the members the paper's figures are made of, bad sweeps name
   their key, the pool's ETA scales each member's estimate, and the Slurm scripts hold the
   array and its follow-up step. */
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

#include "granseg/pool.h"
#include "granseg/slurm.h"
#include "granseg/study.h"
#include "granseg/sweep.h"

static void every_preset_expands_into_members(void **state)
{
    (void)state;
    glob_t g;
    assert_int_equal(glob("presets/*.ini", 0, NULL, &g), 0);
    assert_true(g.gl_pathc >= 17);
    for (size_t i = 0; i < g.gl_pathc; i++) {
        const char *p = g.gl_pathv[i];
        gs_sweep sw;
        if (gs_sweep_load(p, NULL, 0, &sw))
            fail_msg("%s: %s", p, gs_last_error());
        gs_member *m = NULL;
        size_t n = 0;
        if (gs_sweep_expand(&sw, p, NULL, 0, &m, &n))
            fail_msg("%s: %s", p, gs_last_error());
        assert_true(n >= 1);
        free(m);
    }
    globfree(&g);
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
   1.35); scale.drive takes the tray and the end walls together, 0 the undriven system. The
   sweeps of standard.ini (no measures) aggregate nothing: their default msw is no column. */
static void restitution_scale_caps_at_one_and_drive_scale_stops_both_walls(void **state)
{
    (void)state;
    char *sets[] = {"sweep.scale.restitution=1.5", "sweep.scale.drive=0", "sweep.aggregate=none"};
    gs_sweep sw;
    gs_member *m;
    size_t n;
    expand("presets/standard.ini", sets, 3, &sw, &m, &n);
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
    char *half[] = {"sweep.scale.drive=0.5", "sweep.aggregate=none"};
    expand("presets/standard.ini", half, 2, &sw, &m, &n);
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
    char *sets[] = {"sweep.c.sigma_x+c.sigma_y=1e-8, 2e-8", "sweep.system.n_p=4800",
                    "sweep.aggregate=none"};
    gs_sweep sw;
    gs_member *m;
    size_t n;
    expand("presets/standard.ini", sets, 3, &sw, &m, &n);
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

/* What the aggregate reads from its members is checked when the sweep expands, before anything
   runs, and the message names the [sweep] line (or --set) and key: `measure` (each column of a
   ratio) among the members' series.csv columns, `x` compacity or a swept key, and a swept key
   that no section has, by its own line rather than as a member's override. */
static void a_sweeps_measure_x_and_keys_are_checked_before_anything_runs(void **state)
{
    (void)state;
    gs_sweep sw;
    gs_member *m = NULL;
    size_t n = 0;
    const char *fig05 = "presets/fig05_msw_vs_c.ini";
    char *bogus[] = {"sweep.measure=bogus"};
    assert_int_equal(gs_sweep_load(fig05, bogus, 1, &sw), GS_OK);
    assert_int_equal(gs_sweep_expand(&sw, fig05, bogus, 1, &m, &n), GS_ERR_INVALID);
    assert_null(m);
    assert_non_null(strstr(gs_last_error(), "--set: [sweep] measure = bogus: 'bogus' is not a "
                                            "series.csv column of member m000"));
    assert_non_null(strstr(gs_last_error(), "t,collisions,ke_c,ke_p,ke_mean_c,ke_mean_p,"
                                            "pressure,msw"));
    char *ratio[] = {"sweep.measure=msw/ke_c"};
    expand(fig05, ratio, 1, &sw, &m, &n);
    free(m);
    char *half[] = {"sweep.measure=msw/nope"};
    assert_int_equal(gs_sweep_load(fig05, half, 1, &sw), GS_OK);
    assert_int_equal(gs_sweep_expand(&sw, fig05, half, 1, &m, &n), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "'nope' is not a series.csv column"));
    /* a histogram aggregate reads voronoi_hist.csv: its measure is not read */
    char *hist[] = {"sweep.measure=bogus", "sweep.system.n_p=4000"};
    expand("presets/fig07_voronoi_hist.ini", hist, 2, &sw, &m, &n);
    free(m);

    char *x[] = {"sweep.x=bogus"};
    assert_int_equal(gs_sweep_load(fig05, x, 1, &sw), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "--set: [sweep] x = bogus is neither compacity nor a "
                                            "swept key (swept: system.n_p)"));
    char *x_ok[] = {"sweep.x=system.n_p"};
    assert_int_equal(gs_sweep_load(fig05, x_ok, 1, &sw), GS_OK);

    char path[] = "/tmp/granseg-test-sweep-XXXXXX.ini";
    int fd = mkstemps(path, 4);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "w");
    assert_non_null(f);
    fprintf(f,
            "base = %s/presets/fig05_msw_vs_c.ini\n[sweep]\nsystem.nokey = 1, 2\n"
            "measure = nope\n",
            getcwd((char[4096]){0}, 4096));
    fclose(f);
    assert_int_equal(gs_sweep_load(path, NULL, 0, &sw), GS_OK);
    assert_int_equal(gs_sweep_expand(&sw, path, NULL, 0, &m, &n), GS_ERR_INVALID);
    char want[4200];
    snprintf(want, sizeof want, "%s:3: [sweep] system.nokey = 1: unknown key 'nokey' in [system]",
             path);
    if (!strstr(gs_last_error(), want))
        fail_msg("'%s' does not hold '%s'", gs_last_error(), want);
    assert_null(strstr(gs_last_error(), "--set"));
    /* the measure named on the file's line 4, once the key is one */
    f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f,
            "base = %s/presets/fig05_msw_vs_c.ini\n[sweep]\nsystem.n_p = 4000\n"
            "measure = nope\n",
            getcwd((char[4096]){0}, 4096));
    fclose(f);
    assert_int_equal(gs_sweep_load(path, NULL, 0, &sw), GS_OK);
    assert_int_equal(gs_sweep_expand(&sw, path, NULL, 0, &m, &n), GS_ERR_INVALID);
    snprintf(want, sizeof want, "%s:4: [sweep] measure = nope: 'nope' is not", path);
    if (!strstr(gs_last_error(), want))
        fail_msg("'%s' does not hold '%s'", gs_last_error(), want);
    unlink(path);
}

static void read_all(const char *path, char *text, size_t size)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    size_t len = fread(text, 1, size - 1, f);
    text[len] = 0;
    fclose(f);
}

/* One writer for both commands: the array runs the study's command line with `--sim` of its
   task, the follow-up the same line with its own option, each word quoted where sh needs it. */
static void slurm_scripts_hold_the_array_and_the_collect_step(void **state)
{
    (void)state;
    char dir[] = "/tmp/granseg-test-slurm-XXXXXX";
    assert_non_null(mkdtemp(dir));
    /* one task per distinct simulation: here every member is one (two seeds of two N_p) */
    char *sets[] = {"sweep.system.n_p=4000:4800:800"};
    const char *presets[] = {"presets/fig05_msw_vs_c.ini"};
    static gs_study study;
    if (gs_study_load(presets, 1, sets, 1, &study))
        fail_msg("%s", gs_last_error());
    assert_int_equal(study.n_sims, 4);
    char *argv[] = {"/usr/bin/granseg", "batch", "/p/fig05.ini", "--set", "a.b=it's"};
    gs_slurm_job job = {.command = "batch",
                        .dir = dir,
                        .array_script = "batch.sbatch",
                        .after_script = "aggregate.sbatch",
                        .after_name = "collect",
                        .after_option = "--collect",
                        .argv = argv,
                        .argc = 5,
                        .n_tasks = study.n_sims,
                        .quiet = 1};
    assert_int_equal(gs_slurm_write(&job), GS_OK);
    gs_study_free(&study);
    char path[512], text[4096];
    snprintf(path, sizeof path, "%s/batch.sbatch", dir);
    read_all(path, text, sizeof text);
    assert_non_null(strstr(text, "#SBATCH --array=0-3\n"));
    assert_non_null(strstr(text, "#SBATCH --job-name=granseg-batch\n"));
    assert_non_null(strstr(text, "\n'/usr/bin/granseg' batch '/p/fig05.ini' --set "
                                 "'a.b=it'\\''s' --sim \"$SLURM_ARRAY_TASK_ID\" --quiet\n"));
    snprintf(path, sizeof path, "%s/aggregate.sbatch", dir);
    read_all(path, text, sizeof text);
    assert_null(strstr(text, "--array"));
    assert_non_null(strstr(text, "#SBATCH --job-name=granseg-collect\n"));
    assert_non_null(strstr(text, "'a.b=it'\\''s' --collect --quiet\n"));
    /* no array of no tasks */
    job.n_tasks = 0;
    assert_int_equal(gs_slurm_write(&job), GS_ERR_INVALID);
    snprintf(path, sizeof path, "rm -rf '%s'", dir);
    assert_int_equal(system(path), 0);
}

/* The batch's ETA: each unfinished member's plan cost times the finished members' measured
   ratio, less what a running one has had, shared among the workers. */
static void pool_eta_scales_each_simulations_estimate(void **state)
{
    (void)state;
    double m[4];
    for (int i = 0; i < 4; i++)
        m[i] = 100.0 * (i + 1);
    gs_task_state st[4] = {GS_TASK_FINISHED, GS_TASK_RUNNING, GS_TASK_PENDING, GS_TASK_PENDING};
    double elapsed[4] = {0, 50, 0, 0};
    /* left: 1.5 x 200 - 50, 1.5 x 300, 1.5 x 400 = 1300 s for two workers */
    assert_true(fabs(gs_pool_eta(m, st, elapsed, 4, 2, 1.5) - 650) < 1e-9);
    assert_true(fabs(gs_pool_eta(m, st, elapsed, 4, 4, 1.5) - 325) < 1e-9);
    /* the last member alone on many workers: its own rest, not a share of it */
    gs_task_state last[4] = {GS_TASK_FINISHED, GS_TASK_FINISHED, GS_TASK_FINISHED, GS_TASK_RUNNING};
    double e2[4] = {0, 0, 0, 100};
    assert_true(fabs(gs_pool_eta(m, last, e2, 4, 8, 1.0) - 300) < 1e-9);
    /* a member past its estimate has nothing left, not a negative rest */
    e2[3] = 900;
    assert_true(gs_pool_eta(m, last, e2, 4, 2, 1.0) == 0);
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
        cmocka_unit_test(every_preset_expands_into_members),
        cmocka_unit_test(range_sweep_with_two_runs_gives_sixteen_members),
        cmocka_unit_test(command_line_overrides_a_sweep_key),
        cmocka_unit_test(product_of_keys_varies_the_first_slowest_and_scales_sigma),
        cmocka_unit_test(restitution_scale_caps_at_one_and_drive_scale_stops_both_walls),
        cmocka_unit_test(linked_keys_and_lists),
        cmocka_unit_test(bad_sweeps_name_the_key),
        cmocka_unit_test(a_sweeps_measure_x_and_keys_are_checked_before_anything_runs),
        cmocka_unit_test(slurm_scripts_hold_the_array_and_the_collect_step),
        cmocka_unit_test(pool_eta_scales_each_simulations_estimate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
