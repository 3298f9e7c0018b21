/* The process pool of a study (a batch, or `granseg paper`): each distinct simulation runs as
   `granseg ... --sim K` in a process of its own (fork and exec of the granseg binary), so a
   simulation that crashes or is killed takes nothing else with it, and the run store keeps
   everything needed to resume it: a simulation is finished when every observer it serves has
   its `.done` in the store; one interrupted resumes from its observers' checkpoints. */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "granseg/clock.h"
#include "granseg/fs_util.h"
#include "granseg/path.h"
#include "granseg/pool.h"
#include "granseg/sim.h"
#include "granseg/store.h"
#include "granseg/study.h"

static volatile sig_atomic_t pool_stop;

void gs_pool_request_stop(void)
{
    pool_stop = 1;
    gs_scene_request_stop();
}

static gs_status log_path(const gs_study *p, size_t k, const char *store, char *dir, size_t dsize,
                          char *log, size_t lsize)
{
    gs_status s = gs_store_run_dir(store, p->items[p->sims[k].items[0]].definition, dir, dsize);
    return s ? s : gs_path_join(log, lsize, dir, "log.txt");
}

/* Starts distinct simulation `k` with its share of the cores (`share`, the text of --cores);
   its stdout and stderr are appended to the run's log.txt. */
static gs_status spawn(const gs_study *p, size_t k, const gs_pool *pool, char *share, pid_t *pid)
{
    char dir[PATH_MAX], log[PATH_MAX], num[32];
    gs_status s = log_path(p, k, pool->store, dir, sizeof dir, log, sizeof log);
    if (!s)
        s = gs_fs_mkdir_p(dir);
    if (s)
        return s;
    snprintf(num, sizeof num, "%zu", k);
    char **av = calloc(pool->argc + 6, sizeof *av);
    if (!av)
        return gs_error(GS_ERR_NOMEM, "%s: cannot allocate", pool->command);
    for (size_t i = 0; i < pool->argc; i++)
        av[i] = pool->argv[i];
    av[pool->argc] = (char *)"--sim";
    av[pool->argc + 1] = num;
    av[pool->argc + 2] = (char *)"--cores";
    av[pool->argc + 3] = share;
    av[pool->argc + 4] = (char *)"--quiet";
    av[pool->argc + 5] = NULL;
    int fd = open(log, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd < 0) {
        free(av);
        return gs_error(GS_ERR_IO, "%s: %s: %s", pool->command, log, strerror(errno));
    }
    fflush(NULL);
    pid_t parent = getpid();
    pid_t c = fork();
    if (c < 0) {
        close(fd);
        free(av);
        return gs_error(GS_ERR_IO, "%s: fork: %s", pool->command, strerror(errno));
    }
    if (c == 0) {
        /* the child: its own signal dispositions, output to the log, then the run */
        signal(SIGINT, SIG_DFL);
        signal(SIGTERM, SIG_DFL);
        /* a worker whose study is gone (killed, even by SIGKILL) is stopped as SIGTERM stops
           it, at a checkpoint, so that it does not hold its observers' locks against the
           rerun; a parent that died before the request took effect is seen by getppid */
        if (prctl(PR_SET_PDEATHSIG, SIGTERM) != 0 || getppid() != parent)
            _exit(130);
        dup2(fd, 1);
        dup2(fd, 2);
        execv(pool->exe, av);
        dprintf(2, "granseg %s: cannot run %s: %s\n", pool->command, pool->exe, strerror(errno));
        _exit(127); /* only the child ends here: an exec that failed */
    }
    close(fd);
    free(av);
    *pid = c;
    return GS_OK;
}

/* Appends to the run's log the CPU time (user + system) and the wall time one process of it
   took, as one line that gs_study_sim_cpu reads back: a resumed simulation's processes add
   up, and `granseg plan --store` sets the measured total beside the plan's estimate. A failed
   process is not recorded, so that its log ends in its own error. */
static void record_cpu(const gs_study *p, size_t k, const gs_pool *pool, const struct rusage *ru,
                       double wall, int code)
{
    char dir[PATH_MAX], log[PATH_MAX];
    if (log_path(p, k, pool->store, dir, sizeof dir, log, sizeof log))
        return;
    FILE *f = fopen(log, "ab");
    if (!f)
        return; /* the record is a convenience: the run itself is complete without it */
    double cpu = (double)ru->ru_utime.tv_sec + 1e-6 * (double)ru->ru_utime.tv_usec +
                 (double)ru->ru_stime.tv_sec + 1e-6 * (double)ru->ru_stime.tv_usec;
    fprintf(f, "%s %.2f s of CPU (user + system) in %.2f s, exit %d\n", GS_STUDY_CPU_RECORD, cpu,
            wall, code);
    fclose(f);
}

/* A simulation for messages: a batch names the members it serves ("member m001"), a paper
   the simulation and its figures' members ("sim 3 (fig03/m001, fig05/m001)"). */
