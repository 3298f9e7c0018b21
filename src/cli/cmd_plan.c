/* granseg plan: what a preset will compute, how often, and roughly how long it takes; for a
   preset with a [sweep], also its members and their total. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "granseg/batch.h"
#include "granseg/plan.h"

static void plan_usage(FILE *out)
{
    fprintf(out, "usage: granseg plan PRESET [--set section.key=value ...]\n");
}

int gs_cli_plan(int argc, char **argv)
{
    const char *preset = NULL;
    char **sets = calloc((size_t)argc + 1, sizeof *sets);
    size_t n_sets = 0;
    int code = 0;
    for (int i = 1; i < argc && !code; i++) {
        if (strcmp(argv[i], "--set") == 0 && i + 1 < argc)
            sets[n_sets++] = argv[++i];
        else if (strncmp(argv[i], "--set=", 6) == 0)
            sets[n_sets++] = argv[i] + 6;
        else if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            plan_usage(stdout);
            free(sets);
            return 0;
        } else if (argv[i][0] != '-' && !preset)
            preset = argv[i];
        else {
            fprintf(stderr, "granseg plan: unexpected argument '%s'\n", argv[i]);
            code = 2;
        }
    }
    if (!code && !preset) {
        plan_usage(stderr);
        code = 2;
    }
    static gs_scene scene;
    gs_sweep sweep;
    gs_member *members = NULL;
    size_t n = 0;
    if (!code && (gs_scene_load(preset, sets, n_sets, &scene) ||
                  gs_sweep_load(preset, sets, n_sets, &sweep) ||
                  gs_sweep_expand(&sweep, preset, sets, n_sets, &members, &n))) {
        fprintf(stderr, "granseg plan: %s\n", gs_last_error());
        code = 1;
    }
    if (!code) {
        gs_plan plan;
        gs_plan_make(&scene, &plan);
        printf("preset %s: N = %ld (n_c %ld, n_p %ld), C = %.6f, duration %.6g s\n", scene.name,
               scene.sim.n_c + scene.sim.n_p, scene.sim.n_c, scene.sim.n_p,
               gs_sim_def_compacity(&scene.sim), scene.run.duration);
        gs_plan_print(&plan, stdout);
        if (sweep.n_axes > 0 || sweep.runs > 1) {
            double total = 0;
            printf("\n[sweep]\nmembers = %zu (%ld run%s per value), aggregate = %s\n", n,
                   sweep.runs, sweep.runs > 1 ? "s" : "",
                   (const char *[]){"late", "series", "histogram", "none"}[sweep.aggregate]);
            for (size_t i = 0; i < n; i++) {
                total += members[i].cost;
                printf("%s: C = %.4f, est. %.3g s:", members[i].dir, members[i].compacity,
                       members[i].cost);
                for (size_t j = 0; j < members[i].n_sets; j++)
                    printf(" %s", members[i].sets[j]);
                printf("\n");
            }
            printf("estimated total = %.3g s of one core\n", total);
        }
    }
    free(members);
    free(sets);
    return code;
}
