/* The bucketed event calendar against a brute-force search: whatever sequence of inserts,
   moves, removals and pops, the first event is always the earliest (time, then index), as the
   binary heap it replaced gave it; and a calendar restored from its entries continues in the
   same order. */
#include <gsl/gsl_errno.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "sim/engine.h"

#define N 3000

/* The earliest event by (time, index) among those not NONE, or UINT32_MAX. */
static uint32_t brute_first(const gs_event *ev, size_t n)
{
    uint32_t best = UINT32_MAX;
    for (uint32_t i = 0; i < n; i++) {
        if (ev[i].kind == GS_EVENT_NONE)
            continue;
        if (best == UINT32_MAX || ev[i].time < ev[best].time)
            best = i;
    }
    return best;
}

static double uniform(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*s >> 11) * 0x1.0p-53;
}

static void set_event(gs_calendar *cal, gs_event *ev, uint32_t i, double t)
{
    ev[i].time = t;
    ev[i].kind = GS_EVENT_WALL_X0;
    gs_calendar_set(cal, ev, i);
}

static void first_is_always_the_earliest(void **state)
{
    (void)state;
    const double horizon = 1.0;
    gs_calendar cal;
    assert_int_equal(gs_calendar_init(&cal, N), GS_OK);
    gs_event *ev = calloc(N, sizeof *ev);
    uint64_t seed = 12345;
    for (uint32_t i = 0; i < N; i++) {
        ev[i].kind = uniform(&seed) < 0.7 ? GS_EVENT_PAIR : GS_EVENT_NONE;
        /* coarse times make exact ties common: they must go to the lower index */
        ev[i].time = floor(uniform(&seed) * 200) / 200 * horizon;
    }
    gs_calendar_rebuild(&cal, ev, N, horizon);
    double now = 0;
    long pops = 0;
    for (int step = 0; step < 200000; step++) {
        uint32_t got = gs_calendar_first(&cal, ev), want = brute_first(ev, N);
        assert_int_equal(got, want);
        if (got == UINT32_MAX)
            break;
        assert_true(ev[got].time >= now);
        now = ev[got].time;
        double u = uniform(&seed);
        uint32_t other = (uint32_t)(uniform(&seed) * N);
        if (u < 0.6) {
            /* processed: the particle's next event is later, or none */
            if (uniform(&seed) < 0.1) {
                ev[got].kind = GS_EVENT_NONE;
                gs_calendar_set(&cal, ev, got);
            } else {
                set_event(&cal, ev, got, fmin(now + uniform(&seed) * 0.05, horizon * 0.999));
            }
            pops++;
        } else if (u < 0.8) {
            /* a partner's event moved, earlier or later, but never before now */
            set_event(&cal, ev, other, now + uniform(&seed) * (horizon - now) * 0.5);
        } else if (u < 0.9) {
            set_event(&cal, ev, other, now); /* due at once */
        } else {
            gs_calendar_remove(&cal, ev, other);
            ev[other].kind = GS_EVENT_NONE;
        }
    }
    assert_true(pops > 100000);

    /* save as a checkpoint does, restore into a fresh calendar, and pop both to the end */
    gs_calendar_slot *entries = malloc(sizeof *entries * N);
    size_t count = gs_calendar_entries(&cal, entries);
    assert_int_equal(count, cal.size);
    gs_calendar copy;
    assert_int_equal(gs_calendar_init(&copy, N), GS_OK);
    assert_true(gs_calendar_restore(&copy, ev, entries, count, horizon, now));
    for (;;) {
        uint32_t a = gs_calendar_first(&cal, ev), b = gs_calendar_first(&copy, ev);
        assert_int_equal(a, b);
        if (a == UINT32_MAX)
            break;
        ev[a].kind = GS_EVENT_NONE;
        gs_calendar_set(&cal, ev, a);
        gs_calendar_set(&copy, ev, a);
    }
    assert_int_equal(cal.size, 0);
    /* a restore naming one particle twice is refused */
    entries[1] = entries[0];
    for (uint32_t i = 0; i < 2; i++)
        set_event(&cal, ev, entries[0].particle, 0.5);
    assert_false(gs_calendar_restore(&copy, ev, entries, 2, horizon, 0));
    free(entries);
    free(ev);
    gs_calendar_free(&cal);
    gs_calendar_free(&copy);
}

int main(void)
{
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(first_is_always_the_earliest),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