static void describe(const gs_study *p, size_t k, const gs_pool *pool, char *what, size_t size)
{
    char who[1024];
    int batch = strcmp(pool->command, "batch") == 0;
    gs_study_sim_members(p, k, batch, who, sizeof who);
    if (batch)
        snprintf(what, size, "member%s %s", strchr(who, ',') ? "s" : "", who);
    else
        snprintf(what, size, "sim %zu (%s)", k, who);
}

/* What failed, and the end of its log, so the user sees why without opening it: the lines
   that end in it (a tail that starts inside a line starts after it), or that it is empty. */
static void report_failure(const gs_study *p, size_t k, const gs_pool *pool, int status)
{
    char dir[PATH_MAX], log[PATH_MAX], what[1100], how[64];
    describe(p, k, pool, what, sizeof what);
    if (log_path(p, k, pool->store, dir, sizeof dir, log, sizeof log)) {
        /* spawn built the same paths: this does not fail, but never prints a cut one */
        fprintf(stderr, "\ngranseg %s: %s failed; %s\n", pool->command, what, gs_last_error());
        return;
    }
    if (WIFSIGNALED(status))
        snprintf(how, sizeof how, "killed by signal %d", WTERMSIG(status));
    else
        snprintf(how, sizeof how, "failed (exit %d)", WEXITSTATUS(status));
    FILE *f = fopen(log, "rb");
    if (!f) {
        fprintf(stderr, "\ngranseg %s: %s %s; its log %s cannot be read: %s\n", pool->command, what,
                how, log, strerror(errno));
        return;
    }
    char buf[1500];
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    long from = size > (long)sizeof buf - 1 ? size - (long)sizeof buf + 1 : 0;
    fseek(f, from, SEEK_SET);
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = 0;
    fclose(f);
    /* progress lines end in \r: show the lines that end in \n */
    for (char *c = buf; *c; c++)
        if (*c == '\r')
            *c = '\n';
    char *text = buf;
    if (from > 0 && strchr(text, '\n') && strchr(text, '\n')[1])
        text = strchr(text, '\n') + 1;
    size_t blank = strspn(text, " \t\n");
    if (!text[blank]) {
        fprintf(stderr, "\ngranseg %s: %s %s; its log %s is empty\n", pool->command, what, how,
                log);
        return;
    }
    fprintf(stderr, "\ngranseg %s: %s %s; log %s:\n%s\n", pool->command, what, how, log,
            text + blank);
}

static void progress(const gs_pool *pool, size_t n, size_t done, size_t running, size_t failed,
                     double eta, int final)
{
    if (pool->quiet)
        return;
    fprintf(stderr, "\rgranseg %s: %zu/%zu simulations done, %zu running, %zu failed",
            pool->command, done, n, running, failed);
    if (isfinite(eta))
        fprintf(stderr, ", ETA %.0f s   ", eta);
    else
        fprintf(stderr, ", ETA ?   ");
    if (final)
        fputc('\n', stderr);
}

double gs_pool_eta(const double *cost, const gs_task_state *state, const double *elapsed, size_t n,
                   int jobs, double ratio)
{
    double sum = 0, longest = 0;
    for (size_t i = 0; i < n; i++) {
        double left = cost[i] * ratio;
        if (state[i] == GS_TASK_FINISHED)
            continue;
        if (state[i] == GS_TASK_RUNNING) {
            left = fmax(0, left - elapsed[i]);
            longest = fmax(longest, left);
        }
        sum += left;
    }
    return fmax(sum / (jobs > 0 ? jobs : 1), longest);
}

