/* granseg batch: a preset's [sweep] run on local workers or as a Slurm job array, then
   aggregated into its figure. */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/commands.h"
#include "granseg/batch.h"

static void on_signal(int sig)
{
    (void)sig;
    gs_batch_request_stop();
}

/* Without SA_RESTART, so that a signal interrupts the wait for a member's run and the batch
   can pass the stop on; signal() restarts the wait, and a member run by --member then never
   heard of it. */
static void catch_stop_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

static void batch_usage(FILE *out)
{
    fprintf(out,
            "usage: granseg batch PRESET [--set section.key=value ...] [-j N] [--out DIR] "
            "[--quiet]\n"
            "       granseg batch PRESET ... --slurm [--submit]   write (and submit) sbatch "
            "scripts\n"
            "       granseg batch PRESET ... --collect            aggregate the finished "
            "members\n"
            "       granseg batch PRESET ... --member K           run member K (a Slurm task)\n"
            "       granseg batch PRESET ... --list               print the members\n");
}

int gs_cli_batch(int argc, char **argv)
{
    const char *preset = NULL, *out_dir = NULL;
    char **sets = calloc((size_t)argc + 1, sizeof *sets);
    size_t n_sets = 0;
    int code = 0, jobs = 0, slurm = 0, do_submit = 0, collect = 0, list = 0, quiet = 0;
    long member = -1;
    for (int i = 1; i < argc && !code; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--set") == 0 && i + 1 < argc)
            sets[n_sets++] = argv[++i];
        else if (strncmp(a, "--set=", 6) == 0)
            sets[n_sets++] = argv[i] + 6;
        else if ((strcmp(a, "-j") == 0 || strcmp(a, "--jobs") == 0) && i + 1 < argc)
            jobs = atoi(argv[++i]);
        else if (strncmp(a, "-j", 2) == 0 && a[2])
            jobs = atoi(a + 2);
        else if (strcmp(a, "--out") == 0 && i + 1 < argc)
            out_dir = argv[++i];
        else if (strcmp(a, "--member") == 0 && i + 1 < argc)
            member = atol(argv[++i]);
        else if (strcmp(a, "--slurm") == 0)
            slurm = 1;
        else if (strcmp(a, "--submit") == 0)
            do_submit = slurm = 1;
        else if (strcmp(a, "--collect") == 0)
            collect = 1;
        else if (strcmp(a, "--list") == 0)
            list = 1;
        else if (strcmp(a, "--quiet") == 0)
            quiet = 1;
        else if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            batch_usage(stdout);
            free(sets);
            return 0;
        } else if (a[0] != '-' && !preset)
            preset = a;
        else {
            fprintf(stderr, "granseg batch: unexpected argument '%s'\n", a);
            batch_usage(stderr);
            code = 2;
        }
    }
    if (!code && !preset) {
        batch_usage(stderr);
        code = 2;
    }
    if (!code && jobs < 0) {
        fprintf(stderr, "granseg batch: -j needs a positive number\n");
        code = 2;
    }
    gs_sweep sweep;
    gs_member *members = NULL;
    size_t n = 0;
    static gs_scene scene;
    if (!code && (gs_scene_load(preset, sets, n_sets, &scene) ||
                  gs_sweep_load(preset, sets, n_sets, &sweep) ||
                  gs_sweep_expand(&sweep, preset, sets, n_sets, &members, &n))) {
        fprintf(stderr, "granseg batch: %s\n", gs_last_error());
        code = 1;
    }
    static char dir[600], exe[4096];
    if (!code) {
        if (!out_dir) {
            snprintf(dir, sizeof dir, "output/%s", scene.name);
            out_dir = dir;
        }
        ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
        if (len <= 0) {
            fprintf(stderr, "granseg batch: cannot read /proc/self/exe\n");
            code = 1;
        } else {
            exe[len] = 0;
        }
    }
    if (!code && jobs == 0) {
        long cores = sysconf(_SC_NPROCESSORS_ONLN);
        jobs = cores > 0 ? (int)cores : 1;
    }
    gs_batch_options opt = {.preset = preset,
                            .sets = sets,
                            .n_sets = n_sets,
                            .out_dir = out_dir,
                            .exe = exe,
                            .jobs = jobs,
                            .quiet = quiet};
    gs_status s = GS_OK;
    if (!code && list) {
        for (size_t i = 0; i < n; i++) {
            printf("%s", members[i].dir);
            for (size_t j = 0; j < members[i].n_sets; j++)
                printf(" %s", members[i].sets[j]);
            printf("\n");
        }
    } else if (!code && member >= 0) {
        if ((size_t)member >= n) {
            fprintf(stderr, "granseg batch: --member %ld: the sweep has %zu members\n", member, n);
            code = 2;
        } else {
            catch_stop_signals();
            s = gs_batch_run_member(&opt, &members[member]);
        }
    } else if (!code && slurm) {
        s = gs_batch_write_slurm(&opt, members, n, do_submit);
        if (!s && !do_submit && !quiet)
            fprintf(stderr,
                    "granseg batch: wrote %s/batch.sbatch (%zu tasks) and "
                    "%s/aggregate.sbatch\n",
                    out_dir, n, out_dir);
    } else if (!code && collect) {
        s = gs_batch_aggregate(&opt, &sweep, members, n);
    } else if (!code) {
        catch_stop_signals();
        gs_batch_report rep;
        s = gs_batch_run(&opt, members, n, &rep);
        if (s == GS_ERR_INTERRUPTED) {
            fprintf(stderr, "granseg batch: %s\n", gs_last_error());
            code = 130;
        } else {
            /* the figure from whatever finished, failed members or not */
            int failed = s != GS_OK;
            if (failed)
                fprintf(stderr, "granseg batch: %s\n", gs_last_error());
            s = sweep.aggregate == GS_AGGREGATE_NONE ? GS_OK
                                                     : gs_batch_aggregate(&opt, &sweep, members, n);
            if (!s && failed)
                code = 1;
            if (!s && !quiet)
                fprintf(stderr, "granseg batch: wrote %s/\n", out_dir);
        }
    }
    if (!code && s) {
        fprintf(stderr, "granseg batch: %s\n", gs_last_error());
        code = s == GS_ERR_INTERRUPTED ? 130 : 1;
    } else if (code == 1 && s) {
        fprintf(stderr, "granseg batch: %s\n", gs_last_error());
    }
    free(members);
    free(sets);
    return code;
}
