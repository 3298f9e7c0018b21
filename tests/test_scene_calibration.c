/* The plan's host calibration: a fixed calibration file gives its factor and the plan's costs
   scale by exactly that factor; a file for another CPU model, commit or build, or one that is not a
   whole calibration, is refused; the cache's place follows GRANSEG_CALIBRATION,
   XDG_CACHE_HOME and HOME. Nothing here is timed: the measurement runs in
   tests/e2e/plan_calibration.sh. */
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

#include "granseg/calibration.h"
#include "granseg/plan.h"
#include "granseg/scene.h"

static char dir[256];
static char model[256];

static int make_dir(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/gs_calibration_XXXXXX");
    if (!mkdtemp(dir))
        return -1;
    gs_calibration_cpu_model(model, sizeof model);
    return 0;
}

static int remove_dir(void **state)
{
    (void)state;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd) == 0 ? 0 : -1;
}

static void write_text(const char *path, const char *text, size_t size)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, size, f), size);
    assert_int_equal(fclose(f), 0);
}

/* A calibration file as gs_calibration_write writes one, for CPU `cpu` and commit `commit`. */
static void write_fixed(const char *path, const char *cpu, const char *commit, const char *factor,
                        const char *measured, const char *planned)
{
    char text[2048];
    int n = snprintf(text, sizeof text,
                     "# a fixed calibration\nformat = granseg-calibration 1\ncpu_model = %s\n"
                     "commit = %s\nbuild = %s\nfactor = %s\nmeasured_cpu_s = %s\n"
                     "planned_cpu_s = %s\nmeasured_at = 2026-01-01T00:00:00Z\n",
                     cpu, commit, gs_build_flags(), factor, measured, planned);
    write_text(path, text, (size_t)n);
}

static void a_fixed_file_gives_its_factor_and_the_plan_scales_by_it(void **state)
{
    (void)state;
    char path[300];
    snprintf(path, sizeof path, "%s/fixed.ini", dir);
    write_fixed(path, model, gs_build_commit(), "2.5", "5", "2");
    gs_calibration cal;
    if (gs_calibration_read(path, model, gs_build_commit(), gs_build_flags(), &cal))
        fail_msg("%s", gs_last_error());
    assert_true(cal.factor == 2.5);
    assert_true(cal.measured_cpu == 5 && cal.planned_cpu == 2);
    assert_string_equal(cal.path, path);
    assert_string_equal(cal.measured_at, "2026-01-01T00:00:00Z");

    /* the same file through GRANSEG_CALIBRATION: used as it is, nothing measured */
    setenv(GS_CALIBRATION_ENV, path, 1);
    gs_calibration got;
    assert_int_equal(gs_calibration_get("test", NULL, &got), GS_OK);
    unsetenv(GS_CALIBRATION_ENV);
    assert_true(got.factor == 2.5);
    assert_int_equal(got.measured_now, 0);
    assert_string_equal(got.path, path);

    static gs_scene scene;
    /* at the method figure 3's 570 s were estimated for, whatever the preset's default */
    char *method[] = {"method.integrator=exact", "method.update_fraction=0.01"};
    if (gs_scene_load("presets/fig03_msw_time.ini", method, 2, &scene))
        fail_msg("%s", gs_last_error());
    gs_plan plan, scaled;
    gs_plan_make(&scene, &plan);
    scaled = plan;
    gs_plan_scale(&scaled, got.factor);
    /* every part exactly, the total to its rounding: 2.5 times figure 3's 570 s */
    assert_true(scaled.cost_sim == 2.5 * plan.cost_sim);
    assert_true(scaled.cost_measures == 2.5 * plan.cost_measures);
    assert_true(scaled.cost_images == 2.5 * plan.cost_images);
    assert_true(scaled.cost_io == 2.5 * plan.cost_io);
    assert_true(fabs(gs_plan_cost(&scaled) - 2.5 * gs_plan_cost(&plan)) <
                1e-12 * gs_plan_cost(&scaled));
    assert_true(gs_plan_cost(&plan) > 500 && gs_plan_cost(&plan) < 650);
    /* the counts are not costs: they stay */
    assert_true(scaled.n_collisions == plan.n_collisions && scaled.n_rows == plan.n_rows);
}

