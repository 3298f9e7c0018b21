/* Helper threads for the end of an epoch. A job is a few stages of fixed blocks; a stage's
   blocks start only once the previous stage is done everywhere. Each block has an owner
   thread, the same at every stage (the caller owns the first blocks, each helper a later
   share), so a particle's cache lines stay on one core through the sweep, the shift
   decisions, the shifts and the predictions. An owner that is late loses its blocks: nobody
   waits for a thread that is not running (a busy machine, a batch on every core), the others
   claim and run them. Barriers would make every epoch wait for the slowest thread to
   be scheduled, which on a loaded machine costs more than the second core gives.
   Which thread runs a block changes nothing in the results: each block draws from its own
   generator and writes only its own particles. */
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdlib.h>

#include "granseg/clock.h"
#include "sim/engine.h"

/* (stage, block) pairs of one job */
#define MAX_TICKETS 64

typedef struct job {
    gs_block_fn fn;
    void *arg;
    int stages, blocks;
    int team;           ///< threads, the caller included
    uint64_t serial;    ///< the job's number, 1, 2, ...
    uint64_t base, end; ///< `done` before and after the job
} job;

struct gs_workers {
    int helpers;
    pthread_t *threads;
    pthread_mutex_t lock;
    pthread_cond_t wake;
    _Atomic uint64_t posted;               ///< jobs posted (written under lock)
    _Atomic int quit;                      ///< (written under lock)
    int sleepers;                          ///< helpers waiting on `wake` (under lock)
    job current;                           ///< the latest job (under lock)
    uint64_t serial;                       ///< jobs run (the caller's)
    _Atomic uint64_t done;                 ///< tickets finished, over all jobs
    _Atomic uint64_t claimed[MAX_TICKETS]; ///< the serial of the job that last claimed each
};

static void wait_for(_Atomic uint64_t *counter, uint64_t value)
{
    for (unsigned spins = 0; atomic_load_explicit(counter, memory_order_acquire) < value; spins++)
        if (spins > 64)
            sched_yield();
}

/* Claims ticket k for job j: a ticket is free while the latest job to claim it is older.
   A helper still holding an older job finds every ticket taken by newer ones. */
static int claim(gs_workers *w, const job *j, int k)
{
    uint64_t v = atomic_load_explicit(&w->claimed[k], memory_order_relaxed);
    while (v < j->serial)
        if (atomic_compare_exchange_weak_explicit(&w->claimed[k], &v, j->serial,
                                                  memory_order_acq_rel, memory_order_relaxed))
            return 1;
    return 0;
}

/* Runs job j's tickets as thread `self` of `team`: stage by stage, its own blocks first, then
   any the others have not claimed. */
static void run_tickets(gs_workers *w, job j, int self)
{
    int team = j.team;
    for (int s = 0; s < j.stages; s++) {
        wait_for(&w->done, j.base + (uint64_t)s * (uint64_t)j.blocks);
        int own_lo = self * j.blocks / team, own_hi = (self + 1) * j.blocks / team;
        for (int pass = 0; pass < 2; pass++)
            for (int b = 0; b < j.blocks; b++) {
                int own = b >= own_lo && b < own_hi;
                if (own != (pass == 0) || !claim(w, &j, s * j.blocks + b))
                    continue;
                j.fn(j.arg, s, b);
                atomic_fetch_add_explicit(&w->done, 1, memory_order_release);
            }
    }
}

/* How long a helper keeps looking for the next job before it sleeps. Epochs end every
   millisecond or so; waking a sleeping thread can take a tenth of that (on a virtual
   machine's idle core), more than the blocks it would then run, so a helper stays awake across the
   event loop between two sweeps, yielding its core to anything else that wants it. */
#define HELPER_SPIN_SECONDS 5e-3

typedef struct helper_arg {
    gs_workers *w;
    int self;
} helper_arg;

static void *helper_main(void *p)
{
    helper_arg *a = p;
    gs_workers *w = a->w;
    int self = a->self;
    free(a);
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
        run_tickets(w, j, self);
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
        helper_arg *a = malloc(sizeof *a);
        if (!a)
            break;
        *a = (helper_arg){w, k + 1};
        if (pthread_create(&w->threads[k], NULL, helper_main, a)) {
            free(a);
            break;
        }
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
    /* alone, or more tickets than the claim table holds: in order on this thread */
    if (!w || w->helpers == 0 || stages * blocks > MAX_TICKETS) {
        for (int s = 0; s < stages; s++)
            for (int b = 0; b < blocks; b++)
                fn(arg, s, b);
        return;
    }
    /* every earlier ticket is done, so `done` is where this job starts */
    uint64_t base = atomic_load_explicit(&w->done, memory_order_relaxed);
    job j = {.fn = fn,
             .arg = arg,
             .stages = stages,
             .blocks = blocks,
             .team = w->helpers + 1,
             .serial = ++w->serial,
             .base = base,
             .end = base + (uint64_t)stages * (uint64_t)blocks};
    pthread_mutex_lock(&w->lock);
    w->current = j;
    w->posted++;
    if (w->sleepers)
        pthread_cond_broadcast(&w->wake);
    pthread_mutex_unlock(&w->lock);
    run_tickets(w, j, 0);
    wait_for(&w->done, j.end);
}
