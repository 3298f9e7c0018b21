/* Local batches: each member is `granseg run` in a process of its own (fork and exec of the
   granseg binary), so a member that crashes or is killed takes nothing else with it, and a
   member's directory is everything needed to resume it. A member is finished when its `.done`
   marker exists (written after its run exited 0); one with a checkpoint is resumed with
   `granseg run --resume`. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "granseg/batch.h"
#include "granseg/clock.h"
#include "granseg/fs_util.h"

static volatile sig_atomic_t batch_stop;

void gs_batch_request_stop(void)
{
    batch_stop = 1;
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static void member_path(char *buf, size_t size, const gs_batch_options *opt, const gs_member *m,
                        const char *name)
{
    snprintf(buf, size, "%s/%s%s%s", opt->out_dir, m->dir, name ? "/" : "", name ? name : "");
}

/* The argument vector of a member's run: resume when it has a checkpoint, else a fresh run with
   the batch's overrides followed by the member's own. */
typedef struct member_argv {
    char *argv[2 * (64 + GS_SWEEP_MAX_SETS) + 8];
    char dir[1100];
    char params[1100];
} member_argv;

static gs_status build_argv(const gs_batch_options *opt, const gs_member *m, member_argv *a)
{
    size_t k = 0;
    member_path(a->dir, sizeof a->dir, opt, m, NULL);
    char ck[1200];
    member_path(ck, sizeof ck, opt, m, "checkpoint.bin");
    member_path(a->params, sizeof a->params, opt, m, "params.ini");
    a->argv[k++] = (char *)"granseg";
    a->argv[k++] = (char *)"run";
    if (exists(ck) && exists(a->params)) {
        a->argv[k++] = (char *)"--resume";
        a->argv[k++] = a->dir;
    } else {
        if (opt->n_sets > 64)
            return gs_error(GS_ERR_INVALID, "batch: more than 64 --set overrides");
        a->argv[k++] = (char *)opt->preset;
        /* a member without a checkpoint starts again: what a killed try left is the batch's own */
        a->argv[k++] = (char *)"--force";
        for (size_t i = 0; i < opt->n_sets; i++) {
            /* the sweep section is the batch's business, not the member's */
            if (strncmp(opt->sets[i], "sweep.", 6) == 0)
                continue;
            a->argv[k++] = (char *)"--set";
            a->argv[k++] = opt->sets[i];
        }
        for (size_t i = 0; i < m->n_sets; i++) {
            a->argv[k++] = (char *)"--set";
            a->argv[k++] = (char *)m->sets[i];
        }
        a->argv[k++] = (char *)"--out";
        a->argv[k++] = a->dir;
    }
    a->argv[k++] = (char *)"--quiet";
    a->argv[k] = NULL;
    return GS_OK;
}

/* Starts one member; its stdout and stderr go to its log.txt. */
static gs_status spawn(const gs_batch_options *opt, const gs_member *m, pid_t *pid)
{
    member_argv a;
    gs_status s = build_argv(opt, m, &a);
    if (!s)
        s = gs_fs_mkdir_p(a.dir);
    if (s)
        return s;
    char log[1200];
    member_path(log, sizeof log, opt, m, "log.txt");
    int fd = open(log, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd < 0)
        return gs_error(GS_ERR_IO, "batch: %s: %s", log, strerror(errno));
    /* members share the cores: each gets its share of threads for the sweep (results do not
       depend on the count, so this is not a setting of the run); set here, not in the child,
       where only async-signal-safe calls belong */
    long cores = sysconf(_SC_NPROCESSORS_ONLN), jobs = opt->jobs > 0 ? opt->jobs : 1;
    char threads[32];
    snprintf(threads, sizeof threads, "%ld", cores / jobs > 1 ? cores / jobs : 1);
    setenv("GRANSEG_THREADS", threads, 0);
    fflush(NULL);
    pid_t p = fork();
    if (p < 0) {
        close(fd);
        return gs_error(GS_ERR_IO, "batch: fork: %s", strerror(errno));
    }
    if (p == 0) {
        /* the child: its own signal dispositions, output to the log, then the run */
        signal(SIGINT, SIG_DFL);
        signal(SIGTERM, SIG_DFL);
        dup2(fd, 1);
        dup2(fd, 2);
        execv(opt->exe, a.argv);
        dprintf(2, "granseg batch: cannot run %s: %s\n", opt->exe, strerror(errno));
        _exit(127); /* only the child ends here: an exec that failed */
    }
    close(fd);
    *pid = p;
    return GS_OK;
}

