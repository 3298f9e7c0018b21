/// Checkpoint files that prove themselves: a magic, a format version, named sections with their
/// sizes, and a CRC-32 (zlib) over every byte before it. A file that fails any of these checks is
/// refused before a single section is interpreted, so that a flipped bit or a cut file never
/// resumes a run into something else.
///
/// Layout (integers little-endian):
///
///     "GSCKPT\r\n"            8 bytes magic
///     version                 u32 (GS_CHECKPOINT_VERSION)
///     section count           u32 (at most GS_CHECKPOINT_MAX_SECTIONS)
///     per section:
///       name                  16 bytes, NUL-padded, [a-z_] only, distinct
///       size                  u64
///       data                  `size` bytes
///     crc32                   u32 over every byte above
#ifndef GRANSEG_CHECKPOINT_H
#define GRANSEG_CHECKPOINT_H

#include <stddef.h>
#include <stdint.h>

#include "granseg/status.h"

#define GS_CHECKPOINT_VERSION 1u
#define GS_CHECKPOINT_MAX_SECTIONS 16
#define GS_CHECKPOINT_NAME_MAX 16

/// One named section: its bytes are borrowed (from the caller when writing, from the file's
/// buffer when read).
typedef struct gs_checkpoint_section {
    char name[GS_CHECKPOINT_NAME_MAX + 1];
    const unsigned char *data;
    size_t size;
} gs_checkpoint_section;

/// A verified checkpoint: every section points into `bytes`.
typedef struct gs_checkpoint {
    unsigned char *bytes;
    size_t size;
    size_t n_sections;
    gs_checkpoint_section sections[GS_CHECKPOINT_MAX_SECTIONS];
} gs_checkpoint;

/// Writes the sections to `path` atomically (see atomic_file.h): the old checkpoint stays whole
/// until the new one is on disk. Errors name the file and the system's reason.
gs_status gs_checkpoint_write(const char *path, const gs_checkpoint_section *sections, size_t n);

/// Verifies `size` bytes (magic, version, sizes, CRC-32) and fills `out` with sections that
/// point into `data`; `what` names the file in messages. `out->bytes` stays NULL. GS_ERR_PARSE,
/// with the reason, for anything that is not a whole checkpoint of this version.
gs_status gs_checkpoint_parse(const char *what, const void *data, size_t size, gs_checkpoint *out);

/// Reads and verifies `path` (gs_checkpoint_parse) when it is a regular file of at most
/// `max_bytes` bytes (0: any size; see gs_fs_open_input): GS_ERR_IO when it cannot be read,
/// GS_ERR_INVALID, unread, for a FIFO, a device or a file over the limit.
gs_status gs_checkpoint_read(const char *path, uint64_t max_bytes, gs_checkpoint *out);

/// The section named `name`, or NULL.
const gs_checkpoint_section *gs_checkpoint_find(const gs_checkpoint *ck, const char *name);

/// Frees what gs_checkpoint_read allocated (a zeroed struct is accepted).
void gs_checkpoint_free(gs_checkpoint *ck);

#endif
