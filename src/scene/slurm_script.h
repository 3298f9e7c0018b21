/* What the two Slurm writers share (granseg batch --slurm and granseg paper --slurm):
   quoting for sh, closing a script whole, and submitting with sbatch. */
#ifndef GS_SCENE_SLURM_SCRIPT_H
#define GS_SCENE_SLURM_SCRIPT_H

#include <stddef.h>
#include <stdio.h>

#include "granseg/atomic_file.h"
#include "granseg/status.h"

/// Writes `w` as one sh word in single quotes.
void gs_slurm_put_quoted(FILE *out, const char *w);

/// Commits a script written through `f` and makes it executable; on a write error nothing is
/// left at `path`.
gs_status gs_slurm_script_commit(gs_atomic_file *f, const char *path);

/// Runs `cmd` (an `sbatch --parsable` line) and returns the job id it prints in `id`.
gs_status gs_slurm_submit(const char *cmd, char *id, size_t size);

/// Submits `array`, then `after` to run once the whole array has ended, and writes both job ids
/// to dir/slurm_jobs.txt as "array ID" and "<after_name> ID" lines.
gs_status gs_slurm_submit_pair(const char *dir, const char *array, const char *after,
                               const char *after_name, char *array_id, char *after_id, size_t size);

#endif
