#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "granseg/path.h"
#include "granseg/png_writer.h"
#include "io/video_queue.h"

/* Compressing a 1920x960 frame takes one core ~45 ms even at zlib level 1, so one worker
 * caps a sequence near 22 frames/s; two workers take alternate frames, each with its own
 * queue, so frame k always goes to worker k % 2 and names stay in order without locking. */
#define PNG_WORKERS 2

typedef struct png_worker {
    struct gs_png_sequence *seq;
    gs_frame_queue queue;
    pthread_t thread;
    size_t index; /* the number of this worker's next frame */
    int started;
} png_worker;

struct gs_png_sequence {
    char dir[3800];
    int compression;
    png_worker workers[PNG_WORKERS];
    size_t pushed;
    /* The worker's first failure, handed to the producer on its next call. */
    pthread_mutex_t error_mutex;
    gs_status error;
    char message[512];
};

static void stop_all(gs_png_sequence *seq, int drop)
{
    for (int w = 0; w < PNG_WORKERS; w++)
        if (seq->workers[w].started)
            gs_frame_queue_close(&seq->workers[w].queue, drop);
}

static void *worker(void *arg)
{
    png_worker *me = arg;
    gs_png_sequence *seq = me->seq;
    gs_image *img;
    while ((img = gs_frame_queue_front(&me->queue))) {
        char path[4096];
        gs_status s = gs_path_format(path, sizeof path, "%s/frame_%06zu.png", seq->dir, me->index);
        if (!s)
            s = gs_png_write(path, img, seq->compression);
        me->index += PNG_WORKERS;
        gs_frame_queue_pop(&me->queue);
        if (s) {
            pthread_mutex_lock(&seq->error_mutex);
            if (!seq->error) {
                seq->error = s;
                snprintf(seq->message, sizeof seq->message, "%s", gs_last_error());
            }
            pthread_mutex_unlock(&seq->error_mutex);
            /* A full disk stays full: stop instead of failing every frame. */
            stop_all(seq, 1);
        }
    }
    return NULL;
}

static gs_status make_dir(const char *dir)
{
    if (mkdir(dir, 0777) != 0 && errno != EEXIST)
        return gs_error(GS_ERR_IO, "cannot create %s: %s", dir, strerror(errno));
    return GS_OK;
}

gs_status gs_png_sequence_open(const char *dir, int compression, size_t queue,
                               gs_png_sequence **out)
{
    *out = NULL;
    if (strlen(dir) >= sizeof((gs_png_sequence *)0)->dir)
        return gs_error(GS_ERR_INVALID, "directory name too long: %s", dir);
    gs_status s = make_dir(dir);
    if (s)
        return s;
    gs_png_sequence *seq = calloc(1, sizeof *seq);
    if (!seq)
        return gs_error(GS_ERR_NOMEM, "PNG sequence");
    strcpy(seq->dir, dir);
    seq->compression = compression;
    pthread_mutex_init(&seq->error_mutex, NULL);
    /* The frames that may wait are shared out between the workers. */
    size_t per = queue / PNG_WORKERS > 0 ? queue / PNG_WORKERS : 1;
    for (int w = 0; w < PNG_WORKERS && !s; w++) {
        png_worker *pw = &seq->workers[w];
        pw->seq = seq;
        pw->index = (size_t)w;
        if ((s = gs_frame_queue_init(&pw->queue, per)))
            break;
        if (pthread_create(&pw->thread, NULL, worker, pw) != 0) {
            gs_frame_queue_destroy(&pw->queue);
            s = gs_error(GS_ERR_UNAVAILABLE, "cannot start a PNG worker thread");
            break;
        }
        pw->started = 1;
    }
    if (s) {
        /* keeps the message of s: close reports only worker errors, and none happened */
        gs_png_sequence_close(seq);
        return s;
    }
    *out = seq;
    return GS_OK;
}

static gs_status worker_error(gs_png_sequence *seq)
{
    pthread_mutex_lock(&seq->error_mutex);
    gs_status s = seq->error;
    if (s)
        gs_error(s, "%s", seq->message);
    pthread_mutex_unlock(&seq->error_mutex);
    return s;
}

gs_status gs_png_sequence_push(gs_png_sequence *seq, const gs_image *img)
{
    gs_status s = worker_error(seq);
    if (s)
        return s;
    s = gs_frame_queue_push(&seq->workers[seq->pushed % PNG_WORKERS].queue, img);
    if (!s)
        seq->pushed++;
    return s;
}

void gs_png_sequence_skip(gs_png_sequence *seq, size_t first)
{
    /* before any push, so the workers have read no index yet (the queue orders it) */
    seq->pushed = first;
    for (int w = 0; w < PNG_WORKERS; w++) {
        size_t k = first + (size_t)((PNG_WORKERS + w - (int)(first % PNG_WORKERS)) % PNG_WORKERS);
        seq->workers[w].index = k;
    }
}

size_t gs_png_sequence_count(const gs_png_sequence *seq)
{
    return seq->pushed;
}

gs_status gs_png_sequence_close(gs_png_sequence *seq)
{
    if (!seq)
        return GS_OK;
    stop_all(seq, 0);
    for (int w = 0; w < PNG_WORKERS; w++)
        if (seq->workers[w].started)
            pthread_join(seq->workers[w].thread, NULL);
    gs_status s = worker_error(seq);
    for (int w = 0; w < PNG_WORKERS; w++)
        if (seq->workers[w].started)
            gs_frame_queue_destroy(&seq->workers[w].queue);
    pthread_mutex_destroy(&seq->error_mutex);
    free(seq);
    return s;
}
