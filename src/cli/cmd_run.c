#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "granseg/fs_util.h"
#include "granseg/scene.h"

static void on_signal(int sig)
{
    (void)sig;
    gs_scene_request_stop();
}

static void run_usage(FILE *out)
{
    fprintf(out,
            "usage: granseg run PRESET [--set section.key=value ...] [--out DIR] [--seed N] "
            "[--force] [--quiet]\n"
            "       granseg run --resume DIR [--quiet]\n\n"
            "A new run refuses a DIR that holds another run's products; --force removes them\n"
            "first. --resume continues DIR's run exactly as its params.ini and checkpoint.bin\n"
            "describe it: it takes no PRESET, --set, --seed or --out.\n");
}

/* Shared by run and info: PRESET, --set, --seed. Returns 0 on success, else an exit code. */
int gs_cli_load_scene(int argc, char **argv, gs_scene *scene, const char **out_dir, int *resume,
                      int *quiet, int *force)
{
    const char *preset = NULL, *resume_dir = NULL, *seed = NULL;
    char **sets = calloc((size_t)argc + 2, sizeof *sets);
    size_t n_sets = 0;
    int code = 0;
    for (int i = 1; i < argc && !code; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--set") == 0 && i + 1 < argc)
            sets[n_sets++] = argv[++i];
        else if (strncmp(a, "--set=", 6) == 0)
            sets[n_sets++] = argv[i] + 6;
        else if (strcmp(a, "--out") == 0 && i + 1 < argc && out_dir)
            *out_dir = argv[++i];
        else if (strcmp(a, "--seed") == 0 && i + 1 < argc)
            seed = argv[++i];
        else if (strcmp(a, "--resume") == 0 && i + 1 < argc && resume)
            resume_dir = argv[++i];
        else if (strcmp(a, "--quiet") == 0 && quiet)
            *quiet = 1;
        else if (strcmp(a, "--force") == 0 && force)
            *force = 1;
        else if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            run_usage(stdout);
            code = -1;
        } else if (a[0] != '-' && !preset)
            preset = a;
        else {
            fprintf(stderr, "granseg %s: unexpected argument '%s'\n", argv[0], a);
            run_usage(stderr);
            code = 2;
        }
    }
    static char resume_preset[1100], seed_set[64];
    if (!code && resume_dir) {
        if (preset) {
            fprintf(stderr, "granseg run: give a PRESET or --resume DIR, not both\n");
            code = 2;
        } else if (n_sets || seed || *out_dir || (force && *force)) {
            /* the checkpoint holds the run's definition: a change would resume another run */
            fprintf(stderr,
                    "granseg run: --resume continues %s exactly as its params.ini says; it takes "
                    "no %s (start a new run for other values)\n",
                    resume_dir,
                    n_sets     ? "--set"
                    : seed     ? "--seed"
                    : *out_dir ? "--out"
                               : "--force");
            code = 2;
        }
        snprintf(resume_preset, sizeof resume_preset, "%s/params.ini", resume_dir);
        preset = resume_preset;
        *out_dir = resume_dir;
        *resume = 1;
    }
    if (!code && !preset) {
        run_usage(stderr);
        code = 2;
    }
    if (!code && seed) {
        snprintf(seed_set, sizeof seed_set, "run.seed=%s", seed);
        sets[n_sets++] = seed_set;
    }
    if (!code && gs_scene_load(preset, sets, n_sets, scene) != GS_OK) {
        fprintf(stderr, "granseg: %s\n", gs_last_error());
        code = 1;
    }
    free(sets);
    return code;
}

int gs_cli_run(int argc, char **argv)
{
    /* handlers first, so that a signal during start-up still ends in a checkpoint */
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    static gs_scene scene;
    const char *out_dir = NULL;
    int resume = 0, quiet = 0, force = 0;
    int code = gs_cli_load_scene(argc, argv, &scene, &out_dir, &resume, &quiet, &force);
    if (code)
        return code < 0 ? 0 : code;
    static char default_dir[512];
    if (!out_dir) {
        snprintf(default_dir, sizeof default_dir, "output/%s", scene.name);
        out_dir = default_dir;
    }
    gs_run_options opt = {.out_dir = out_dir, .resume = resume, .quiet = quiet, .force = force};
    gs_status s = gs_scene_run(&scene, &opt);
    if (s == GS_ERR_INTERRUPTED) {
        fprintf(stderr, "\ngranseg run: %s\n", gs_last_error());
        return 130;
    }
    if (s) {
        fprintf(stderr, "\ngranseg run: %s\n", gs_last_error());
        return 1;
    }
    if (!quiet)
        fprintf(stderr, "granseg run: wrote %s/\n", out_dir);
    return 0;
}

int gs_cli_info(int argc, char **argv)
{
    static gs_scene scene;
    int code = gs_cli_load_scene(argc, argv, &scene, NULL, NULL, NULL, NULL);
    if (code)
        return code < 0 ? 0 : code;
    gs_scene_print_info(&scene, stdout);
    return 0;
}
