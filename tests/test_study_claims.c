/* The claims' numbers and criteria against hand-computed values: the expressions and their
   three-valued logic, error propagation, a point's mean and standard error, each curve
   number, the per-run series numbers, the sigmoid midpoint and square-root onset with their
   bootstrap, and the records' messages for bad input. */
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

#include "granseg/claims.h"

static const char *const names[] = {"value", "se", "a", "b"};

static double eval(const char *text, double value, double se, double a, double b)
{
    double vals[] = {value, se, a, b}, out = -999;
    char why[256];
    assert_int_equal(gs_claim_expr(text, names, vals, 4, &out, why, sizeof why), GS_OK);
    return out;
}

static void expressions_follow_arithmetic_and_three_valued_logic(void **state)
{
    (void)state;
    assert_true(fabs(eval("a - b", 0, 0, 0.65, 0.55) - 0.10) < 1e-12);
    assert_true(fabs(eval("2 * a ^ 2 + -b / 4", 0, 0, 3, 8) - 16) < 1e-12);
    assert_true(fabs(eval("abs(value - 0.58) + min(a, b) + max(a, b)", 0.60, 0, 1, 2) - 3.02) <
                1e-12);
    assert_true(fabs(eval("sqrt(se^2 + a^2)", 0, 3, 4, 0) - 5) < 1e-12);
    /* the criterion: rise >= 3 times the control's and >= 3 standard errors */
    assert_true(eval("value >= 3 * b and value >= 3 * se", 0.10, 0.02, 0, 0.03) == 1);
    assert_true(eval("value >= 3 * b and value >= 3 * se", 0.10, 0.04, 0, 0.03) == 0);
    /* a NaN operand leaves a comparison undecided; a false operand still decides `and` */
    assert_true(isnan(eval("value >= 3 * se", 0.1, NAN, 0, 0)));
    assert_true(eval("value > 1 and value >= 3 * se", 0.1, NAN, 0, 0) == 0);
    assert_true(eval("value < 1 or value >= 3 * se", 0.1, NAN, 0, 0) == 1);
    assert_true(isnan(eval("value < 1 and value >= 3 * se", 0.1, NAN, 0, 0)));
    assert_true(eval("missing(se) and not missing(value)", 0.1, NAN, 0, 0) == 1);
    char why[256];
    assert_int_equal(gs_claim_expr("value >= 3 * sigma", names, NULL, 4, NULL, why, sizeof why),
                     GS_ERR_PARSE);
    assert_non_null(strstr(why, "unknown name 'sigma'"));
    assert_int_equal(gs_claim_expr("value >= (3", names, NULL, 4, NULL, why, sizeof why),
                     GS_ERR_PARSE);
    assert_int_equal(gs_claim_expr("value 3", names, NULL, 4, NULL, why, sizeof why), GS_ERR_PARSE);
}

static void propagation_is_linear_in_each_error(void **state)
{
    (void)state;
    const char *const n[] = {"a", "b"};
    double v[] = {6, 2}, e[] = {0.3, 0.4}, value, error;
    char why[64];
    assert_int_equal(gs_claim_propagate("a - b", n, v, e, 2, &value, &error, why, sizeof why),
                     GS_OK);
    assert_true(fabs(value - 4) < 1e-12 && fabs(error - 0.5) < 1e-9);
    /* a / b: (da / b)^2 + (a db / b^2)^2 = 0.15^2 + 0.6^2 */
    assert_int_equal(gs_claim_propagate("a / b", n, v, e, 2, &value, &error, why, sizeof why),
                     GS_OK);
    assert_true(fabs(value - 3) < 1e-12 && fabs(error - sqrt(0.0225 + 0.36)) < 1e-4);
    /* an unknown error of a variable the number uses leaves its error unknown; of one it
       does not use, not */
    double e2[] = {NAN, 0.4};
    assert_int_equal(gs_claim_propagate("a", n, v, e2, 2, &value, &error, why, sizeof why), GS_OK);
    assert_true(isnan(error));
    assert_int_equal(gs_claim_propagate("b", n, v, e2, 2, &value, &error, why, sizeof why), GS_OK);
    assert_true(fabs(error - 0.4) < 1e-9);
}

