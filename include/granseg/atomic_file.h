/// Files that appear whole or not at all: written to `path.tmp.<pid>`, flushed to disk, then
/// renamed over `path`. A crash leaves either the old file or the new one, never a mixture,
/// which is what checkpoints and params.ini need.
#ifndef GRANSEG_ATOMIC_FILE_H
#define GRANSEG_ATOMIC_FILE_H

#include <stddef.h>
#include <stdio.h>

#include "granseg/status.h"

typedef struct gs_atomic_file gs_atomic_file;

/// Creates `path.tmp.<pid>` for writing. The directory must exist.
gs_status gs_atomic_open(const char *path, gs_atomic_file **out);

/// The stream to write to; valid until commit or abort.
FILE *gs_atomic_stream(gs_atomic_file *file);

/// Flushes, fsyncs and renames the temporary over the target, then fsyncs the directory so
/// that the rename itself survives a crash. Frees `file` whatever happens; on failure (a
/// write error earlier included) the temporary is removed and the target is left as it was.
gs_status gs_atomic_commit(gs_atomic_file *file);

/// Closes and removes the temporary and frees `file` (NULL is accepted). The target is left
/// as it was.
void gs_atomic_abort(gs_atomic_file *file);

/// The temporary's name for `path`, `path.tmp.<pid>`, for a library that writes the file
/// itself (PLplot); gs_atomic_adopt then commits it.
gs_status gs_atomic_temp_name(const char *path, char *out, size_t size);

/// Commits a temporary that another writer filled and closed, as gs_atomic_commit does: fsyncs
/// it, renames it over `path` and fsyncs the directory; on failure the temporary is removed.
/// Whether its contents are whole is the caller's to check first.
gs_status gs_atomic_adopt(const char *tmp, const char *path);

/// Writes `size` bytes to `path` atomically.
gs_status gs_write_file_atomic(const char *path, const void *data, size_t size);

#endif
