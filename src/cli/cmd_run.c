#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "granseg/clock.h"
#include "granseg/fs_util.h"
#include "granseg/path.h"
#include "granseg/plan.h"
#include "granseg/report.h"
#include "granseg/scene.h"

enum { RUN_SEED, RUN_RESUME, RUN_FORCE };
static const gs_cli_option run_options[] = {
    {"--seed", NULL, "N", "random seed, the same as --set run.seed=N (0 to 4294967295)"},
    {"--resume", NULL, "DIR",
     "continue the interrupted run in DIR from DIR/checkpoint.bin, with DIR/params.ini\n"
     "as its preset; the products come out byte for byte as an uninterrupted run's;\n"
     "it takes no PRESET, --set, --seed, --out or --force (the checkpoint holds the\n"
     "run's definition)"},
    {"--force", NULL, NULL,
     "a new run into a DIR that holds another run's products removes those products\n"
     "first (without it such a DIR is refused, naming what is there)"},
};

const gs_cli_command gs_cli_run_command = {
    .name = "run",
    .synopsis = "PRESET [--seed N] [--force] [--set section.key=value]... [--out DIR] [--quiet]\n"
                "--resume DIR [--quiet]",
    .description =
        "Runs the simulation a preset describes and writes into DIR what its [output]\n"
        "products name: params.ini (every resolved value), series.csv, traj.xyz, frames,\n"
        "movie, figure, plots. SIGINT or SIGTERM saves DIR/checkpoint.bin and exits 130;\n"
        "--resume continues from it.",
    GS_CLI_OPTIONS(run_options),
    .set_help = GS_CLI_SET_AFTER_BASE ";\n`granseg keys` lists the keys",
    .out_help = "the run directory (default output/<preset name>)",
    .quiet_help = "no progress line and " GS_CLI_QUIET_NO_CLOSING,
    .min_positional = 0,
    .max_positional = 1,
    .exit_codes = GS_CLI_EXIT_OK GS_CLI_EXIT_FAILED GS_CLI_EXIT_USAGE GS_CLI_EXIT_INTERRUPTED
    " (a checkpoint is saved: resume with --resume DIR)",
};

enum { INFO_SEED };
static const gs_cli_option info_options[] = {
    {"--seed", NULL, "N", "random seed, the same as --set run.seed=N (0 to 4294967295)"},
};

const gs_cli_command gs_cli_info_command = {
    .name = "info",
    .synopsis = "PRESET [--seed N] [--set section.key=value]... [--out DIR] [--quiet]",
    .description =
        "Prints, without running anything, where `granseg run` would write, the preset's\n"
        "derived numbers (N, compacity, relaxation times, lone-particle amplitudes, the\n"
        "update interval), what the run computes and its estimated cost, and every\n"
        "resolved key in the INI form of params.ini.",
    GS_CLI_OPTIONS(info_options),
    .set_help = GS_CLI_SET_AFTER_BASE,
    .out_help = "the run directory to report, as `granseg run --out DIR` would use it\n"
                "(default output/<preset name>); nothing is written",
    .quiet_help = GS_CLI_QUIET_RESULT_ONLY("info"),
    .min_positional = 1,
    .max_positional = 1,
    .exit_codes = GS_CLI_EXIT_OK GS_CLI_EXIT_USAGE,
};

int gs_cli_check_seed(const char *command, const char *text)
{
    long seed;
    return gs_cli_parse_long(command, "--seed", text, 0, 4294967295L, &seed);
}

int gs_cli_load_preset(const char *command, const char *preset, const gs_cli_args *args,
                       const char *seed, gs_scene *scene)
{
    static char seed_set[64];
    char **sets = calloc(args->n_sets + 1, sizeof *sets);
    if (!sets) {
        fprintf(stderr, "granseg %s: out of memory\n", command);
        return GS_EXIT_FAILED;
    }
    size_t n = args->n_sets;
    memcpy(sets, args->sets, n * sizeof *sets);
    if (seed) {
        if (!gs_cli_check_seed(command, seed)) {
            free(sets);
            return GS_EXIT_USAGE;
        }
        snprintf(seed_set, sizeof seed_set, "run.seed=%s", seed);
        sets[n++] = seed_set;
    }
    int code = GS_EXIT_OK;
    gs_status s = gs_scene_load(preset, sets, n, scene);
    if (s) {
        fprintf(stderr, "granseg %s: %s\n", command, gs_last_error());
        /* a stop request while a long init.file was read is an interruption, not bad input */
        code = s == GS_ERR_INTERRUPTED ? GS_EXIT_INTERRUPTED : GS_EXIT_USAGE;
    }
    free(sets);
    return code;
}

