/// Extended-XYZ trajectories (OVITO and ASE read them as they are): one frame per sample,
/// Lattice, Time and Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1, z = 0,
/// numbers in %.17g so that doubles read back bit for bit. Species are the letters c and p.
#ifndef GRANSEG_TRAJECTORY_H
#define GRANSEG_TRAJECTORY_H

#include <stdint.h>
#include <stdio.h>

#include "granseg/snapshot.h"

typedef struct gs_traj_reader gs_traj_reader;

/// Opens `path` for reading frame by frame: a regular file of any length (GS_ERR_INVALID, unread,
/// for a FIFO or a device; gs_fs_open_input).
gs_status gs_traj_reader_open(const char *path, gs_traj_reader **out);

/// Reads the next frame into `frame` (radius and mass come from the per-species values given,
/// indexed by gs_species, unless the file carries radius/mass columns; either array may be
/// NULL when the file has that column). Needs Lattice (lx, ly from its 1st and 5th numbers)
/// and species and pos properties; velo is optional (zero when absent), Time defaults to 0,
/// other properties are skipped. Returns GS_OK with *got = 1 on a frame, *got = 0 at the end
/// of the file, GS_ERR_PARSE with "FILE:LINE: why" on a malformed frame.
gs_status gs_traj_reader_next(gs_traj_reader *reader, gs_frame *frame, const double radius[2],
                              const double mass[2], int *got);

/// Closes the reader (NULL is accepted).
void gs_traj_reader_close(gs_traj_reader *reader);

/// Appends one frame to an open stream (GS_ERR_IO when the stream fails, GS_ERR_INVALID for a
/// species outside gs_species).
gs_status gs_traj_write_frame(FILE *out, const gs_snapshot *snap);

/// A trajectory file that only ever ends on a whole frame: each frame is formatted in memory
/// and written with one positioned write; when that write fails (a full disk) the file is cut
/// back to the end of the previous frame, and the error names the file and the system's reason.
typedef struct gs_traj_writer gs_traj_writer;

/// Creates `path` (resume_at == UINT64_MAX) or reopens it and cuts it to `resume_at` bytes, a
/// value gs_traj_writer_offset returned (GS_ERR_INVALID when that is not a frame's end).
gs_status gs_traj_writer_open(const char *path, uint64_t resume_at, gs_traj_writer **out);

/// Appends one frame (see gs_traj_write_frame).
gs_status gs_traj_writer_frame(gs_traj_writer *w, const gs_snapshot *snap);

/// Bytes of whole frames written so far.
uint64_t gs_traj_writer_offset(const gs_traj_writer *w);

/// Makes the frames so far durable (fsync).
gs_status gs_traj_writer_sync(gs_traj_writer *w);

/// Closes and frees `w` (NULL is accepted).
gs_status gs_traj_writer_close(gs_traj_writer *w);

#endif
