#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>

#include "granseg/params.h"

typedef struct demo_def {
    double width;
    long count;
    int flag;
    int mode;
    unsigned layers;
    gs_double_list times;
} demo_def;

static const char *const modes[] = {"paper", "exact", NULL};
static const char *const layers[] = {"disks", "voronoi", "domains", NULL};
static const gs_param table[] = {
    {"demo", "width", GS_PARAM_DOUBLE, offsetof(demo_def, width), 0, 1, NULL, "[m]"},
    {"demo", "count", GS_PARAM_INT, offsetof(demo_def, count), 1, 100, NULL, ""},
    {"demo", "flag", GS_PARAM_BOOL, offsetof(demo_def, flag), 1, 0, NULL, ""},
    {"demo", "mode", GS_PARAM_CHOICE, offsetof(demo_def, mode), 1, 0, modes, ""},
    {"demo", "layers", GS_PARAM_NAME_LIST, offsetof(demo_def, layers), 1, 0, layers, ""},
    {"demo", "times", GS_PARAM_DOUBLE_LIST, offsetof(demo_def, times), 0, 1e3, NULL, "[s]"},
};

static gs_status set(demo_def *d, const char *key, const char *text)
{
    char why[256];
    return gs_param_parse(gs_param_find(table, 6, "demo", key), d, text, why, sizeof why);
}

static void numbers_parse_and_bounds_are_enforced(void **state)
{
    (void)state;
    demo_def d = {0};
    assert_int_equal(set(&d, "width", "0.25"), GS_OK);
    assert_true(d.width == 0.25);
    assert_int_equal(set(&d, "width", "1.5"), GS_ERR_INVALID);
    assert_int_equal(set(&d, "width", "nan"), GS_ERR_PARSE);
    assert_int_equal(set(&d, "width", "0.1x"), GS_ERR_PARSE);
    assert_int_equal(set(&d, "count", "7"), GS_OK);
    assert_int_equal(d.count, 7);
    assert_int_equal(set(&d, "count", "7.5"), GS_ERR_PARSE);
    assert_int_equal(set(&d, "count", "0"), GS_ERR_INVALID);
}

static void choices_lists_and_bools_parse(void **state)
{
    (void)state;
    demo_def d = {0};
    assert_int_equal(set(&d, "flag", "yes"), GS_OK);
    assert_int_equal(d.flag, 1);
    assert_int_equal(set(&d, "flag", "maybe"), GS_ERR_PARSE);
    assert_int_equal(set(&d, "mode", "exact"), GS_OK);
    assert_int_equal(d.mode, 1);
    assert_int_equal(set(&d, "mode", "euler"), GS_ERR_INVALID);
    assert_int_equal(set(&d, "layers", "disks, domains"), GS_OK);
    assert_int_equal(d.layers, 5u);
    assert_int_equal(set(&d, "times", "0.04, 4.18,8.37"), GS_OK);
    assert_int_equal(d.times.count, 3);
    assert_true(d.times.values[2] == 8.37);
}

static void formatted_values_read_back_exactly(void **state)
{
    (void)state;
    demo_def d = {0}, e = {0};
    d.width = 0.1 / 3.0;
    d.times.count = 2;
    d.times.values[0] = 1.0 / 7.0;
    d.times.values[1] = 2.5;
    char text[2048], why[256];
    for (size_t k = 0; k < 6; k++) {
        if (k == 1 || k == 2 || k == 3 || k == 4)
            continue;
        gs_param_format(&table[k], &d, text, sizeof text);
        assert_int_equal(gs_param_parse(&table[k], &e, text, why, sizeof why), GS_OK);
    }
    assert_memory_equal(&d.width, &e.width, sizeof d.width);
    assert_memory_equal(&d.times, &e.times, sizeof d.times);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(numbers_parse_and_bounds_are_enforced),
        cmocka_unit_test(choices_lists_and_bools_parse),
        cmocka_unit_test(formatted_values_read_back_exactly),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