static void point_mean_and_standard_error_from_seeds(void **state)
{
    (void)state;
    gs_claim_point p = {.x = 0.5, .n = 3, .y = {1, 2, 6}};
    double m, se;
    gs_claim_point_mean(&p, &m, &se);
    /* mean 3, sample variance (4 + 1 + 9) / 2 = 7, se sqrt(7 / 3) */
    assert_true(fabs(m - 3) < 1e-12 && fabs(se - sqrt(7.0 / 3)) < 1e-12);
    p.n = 1;
    gs_claim_point_mean(&p, &m, &se);
    assert_true(m == 1 && isnan(se));
}

static void curve_numbers_match_hand_values(void **state)
{
    (void)state;
    /* three points, two seeds each: means 1, 1.5, 3; se 0.1, 0.2, 0.3 (half the difference) */
    gs_claim_point p[] = {{.x = 0.4, .n = 2, .y = {0.9, 1.1}},
                          {.x = 0.5, .n = 2, .y = {1.3, 1.7}},
                          {.x = 0.6, .n = 2, .y = {2.7, 3.3}}};
    double v, se;
    assert_int_equal(gs_claim_curve_number("rise", p, 3, &v, &se), GS_OK);
    assert_true(fabs(v - 2) < 1e-12 && fabs(se - sqrt(0.01 + 0.09)) < 1e-12);
    assert_int_equal(gs_claim_curve_number("min_step", p, 3, &v, &se), GS_OK);
    assert_true(fabs(v - 0.5) < 1e-12 && fabs(se - sqrt(0.01 + 0.04)) < 1e-12);
    assert_int_equal(gs_claim_curve_number("max_step", p, 3, &v, &se), GS_OK);
    assert_true(fabs(v - 1.5) < 1e-12 && fabs(se - sqrt(0.04 + 0.09)) < 1e-12);
    assert_int_equal(gs_claim_curve_number("max_rel_se", p, 3, &v, &se), GS_OK);
    assert_true(fabs(v - 0.2 / 1.5) < 1e-12);
    assert_int_equal(gs_claim_curve_number("first_curve_max", p, 3, &v, &se), GS_OK);
    assert_true(fabs(v - 3) < 1e-12 && fabs(se - 0.3) < 1e-12);
    assert_int_equal(gs_claim_curve_number("rise", p, 1, &v, &se), GS_ERR_INVALID);
}

static void series_numbers_match_hand_values(void **state)
{
    (void)state;
    /* y = 1 + t on t = 0 ... 7: first 1, the last quarter (t = 6, 7) has slope 1 */
    double t[8], y[8], out;
    for (int i = 0; i < 8; i++)
        t[i] = i, y[i] = 1 + i;
    assert_int_equal(gs_claim_series_number("first", t, y, 8, 0, &out), GS_OK);
    assert_true(out == 1);
    assert_int_equal(gs_claim_series_number("rise_at", t, y, 8, 2.4, &out), GS_OK);
    assert_true(out == 2);
    assert_int_equal(gs_claim_series_number("slope", t, y, 8, 0, &out), GS_OK);
    assert_true(fabs(out - 1) < 1e-12);
    /* an exact exponential approach: the late value is its limit */
    for (int i = 0; i < 8; i++)
        y[i] = 2 - 1.5 * exp(-t[i] / 2);
    assert_int_equal(gs_claim_series_number("late", t, y, 8, 0, &out), GS_OK);
    assert_true(fabs(out - 2) < 1e-6);
    assert_int_equal(gs_claim_series_number("rise_in_time", t, y, 8, 0, &out), GS_OK);
    assert_true(fabs(out - 1.5) < 1e-6);
}

