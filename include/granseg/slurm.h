/// Slurm: a study as a job array (task k runs distinct simulation k in the run store with the
/// study's own command line and `--sim k`, which resumes what a preempted task left with
/// checkpoints) plus one job that waits for the whole array (afterany: simulations that failed
/// are reported, not waited on) and draws the study from the store.
#ifndef GRANSEG_SLURM_H
#define GRANSEG_SLURM_H

#include <stddef.h>

#include "granseg/status.h"

/// The two scripts of a study and how they are submitted.
typedef struct gs_slurm_job {
    const char *command;      ///< "batch" or "paper": job names, comments and messages
    const char *dir;          ///< where the scripts and the jobs' logs go (absolute)
    const char *array_script; ///< the array's file name in dir ("batch.sbatch")
    const char *after_script; ///< the follow-up's file name in dir ("aggregate.sbatch")
    const char *after_name;   ///< the follow-up's name ("collect", "draw")
    const char *after_option; ///< what the follow-up adds to the command line ("--collect")
    char *const *argv;        ///< the study's command line, absolute paths; argv[0] the binary
    size_t argc;
    size_t n_tasks; ///< distinct simulations: the array's size
    int submit;     ///< also submit both with sbatch, the follow-up after the array
    int quiet;
} gs_slurm_job;

/// Writes dir/array_script (one array task per distinct simulation, one CPU each
/// (`--cpus-per-task=1`): `argv --sim K --quiet`)
/// and dir/after_script (`argv after_option --quiet`), each whole and executable or absent;
/// with `submit`, submits both, the second dependent on the first (afterany), and writes the
/// job ids to dir/slurm_jobs.txt as "array ID" and "<after_name> ID" lines.
gs_status gs_slurm_write(const gs_slurm_job *job);

#endif
