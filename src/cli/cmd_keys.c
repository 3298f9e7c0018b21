/* granseg keys: every preset key the program accepts, as a list or as the Markdown reference. */
#include <stdio.h>
#include <string.h>

#include "cli/commands.h"
#include "granseg/atomic_file.h"
#include "granseg/sweep.h"

static const gs_cli_option keys_options[] = {
    {"--markdown", NULL, NULL,
     "print the Markdown reference instead: every section with a one-line description and\n"
     "every key with its type, default, range or values, unit and meaning\n"
     "(src/scene/KEYS.md is this output)"},
};

const gs_cli_command gs_cli_keys_command = {
    .name = "keys",
    .synopsis = "[--markdown] [--out FILE] [--quiet]",
    .description = "Lists every key a preset accepts, one section.key a line, from the tables the\n"
                   "preset reader applies ([sweep] options included; any section.key can be\n"
                   "swept as sweep.section.key).",
    GS_CLI_OPTIONS(keys_options),
    .set_help = NULL,
    .no_set = "refused: the reference shows the program's defaults, which no preset changes",
    .out_help = "write the list or reference to FILE (replaced whole, only once complete)\n"
                "instead of stdout",
    .out_value = "FILE",
    .quiet_help = GS_CLI_QUIET_RESULT_ONLY("keys"),
    .min_positional = 0,
    .max_positional = 0,
    .exit_codes = GS_CLI_EXIT_OK "1    FILE cannot be written\n" GS_CLI_EXIT_BAD_LINE,
};

int gs_cli_keys(int argc, char **argv)
{
    gs_cli_args args;
    int code = gs_cli_parse(&gs_cli_keys_command, argc, argv, &args);
    int markdown = !code && args.n_matches > 0;
    const char *path = args.out;
    gs_cli_args_free(&args);
    if (code)
        return code < 0 ? GS_EXIT_OK : code;
    gs_status s;
    /* the writer's error says nothing of where the text went: that is named here, while the
       atomic file's own errors name their file */
    const char *where = path ? path : "stdout";
    if (path) {
        gs_atomic_file *f;
        s = gs_atomic_open(path, &f);
        if (!s) {
            s = gs_scene_write_keys(gs_atomic_stream(f), markdown, gs_sweep_options,
                                    gs_sweep_option_count);
            if (s) {
                gs_atomic_abort(f);
            } else {
                where = NULL;
                s = gs_atomic_commit(f);
            }
        } else {
            where = NULL;
        }
    } else {
        s = gs_scene_write_keys(stdout, markdown, gs_sweep_options, gs_sweep_option_count);
    }
    if (s) {
        fprintf(stderr, "granseg keys: %s%s%s\n", where ? where : "", where ? ": " : "",
                gs_last_error());
        return GS_EXIT_FAILED;
    }
    return GS_EXIT_OK;
}