static void sigmoid(gs_claim_point *p, size_t n, double mid, double width, double noise)
{
    for (size_t i = 0; i < n; i++) {
        p[i].x = 0.40 + 0.03 * (double)i;
        p[i].n = 2;
        double y = 0.55 + 0.12 / (1 + exp(-(p[i].x - mid) / width));
        p[i].y[0] = y + noise * (i % 2 ? 1 : -1);
        p[i].y[1] = y - noise * (i % 2 ? 1 : -1);
    }
}

static void midpoint_and_bootstrap_on_tiny_data(void **state)
{
    (void)state;
    gs_claim_point p[11];
    sigmoid(p, 11, 0.58, 0.035, 0);
    double v, se, v2, se2;
    size_t across;
    char note[256];
    /* exact data, identical seeds: every replicate that converges gives 0.58 */
    assert_int_equal(
        gs_claim_fit_number("midpoint", p, 11, 24, &v, &se, &across, note, sizeof note), GS_OK);
    assert_true(fabs(v - 0.58) < 1e-6);
    assert_true(se < 1e-5);
    /* |x - 0.58| <= 0.07: x = 0.52, 0.55, 0.58, 0.61, 0.64 */
    assert_int_equal(across, 5);
    /* the seeds' scatter gives a bootstrap error; the same seed gives the same bytes */
    sigmoid(p, 11, 0.58, 0.03, 0.004);
    assert_int_equal(
        gs_claim_fit_number("midpoint", p, 11, 24, &v, &se, &across, note, sizeof note), GS_OK);
    assert_int_equal(
        gs_claim_fit_number("midpoint", p, 11, 24, &v2, &se2, &across, note, sizeof note), GS_OK);
    assert_true(v == v2 && se == se2);
    assert_true(se > 1e-4 && se < 0.03);
    /* a width far below the grid step: fewer than 3 points across the rise */
    sigmoid(p, 11, 0.585, 0.002, 0);
    assert_int_equal(
        gs_claim_fit_number("midpoint", p, 11, 24, &v, &se, &across, note, sizeof note), GS_OK);
    assert_true(across < 3);
    assert_non_null(strstr(note, "too coarse"));
    /* Reis and Mullin's onset of b + d sqrt(x - 0.5) */
    for (size_t i = 0; i < 11; i++) {
        p[i].x = 0.40 + 0.03 * (double)i;
        p[i].n = 2;
        p[i].y[0] = p[i].y[1] = 1 + (p[i].x > 0.5 ? 2 * sqrt(p[i].x - 0.5) : 0);
    }
    assert_int_equal(
        gs_claim_fit_number("sqrt_onset", p, 11, 24, &v, &se, &across, note, sizeof note), GS_OK);
    assert_true(fabs(v - 0.5) < 0.003);
    /* for a sigmoid the kinked square root fits worse */
    sigmoid(p, 11, 0.58, 0.03, 0);
    assert_int_equal(gs_claim_fit_rms_ratio(p, 11, &v), GS_OK);
    assert_true(v > 1.5);
}

