/* Timing in seconds, from the monotonic clock and the process's CPU clock. */
#include <time.h>

#include "granseg/clock.h"

static double seconds_of(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double gs_wall_seconds(void)
{
    return seconds_of(CLOCK_MONOTONIC);
}

double gs_cpu_seconds(void)
{
    return seconds_of(CLOCK_PROCESS_CPUTIME_ID);
}
