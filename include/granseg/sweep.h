/// Sweeps: a preset's `[sweep]` section, expanded into the members of a study (granseg/study.h)
/// and read again by the aggregate (granseg/aggregate.h) that draws the sweep's figure.
///
/// `[sweep]` keys with a dot are swept parameters: `system.n_p = 4000:9600:800` (start:stop:step,
/// stop included), `system.n_p = 4000, 4800, 7200` (a list), `c.sigma_x+c.sigma_y = 1e-8, 1e-7`
/// (linked keys: every key gets the value), `scale.sigma = 0.1, 1`, `scale.gamma = 2`,
/// `scale.restitution = 1.5` and `scale.drive = 0` (multiply all four sigmas, both gammas, the
/// five restitutions, each at most 1, or the tray's and end walls' amplitudes, of the resolved
/// preset). Several swept keys give
/// their product, the first key varying slowest. Keys without a dot are options: `runs` (runs per
/// value, seeds seed, seed+1, ...), `aggregate` (late, series, histogram, none), `measure` (the
/// series.csv column aggregated), `x` (compacity, or a swept key), `x_scale`, `x_label`,
/// `y_label`, `fit` (none, or a list of sigmoid and sqrt: a late aggregate also fits
/// low + (high - low) / (1 + exp(-(x - x_mid) / width)), or Reis and Mullin's b below x_t and
/// b + d sqrt(x - x_t) above, to each curve's means), `log_axes`; gs_sweep_options is the
/// complete list with defaults and ranges.
#ifndef GRANSEG_SWEEP_H
#define GRANSEG_SWEEP_H

#include <limits.h>
#include <stddef.h>

#include "granseg/scene.h"

#define GS_SWEEP_MAX_AXES 8
#define GS_SWEEP_MAX_VALUES 64
#define GS_SWEEP_MAX_SETS 24

typedef enum gs_aggregate_kind {
    GS_AGGREGATE_LATE = 0,  ///< late-time value (exponential fit) per member vs x, mean and error
    GS_AGGREGATE_SERIES,    ///< the measure against t, one curve per member
    GS_AGGREGATE_HISTOGRAM, ///< voronoi_hist.csv per value, and its peaks vs x
    GS_AGGREGATE_NONE,      ///< members only (e.g. snapshot figures per compacity)
} gs_aggregate_kind;

/// Where a [sweep] key was given, for messages: "file:line", or "--set" for an override.
typedef char gs_sweep_where[PATH_MAX + 16];

typedef struct gs_sweep_axis {
    char key[192]; ///< "system.n_p", "a.b+c.d" or "scale.sigma"
    size_t n;
    char values[GS_SWEEP_MAX_VALUES][48];
    gs_sweep_where where; ///< the line that gave the values
} gs_sweep_axis;

typedef struct gs_sweep {
    size_t n_axes;
    gs_sweep_axis axes[GS_SWEEP_MAX_AXES];
    long runs;
    int aggregate; ///< gs_aggregate_kind
    char measure[64];
    char x[192];
    gs_sweep_where measure_where, x_where; ///< the lines that gave measure and x
    double x_scale;
    char x_label[128], y_label[128];
    int fit_sigmoid;  ///< `fit = sigmoid`: fit_sigmoid.csv and the fitted curve in the figure
    int fit_sqrt;     ///< `fit = sqrt`: fit_sqrt.csv and the fitted curve in the figure
    int log_x, log_y; ///< `log_axes`: logarithmic axes of the figure
} gs_sweep;

/// The options of `[sweep]` (keys without a dot), for the key reference: each default is the
/// text gs_sweep_load applies before the preset's own.
extern const gs_key_doc gs_sweep_options[];
extern const size_t gs_sweep_option_count;

/// One member: its overrides, in `--set` form, and where its products go.
typedef struct gs_member {
    size_t index, group, run;        ///< member number; index / runs; run within the group
    size_t value[GS_SWEEP_MAX_AXES]; ///< index of each axis' value
    size_t n_sets;
    char sets[GS_SWEEP_MAX_SETS][160];
    char dir[32];     ///< subdirectory name, "m000" ...
    double compacity; ///< the member's resolved compacity
    double cost;      ///< the plan's estimate [CPU s of one core]
} gs_member;

/// Reads the `[sweep]` section of a preset with its overrides (`sweep.system.n_p=...` among
/// them). A preset without one gives a sweep of no axes and one run. Errors name file, line, key;
/// an aggregate's `x` must be `compacity` or one of the swept keys.
gs_status gs_sweep_load(const char *preset, char *const *sets, size_t n_sets, gs_sweep *sweep);

/// Expands into members (`*members` malloc'ed, freed with free()), each with its compacity and
/// its plan's cost. `sets` are the command line's overrides, `sweep.*` ones included (they
/// changed the sweep in gs_sweep_load; the others apply to every member). Every member must load (a
/// bad swept value or an unknown swept key is reported with the [sweep] line that gave it), and a
/// late or series aggregate's `measure` (or both columns of `a/b`) must be a column of every
/// member's series.csv, all before anything runs.
gs_status gs_sweep_expand(const gs_sweep *sweep, const char *preset, char *const *sets,
                          size_t n_sets, gs_member **members, size_t *n_members);

#endif
