#include <stdlib.h>
#include <string.h>

#include "io/video_queue.h"

/* The pixel copies below stay outside gs_image_copy: that lives in the render area, which the
 * io library must not depend on. */
static gs_status copy_into(gs_image *dst, const gs_image *src)
{
    size_t need = (size_t)src->width * (size_t)src->height * 4;
    if (need > dst->capacity) {
        uint8_t *p = realloc(dst->pixels, need);
        if (!p)
            return gs_error(GS_ERR_NOMEM, "queued frame %dx%d", src->width, src->height);
        dst->pixels = p;
        dst->capacity = need;
    }
    dst->width = src->width;
    dst->height = src->height;
    memcpy(dst->pixels, src->pixels, need);
    return GS_OK;
}

gs_status gs_frame_queue_init(gs_frame_queue *q, size_t cap)
{
    memset(q, 0, sizeof *q);
    q->slots = calloc(cap ? cap : 1, sizeof *q->slots);
    if (!q->slots)
        return gs_error(GS_ERR_NOMEM, "frame queue");
    q->cap = cap ? cap : 1;
    pthread_mutex_init(&q->mutex, NULL);
    pthread_cond_init(&q->changed, NULL);
    return GS_OK;
}

/* A free slot for the producer (NULL once the worker is dropping), blocking while all are
 * taken. Only the producer touches a slot outside [head, head+count), so filling it needs no
 * lock. */
static gs_image *acquire(gs_frame_queue *q)
{
    pthread_mutex_lock(&q->mutex);
    while (q->count == q->cap && !q->dropping)
        pthread_cond_wait(&q->changed, &q->mutex);
    gs_image *slot = q->dropping ? NULL : &q->slots[(q->head + q->count) % q->cap];
    pthread_mutex_unlock(&q->mutex);
    return slot;
}

static void commit(gs_frame_queue *q)
{
    pthread_mutex_lock(&q->mutex);
    q->count++;
    pthread_cond_broadcast(&q->changed);
    pthread_mutex_unlock(&q->mutex);
}

gs_status gs_frame_queue_push(gs_frame_queue *q, const gs_image *img)
{
    gs_image *slot = acquire(q);
    if (!slot)
        return GS_OK;
    gs_status s = copy_into(slot, img);
    if (!s)
        commit(q);
    return s;
}

void gs_frame_queue_push_swap(gs_frame_queue *q, gs_image *img)
{
    gs_image *slot = acquire(q);
    if (!slot)
        return;
    gs_image spare = *slot;
    *slot = *img;
    *img = spare;
    commit(q);
}

gs_image *gs_frame_queue_front(gs_frame_queue *q)
{
    pthread_mutex_lock(&q->mutex);
    while (q->count == 0 && !q->closed && !q->dropping)
        pthread_cond_wait(&q->changed, &q->mutex);
    gs_image *img = (q->count && !q->dropping) ? &q->slots[q->head] : NULL;
    pthread_mutex_unlock(&q->mutex);
    return img;
}

void gs_frame_queue_pop(gs_frame_queue *q)
{
    pthread_mutex_lock(&q->mutex);
    q->head = (q->head + 1) % q->cap;
    q->count--;
    pthread_cond_broadcast(&q->changed);
    pthread_mutex_unlock(&q->mutex);
}

int gs_frame_queue_wait_empty(gs_frame_queue *q)
{
    pthread_mutex_lock(&q->mutex);
    while (q->count > 0 && !q->dropping)
        pthread_cond_wait(&q->changed, &q->mutex);
    int ok = !q->dropping;
    pthread_mutex_unlock(&q->mutex);
    return ok;
}

void gs_frame_queue_close(gs_frame_queue *q, int drop)
{
    pthread_mutex_lock(&q->mutex);
    q->closed = 1;
    if (drop)
        q->dropping = 1;
    pthread_cond_broadcast(&q->changed);
    pthread_mutex_unlock(&q->mutex);
}

void gs_frame_queue_destroy(gs_frame_queue *q)
{
    for (size_t i = 0; i < q->cap; i++)
        free(q->slots[i].pixels);
    free(q->slots);
    pthread_mutex_destroy(&q->mutex);
    pthread_cond_destroy(&q->changed);
    memset(q, 0, sizeof *q);
}
