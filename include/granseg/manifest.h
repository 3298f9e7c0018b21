/// Manifests: the size and SHA-256 digest of every file a finished directory holds, kept in one
/// marker file of that directory (the run store's `.done`), written atomically once the
/// directory's products are complete and checked against the files before any of them is
/// used, so that a file cut, edited or removed afterwards is never taken for the product.
///
/// The marker's text:
///
///     granseg manifest 1
///     NAME SIZE SHA256        one line per file, NAME relative to the directory, sorted
///     end COUNT SHA256        the digest of every line above: a cut or edited marker shows
///
/// The files listed are every regular file under the directory but the marker itself, the
/// directory lock (`.granseg.lock`), `checkpoint.bin` (a finished directory has none: one is
/// stale) and the atomic module's temporaries (`*.tmp.<pid>`).
#ifndef GRANSEG_MANIFEST_H
#define GRANSEG_MANIFEST_H

#include <limits.h>
#include <stddef.h>
#include <stdint.h>

#include "granseg/status.h"

typedef struct gs_manifest_entry {
    char *name;      ///< relative to the directory, '/' between levels
    uint64_t size;   ///< bytes
    char sha256[65]; ///< lower-case hexadecimal
} gs_manifest_entry;

/// What a directory's marker holds.
typedef enum gs_manifest_kind {
    GS_MANIFEST_NONE = 0, ///< no marker: the directory is not finished
    GS_MANIFEST_BARE,     ///< the marker without a manifest ("finished\n") of an older granseg
    GS_MANIFEST_FOUND,    ///< a manifest, read whole
} gs_manifest_kind;

typedef struct gs_manifest {
    gs_manifest_kind kind;
    gs_manifest_entry *entries; ///< sorted by name
    size_t n;
    char path[PATH_MAX]; ///< the marker's path, for messages
} gs_manifest;

/// Records the manifest of every file under `dir` in dir/`marker`, atomically.
gs_status gs_manifest_write(const char *dir, const char *marker);

/// Reads dir/`marker` into `m` (gs_manifest_free frees it): kind NONE when there is no marker,
/// BARE for the older marker. A marker that is neither that nor a whole manifest (cut, edited,
/// empty) is GS_ERR_PARSE naming it, `m` then of kind NONE.
gs_status gs_manifest_read(const char *dir, const char *marker, gs_manifest *m);

void gs_manifest_free(gs_manifest *m);

/// The entry of `name`, or NULL.
const gs_manifest_entry *gs_manifest_find(const gs_manifest *m, const char *name);

/// Checks every file of a found manifest against its size and digest. GS_ERR_INVALID names the
/// first one that is missing, not a regular file, of another size or of another digest, and
/// the marker that records it; with `bad` (one flag per entry, may be NULL) every entry is
/// checked and each that differs flagged.
gs_status gs_manifest_check(const char *dir, const gs_manifest *m, unsigned char *bad);

/// Copies dir/e->name to `to` (atomically; `to`'s directory must exist), checking its bytes as
/// they are copied: one that differs from its entry leaves `to` as it was (GS_ERR_INVALID
/// naming the file and the marker).
gs_status gs_manifest_copy(const char *dir, const gs_manifest *m, const gs_manifest_entry *e,
                           const char *to);

/// Reads dir/e->name whole into `*text` (malloc'ed, NUL-terminated, `*size` bytes), checked as
/// gs_manifest_copy checks it.
gs_status gs_manifest_load(const char *dir, const gs_manifest *m, const gs_manifest_entry *e,
                           char **text, size_t *size);

#endif
