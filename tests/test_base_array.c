#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include <cmocka.h>

#include "granseg/array.h"

typedef struct holder {
    int count;
    double *values; /* a typed pointer in a struct, as every caller holds its arrays */
} holder;

/* The values survive each growth, and the struct's typed pointer holds the new array. */
static void growing_keeps_the_values_and_updates_the_pointer(void **state)
{
    (void)state;
    holder h = {0};
    for (int n = 1; n <= 4096; n *= 4) {
        assert_int_equal(gs_array_resize(&h.values, (size_t)n, sizeof *h.values), 1);
        for (int i = h.count; i < n; i++)
            h.values[i] = 0.5 * i;
        h.count = n;
        for (int i = 0; i < n; i++)
            assert_true(h.values[i] == 0.5 * i);
    }
    free(h.values);
}

static void an_empty_array_gets_a_pointer_that_can_be_freed(void **state)
{
    (void)state;
    double *values = NULL;
    assert_int_equal(gs_array_resize(&values, 0, sizeof *values), 1);
    assert_non_null(values);
    free(values);
}

/* n * size past SIZE_MAX is refused before realloc sees a wrapped, small size, and the array
   is the one it was. */
static void an_overflowing_size_is_refused_and_the_array_kept(void **state)
{
    (void)state;
    double *values = NULL;
    assert_int_equal(gs_array_resize(&values, 3, sizeof *values), 1);
    values[2] = 7.25;
    double *before = values;
    assert_int_equal(gs_array_resize(&values, SIZE_MAX / 4, sizeof *values), 0);
    assert_ptr_equal(values, before);
    assert_true(values[2] == 7.25);
    free(values);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(growing_keeps_the_values_and_updates_the_pointer),
        cmocka_unit_test(an_empty_array_gets_a_pointer_that_can_be_freed),
        cmocka_unit_test(an_overflowing_size_is_refused_and_the_array_kept),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
