/* The event calendar: one entry per particle, in a bucketed queue over the epoch (after
   Smallenburg, "Efficient event-driven simulations of hard spheres", 2022).
   Every event lies in [0, horizon), the epoch, so the epoch is cut into equal buckets: an
   event in a later bucket is pushed on that bucket's list in O(1), and only the current
   bucket's few events live in a small binary heap. A binary heap over all events spent a
   quarter of the run sifting through a dozen levels of cache misses per event.
   The order of events is exactly the heap's (time, then the lower index): the bucket index
   floor(t / width) never decreases with t, so equal times share a bucket and earlier buckets
   hold only earlier times. Runs therefore repeat exactly, whatever the bucket count, which
   each rebuild sets from where its events lie. */
#include <math.h>
#include <stdlib.h>

#include "sim/engine.h"

#define IN_HEAP (-2)
#define ABSENT (-1)

static inline int earlier(gs_calendar_slot a, gs_calendar_slot b)
{
    return a.time < b.time || (a.time == b.time && a.particle < b.particle);
}

static inline void place(gs_calendar *cal, uint32_t slot, gs_calendar_slot entry)
{
    cal->heap[slot] = entry;
    cal->link[entry.particle].pos = (int32_t)slot;
}

static void sift_up(gs_calendar *cal, uint32_t slot)
{
    gs_calendar_slot e = cal->heap[slot];
    while (slot > 0) {
        uint32_t parent = (slot - 1) / 2;
        if (!earlier(e, cal->heap[parent]))
            break;
        place(cal, slot, cal->heap[parent]);
        slot = parent;
    }
    place(cal, slot, e);
}

static void sift_down(gs_calendar *cal, uint32_t slot)
{
    gs_calendar_slot e = cal->heap[slot];
    uint32_t size = cal->heap_size;
    for (;;) {
        uint32_t child = 2 * slot + 1;
        if (child >= size)
            break;
        if (child + 1 < size && earlier(cal->heap[child + 1], cal->heap[child]))
            child++;
        if (!earlier(cal->heap[child], e))
            break;
        place(cal, slot, cal->heap[child]);
        slot = child;
    }
    place(cal, slot, e);
}

static void heap_reposition(gs_calendar *cal, uint32_t slot)
{
    if (slot > 0 && earlier(cal->heap[slot], cal->heap[(slot - 1) / 2]))
        sift_up(cal, slot);
    else
        sift_down(cal, slot);
}

static void heap_push(gs_calendar *cal, double time, uint32_t i)
{
    cal->link[i].bucket = IN_HEAP;
    uint32_t slot = cal->heap_size++;
    place(cal, slot, (gs_calendar_slot){time, i});
    sift_up(cal, slot);
}

static void heap_remove(gs_calendar *cal, uint32_t i)
{
    uint32_t slot = (uint32_t)cal->link[i].pos;
    gs_calendar_slot last = cal->heap[--cal->heap_size];
    if (slot == cal->heap_size)
        return;
    place(cal, slot, last);
    heap_reposition(cal, slot);
}

static void list_push(gs_calendar *cal, uint32_t k, uint32_t i)
{
    int32_t first = cal->head[k];
    cal->link[i] = (gs_calendar_link){.next = first, .prev = -1, .bucket = (int32_t)k};
    if (first >= 0)
        cal->link[first].prev = (int32_t)i;
    cal->head[k] = (int32_t)i;
}

static void list_remove(gs_calendar *cal, uint32_t i)
{
    gs_calendar_link l = cal->link[i];
    if (l.prev >= 0)
        cal->link[l.prev].next = l.next;
    else
        cal->head[l.bucket] = l.next;
    if (l.next >= 0)
        cal->link[l.next].prev = l.prev;
}

static inline uint32_t bucket_of(const gs_calendar *cal, double t)
{
    return gs_calendar_bucket(cal, t);
}

static void insert(gs_calendar *cal, double time, uint32_t i)
{
    uint32_t k = bucket_of(cal, time);
    if (k == cal->current)
        heap_push(cal, time, i);
    else
        list_push(cal, k, i);
    cal->size++;
}

gs_status gs_calendar_init(gs_calendar *cal, size_t n)
{
    size_t m = n ? n : 1;
    /* Room for 32 buckets per particle; each rebuild uses as many as the events need. A pure
       hard-disk epoch spans some hundred collisions per particle while the calendar holds only
       the next one of each: with 4 per particle, 18 events share each current heap, and
       elastic disks run 4-11% slower. */
    uint32_t buckets = 16;
    while (buckets < 32 * m && buckets < (1u << 24))
        buckets *= 2;
    cal->buckets_max = buckets;
    cal->buckets = buckets;
    cal->heap = malloc(sizeof *cal->heap * m);
    cal->link = malloc(sizeof *cal->link * m);
    cal->head = malloc(sizeof *cal->head * buckets);
    if (!cal->heap || !cal->link || !cal->head)
        return gs_error(GS_ERR_NOMEM, "cannot allocate the event calendar");
    for (size_t i = 0; i < m; i++)
        cal->link[i] = (gs_calendar_link){.next = -1, .prev = -1, .bucket = ABSENT, .pos = -1};
    for (uint32_t k = 0; k < buckets; k++)
        cal->head[k] = -1;
    cal->n = n;
    cal->size = cal->heap_size = cal->current = 0;
    cal->inv_width = 0;
    return GS_OK;
}

void gs_calendar_free(gs_calendar *cal)
{
    free(cal->heap);
    free(cal->link);
    free(cal->head);
    cal->heap = NULL;
    cal->link = NULL;
    cal->head = NULL;
}

