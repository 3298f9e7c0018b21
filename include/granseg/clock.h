/// Seconds for timing: progress lines, ETAs, cost measurements and benchmarks.
#ifndef GRANSEG_CLOCK_H
#define GRANSEG_CLOCK_H

/// Monotonic wall-clock seconds from an arbitrary origin.
double gs_wall_seconds(void);

/// CPU seconds used by all threads of this process.
double gs_cpu_seconds(void);

#endif
