/* granseg plan: what a preset will compute, how often, and roughly how long it takes; for a
   preset with a [sweep], also its members and their total. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"
#include "granseg/calibration.h"
#include "granseg/plan.h"
#include "granseg/study.h"
#include "granseg/sweep.h"

static const gs_cli_option plan_options[] = {
    {"--store", NULL, "DIR",
     "also print, for every distinct simulation that run store DIR holds finished, the CPU\n"
     "its processes took (recorded in its log.txt by `granseg batch`, `paper` and `claims`\n"
     "on cores) beside its estimate, and their totals (the plan's error on this host); and\n"
     "for each one stopped at its checkpoints, the share of its run done and the estimate\n"
     "of the rest"},
};

const gs_cli_command gs_cli_plan_command = {
    .name = "plan",
    .synopsis = "PRESET [--set section.key=value]... [--out DIR] [--quiet]\n"
                "PRESET PRESET... [--set section.key=value]... [--store DIR]",
    .description =
        "Prints, without running anything, what a preset computes: the measures, layers and\n"
        "sinks its products need, how often each is evaluated, and the estimated cost in\n"
        "CPU seconds of one core of this host; for a preset with a [sweep], also every\n"
        "member (its directory, compacity, overrides and cost) and their total. Of several\n"
        "presets (the figure set, as `granseg paper` runs it): every figure's members and\n"
        "the figures they share a simulation with, the distinct simulations, and the two\n"
        "lines `distinct simulations = S (of M members)` and\n"
        "`estimated cost = X s shared, Y s separately`. The last line names the host's\n"
        "calibration: the factor by which this host's CPU time differs from the cost model's,\n"
        "measured once (one to two seconds of a standard system) and cached per CPU model\n"
        "and commit in $XDG_CACHE_HOME/granseg/calibration.ini (default ~/.cache/granseg/),\n"
        "or in the file that GRANSEG_CALIBRATION names; GRANSEG_CALIBRATION=none gives the\n"
        "reference host's estimates without measuring. With --store, one preset is planned\n"
        "as several are.",
    GS_CLI_OPTIONS(plan_options),
    .set_help = "overrides one preset key (repeatable); sweep.section.key=... changes the sweep",
    .out_help = "the directory to report, as `granseg run` or `granseg batch` would use it\n"
                "(default output/<preset name>); nothing is written",
    .quiet_help =
        "no messages about the host's calibration (what is ignored, that it is measured);\n"
        "the result is printed as without it",
    .min_positional = 1,
    .max_positional = 4096,
    .exit_codes = GS_CLI_EXIT_OK GS_CLI_EXIT_USAGE,
};

/* The estimates are this host's CPU seconds: the cost model times the host's calibration. What
   it ignores and that it measures is said on stderr, unless quiet. */
static gs_status host_calibration(int quiet, gs_calibration *cal)
{
    gs_status s = gs_calibration_get("plan", quiet ? NULL : stderr, cal);
    if (s)
        fprintf(stderr, "granseg plan: %s\n", gs_last_error());
    return s;
}

int gs_cli_plan(int argc, char **argv)
{
    gs_cli_args args;
    int code = gs_cli_parse(&gs_cli_plan_command, argc, argv, &args);
    const char *store = NULL;
    for (size_t i = 0; !code && i < args.n_matches; i++)
        store = args.matches[i].value; /* --store, the only option */
    if (!code && (args.n_positional > 1 || store)) {
        static gs_study study;
        if (gs_study_load(args.positional, args.n_positional, args.sets, args.n_sets, &study)) {
            fprintf(stderr, "granseg plan: %s\n", gs_last_error());
            code = GS_EXIT_USAGE;
        } else {
            gs_calibration cal;
            if (host_calibration(args.quiet, &cal) == GS_OK) {
                gs_study_scale(&study, cal.factor);
                gs_study_print(&study, stdout);
                if (store)
                    gs_study_print_measured(&study, store, stdout);
                gs_calibration_print(&cal, stdout);
            } else {
                code = GS_EXIT_USAGE;
            }
            gs_study_free(&study);
        }
        gs_cli_args_free(&args);
        return code;
    }
    const char *preset = code ? NULL : args.positional[0];
    char **sets = args.sets;
    size_t n_sets = args.n_sets;
    static gs_scene scene;
    gs_sweep sweep;
    gs_member *members = NULL;
    size_t n = 0;
    if (!code && (gs_sweep_load(preset, sets, n_sets, &sweep) ||
                  gs_sweep_expand(&sweep, preset, sets, n_sets, &members, &n) ||
                  gs_scene_load_base(preset, sets, n_sets, &scene))) {
        fprintf(stderr, "granseg plan: %s\n", gs_last_error());
        code = GS_EXIT_USAGE;
    }
    gs_calibration cal;
    if (!code && host_calibration(args.quiet, &cal))
        code = GS_EXIT_USAGE;
    if (!code) {
        if (args.out)
            printf("output %s/\n", args.out);
        else
            printf("output output/%s/\n", scene.name);
        static gs_scene checked;
        if (gs_scene_load(preset, sets, n_sets, &checked) == GS_OK) {
            gs_plan plan;
            gs_plan_make(&checked, &plan);
            gs_plan_scale(&plan, cal.factor);
            printf("preset %s: N = %ld (n_c %ld, n_p %ld), C = %.6f, duration %.6g s\n",
                   checked.name, checked.sim.n_c + checked.sim.n_p, checked.sim.n_c,
                   checked.sim.n_p, gs_sim_def_compacity(&checked.sim), checked.run.duration);
            gs_plan_print(&plan, stdout);
        } else {
            /* a sweep's base need not be a scene by itself: its members replace the swept keys */
            printf("preset %s: the unswept base is not a scene by itself (%s); every member "
                   "below is\n",
                   scene.name, gs_last_error());
        }
        if (sweep.n_axes > 0 || sweep.runs > 1) {
            double total = 0;
            printf("\n[sweep]\nmembers = %zu (%ld run%s per value), aggregate = %s\n", n,
                   sweep.runs, sweep.runs > 1 ? "s" : "",
                   (const char *[]){"late", "series", "histogram", "none"}[sweep.aggregate]);
            for (size_t i = 0; i < n; i++) {
                members[i].cost *= cal.factor;
                total += members[i].cost;
                printf("%s: C = %.4f, est. %.3g s:", members[i].dir, members[i].compacity,
                       members[i].cost);
                for (size_t j = 0; j < members[i].n_sets; j++)
                    printf(" %s", members[i].sets[j]);
                printf("\n");
            }
            printf("estimated total = %.3g s of one core\n", total);
        }
        gs_calibration_print(&cal, stdout);
    }
    free(members);
    gs_cli_args_free(&args);
    return code < 0 ? GS_EXIT_OK : code;
}
