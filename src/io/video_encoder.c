#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "granseg/clock.h"
#include "granseg/video.h"

struct gs_video_encoder {
    AVFormatContext *fmt;
    AVCodecContext *codec;
    AVStream *stream;
    AVFrame *frame;
    AVPacket *packet;
    struct SwsContext *sws;
    int64_t next_pts;
    int header_written;
    int width, height;
    long segment_frames; /* frames sent to the open codec context since it was opened */
    char path[4096];     /* the file, for the messages */
    gs_video_def def;
};

static gs_status av_fail(int err, const char *what)
{
    char buf[AV_ERROR_MAX_STRING_SIZE];
    av_strerror(err, buf, sizeof buf);
    return gs_error(err == AVERROR(ENOMEM) ? GS_ERR_NOMEM : GS_ERR_IO, "%s: %s", what, buf);
}

/* A failure of the file's writing names the file: "cannot write the trailer of PATH: No space
   left on device". */
static gs_status file_fail(const gs_video_encoder *e, int err, const char *what)
{
    char buf[AV_ERROR_MAX_STRING_SIZE];
    av_strerror(err, buf, sizeof buf);
    return gs_error(err == AVERROR(ENOMEM) ? GS_ERR_NOMEM : GS_ERR_IO, "cannot %s %s: %s", what,
                    e->path, buf);
}

/* The muxer keeps the first write error in the file's context and may answer a later call
   with a consequence of it (AVERROR_EOF, "End of file"): the file's own error is the reason. */
static int file_error(const gs_video_encoder *e, int err)
{
    return e->fmt && e->fmt->pb && e->fmt->pb->error < 0 ? e->fmt->pb->error : err;
}

static const char *encoder_name(int codec)
{
    switch (codec) {
    case GS_CODEC_VP9:
        return "libvpx-vp9";
    case GS_CODEC_AV1:
        return "libsvtav1";
    case GS_CODEC_FFV1:
        return "ffv1";
    default:
        return "libx264";
    }
}

/* FFV1 stores BGR0 itself (a lossless file of what was drawn); the lossy codecs take yuv420p,
 * which every player decodes. */
static enum AVPixelFormat pixel_format(int codec)
{
    return codec == GS_CODEC_FFV1 ? AV_PIX_FMT_BGR0 : AV_PIX_FMT_YUV420P;
}

static void codec_options(const gs_video_def *def, AVDictionary **opts)
{
    char crf[32];
    snprintf(crf, sizeof crf, "%ld", def->crf);
    switch (def->codec) {
    case GS_CODEC_H264:
        av_dict_set(opts, "crf", crf, 0);
        av_dict_set(opts, "preset", def->preset[0] ? def->preset : "veryfast", 0);
        break;
    case GS_CODEC_VP9:
        /* Constant quality needs bit_rate 0 (set by the caller); cpu-used trades speed. */
        av_dict_set(opts, "crf", crf, 0);
        av_dict_set(opts, "deadline", "good", 0);
        av_dict_set(opts, "cpu-used", def->preset[0] ? def->preset : "5", 0);
        av_dict_set(opts, "row-mt", "1", 0);
        break;
    case GS_CODEC_AV1:
        av_dict_set(opts, "crf", crf, 0);
        av_dict_set(opts, "preset", def->preset[0] ? def->preset : "10", 0);
        break;
    default:
        break;
    }
}

/* A codec context opened for the definition; after a checkpoint has drained the last, the next
   frame opens a fresh one with the same settings, so that the stream's parameters stay
   valid. */
static gs_status open_codec(gs_video_encoder *e, const gs_video_def *def, int w, int h)
{
    const char *name = encoder_name(def->codec);
    const AVCodec *codec = avcodec_find_encoder_by_name(name);
    if (!codec)
        return gs_error(GS_ERR_UNAVAILABLE,
                        "FFmpeg encoder %s is not available (Debian: apt-get install "
                        "libavcodec-extra or libavcodec59 built with %s)",
                        name, name);
    e->codec = avcodec_alloc_context3(codec);
    if (!e->codec)
        return gs_error(GS_ERR_NOMEM, "codec context");
    AVCodecContext *c = e->codec;
    c->width = w;
    c->height = h;
    c->pix_fmt = pixel_format(def->codec);
    AVRational rate = av_d2q(def->fps, 100000);
    c->framerate = rate;
    c->time_base = av_inv_q(rate);
    c->gop_size = (int)(10 * def->fps); /* a key frame every 10 s keeps seeking cheap */
    c->bit_rate = 0;
    c->thread_count = 0;
    if (c->pix_fmt == AV_PIX_FMT_YUV420P) {
        c->colorspace = AVCOL_SPC_BT709;
        c->color_primaries = AVCOL_PRI_BT709;
        c->color_trc = AVCOL_TRC_BT709;
        c->color_range = AVCOL_RANGE_MPEG;
    }
    if (def->codec == GS_CODEC_FFV1)
        c->level = 3; /* slices, so the encoder can use threads */
    /* No B-frames: a checkpoint drains the encoder and opens a fresh one, whose first decoding
       time must not fall behind the last packet's (B-frames would put it frames back). */
    c->max_b_frames = 0;
    if (e->fmt->oformat->flags & AVFMT_GLOBALHEADER)
        c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    AVDictionary *opts = NULL;
    codec_options(def, &opts);
    int err = avcodec_open2(c, codec, &opts);
    const AVDictionaryEntry *left = av_dict_get(opts, "", NULL, AV_DICT_IGNORE_SUFFIX);
    if (!err && left)
        fprintf(stderr, "granseg: video: %s ignored option %s=%s\n", name, left->key, left->value);
    av_dict_free(&opts);
    if (err < 0) {
        char why[AV_ERROR_MAX_STRING_SIZE];
        av_strerror(err, why, sizeof why);
        return gs_error(err == AVERROR(ENOMEM) ? GS_ERR_NOMEM : GS_ERR_IO,
                        "cannot open the encoder %s for %s: %s", name, e->path, why);
    }
    return GS_OK;
}

