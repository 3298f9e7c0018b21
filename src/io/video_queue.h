/* Private to src/io: a bounded queue of image slots between a producer and one worker thread.
 * The producer copies into a free slot, or swaps its own image for the slot's storage
 * (blocking while all are taken); the worker processes the oldest slot in place and then
 * releases it, so no image is copied twice. */
#ifndef GRANSEG_IO_VIDEO_QUEUE_H
#define GRANSEG_IO_VIDEO_QUEUE_H

#include <pthread.h>
#include <stddef.h>

#include "granseg/image.h"

typedef struct gs_frame_queue {
    pthread_mutex_t mutex;
    pthread_cond_t changed;
    gs_image *slots;
    size_t cap, head, count;
    int closed;   /* no more pushes; the worker drains what is left */
    int dropping; /* the worker discards what is left */
} gs_frame_queue;

gs_status gs_frame_queue_init(gs_frame_queue *q, size_t cap);
/* Copies `img` in; blocks while full. Fails only on allocation. */
gs_status gs_frame_queue_push(gs_frame_queue *q, const gs_image *img);
/* Queues `img` itself, blocking while full: its pixels move into a free slot and *img gets
 * that slot's old storage (a frame already processed, or none), so nothing is copied. While
 * the worker is dropping, *img stays as it was. */
void gs_frame_queue_push_swap(gs_frame_queue *q, gs_image *img);
/* The oldest image, or NULL once closed and drained (or dropping). Blocks while empty. */
gs_image *gs_frame_queue_front(gs_frame_queue *q);
/* Releases the slot that gs_frame_queue_front returned. */
void gs_frame_queue_pop(gs_frame_queue *q);
/* Blocks until the worker has released every queued slot; 0 if it is dropping (it failed). */
int gs_frame_queue_wait_empty(gs_frame_queue *q);
/* No more pushes; `drop` makes the worker skip what is still queued. */
void gs_frame_queue_close(gs_frame_queue *q, int drop);
void gs_frame_queue_destroy(gs_frame_queue *q);

#endif