static void mark_done(const gs_batch_options *opt, const gs_member *m)
{
    char p[1200];
    member_path(p, sizeof p, opt, m, ".done");
    FILE *f = fopen(p, "w");
    if (f) {
        fprintf(f, "finished\n");
        fclose(f);
    }
}

/* The end of a failed member's log, so the user sees why without opening it. */
static void report_failure(const gs_batch_options *opt, const gs_member *m, int status)
{
    char p[1200];
    member_path(p, sizeof p, opt, m, "log.txt");
    if (WIFSIGNALED(status))
        fprintf(stderr, "\ngranseg batch: member %s killed by signal %d; log %s:\n", m->dir,
                WTERMSIG(status), p);
    else
        fprintf(stderr, "\ngranseg batch: member %s failed (exit %d); log %s:\n", m->dir,
                WEXITSTATUS(status), p);
    FILE *f = fopen(p, "rb");
    if (!f)
        return;
    char buf[1500];
    fseek(f, 0, SEEK_END);
    long size = ftell(f);
    fseek(f, size > (long)sizeof buf - 1 ? size - (long)sizeof buf + 1 : 0, SEEK_SET);
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = 0;
    fclose(f);
    /* progress lines end in \r: show the lines that end in \n */
    for (char *c = buf; *c; c++)
        if (*c == '\r')
            *c = '\n';
    fprintf(stderr, "%s\n", buf);
}

gs_status gs_batch_run_member(const gs_batch_options *opt, const gs_member *m)
{
    char p[1200];
    member_path(p, sizeof p, opt, m, ".done");
    if (exists(p))
        return GS_OK;
    pid_t pid;
    gs_status s = spawn(opt, m, &pid);
    if (s)
        return s;
    int status;
    while (waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR)
            return gs_error(GS_ERR_IO, "batch: waitpid: %s", strerror(errno));
        if (batch_stop)
            kill(pid, SIGTERM);
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        mark_done(opt, m);
        return GS_OK;
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == 130)
        return gs_error(GS_ERR_INTERRUPTED, "member %s interrupted (it resumes)", m->dir);
    report_failure(opt, m, status);
    return gs_error(GS_ERR_NUMERIC, "member %s failed", m->dir);
}

static void progress(const gs_batch_options *opt, size_t n, size_t done, size_t running,
                     size_t failed, double eta, int final)
{
    if (opt->quiet)
        return;
    fprintf(stderr, "\rgranseg batch: %zu/%zu done, %zu running, %zu failed", done, n, running,
            failed);
    if (isfinite(eta))
        fprintf(stderr, ", ETA %.0f s   ", eta);
    else
        fprintf(stderr, ", ETA ?   ");
    if (final)
        fputc('\n', stderr);
}

double gs_batch_eta(const gs_member *members, const gs_member_state *state, const double *elapsed,
                    size_t n, int jobs, double ratio)
{
    double sum = 0, longest = 0;
    for (size_t i = 0; i < n; i++) {
        double left = members[i].cost * ratio;
        if (state[i] == GS_MEMBER_FINISHED)
            continue;
        if (state[i] == GS_MEMBER_RUNNING) {
            left = fmax(0, left - elapsed[i]);
            longest = fmax(longest, left);
        }
        sum += left;
    }
    return fmax(sum / (jobs > 0 ? jobs : 1), longest);
}

