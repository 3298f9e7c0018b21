/* One function per subcommand; each returns the process exit code. */
#ifndef GRANSEG_CLI_COMMANDS_H
#define GRANSEG_CLI_COMMANDS_H

int gs_cli_run(int argc, char **argv);
int gs_cli_info(int argc, char **argv);
int gs_cli_analyze(int argc, char **argv);
int gs_cli_render(int argc, char **argv);
int gs_cli_plan(int argc, char **argv);
int gs_cli_batch(int argc, char **argv);
int gs_cli_tradeoff(int argc, char **argv);
int gs_cli_thumbnail(int argc, char **argv);

#include <stdio.h>

#include "granseg/scene.h"

/* TRAJ.xyz [--preset P.ini] [--set section.key=value ...] [--out DIR] into a resolved scene;
   returns 0, an exit code, or -1 after --help. */
int gs_cli_trajectory_args(const char *command, int argc, char **argv, void (*usage)(FILE *),
                           gs_scene *scene, const char **traj, const char **out);

#endif
