/// Batches: a preset's `[sweep]` section expanded into members, their distinct simulations run
/// in the run store (granseg/store.h) as independent processes on local workers or as a Slurm
/// job array, the members drawn from the store and aggregated into the figure the sweep is
/// for. The process pool (gs_batch_run) serves `granseg paper` as well.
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
    int fit_sigmoid;  ///< `fit = sigmoid`: fit_sigmoid.csv and the fitted curve in the figure
    int fit_sqrt;     ///< `fit = sqrt`: fit_sqrt.csv and the fitted curve in the figure
    int log_x, log_y; ///< `log_axes`: logarithmic axes of the figure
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
    const char *store;   ///< the run store the members' simulations live in
    const char *exe;     ///< the granseg binary the Slurm scripts run (/proc/self/exe)
    int quiet;
} gs_batch_options;

/// A study's members merged into distinct simulations (granseg/paper.h).
typedef struct gs_paper gs_paper;

/// How gs_batch_run runs a study's distinct simulations: each in a process of its own, as
/// `argv` followed by `--sim K --quiet`, its output appended to the store's
/// ROOT/<key>/log.txt.
typedef struct gs_batch_pool {
    const char *command; ///< "batch" or "paper": the messages' prefix; a batch names its
                         ///< members mNNN, a paper figNN/mNNN
    const char *store;   ///< the run store (absolute: the processes may start elsewhere)
    const char *exe;     ///< the granseg binary (/proc/self/exe)
    char *const *argv;   ///< argv[0] is exe
    size_t argc;
    const unsigned char *skip; ///< one flag per distinct simulation: not run (NULL: none)
    int jobs;                  ///< processes at once
    int quiet;
} gs_batch_pool;

/// Counts after gs_batch_run, in distinct simulations.
typedef struct gs_batch_report {
    size_t done, skipped, failed, interrupted;
} gs_batch_report;

/// Runs every distinct simulation of `paper` that the store has not completed, `jobs` at a
/// time, longest first by the plan. A progress line shows the simulations done, running and
/// failed and the ETA (gs_batch_eta). A failed simulation is reported with the members it
/// serves and the end of its log, and the others go on (GS_ERR_NUMERIC at the end when any
/// failed). SIGINT/SIGTERM (see gs_batch_request_stop) stop the processes, which checkpoint,
/// and return GS_ERR_INTERRUPTED; the next call resumes. Every stored definition that runs is
/// checked first (gs_store_claim).
gs_status gs_batch_run(const gs_paper *paper, const gs_batch_pool *pool, gs_batch_report *report);

/// A task's place in a running pool, for the ETA.
typedef enum { GS_MEMBER_PENDING, GS_MEMBER_RUNNING, GS_MEMBER_FINISHED } gs_member_state;

/// Seconds until the pool ends: every unfinished task's plan cost (`cost`, CPU s) times
/// `ratio` (what the finished tasks took against their estimates; 1 before any has finished),
/// less what a running one has had (`elapsed`), shared among `jobs` workers, and never less
/// than the longest running task's rest.
double gs_batch_eta(const double *cost, const gs_member_state *state, const double *elapsed,
                    size_t n, int jobs, double ratio);

/// Set from a signal handler: gs_batch_run stops its processes and returns, and a simulation
/// run in this process (gs_paper_run_sim) checkpoints and stops.
void gs_batch_request_stop(void);

/// Aggregates the finished members in opt->out_dir: members.csv, aggregate.csv and the figure
/// (figure_<measure>.png/.pdf/.csv, for histograms also peaks_*). Members not finished are left
/// out and counted in the message. GS_ERR_INVALID when nothing is finished.
gs_status gs_batch_aggregate(const gs_batch_options *opt, const gs_sweep *sweep,
                             const gs_member *members, size_t n);

/// Writes out_dir/batch.sbatch (a job array, one task per distinct simulation: `granseg batch
/// ... --sim K`) and out_dir/aggregate.sbatch (the collect step, `--collect`); with `submit`,
/// submits both with sbatch, the second dependent on the first, and writes the job ids to
/// out_dir/slurm_jobs.txt.
gs_status gs_batch_write_slurm(const gs_batch_options *opt, size_t n_sims, int submit);

#endif
