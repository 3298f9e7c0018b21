/// Batches: a preset's `[sweep]` section expanded into members (one run each), run as
/// independent processes on local workers or as a Slurm job array, and aggregated into the
/// figure the sweep is for.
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
/// b + d sqrt(x - x_t) above, to each curve's means).
#ifndef GRANSEG_BATCH_H
#define GRANSEG_BATCH_H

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

typedef struct gs_sweep_axis {
    char key[192]; ///< "system.n_p", "a.b+c.d" or "scale.sigma"
    size_t n;
    char values[GS_SWEEP_MAX_VALUES][48];
} gs_sweep_axis;

typedef struct gs_sweep {
    size_t n_axes;
    gs_sweep_axis axes[GS_SWEEP_MAX_AXES];
    long runs;
    int aggregate; ///< gs_aggregate_kind
    char measure[64];
    char x[192];
    double x_scale;
    char x_label[128], y_label[128];
    int fit_sigmoid; ///< `fit = sigmoid`: fit_sigmoid.csv and the fitted curve in the figure
    int fit_sqrt;    ///< `fit = sqrt`: fit_sqrt.csv and the fitted curve in the figure
} gs_sweep;

/// One option of `[sweep]` (a key without a dot), for the key reference: its default is the
/// text gs_sweep_load applies before the preset's own.
typedef struct gs_sweep_option {
    const char *key;
    const char *type;
    const char *default_value;
    const char *range;
    const char *doc;
} gs_sweep_option;

extern const gs_sweep_option gs_sweep_options[];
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
/// them). A preset without one gives a sweep of no axes and one run. Errors name file, line, key.
gs_status gs_sweep_load(const char *preset, char *const *sets, size_t n_sets, gs_sweep *sweep);

/// Expands into members (`*members` malloc'ed), checking each against the resolved `base`:
/// every member must load (a bad value is reported with its key).
gs_status gs_sweep_expand(const gs_sweep *sweep, const char *preset, char *const *sets,
                          size_t n_sets, gs_member **members, size_t *n_members);

/// What a batch is run with.
typedef struct gs_batch_options {
    const char *preset; ///< the preset path (made absolute for Slurm scripts)
    char *const *sets;  ///< the command line's --set overrides (sweep ones included)
    size_t n_sets;
    const char *out_dir; ///< the batch directory; members in out_dir/mNNN
    const char *exe;     ///< the granseg binary members run (/proc/self/exe)
    int jobs;            ///< local workers
    int quiet;
} gs_batch_options;

/// Counts after a batch.
typedef struct gs_batch_report {
    size_t done, skipped, failed, interrupted;
} gs_batch_report;

/// Runs the unfinished members on `jobs` local workers, each `granseg run` in its own process
/// (log in mNNN/log.txt, `.done` marker when it succeeds; one with a checkpoint resumes).
/// A failed member is reported with the end of its log and the others go on (GS_ERR_NUMERIC at
/// the end when any failed). SIGINT/SIGTERM (see gs_batch_request_stop) stop the members, which
/// checkpoint, and return GS_ERR_INTERRUPTED; the next call resumes.
gs_status gs_batch_run(const gs_batch_options *opt, const gs_member *members, size_t n,
                       gs_batch_report *report);

/// Runs one member in the foreground (what a Slurm array task does).
gs_status gs_batch_run_member(const gs_batch_options *opt, const gs_member *member);

/// A member's place in a running batch, for the ETA.
typedef enum { GS_MEMBER_PENDING, GS_MEMBER_RUNNING, GS_MEMBER_FINISHED } gs_member_state;

/// Seconds until the batch ends: every unfinished member's plan cost times `ratio` (what the
/// finished members took against their estimates; 1 before any has finished), less what a
/// running one has had (`elapsed`), shared among `jobs` workers, and never less than the
/// longest running member's rest.
double gs_batch_eta(const gs_member *members, const gs_member_state *state, const double *elapsed,
                    size_t n, int jobs, double ratio);

/// Set from a signal handler: gs_batch_run stops its members and returns.
void gs_batch_request_stop(void);

/// Aggregates the finished members in opt->out_dir: members.csv, aggregate.csv and the figure
/// (figure_<measure>.png/.pdf/.csv, for histograms also peaks_*). Members not finished are left
/// out and counted in the message. GS_ERR_INVALID when nothing is finished.
gs_status gs_batch_aggregate(const gs_batch_options *opt, const gs_sweep *sweep,
                             const gs_member *members, size_t n);

/// Writes out_dir/batch.sbatch (a job array, one task per member) and out_dir/aggregate.sbatch
/// (the collect step); with `submit`, submits both with sbatch, the second dependent on the
/// first, and writes the job ids to out_dir/slurm_jobs.txt.
gs_status gs_batch_write_slurm(const gs_batch_options *opt, const gs_member *members, size_t n,
                               int submit);

#endif