void gs_calendar_remove(gs_calendar *cal, const gs_event *ev, uint32_t i)
{
    (void)ev;
    int32_t b = cal->link[i].bucket;
    if (b == ABSENT)
        return;
    if (b == IN_HEAP)
        heap_remove(cal, i);
    else
        list_remove(cal, i);
    cal->link[i].bucket = ABSENT;
    cal->size--;
}

/* Call after changing ev[i]: inserts, moves or removes i (GS_EVENT_NONE leaves the calendar). */
void gs_calendar_set(gs_calendar *cal, const gs_event *ev, uint32_t i)
{
    if (ev[i].kind == GS_EVENT_NONE) {
        gs_calendar_remove(cal, ev, i);
        return;
    }
    double t = ev[i].time;
    if (cal->link[i].bucket == IN_HEAP && bucket_of(cal, t) == cal->current) {
        uint32_t slot = (uint32_t)cal->link[i].pos;
        cal->heap[slot].time = t;
        heap_reposition(cal, slot);
        return;
    }
    gs_calendar_remove(cal, ev, i);
    insert(cal, t, i);
}

/* The particle with the earliest event, or UINT32_MAX when none is left in the epoch. */
uint32_t gs_calendar_first(gs_calendar *cal, const gs_event *ev)
{
    while (cal->heap_size == 0) {
        if (cal->size == 0 || cal->current + 1 >= cal->buckets)
            return UINT32_MAX;
        cal->current++;
        int32_t i = cal->head[cal->current];
        cal->head[cal->current] = -1;
        /* a bucket's events become the heap; pushed one by one they are still few */
        while (i >= 0) {
            int32_t next = cal->link[i].next;
            heap_push(cal, ev[i].time, (uint32_t)i);
            i = next;
        }
    }
    return cal->heap[0].particle;
}

/* Up to two particles whose events may follow the first one, written to out: the heap's two
   below its top, or else the last one pushed on the next bucket within four that holds any.
   A guess for prefetching only; nothing depends on it. */
uint32_t gs_calendar_next_guess(const gs_calendar *cal, uint32_t out[2])
{
    uint32_t m = 0;
    for (uint32_t slot = 1; slot <= 2 && slot < cal->heap_size; slot++)
        out[m++] = cal->heap[slot].particle;
    for (uint32_t k = cal->current + 1; m == 0 && k < cal->buckets && k <= cal->current + 4; k++)
        if (cal->head[k] >= 0)
            out[m++] = (uint32_t)cal->head[k];
    return m;
}

/* Empties the calendar and spreads the epoch [0, horizon) over `buckets` buckets afresh. */
static void reset(gs_calendar *cal, double horizon, uint32_t buckets)
{
    uint32_t used = cal->buckets > buckets ? cal->buckets : buckets;
    for (uint32_t k = 0; k < used; k++)
        cal->head[k] = -1;
    for (size_t i = 0; i < cal->n; i++)
        cal->link[i].bucket = ABSENT;
    cal->buckets = buckets;
    cal->size = cal->heap_size = cal->current = 0;
    cal->inv_width = horizon > 0 && isfinite(horizon) ? (double)cal->buckets / horizon : 0;
}

/* A few buckets per event where the events are: they spread over the whole
   epoch after a sweep, but crowd its first tenth in a pure hard-disk epoch of several list
   lifetimes, where equal buckets over the epoch left a dozen events to each current heap. */
static uint32_t buckets_for(const gs_calendar *cal, double count, double mean_time, double horizon)
{
    double want = mean_time > 0 ? 2 * count * horizon / mean_time : (double)cal->buckets_max;
    uint32_t b = 16;
    while (b < want && b < cal->buckets_max)
        b *= 2;
    return b;
}

void gs_calendar_rebuild(gs_calendar *cal, const gs_event *ev, size_t n, double horizon)
{
    double count = 0, sum = 0;
    for (size_t i = 0; i < n; i++)
        if (ev[i].kind != GS_EVENT_NONE && ev[i].time < horizon) {
            count++;
            sum += ev[i].time;
        }
    reset(cal, horizon, buckets_for(cal, count, count > 0 ? sum / count : 0, horizon));
    /* in descending index order, so each bucket's list comes out ascending */
    for (size_t i = n; i-- > 0;)
        if (ev[i].kind != GS_EVENT_NONE && ev[i].time < horizon)
            insert(cal, ev[i].time, (uint32_t)i);
}

size_t gs_calendar_entries(const gs_calendar *cal, gs_calendar_slot *out)
{
    size_t count = 0;
    for (size_t i = 0; i < cal->n; i++)
        if (cal->link[i].bucket != ABSENT)
            out[count++] = (gs_calendar_slot){0, (uint32_t)i};
    return count;
}

int gs_calendar_restore(gs_calendar *cal, const gs_event *ev, const gs_calendar_slot *entries,
                        size_t count, double horizon, double now)
{
    /* any bucket count gives the same order; one per event is a fair guess */
    reset(cal, horizon, buckets_for(cal, (double)count, horizon / 2, horizon));
    /* the current bucket is the one of `now`, as when the checkpoint was written */
    cal->current = bucket_of(cal, now);
    for (size_t k = 0; k < count; k++) {
        uint32_t i = entries[k].particle;
        if (i >= cal->n || cal->link[i].bucket != ABSENT || ev[i].kind == GS_EVENT_NONE)
            return 0;
        insert(cal, ev[i].time, i);
    }
    return 1;
}
