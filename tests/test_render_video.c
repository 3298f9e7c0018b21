#include <gsl/gsl_errno.h>
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libswscale/swscale.h>
#include <math.h>
#include <setjmp.h>
#include <signal.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmocka.h>

#include "granseg/video.h"
#include "granseg/video_reader.h"
#include "test_render_util.h"

#define W 320
#define H 160
#define NFRAMES 12

static char dir[256];

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/gs_test_video_XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    return system(cmd);
}

/* Frames like the renderer's: disks in the default paper look, of 5 to 8 px radius as in a
   full-size 1920 px frame, moving a little each frame. */
static void render_frames(gs_image *frames, int n)
{
    gs_render_def d = test_def(0.032, 0.016, 10000.0), look = gs_render_def_default();
    strcpy(d.background, look.background);
    strcpy(d.c_colour, look.c_colour);
    strcpy(d.p_colour, look.p_colour);
    gs_renderer *r = NULL;
    if (gs_renderer_create(&d, 0.032, 0.016, &r))
        fail_msg("%s", gs_last_error());
    gs_frame f;
    test_frame(&f, 60, 0.032, 0.016);
    for (int k = 0; k < n; k++) {
        for (size_t i = 0; i < 60; i++)
            test_put(&f, i, 0.002 + 0.0005 * (double)(i % 12) * 4.5 + 1e-4 * k,
                     0.002 + 0.0024 * (double)(i / 12), (i % 3) ? 5.4e-4 : 7.5e-4,
                     (int)(i % 3 != 0));
        memset(&frames[k], 0, sizeof frames[k]);
        assert_int_equal(gs_renderer_draw(r, &f.snap, NULL, &frames[k]), GS_OK);
    }
    gs_renderer_free(r);
    gs_frame_free(&f);
}

typedef struct decoded {
    int frames, width, height;
    enum AVPixelFormat format;
    int pts_ok;      /* frame k at k / fps */
    double min_psnr; /* against `ref`, when given */
} decoded;

static double psnr(const uint8_t *a, const uint8_t *b, size_t npx)
{
    double se = 0;
    for (size_t i = 0; i < npx; i++)
        for (int c = 0; c < 3; c++) {
            double d = (double)a[4 * i + c] - b[4 * i + c];
            se += d * d;
        }
    double mse = se / (3.0 * (double)npx);
    return mse == 0 ? 99.0 : 10.0 * log10(255.0 * 255.0 / mse);
}

static decoded decode(const char *path, double fps, const gs_image *ref, int nref)
{
    decoded out = {0};
    out.pts_ok = 1;
    out.min_psnr = 99.0;
    AVFormatContext *fmt = NULL;
    assert_int_equal(avformat_open_input(&fmt, path, NULL, NULL), 0);
    assert_true(avformat_find_stream_info(fmt, NULL) >= 0);
    int si = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, NULL, 0);
    assert_true(si >= 0);
    AVStream *st = fmt->streams[si];
    const AVCodec *codec = avcodec_find_decoder(st->codecpar->codec_id);
    AVCodecContext *c = avcodec_alloc_context3(codec);
    avcodec_parameters_to_context(c, st->codecpar);
    assert_int_equal(avcodec_open2(c, codec, NULL), 0);
    AVPacket *pkt = av_packet_alloc();
    AVFrame *fr = av_frame_alloc();
    struct SwsContext *sws = NULL;
    uint8_t *rgb = NULL;
    int eof = 0;
    while (!eof) {
        int err = av_read_frame(fmt, pkt);
        if (err < 0) {
            eof = 1;
            avcodec_send_packet(c, NULL);
        } else {
            if (pkt->stream_index == si)
                avcodec_send_packet(c, pkt);
            av_packet_unref(pkt);
        }
        while (avcodec_receive_frame(c, fr) == 0) {
            int k = out.frames++;
            out.width = fr->width;
            out.height = fr->height;
            out.format = (enum AVPixelFormat)fr->format;
            double t = (double)fr->best_effort_timestamp * av_q2d(st->time_base);
            if (fabs(t - k / fps) > 0.5 / fps)
                out.pts_ok = 0;
            if (ref && k < nref) {
                if (!sws) {
                    sws = sws_getContext(fr->width, fr->height, fr->format, fr->width, fr->height,
                                         AV_PIX_FMT_BGRA, SWS_BILINEAR | SWS_ACCURATE_RND, NULL,
                                         NULL, NULL);
                    if (fr->format == AV_PIX_FMT_YUV420P) {
                        const int *coef = sws_getCoefficients(SWS_CS_ITU709);
                        sws_setColorspaceDetails(sws, coef, 0, coef, 1, 0, 1 << 16, 1 << 16);
                    }
                    rgb = malloc((size_t)fr->width * fr->height * 4);
                }
                uint8_t *dst[1] = {rgb};
                int stride[1] = {fr->width * 4};
                sws_scale(sws, (const uint8_t *const *)fr->data, fr->linesize, 0, fr->height, dst,
                          stride);
                double p = psnr(rgb, ref[k].pixels, (size_t)fr->width * fr->height);
                if (p < out.min_psnr)
                    out.min_psnr = p;
            }
        }
    }
    free(rgb);
    sws_freeContext(sws);
    av_frame_free(&fr);
    av_packet_free(&pkt);
    avcodec_free_context(&c);
    avformat_close_input(&fmt);
    return out;
}

