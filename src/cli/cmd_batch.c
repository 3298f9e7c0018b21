/* granseg batch: a preset's [sweep] as a one-figure study: its distinct simulations run in the
   run store on local workers or as a Slurm job array, then its members drawn from the store
   and aggregated into its figure. */
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/commands.h"
#include "granseg/fs_util.h"
#include "granseg/paper.h"

static void on_signal(int sig)
{
    (void)sig;
    gs_batch_request_stop();
}

/* Without SA_RESTART, so that a signal interrupts the wait for a simulation's process and the
   batch can pass the stop on. */
static void catch_stop_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

enum { B_JOBS, B_STORE, B_SLURM, B_SUBMIT, B_COLLECT, B_MEMBER, B_SIM, B_LIST };
static const gs_cli_option batch_options[] = {
    {"--jobs", "-j", "N",
     "distinct simulations run at once on this computer, longest first, 1 to 4096 (default: one "
     "per core)"},
    {"--store", NULL, "DIR", "the run store (default: output/runs)"},
    {"--slurm", NULL, NULL,
     "write DIR/batch.sbatch (a job array, one task per distinct simulation) and "
     "DIR/aggregate.sbatch (the collect step) instead of running"},
    {"--submit", NULL, NULL,
     "as --slurm, and submit both with sbatch (the aggregate after the array)"},
    {"--collect", NULL, NULL,
     "draw the members that the store has finished into DIR (members finished in DIR already are "
     "kept) and aggregate them into the figure; run nothing"},
    {"--member", NULL, "K",
     "run member K's simulation only, in the foreground, and draw its members into DIR (0-based, "
     "as --list numbers them)"},
    {"--sim", NULL, "K",
     "run distinct simulation K only, in the foreground (0-based, numbered in the order of their "
     "first members; what a worker process and a Slurm array task run)"},
    {"--list", NULL, NULL, "print each member's directory and overrides; run nothing"},
};

const gs_cli_command gs_cli_batch_command = {
    .name = "batch",
    .synopsis = "PRESET [--set section.key=value]... [-j N] [--store DIR] [--out DIR] [--quiet]\n"
                "PRESET ... --slurm [--submit]\n"
                "PRESET ... --collect\n"
                "PRESET ... --member K\n"
                "PRESET ... --sim K\n"
                "PRESET ... --list",
    .description =
        "Expands a preset's [sweep] into members, runs each distinct simulation among them\n"
        "once in the run store (--store, output/runs/<key>/) with its members attached, on\n"
        "local workers or as a Slurm job array, then draws every member's products from the\n"
        "store into DIR/m000, DIR/m001, ... and aggregates them into the sweep's figure and\n"
        "table in DIR. Every member is checked before any runs. A simulation the store has\n"
        "finished is not run again (a second batch, or `granseg paper`, reuses it); one that\n"
        "was interrupted resumes from its checkpoints; a member finished in DIR is kept.",
    .options = batch_options,
    .n_options = sizeof batch_options / sizeof batch_options[0],
    .set_help = "overrides one preset key in every member (repeatable);\n"
                "sweep.section.key=START:STOP:STEP or sweep.section.key=V1,V2 changes the sweep",
    .out_help = "the batch directory (default output/<preset name>)",
    .quiet_help = "no progress lines and no closing message on stderr; errors are still printed",
    .min_positional = 1,
    .max_positional = 1,
    .exit_codes = GS_CLI_EXIT_OK
    "1    a member's simulation failed (the figure is still made from the members that\n"
    "     finished), or the aggregation or a Slurm submission failed\n" GS_CLI_EXIT_USAGE
        GS_CLI_EXIT_INTERRUPTED " (each running simulation saves its checkpoints)",
};

/* An absolute path for a directory that the processes and scripts name (they may start
   elsewhere): created first, so that realpath can resolve it. */
static int absolute_dir(const char *dir, char *abs)
{
    if (gs_fs_mkdir_p(dir) || !realpath(dir, abs)) {
        fprintf(stderr, "granseg batch: %s: cannot create or resolve the directory\n", dir);
        return 0;
    }
    return 1;
}

