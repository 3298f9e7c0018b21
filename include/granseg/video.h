/// Encoded movies with libavcodec/libavformat/libswscale: the `[video]` preset section, a
/// synchronous encoder, and the threaded writer that the frame sink uses (encoder on its own
/// thread behind a bounded queue).
#ifndef GRANSEG_VIDEO_H
#define GRANSEG_VIDEO_H

#include <stddef.h>
#include <stdint.h>

#include "granseg/image.h"
#include "granseg/params.h"
#include "granseg/status.h"

typedef enum gs_video_codec {
    GS_CODEC_H264 = 0, ///< libx264 in fragmented MP4 (a fragment at every key frame), yuv420p
    GS_CODEC_VP9,      ///< libvpx-vp9 in WebM, yuv420p
    GS_CODEC_AV1,      ///< libsvtav1 in WebM, yuv420p
    GS_CODEC_FFV1,     ///< lossless FFV1 in Matroska, BGR0
} gs_video_codec;

typedef struct gs_video_def {
    int codec;                        ///< gs_video_codec
    long crf;                         ///< constant rate factor (ignored by ffv1)
    char preset[GS_PARAM_STRING_MAX]; ///< x264 preset name, or svt-av1 preset number; "" default
    double fps;                       ///< playback frames per second
    long queue;                       ///< frames the encoder thread may lag behind
} gs_video_def;

gs_video_def gs_video_def_default(void);
extern const gs_param gs_video_params[];
extern const size_t gs_video_param_count;

/// Checks `video.preset` for the codec before a movie is opened: an x264 preset name for h264,
/// a libvpx cpu-used value -8..8 for vp9, an svt-av1 preset 0..13 for av1, anything for ffv1
/// (which has none), empty for the codec's default. GS_ERR_INVALID names the allowed values.
gs_status gs_video_def_check(const gs_video_def *def);

/// The movie's file extension for a codec: "mp4", "webm" or "mkv".
const char *gs_video_extension(int codec);

typedef struct gs_video_encoder gs_video_encoder;

/// Opens `path` (container from gs_video_extension(def->codec)) for width x height frames, both
/// even. Fails with GS_ERR_UNAVAILABLE naming the encoder when this FFmpeg lacks it.
gs_status gs_video_encoder_open(const char *path, const gs_video_def *def, int width, int height,
                                gs_video_encoder **out);

/// Converts one gs_image (BGRA) frame and encodes it; frame k is shown at k / fps seconds.
gs_status gs_video_encoder_write(gs_video_encoder *enc, const gs_image *img);

/// Flushes the encoder, writes the trailer (so the file plays) and frees (NULL is accepted).
gs_status gs_video_encoder_close(gs_video_encoder *enc);

/// Drains the encoder for at most `max_seconds` of wall time (INFINITY: all of it; the frames it
/// still holds after that are dropped, and VP9's look-ahead at once when the time is bounded:
/// libvpx encodes all of it in one call), ends the current MP4 fragment (Matroska/WebM cluster)
/// and flushes it to the file; the next frame goes on with a fresh encoder, opened with it. The
/// file's first `*bytes` bytes hold every frame written so far and stay as they are, so that a
/// kill after this loses nothing before it.
gs_status gs_video_encoder_checkpoint(gs_video_encoder *enc, double max_seconds, uint64_t *bytes);

typedef struct gs_video gs_video;

/// Starts the encoder thread writing `path`. The file is written as "path.part" and renamed
/// when it is finalised, so a file under `path` always plays.
gs_status gs_video_open(const char *path, const gs_video_def *def, int width, int height,
                        gs_video **out);

/// Queues a copy of `img`; blocks while def->queue frames wait. Returns the encoder thread's
/// first error, if any.
gs_status gs_video_push(gs_video *v, const gs_image *img);

/// Queues `img` itself instead of a copy, for a producer done with the frame: the pixels go to
/// the encoder thread and *img receives the storage of a frame already encoded (or none: the
/// next gs_image_resize allocates), to draw the next frame into. Blocks like gs_video_push.
gs_status gs_video_push_swap(gs_video *v, gs_image *img);

/// Encodes what is queued, finalises the file and frees (NULL is accepted).
gs_status gs_video_close(gs_video *v);

/// Waits for the queue to drain, then gs_video_encoder_checkpoint and fsync: `*bytes` of the
/// `.part` file are durable and hold every frame pushed so far.
gs_status gs_video_checkpoint(gs_video *v, uint64_t *bytes);

/// The longest a stop request's gs_video_stop drains the encoder [s].
#define GS_VIDEO_STOP_DRAIN_SECONDS 0.5

/// A checkpoint for a stop request, of bounded work: drops the frames still queued, drains the
/// encoder for at most GS_VIDEO_STOP_DRAIN_SECONDS (gs_video_encoder_checkpoint; what it holds
/// beyond is dropped), ends the fragment and fsyncs; `*bytes` as gs_video_checkpoint. The
/// writer takes no more frames; gs_video_abort then finalises the file.
gs_status gs_video_stop(gs_video *v, uint64_t *bytes);

/// The signal and error path: drops what is still queued, finalises the file with the frames
/// already encoded, and frees (NULL is accepted). Call it from normal code once the signal
/// handler has set a flag, never from the handler itself.
gs_status gs_video_abort(gs_video *v);

/// The error path: stops encoding and removes the unfinished file, so that no movie that looks
/// whole is left after a failure (NULL is accepted).
void gs_video_discard(gs_video *v);

#endif
