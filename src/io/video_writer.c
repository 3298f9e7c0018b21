#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "granseg/path.h"
#include "granseg/video.h"
#include "io/video_queue.h"

struct gs_video {
    gs_video_encoder *enc;
    char path[4096], part[4100];
    gs_frame_queue queue;
    pthread_t thread;
    pthread_mutex_t error_mutex;
    gs_status error;
    char message[512];
    int joined; /* the encoder thread has ended: the encoder is the caller's */
};

static void record(gs_video *v, gs_status s)
{
    pthread_mutex_lock(&v->error_mutex);
    if (!v->error) {
        v->error = s;
        snprintf(v->message, sizeof v->message, "%s", gs_last_error());
    }
    pthread_mutex_unlock(&v->error_mutex);
}

static void *encoder_thread(void *arg)
{
    gs_video *v = arg;
    gs_image *img;
    while ((img = gs_frame_queue_front(&v->queue))) {
        gs_status s = gs_video_encoder_write(v->enc, img);
        gs_frame_queue_pop(&v->queue);
        if (s) {
            record(v, s);
            gs_frame_queue_close(&v->queue, 1);
        }
    }
    return NULL;
}

gs_status gs_video_open(const char *path, const gs_video_def *def, int width, int height,
                        gs_video **out)
{
    *out = NULL;
    /* a preset the encoder would refuse with only "Invalid argument" is named here */
    gs_status checked = gs_video_def_check(def);
    if (checked)
        return checked;
    gs_video *v = calloc(1, sizeof *v);
    if (!v)
        return gs_error(GS_ERR_NOMEM, "video writer");
    if (gs_path_format(v->path, sizeof v->path, "%s", path) ||
        gs_path_format(v->part, sizeof v->part, "%s.part", path)) {
        free(v);
        return gs_error(GS_ERR_INVALID, "path too long: %s", path);
    }
    gs_status s = gs_video_encoder_open(v->part, def, width, height, &v->enc);
    if (!s)
        s = gs_frame_queue_init(&v->queue, def->queue > 0 ? (size_t)def->queue : 1);
    if (s) {
        gs_video_encoder_close(v->enc);
        unlink(v->part);
        free(v);
        return s;
    }
    pthread_mutex_init(&v->error_mutex, NULL);
    if (pthread_create(&v->thread, NULL, encoder_thread, v) != 0) {
        gs_frame_queue_destroy(&v->queue);
        gs_video_encoder_close(v->enc);
        unlink(v->part);
        free(v);
        return gs_error(GS_ERR_UNAVAILABLE, "cannot start the encoder thread");
    }
    *out = v;
    return GS_OK;
}

static gs_status thread_error(gs_video *v)
{
    pthread_mutex_lock(&v->error_mutex);
    gs_status s = v->error;
    if (s)
        gs_error(s, "%s", v->message);
    pthread_mutex_unlock(&v->error_mutex);
    return s;
}

gs_status gs_video_push(gs_video *v, const gs_image *img)
{
    gs_status s = thread_error(v);
    return s ? s : gs_frame_queue_push(&v->queue, img);
}

gs_status gs_video_push_swap(gs_video *v, gs_image *img)
{
    gs_status s = thread_error(v);
    if (!s)
        gs_frame_queue_push_swap(&v->queue, img);
    return s;
}

/* Ends the encoder thread once: after the frames still queued (`drop` 0) or the one it is
   encoding (`drop` 1). */
static void end_thread(gs_video *v, int drop)
{
    if (v->joined)
        return;
    gs_frame_queue_close(&v->queue, drop);
    pthread_join(v->thread, NULL);
    v->joined = 1;
}

static gs_status finish(gs_video *v, int drop, int keep)
{
    if (!v)
        return GS_OK;
    end_thread(v, drop);
    gs_status s = thread_error(v);
    /* Even after an encoding error the trailer is written: what was encoded still plays. */
    gs_status c = gs_video_encoder_close(v->enc);
    if (!s)
        s = c;
    if (!keep)
        unlink(v->part);
    else if (!c && rename(v->part, v->path) != 0 && !s)
        s = gs_error(GS_ERR_IO, "cannot rename %s to %s: %s", v->part, v->path, strerror(errno));
    gs_frame_queue_destroy(&v->queue);
    pthread_mutex_destroy(&v->error_mutex);
    free(v);
    return s;
}

static gs_status sync_part(const gs_video *v)
{
    gs_status s = GS_OK;
    int fd = open(v->part, O_RDONLY | O_CLOEXEC);
    if (fd < 0 || fsync(fd) != 0)
        s = gs_error(GS_ERR_IO, "cannot write %s: %s", v->part, strerror(errno));
    if (fd >= 0)
        close(fd);
    return s;
}

gs_status gs_video_checkpoint(gs_video *v, uint64_t *bytes)
{
    *bytes = 0;
    /* the worker is idle once the queue is empty: the encoder is ours until the next push */
    if (!v->joined && !gs_frame_queue_wait_empty(&v->queue) && !thread_error(v))
        return gs_error(GS_ERR_IO, "%s: the encoder stopped", v->part);
    gs_status s = thread_error(v);
    if (!s)
        s = gs_video_encoder_checkpoint(v->enc, INFINITY, bytes);
    return s ? s : sync_part(v);
}

gs_status gs_video_stop(gs_video *v, uint64_t *bytes)
{
    *bytes = 0;
    /* the frames still queued would each take the encoder's time per frame (half a second for
       VP9 at 960 x 480 on two busy cores): they are dropped */
    end_thread(v, 1);
    gs_status s = thread_error(v);
    if (!s)
        s = gs_video_encoder_checkpoint(v->enc, GS_VIDEO_STOP_DRAIN_SECONDS, bytes);
    return s ? s : sync_part(v);
}

gs_status gs_video_close(gs_video *v)
{
    return finish(v, 0, 1);
}

gs_status gs_video_abort(gs_video *v)
{
    return finish(v, 1, 1);
}

void gs_video_discard(gs_video *v)
{
    finish(v, 1, 0);
}