static void what_is_written_reads_back_the_same(void **state)
{
    (void)state;
    gs_calibration cal = {.factor = 0.1 / 0.3, .measured_cpu = 0.1, .planned_cpu = 0.3};
    snprintf(cal.cpu_model, sizeof cal.cpu_model, "%s", model);
    snprintf(cal.commit, sizeof cal.commit, "abc123");
    snprintf(cal.build, sizeof cal.build, "-O2");
    snprintf(cal.measured_at, sizeof cal.measured_at, "2026-02-03T04:05:06Z");
    char path[300];
    /* the directories are made */
    snprintf(path, sizeof path, "%s/a/b/calibration.ini", dir);
    if (gs_calibration_write(&cal, path))
        fail_msg("%s", gs_last_error());
    gs_calibration back;
    if (gs_calibration_read(path, model, "abc123", "-O2", &back))
        fail_msg("%s", gs_last_error());
    assert_true(back.factor == cal.factor);
    assert_true(back.measured_cpu == cal.measured_cpu && back.planned_cpu == cal.planned_cpu);
    assert_string_equal(back.cpu_model, model);
    assert_string_equal(back.build, "-O2");
    assert_string_equal(back.measured_at, cal.measured_at);
    /* no temporary is left beside it */
    char tmp[400];
    snprintf(tmp, sizeof tmp, "%s/a/b/calibration.ini.tmp.%ld", dir, (long)getpid());
    assert_int_not_equal(access(tmp, F_OK), 0);
}

static void another_cpu_model_or_commit_is_not_used(void **state)
{
    (void)state;
    char path[300];
    snprintf(path, sizeof path, "%s/foreign.ini", dir);
    write_fixed(path, "Some Other CPU @ 1.00GHz", gs_build_commit(), "2.5", "5", "2");
    gs_calibration cal;
    assert_int_equal(gs_calibration_read(path, model, gs_build_commit(), gs_build_flags(), &cal),
                     GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "Some Other CPU @ 1.00GHz"));
    assert_non_null(strstr(gs_last_error(), model));

    write_fixed(path, model, "0123456789ab", "2.5", "5", "2");
    assert_int_equal(gs_calibration_read(path, model, gs_build_commit(), gs_build_flags(), &cal),
                     GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "commit 0123456789ab"));
    assert_non_null(strstr(gs_last_error(), gs_build_commit()));
    /* and the same file is accepted for that commit, not for a sanitized build of it */
    assert_int_equal(gs_calibration_read(path, model, "0123456789ab", gs_build_flags(), &cal),
                     GS_OK);
    assert_int_equal(
        gs_calibration_read(path, model, "0123456789ab", "-O1 -fsanitize=address", &cal),
        GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "-O1 -fsanitize=address"));
}

