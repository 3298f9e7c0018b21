/// PNG files through libpng's regular API, and PNG sequences written on worker threads.
#ifndef GRANSEG_PNG_WRITER_H
#define GRANSEG_PNG_WRITER_H

#include <stddef.h>

#include "granseg/image.h"

/// PNG compression, both through libpng's regular API with no row filter (filters enlarge
/// antialiased disk pictures and plots alike): fast is zlib level 1, the cheapest to write (for
/// frame sequences), small is zlib level 9, the smallest file.
typedef enum gs_png_compression { GS_PNG_FAST = 0, GS_PNG_SMALL } gs_png_compression;

/// Writes `img` (gs_image BGRA, opaque) as an 8-bit RGB PNG. The file appears complete or not at
/// all: it is written to "path.tmp.<pid>" and renamed. `compression` is gs_png_compression.
gs_status gs_png_write(const char *path, const gs_image *img, int compression);

/// Reads a PNG into `img` in gs_image layout (for tests and tools).
gs_status gs_png_read(const char *path, gs_image *img);

typedef struct gs_png_sequence gs_png_sequence;

/// Starts a sequence dir/frame_000000.png, dir/frame_000001.png, ... (dir is created). `queue`
/// frames may wait for the worker before gs_png_sequence_push blocks.
gs_status gs_png_sequence_open(const char *dir, int compression, size_t queue,
                               gs_png_sequence **out);

/// Copies `img` into the queue for the worker. Returns the first error the worker met.
gs_status gs_png_sequence_push(gs_png_sequence *seq, const gs_image *img);

/// Numbers the next frame `first` (a resumed run continues its sequence); before any push.
void gs_png_sequence_skip(gs_png_sequence *seq, size_t first);

/// Frames handed over so far.
size_t gs_png_sequence_count(const gs_png_sequence *seq);

/// Waits for the queued frames, stops the worker and frees the sequence (NULL is accepted).
/// Returns the first error the worker met.
gs_status gs_png_sequence_close(gs_png_sequence *seq);

#endif
