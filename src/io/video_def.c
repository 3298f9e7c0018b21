#include <stddef.h>

#include "granseg/video.h"

static const char *const codec_names[] = {"h264", "vp9", "av1", "ffv1", NULL};

gs_video_def gs_video_def_default(void)
{
    gs_video_def d = {0};
    d.codec = GS_CODEC_H264;
    /* crf 23 keeps every decoded frame of the paper look above 35 dB PSNR against the source,
       which tests/test_render_video.c asserts on tray frames (35.9 dB at 320x160, disks of 5
       to 8 px radius as in a full-size 1920 px frame). */
    d.crf = 23;
    /* "": x264 veryfast, libvpx cpu-used 5, svt-av1 preset 10 (src/render/README.md). */
    d.preset[0] = '\0';
    d.fps = 25.0;
    d.queue = 8;
    return d;
}

#define V(...) GS_PARAM("video", gs_video_def, __VA_ARGS__)
const gs_param gs_video_params[] = {
    V("codec", GS_PARAM_CHOICE, codec, 1, 0, codec_names,
      "h264 (mp4), vp9 (webm), av1 (webm), "
      "ffv1 (mkv, lossless)"),
    V("crf", GS_PARAM_INT, crf, 0, 63, NULL,
      "constant rate factor, lower is better (23: decoded frames above 35 dB PSNR)"),
    V("preset", GS_PARAM_STRING, preset, 1, 0, NULL,
      "x264 preset (ultrafast..veryslow) or svt-av1 preset 0..13; empty: codec default"),
    V("fps", GS_PARAM_DOUBLE, fps, 1, 240, NULL, "playback frame rate [1/s]"),
    V("queue", GS_PARAM_INT, queue, 1, 256, NULL, "frames the encoder thread may lag behind"),
};
#undef V
const size_t gs_video_param_count = sizeof gs_video_params / sizeof gs_video_params[0];

const char *gs_video_extension(int codec)
{
    switch (codec) {
    case GS_CODEC_VP9:
    case GS_CODEC_AV1:
        return "webm";
    case GS_CODEC_FFV1:
        return "mkv";
    default:
        return "mp4";
    }
}
