/* A fixed team of threads for the end of an epoch: the caller is member 0 and the others wait
   on a barrier between jobs. Barriers rather than a task queue: a job is a few stages that
   every member runs over its share of fixed blocks, and each stage must see the previous one
   finished everywhere. Waiting members sleep in the barrier (futex), so the serial event loop
   between epochs keeps its core. */
#include <pthread.h>
#include <stdlib.h>

#include "sim/engine.h"

/* A barrier whose size can shrink, so that a team can run with the threads it managed to
   start (pthread barriers have a fixed count). */
typedef struct barrier {
    pthread_mutex_t lock;
    pthread_cond_t wake;
    int size, arrived;
    unsigned generation;
} barrier;

static void barrier_init(barrier *b, int size)
{
    pthread_mutex_init(&b->lock, NULL);
    pthread_cond_init(&b->wake, NULL);
    b->size = size;
    b->arrived = 0;
    b->generation = 0;
}

static void barrier_destroy(barrier *b)
{
    pthread_mutex_destroy(&b->lock);
    pthread_cond_destroy(&b->wake);
}

static void barrier_wait(barrier *b)
{
    pthread_mutex_lock(&b->lock);
    unsigned gen = b->generation;
    if (++b->arrived >= b->size) {
        b->arrived = 0;
        b->generation++;
        pthread_cond_broadcast(&b->wake);
    } else {
        while (gen == b->generation)
            pthread_cond_wait(&b->wake, &b->lock);
    }
    pthread_mutex_unlock(&b->lock);
}

struct gs_workers {
    int members;
    pthread_t *threads;
    barrier start, stage, done;
    gs_work_fn fn;
    void *arg;
    int quit;
};

typedef struct member_arg {
    gs_workers *w;
    int member;
} member_arg;

static void *member_main(void *p)
{
    member_arg a = *(member_arg *)p;
    free(p);
    for (;;) {
        barrier_wait(&a.w->start);
        if (a.w->quit)
            return NULL;
        a.w->fn(a.w->arg, a.member, a.w->members);
        barrier_wait(&a.w->done);
    }
}

gs_status gs_workers_create(int members, gs_workers **out)
{
    *out = NULL;
    gs_workers *w = calloc(1, sizeof *w);
    int wanted = members < 1 ? 1 : members;
    if (w)
        w->threads = calloc((size_t)wanted, sizeof *w->threads);
    if (!w || !w->threads) {
        free(w);
        return gs_error(GS_ERR_NOMEM, "cannot allocate the worker threads");
    }
    barrier_init(&w->start, wanted);
    barrier_init(&w->stage, wanted);
    barrier_init(&w->done, wanted);
    w->members = 1;
    for (int m = 1; m < wanted; m++) {
        member_arg *a = malloc(sizeof *a);
        if (!a)
            break;
        a->w = w;
        a->member = m;
        if (pthread_create(&w->threads[m], NULL, member_main, a)) {
            free(a);
            break;
        }
        w->members++;
    }
    /* fewer threads than asked: the blocks are shared among those there are (the results do
       not depend on it); no thread has reached a barrier before the first job */
    barrier *all[] = {&w->start, &w->stage, &w->done};
    for (int k = 0; k < 3; k++) {
        pthread_mutex_lock(&all[k]->lock);
        all[k]->size = w->members;
        pthread_mutex_unlock(&all[k]->lock);
    }
    *out = w;
    return GS_OK;
}

void gs_workers_free(gs_workers *w)
{
    if (!w)
        return;
    w->quit = 1;
    barrier_wait(&w->start);
    for (int m = 1; m < w->members; m++)
        pthread_join(w->threads[m], NULL);
    barrier_destroy(&w->start);
    barrier_destroy(&w->stage);
    barrier_destroy(&w->done);
    free(w->threads);
    free(w);
}

int gs_workers_members(const gs_workers *w)
{
    return w ? w->members : 1;
}

/* Every member runs fn(arg, member, members); returns when all have finished. */
void gs_workers_run(gs_workers *w, gs_work_fn fn, void *arg)
{
    if (!w) {
        fn(arg, 0, 1);
        return;
    }
    w->fn = fn;
    w->arg = arg;
    barrier_wait(&w->start);
    fn(arg, 0, w->members);
    barrier_wait(&w->done);
}

/* Inside a job: waits until every member has reached this point. */
void gs_workers_sync(gs_workers *w)
{
    if (w)
        barrier_wait(&w->stage);
}
