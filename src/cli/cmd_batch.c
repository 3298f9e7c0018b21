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

enum { B_JOBS, B_SLURM, B_SUBMIT, B_COLLECT, B_MEMBER, B_LIST };
static const gs_cli_option batch_options[] = {
    {"--jobs", "-j", "N",
     "members run at once on this computer, 1 to 4096 (default: one per core)"},
    {"--slurm", NULL, NULL,
     "write DIR/batch.sbatch (a job array, one task per member) and DIR/aggregate.sbatch\n"
     "instead of running"},
    {"--submit", NULL, NULL,
     "as --slurm, and submit both with sbatch (the aggregate after the array)"},
    {"--collect", NULL, NULL, "aggregate the finished members into the figure; run nothing"},
    {"--member", NULL, "K", "run member K only (0-based, as --list numbers them; a Slurm task)"},
    {"--list", NULL, NULL, "print each member's directory and overrides; run nothing"},
};

const gs_cli_command gs_cli_batch_command = {
    .name = "batch",
    .synopsis = "PRESET [--set section.key=value]... [-j N] [--out DIR] [--quiet]\n"
                "PRESET ... --slurm [--submit]\n"
                "PRESET ... --collect\n"
                "PRESET ... --member K\n"
                "PRESET ... --list",
    .description =
        "Expands a preset's [sweep] into members (one run each, in DIR/m000, DIR/m001, ...),\n"
        "runs them on local workers or as a Slurm job array, and aggregates their results\n"
        "into the sweep's figure and table in DIR. Every member is checked before any runs.\n"
        "A member that was interrupted resumes from its checkpoint; a finished one is kept.",
    .options = batch_options,
    .n_options = sizeof batch_options / sizeof batch_options[0],
    .set_help = "overrides one preset key in every member (repeatable);\n"
                "sweep.section.key=START:STOP:STEP or sweep.section.key=V1,V2 changes the sweep",
    .out_help = "the batch directory (default output/<preset name>)",
    .quiet_help = "no progress lines and no closing message on stderr; errors are still printed",
    .min_positional = 1,
    .max_positional = 1,
    .exit_codes = GS_CLI_EXIT_OK
    "1    a member failed (the figure is still made from the members that finished), or the "
    "aggregation or a Slurm submission failed\n" GS_CLI_EXIT_USAGE
        GS_CLI_EXIT_INTERRUPTED " (each running member saves its checkpoint)",
};

int gs_cli_batch(int argc, char **argv)
{
    gs_cli_args args;
    int code = gs_cli_parse(&gs_cli_batch_command, argc, argv, &args);
    const char *preset = code ? NULL : args.positional[0], *out_dir = args.out;
    char **sets = args.sets;
    size_t n_sets = args.n_sets;
    int quiet = args.quiet, slurm = 0, do_submit = 0, collect = 0, list = 0;
    long jobs = 0, member = -1;
    for (size_t i = 0; !code && i < args.n_matches; i++) {
        const gs_cli_match *m = &args.matches[i];
        switch (m->option) {
        case B_JOBS:
            if (!gs_cli_parse_long("batch", "-j", m->value, 1, 4096, &jobs))
                code = GS_EXIT_USAGE;
            break;
        case B_SLURM:
            slurm = 1;
            break;
        case B_SUBMIT:
            do_submit = slurm = 1;
            break;
        case B_COLLECT:
            collect = 1;
            break;
        case B_MEMBER:
            if (!gs_cli_parse_long("batch", "--member", m->value, 0, 1000000000L, &member))
                code = GS_EXIT_USAGE;
            break;
        default:
            list = 1;
        }
    }
    gs_sweep sweep;
    gs_member *members = NULL;
    size_t n = 0;
    static gs_scene scene;
    /* the members are checked, each a valid scene; the base only names the batch */
    if (!code && (gs_sweep_load(preset, sets, n_sets, &sweep) ||
                  gs_sweep_expand(&sweep, preset, sets, n_sets, &members, &n) ||
                  gs_scene_load_base(preset, sets, n_sets, &scene))) {
        fprintf(stderr, "granseg batch: %s\n", gs_last_error());
        code = GS_EXIT_USAGE;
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
                            .jobs = (int)jobs,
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
    gs_cli_args_free(&args);
    return code < 0 ? GS_EXIT_OK : code;
}