/* The context that gives the stream its parameters is freed as soon as it has: every segment's
   context opens with the segment's first frame, so that none is ever freed without a frame.
   svt-av1 cannot free one that never had a frame (it waits for a packet forever, the end of
   the stream sent or not); its parameter context gets one blank frame and the end of the
   stream first, and nothing of it reaches the file. */
static void free_parameter_context(gs_video_encoder *e)
{
    if (e->codec && avcodec_is_open(e->codec) && e->def.codec == GS_CODEC_AV1 &&
        av_frame_make_writable(e->frame) >= 0) {
        for (int p = 0; p < 3; p++) {
            int rows = p ? (e->height + 1) / 2 : e->height;
            memset(e->frame->data[p], p ? 128 : 16, (size_t)e->frame->linesize[p] * rows);
        }
        e->frame->pts = 0;
        avcodec_send_frame(e->codec, e->frame);
        avcodec_send_frame(e->codec, NULL);
    }
    avcodec_free_context(&e->codec);
}

static gs_status setup_codec(gs_video_encoder *e, const gs_video_def *def, int w, int h)
{
    gs_status s = open_codec(e, def, w, h);
    AVCodecContext *c = e->codec;
    int err;
    e->frame = av_frame_alloc();
    e->packet = av_packet_alloc();
    if (!s && (!e->frame || !e->packet))
        s = gs_error(GS_ERR_NOMEM, "frame");
    if (!s) {
        e->frame->format = c->pix_fmt;
        e->frame->width = w;
        e->frame->height = h;
        if ((err = av_frame_get_buffer(e->frame, 0)) < 0)
            s = av_fail(err, "frame buffer");
    }
    if (!s && !(e->stream = avformat_new_stream(e->fmt, NULL)))
        s = gs_error(GS_ERR_NOMEM, "video stream");
    if (!s) {
        e->stream->time_base = c->time_base;
        e->stream->avg_frame_rate = c->framerate;
        if ((err = avcodec_parameters_from_context(e->stream->codecpar, c)) < 0)
            s = av_fail(err, "stream parameters");
    }
    enum AVPixelFormat pix_fmt = pixel_format(def->codec);
    free_parameter_context(e);
    if (s)
        return s;
    e->sws = sws_getContext(w, h, AV_PIX_FMT_BGRA, w, h, pix_fmt, SWS_BILINEAR | SWS_ACCURATE_RND,
                            NULL, NULL, NULL);
    if (!e->sws)
        return gs_error(GS_ERR_UNAVAILABLE, "no swscale conversion BGRA -> %s",
                        av_get_pix_fmt_name(pix_fmt));
    if (pix_fmt == AV_PIX_FMT_YUV420P) {
        const int *coef = sws_getCoefficients(SWS_CS_ITU709);
        sws_setColorspaceDetails(e->sws, coef, 1, coef, 0, 0, 1 << 16, 1 << 16);
    }
    return GS_OK;
}

gs_status gs_video_encoder_open(const char *path, const gs_video_def *def, int width, int height,
                                gs_video_encoder **out)
{
    *out = NULL;
    if (width <= 0 || height <= 0 || (width | height) & 1)
        return gs_error(GS_ERR_INVALID, "video size %dx%d must be even", width, height);
    if (!(def->fps > 0))
        return gs_error(GS_ERR_INVALID, "[video] fps %g", def->fps);
    /* x264 prints a page of statistics per file at the default level; keep warnings only,
     * unless the program chose a level itself. */
    if (av_log_get_level() == AV_LOG_INFO)
        av_log_set_level(AV_LOG_WARNING);
    gs_video_encoder *e = calloc(1, sizeof *e);
    if (!e)
        return gs_error(GS_ERR_NOMEM, "video encoder");
    e->def = *def;
    e->width = width;
    e->height = height;
    snprintf(e->path, sizeof e->path, "%s", path);
    const char *container = def->codec == GS_CODEC_FFV1   ? "matroska"
                            : def->codec == GS_CODEC_H264 ? "mp4"
                                                          : "webm";
    int err = avformat_alloc_output_context2(&e->fmt, NULL, container, path);
    gs_status s = err < 0 ? av_fail(err, container) : setup_codec(e, def, width, height);
    if (!s && (err = avio_open(&e->fmt->pb, path, AVIO_FLAG_WRITE)) < 0)
        s = file_fail(e, err, "create");
    if (!s) {
        AVDictionary *mux = NULL;
        /* Fragmented MP4: a fragment at every key frame and every checkpoint, so that a killed
           run keeps what was encoded (a plain MP4 is unreadable without its closing index). */
        if (def->codec == GS_CODEC_H264)
            av_dict_set(&mux, "movflags", "+frag_keyframe+empty_moov+default_base_moof", 0);
        err = avformat_write_header(e->fmt, &mux);
        av_dict_free(&mux);
        if (err < 0)
            s = file_fail(e, file_error(e, err), "write the header of");
        else
            e->header_written = 1;
    }
    if (s) {
        gs_video_encoder_close(e);
        return s;
    }
    *out = e;
    return GS_OK;
}

