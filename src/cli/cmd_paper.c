/* granseg paper: the options of the figure set's study (gs_study_execute runs it). */
#include <stdio.h>

#include "cli/commands.h"
#include "granseg/execute.h"
#include "granseg/pool.h"

enum { P_FIGURES, P_PRESETS, P_STORE, P_JOBS, P_CORES, P_SLURM, P_SUBMIT, P_SIM, P_DRAW };
static const gs_cli_option paper_options[] = {
    {"--figures", NULL, "LIST",
     "the figures to make, by number: 1,3-6 (default: every figNN_*.ini of the presets)"},
    {"--presets", NULL, "DIR", "where the figNN_*.ini presets are (default: presets)"},
    {"--store", NULL, "DIR", "the run store (default: output/runs)"},
    {"--jobs", "-j", "N",
     "distinct simulations run at once, longest first, 1 to 4096 (default: one per core)"},
    {"--cores", NULL, "N",
     "the cores the simulations running at once share, 1 to 4096: a member with "
     "method.threads = 0 runs N / jobs threads, at least 1 (N itself with --sim; default: the "
     "cores this process may run on)"},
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
    GS_CLI_OPTIONS(paper_options),
    .set_help = "overrides one preset key in every figure's members (repeatable), as for batch",
    .out_help = "where the figures are drawn, DIR/figNN/ (default output/paper)",
    .quiet_help = GS_CLI_QUIET_NO_PROGRESS,
    .min_positional = 0,
    .max_positional = 4096,
    .exit_codes = GS_CLI_EXIT_OK
    "1    a simulation failed, or drawing a figure or a Slurm submission failed\n" GS_CLI_EXIT_USAGE
        GS_CLI_EXIT_STUDY_INTERRUPTED,
};

int gs_cli_paper(int argc, char **argv)
{
    gs_cli_args args;
    int code = gs_cli_parse(&gs_cli_paper_command, argc, argv, &args);
    gs_study_request req = {.command = "paper",
                            .presets = !code && args.n_positional ? args.positional : NULL,
                            .n_presets = args.n_positional,
                            .sets = args.sets,
                            .n_sets = args.n_sets,
                            .out_dir = args.out,
                            .quiet = args.quiet};
    /* from the start: a signal while the presets load still stops the run cleanly */
    if (!code)
        gs_cli_catch_stop_signals(gs_pool_request_stop);
    /* one action: --sim before --draw before --slurm */
    static const gs_study_action actions[] = {[P_SLURM] = GS_STUDY_SLURM,
                                              [P_SUBMIT] = GS_STUDY_SLURM,
                                              [P_DRAW] = GS_STUDY_DRAW,
                                              [P_SIM] = GS_STUDY_SIM};
    static const int rank[] = {[GS_STUDY_SLURM] = 1, [GS_STUDY_DRAW] = 2, [GS_STUDY_SIM] = 3};
    for (size_t i = 0; !code && i < args.n_matches; i++) {
        const gs_cli_match *m = &args.matches[i];
        if (m->option == P_FIGURES)
            req.figures = m->value;
        else if (m->option == P_PRESETS)
            req.presets_dir = m->value;
        else if (m->option == P_STORE)
            req.store = m->value;
        else if (m->option == P_JOBS &&
                 !gs_cli_parse_long("paper", "-j", m->value, 1, 4096, &req.jobs))
            code = GS_EXIT_USAGE;
        else if (m->option == P_CORES &&
                 !gs_cli_parse_long("paper", "--cores", m->value, 1, 4096, &req.cores))
            code = GS_EXIT_USAGE;
        else if (m->option == P_SIM &&
                 !gs_cli_parse_long("paper", "--sim", m->value, 0, 1000000000L, &req.index))
            code = GS_EXIT_USAGE;
        if (m->option >= P_SLURM && rank[actions[m->option]] > rank[req.action])
            req.action = actions[m->option];
        req.submit |= m->option == P_SUBMIT;
    }
    code = gs_cli_study_execute(&req, code);
    gs_cli_args_free(&args);
    return code < 0 ? GS_EXIT_OK : code;
}
