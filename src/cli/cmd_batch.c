/* granseg batch: the options of a one-preset study (gs_study_execute runs it). */
#include <stdio.h>

#include "cli/commands.h"
#include "granseg/execute.h"
#include "granseg/pool.h"

enum { B_JOBS, B_CORES, B_STORE, B_SLURM, B_SUBMIT, B_COLLECT, B_MEMBER, B_SIM, B_LIST };
static const gs_cli_option batch_options[] = {
    {"--jobs", "-j", "N",
     "distinct simulations run at once on this computer, longest first, 1 to 4096 (default: one "
     "per core)"},
    {"--cores", NULL, "N",
     "the cores the simulations running at once share, 1 to 4096: a member with "
     "method.threads = 0 runs N / jobs threads, at least 1 (N itself with --sim or --member; "
     "default: the cores this process may run on)"},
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
    GS_CLI_OPTIONS(batch_options),
    .set_help = "overrides one preset key in every member (repeatable);\n"
                "sweep.section.key=START:STOP:STEP or sweep.section.key=V1,V2 changes the sweep",
    .out_help = "the batch directory (default output/<preset name>)",
    .quiet_help = GS_CLI_QUIET_NO_PROGRESS,
    .min_positional = 1,
    .max_positional = 1,
    .exit_codes = GS_CLI_EXIT_OK
    "1    a member's simulation failed (the figure is still made from the members that\n"
    "     finished), or the aggregation or a Slurm submission failed\n" GS_CLI_EXIT_USAGE
        GS_CLI_EXIT_STUDY_INTERRUPTED,
};

int gs_cli_batch(int argc, char **argv)
{
    gs_cli_args args;
    int code = gs_cli_parse(&gs_cli_batch_command, argc, argv, &args);
    gs_study_request req = {.command = "batch",
                            .presets = code ? NULL : args.positional,
                            .n_presets = 1,
                            .sets = args.sets,
                            .n_sets = args.n_sets,
                            .out_dir = args.out,
                            .quiet = args.quiet};
    /* one action: --list before --member, --sim, --slurm and --collect, in that order */
    static const gs_study_action actions[] = {
        [B_COLLECT] = GS_STUDY_DRAW, [B_SLURM] = GS_STUDY_SLURM,   [B_SUBMIT] = GS_STUDY_SLURM,
        [B_SIM] = GS_STUDY_SIM,      [B_MEMBER] = GS_STUDY_MEMBER, [B_LIST] = GS_STUDY_LIST};
    static const int rank[] = {[GS_STUDY_DRAW] = 1,
                               [GS_STUDY_SLURM] = 2,
                               [GS_STUDY_SIM] = 3,
                               [GS_STUDY_MEMBER] = 4,
                               [GS_STUDY_LIST] = 5};
    long index[2] = {0, 0}; /* --sim, --member */
    for (size_t i = 0; !code && i < args.n_matches; i++) {
        const gs_cli_match *m = &args.matches[i];
        if (m->option == B_JOBS) {
            if (!gs_cli_parse_long("batch", "-j", m->value, 1, 4096, &req.jobs))
                code = GS_EXIT_USAGE;
        } else if (m->option == B_CORES) {
            if (!gs_cli_parse_long("batch", "--cores", m->value, 1, 4096, &req.cores))
                code = GS_EXIT_USAGE;
        } else if (m->option == B_STORE) {
            req.store = m->value;
        } else if (rank[actions[m->option]] > rank[req.action]) {
            req.action = actions[m->option];
        }
        req.submit |= m->option == B_SUBMIT;
        if ((m->option == B_MEMBER || m->option == B_SIM) &&
            !gs_cli_parse_long("batch", m->option == B_SIM ? "--sim" : "--member", m->value, 0,
                               1000000000L, &index[m->option == B_MEMBER]))
            code = GS_EXIT_USAGE;
    }
    req.index = index[req.action == GS_STUDY_MEMBER];
    /* from the start: a signal while the members load still stops the run cleanly */
    if (!code && req.action != GS_STUDY_LIST)
        gs_cli_catch_stop_signals(gs_pool_request_stop);
    code = gs_cli_study_execute(&req, code);
    gs_cli_args_free(&args);
    return code < 0 ? GS_EXIT_OK : code;
}
