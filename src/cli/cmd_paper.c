/* granseg paper: the figure presets as one study, each distinct simulation run once in the run
   store, then every figure drawn from it. */
#include <dirent.h>
#include <errno.h>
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

/* Without SA_RESTART, so that a signal interrupts the wait for a simulation's process. */
static void catch_stop_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

enum { P_FIGURES, P_PRESETS, P_STORE, P_JOBS, P_SLURM, P_SUBMIT, P_SIM, P_DRAW };
static const gs_cli_option paper_options[] = {
    {"--figures", NULL, "LIST",
     "the figures to make, by number: 1,3-6 (default: every figNN_*.ini of the presets)"},
    {"--presets", NULL, "DIR", "where the figNN_*.ini presets are (default: presets)"},
    {"--store", NULL, "DIR", "the run store (default: output/runs)"},
    {"--jobs", "-j", "N",
     "distinct simulations run at once, longest first, 1 to 4096 (default: one per core)"},
    {"--slurm", NULL, NULL,
     "write DIR/paper.sbatch (a job array, one task per distinct simulation) and\n"
     "DIR/draw.sbatch (draws the figures after the array) instead of running"},
    {"--submit", NULL, NULL, "as --slurm, and submit both with sbatch (the draw after the array)"},
    {"--sim", NULL, "K",
     "run distinct simulation K only (0-based, as the plan numbers them; a Slurm task)"},
    {"--draw", NULL, NULL, "draw the figures from the store; run nothing"},
};

const gs_cli_command gs_cli_paper_command = {
    .name = "paper",
    .synopsis = "[--figures LIST] [--set section.key=value]... [-j N] [--out DIR] [--quiet]\n"
                "PRESET... [--set section.key=value]... [-j N] [--out DIR] [--quiet]\n"
                "... --slurm [--submit]\n"
                "... --sim K\n"
                "... --draw",
    .description =
        "Makes the figure set: expands every figure preset into its members, merges the\n"
        "members that share a simulation (the same definition and seed), runs each distinct\n"
        "simulation once in the run store with every member's measures, intervals and images\n"
        "attached, then draws every figure from the store into DIR/figNN/, as `granseg batch`\n"
        "(or `granseg run`, for a preset without [sweep]) of that preset writes into its --out.\n"
        "`granseg plan` of the same presets prints the plan. A stored simulation is reused:\n"
        "an interrupted one resumes from its checkpoints, a finished one is not run again.\n"
        "Preset files named on the command line are the set instead of the figure presets\n"
        "(each drawn into DIR/<its name>/, or DIR/figNN/ for a figNN_*.ini).",
    .options = paper_options,
    .n_options = sizeof paper_options / sizeof paper_options[0],
    .set_help = "overrides one preset key in every figure's members (repeatable), as for batch",
    .out_help = "where the figures are drawn, DIR/figNN/ (default output/paper)",
    .quiet_help = "no progress lines and no closing message on stderr; errors are still printed",
    .min_positional = 0,
    .max_positional = 4096,
    .exit_codes = GS_CLI_EXIT_OK
    "1    a simulation failed, or drawing a figure or a Slurm submission failed\n" GS_CLI_EXIT_USAGE
        GS_CLI_EXIT_INTERRUPTED " (each running simulation saves its checkpoints)",
};

/* Reads "1,3-6" into wanted[1..99]. */
static int parse_figures(const char *text, int *wanted)
{
    const char *c = text;
    while (*c) {
        char *end;
        long a = strtol(c, &end, 10), b = a;
        if (end == c)
            return 0;
        c = end;
        if (*c == '-') {
            b = strtol(c + 1, &end, 10);
            if (end == c + 1)
                return 0;
            c = end;
        }
        if (a < 1 || b > 99 || a > b)
            return 0;
        for (long k = a; k <= b; k++)
            wanted[k] = 1;
        if (*c == ',')
            c++;
        else if (*c)
            return 0;
    }
    return 1;
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* The figNN_*.ini files of `dir` that `wanted` names (every one when `any`), sorted. */
static int find_presets(const char *dir, const int *wanted, int any, char ***out, size_t *n)
{
    DIR *d = opendir(dir);
    if (!d) {
        fprintf(stderr, "granseg paper: --presets %s: cannot open the directory\n", dir);
        return GS_EXIT_USAGE;
    }
    char **list = NULL;
    size_t k = 0;
    int found[100] = {0};
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        const char *nm = e->d_name;
        size_t len = strlen(nm);
        if (strncmp(nm, "fig", 3) != 0 || len < 10 || nm[3] < '0' || nm[3] > '9' || nm[4] < '0' ||
            nm[4] > '9' || nm[5] != '_' || strcmp(nm + len - 4, ".ini") != 0)
            continue;
        int num = (nm[3] - '0') * 10 + (nm[4] - '0');
        if (!any && !wanted[num])
            continue;
        found[num] = 1;
        char **l = realloc(list, (k + 1) * sizeof *l);
        if (!l)
            break;
        list = l;
        size_t size = strlen(dir) + len + 2;
        list[k] = malloc(size);
        if (!list[k])
            break;
        snprintf(list[k++], size, "%s/%s", dir, nm);
    }
    closedir(d);
    qsort(list, k, sizeof *list, by_name);
    *out = list;
    *n = k;
    for (int num = 1; !any && num < 100; num++)
        if (wanted[num] && !found[num]) {
            fprintf(stderr, "granseg paper: --figures: no fig%02d_*.ini in %s\n", num, dir);
            return GS_EXIT_USAGE;
        }
    if (k == 0) {
        fprintf(stderr, "granseg paper: no figNN_*.ini presets in %s\n", dir);
        return GS_EXIT_USAGE;
    }
    return 0;
}

