/* The scene of the commands that work on a saved trajectory (analyze, render). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/commands.h"

int gs_cli_trajectory_scene(const char *command, const gs_cli_args *args, gs_scene *scene)
{
    /* --preset is each command's first option */
    const char *preset = NULL;
    for (size_t i = 0; i < args->n_matches; i++)
        if (args->matches[i].option == 0)
            preset = args->matches[i].value;
    /* the whole scene, so that any preset written for `run` applies as it is */
    return gs_cli_load_preset(command, preset, args, NULL, scene);
}