static void encode_file(const char *path, const gs_video_def *v, gs_image *frames, int n)
{
    gs_video *vid = NULL;
    if (gs_video_open(path, v, W, H, &vid))
        fail_msg("%s", gs_last_error());
    for (int k = 0; k < n; k++)
        assert_int_equal(gs_video_push(vid, &frames[k]), GS_OK);
    assert_int_equal(gs_video_close(vid), GS_OK);
}

static void h264_at_default_crf_decodes_to_the_source(void **state)
{
    (void)state;
    gs_image frames[NFRAMES];
    render_frames(frames, NFRAMES);
    gs_video_def v = gs_video_def_default();
    char path[300];
    snprintf(path, sizeof path, "%s/movie.mp4", dir);
    encode_file(path, &v, frames, NFRAMES);
    char part[320];
    snprintf(part, sizeof part, "%s.part", path);
    assert_int_not_equal(access(part, F_OK), 0); /* renamed when finalised */
    decoded d = decode(path, v.fps, frames, NFRAMES);
    assert_int_equal(d.frames, NFRAMES);
    assert_int_equal(d.width, W);
    assert_int_equal(d.height, H);
    assert_int_equal(d.format, AV_PIX_FMT_YUV420P);
    assert_true(d.pts_ok);
    print_message("h264 crf %ld: min PSNR %.2f dB\n", (long)v.crf, d.min_psnr);
    assert_true(d.min_psnr > 35.0);
    for (int k = 0; k < NFRAMES; k++)
        gs_image_free(&frames[k]);
}

static void ffv1_is_lossless(void **state)
{
    (void)state;
    gs_image frames[4];
    render_frames(frames, 4);
    gs_video_def v = gs_video_def_default();
    v.codec = GS_CODEC_FFV1;
    char path[300];
    snprintf(path, sizeof path, "%s/movie.%s", dir, gs_video_extension(v.codec));
    encode_file(path, &v, frames, 4);
    decoded d = decode(path, v.fps, frames, 4);
    assert_int_equal(d.frames, 4);
    assert_true(d.pts_ok);
    assert_true(d.min_psnr >= 99.0);
    for (int k = 0; k < 4; k++)
        gs_image_free(&frames[k]);
}

/* gs_video_push_swap hands the frame itself to the encoder thread and gives back the storage
 * of a frame already encoded. The producer overwrites what it gets back at once, with a queue
 * of two, so a buffer handed back while still queued or being encoded would change a frame;
 * FFV1 is lossless, so every decoded frame must equal its source exactly. */
static void swapped_frames_reach_the_file_unchanged(void **state)
{
    (void)state;
    gs_image frames[NFRAMES];
    render_frames(frames, NFRAMES);
    gs_video_def v = gs_video_def_default();
    v.codec = GS_CODEC_FFV1;
    v.queue = 2;
    char path[300];
    snprintf(path, sizeof path, "%s/swapped.%s", dir, gs_video_extension(v.codec));
    gs_video *vid = NULL;
    if (gs_video_open(path, &v, W, H, &vid))
        fail_msg("%s", gs_last_error());
    gs_image work = {0};
    for (int k = 0; k < NFRAMES; k++) {
        assert_int_equal(gs_image_copy(&work, &frames[k]), GS_OK);
        uint8_t *given = work.pixels;
        assert_int_equal(gs_video_push_swap(vid, &work), GS_OK);
        assert_true(work.pixels != given);
        if (work.pixels) /* a spare: scribble over it as the next draw would */
            memset(work.pixels, 0x5a, work.capacity);
    }
    assert_int_equal(gs_video_close(vid), GS_OK);
    gs_image_free(&work);
    decoded d = decode(path, v.fps, frames, NFRAMES);
    assert_int_equal(d.frames, NFRAMES);
    assert_true(d.pts_ok);
    assert_true(d.min_psnr >= 99.0);
    for (int k = 0; k < NFRAMES; k++)
        gs_image_free(&frames[k]);
}