static void write_records(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static void bad_records_name_file_line_and_key(void **state)
{
    (void)state;
    char path[] = "/tmp/granseg-test-claims-XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    static const struct {
        const char *text, *message;
    } cases[] = {
        {"[X1]\nquote = q\nplace = p\na.kind = late\na.preset = p.ini\ncriterion = value >= "
         "3 * sigma\n",
         ":6: [X1] criterion = value >= 3 * sigma: unknown name 'sigma'"},
        {"[X1]\nquote = q\nplace = p\na.kind = lately\n", ":4: [X1] a.kind = lately: not a kind"},
        {"[X1]\nquote = q\nplace = p\nverdict = yes\n", ":4: [X1] verdict: unknown key"},
        {"[X1]\nquote = q\nplace = p\na.kind = late\n", ":1: [X1] criterion: missing"},
        {"[X1]\nquote = q\nplace = p\nnot_checked = r\n[X1]\n", ":5: [X1]: the id is used"},
        {"[X1]\nquote = q\nplace = p\ncriterion = a > 0\na.kind = rise\n",
         ":5: [X1] a.preset: missing for a.kind = rise"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        write_records(path, cases[i].text);
        gs_claims claims;
        assert_int_equal(gs_claims_load(path, &claims), GS_ERR_PARSE);
        const char *msg = gs_last_error();
        if (!strstr(msg, cases[i].message) || strncmp(msg, path, strlen(path)) != 0)
            fail_msg("case %zu: '%s' lacks '%s'", i, msg, cases[i].message);
    }
    write_records(path, "; a record\n[X1]\nquote = q\nplace = p\nnot_checked = no number\n");
    gs_claims claims;
    assert_int_equal(gs_claims_load(path, &claims), GS_OK);
    assert_int_equal(claims.n, 1);
    assert_string_equal(claims.items[0].not_checked, "no number");
    gs_claims_free(&claims);
    unlink(path);
}

static void a_selection_keeps_its_records_and_what_they_count(void **state)
{
    (void)state;
    char path[] = "/tmp/granseg-test-claims-XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    write_records(path, "[A]\nquote = q\nplace = p\nnot_checked = n\n"
                        "[B]\nquote = q\nplace = p\nnot_checked = n\n"
                        "[C]\nquote = q\nplace = p\nnot_checked = n\n"
                        "[V]\nquote = q\nplace = p\na.kind = verdicts\na.of = C, A\n"
                        "criterion = value == 2\n"
                        "[D]\nquote = q\nplace = p\nnot_checked = n\n");
    gs_claims claims;
    assert_int_equal(gs_claims_load(path, &claims), GS_OK);
    assert_int_equal(claims.n, 5);
    /* each id is found at its place in the file, and a missing one gives the count */
    const char *order[] = {"A", "B", "C", "V", "D"};
    for (size_t i = 0; i < 5; i++)
        assert_int_equal(gs_claims_find(&claims, order[i]), i);
    assert_int_equal(gs_claims_find(&claims, "E"), 5);
    assert_int_equal(gs_claims_find(&claims, "a"), 5);
    /* D and V named out of order, V's counted records added: the file's order, B left out */
    assert_int_equal(gs_claims_select(&claims, "D V"), GS_OK);
    assert_int_equal(claims.n, 4);
    const char *want[] = {"A", "C", "V", "D"};
    for (size_t i = 0; i < claims.n; i++)
        assert_string_equal(claims.items[i].id, want[i]);
    /* an id the file lacks: refused, naming the file and the id, the records unchanged */
    assert_int_equal(gs_claims_select(&claims, "A,E"), GS_ERR_PARSE);
    assert_non_null(strstr(gs_last_error(), "--only: no record 'E'"));
    assert_int_equal(strncmp(gs_last_error(), path, strlen(path)), 0);
    assert_int_equal(claims.n, 4);
    assert_int_equal(gs_claims_select(&claims, " , "), GS_ERR_PARSE);
    assert_int_equal(claims.n, 4);
    gs_claims_free(&claims);
    unlink(path);
}

int main(void)
{
    gsl_set_error_handler_off();
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(expressions_follow_arithmetic_and_three_valued_logic),
        cmocka_unit_test(propagation_is_linear_in_each_error),
        cmocka_unit_test(point_mean_and_standard_error_from_seeds),
        cmocka_unit_test(curve_numbers_match_hand_values),
        cmocka_unit_test(series_numbers_match_hand_values),
        cmocka_unit_test(midpoint_and_bootstrap_on_tiny_data),
        cmocka_unit_test(bad_records_name_file_line_and_key),
        cmocka_unit_test(a_selection_keeps_its_records_and_what_they_count),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
