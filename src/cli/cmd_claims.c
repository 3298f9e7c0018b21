/* granseg claims: the options of the claims' evaluation (gs_claims_execute does it). */
#include <stdio.h>
#include <string.h>

#include "cli/commands.h"
#include "granseg/claims.h"
#include "granseg/pool.h"

enum { C_STORE, C_JOBS, C_CORES, C_COLLECT, C_TESTS, C_PLAN, C_ONLY };
static const gs_cli_option claims_options[] = {
    {"--store", NULL, "DIR", "the run store (default: output/runs)"},
    {"--jobs", "-j", "N",
     "distinct simulations run at once, longest first, 1 to 4096 (default: one per core)"},
    {"--cores", NULL, "N",
     "the cores the simulations running at once share, 1 to 4096 (default: the cores this "
     "process may run on)"},
    {"--collect", NULL, NULL, "run nothing: evaluate what the store holds"},
    {"--tests", NULL, "DIR",
     "where the test binaries are (build/tests): the test records run them (default: those "
     "records are not run)"},
    {"--plan", NULL, NULL,
     "print the plan of the presets the records read (as `granseg plan` of them); run nothing"},
    {"--only", NULL, "ID,...",
     "evaluate these records only (and those a verdicts record among them counts), running "
     "only their presets' simulations; the table holds their rows"},
};

const gs_cli_command gs_cli_claims_command = {
    .name = "claims",
    .synopsis =
        "[RECORDS.ini] [--store DIR] [--collect] [--tests DIR] [-j N] [--out DIR] [--quiet]\n"
        "[RECORDS.ini] ... --only ID,...\n"
        "[RECORDS.ini] ... --set method.KEY=VALUE...\n"
        "[RECORDS.ini] --plan",
    .description =
        "Evaluates the paper's claims: reads the records (default\n"
        "presets/claims/claims.ini), runs every simulation of the presets they read that the\n"
        "store lacks (as `granseg paper` of those presets does; --collect runs nothing), draws\n"
        "the presets from the store into DIR/data/, computes each record's number with its\n"
        "uncertainty from independent seeds, applies its criterion and writes DIR/claims.md\n"
        "and DIR/claims.csv. A record whose runs are not all stored is 'not evaluated'.",
    GS_CLI_OPTIONS(claims_options),
    .set_help = "only method.integrator, method.update_fraction and method.noise_reading: "
                "evaluates every record with that numerical method (the figure-level trade of "
                "the integrators) or that reading of the noise (a preset that sweeps the key "
                "keeps its sweep); any other key is refused, since the records name their "
                "presets, whose keys the criteria were written for",
    .out_help = "where claims.md, claims.csv and data/ go (default output/claims)",
    .quiet_help = GS_CLI_QUIET_NO_PROGRESS,
    .min_positional = 0,
    .max_positional = 1,
    .exit_codes = GS_CLI_EXIT_OK
    "1    a simulation failed (the tables are written, with its records not evaluated), or a "
    "file could not be read or written\n" GS_CLI_EXIT_USAGE GS_CLI_EXIT_STUDY_INTERRUPTED,
};

/* The keys a claims table may be evaluated at: the numerical method and the reading of the
   noise, choices the paper leaves to the implementation; the physics the criteria were
   written for stays the presets'. */
static int claims_may_set(const char *assignment)
{
    static const char *const keys[] = {
        "method.integrator=", "method.update_fraction=", "method.noise_reading="};
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++)
        if (strncmp(assignment, keys[k], strlen(keys[k])) == 0)
            return 1;
    return 0;
}

int gs_cli_claims(int argc, char **argv)
{
    gs_cli_args args;
    int code = gs_cli_parse(&gs_cli_claims_command, argc, argv, &args);
    gs_claims_request req = {.records = !code && args.n_positional ? args.positional[0]
                                                                   : "presets/claims/claims.ini",
                             .out_dir = args.out,
                             .quiet = args.quiet};
    for (size_t i = 0; !code && i < args.n_sets; i++)
        if (!claims_may_set(args.sets[i])) {
            fprintf(stderr,
                    "granseg claims: --set %s: only method.integrator, method.update_fraction "
                    "and method.noise_reading may change: the records name their presets, whose "
                    "keys the criteria were written for\n",
                    args.sets[i]);
            code = GS_EXIT_USAGE;
        }
    req.sets = args.sets;
    req.n_sets = args.n_sets;
    if (!code)
        gs_cli_catch_stop_signals(gs_pool_request_stop);
    for (size_t i = 0; !code && i < args.n_matches; i++) {
        const gs_cli_match *m = &args.matches[i];
        if (m->option == C_STORE)
            req.store = m->value;
        else if (m->option == C_TESTS)
            req.tests_dir = m->value;
        else if (m->option == C_COLLECT)
            req.collect = 1;
        else if (m->option == C_PLAN)
            req.plan = 1;
        else if (m->option == C_ONLY)
            req.only = m->value;
        else if (m->option == C_JOBS &&
                 !gs_cli_parse_long("claims", "-j", m->value, 1, 4096, &req.jobs))
            code = GS_EXIT_USAGE;
        else if (m->option == C_CORES &&
                 !gs_cli_parse_long("claims", "--cores", m->value, 1, 4096, &req.cores))
            code = GS_EXIT_USAGE;
    }
    if (!code) {
        int bad = 0;
        gs_status s = gs_claims_execute(&req, &bad);
        if (s) {
            fprintf(stderr, "granseg claims: %s\n", gs_last_error());
            code = bad ? GS_EXIT_USAGE : gs_cli_exit_code(s);
        }
    }
    gs_cli_args_free(&args);
    return code < 0 ? GS_EXIT_OK : code;
}