static void vp9_and_av1_write_playable_files(void **state)
{
    (void)state;
    gs_image frames[4];
    render_frames(frames, 4);
    const int codecs[2] = {GS_CODEC_VP9, GS_CODEC_AV1};
    for (int i = 0; i < 2; i++) {
        gs_video_def v = gs_video_def_default();
        v.codec = codecs[i];
        v.crf = 30;
        char path[300];
        snprintf(path, sizeof path, "%s/movie%d.%s", dir, i, gs_video_extension(v.codec));
        encode_file(path, &v, frames, 4);
        decoded d = decode(path, v.fps, frames, 4);
        assert_int_equal(d.frames, 4);
        assert_int_equal(d.format, AV_PIX_FMT_YUV420P);
        assert_true(d.pts_ok);
        assert_true(d.min_psnr > 30.0);
    }
    for (int k = 0; k < 4; k++)
        gs_image_free(&frames[k]);
}

static void odd_size_is_refused_by_the_encoder(void **state)
{
    (void)state;
    gs_video_def v = gs_video_def_default();
    gs_video *vid = NULL;
    char path[300];
    snprintf(path, sizeof path, "%s/odd.mp4", dir);
    assert_int_equal(gs_video_open(path, &v, 321, 160, &vid), GS_ERR_INVALID);
    assert_null(vid);
}

static volatile sig_atomic_t stop_requested;
static void on_term(int sig)
{
    (void)sig;
    stop_requested = 1;
}

/* The child encodes until SIGTERM, then does what the runner does on its signal path: abort
 * the video. SIGKILL cannot be caught; the guarantee is for SIGINT and SIGTERM. */
static void sigterm_mid_video_leaves_a_playable_file(void **state)
{
    (void)state;
    char path[300];
    snprintf(path, sizeof path, "%s/killed.mp4", dir);
    int ready[2];
    assert_int_equal(pipe(ready), 0);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        close(ready[0]);
        signal(SIGTERM, on_term);
        gs_video_def v = gs_video_def_default();
        gs_video *vid = NULL;
        if (gs_video_open(path, &v, W, H, &vid))
            _exit(3);
        gs_image img = {W, H, malloc((size_t)W * H * 4), (size_t)W * H * 4};
        for (long k = 0; !stop_requested && k < 100000; k++) {
            for (size_t i = 0; i < (size_t)W * H; i++) {
                size_t x = i % W, y = i / W;
                uint8_t v8 = (uint8_t)(((x + (size_t)k * 3) / 16 + y / 16) % 2 ? 200 : 40);
                img.pixels[4 * i] = img.pixels[4 * i + 1] = img.pixels[4 * i + 2] = v8;
                img.pixels[4 * i + 3] = 255;
            }
            if (gs_video_push(vid, &img))
                _exit(4);
            if (k == 20 && write(ready[1], "x", 1) != 1)
                _exit(5);
        }
        _exit(gs_video_abort(vid) == GS_OK && stop_requested ? 0 : 6);
    }
    close(ready[1]);
    char c;
    assert_int_equal(read(ready[0], &c, 1), 1);
    close(ready[0]);
    kill(pid, SIGTERM);
    int status = 0;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
    decoded d = decode(path, 25.0, NULL, 0);
    /* Frames still queued when the signal came are dropped: at most [video] queue of them. */
    assert_true(d.frames >= 21 - (int)gs_video_def_default().queue);
    assert_int_equal(d.width, W);
    assert_true(d.pts_ok);
}

/* A kill after a checkpoint keeps what was encoded: a child encodes 12 frames, checkpoints,
   encodes 9 more and is SIGKILLed before closing. Its .part, cut to the length the checkpoint
   reported, decodes to exactly the 12 frames at their times (and the first 12 frames match the
   source), for MP4 (H.264), WebM (VP9, AV1) and Matroska (FFV1). Frames after the checkpoint
   continue in the same file: the file closed normally after a checkpoint holds all 21. */
