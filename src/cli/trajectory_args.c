/* The command line and scene of the commands on a saved trajectory (analyze, render). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"

int gs_cli_trajectory_parse(const gs_cli_command *cmd, int argc, char **argv,
                            gs_cli_trajectory *line)
{
    gs_cli_args args;
    int code = gs_cli_parse(cmd, argc, argv, &args);
    if (!code) {
        /* --preset is each command's first option, --force its second */
        const char *preset = NULL;
        for (size_t i = 0; i < args.n_matches; i++) {
            if (args.matches[i].option == 0)
                preset = args.matches[i].value;
            line->force |= args.matches[i].option == 1;
        }
        /* the whole scene, so that any preset written for `run` applies as it is */
        code = gs_cli_load_preset(cmd->name, preset, &args, NULL, &line->scene);
    }
    /* the names point into argv, and outlive `args` */
    line->traj = args.n_positional ? args.positional[0] : NULL;
    line->out = args.out;
    line->quiet = args.quiet;
    gs_cli_args_free(&args);
    return code;
}