int gs_cli_run(int argc, char **argv)
{
    double wall0 = gs_wall_seconds();
    /* handlers first, so that a signal during start-up still ends in a checkpoint */
    gs_cli_catch_stop_signals(gs_scene_request_stop);
    gs_cli_args args;
    int code = gs_cli_parse(&gs_cli_run_command, argc, argv, &args);
    const char *seed = NULL, *resume_dir = NULL;
    int force = 0;
    for (size_t i = 0; !code && i < args.n_matches; i++) {
        if (args.matches[i].option == RUN_SEED)
            seed = args.matches[i].value;
        else if (args.matches[i].option == RUN_FORCE)
            force = 1;
        else
            resume_dir = args.matches[i].value;
    }
    static char resume_preset[PATH_MAX];
    const char *preset = args.n_positional ? args.positional[0] : NULL;
    const char *out_dir = args.out;
    if (!code && resume_dir) {
        if (preset || args.out || args.n_sets || seed || force) {
            /* the checkpoint holds the run's definition: a change would resume another run */
            fprintf(stderr,
                    "granseg run: --resume continues %s exactly as its params.ini says; it takes "
                    "no %s (start a new run for other values)\n",
                    resume_dir,
                    preset        ? "PRESET"
                    : args.out    ? "--out"
                    : args.n_sets ? "--set"
                    : seed        ? "--seed"
                                  : "--force");
            code = GS_EXIT_USAGE;
        }
        if (!code && gs_path_join(resume_preset, sizeof resume_preset, resume_dir, "params.ini")) {
            fprintf(stderr, "granseg run: --resume: %s\n", gs_last_error());
            code = GS_EXIT_USAGE;
        }
        preset = resume_preset;
        out_dir = resume_dir;
    } else if (!code && !preset) {
        fprintf(stderr, "granseg run: give a PRESET, or --resume DIR\n");
        gs_cli_print_usage(&gs_cli_run_command, stderr);
        code = GS_EXIT_USAGE;
    }
    static gs_scene scene;
    if (!code)
        code = gs_cli_load_preset("run", preset, &args, seed, &scene);
    /* the resumed run is the preset's, not "params": its plots carry the same title */
    if (!code && resume_dir)
        gs_scene_params_name(preset, scene.name, sizeof scene.name);
    int quiet = args.quiet;
    gs_cli_args_free(&args);
    if (code)
        return code < 0 ? GS_EXIT_OK : code;
    static char default_dir[PATH_MAX];
    if (!out_dir) {
        if (gs_path_join(default_dir, sizeof default_dir, "output", scene.name)) {
            fprintf(stderr, "granseg run: %s\n", gs_last_error());
            return GS_EXIT_USAGE;
        }
        out_dir = default_dir;
    }
    if (resume_dir) {
        /* a checkpoint.bin that is no regular file of the run's size is refused as an input,
           before the directory is locked; one that is missing or damaged is the runner's to
           report */
        char checkpoint[PATH_MAX];
        FILE *f = NULL;
        gs_status c = gs_path_join(checkpoint, sizeof checkpoint, resume_dir, "checkpoint.bin");
        if (!c)
            c = gs_fs_open_input(checkpoint, "checkpoint", gs_scene_checkpoint_max_bytes(&scene),
                                 &f, NULL);
        if (f)
            fclose(f);
        if (c && c != GS_ERR_IO) {
            fprintf(stderr, "granseg run: --resume: %s\n", gs_last_error());
            return GS_EXIT_USAGE;
        }
    }
    gs_run_options opt = {
        .out_dir = out_dir, .resume = resume_dir != NULL, .quiet = quiet, .force = force};
    gs_status s = gs_scene_run(&scene, &opt);
    if (s == GS_ERR_INTERRUPTED) {
        fprintf(stderr, "\ngranseg run: %s\n", gs_last_error());
        return GS_EXIT_INTERRUPTED;
    }
    if (s) {
        fprintf(stderr, "\ngranseg run: %s\n", gs_last_error());
        return GS_EXIT_FAILED;
    }
    /* the page, last: its provenance holds the whole command's cost beside the plan's */
    gs_provenance prov;
    gs_provenance_measure("run", gs_wall_seconds() - wall0, &prov);
    gs_plan plan;
    gs_plan_make(&scene, &plan);
    prov.estimate_s = gs_plan_cost(&plan);
    s = gs_provenance_write(out_dir, &prov);
    if (!s)
        s = gs_report_write(out_dir);
    if (s) {
        fprintf(stderr, "granseg run: %s\n", gs_last_error());
        return GS_EXIT_FAILED;
    }
    if (!quiet)
        fprintf(stderr, "granseg run: wrote %s/ (the page: %s/index.html)\n", out_dir, out_dir);
    return GS_EXIT_OK;
}

int gs_cli_info(int argc, char **argv)
{
    static gs_scene scene;
    gs_cli_args args;
    int code = gs_cli_parse(&gs_cli_info_command, argc, argv, &args);
    const char *seed = NULL;
    for (size_t i = 0; !code && i < args.n_matches; i++)
        seed = args.matches[i].value;
    if (!code)
        code = gs_cli_load_preset("info", args.positional[0], &args, seed, &scene);
    if (!code) {
        if (args.out)
            printf("output %s/\n", args.out);
        else
            printf("output output/%s/\n", scene.name);
        gs_scene_print_info(&scene, stdout);
    }
    gs_cli_args_free(&args);
    return code < 0 ? GS_EXIT_OK : code;
}
