/// Small file-system helpers for the sinks.
#ifndef GRANSEG_FS_UTIL_H
#define GRANSEG_FS_UTIL_H

#include "granseg/status.h"

/// Creates `path` and any missing parents (like mkdir -p); an existing directory is fine.
/// GS_ERR_IO names the component that failed.
gs_status gs_fs_mkdir_p(const char *path);

/// An exclusive hold on a directory: one writer per run directory. The lock is flock(2) on
/// `DIR/.granseg.lock`, which holds the holder's process id; the kernel releases it when the
/// process ends, however it ends, so that no stale lock outlives a SIGKILL.
typedef struct gs_dir_lock gs_dir_lock;

/// Takes the lock of `dir` (which must exist) without waiting. GS_ERR_UNAVAILABLE,
/// "DIR is in use by process N", when another process holds it.
gs_status gs_dir_lock_take(const char *dir, gs_dir_lock **out);

/// Releases the lock (NULL is accepted).
void gs_dir_lock_release(gs_dir_lock *lock);

/// Removes the temporaries (`NAME.tmp.<pid>`, see atomic_file.h) that a killed process left in
/// `dir`.
/// Call it with the directory's lock held: no live writer owns them then.
void gs_fs_remove_stale(const char *dir);

/// Removes `path` and, when it is a directory, everything below it. A missing path is fine.
gs_status gs_fs_remove_tree(const char *path);

#endif
