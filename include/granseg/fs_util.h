/// Small file-system helpers for the sinks.
#ifndef GRANSEG_FS_UTIL_H
#define GRANSEG_FS_UTIL_H

#include <stdint.h>
#include <stdio.h>

#include "granseg/status.h"

/// The most bytes an INI file (a preset, a base, a run's params.ini) may hold: far beyond any
/// preset, and small enough that a device or a runaway file is refused before it is read.
#define GS_FS_INI_MAX_BYTES (16u * 1024 * 1024)

/// Opens `path` for reading only when it is a regular file of at most `max_bytes` bytes (0: of
/// any size). A FIFO would block the reader for ever and a device such as /dev/zero feed it
/// without end, so anything but a regular file is refused unread; the open itself does not wait
/// on a FIFO (O_NONBLOCK, cleared once fstat has shown a regular file). `what` names the kind of
/// file in messages ("preset", "checkpoint"; NULL: none): GS_ERR_IO "cannot open WHAT PATH:
/// REASON" when the system refuses or PATH is a directory ("Is a directory"), GS_ERR_INVALID
/// "cannot open WHAT PATH: a FIFO, not a regular file" (a device, a socket) or "...: N bytes,
/// more than the M a WHAT may hold". `size` (NULL: not wanted) receives the file's size.
gs_status gs_fs_open_input(const char *path, const char *what, uint64_t max_bytes, FILE **out,
                           uint64_t *size);

/// Creates `path` and any missing parents (like mkdir -p); an existing directory is fine.
/// GS_ERR_IO names the component that failed.
gs_status gs_fs_mkdir_p(const char *path);

/// Removes `path` and everything under it, without following symbolic links (a link is removed,
/// not what it points to); a missing path is fine. For directories a command derives and owns,
/// never for the user's. GS_ERR_IO names the entry that could not be removed.
gs_status gs_fs_remove_tree(const char *path);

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
/// `dir`, those whose NAME `owned` accepts (NULL: every NAME), so that a file of the user's that
/// merely looks like a temporary stays. Call it with the directory's lock held: no live writer
/// owns them then.
void gs_fs_remove_stale(const char *dir, int (*owned)(const char *name));

/// Whether `name` is `NAME.tmp.<digits>`, a temporary of gs_atomic_open; with `base` (NULL: not
/// wanted), NAME is copied there (truncated to `size`).
int gs_fs_is_temporary(const char *name, char *base, size_t size);

#endif