/* Drains every packet the encoder has ready; a NULL frame first flushes it, until `deadline`
   (gs_wall_seconds) when that is finite. */
static gs_status encode(gs_video_encoder *e, AVFrame *frame, double deadline)
{
    int err = avcodec_send_frame(e->codec, frame);
    if (err < 0)
        return file_fail(e, file_error(e, err), "encode a frame of");
    for (;;) {
        if (!frame && gs_wall_seconds() > deadline)
            return GS_OK;
        err = avcodec_receive_packet(e->codec, e->packet);
        if (err == AVERROR(EAGAIN) || err == AVERROR_EOF)
            return GS_OK;
        if (err < 0)
            return file_fail(e, err, "encode a frame of");
        av_packet_rescale_ts(e->packet, e->codec->time_base, e->stream->time_base);
        e->packet->stream_index = e->stream->index;
        err = av_interleaved_write_frame(e->fmt, e->packet);
        if (err < 0)
            return file_fail(e, file_error(e, err), "write to");
    }
}

/* Flushes the segment's codec context into the file, for at most `max_seconds`, and frees it
   with the frames it still holds. libvpx encodes all of its look-ahead (25 frames) in the one
   call that starts a flush, so a bounded drain does not start one: its look-ahead is dropped.
   Every segment's context has had a frame (it opens with it). */
static gs_status end_segment(gs_video_encoder *e, double max_seconds)
{
    gs_status s = GS_OK;
    if (e->codec && e->segment_frames > 0 && (isinf(max_seconds) || e->def.codec != GS_CODEC_VP9))
        s = encode(e, NULL, gs_wall_seconds() + max_seconds);
    avcodec_free_context(&e->codec);
    e->segment_frames = 0;
    return s;
}

gs_status gs_video_encoder_write(gs_video_encoder *e, const gs_image *img)
{
    if (img->width != e->width || img->height != e->height)
        return gs_error(GS_ERR_INVALID, "%s: frame %dx%d in a %dx%d video", e->path, img->width,
                        img->height, e->width, e->height);
    /* each segment's context opens with its first frame */
    gs_status s = e->codec ? GS_OK : open_codec(e, &e->def, e->width, e->height);
    if (s)
        return s;
    int err = av_frame_make_writable(e->frame);
    if (err < 0)
        return av_fail(err, "frame");
    const uint8_t *src[1] = {img->pixels};
    const int stride[1] = {img->width * 4};
    sws_scale(e->sws, src, stride, 0, img->height, e->frame->data, e->frame->linesize);
    e->frame->pts = e->next_pts++;
    e->segment_frames++;
    return encode(e, e->frame, INFINITY);
}

gs_status gs_video_encoder_checkpoint(gs_video_encoder *e, double max_seconds, uint64_t *bytes)
{
    *bytes = 0;
    gs_status s = end_segment(e, max_seconds);
    if (s)
        return s;
    /* a NULL packet ends the MP4 fragment or the Matroska cluster now */
    int err = av_write_frame(e->fmt, NULL);
    if (err < 0)
        return file_fail(e, file_error(e, err), "end a fragment of");
    avio_flush(e->fmt->pb);
    if (e->fmt->pb->error < 0)
        return file_fail(e, e->fmt->pb->error, "write to");
    int64_t at = avio_tell(e->fmt->pb);
    if (at < 0)
        return file_fail(e, (int)at, "find the size of");
    *bytes = (uint64_t)at;
    return GS_OK;
}

gs_status gs_video_encoder_close(gs_video_encoder *e)
{
    if (!e)
        return GS_OK;
    gs_status s = GS_OK;
    if (e->header_written) {
        s = end_segment(e, INFINITY);
        int err = av_write_trailer(e->fmt);
        if (!s && err < 0)
            s = file_fail(e, file_error(e, err), "write the trailer of");
    }
    if (e->fmt && e->fmt->pb) {
        int err = avio_closep(&e->fmt->pb);
        if (!s && err < 0)
            s = file_fail(e, err, "close");
    }
    avcodec_free_context(&e->codec);
    av_frame_free(&e->frame);
    av_packet_free(&e->packet);
    sws_freeContext(e->sws);
    avformat_free_context(e->fmt);
    free(e);
    return s;
}
