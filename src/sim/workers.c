/* Helper threads for the end of an epoch. A job is a few stages of fixed blocks; every
   (stage, block) pair is a ticket, claimed by whichever thread comes first, the caller
   included, and a stage's tickets start only once the previous stage is done everywhere.
   Nobody waits for a thread that is not running: if the helper is descheduled (a busy machine,
   a batch on every core), the caller claims and runs the remaining tickets itself. Barriers
   made every epoch wait for the slowest thread to be scheduled, which on a loaded machine cost
   more than the second core gave.
   Which thread runs a block changes nothing in the results: each block draws from its own
   generator and writes only its own particles. */
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdlib.h>

#include "granseg/clock.h"
#include "sim/engine.h"

typedef struct job {
    gs_block_fn fn;
    void *arg;
    int blocks;
    uint64_t base, end; ///< the job's tickets
} job;

struct gs_workers {
    int helpers;
    pthread_t *threads;
    pthread_mutex_t lock;
    pthread_cond_t wake;
    _Atomic uint64_t posted;     ///< jobs posted (written under lock)
    _Atomic int quit;            ///< (written under lock)
    int sleepers;                ///< helpers waiting on `wake` (under lock)
    job current;                 ///< the latest job (under lock)
    _Atomic uint64_t next, done; ///< next unclaimed ticket, tickets finished
};

static void wait_for(_Atomic uint64_t *counter, uint64_t value)
{
    for (unsigned spins = 0; atomic_load_explicit(counter, memory_order_acquire) < value; spins++)
        if (spins > 64)
            sched_yield();
}

/* Claims and runs tickets of job j until none is left. */
static void run_tickets(gs_workers *w, job j)
{
    for (;;) {
        uint64_t n = atomic_load_explicit(&w->next, memory_order_relaxed);
        if (n < j.base || n >= j.end)
            return;
        if (!atomic_compare_exchange_weak_explicit(&w->next, &n, n + 1, memory_order_acq_rel,
                                                   memory_order_relaxed))
            continue;
        uint64_t k = n - j.base;
        int stage = (int)(k / (uint64_t)j.blocks), block = (int)(k % (uint64_t)j.blocks);
        wait_for(&w->done, j.base + (uint64_t)stage * (uint64_t)j.blocks);
        j.fn(j.arg, stage, block);
        atomic_fetch_add_explicit(&w->done, 1, memory_order_release);
    }
}

/* How long a helper keeps looking for the next job before it sleeps. Epochs end every
   millisecond or so; waking a sleeping thread took a tenth of that here (a virtual machine's
   idle core), more than the blocks it would then run, so a helper stays awake across the
   event loop between two sweeps, yielding its core to anything else that wants it. */
#define HELPER_SPIN_SECONDS 5e-3

static void *helper_main(void *p)
{
    gs_workers *w = p;
    uint64_t seen = 0;
    for (;;) {
        double start = gs_wall_seconds();
        for (unsigned spins = 0; atomic_load_explicit(&w->posted, memory_order_acquire) == seen &&
                                 !atomic_load_explicit(&w->quit, memory_order_relaxed);
             spins++) {
            sched_yield();
            if (spins % 64 == 63 && gs_wall_seconds() - start > HELPER_SPIN_SECONDS)
                break;
        }
        pthread_mutex_lock(&w->lock);
        while (!w->quit && w->posted == seen) {
            w->sleepers++;
            pthread_cond_wait(&w->wake, &w->lock);
            w->sleepers--;
        }
        int quit = w->quit;
        seen = w->posted;
        job j = w->current;
        pthread_mutex_unlock(&w->lock);
        if (quit)
            return NULL;
        run_tickets(w, j);
    }
}

gs_status gs_workers_create(int threads, gs_workers **out)
{
    *out = NULL;
    gs_workers *w = calloc(1, sizeof *w);
    int helpers = threads > 1 ? threads - 1 : 0;
    if (w)
        w->threads = calloc((size_t)(helpers ? helpers : 1), sizeof *w->threads);
    if (!w || !w->threads) {
        free(w);
        return gs_error(GS_ERR_NOMEM, "cannot allocate the worker threads");
    }
    pthread_mutex_init(&w->lock, NULL);
    pthread_cond_init(&w->wake, NULL);
    /* fewer helpers than asked is fine: the caller runs what nobody claims */
    for (int k = 0; k < helpers; k++) {
        if (pthread_create(&w->threads[k], NULL, helper_main, w))
            break;
        w->helpers++;
    }
    *out = w;
    return GS_OK;
}

void gs_workers_free(gs_workers *w)
{
    if (!w)
        return;
    pthread_mutex_lock(&w->lock);
    w->quit = 1;
    pthread_cond_broadcast(&w->wake);
    pthread_mutex_unlock(&w->lock);
    for (int k = 0; k < w->helpers; k++)
        pthread_join(w->threads[k], NULL);
    pthread_mutex_destroy(&w->lock);
    pthread_cond_destroy(&w->wake);
    free(w->threads);
    free(w);
}

/* Runs fn(arg, stage, block) for every stage < stages and block < blocks, stage by stage;
   returns when all have run. Without a team, in order on this thread. */
void gs_workers_run(gs_workers *w, int stages, int blocks, gs_block_fn fn, void *arg)
{
    if (!w || w->helpers == 0) {
        for (int s = 0; s < stages; s++)
            for (int b = 0; b < blocks; b++)
                fn(arg, s, b);
        return;
    }
    /* every earlier ticket is claimed and done, so `next` is where this job starts */
    uint64_t base = atomic_load_explicit(&w->next, memory_order_relaxed);
    job j = {fn, arg, blocks, base, base + (uint64_t)stages * (uint64_t)blocks};
    pthread_mutex_lock(&w->lock);
    w->current = j;
    w->posted++;
    if (w->sleepers)
        pthread_cond_broadcast(&w->wake);
    pthread_mutex_unlock(&w->lock);
    run_tickets(w, j);
    wait_for(&w->done, j.end);
}