gs_status gs_batch_run(const gs_batch_options *opt, const gs_member *members, size_t n,
                       gs_batch_report *rep)
{
    memset(rep, 0, sizeof *rep);
    batch_stop = 0;
    gs_status s = gs_fs_mkdir_p(opt->out_dir);
    if (s)
        return s;
    int jobs = opt->jobs > 0 ? opt->jobs : 1;
    pid_t *pids = calloc((size_t)jobs, sizeof *pids);
    size_t *which = calloc((size_t)jobs, sizeof *which);
    double *started = calloc((size_t)jobs, sizeof *started);
    gs_member_state *state = calloc(n ? n : 1, sizeof *state);
    double *elapsed = calloc(n ? n : 1, sizeof *elapsed);
    if (!pids || !which || !started || !state || !elapsed) {
        free(pids);
        free(which);
        free(started);
        free(state);
        free(elapsed);
        return gs_error(GS_ERR_NOMEM, "batch: cannot allocate the worker table");
    }
    /* the ETA scales each member's plan estimate by what the finished ones took against theirs:
       a dense member costs several times a dilute one, so a mean of the finished members'
       times would be far off early in a sweep ordered by C */
    double wall_sum = 0, cost_sum = 0;
    size_t next = 0, running = 0;
    double last_print = 0;
    while (!s) {
        /* fill free workers with unfinished members */
        while (!batch_stop && running < (size_t)jobs && next < n) {
            const gs_member *m = &members[next++];
            char p[1200];
            member_path(p, sizeof p, opt, m, ".done");
            if (exists(p)) {
                rep->skipped++;
                state[m - members] = GS_MEMBER_FINISHED;
                continue;
            }
            int slot = 0;
            while (pids[slot])
                slot++;
            gs_status ss = spawn(opt, m, &pids[slot]);
            if (ss) {
                fprintf(stderr, "\ngranseg batch: member %s: %s\n", m->dir, gs_last_error());
                rep->failed++;
                continue;
            }
            which[slot] = (size_t)(m - members);
            started[slot] = gs_wall_seconds();
            state[m - members] = GS_MEMBER_RUNNING;
            running++;
        }
        if (running == 0)
            break;
        if (batch_stop)
            for (int k = 0; k < jobs; k++)
                if (pids[k])
                    kill(pids[k], SIGTERM);
        int status;
        pid_t got = waitpid(-1, &status, WNOHANG);
        if (got < 0 && errno != EINTR && errno != ECHILD) {
            s = gs_error(GS_ERR_IO, "batch: waitpid: %s", strerror(errno));
            break;
        }
        if (got > 0) {
            int slot = 0;
            while (slot < jobs && pids[slot] != got)
                slot++;
            if (slot < jobs) {
                const gs_member *m = &members[which[slot]];
                pids[slot] = 0;
                running--;
                state[which[slot]] = GS_MEMBER_FINISHED;
                if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
                    mark_done(opt, m);
                    rep->done++;
                    wall_sum += gs_wall_seconds() - started[slot];
                    cost_sum += m->cost;
                } else if (batch_stop || (WIFEXITED(status) && WEXITSTATUS(status) == 130)) {
                    rep->interrupted++;
                } else {
                    report_failure(opt, m, status);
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
            for (int k = 0; k < jobs; k++)
                if (pids[k])
                    elapsed[which[k]] = now - started[k];
            double ratio = cost_sum > 0 ? wall_sum / cost_sum : 1;
            double eta = gs_batch_eta(members, state, elapsed, n, jobs, ratio);
            progress(opt, n, rep->done + rep->skipped, running, rep->failed, eta, 0);
        }
    }
    progress(opt, n, rep->done + rep->skipped, 0, rep->failed, 0, 1);
    free(pids);
    free(which);
    free(started);
    free(state);
    free(elapsed);
    if (s)
        return s;
    if (batch_stop || rep->interrupted)
        return gs_error(GS_ERR_INTERRUPTED,
                        "batch interrupted: %zu finished, %zu stopped at a checkpoint; run the "
                        "same command again to resume",
                        rep->done + rep->skipped, rep->interrupted);
    if (rep->failed)
        return gs_error(GS_ERR_NUMERIC, "%zu of %zu members failed (their logs are above)",
                        rep->failed, n);
    return GS_OK;
}
