/* One function per subcommand; each returns the process exit code. Each command's options and
   help are described by a gs_cli_command (cli/options.h). */
#ifndef GRANSEG_CLI_COMMANDS_H
#define GRANSEG_CLI_COMMANDS_H

#include "cli/options.h"
#include "granseg/scene.h"

int gs_cli_run(int argc, char **argv);
int gs_cli_info(int argc, char **argv);
int gs_cli_analyze(int argc, char **argv);
int gs_cli_render(int argc, char **argv);
int gs_cli_plan(int argc, char **argv);
int gs_cli_batch(int argc, char **argv);
int gs_cli_tradeoff(int argc, char **argv);
int gs_cli_thumbnail(int argc, char **argv);
int gs_cli_keys(int argc, char **argv);
int gs_cli_paper(int argc, char **argv);

extern const gs_cli_command gs_cli_run_command;
extern const gs_cli_command gs_cli_info_command;
extern const gs_cli_command gs_cli_analyze_command;
extern const gs_cli_command gs_cli_render_command;
extern const gs_cli_command gs_cli_plan_command;
extern const gs_cli_command gs_cli_batch_command;
extern const gs_cli_command gs_cli_tradeoff_command;
extern const gs_cli_command gs_cli_thumbnail_command;
extern const gs_cli_command gs_cli_keys_command;
extern const gs_cli_command gs_cli_paper_command;

/* Exit-code lines that several commands share. */
#define GS_CLI_EXIT_OK "0    success\n"
#define GS_CLI_EXIT_FAILED                                                                         \
    "1    the work failed (a file could not be read or written, the simulation stopped)\n"
#define GS_CLI_EXIT_USAGE                                                                          \
    "2    bad command line, or a preset or input that is refused (the message names the file, "    \
    "line and key)"
#define GS_CLI_EXIT_INTERRUPTED "\n130  interrupted by SIGINT or SIGTERM"

/* The positional PRESET (or NULL), its --set overrides and --seed N into a resolved scene.
   Returns 0, or an exit code after printing why. */
int gs_cli_load_preset(const char *command, const char *preset, const gs_cli_args *args,
                       const char *seed, gs_scene *scene);

/* The --seed value: an integer in the range of the run.seed key; prints why not and returns 0. */
int gs_cli_check_seed(const char *command, const char *text);

/* A saved trajectory's command line (analyze, render): --preset FILE's scene with the --set
   overrides. Returns 0 or an exit code after printing why. */
int gs_cli_trajectory_scene(const char *command, const gs_cli_args *args, gs_scene *scene);

#endif