int gs_cli_batch(int argc, char **argv)
{
    gs_cli_args args;
    int code = gs_cli_parse(&gs_cli_batch_command, argc, argv, &args);
    const char *preset = code ? NULL : args.positional[0], *out_dir = args.out;
    const char *store = "output/runs";
    char **sets = args.sets;
    size_t n_sets = args.n_sets;
    int quiet = args.quiet, slurm = 0, do_submit = 0, collect = 0, list = 0;
    long jobs = 0, member = -1, sim = -1;
    for (size_t i = 0; !code && i < args.n_matches; i++) {
        const gs_cli_match *m = &args.matches[i];
        switch (m->option) {
        case B_JOBS:
            if (!gs_cli_parse_long("batch", "-j", m->value, 1, 4096, &jobs))
                code = GS_EXIT_USAGE;
            break;
        case B_STORE:
            store = m->value;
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
        case B_SIM:
            if (!gs_cli_parse_long("batch", "--sim", m->value, 0, 1000000000L, &sim))
                code = GS_EXIT_USAGE;
            break;
        default:
            list = 1;
        }
    }
    /* from the start: a signal while the members load still stops the run cleanly */
    if (!code && !list)
        catch_stop_signals();
    static gs_scene scene;
    static gs_paper paper;
    /* the members are checked, each a valid scene, and merged by their simulation; the base
       only names the batch */
    if (!code && (gs_scene_load_base(preset, sets, n_sets, &scene) ||
                  gs_paper_load((const char *const *)&preset, 1, sets, n_sets, &paper))) {
        fprintf(stderr, "granseg batch: %s\n", gs_last_error());
        code = GS_EXIT_USAGE;
    }
    const gs_paper_figure *fig = code ? NULL : &paper.figures[0];
    static char dir[600], exe[PATH_MAX], store_abs[PATH_MAX], out_abs[PATH_MAX],
        preset_abs[PATH_MAX];
    if (!code && !out_dir) {
        snprintf(dir, sizeof dir, "output/%s", scene.name);
        out_dir = dir;
    }
    if (!code && list) {
        for (size_t i = 0; i < fig->n_members; i++) {
            printf("%s", fig->members[i].dir);
            for (size_t j = 0; j < fig->members[i].n_sets; j++)
                printf(" %s", fig->members[i].sets[j]);
            printf("\n");
        }
        code = -1;
    }
    if (!code && (!absolute_dir(store, store_abs) || !absolute_dir(out_dir, out_abs)))
        code = GS_EXIT_FAILED;
    if (!code && !realpath(preset, preset_abs)) {
        fprintf(stderr, "granseg batch: %s: cannot resolve the path\n", preset);
        code = GS_EXIT_FAILED;
    }
    if (!code) {
        ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
        if (len <= 0) {
            fprintf(stderr, "granseg batch: cannot read /proc/self/exe\n");
            code = GS_EXIT_FAILED;
        } else {
            exe[len] = 0;
        }
    }
    /* the command line each simulation's process runs, with absolute paths */
    char **cmd = code ? NULL : calloc(2 * n_sets + 16, sizeof *cmd);
    size_t nc = 0;
    if (!code && !cmd)
        code = GS_EXIT_FAILED;
    if (!code) {
        cmd[nc++] = exe;
        cmd[nc++] = (char *)"batch";
        cmd[nc++] = preset_abs;
        cmd[nc++] = (char *)"--store";
        cmd[nc++] = store_abs;
        cmd[nc++] = (char *)"--out";
        cmd[nc++] = out_abs;
        for (size_t i = 0; i < n_sets; i++) {
            cmd[nc++] = (char *)"--set";
            cmd[nc++] = sets[i];
        }
    }
    if (!code && jobs == 0) {
        long cores = sysconf(_SC_NPROCESSORS_ONLN);
        jobs = cores > 0 ? cores : 1;
    }
    /* the batch directory as given: the aggregate's figures take their title from its name */
    gs_batch_options opt = {.preset = preset,
                            .sets = sets,
                            .n_sets = n_sets,
                            .out_dir = out_dir,
                            .store = store_abs,
                            .exe = exe,
                            .quiet = quiet};
    gs_status s = GS_OK;
    if (!code && (member >= 0 || sim >= 0)) {
        size_t n = member >= 0 ? fig->n_members : paper.n_sims;
        long k = member >= 0 ? member : sim;
        if ((size_t)k >= n) {
            fprintf(stderr, "granseg batch: %s %ld: the sweep has %zu %s\n",
                    member >= 0 ? "--member" : "--sim", k, n,
                    member >= 0 ? "members" : "distinct simulations");
            code = GS_EXIT_USAGE;
        } else {
            size_t which =
                member >= 0 ? paper.items[fig->first_item + (size_t)member].sim : (size_t)sim;
            /* a member's simulation whose members are all finished in DIR is not run */
            int present = member >= 0;
            for (size_t i = 0; present && i < fig->n_members; i++)
                if (paper.items[fig->first_item + i].sim == which &&
                    !gs_paper_member_present(&paper, 0, i, out_dir))
                    present = 0;
            if (!present)
                s = gs_paper_run_sim(&paper, which, store_abs, quiet);
            if (s == GS_ERR_INTERRUPTED)
                s = gs_error(s,
                             "simulation %zu interrupted: its observers saved their checkpoints "
                             "in %s; run the same command again to resume",
                             which, store_abs);
            /* a member's task draws what it ran; a worker's leaves that to its batch */
            if (!s && member >= 0)
                s = gs_paper_draw_batch(&paper, 0, &opt, (long)which);
        }
    } else if (!code && slurm) {
        s = gs_batch_write_slurm(&opt, paper.n_sims, do_submit);
        if (!s && !do_submit && !quiet)
            fprintf(stderr,
                    "granseg batch: wrote %s/batch.sbatch (%zu tasks) and "
                    "%s/aggregate.sbatch\n",
                    out_dir, paper.n_sims, out_dir);
    } else if (!code && collect) {
        s = gs_paper_draw_batch(&paper, 0, &opt, -1);
    } else if (!code) {
        /* a simulation whose members are all finished in DIR already is not run */
        unsigned char *skip = calloc(paper.n_sims ? paper.n_sims : 1, 1);
        if (!skip) {
            s = gs_error(GS_ERR_NOMEM, "batch: cannot allocate");
        } else {
            memset(skip, 1, paper.n_sims);
            for (size_t i = 0; i < fig->n_members; i++)
                if (!gs_paper_member_present(&paper, 0, i, out_dir))
                    skip[paper.items[fig->first_item + i].sim] = 0;
            gs_batch_pool pool = {.command = "batch",
                                  .store = store_abs,
                                  .exe = exe,
                                  .argv = cmd,
                                  .argc = nc,
                                  .skip = skip,
                                  .jobs = (int)jobs,
                                  .quiet = quiet};
            gs_batch_report rep;
            s = gs_batch_run(&paper, &pool, &rep);
            free(skip);
        }
        if (s == GS_ERR_INTERRUPTED) {
            fprintf(stderr, "granseg batch: %s\n", gs_last_error());
            code = GS_EXIT_INTERRUPTED;
        } else {
            /* the figure from whatever finished, failed members or not */
            int failed = s != GS_OK;
            if (failed)
                fprintf(stderr, "granseg batch: %s\n", gs_last_error());
            s = gs_paper_draw_batch(&paper, 0, &opt, -1);
            if (!s && failed)
                code = GS_EXIT_FAILED;
            if (!s && !quiet)
                fprintf(stderr, "granseg batch: wrote %s/\n", out_dir);
        }
    }
    if (!code && s) {
        fprintf(stderr, "granseg batch: %s\n", gs_last_error());
        code = s == GS_ERR_INTERRUPTED ? GS_EXIT_INTERRUPTED : GS_EXIT_FAILED;
    } else if (code == GS_EXIT_FAILED && s) {
        fprintf(stderr, "granseg batch: %s\n", gs_last_error());
    }
    free(cmd);
    gs_paper_free(&paper);
    gs_cli_args_free(&args);
    return code < 0 ? GS_EXIT_OK : code;
}