/* The preset files named on the command line, as absolute paths (the simulations' processes
   and Slurm tasks may start elsewhere). */
static int absolute_presets(const char **names, size_t n, char ***out, size_t *n_out)
{
    char **list = calloc(n, sizeof *list);
    if (!list)
        return GS_EXIT_FAILED;
    *out = list;
    for (size_t i = 0; i < n; i++) {
        char abs[PATH_MAX];
        if (!realpath(names[i], abs)) {
            fprintf(stderr, "granseg paper: %s: %s\n", names[i], strerror(errno));
            return GS_EXIT_USAGE;
        }
        list[i] = strdup(abs);
        if (!list[i])
            return GS_EXIT_FAILED;
        *n_out = i + 1;
    }
    return 0;
}

/* An absolute path for a directory that the scripts and the simulations' processes name
   (they may start elsewhere): created first, so that realpath can resolve it. */
static int absolute_dir(const char *dir, char *abs)
{
    if (gs_fs_mkdir_p(dir) || !realpath(dir, abs)) {
        fprintf(stderr, "granseg paper: %s: cannot create or resolve the directory\n", dir);
        return 0;
    }
    return 1;
}

int gs_cli_paper(int argc, char **argv)
{
    gs_cli_args args;
    int code = gs_cli_parse(&gs_cli_paper_command, argc, argv, &args);
    const char *figures = NULL, *presets_dir = "presets", *store = "output/runs";
    const char *out_dir = args.out ? args.out : "output/paper";
    int slurm = 0, do_submit = 0, draw_only = 0, presets_dir_given = 0;
    long jobs = 0, sim = -1;
    int wanted[100] = {0};
    /* from the start: a signal while the presets load still stops the run cleanly */
    if (!code)
        catch_stop_signals();
    for (size_t i = 0; !code && i < args.n_matches; i++) {
        const gs_cli_match *m = &args.matches[i];
        switch (m->option) {
        case P_FIGURES:
            figures = m->value;
            if (!parse_figures(figures, wanted)) {
                fprintf(stderr,
                        "granseg paper: --figures %s: not a list of figure numbers 1 to 99 "
                        "(1,3-6)\n",
                        figures);
                code = GS_EXIT_USAGE;
            }
            break;
        case P_PRESETS:
            presets_dir = m->value;
            presets_dir_given = 1;
            break;
        case P_STORE:
            store = m->value;
            break;
        case P_JOBS:
            if (!gs_cli_parse_long("paper", "-j", m->value, 1, 4096, &jobs))
                code = GS_EXIT_USAGE;
            break;
        case P_SLURM:
            slurm = 1;
            break;
        case P_SUBMIT:
            do_submit = slurm = 1;
            break;
        case P_SIM:
            if (!gs_cli_parse_long("paper", "--sim", m->value, 0, 1000000000L, &sim))
                code = GS_EXIT_USAGE;
            break;
        default:
            draw_only = 1;
        }
    }
    char **presets = NULL;
    size_t n_presets = 0;
    int named = !code && args.n_positional > 0;
    if (named && (figures || presets_dir_given)) {
        fprintf(stderr, "granseg paper: preset files and --figures or --presets exclude each "
                        "other: name the presets, or pick figures\n");
        code = GS_EXIT_USAGE;
    }
    if (!code && named)
        code = absolute_presets(args.positional, args.n_positional, &presets, &n_presets);
    else if (!code)
        code = find_presets(presets_dir, wanted, figures == NULL, &presets, &n_presets);
    static gs_paper paper;
    if (!code &&
        gs_paper_load((const char *const *)presets, n_presets, args.sets, args.n_sets, &paper)) {
        fprintf(stderr, "granseg paper: %s\n", gs_last_error());
        code = GS_EXIT_USAGE;
    }
    static char store_abs[PATH_MAX], out_abs[PATH_MAX], presets_abs[PATH_MAX], exe[PATH_MAX];
    if (!code && (!absolute_dir(store, store_abs) || !absolute_dir(out_dir, out_abs) ||
                  (!named && !realpath(presets_dir, presets_abs))))
        code = GS_EXIT_FAILED;
    if (!code) {
        ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
        if (len <= 0) {
            fprintf(stderr, "granseg paper: cannot read /proc/self/exe\n");
            code = GS_EXIT_FAILED;
        } else {
            exe[len] = 0;
        }
    }
    /* the command line each simulation's process (or Slurm task) runs, with absolute paths */
    char **cmd = calloc(2 * args.n_sets + n_presets + 16, sizeof *cmd);
    size_t nc = 0;
    if (!code && !cmd)
        code = GS_EXIT_FAILED;
    if (!code) {
        cmd[nc++] = exe;
        cmd[nc++] = (char *)"paper";
        if (named) {
            for (size_t i = 0; i < n_presets; i++)
                cmd[nc++] = presets[i];
        } else {
            cmd[nc++] = (char *)"--presets";
            cmd[nc++] = presets_abs;
        }
        cmd[nc++] = (char *)"--store";
        cmd[nc++] = store_abs;
        cmd[nc++] = (char *)"--out";
        cmd[nc++] = out_abs;
        if (figures) {
            cmd[nc++] = (char *)"--figures";
            cmd[nc++] = (char *)figures;
        }
        for (size_t i = 0; i < args.n_sets; i++) {
            cmd[nc++] = (char *)"--set";
            cmd[nc++] = args.sets[i];
        }
    }
    if (!code && jobs == 0) {
        long cores = sysconf(_SC_NPROCESSORS_ONLN);
        jobs = cores > 0 ? cores : 1;
    }
    gs_status s = GS_OK;
    if (!code && sim >= 0) {
        s = gs_paper_run_sim(&paper, (size_t)sim, store_abs, args.quiet);
    } else if (!code && draw_only) {
        s = gs_paper_draw(&paper, store_abs, out_abs, args.sets, args.n_sets, args.quiet);
    } else if (!code && slurm) {
        s = gs_paper_write_slurm(&paper, out_abs, cmd, nc, do_submit, args.quiet);
        if (!s && !do_submit && !args.quiet)
            fprintf(stderr, "granseg paper: wrote %s/paper.sbatch (%zu tasks) and %s/draw.sbatch\n",
                    out_dir, paper.n_sims, out_dir);
    } else if (!code) {
        if (!args.quiet)
            fprintf(stderr,
                    "granseg paper: %zu figures, distinct simulations = %zu (of %zu members), "
                    "estimated cost = %.1e s shared, %.1e s separately\n",
                    paper.n_figures, paper.n_sims, paper.n_items, paper.cost_shared,
                    paper.cost_separate);
        gs_batch_pool pool = {.command = "paper",
                              .store = store_abs,
                              .exe = exe,
                              .argv = cmd,
                              .argc = nc,
                              .jobs = (int)jobs,
                              .quiet = args.quiet};
        gs_batch_report rep;
        s = gs_batch_run(&paper, &pool, &rep);
        if (!s)
            s = gs_paper_draw(&paper, store_abs, out_abs, args.sets, args.n_sets, args.quiet);
        if (!s && !args.quiet)
            fprintf(stderr, "granseg paper: wrote %s/\n", out_dir);
    }
    if (!code && s) {
        fprintf(stderr, "granseg paper: %s\n", gs_last_error());
        code = s == GS_ERR_INTERRUPTED ? GS_EXIT_INTERRUPTED
               : s == GS_ERR_INVALID   ? GS_EXIT_USAGE
                                       : GS_EXIT_FAILED;
    }
    free(cmd);
    for (size_t i = 0; i < n_presets; i++)
        free(presets[i]);
    free(presets);
    gs_paper_free(&paper);
    gs_cli_args_free(&args);
    return code < 0 ? GS_EXIT_OK : code;
}
