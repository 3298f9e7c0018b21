/* Decoding for comparisons (granseg tradeoff's video knobs): the demux/decode loop of FFmpeg's
   doc/examples/demuxing_decoding.c, with the decoder drained after the last packet. */
#include "granseg/video_reader.h"

#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
#include <stdlib.h>

struct gs_video_reader {
    AVFormatContext *fmt;
    AVCodecContext *codec;
    AVPacket *packet;
    AVFrame *frame;
    struct SwsContext *sws;
    int sws_w, sws_h, sws_format;
    int stream;
    int draining; /* the file is read to its end and the decoder was sent the flush packet */
};

static gs_status av_fail(int err, const char *what, const char *path)
{
    char buf[AV_ERROR_MAX_STRING_SIZE];
    av_strerror(err, buf, sizeof buf);
    return gs_error(err == AVERROR(ENOMEM) ? GS_ERR_NOMEM : GS_ERR_IO, "%s: %s: %s", path, what,
                    buf);
}

void gs_video_reader_close(gs_video_reader *r)
{
    if (!r)
        return;
    sws_freeContext(r->sws);
    av_frame_free(&r->frame);
    av_packet_free(&r->packet);
    avcodec_free_context(&r->codec);
    avformat_close_input(&r->fmt);
    free(r);
}

gs_status gs_video_reader_open(const char *path, gs_video_reader **out)
{
    if (!path || !out)
        return gs_error(GS_ERR_INVALID, "video reader: no path or output");
    *out = NULL;
    gs_video_reader *r = calloc(1, sizeof *r);
    if (!r)
        return gs_error(GS_ERR_NOMEM, "video reader: cannot allocate");
    gs_status s = GS_OK;
    int err = avformat_open_input(&r->fmt, path, NULL, NULL);
    if (err < 0)
        s = av_fail(err, "cannot open", path);
    if (!s && (err = avformat_find_stream_info(r->fmt, NULL)) < 0)
        s = av_fail(err, "no stream information", path);
    const AVCodec *dec = NULL;
    if (!s && (r->stream = av_find_best_stream(r->fmt, AVMEDIA_TYPE_VIDEO, -1, -1, &dec, 0)) < 0)
        s = gs_error(GS_ERR_PARSE, "%s: no video stream FFmpeg can decode", path);
    if (!s && !(r->codec = avcodec_alloc_context3(dec)))
        s = gs_error(GS_ERR_NOMEM, "video reader: cannot allocate a decoder");
    if (!s &&
        (err = avcodec_parameters_to_context(r->codec, r->fmt->streams[r->stream]->codecpar)) < 0)
        s = av_fail(err, "decoder parameters", path);
    if (!s && (err = avcodec_open2(r->codec, dec, NULL)) < 0)
        s = av_fail(err, dec->name, path);
    if (!s && (!(r->packet = av_packet_alloc()) || !(r->frame = av_frame_alloc())))
        s = gs_error(GS_ERR_NOMEM, "video reader: cannot allocate a frame");
    if (s) {
        gs_video_reader_close(r);
        return s;
    }
    *out = r;
    return GS_OK;
}

static gs_status convert(gs_video_reader *r, gs_image *img)
{
    AVFrame *f = r->frame;
    if (!r->sws || r->sws_w != f->width || r->sws_h != f->height || r->sws_format != f->format) {
        sws_freeContext(r->sws);
        r->sws =
            sws_getContext(f->width, f->height, (enum AVPixelFormat)f->format, f->width, f->height,
                           AV_PIX_FMT_BGRA, SWS_BILINEAR | SWS_ACCURATE_RND, NULL, NULL, NULL);
        if (!r->sws)
            return gs_error(GS_ERR_UNAVAILABLE, "video reader: no swscale conversion %s -> BGRA",
                            av_get_pix_fmt_name((enum AVPixelFormat)f->format));
        /* the inverse of the encoder's BGRA -> yuv420p: BT.709, limited range */
        if (f->format == AV_PIX_FMT_YUV420P) {
            const int *coef = sws_getCoefficients(SWS_CS_ITU709);
            sws_setColorspaceDetails(r->sws, coef, 0, coef, 1, 0, 1 << 16, 1 << 16);
        }
        r->sws_w = f->width;
        r->sws_h = f->height;
        r->sws_format = f->format;
    }
    gs_status s = gs_image_resize(img, f->width, f->height);
    if (s)
        return s;
    uint8_t *dst[1] = {img->pixels};
    const int stride[1] = {4 * f->width};
    sws_scale(r->sws, (const uint8_t *const *)f->data, f->linesize, 0, f->height, dst, stride);
    return GS_OK;
}

gs_status gs_video_reader_next(gs_video_reader *r, gs_image *img, int *got)
{
    if (!r || !img || !got)
        return gs_error(GS_ERR_INVALID, "video reader: no reader, image or flag");
    *got = 0;
    for (;;) {
        int err = avcodec_receive_frame(r->codec, r->frame);
        if (err == 0) {
            gs_status s = convert(r, img);
            av_frame_unref(r->frame);
            *got = !s;
            return s;
        }
        if (err == AVERROR_EOF)
            return GS_OK;
        if (err != AVERROR(EAGAIN))
            return av_fail(err, "decoding", r->fmt->url);
        if (r->draining)
            return GS_OK;
        err = av_read_frame(r->fmt, r->packet);
        if (err == AVERROR_EOF) {
            r->draining = 1;
            err = avcodec_send_packet(r->codec, NULL);
        } else if (err < 0) {
            return av_fail(err, "reading", r->fmt->url);
        } else {
            if (r->packet->stream_index == r->stream)
                err = avcodec_send_packet(r->codec, r->packet);
            av_packet_unref(r->packet);
        }
        if (err < 0 && err != AVERROR_EOF)
            return av_fail(err, "sending a packet to the decoder", r->fmt->url);
    }
}

double gs_video_frame_mse(const gs_image *a, const gs_image *b)
{
    if (!a || !b || a->width != b->width || a->height != b->height || !a->pixels || !b->pixels)
        return -1;
    size_t n = (size_t)a->width * (size_t)a->height;
    double sum = 0;
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) {
            double d = (double)a->pixels[4 * i + c] - (double)b->pixels[4 * i + c];
            sum += d * d;
        }
    return n ? sum / (3.0 * (double)n) : 0;
}
