#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>

#include "granseg/path.h"

static void join_puts_one_slash_between(void **state)
{
    (void)state;
    char out[64];
    assert_int_equal(gs_path_join(out, sizeof out, "output/run", "params.ini"), GS_OK);
    assert_string_equal(out, "output/run/params.ini");
    assert_int_equal(gs_path_join(out, sizeof out, "/", "x"), GS_OK);
    assert_string_equal(out, "//x");
}

static void empty_dir_gives_the_name(void **state)
{
    (void)state;
    char out[64];
    assert_int_equal(gs_path_join(out, sizeof out, "", "params.ini"), GS_OK);
    assert_string_equal(out, "params.ini");
}

static void join_fits_exactly_or_fails_naming_the_path(void **state)
{
    (void)state;
    const char *dir = "some/dir", *name = "series.csv";
    size_t need = strlen(dir) + 1 + strlen(name) + 1; /* "some/dir/series.csv" and its NUL */
    char out[64];
    assert_int_equal(gs_path_join(out, need, dir, name), GS_OK);
    assert_string_equal(out, "some/dir/series.csv");
    gs_error_clear();
    assert_int_equal(gs_path_join(out, need - 1, dir, name), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "path too long"));
    assert_non_null(strstr(gs_last_error(), "some/dir/series.cs"));
    assert_string_equal(out, ""); /* never a shortened path that names another file */
}

static void format_fits_exactly_or_fails_naming_the_path(void **state)
{
    (void)state;
    char out[64];
    size_t need = strlen("run/m007/.done") + 1;
    assert_int_equal(gs_path_format(out, need, "%s/m%03d/.done", "run", 7), GS_OK);
    assert_string_equal(out, "run/m007/.done");
    gs_error_clear();
    assert_int_equal(gs_path_format(out, need - 1, "%s/m%03d/.done", "run", 7), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "path too long"));
    assert_non_null(strstr(gs_last_error(), "run/m007/.don"));
    assert_string_equal(out, "");
}

static void a_long_path_is_named_by_its_start(void **state)
{
    (void)state;
    char dir[5001], out[4096];
    memset(dir, 'd', sizeof dir - 1);
    dir[sizeof dir - 1] = '\0';
    memcpy(dir, "/tmp/long", 9);
    assert_int_equal(gs_path_join(out, sizeof out, dir, "params.ini"), GS_ERR_INVALID);
    assert_non_null(strstr(gs_last_error(), "over 4095 bytes"));
    assert_non_null(strstr(gs_last_error(), "/tmp/longddd"));
    assert_true(strlen(gs_last_error()) < 300); /* the start only, not 5000 characters */
    assert_int_equal(gs_path_format(out, 0, "%s", "x"), GS_ERR_INVALID);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(join_puts_one_slash_between),
        cmocka_unit_test(empty_dir_gives_the_name),
        cmocka_unit_test(join_fits_exactly_or_fails_naming_the_path),
        cmocka_unit_test(format_fits_exactly_or_fails_naming_the_path),
        cmocka_unit_test(a_long_path_is_named_by_its_start),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
