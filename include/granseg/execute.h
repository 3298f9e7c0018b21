/// A study end to end, as `granseg batch` and `granseg paper` run it: the presets loaded and
/// their members merged (granseg/study.h), the directories and the workers' command line made
/// absolute, then one action: the missing simulations run in a process pool (granseg/pool.h)
/// and the figures drawn, or one simulation run here, or the Slurm scripts written
/// (granseg/slurm.h), or the figures drawn from what the store has.
#ifndef GRANSEG_EXECUTE_H
#define GRANSEG_EXECUTE_H

#include <stddef.h>

#include "granseg/status.h"

/// What a study command does.
typedef enum gs_study_action {
    GS_STUDY_RUN = 0, ///< run what the store lacks in a process pool, then draw
    GS_STUDY_SIM,     ///< run distinct simulation `index` in this process (a worker, an array task)
    GS_STUDY_MEMBER,  ///< batch: run member `index`'s simulation in this process, draw its members
    GS_STUDY_DRAW,    ///< draw from the store only (batch --collect, paper --draw)
    GS_STUDY_SLURM,   ///< write the Slurm scripts (and submit them, with `submit`)
    GS_STUDY_LIST,    ///< batch: print each member's directory and overrides on stdout
} gs_study_action;

/// A study command. A batch is the study of one preset drawn into out_dir as its figure; a
/// paper draws each preset into out_dir/figNN/ (or out_dir/<name>/).
typedef struct gs_study_request {
    const char *command;        ///< "batch" or "paper": the layout, and the messages' prefix
    const char *const *presets; ///< the preset files (a batch: one); NULL: found in presets_dir
    size_t n_presets;
    const char *presets_dir; ///< paper without preset files: its figNN_*.ini presets
    const char *figures;     ///< paper: which of those, "1,3-6" (NULL: every one)
    char *const *sets;       ///< --set overrides, applied to every member
    size_t n_sets;
    const char *store;   ///< the run store (NULL: output/runs)
    const char *out_dir; ///< NULL: output/<preset name> (batch), output/paper (paper)
    gs_study_action action;
    long index; ///< GS_STUDY_SIM and GS_STUDY_MEMBER: which one (0-based)
    int submit; ///< GS_STUDY_SLURM: also submit both scripts
    long jobs;  ///< processes at once (0: one per core this process may run on)
    /// the cores the simulations share: a member with `method.threads = 0` runs cores / jobs
    /// threads, at least 1 (0: the cores this process may run on)
    long cores;
    int quiet; ///< no progress lines and no closing message
} gs_study_request;

/// Runs a study command. `*bad_request` is set when the error lies in the request (a preset, an
/// override, a --figures list, an index out of range), which the CLI reports as a usage error.
/// A batch draws its figure from whatever finished even when a simulation failed, and returns
/// the pool's error after it. SIGINT/SIGTERM (gs_pool_request_stop) end in
/// GS_ERR_INTERRUPTED with every running simulation's checkpoints saved.
gs_status gs_study_execute(const gs_study_request *req, int *bad_request);

#endif