static void a_file_that_is_not_a_whole_calibration_is_refused(void **state)
{
    (void)state;
    static const char head[] =
        "format = granseg-calibration 1\ncpu_model = M\ncommit = C\nbuild = B\n";
    static const char tail[] = "measured_at = 2026-01-01T00:00:00Z\n";
    static const char *const bodies[] = {
        "", /* empty */
        "\x7f"
        "ELF\x02\x01\x01\n",                                               /* binary */
        "factor = 2\nmeasured_cpu_s = 4\n",                                /* planned missing */
        "factor = 2\nmeasured_cpu_s = 4\nplanned_cpu_s = 2\nfactor = 2\n", /* twice */
        "factor = 2\nmeasured_cpu_s = 4\nplanned_cpu_s = 2\nspeed = 9\n",  /* unknown key */
        "factor = 3\nmeasured_cpu_s = 4\nplanned_cpu_s = 2\n",             /* not the ratio */
        "factor = nan\nmeasured_cpu_s = 4\nplanned_cpu_s = 2\n",           /* not a number */
        "factor = 2x\nmeasured_cpu_s = 4\nplanned_cpu_s = 2\n",            /* trailing text */
        "factor = -2\nmeasured_cpu_s = -4\nplanned_cpu_s = 2\n",           /* negative */
        "factor = 1000\nmeasured_cpu_s = 2000\nplanned_cpu_s = 2\n",       /* beyond any host */
        "factor=2\nmeasured_cpu_s = 4\nplanned_cpu_s = 2\n",               /* not key = value */
    };
    char path[300];
    snprintf(path, sizeof path, "%s/corrupt.ini", dir);
    for (size_t i = 0; i < sizeof bodies / sizeof bodies[0]; i++) {
        char text[1024];
        int n = i == 1 ? snprintf(text, sizeof text, "%s", bodies[i])
                       : snprintf(text, sizeof text, "%s%s%s", head, bodies[i], tail);
        write_text(path, text, (size_t)n);
        gs_calibration cal;
        gs_status s = gs_calibration_read(path, "M", "C", "B", &cal);
        if (s != GS_ERR_PARSE)
            fail_msg("body %zu: status %d (%s)", i, (int)s, s ? gs_last_error() : "accepted");
        assert_non_null(strstr(gs_last_error(), path));
        assert_non_null(strstr(gs_last_error(), "not a calibration file"));
    }
    /* the whole file with these keys is accepted: the refusals above are the bodies' */
    char text[1024];
    int n = snprintf(text, sizeof text, "%sfactor = 2\nmeasured_cpu_s = 4\nplanned_cpu_s = 2\n%s",
                     head, tail);
    write_text(path, text, (size_t)n);
    gs_calibration cal;
    assert_int_equal(gs_calibration_read(path, "M", "C", "B", &cal), GS_OK);
    assert_true(cal.factor == 2);
    /* cut short inside its last line, a NUL byte inside a line */
    write_text(path, text, (size_t)n - 5);
    assert_int_equal(gs_calibration_read(path, "M", "C", "B", &cal), GS_ERR_PARSE);
    text[10] = 0;
    write_text(path, text, (size_t)n);
    assert_int_equal(gs_calibration_read(path, "M", "C", "B", &cal), GS_ERR_PARSE);
    /* larger than a calibration can be: refused unread */
    char *big = malloc(GS_CALIBRATION_MAX_BYTES + 100);
    assert_non_null(big);
    memset(big, '#', GS_CALIBRATION_MAX_BYTES + 100);
    write_text(path, big, GS_CALIBRATION_MAX_BYTES + 100);
    free(big);
    assert_int_not_equal(gs_calibration_read(path, "M", "C", "B", &cal), GS_OK);
    /* a directory */
    assert_int_not_equal(gs_calibration_read(dir, "M", "C", "B", &cal), GS_OK);
}

static void the_cache_is_where_the_environment_says(void **state)
{
    (void)state;
    char path[4096];
    setenv(GS_CALIBRATION_ENV, "/x/y.ini", 1);
    setenv("XDG_CACHE_HOME", "/xdg", 1);
    setenv("HOME", "/home/u", 1);
    assert_int_equal(gs_calibration_path(path, sizeof path), GS_OK);
    assert_string_equal(path, "/x/y.ini");
    unsetenv(GS_CALIBRATION_ENV);
    assert_int_equal(gs_calibration_path(path, sizeof path), GS_OK);
    assert_string_equal(path, "/xdg/granseg/calibration.ini");
    /* a relative XDG_CACHE_HOME is to be ignored (the XDG base directory specification) */
    setenv("XDG_CACHE_HOME", "rel", 1);
    assert_int_equal(gs_calibration_path(path, sizeof path), GS_OK);
    assert_string_equal(path, "/home/u/.cache/granseg/calibration.ini");
    unsetenv("XDG_CACHE_HOME");
    unsetenv("HOME");
    assert_int_equal(gs_calibration_path(path, sizeof path), GS_ERR_UNAVAILABLE);
    /* none: the reference host, nothing measured, nothing read */
    setenv(GS_CALIBRATION_ENV, "none", 1);
    gs_calibration cal;
    assert_int_equal(gs_calibration_get("test", NULL, &cal), GS_OK);
    assert_true(cal.factor == 1 && cal.reference == 1 && cal.measured_now == 0);
    unsetenv(GS_CALIBRATION_ENV);
}

static void the_cpu_model_is_a_line_of_text(void **state)
{
    (void)state;
    assert_true(model[0] != 0);
    assert_null(strchr(model, '\n'));
    assert_true(gs_build_commit()[0] != 0);
    assert_true(gs_build_flags()[0] != 0);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(a_fixed_file_gives_its_factor_and_the_plan_scales_by_it),
        cmocka_unit_test(what_is_written_reads_back_the_same),
        cmocka_unit_test(another_cpu_model_or_commit_is_not_used),
        cmocka_unit_test(a_file_that_is_not_a_whole_calibration_is_refused),
        cmocka_unit_test(the_cache_is_where_the_environment_says),
        cmocka_unit_test(the_cpu_model_is_a_line_of_text),
    };
    return cmocka_run_group_tests(tests, make_dir, remove_dir);
}