gs_status gs_pool_run(const gs_study *p, const gs_pool *pool, gs_pool_report *rep)
{
    memset(rep, 0, sizeof *rep);
    int jobs = pool->jobs > 0 ? pool->jobs : 1;
    size_t n = p->n_sims;
    size_t *order = calloc(n ? n : 1, sizeof *order);
    pid_t *pids = calloc((size_t)jobs, sizeof *pids);
    size_t *which = calloc((size_t)jobs, sizeof *which);
    double *started = calloc((size_t)jobs, sizeof *started);
    gs_task_state *state = calloc(n ? n : 1, sizeof *state);
    double *elapsed = calloc(n ? n : 1, sizeof *elapsed);
    double *cost = calloc(n ? n : 1, sizeof *cost);
    unsigned char *resumed = calloc(n ? n : 1, 1);
    gs_status s = GS_OK;
    if (!order || !pids || !which || !started || !state || !elapsed || !cost || !resumed)
        s = gs_error(GS_ERR_NOMEM, "%s: cannot allocate the worker table", pool->command);
    if (!s)
        gs_study_order(p, order);
    /* the plan's estimates in this host's CPU seconds */
    double host = pool->host_factor > 0 ? pool->host_factor : 1;
    for (size_t k = 0; !s && k < n; k++)
        cost[k] = p->sims[k].cost * host;
    /* every stored definition that runs is checked before anything runs */
    for (size_t k = 0; !s && k < n; k++)
        if (!(pool->skip && pool->skip[k]))
            s = gs_store_claim(pool->store, p->items[p->sims[k].items[0]].definition);
    /* what the store holds is known before the first progress line, from one reading of each
       simulation's manifests: the finished ones count as done and the ETA is the rest's alone
       (read as the workers start, a study whose most runs are stored showed them as to do) */
    for (size_t k = 0; !s && k < n; k++) {
        int skip = pool->skip && pool->skip[k], complete = 0;
        double done = skip ? 0 : gs_study_sim_progress(p, k, pool->store, &complete);
        if (skip || complete) {
            rep->skipped++;
            state[k] = GS_TASK_FINISHED;
            continue;
        }
        /* one resumed from its checkpoints has only the rest of its run to go: its estimate
           in the ETA is that rest, and it stays out of the ratio of what the finished ones
           took against their estimates (a whole estimate set against the few minutes a nearly
           finished run takes made that ratio, and every ETA, far too small; its start and end
           would weigh on a small rest) */
        resumed[k] = done > 0;
        cost[k] *= 1 - done;
    }
    /* each process's share of the cores, the threads of a member with method.threads = 0:
       written here, not in the child, where only async-signal-safe calls belong */
    long cores = pool->cores > 0 ? pool->cores : gs_sim_cores_available();
    char share[32];
    snprintf(share, sizeof share, "%ld", cores / jobs > 1 ? cores / jobs : 1);
    /* the ETA scales each simulation's plan estimate by what the finished ones took against
       theirs: a dense one costs several times a dilute one, so a mean of the finished ones'
       times would be far off early in a sweep */
    double wall_sum = 0, cost_sum = 0, last_print = 0;
    size_t next = 0, running = 0;
    int stopped = 0;
    while (!s) {
        /* fill free workers with unfinished simulations, longest first */
        while (!pool_stop && running < (size_t)jobs && next < n) {
            size_t k = order[next++];
            if (state[k] == GS_TASK_FINISHED)
                continue;
            int slot = 0;
            while (pids[slot])
                slot++;
            rep->cost_started += cost[k];
            gs_status ss = spawn(p, k, pool, share, &pids[slot]);
            if (ss) {
                char what[1100];
                describe(p, k, pool, what, sizeof what);
                fprintf(stderr, "\ngranseg %s: %s: %s\n", pool->command, what, gs_last_error());
                rep->failed++;
                state[k] = GS_TASK_FINISHED;
                continue;
            }
            which[slot] = k;
            started[slot] = gs_wall_seconds();
            state[k] = GS_TASK_RUNNING;
            running++;
        }
        if (running == 0)
            break;
        /* once: a worker keeps the stop request its first SIGTERM set */
        if (pool_stop && !stopped) {
            for (int j = 0; j < jobs; j++)
                if (pids[j])
                    kill(pids[j], SIGTERM);
            stopped = 1;
        }
        int status;
        struct rusage usage;
        pid_t got = wait4(-1, &status, WNOHANG, &usage);
        if (got < 0 && errno != EINTR && errno != ECHILD) {
            s = gs_error(GS_ERR_IO, "%s: wait4: %s", pool->command, strerror(errno));
            break;
        }
        if (got > 0) {
            int slot = 0;
            while (slot < jobs && pids[slot] != got)
                slot++;
            if (slot < jobs) {
                size_t k = which[slot];
                pids[slot] = 0;
                running--;
                state[k] = GS_TASK_FINISHED;
                double wall = gs_wall_seconds() - started[slot];
                if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
                    rep->done++;
                    if (!resumed[k]) {
                        wall_sum += wall;
                        cost_sum += cost[k];
                    }
                    record_cpu(p, k, pool, &usage, wall, 0);
                } else if (pool_stop || (WIFEXITED(status) && WEXITSTATUS(status) == 130)) {
                    rep->interrupted++;
                    if (WIFEXITED(status))
                        record_cpu(p, k, pool, &usage, wall, WEXITSTATUS(status));
                } else {
                    report_failure(p, k, pool, status);
                    rep->failed++;
                }
            }
        } else {
            struct timespec nap = {0, 50 * 1000 * 1000};
            nanosleep(&nap, NULL);
        }
        double now = gs_wall_seconds();
        if (now - last_print > 1.0 || got > 0) {
            last_print = now;
            for (int j = 0; j < jobs; j++)
                if (pids[j])
                    elapsed[which[j]] = now - started[j];
            double ratio = cost_sum > 0 ? wall_sum / cost_sum : 1;
            double eta = gs_pool_eta(cost, state, elapsed, n, jobs, ratio);
            progress(pool, n, rep->done + rep->skipped, running, rep->failed, eta, 0);
        }
    }
    if (!s)
        progress(pool, n, rep->done + rep->skipped, 0, rep->failed, 0, 1);
    free(order);
    free(pids);
    free(which);
    free(started);
    free(state);
    free(elapsed);
    free(cost);
    free(resumed);
    if (s)
        return s;
    if (pool_stop || rep->interrupted)
        return gs_error(GS_ERR_INTERRUPTED,
                        "%s interrupted: %zu simulations finished, %zu stopped at a checkpoint; "
                        "run the same command again to resume",
                        pool->command, rep->done + rep->skipped, rep->interrupted);
    if (rep->failed)
        return gs_error(GS_ERR_NUMERIC, "%zu of %zu simulations failed (their logs are above)",
                        rep->failed, n);
    return GS_OK;
}