static void a_kill_after_a_checkpoint_keeps_its_frames(void **state)
{
    (void)state;
    gs_image frames[21];
    render_frames(frames, 21);
    const int codecs[] = {GS_CODEC_H264, GS_CODEC_VP9, GS_CODEC_AV1, GS_CODEC_FFV1};
    for (size_t c = 0; c < sizeof codecs / sizeof codecs[0]; c++) {
        gs_video_def v = gs_video_def_default();
        v.codec = codecs[c];
        char path[300], part[320];
        snprintf(path, sizeof path, "%s/killed.%s", dir, gs_video_extension(v.codec));
        snprintf(part, sizeof part, "%s.part", path);
        int fds[2];
        assert_int_equal(pipe(fds), 0);
        pid_t pid = fork();
        assert_true(pid >= 0);
        if (pid == 0) {
            gs_video *vid = NULL;
            uint64_t bytes = 0;
            if (gs_video_open(path, &v, W, H, &vid))
                _exit(2);
            for (int k = 0; k < 12; k++)
                if (gs_video_push(vid, &frames[k]))
                    _exit(3);
            if (gs_video_checkpoint(vid, &bytes))
                _exit(4);
            if (write(fds[1], &bytes, sizeof bytes) != (ssize_t)sizeof bytes)
                _exit(5);
            for (int k = 12; k < 21; k++)
                if (gs_video_push(vid, &frames[k]))
                    _exit(6);
            raise(SIGKILL);
        }
        close(fds[1]);
        uint64_t bytes = 0;
        assert_int_equal(read(fds[0], &bytes, sizeof bytes), (ssize_t)sizeof bytes);
        close(fds[0]);
        int status;
        waitpid(pid, &status, 0);
        assert_true(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
        assert_true(bytes > 0);
        assert_int_equal(truncate(part, (off_t)bytes), 0);
        decoded d = decode(part, v.fps, frames, 12);
        assert_int_equal(d.frames, 12);
        assert_true(d.pts_ok);
        assert_true(d.min_psnr > 35.0);
        unlink(part);
        /* the same with a normal close: the checkpoint's fresh encoder goes on in the file */
        gs_video *vid = NULL;
        assert_int_equal(gs_video_open(path, &v, W, H, &vid), GS_OK);
        for (int k = 0; k < 12; k++)
            assert_int_equal(gs_video_push(vid, &frames[k]), GS_OK);
        assert_int_equal(gs_video_checkpoint(vid, &bytes), GS_OK);
        for (int k = 12; k < 21; k++)
            assert_int_equal(gs_video_push(vid, &frames[k]), GS_OK);
        assert_int_equal(gs_video_close(vid), GS_OK);
        d = decode(path, v.fps, frames, 21);
        assert_int_equal(d.frames, 21);
        assert_true(d.pts_ok);
        assert_true(d.min_psnr > 35.0);
        unlink(path);
    }
    for (int k = 0; k < 21; k++)
        gs_image_free(&frames[k]);
}

/* A checkpoint ends the encoder's segment; the next one opens with the next frame. A close right
   after a checkpoint (as a stop request's abort does) and a close without any frame end at once
   for every codec (svt-av1 waits forever when a context that never had a frame is flushed), and
   the file decodes to the frames before the checkpoint. SIGALRM ends a hang. */
static void a_close_after_a_checkpoint_ends_for_every_codec(void **state)
{
    (void)state;
    gs_image frames[6];
    render_frames(frames, 6);
    const int codecs[] = {GS_CODEC_H264, GS_CODEC_VP9, GS_CODEC_AV1, GS_CODEC_FFV1};
    for (size_t c = 0; c < sizeof codecs / sizeof codecs[0]; c++) {
        gs_video_def v = gs_video_def_default();
        v.codec = codecs[c];
        char path[300];
        snprintf(path, sizeof path, "%s/closed.%s", dir, gs_video_extension(v.codec));
        alarm(60);
        gs_video *vid = NULL;
        uint64_t bytes = 0;
        assert_int_equal(gs_video_open(path, &v, W, H, &vid), GS_OK);
        for (int k = 0; k < 6; k++)
            assert_int_equal(gs_video_push(vid, &frames[k]), GS_OK);
        assert_int_equal(gs_video_checkpoint(vid, &bytes), GS_OK);
        assert_int_equal(gs_video_checkpoint(vid, &bytes), GS_OK); /* no frame between */
        assert_int_equal(gs_video_abort(vid), GS_OK);
        decoded d = decode(path, v.fps, frames, 6);
        assert_int_equal(d.frames, 6);
        assert_true(d.pts_ok);
        /* no frame at all */
        assert_int_equal(gs_video_open(path, &v, W, H, &vid), GS_OK);
        assert_int_equal(gs_video_close(vid), GS_OK);
        alarm(0);
        assert_int_equal(access(path, F_OK), 0);
        unlink(path);
    }
    for (int k = 0; k < 6; k++)
        gs_image_free(&frames[k]);
}

/* A stop request's checkpoint (gs_video_stop) drops what is queued and drains the encoder for
   a bounded time, VP9 not at all (libvpx would encode its 25 frames of look-ahead in one call):
   of 48 frames pushed the file keeps at least one, each at its time, VP9 at most 23; cut at the
   reported length it decodes to the same frames, and the writer then finalises. */
static void a_stop_drops_the_look_ahead(void **state)
{
    (void)state;
    gs_image frames[NFRAMES];
    render_frames(frames, NFRAMES);
    const int codecs[] = {GS_CODEC_H264, GS_CODEC_VP9, GS_CODEC_AV1, GS_CODEC_FFV1};
    for (size_t c = 0; c < sizeof codecs / sizeof codecs[0]; c++) {
        gs_video_def v = gs_video_def_default();
        v.codec = codecs[c];
        char path[300], part[320];
        snprintf(path, sizeof path, "%s/stopped.%s", dir, gs_video_extension(v.codec));
        snprintf(part, sizeof part, "%s.part", path);
        alarm(60);
        gs_video *vid = NULL;
        uint64_t bytes = 0;
        assert_int_equal(gs_video_open(path, &v, W, H, &vid), GS_OK);
        for (int k = 0; k < 48; k++)
            assert_int_equal(gs_video_push(vid, &frames[k % NFRAMES]), GS_OK);
        assert_int_equal(gs_video_stop(vid, &bytes), GS_OK);
        assert_true(bytes > 0);
        /* the writer takes no more frames, and says nothing of them */
        assert_int_equal(gs_video_push(vid, &frames[0]), GS_OK);
        struct stat st;
        assert_int_equal(stat(part, &st), 0);
        assert_int_equal((uint64_t)st.st_size, bytes);
        decoded cut = decode(part, v.fps, NULL, 0);
        assert_int_equal(gs_video_abort(vid), GS_OK);
        alarm(0);
        decoded d = decode(path, v.fps, NULL, 0);
        print_message("%s: %d of 48 frames kept after the stop\n", gs_video_extension(v.codec),
                      d.frames);
        assert_int_equal(d.frames, cut.frames);
        assert_true(d.frames >= 1);
        assert_true(d.frames <= (v.codec == GS_CODEC_VP9 ? 48 - 25 : 48));
        assert_true(d.pts_ok);
        unlink(path);
    }
    for (int k = 0; k < NFRAMES; k++)
        gs_image_free(&frames[k]);
}

/* `test_render_video --count-frames FILE` prints the frames FILE decodes to and their size, for
   the end-to-end scripts, which have no decoder of their own (no ffprobe on the machines). */
static int count_frames(const char *path)
{
    av_log_set_level(AV_LOG_ERROR);
    gs_video_reader *r = NULL;
    gs_image img = {0};
    int got = 1, n = 0;
    gs_status s = gs_video_reader_open(path, &r);
    while (!s && got) {
        s = gs_video_reader_next(r, &img, &got);
        n += !s && got;
    }
    gs_video_reader_close(r);
    if (s) {
        fprintf(stderr, "%s\n", gs_last_error());
        gs_image_free(&img);
        return 1;
    }
    printf("%d %dx%d\n", n, img.width, img.height);
    gs_image_free(&img);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "--count-frames") == 0)
        return count_frames(argv[2]);
    gsl_set_error_handler_off(); /* GSL statuses are checked, never an abort */
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(h264_at_default_crf_decodes_to_the_source),
        cmocka_unit_test(ffv1_is_lossless),
        cmocka_unit_test(swapped_frames_reach_the_file_unchanged),
        cmocka_unit_test(vp9_and_av1_write_playable_files),
        cmocka_unit_test(odd_size_is_refused_by_the_encoder),
        cmocka_unit_test(sigterm_mid_video_leaves_a_playable_file),
        cmocka_unit_test(a_kill_after_a_checkpoint_keeps_its_frames),
        cmocka_unit_test(a_close_after_a_checkpoint_ends_for_every_codec),
        cmocka_unit_test(a_stop_drops_the_look_ahead),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
