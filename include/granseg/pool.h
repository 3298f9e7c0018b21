/// The process pool of a study: each distinct simulation of a study (granseg/study.h) runs as a
/// `granseg ... --sim K` process of its own, a given number at a time, longest first, with a
/// progress line and an ETA. A simulation that crashes or is killed takes nothing else with it,
/// and the run store (granseg/store.h) keeps what is needed to resume it.
#ifndef GRANSEG_POOL_H
#define GRANSEG_POOL_H

#include <stddef.h>

#include "granseg/study.h"

/// How gs_pool_run runs a study's distinct simulations: each in a process of its own, as
/// `argv` followed by `--sim K --cores C --quiet` (C: its share of the cores), its output
/// appended to the store's ROOT/<key>/log.txt.
typedef struct gs_pool {
    const char *command; ///< "batch" or "paper": the messages' prefix; a batch names its
                         ///< members mNNN, a paper figNN/mNNN
    const char *store;   ///< the run store (absolute: the processes may start elsewhere)
    const char *exe;     ///< the granseg binary (/proc/self/exe)
    char *const *argv;   ///< argv[0] is exe
    size_t argc;
    const unsigned char *skip; ///< one flag per distinct simulation: not run (NULL: none)
    int jobs;                  ///< processes at once
    long cores; ///< the cores the processes share, jobs at a time (0: those this process may
                ///< run on); each is given cores / jobs, at least 1, for `method.threads = 0`
    int quiet;
    double host_factor; ///< the plan's calibration on this host (granseg/calibration.h; 0: 1):
                        ///< the ETA before any simulation has finished
} gs_pool;

/// Counts after gs_pool_run, in distinct simulations.
typedef struct gs_pool_report {
    size_t done, skipped, failed, interrupted;
    double cost_started; ///< the plan's cost of the simulations started [CPU s of one core,
                         ///< scaled by host_factor], a resumed one's rest only: what this call
                         ///< ran, not what it found
} gs_pool_report;

/// Runs every distinct simulation of `study` that the store has not completed, `jobs` at a
/// time, longest first by the plan. A progress line shows the simulations done, running and
/// failed and the ETA (gs_pool_eta). A failed simulation is reported with the members it
/// serves and the end of its log, and the others go on (GS_ERR_NUMERIC at the end when any
/// failed). SIGINT/SIGTERM (see gs_pool_request_stop) stop the processes, which checkpoint,
/// and return GS_ERR_INTERRUPTED; the next call resumes. Every stored definition that runs is
/// checked first (gs_store_claim).
gs_status gs_pool_run(const gs_study *study, const gs_pool *pool, gs_pool_report *report);

/// A task's place in a running pool, for the ETA.
typedef enum { GS_TASK_PENDING, GS_TASK_RUNNING, GS_TASK_FINISHED } gs_task_state;

/// Seconds until the pool ends: every unfinished task's plan cost (`cost`, CPU s of this host)
/// times `ratio` (what the finished tasks took against their estimates; 1 before any has finished),
/// less what a running one has had (`elapsed`), shared among `jobs` workers, and never less
/// than the longest running task's rest.
double gs_pool_eta(const double *cost, const gs_task_state *state, const double *elapsed, size_t n,
                   int jobs, double ratio);

/// Set from a signal handler: gs_pool_run stops its processes and returns, and a simulation
/// run in this process (gs_study_run_sim) checkpoints and stops.
void gs_pool_request_stop(void);

#endif
