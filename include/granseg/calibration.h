/// The plan's host calibration: how many CPU seconds this host takes for one CPU second of the
/// plan's cost model. The cost constants (plan.c) are fitted on a reference host; a short run
/// of a standard system, timed here, gives the factor by which this host differs. The factor is
/// cached in a small text file, keyed by the CPU model, the binary's commit and its build flags,
/// and measured again when any differs or the file is not one of ours.
#ifndef GRANSEG_CALIBRATION_H
#define GRANSEG_CALIBRATION_H

#include <stddef.h>
#include <stdio.h>

#include "granseg/build_info.h"
#include "granseg/status.h"

/// The environment variable naming the calibration file instead of the default cache;
/// its value `none` takes this host as the reference (factor 1, nothing measured).
#define GS_CALIBRATION_ENV "GRANSEG_CALIBRATION"

/// The most bytes a calibration file may hold.
#define GS_CALIBRATION_MAX_BYTES 4096u

/// One calibration, read from the cache or measured.
typedef struct gs_calibration {
    double factor;        ///< this host's CPU s per CPU s of the cost model (1: reference host)
    double measured_cpu;  ///< [s] CPU time of the calibration run on this host
    double planned_cpu;   ///< [s] the cost model's estimate of the same run
    char cpu_model[256];  ///< /proc/cpuinfo's first "model name" ("unknown" without one)
    char commit[64];      ///< gs_build_commit() of the binary that measured it
    char build[256];      ///< gs_build_flags() of the binary that measured it
    char measured_at[32]; ///< UTC, "YYYY-MM-DDTHH:MM:SSZ"
    char path[4096];      ///< the cache file ("" where there is none)
    char not_cached[512]; ///< why the measurement is not cached ("" when it is)
    int reference;        ///< 1: GRANSEG_CALIBRATION=none, nothing measured
    int measured_now;     ///< 1: measured by this process, 0: read from the cache
} gs_calibration;

/// The CPU model of this host: /proc/cpuinfo's first "model name" line ("unknown" without one).
void gs_calibration_cpu_model(char *model, size_t size);

/// The cache file: $GRANSEG_CALIBRATION if set (as given), else
/// $XDG_CACHE_HOME/granseg/calibration.ini for an absolute XDG_CACHE_HOME, else
/// $HOME/.cache/granseg/calibration.ini. GS_ERR_UNAVAILABLE when none applies (no HOME).
gs_status gs_calibration_path(char *path, size_t size);

/// Reads a calibration file and checks that it is whole, consistent and for this CPU model,
/// commit and build flags. GS_ERR_IO when it cannot be opened, GS_ERR_PARSE "PATH:LINE: ..."
/// for a file that is not a calibration (or a damaged one), GS_ERR_INVALID "PATH was measured
/// on CPU ...", "... by commit ..." or "... by a build with ..." for another host or binary.
gs_status gs_calibration_read(const char *path, const char *cpu_model, const char *commit,
                              const char *build, gs_calibration *cal);

/// Writes `cal` to `path` atomically (gs_atomic_open), creating its directory.
gs_status gs_calibration_write(const gs_calibration *cal, const char *path);

/// Runs the standard calibration system (about two CPU seconds on the reference host, one
/// thread) and fills the factor, the times, the CPU model, the commit, the build flags and the
/// time stamp.
gs_status gs_calibration_measure(gs_calibration *cal);

/// The calibration to use: GRANSEG_CALIBRATION=none, else the cache when it is valid for this
/// host and binary, else a fresh measurement, cached where possible. What is ignored and why,
/// and that a measurement runs, is said on `messages` (NULL: nothing), each line prefixed by
/// "granseg COMMAND: ". Fails only when the measurement itself fails.
gs_status gs_calibration_get(const char *command, FILE *messages, gs_calibration *cal);

/// Prints the one line "calibration: 1.00 = reference host; this host F, measured ...".
void gs_calibration_print(const gs_calibration *cal, FILE *out);

#endif
