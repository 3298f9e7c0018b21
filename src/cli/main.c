#include <gsl/gsl_errno.h>
#include <stdio.h>
#include <string.h>

#include "cli/commands.h"

/* Under LeakSanitizer (make sanitize): Mesa's llvmpipe (libOSMesa), fontconfig (cairo's and
 * PLplot's text) and libltdl (PLplot's driver loading) keep process-lifetime caches that they
 * never free; only stacks through those libraries are suppressed, all of ours is checked. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void)
{
    return "leak:libOSMesa.so\nleak:libfontconfig.so\nleak:libltdl.so\nleak:libplplot.so\n";
}

const gs_cli_entry gs_cli_commands[] = {
    {&gs_cli_run_command, "run a preset: series.csv, trajectory, images, movie", gs_cli_run},
    {&gs_cli_info_command, "print a preset's resolved parameters and derived numbers", gs_cli_info},
    {&gs_cli_analyze_command, "compute the measures of a saved trajectory", gs_cli_analyze},
    {&gs_cli_render_command, "render a saved trajectory to frames, movie, figure", gs_cli_render},
    {&gs_cli_plan_command, "print what a preset computes, how often, and its estimated cost",
     gs_cli_plan},
    {&gs_cli_batch_command, "run a preset's [sweep] on all cores or Slurm, then aggregate",
     gs_cli_batch},
    {&gs_cli_paper_command, "the figure set: each distinct simulation once, then every figure",
     gs_cli_paper},
    {&gs_cli_claims_command, "evaluate the paper's claims from the run store: claims.md, .csv",
     gs_cli_claims},
    {&gs_cli_tradeoff_command, "measure the speed/accuracy trade of each knob on a scene",
     gs_cli_tradeoff},
    {&gs_cli_thumbnail_command, "a smaller, area-averaged copy of a PNG (galleries)",
     gs_cli_thumbnail},
    {&gs_cli_keys_command, "list every preset key, or print the key reference (--markdown)",
     gs_cli_keys},
    {&gs_cli_report_command, "write a finished directory's index.html again, running nothing",
     gs_cli_report},
};
const size_t gs_cli_command_count = sizeof gs_cli_commands / sizeof gs_cli_commands[0];

static void usage(FILE *out)
{
    fprintf(out, "usage: granseg COMMAND [options]\n\ncommands:\n");
    for (size_t i = 0; i < gs_cli_command_count; i++)
        fprintf(out, "  %-9s %s\n", gs_cli_commands[i].cmd->name, gs_cli_commands[i].summary);
    fprintf(out, "\nEvery command takes --out, --quiet and --help, and every command that reads\n"
                 "a preset --set section.key=value, as its help describes. 'granseg COMMAND\n"
                 "--help' describes one command, its options and its exit codes.\n");
}

int main(int argc, char **argv)
{
    /* GSL's default handler aborts the process; every GSL status is checked where it arises */
    gsl_set_error_handler_off();
    if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    for (size_t i = 0; i < gs_cli_command_count; i++)
        if (strcmp(argv[1], gs_cli_commands[i].cmd->name) == 0)
            return gs_cli_commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "granseg: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return 2;
}
