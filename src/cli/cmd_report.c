/* granseg report: the page of a finished directory, written again from its files. */
#include <stdio.h>

#include "cli/commands.h"
#include "granseg/report.h"

const gs_cli_command gs_cli_report_command = {
    .name = "report",
    .synopsis = "DIR [--quiet]",
    .description =
        "Writes DIR/index.html again from what DIR holds, running nothing: a run's figure,\n"
        "movie, plots, series summary and parameters; a batch's figures and members (each\n"
        "member's page too); a figure set's front page and a page per figure; a trade-off's\n"
        "table and plot; each with the provenance DIR/provenance.ini records (commit, date,\n"
        "command, CPU time, the plan's estimate). The same files give the same bytes; the\n"
        "pages are static, with relative links only, and read offline from a copy of DIR.",
    .options = NULL,
    .n_options = 0,
    .set_help = NULL,
    .no_set = "refused: report reads no preset",
    .out_help = NULL,
    .no_out = "refused: the page is DIR/index.html",
    .quiet_help = "no closing message on stderr; errors are still printed",
    .min_positional = 1,
    .max_positional = 1,
    .exit_codes = GS_CLI_EXIT_OK "1    DIR is no finished run, batch, figure set or trade-off, or "
                                 "a page cannot be written\n" GS_CLI_EXIT_BAD_LINE,
};

int gs_cli_report(int argc, char **argv)
{
    gs_cli_args args;
    int code = gs_cli_parse(&gs_cli_report_command, argc, argv, &args);
    if (code) {
        gs_cli_args_free(&args);
        return code < 0 ? GS_EXIT_OK : code;
    }
    const char *dir = args.positional[0];
    int quiet = args.quiet;
    gs_status s = gs_report_write(dir);
    if (s)
        fprintf(stderr, "granseg report: %s\n", gs_last_error());
    else if (!quiet)
        fprintf(stderr, "granseg report: wrote %s/index.html\n", dir);
    gs_cli_args_free(&args);
    return s ? GS_EXIT_FAILED : GS_EXIT_OK;
}
