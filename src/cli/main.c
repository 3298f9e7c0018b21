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

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} command;

static const command commands[] = {
    {"run", gs_cli_run, "run a preset: series.csv, trajectory, images, movie"},
    {"info", gs_cli_info, "print a preset's resolved parameters and derived numbers"},
    {"analyze", gs_cli_analyze, "compute the measures of a saved trajectory"},
    {"render", gs_cli_render, "render a saved trajectory to frames, movie, figure"},
    {"plan", gs_cli_plan, "print what a preset computes, how often, and its estimated cost"},
    {"batch", gs_cli_batch, "run a preset's [sweep] on all cores or Slurm, then aggregate"},
    {"tradeoff", gs_cli_tradeoff, "measure the speed/accuracy trade of each knob on a scene"},
    {"thumbnail", gs_cli_thumbnail, "a smaller, area-averaged copy of a PNG (galleries)"},
};

static void usage(FILE *out)
{
    fprintf(out, "usage: granseg COMMAND [options]\n\ncommands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(out, "  %-9s %s\n", commands[i].name, commands[i].summary);
    fprintf(out, "\n'granseg COMMAND --help' describes one command.\n");
}

int main(int argc, char **argv)
{
    /* GSL's default handler aborts the process; every GSL status is checked where it arises */
    gsl_set_error_handler_off();
    if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(argv[1], commands[i].name) == 0)
            return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "granseg: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return 2;
}
