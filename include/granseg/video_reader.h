/// Reading movies back (libavformat/libavcodec/libswscale): the frames of a file written by
/// gs_video_encoder, converted to the layout gs_video_encoder_write takes, so that a decoded
/// frame can be compared byte for byte with the image that was encoded.
#ifndef GRANSEG_VIDEO_READER_H
#define GRANSEG_VIDEO_READER_H

#include "granseg/image.h"
#include "granseg/status.h"

typedef struct gs_video_reader gs_video_reader;

/// Opens the best video stream of `path` with FFmpeg's decoder for it.
gs_status gs_video_reader_open(const char *path, gs_video_reader **out);

/// Decodes the next frame into `img` (resized to the frame); *got = 0 after the last one.
/// YUV frames are converted with the BT.709 limited-range matrix the encoder uses.
gs_status gs_video_reader_next(gs_video_reader *r, gs_image *img, int *got);

/// Closes the file and frees (NULL is accepted).
void gs_video_reader_close(gs_video_reader *r);

/// Mean square difference over the first three channels of two images of one size (0 .. 255^2),
/// or a negative value when their sizes differ.
double gs_video_frame_mse(const gs_image *a, const gs_image *b);

#endif
